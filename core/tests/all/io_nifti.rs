//! Integration tests of the NIfTI-1 reader (`voltf_core::io::nifti`): the real head in
//! `tests/data` checked against an independent decode, and small files written here by hand
//! for every datatype, byte order, scaling, compression and the ways a file can be broken.

#![expect(
    clippy::float_cmp,
    clippy::unwrap_used,
    reason = "exact values are the point of these tests; helpers outside #[test] fns unwrap as tests do"
)]

use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use voltf_core::io::nifti;
use voltf_core::{Limits, LoadError, Problem, Progress, Volume, VoxelData, VoxelType};

const T1_BRAIN: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../tests/data/t1-brain.nii.gz");

fn read(path: &Path) -> Result<Volume, LoadError> {
    nifti::read(path, &Limits::default(), &Progress::new())
}

/// The fields of a NIfTI-1 header these tests set; everything else is zero.
#[derive(Clone)]
struct Header {
    dim: [i16; 8],
    datatype: i16,
    bitpix: i16,
    pixdim: [f32; 8],
    vox_offset: f32,
    scl_slope: f32,
    scl_inter: f32,
    qform_code: i16,
    sform_code: i16,
    quatern: [f32; 6],
    srow: [[f32; 4]; 3],
    magic: [u8; 4],
    big_endian: bool,
}

impl Header {
    fn new(dims: [i16; 3], datatype: i16, bitpix: i16) -> Self {
        Self {
            dim: [3, dims[0], dims[1], dims[2], 1, 1, 1, 1],
            datatype,
            bitpix,
            pixdim: [1.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0],
            vox_offset: 352.0,
            scl_slope: 0.0,
            scl_inter: 0.0,
            qform_code: 0,
            sform_code: 0,
            quatern: [0.0; 6],
            srow: [[0.0; 4]; 3],
            magic: *b"n+1\0",
            big_endian: false,
        }
    }

    /// The 348 header bytes, laid out by the NIfTI-1 specification.
    fn bytes(&self) -> Vec<u8> {
        let mut b = vec![0u8; 348];
        let be = self.big_endian;
        let mut put = |at: usize, bytes: &[u8]| b[at..at + bytes.len()].copy_from_slice(bytes);
        let i16b = |v: i16| if be { v.to_be_bytes() } else { v.to_le_bytes() };
        let i32b = |v: i32| if be { v.to_be_bytes() } else { v.to_le_bytes() };
        let f32b = |v: f32| if be { v.to_be_bytes() } else { v.to_le_bytes() };
        put(0, &i32b(348));
        for (i, &d) in self.dim.iter().enumerate() {
            put(40 + 2 * i, &i16b(d));
        }
        put(70, &i16b(self.datatype));
        put(72, &i16b(self.bitpix));
        for (i, &p) in self.pixdim.iter().enumerate() {
            put(76 + 4 * i, &f32b(p));
        }
        put(108, &f32b(self.vox_offset));
        put(112, &f32b(self.scl_slope));
        put(116, &f32b(self.scl_inter));
        put(252, &i16b(self.qform_code));
        put(254, &i16b(self.sform_code));
        for (i, &q) in self.quatern.iter().enumerate() {
            put(256 + 4 * i, &f32b(q));
        }
        for (r, row) in self.srow.iter().enumerate() {
            for (i, &v) in row.iter().enumerate() {
                put(280 + 16 * r + 4 * i, &f32b(v));
            }
        }
        put(344, &self.magic);
        b
    }

    /// A whole `.nii`: header, 4 bytes of (empty) extension flag, then `data`.
    fn file(&self, data: &[u8]) -> Vec<u8> {
        let mut out = self.bytes();
        out.resize(self.vox_offset as usize, 0);
        out.extend_from_slice(data);
        out
    }
}

fn write(dir: &Path, name: &str, bytes: &[u8]) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, bytes).unwrap();
    path
}

fn gzip(bytes: &[u8]) -> Vec<u8> {
    let mut enc = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
    enc.write_all(bytes).unwrap();
    enc.finish().unwrap()
}

