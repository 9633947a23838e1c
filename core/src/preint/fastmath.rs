//! e^{−x} in f32 without a libm call, so that loops over thousands of cells vectorize.
//!
//! Written by hand because no maintained crate offers a portable, inlinable, branch-free exp
//! that LLVM auto-vectorizes; libm's `exp` is an opaque call per element and was most of the
//! table's cost.

/// e^{−x} for x ≥ 0 (negative x is treated as 0; x > 87 gives 0's neighbourhood, 1.6·10⁻³⁸).
///
/// Range reduction x = k·ln 2 + r with |r| ≤ ln 2 / 2 (Cody–Waite split of ln 2), then
/// e^{−r} by its degree-7 Taylor polynomial (truncation < 3·10⁻⁹ relative) and 2^{−k} built in
/// the exponent bits. Relative error below 3·10⁻⁷ over the whole range (tested).
#[inline]
pub(crate) fn exp_neg(x: f32) -> f32 {
    const LN2_HI: f32 = 0.693_145_75;
    const LN2_LO: f32 = 1.428_606_8e-6;
    // Round to nearest by adding and removing 1.5·2²³ (exact for |y| < 2²²), which stays in
    // vector registers where `f32::round` would be a libm call.
    const ROUND: f32 = 12_582_912.0;
    let x = x.clamp(0.0, 87.0);
    let shifted = x * std::f32::consts::LOG2_E + ROUND;
    let k = shifted - ROUND;
    // −x = −k·ln2 − r'  with r' = x − k·ln2 ∈ [−ln2/2, ln2/2]; e^{−x} = 2^{−k}·e^{−r'}.
    let r = -((x - k * LN2_HI) - k * LN2_LO);
    let p = 1.0
        + r * (1.0
            + r * (0.5
                + r * (1.0 / 6.0
                    + r * (1.0 / 24.0
                        + r * (1.0 / 120.0 + r * (1.0 / 720.0 + r * (1.0 / 5040.0)))))));
    // 2^{−k} from the bits of `shifted` = 1.5·2²³ + k (0 ≤ k ≤ 126, exponent field 127 − k):
    // integer lanes, where `k as i32` would add the saturating cast's NaN and range checks.
    let scale = f32::from_bits(0x4B40_007F_u32.wrapping_sub(shifted.to_bits()) << 23);
    p * scale
}

/// ln x for positive, normal, finite x, branch-free so that loops over it vectorize.
///
/// x = m·2^e with m ∈ [√½, √2), then ln m = 2·atanh z = 2(z + z³/3 + z⁵/5 + …) with
/// z = (m − 1)/(m + 1), |z| ≤ 0.1716, summed to z²¹ (truncation below 10⁻¹⁷ relative), plus
/// e·ln 2 in two parts. Relative error about 10⁻¹⁵ (tested); written by hand for the same reason
/// as [`exp_neg`].
#[inline]
pub(crate) fn ln(x: f64) -> f64 {
    const LN2_HI: f64 = 6.931_471_803_691_238e-1;
    const LN2_LO: f64 = 1.908_214_929_270_587_7e-10;
    const MANTISSA: u64 = (1 << 52) - 1;
    let bits = x.to_bits();
    let exponent = ((bits >> 52) & 0x7ff) as i64 - 1023;
    let m = f64::from_bits((bits & MANTISSA) | (1023 << 52));
    // m ∈ [1, 2): halve the upper part so that m ∈ [√½, √2).
    let high = m > std::f64::consts::SQRT_2;
    let m = if high { 0.5 * m } else { m };
    let e = (exponent + i64::from(high)) as f64;
    let z = (m - 1.0) / (m + 1.0);
    let z2 = z * z;
    let mut series = 1.0 / 21.0;
    for k in [19.0, 17.0, 15.0, 13.0, 11.0, 9.0, 7.0, 5.0, 3.0, 1.0] {
        series = series * z2 + 1.0 / k;
    }
    e * LN2_HI + (2.0 * z * series + e * LN2_LO)
}

#[cfg(test)]
#[expect(clippy::float_cmp, reason = "e^0 is exactly 1")]
mod tests {
    use super::*;

    #[test]
    fn matches_libm_to_single_precision() {
        let mut worst: f64 = 0.0;
        let mut x = 0.0f32;
        while x < 87.0 {
            let want = (-f64::from(x)).exp();
            let got = f64::from(exp_neg(x));
            worst = worst.max(((got - want) / want).abs());
            x += 0.000_731;
        }
        assert!(worst < 3e-7, "relative error {worst}");
        assert_eq!(exp_neg(0.0), 1.0);
        assert_eq!(exp_neg(-5.0), 1.0);
        assert!(exp_neg(1e9) < 1e-37);
    }

    #[test]
    fn ln_matches_libm() {
        let mut worst: f64 = 0.0;
        let mut x = 1e-7f64;
        while x < 1e3 {
            let want = x.ln();
            let got = ln(x);
            let err = if want.abs() > 1e-300 {
                ((got - want) / want).abs()
            } else {
                got.abs()
            };
            worst = worst.max(err);
            x *= 1.000_731;
        }
        assert!(worst < 4e-15, "relative error {worst}");
        // Near 1, where ln x ≈ x − 1 must keep its relative accuracy.
        for d in [1e-12f64, 3e-9, 1e-6, -1e-6, -2.5e-4] {
            let x = 1.0 + d;
            let want = x.ln();
            assert!(((ln(x) - want) / want).abs() < 1e-13, "{d}");
        }
        assert_eq!(ln(1.0), 0.0);
    }
}
