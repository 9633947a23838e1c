//! Images larger than the memory a process may use (`ulimit -d`): an OME-Zarr image whose whole
//! read does not fit streams by itself in `histogram`, `info` and `suggest`, with a note, and
//! gives the counts the whole read gives without the cap; when not even the streamed pass fits,
//! the command refuses in one line naming the file instead of aborting on an allocation.

#![allow(clippy::unwrap_used, reason = "test code: a panic is a failure")]

use std::path::Path;
use std::process::{Command, Output};

use serde_json::Value;

/// The image's voxels along x, y, z, and the chunk edge along x and y (z: [`CHUNK_Z`]).
const DIMS: [u64; 3] = [512, 512, 512];
const CHUNK_XY: u64 = 64;
const CHUNK_Z: u64 = 64;

/// An NGFF 0.5 image of [`DIMS`] u16 voxels (288 MiB to read whole, with a slab) on Zarr v3,
/// uncompressed, written here byte by byte: chunk (i, j, k) is written when i + j + k is a
/// multiple of 5 and holds 1000 + x + 2y + 3z; the others are missing, so read as the fill
/// value 7.
fn write_image(root: &Path) {
    std::fs::create_dir_all(root.join("0")).unwrap();
    std::fs::write(
        root.join("zarr.json"),
        r#"{"zarr_format": 3, "node_type": "group", "attributes": {"ome": {"version": "0.5",
            "multiscales": [{"axes": [{"name": "z", "type": "space"},
            {"name": "y", "type": "space"}, {"name": "x", "type": "space"}],
            "datasets": [{"path": "0", "coordinateTransformations":
            [{"type": "scale", "scale": [1, 1, 1]}]}]}]}}}"#,
    )
    .unwrap();
    let [nx, ny, nz] = DIMS;
    std::fs::write(
        root.join("0/zarr.json"),
        format!(
            r#"{{"zarr_format": 3, "node_type": "array", "shape": [{nz}, {ny}, {nx}],
                "data_type": "uint16", "fill_value": 7,
                "chunk_grid": {{"name": "regular", "configuration":
                    {{"chunk_shape": [{CHUNK_Z}, {CHUNK_XY}, {CHUNK_XY}]}}}},
                "chunk_key_encoding": {{"name": "default", "configuration": {{"separator": "/"}}}},
                "codecs": [{{"name": "bytes", "configuration": {{"endian": "little"}}}}]}}"#
        ),
    )
    .unwrap();
    for k in 0..nz / CHUNK_Z {
        for j in 0..ny / CHUNK_XY {
            for i in 0..nx / CHUNK_XY {
                if (i + j + k) % 5 != 0 {
                    continue;
                }
                let mut bytes = Vec::new();
                for z in k * CHUNK_Z..(k + 1) * CHUNK_Z {
                    for y in j * CHUNK_XY..(j + 1) * CHUNK_XY {
                        for x in i * CHUNK_XY..(i + 1) * CHUNK_XY {
                            let v = (1000 + x + 2 * y + 3 * z) as u16;
                            bytes.extend(v.to_le_bytes());
                        }
                    }
                }
                let dir = root.join(format!("0/c/{k}/{j}"));
                std::fs::create_dir_all(&dir).unwrap();
                std::fs::write(dir.join(i.to_string()), bytes).unwrap();
            }
        }
    }
}

/// `voltf ARGS` with its data segment capped at `cap_kib` (`ulimit -d`: what the process
/// allocates, not the address space it reserves).
fn capped(cap_kib: u64, args: &[&str]) -> Output {
    Command::new("bash")
        .arg("-c")
        .arg(format!("ulimit -d {cap_kib} && exec \"$0\" \"$@\""))
        .arg(voltf_tests::voltf_exe!())
        .args(args)
        .output()
        .unwrap()
}

fn counts(h: &Value) -> (Value, Value, Value) {
    (
        h["range"].clone(),
        h["counts"].clone(),
        h["gradient"]["counts"].clone(),
    )
}

#[test]
fn an_image_larger_than_the_memory_streams_or_is_refused_in_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path().join("large.zarr");
    write_image(&root);
    let image = root.to_str().unwrap();

    // The reference: the whole read, without a cap.
    let whole = dir.path().join("whole.json");
    let out = voltf_tests::cli::run(
        voltf_tests::voltf_exe!(),
        &["histogram", image, "--out", whole.to_str().unwrap()],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        out.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let whole: Value = serde_json::from_str(&std::fs::read_to_string(&whole).unwrap()).unwrap();

    // 264 MiB: the whole read (288 MiB with a slab, 324 MiB with the reserve) is refused, the
    // streamed pass (the slabs of 64 slices, 128 MiB) fits.
    let cap = 270_000;
    let streamed = dir.path().join("streamed.json");
    let out = capped(
        cap,
        &["histogram", image, "--out", streamed.to_str().unwrap()],
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{}: {stderr}", out.status);
    assert!(
        stderr.starts_with("note: ")
            && stderr.contains("large.zarr")
            && stderr.contains("streaming"),
        "{stderr}"
    );
    let streamed: Value =
        serde_json::from_str(&std::fs::read_to_string(&streamed).unwrap()).unwrap();
    assert_eq!(counts(&streamed), counts(&whole));

    let out = capped(cap, &["info", image]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let info: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(info["dims"], serde_json::json!(DIMS));
    assert_eq!(info["type"], "u16");
    assert_eq!(info["range"], whole["range"]);

    let preset = dir.path().join("suggested.json");
    let out = capped(cap, &["suggest", image, "--out", preset.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(preset.exists());

    // 117 MiB: not even the streamed pass fits; one line, exit code 1, no output file.
    let refused = dir.path().join("refused.json");
    let out = capped(
        120_000,
        &["histogram", image, "--out", refused.to_str().unwrap()],
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    let error = stderr.lines().last().unwrap();
    assert!(
        error.starts_with("error: ") && error.contains("large.zarr") && error.contains("memory"),
        "{stderr}"
    );
    assert!(!refused.exists());
}

/// A format that cannot stream: a gzip NRRD whose 51 MiB of voxels do not fit under the cap is
/// refused in one line naming the file before they are allocated (the gzip stream alone could
/// not bound them); without the cap it reads.
#[test]
fn a_gzip_nrrd_larger_than_the_memory_is_refused_in_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let nrrd = dir.path().join("large.nrrd");
    let out = voltf_tests::cli::run(
        voltf_tests::voltf_exe!(),
        &[
            "convert",
            "sample:phantom?size=300",
            "--out",
            nrrd.to_str().unwrap(),
            "--gzip",
        ],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let nrrd = nrrd.to_str().unwrap();
    let out = voltf_tests::cli::run(voltf_tests::voltf_exe!(), &["info", nrrd]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // 58 MiB: less than the voxels and their reserve.
    let out = capped(60_000, &["info", nrrd]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 1, "{stderr}");
    assert!(
        lines[0].starts_with("error: ")
            && lines[0].contains("large.nrrd")
            && lines[0].contains("memory"),
        "{stderr}"
    );
}