/// Asserts the error names the file and returns it.
fn error_for(path: &Path) -> LoadError {
    let err = read(path).expect_err("the read should fail");
    let name = path.file_name().unwrap().to_string_lossy().into_owned();
    assert!(
        err.to_string().contains(&name),
        "error does not name {name}: {err}"
    );
    err
}

#[test]
fn real_t1_brain_matches_an_independent_decode() {
    let path = Path::new(T1_BRAIN);
    let volume = read(path).unwrap();
    assert_eq!(volume.dims(), [161, 191, 151]);
    assert_eq!(volume.voxel_type(), VoxelType::U8);
    for s in volume.spacing() {
        assert!((s - 1.0).abs() < 1e-6, "{:?}", volume.spacing());
    }
    assert_eq!(volume.name(), "t1-brain.nii.gz");

    // Independent decode: gunzip, take the byte order from sizeof_hdr and vox_offset from
    // byte 108, and the voxels from there to the end.
    let mut bytes = Vec::new();
    flate2::read::MultiGzDecoder::new(std::fs::File::open(path).unwrap())
        .read_to_end(&mut bytes)
        .unwrap();
    let big = i32::from_le_bytes(bytes[0..4].try_into().unwrap()) != 348;
    let f = |at: usize| {
        let a: [u8; 4] = bytes[at..at + 4].try_into().unwrap();
        if big {
            f32::from_be_bytes(a)
        } else {
            f32::from_le_bytes(a)
        }
    };
    let vox_offset = f(108) as usize;
    let voxels = &bytes[vox_offset..];
    assert_eq!(voxels.len(), 161 * 191 * 151);
    assert_eq!(volume.data().as_bytes(), voxels);
    let max = voxels.iter().copied().max().unwrap();
    assert_eq!(volume.range()[1], f64::from(max));
    assert!(
        volume.orientation().is_some(),
        "the file has an sform/qform"
    );
}

/// Encodes one sample value as a datatype's little-endian bytes.
type Encode = fn(f64) -> Vec<u8>;

#[test]
fn every_datatype_reads_in_its_storage_type() {
    let dir = tempfile::tempdir().unwrap();
    let n = 2 * 3 * 4;
    let ramp = |i: usize| i as f64 - 5.0; // -5 ..= 18
    // (code, bitpix, bytes of sample i, expected storage)
    let cases: [(i16, i16, Encode, VoxelType); 8] = [
        (2, 8, |v| vec![(v + 5.0) as u8], VoxelType::U8),
        (4, 16, |v| (v as i16).to_le_bytes().to_vec(), VoxelType::I16),
        (8, 32, |v| (v as i32).to_le_bytes().to_vec(), VoxelType::F32),
        (
            16,
            32,
            |v| (v as f32).to_le_bytes().to_vec(),
            VoxelType::F32,
        ),
        (64, 64, |v| v.to_le_bytes().to_vec(), VoxelType::F32),
        (256, 8, |v| (v as i8).to_le_bytes().to_vec(), VoxelType::I16),
        (
            512,
            16,
            |v| ((v + 5.0) as u16).to_le_bytes().to_vec(),
            VoxelType::U16,
        ),
        (
            768,
            32,
            |v| ((v + 5.0) as u32).to_le_bytes().to_vec(),
            VoxelType::F32,
        ),
    ];
    for (code, bitpix, encode, storage) in cases {
        let data: Vec<u8> = (0..n).flat_map(|i| encode(ramp(i))).collect();
        let h = Header::new([2, 3, 4], code, bitpix);
        let path = write(dir.path(), &format!("type{code}.nii"), &h.file(&data));
        let v = read(&path).unwrap_or_else(|e| panic!("datatype {code}: {e}"));
        assert_eq!(v.dims(), [2, 3, 4]);
        assert_eq!(v.voxel_type(), storage, "datatype {code}");
        let unsigned = matches!(code, 2 | 512 | 768);
        for i in 0..n {
            let want = if unsigned { ramp(i) + 5.0 } else { ramp(i) };
            assert_eq!(v.data().value_f64(i), want, "datatype {code}, voxel {i}");
        }
        // x fastest: voxel (1, 2, 3) is the last.
        assert_eq!(v.value(1, 2, 3), v.data().value_f64(n - 1));
    }
}

