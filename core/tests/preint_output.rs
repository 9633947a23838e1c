//! GPU output formats of a pre-integrated table: exact f16 bit patterns and rgba8 rounding for
//! known inputs, the layout kept, and the sizes of every format.

#![allow(
    clippy::unwrap_used,
    clippy::float_cmp,
    reason = "tests: a panic is a failure, and some values are exact by construction"
)]

use voltf_core::preint::output::TableFormat;
use voltf_core::preint::{PreintParams, PreintTable, preintegrate};
use voltf_core::tf::Lut1d;

/// A table holding `values` as its channels, in order (padded with zeros to N·N·4).
fn table_of(size: usize, values: &[f32]) -> PreintTable {
    let mut rgba = vec![[0.0f32; 4]; size * size];
    for (k, &v) in values.iter().enumerate() {
        rgba[k / 4][k % 4] = v;
    }
    PreintTable {
        size,
        params: PreintParams::new(size, [0.0, 1.0], 1.0),
        rgba,
        bleeding_entries: 0,
    }
}

/// `values` through a table's f16 conversion.
fn f16_of(values: &[f32]) -> Vec<u16> {
    let bits = table_of(16, values).to_f16_bits();
    bits[..values.len()].to_vec()
}

/// `values` through a table's rgba8 conversion.
fn rgba8_of(values: &[f32]) -> Vec<u8> {
    let bytes = table_of(16, values).to_rgba8();
    bytes[..values.len()].to_vec()
}

/// The next f32 above / below a positive finite `v`.
fn next_up(v: f32) -> f32 {
    f32::from_bits(v.to_bits() + 1)
}
fn next_down(v: f32) -> f32 {
    f32::from_bits(v.to_bits() - 1)
}

#[test]
fn f16_exact_values() {
    let cases: [(f32, u16); 10] = [
        (0.0, 0x0000),
        (-0.0, 0x8000),
        (0.5, 0x3800),
        (1.0, 0x3C00),
        (-2.0, 0xC000),
        (0.25, 0x3400),
        // 1/3 = 0x3555 (0.333251953…) is nearer than 0x3556 (0.333496…).
        (1.0 / 3.0, 0x3555),
        (2.0 / 3.0, 0x3955),
        (65504.0, 0x7BFF),
        (f32::INFINITY, 0x7C00),
    ];
    let (values, expected): (Vec<f32>, Vec<u16>) = cases.into_iter().unzip();
    assert_eq!(f16_of(&values), expected);
}

#[test]
fn f16_rounds_to_nearest_even() {
    // 1 + 2⁻¹¹ lies halfway between 1 (0x3C00, even) and 1 + 2⁻¹⁰ (0x3C01): ties to even.
    let half_ulp = 2f32.powi(-11);
    assert_eq!(
        f16_of(&[
            1.0 + half_ulp,
            next_up(1.0 + half_ulp),
            1.0 + 3.0 * half_ulp,
            next_down(1.0 + 3.0 * half_ulp),
        ]),
        [0x3C00, 0x3C01, 0x3C02, 0x3C01]
    );
    // The largest half is 65504; 65520 is halfway to the next (infinite) step and rounds to
    // infinity, just below it to 65504.
    assert_eq!(
        f16_of(&[65519.0, next_down(65520.0), 65520.0, 1e6, -1e6]),
        [0x7BFF, 0x7BFF, 0x7C00, 0x7C00, 0xFC00]
    );
}

#[test]
fn f16_subnormals() {
    let tiny = 2f32.powi(-24); // the smallest f16 subnormal
    assert_eq!(
        f16_of(&[
            tiny,
            0.5 * tiny,          // halfway to 0: ties to even, 0
            next_up(0.5 * tiny), // just above halfway: rounds up
            1.5 * tiny,          // halfway between 1 and 2 ulps: even, 2
            2.5 * tiny,          // halfway between 2 and 3: even, 2
            1023.0 * tiny,       // the largest subnormal
            2f32.powi(-14),      // the smallest normal
            0.25 * tiny,
            1e-30,
        ]),
        [
            0x0001, 0x0000, 0x0001, 0x0002, 0x0002, 0x03FF, 0x0400, 0x0000, 0x0000
        ]
    );
}

#[test]
fn f16_nan_stays_nan() {
    let bits = f16_of(&[f32::NAN])[0];
    assert_eq!(bits & 0x7C00, 0x7C00, "exponent all ones");
    assert_ne!(bits & 0x03FF, 0, "non-zero mantissa");
}

#[test]
fn rgba8_exact_values() {
    assert_eq!(
        rgba8_of(&[
            0.0,
            1.0,
            0.5, // 127.5: halves round away from zero
            1.0 / 255.0,
            254.0 / 255.0,
            -0.1,
            1.5,
            f32::NAN,
            f32::INFINITY,
            f32::NEG_INFINITY,
            -0.0,
        ]),
        [0, 255, 128, 1, 254, 0, 255, 0, 255, 0, 0]
    );
}

