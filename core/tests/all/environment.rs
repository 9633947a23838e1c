//! Environment maps read from files written outside voltf (`tests/data/environment/
//! make_environments.py`, Python's standard library) and refused in one line when they are
//! not maps; the built-ins pre-filtered.

#![allow(clippy::unwrap_used, reason = "test code: a panic is a failure")]

use std::path::PathBuf;

use voltf_core::environment::{EnvironmentSource, Prefiltered, read::read};

fn data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../tests/data/environment")
        .join(name)
}

#[test]
#[expect(
    clippy::float_cmp,
    reason = "0 and 255 decode to exactly 0 and 1 through the sRGB curve"
)]
fn a_png_reads_as_linear_radiance_row_by_row_from_the_top() {
    let map = read(&data("blue-over-red.png")).unwrap();
    assert_eq!((map.width(), map.height()), (64, 32));
    for y in 0..32 {
        for x in 0..64 {
            let want = if y < 16 {
                [0.0, 0.0, 1.0]
            } else {
                [1.0, 0.0, 0.0]
            };
            assert_eq!(map.texel(x, y), want, "({x}, {y})");
        }
    }
}

#[test]
fn a_radiance_file_reads_its_rgbe_values() {
    let map = read(&data("ramp.hdr")).unwrap();
    assert_eq!((map.width(), map.height()), (32, 16));
    for y in 0..16 {
        for x in 0..32 {
            let t = map.texel(x, y);
            let want = [(x + 1) as f32 / 16.0, (y + 1) as f32 / 8.0, 2.0];
            for c in 0..3 {
                // Within half a mantissa step (decoders differ on the half).
                assert!(
                    (t[c] - want[c]).abs() <= 0.5 / 64.0 + 1e-6,
                    "({x}, {y}): {t:?}"
                );
            }
        }
    }
}

#[test]
fn files_that_are_not_maps_are_refused_in_one_line_naming_them() {
    let dir = tempfile::tempdir().unwrap();
    let png = std::fs::read(data("blue-over-red.png")).unwrap();
    let cases: Vec<(&str, Vec<u8>, &str)> = vec![
        ("text.png", b"not an image at all".to_vec(), "bad header"),
        (
            "notes.txt",
            b"not an image at all".to_vec(),
            "not a Radiance .hdr or PNG",
        ),
        (
            "photo.jpg",
            vec![0xFF, 0xD8, 0xFF, 0xE0, 0, 16],
            "not a Radiance .hdr or PNG",
        ),
        ("truncated.png", png[..60].to_vec(), ""),
        (
            "huge.png",
            {
                // The header claims 8192 × 4096 texels; the file has about 100 bytes.
                let mut bytes = png.clone();
                bytes[16..20].copy_from_slice(&8192u32.to_be_bytes());
                bytes[20..24].copy_from_slice(&4096u32.to_be_bytes());
                fix_header_crc(&mut bytes);
                bytes
            },
            "more than its",
        ),
        (
            "wide.png",
            {
                let mut bytes = png.clone();
                bytes[16..20].copy_from_slice(&40000u32.to_be_bytes());
                fix_header_crc(&mut bytes);
                bytes
            },
            "an environment map has",
        ),
        (
            "empty.hdr",
            b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 4 +X 8\n".to_vec(),
            "",
        ),
    ];
    for (name, bytes, says) in cases {
        let path = dir.path().join(name);
        std::fs::write(&path, bytes).unwrap();
        let message = read(&path).unwrap_err().to_string();
        assert!(
            message.starts_with(&path.display().to_string()),
            "{message}"
        );
        assert!(message.contains(says), "{name}: {message}");
        assert!(!message.contains('\n'), "{name}: {message}");
    }
    let missing = dir.path().join("missing.hdr");
    assert!(
        read(&missing)
            .unwrap_err()
            .to_string()
            .contains("cannot read")
    );
}

/// Rewrites the CRC of a PNG's IHDR chunk (bytes 12–28: type and data) after an edit.
fn fix_header_crc(png: &mut [u8]) {
    let mut crc = flate2::Crc::new();
    crc.update(&png[12..29]);
    png[29..33].copy_from_slice(&crc.sum().to_be_bytes());
}

#[test]
fn sources_name_built_ins_or_files() {
    assert_eq!(EnvironmentSource::parse("sky").text(), "sky");
    let file = EnvironmentSource::parse("maps/hall.hdr");
    assert!(matches!(file, EnvironmentSource::File(_)));
    assert_eq!(file.text(), "maps/hall.hdr");
    // Every built-in pre-filters to finite, non-negative layers.
    for name in ["studio", "sky"] {
        let p = Prefiltered::new(&EnvironmentSource::parse(name).map().unwrap());
        for k in 0..p.layer_count() {
            assert!(
                p.layer(k)
                    .iter()
                    .flatten()
                    .all(|c| c.is_finite() && *c >= 0.0)
            );
        }
    }
}
