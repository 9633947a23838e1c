//! A table as a picture to look at: straight-alpha RGBA8 with the front scalar on x (left to
//! right) and the back scalar on y (j = 0 the bottom row, like a plot), as `voltf preintegrate`
//! writes its PNG and the workbench shows it.

use super::PreintTable;

/// The pixels (RGBA8, rows from the top): pixel (x, y) is entry (x, N − 1 − y), with straight
/// alpha.
pub fn straight_rgba8_rows(table: &PreintTable) -> Vec<u8> {
    let n = table.size;
    let mut pixels = Vec::with_capacity(n * n * 4);
    for y in 0..n {
        let j = n - 1 - y;
        for i in 0..n {
            pixels.extend(straight_rgba8(table.at(i, j)));
        }
    }
    pixels
}

/// One premultiplied entry as straight-alpha RGBA8: C/α clamped to [0, 1] (0 where α = 0), and
/// α, each rounded to the nearest of 256 levels.
pub fn straight_rgba8(rgba: [f32; 4]) -> [u8; 4] {
    let alpha = rgba[3].clamp(0.0, 1.0);
    let level = |v: f32| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
    let colour = |c: f32| if alpha > 0.0 { level(c / alpha) } else { 0 };
    [
        colour(rgba[0]),
        colour(rgba[1]),
        colour(rgba[2]),
        level(alpha),
    ]
}