#[test]
fn rgba8_rounding_boundaries() {
    // Around every boundary (k + ½)/255: the f32 just below rounds to k, just above to k + 1
    // (none of these boundaries but 127.5/255 = 0.5 is an f32).
    let mut below = Vec::new();
    let mut above = Vec::new();
    for k in 0..255u16 {
        let boundary = (f64::from(k) + 0.5) / 255.0;
        let near = boundary as f32;
        // At an exact half (only 0.5) the f32 itself rounds up, like those above.
        let (lo, hi) = if f64::from(near) < boundary {
            (near, next_up(near))
        } else {
            (next_down(near), near)
        };
        assert!(f64::from(lo) < boundary && f64::from(hi) >= boundary);
        below.push(lo);
        above.push(hi);
    }
    let expect_below: Vec<u8> = (0..255u8).collect();
    let expect_above: Vec<u8> = (1..=255u8).collect();
    assert_eq!(rgba8_of(&below), expect_below);
    assert_eq!(rgba8_of(&above), expect_above);
}

/// A real table: a ramp TF with a peak, so that every entry differs.
fn computed_table(size: usize) -> PreintTable {
    let n = 64;
    let rgba = (0..n)
        .map(|k| {
            let x = (k as f32 + 0.5) / n as f32;
            [x, 1.0 - x, (x * 7.0).sin().abs(), 0.2 + 0.6 * x * x]
        })
        .collect();
    let lut = Lut1d {
        range: [0.0, 1.0],
        rgba,
    };
    preintegrate(&lut, &[], &PreintParams::new(size, [0.0, 1.0], 0.5)).unwrap()
}

#[test]
fn layout_is_preserved_in_every_format() {
    let t = computed_table(64);
    let n = t.size;
    let f16 = t.to_f16_bits();
    let rgba8 = t.to_rgba8();
    let enc16 = t.encode(TableFormat::F16);
    let enc8 = t.encode(TableFormat::Rgba8);
    let enc32 = t.encode(TableFormat::F32);
    assert_eq!(enc32, t.to_f32_le_bytes());
    assert_eq!(enc8, rgba8);
    for j in 0..n {
        for i in 0..n {
            let entry = t.at(i, j);
            let k = j * n + i;
            for c in 0..4 {
                let v = entry[c];
                let bits = half::f16::from_f32(v).to_bits();
                assert_eq!(f16[4 * k + c], bits);
                assert_eq!(
                    u16::from_le_bytes([enc16[8 * k + 2 * c], enc16[8 * k + 2 * c + 1]]),
                    bits
                );
                assert_eq!(
                    rgba8[4 * k + c],
                    (f64::from(v.clamp(0.0, 1.0)) * 255.0).round() as u8
                );
                let off = 16 * k + 4 * c;
                assert_eq!(
                    f32::from_le_bytes(enc32[off..off + 4].try_into().unwrap()).to_bits(),
                    v.to_bits()
                );
            }
            // Decoded f16 is within half an ulp (relative 2⁻¹¹) of the f32 value.
            for c in 0..4 {
                let back = half::f16::from_bits(f16[4 * k + c]).to_f32();
                let v = entry[c];
                assert!(
                    (back - v).abs() <= v.abs() * 2f32.powi(-11) + 2f32.powi(-25),
                    "({i}, {j}) channel {c}: {v} → {back}"
                );
            }
        }
    }
    // Not all the same: the layout test means something.
    assert_ne!(t.at(1, 0), t.at(0, 1));
}

#[test]
fn sizes_of_every_format() {
    for size in [64, 100, 256, 1024] {
        let t = table_of(size, &[0.5, 0.25]);
        assert_eq!(t.to_f16_bits().len(), size * size * 4);
        assert_eq!(t.to_rgba8().len(), size * size * 4);
        for format in TableFormat::ALL {
            let len = t.encode(format).len();
            assert_eq!(len, size * size * 4 * format.bytes_per_channel());
            assert_eq!(len, size * size * format.bytes_per_entry());
        }
        // The padding and the last entry are converted too (no chunk left out).
        let last = t.encode(TableFormat::Rgba8);
        assert_eq!(&last[..4], &[128, 64, 0, 0]);
        assert!(last[4..].iter().all(|&b| b == 0));
    }
    // The largest table: only the lengths and the ends (256 MiB of f32 is avoided).
    let mut t = table_of(4096, &[]);
    let end = t.rgba.len() - 1;
    t.rgba[end] = [1.0, 0.5, 0.0, 1.0];
    let f16 = t.to_f16_bits();
    assert_eq!(f16.len(), 4096 * 4096 * 4);
    assert_eq!(f16[f16.len() - 4..], [0x3C00, 0x3800, 0, 0x3C00]);
    let rgba8 = t.encode(TableFormat::Rgba8);
    assert_eq!(rgba8.len(), 4096 * 4096 * 4);
    assert_eq!(rgba8[rgba8.len() - 4..], [255, 128, 0, 255]);
}

#[test]
fn format_names() {
    assert_eq!(
        TableFormat::ALL.map(TableFormat::bytes_per_entry),
        [16, 8, 4]
    );
    for format in TableFormat::ALL {
        assert_eq!(TableFormat::from_name(format.name()), Some(format));
        assert_eq!(format.to_string(), format.name());
    }
    assert_eq!(TableFormat::from_name("f16"), Some(TableFormat::F16));
    assert_eq!(TableFormat::from_name("rgba8"), Some(TableFormat::Rgba8));
    assert_eq!(TableFormat::from_name("f32"), Some(TableFormat::F32));
    assert_eq!(TableFormat::from_name("F16"), None);
    assert_eq!(TableFormat::from_name("u8"), None);
}