#[test]
fn big_endian_files_are_swapped() {
    let dir = tempfile::tempdir().unwrap();
    let mut h = Header::new([3, 1, 2], 4, 16);
    h.big_endian = true;
    let values: [i16; 6] = [-300, 1, 258, 32767, -32768, 7];
    let data: Vec<u8> = values.iter().flat_map(|v| v.to_be_bytes()).collect();
    let v = read(&write(dir.path(), "be.nii", &h.file(&data))).unwrap();
    assert_eq!(v.data(), &VoxelData::I16(values.to_vec()));

    let mut h = Header::new([2, 1, 1], 16, 32);
    h.big_endian = true;
    let data: Vec<u8> = [1.5f32, -2.25]
        .iter()
        .flat_map(|v| v.to_be_bytes())
        .collect();
    let v = read(&write(dir.path(), "be_f32.nii", &h.file(&data))).unwrap();
    assert_eq!(v.data(), &VoxelData::F32(vec![1.5, -2.25]));
}

#[test]
fn scl_slope_and_inter_are_applied() {
    let dir = tempfile::tempdir().unwrap();
    let data = [0u8, 10, 200, 255];
    // Integral scaling keeps an integer type.
    let mut h = Header::new([4, 1, 1], 2, 8);
    h.scl_slope = 2.0;
    h.scl_inter = -10.0;
    let v = read(&write(dir.path(), "int.nii", &h.file(&data))).unwrap();
    assert_eq!(v.data(), &VoxelData::I16(vec![-10, 10, 390, 500]));
    // Fractional scaling gives f32.
    h.scl_slope = 0.5;
    h.scl_inter = 1.0;
    let v = read(&write(dir.path(), "frac.nii", &h.file(&data))).unwrap();
    assert_eq!(v.data(), &VoxelData::F32(vec![1.0, 6.0, 101.0, 128.5]));
    // Slope 0 means no scaling; so do 1 and 0.
    h.scl_slope = 0.0;
    h.scl_inter = 5.0;
    let v = read(&write(dir.path(), "zero.nii", &h.file(&data))).unwrap();
    assert_eq!(v.data(), &VoxelData::U8(data.to_vec()));
    h.scl_slope = 1.0;
    h.scl_inter = 0.0;
    let v = read(&write(dir.path(), "one.nii", &h.file(&data))).unwrap();
    assert_eq!(v.data(), &VoxelData::U8(data.to_vec()));
}

#[test]
fn gzip_reads_like_the_plain_file() {
    let dir = tempfile::tempdir().unwrap();
    let mut h = Header::new([5, 4, 3], 512, 16);
    h.pixdim = [1.0, 0.5, 0.75, 2.0, 0.0, 0.0, 0.0, 0.0];
    let data: Vec<u8> = (0..60u16).flat_map(|v| (v * 1000).to_le_bytes()).collect();
    let file = h.file(&data);
    let plain = read(&write(dir.path(), "a.nii", &file)).unwrap();
    let packed = read(&write(dir.path(), "a.nii.gz", &gzip(&file))).unwrap();
    assert_eq!(plain.data(), packed.data());
    assert_eq!(packed.spacing(), [0.5, 0.75, 2.0]);
    assert_eq!(packed.name(), "a.nii.gz");
    assert_eq!(packed.value(4, 3, 2), 59_000.0);
}

