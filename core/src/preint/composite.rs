//! The over operator on premultiplied RGBA and sliding-window compositing without inverses.

/// Premultiplied RGBA: colour already multiplied by opacity.
pub(crate) type Px = [f32; 4];

/// Transparent black, the identity of [`over`].
pub(crate) const CLEAR: Px = [0.0; 4];

/// `front` over `back` (front-to-back compositing, §2.3 of the report): every channel, alpha
/// included, is front + (1 − α_front)·back.
#[inline]
pub(crate) fn over(front: Px, back: Px) -> Px {
    let t = 1.0 - front[3];
    [
        front[0] + t * back[0],
        front[1] + t * back[1],
        front[2] + t * back[2],
        front[3] + t * back[3],
    ]
}

/// Scratch buffers for [`sliding_windows`], reused across diagonals.
#[derive(Default)]
pub(crate) struct WindowScratch {
    suffix: Vec<(Px, Px)>,
    prefix: Vec<(Px, Px)>,
}

/// Every window of `window` consecutive items, composited, for two sequences at once:
/// `out_forward[i]` = forward[i] over forward[i+1] over … over forward[i+window−1], and
/// `out_backward[i]` = backward[i+window−1] over … over backward[i] (the same window, the
/// opposite order).
///
/// The van Herk / Gil–Werman scheme: the sequence is cut into chunks of `window` items; within
/// each chunk, suffix composites run right to left and prefix composites left to right; a
/// window is one chunk's suffix followed by the next chunk's prefix. Three [`over`]s per item
/// for any window size, and no inverse of the over operator (dividing by 1 − α, unstable as
/// α → 1) anywhere: each output is a composite of at most 2·window items done in sequence, so
/// its rounding error is that of plain front-to-back compositing, about window·2⁻²⁴ in f32.
/// Both sequences go through the same loops so that their two dependency chains overlap.
/// Compiled for AVX-512 and AVX2 as well, picked at run time.
#[multiversion::multiversion(targets(
    "x86_64+avx512f+avx512bw+avx512vl+avx2+fma",
    "x86_64+avx2+fma",
))]
pub(crate) fn sliding_windows(
    forward: &[Px],
    backward: &[Px],
    window: usize,
    scratch: &mut WindowScratch,
    out_forward: &mut Vec<Px>,
    out_backward: &mut Vec<Px>,
) {
    out_forward.clear();
    out_backward.clear();
    let len = forward.len();
    debug_assert_eq!(len, backward.len());
    if window == 0 || window > len {
        return;
    }
    if window == 1 {
        out_forward.extend_from_slice(forward);
        out_backward.extend_from_slice(backward);
        return;
    }
    let WindowScratch { suffix, prefix } = scratch;
    // Every element is written before it is read: grow, never clear.
    if suffix.len() < len {
        suffix.resize(len, (CLEAR, CLEAR));
        prefix.resize(len, (CLEAR, CLEAR));
    }
    for start in (0..len).step_by(window) {
        let end = (start + window).min(len);
        // Four independent dependency chains per step — forward and backward suffixes (right
        // to left) and prefixes (left to right) — so the CPU overlaps their latencies.
        // CLEAR is the identity of `over`, so the first step needs no special case.
        let (mut suf_f, mut suf_b, mut pre_f, mut pre_b) = (CLEAR, CLEAR, CLEAR, CLEAR);
        for s in 0..end - start {
            let (r, l) = (end - 1 - s, start + s);
            suf_f = over(forward[r], suf_f);
            suf_b = over(suf_b, backward[r]);
            pre_f = over(pre_f, forward[l]);
            pre_b = over(backward[l], pre_b);
            suffix[r] = (suf_f, suf_b);
            prefix[l] = (pre_f, pre_b);
        }
    }
    let count = len - window + 1;
    out_forward.resize(count, CLEAR);
    out_backward.resize(count, CLEAR);
    for start in (0..count).step_by(window) {
        let end = (start + window).min(count);
        out_forward[start] = suffix[start].0;
        out_backward[start] = suffix[start].1;
        let outs = out_forward[start + 1..end]
            .iter_mut()
            .zip(&mut out_backward[start + 1..end]);
        let ins = suffix[start + 1..end]
            .iter()
            .zip(&prefix[start + window..end + window - 1]);
        for ((of, ob), (s, p)) in outs.zip(ins) {
            *of = over(s.0, p.0);
            *ob = over(p.1, s.1);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn naive(items: &[Px], reversed: bool) -> Px {
        let mut acc = CLEAR;
        if reversed {
            for &x in items.iter().rev() {
                acc = over(acc, x);
            }
        } else {
            for &x in items {
                acc = over(acc, x);
            }
        }
        acc
    }

    #[test]
    fn windows_match_naive_compositing() {
        let items: Vec<Px> = (0..23)
            .map(|k| {
                let a = ((k * 37 % 11) as f32) / 11.0;
                [a * 0.3, a * 0.5, a * 0.9, a]
            })
            .collect();
        let other: Vec<Px> = items.iter().rev().copied().collect();
        let (mut out_f, mut out_b) = (Vec::new(), Vec::new());
        let mut scratch = WindowScratch::default();
        for window in 1..=23 {
            sliding_windows(&items, &other, window, &mut scratch, &mut out_f, &mut out_b);
            assert_eq!(out_f.len(), items.len() - window + 1);
            assert_eq!(out_b.len(), items.len() - window + 1);
            for i in 0..out_f.len() {
                let want_f = naive(&items[i..i + window], false);
                let want_b = naive(&other[i..i + window], true);
                for c in 0..4 {
                    assert!((out_f[i][c] - want_f[c]).abs() < 1e-5, "{window} {i}");
                    assert!((out_b[i][c] - want_b[c]).abs() < 1e-5, "{window} {i}");
                }
            }
        }
    }
}
