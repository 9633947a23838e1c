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
}