#[test]
fn extensions_before_vox_offset_are_skipped() {
    let dir = tempfile::tempdir().unwrap();
    let mut h = Header::new([2, 2, 1], 2, 8);
    h.vox_offset = 400.0;
    let mut file = h.bytes();
    file.extend_from_slice(&[1, 0, 0, 0]); // extension flag: one extension follows
    file.resize(400, 0xAB); // its bytes
    file.extend_from_slice(&[1, 2, 3, 4]);
    let v = read(&write(dir.path(), "ext.nii", &file)).unwrap();
    assert_eq!(v.data(), &VoxelData::U8(vec![1, 2, 3, 4]));
    let v = read(&write(dir.path(), "ext.nii.gz", &gzip(&file))).unwrap();
    assert_eq!(v.data(), &VoxelData::U8(vec![1, 2, 3, 4]));
}

#[test]
fn hdr_img_pairs_read() {
    let dir = tempfile::tempdir().unwrap();
    let mut h = Header::new([2, 1, 2], 4, 16);
    h.magic = *b"ni1\0";
    h.vox_offset = 0.0;
    let hdr = write(dir.path(), "pair.hdr", &h.bytes());
    write(dir.path(), "pair.img", &[1, 0, 2, 0, 3, 0, 0xff, 0xff]);
    let v = read(&hdr).unwrap();
    assert_eq!(v.data(), &VoxelData::I16(vec![1, 2, 3, -1]));
    assert_eq!(v.name(), "pair.hdr");
    // A missing .img is named.
    let lonely = write(dir.path(), "lonely.hdr", &h.bytes());
    let err = error_for(&lonely);
    assert!(err.to_string().contains("lonely.img"), "{err}");
}

#[test]
fn a_4th_axis_holds_channels_and_a_5th_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let mut h = Header::new([2, 2, 1], 2, 8);
    h.dim[0] = 4;
    let v = read(&write(dir.path(), "one.nii", &h.file(&[1, 2, 3, 4]))).unwrap();
    assert_eq!(v.dims(), [2, 2, 1]);
    // Two channels, one 3D volume after the other; `read` keeps channel 0.
    h.dim[4] = 2;
    let path = write(
        dir.path(),
        "two.nii",
        &h.file(&[1, 2, 3, 4, 10, 20, 30, 40]),
    );
    let image = nifti::read_channels(&path, &Limits::default(), &Progress::new()).unwrap();
    let data: Vec<&VoxelData> = image.channels().iter().map(Volume::data).collect();
    assert_eq!(
        data,
        [
            &VoxelData::U8(vec![1, 2, 3, 4]),
            &VoxelData::U8(vec![10, 20, 30, 40])
        ]
    );
    assert_eq!(
        read(&path).unwrap().data(),
        &VoxelData::U8(vec![1, 2, 3, 4])
    );
    // More channels than voltf reads, a 5th axis, and channels the file cannot hold.
    h.dim[4] = 17;
    let many = write(dir.path(), "many.nii", &h.file(&[0; 68]));
    assert!(matches!(
        error_for(&many).problem,
        Problem::Dimensions { .. }
    ));
    h.dim[0] = 5;
    h.dim[4] = 2;
    h.dim[5] = 2;
    let five = write(dir.path(), "five.nii", &h.file(&[0; 16]));
    assert!(matches!(
        error_for(&five).problem,
        Problem::Dimensions { .. }
    ));
    h.dim[0] = 4;
    h.dim[5] = 1;
    let short = write(dir.path(), "short.nii", &h.file(&[0; 6]));
    assert!(matches!(
        error_for(&short).problem,
        Problem::Truncated { .. }
    ));
    h.dim[4] = 1;
    h.dim[0] = 2;
    h.dim[4] = 1;
    let path = write(dir.path(), "flat.nii", &h.file(&[0; 4]));
    assert!(matches!(
        error_for(&path).problem,
        Problem::Dimensions { .. }
    ));
    h.dim[0] = 3;
    h.dim[2] = -2;
    let path = write(dir.path(), "negative.nii", &h.file(&[0; 4]));
    assert!(matches!(
        error_for(&path).problem,
        Problem::Dimensions { .. }
    ));
}

