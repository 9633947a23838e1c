//! The over operator on premultiplied RGBA and sliding-window compositing without inverses.

/// Premultiplied RGBA: colour already multiplied by opacity.
pub(crate) type Rgba = [f64; 4];

/// Transparent black, the identity of [`over`].
pub(crate) const CLEAR: Rgba = [0.0; 4];

/// `front` over `back` (front-to-back compositing, §2.3 of the report): every channel, alpha
/// included, is front + (1 − α_front)·back.
#[inline]
pub(crate) fn over(front: Rgba, back: Rgba) -> Rgba {
    let t = 1.0 - front[3];
    [
        front[0] + t * back[0],
        front[1] + t * back[1],
        front[2] + t * back[2],
        front[3] + t * back[3],
    ]
}

/// Every window of `window` consecutive `items`, composited: `out[i]` is
/// items[i] over items[i+1] over … over items[i+window−1] (`reversed` = false), or the same
/// items in the opposite order, items[i+window−1] over … over items[i] (`reversed` = true).
///
/// The van Herk / Gil–Werman scheme: the sequence is cut into chunks of `window` items; within
/// each chunk, suffix composites run right to left and prefix composites left to right; a
/// window is one chunk's suffix followed by the next chunk's prefix. Three [`over`]s per item
/// for any window size, and no inverse of the over operator (dividing by 1 − α, unstable as
/// α → 1) anywhere: each output is a composite of at most 2·window items done in sequence, so
/// its rounding error is that of plain front-to-back compositing.
pub(crate) fn sliding_windows(items: &[Rgba], window: usize, reversed: bool, out: &mut Vec<Rgba>) {
    out.clear();
    let len = items.len();
    if window == 0 || window > len {
        return;
    }
    if window == 1 {
        out.extend_from_slice(items);
        return;
    }
    // `op(a, b)` composites a then b in sequence order.
    let op = |a: Rgba, b: Rgba| if reversed { over(b, a) } else { over(a, b) };
    let mut suffix = vec![CLEAR; len];
    let mut prefix = vec![CLEAR; len];
    for start in (0..len).step_by(window) {
        let end = (start + window).min(len);
        suffix[end - 1] = items[end - 1];
        for t in (start..end - 1).rev() {
            suffix[t] = op(items[t], suffix[t + 1]);
        }
        prefix[start] = items[start];
        for t in start + 1..end {
            prefix[t] = op(prefix[t - 1], items[t]);
        }
    }
    out.extend((0..=len - window).map(|i| {
        if i % window == 0 {
            suffix[i]
        } else {
            op(suffix[i], prefix[i + window - 1])
        }
    }));
}

#[cfg(test)]
mod tests {
    use super::*;

    fn naive(items: &[Rgba], reversed: bool) -> Rgba {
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
        let items: Vec<Rgba> = (0..23)
            .map(|k| {
                let a = ((k * 37 % 11) as f64) / 11.0;
                [a * 0.3, a * 0.5, a * 0.9, a]
            })
            .collect();
        let mut out = Vec::new();
        for window in 1..=23 {
            for reversed in [false, true] {
                sliding_windows(&items, window, reversed, &mut out);
                assert_eq!(out.len(), items.len() - window + 1);
                for (i, got) in out.iter().enumerate() {
                    let want = naive(&items[i..i + window], reversed);
                    for c in 0..4 {
                        assert!((got[c] - want[c]).abs() < 1e-12, "{window} {reversed} {i}");
                    }
                }
            }
        }
    }
}