#[test]
fn spacing_rules() {
    let dir = tempfile::tempdir().unwrap();
    let mut h = Header::new([1, 1, 1], 2, 8);
    h.pixdim = [1.0, -0.5, 2.0, 3.0, 0.0, 0.0, 0.0, 0.0];
    let v = read(&write(dir.path(), "neg.nii", &h.file(&[0]))).unwrap();
    assert_eq!(v.spacing(), [0.5, 2.0, 3.0]);
    h.pixdim = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    let v = read(&write(dir.path(), "unset.nii", &h.file(&[0]))).unwrap();
    assert_eq!(v.spacing(), [1.0, 1.0, 1.0]);
    h.pixdim = [1.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0];
    let path = write(dir.path(), "zero_axis.nii", &h.file(&[0]));
    assert!(error_for(&path).to_string().contains("pixdim"));
    h.pixdim = [1.0, 1.0, f32::NAN, 1.0, 0.0, 0.0, 0.0, 0.0];
    let path = write(dir.path(), "nan.nii", &h.file(&[0]));
    assert!(error_for(&path).to_string().contains("pixdim"));
}

#[test]
fn orientation_from_sform_then_qform() {
    let dir = tempfile::tempdir().unwrap();
    let close = |a: [f64; 3], b: [f64; 3]| a.iter().zip(&b).all(|(x, y)| (x - y).abs() < 1e-6);
    let mut h = Header::new([1, 1, 1], 2, 8);
    // sform: x → -y world (2 mm), y → x world (3 mm), z → z world (4 mm).
    h.sform_code = 1;
    h.srow = [
        [0.0, 3.0, 0.0, 10.0],
        [-2.0, 0.0, 0.0, 20.0],
        [0.0, 0.0, 4.0, 30.0],
    ];
    // A qform that must be ignored while the sform is set.
    h.qform_code = 1;
    h.quatern = [0.0, 0.0, 1.0, -1.0, -2.0, -3.0];
    let v = read(&write(dir.path(), "sform.nii", &h.file(&[0]))).unwrap();
    let o = v.orientation().unwrap();
    assert_eq!(o.origin, [10.0, 20.0, 30.0]);
    assert!(close(o.directions[0], [0.0, -1.0, 0.0]), "{o:?}");
    assert!(close(o.directions[1], [1.0, 0.0, 0.0]), "{o:?}");
    assert!(close(o.directions[2], [0.0, 0.0, 1.0]), "{o:?}");
    assert_eq!(
        o.frame,
        Some(voltf_core::PatientFrame::Ras),
        "NIfTI places in RAS"
    );

    // qform only: 90° about z (d = sin 45°), qfac -1 flips z.
    h.sform_code = 0;
    let s = std::f32::consts::FRAC_1_SQRT_2;
    h.quatern = [0.0, 0.0, s, 5.0, 6.0, 7.0];
    h.pixdim[0] = -1.0;
    let v = read(&write(dir.path(), "qform.nii", &h.file(&[0]))).unwrap();
    let o = v.orientation().unwrap();
    assert_eq!(o.origin, [5.0, 6.0, 7.0]);
    assert!(close(o.directions[0], [0.0, 1.0, 0.0]), "{o:?}");
    assert!(close(o.directions[1], [-1.0, 0.0, 0.0]), "{o:?}");
    assert!(close(o.directions[2], [0.0, 0.0, -1.0]), "{o:?}");

    h.qform_code = 0;
    let v = read(&write(dir.path(), "none.nii", &h.file(&[0]))).unwrap();
    assert!(v.orientation().is_none());
}

#[test]
fn truncated_data_is_reported() {
    let dir = tempfile::tempdir().unwrap();
    let h = Header::new([4, 4, 4], 4, 16);
    let mut file = h.file(&[7u8; 128]);
    file.pop();
    let path = write(dir.path(), "short.nii", &file);
    let err = error_for(&path);
    assert!(
        matches!(
            err.problem,
            Problem::Truncated {
                expected: 128,
                found: 127
            }
        ),
        "{err}"
    );
    let path = write(dir.path(), "short.nii.gz", &gzip(&file));
    assert!(matches!(
        error_for(&path).problem,
        Problem::Truncated { .. }
    ));
    // A gzip stream cut in the middle.
    let packed = gzip(&h.file(&[7u8; 128]));
    let path = write(dir.path(), "cut.nii.gz", &packed[..packed.len() / 2]);
    error_for(&path);
    // Too much data: the header lies.
    let path = write(dir.path(), "long.nii", &h.file(&[7u8; 130]));
    assert!(matches!(
        error_for(&path).problem,
        Problem::SizeMismatch { .. }
    ));
    // A file shorter than the header.
    let path = write(dir.path(), "stub.nii", &h.bytes()[..100]);
    assert!(error_for(&path).to_string().contains("too short"));
}

#[test]
fn absurd_dims_fail_fast_on_a_small_file() {
    let dir = tempfile::tempdir().unwrap();
    let start = Instant::now();
    // Beyond the voxel limit.
    let h = Header::new([30_000, 30_000, 30_000], 2, 8);
    let path = write(dir.path(), "huge.nii", &h.file(&[0; 16]));
    assert!(matches!(
        error_for(&path).problem,
        Problem::Dimensions { .. }
    ));
    // Within the limits, but the file cannot back it: refused before allocating.
    let h = Header::new([1000, 1000, 1000], 16, 32);
    let path = write(dir.path(), "liar.nii", &h.file(&[0; 16]));
    assert!(matches!(
        error_for(&path).problem,
        Problem::Truncated { .. }
    ));
    let path = write(dir.path(), "liar.nii.gz", &gzip(&h.file(&[0; 16])));
    error_for(&path);
    // Tight limits apply.
    let h = Header::new([10, 10, 10], 2, 8);
    let path = write(dir.path(), "small.nii", &h.file(&[0; 1000]));
    let tight = Limits {
        max_voxels: 999,
        max_dim: 100,
    };
    let err = nifti::read(&path, &tight, &Progress::new()).unwrap_err();
    assert!(matches!(err.problem, Problem::Dimensions { .. }), "{err}");
    assert!(
        start.elapsed() < Duration::from_secs(2),
        "{:?}",
        start.elapsed()
    );
}

#[test]
fn bad_magic_and_unsupported_types_are_named() {
    let dir = tempfile::tempdir().unwrap();
    let mut h = Header::new([1, 1, 1], 2, 8);
    h.magic = *b"abc\0";
    let path = write(dir.path(), "magic.nii", &h.file(&[0]));
    let err = error_for(&path);
    assert!(matches!(err.problem, Problem::Header(_)), "{err}");
    assert!(err.to_string().contains("magic"), "{err}");

    let h = Header::new([1, 1, 1], 128, 24);
    let path = write(dir.path(), "rgb.nii", &h.file(&[0, 0, 0]));
    let err = error_for(&path);
    assert!(matches!(err.problem, Problem::Unsupported(_)), "{err}");
    assert!(err.to_string().contains("128"), "{err}");

    let path = write(dir.path(), "text.nii", &[b'x'; 400]);
    error_for(&path);
    let path = write(dir.path(), "text.nii.gz", &[b'x'; 400]);
    error_for(&path);
    let missing = dir.path().join("missing.nii");
    assert!(matches!(error_for(&missing).problem, Problem::Io(_)));
}

#[test]
fn cancellation_stops_the_read() {
    let dir = tempfile::tempdir().unwrap();
    let h = Header::new([4, 4, 4], 2, 8);
    let path = write(dir.path(), "c.nii", &h.file(&[1; 64]));
    let progress = Progress::new();
    progress.cancel();
    let err = nifti::read(&path, &Limits::default(), &progress).unwrap_err();
    assert!(matches!(err.problem, Problem::Cancelled), "{err}");
    let progress = Progress::new();
    nifti::read(&path, &Limits::default(), &progress).unwrap();
    assert!((progress.fraction() - 1.0).abs() < 1e-6);
}
