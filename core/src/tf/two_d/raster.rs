//! Rasterization of the 2D TF into a W × H RGBA table sampled at texel centres.

use rayon::prelude::*;

use super::coverage::{Accumulator, Prepared, edge_weight};
use super::domain::Domain2d;
use super::domain::texel_coordinate;
use super::widget::Tf2d;

/// A rasterized 2D TF: `width` × `height` non-premultiplied RGBA entries, row-major, one row
/// per gradient-magnitude bin with row 0 at the lowest gradient. Entry (i, j) is the TF at the
/// texel centre [`Domain2d::texel_center`]`(i, j, width, height)`.
#[derive(Clone, Debug, PartialEq)]
pub struct Table2d {
    /// The plane the table spans.
    pub domain: Domain2d,
    /// Entries along the value axis.
    pub width: usize,
    /// Entries along the gradient-magnitude axis.
    pub height: usize,
    /// `width * height` entries, index `j * width + i`.
    pub rgba: Vec<[f32; 4]>,
}

impl Table2d {
    /// Entry (i, j): column i (value), row j (gradient magnitude); `None` outside the table.
    pub fn get(&self, i: usize, j: usize) -> Option<[f32; 4]> {
        if i < self.width && j < self.height {
            self.rgba.get(j * self.width + i).copied()
        } else {
            None
        }
    }

    /// The table as tightly packed 8-bit RGBA (4 bytes per entry, same order), each channel
    /// round(255 · clamp(x, 0, 1)), ready for an `Rgba8Unorm` texture upload.
    pub fn to_rgba8(&self) -> Vec<u8> {
        // A flat slice iterator has an exact length, so this allocates once and vectorizes;
        // x + 0.5 truncated is round() for non-negative x, and NaN clamps to NaN and casts to 0.
        self.rgba
            .as_flattened()
            .iter()
            .map(|&x| (x.clamp(0.0, 1.0) * 255.0 + 0.5) as u8)
            .collect()
    }
}

/// The texels `k` of `n` over `range` whose centres may fall inside `[lo, hi]`, widened by one
/// texel on each side so that rounding in the centre formula can never drop a covered texel
/// (the extra texels evaluate to weight 0). The whole axis where the range is degenerate.
fn texel_span(range: [f64; 2], bounds: [f64; 2], n: usize) -> (usize, usize) {
    let extent = range[1] - range[0];
    let n_f = n as f64;
    let first = ((bounds[0] - range[0]) / extent * n_f - 0.5).floor() - 1.0;
    let last = ((bounds[1] - range[0]) / extent * n_f - 0.5).ceil() + 2.0;
    if !(extent > 0.0 && first.is_finite() && last.is_finite()) {
        return (0, n);
    }
    // Casting after clamping into [0, n] is exact: both are whole numbers within usize.
    let first = first.clamp(0.0, n_f) as usize;
    (first, (last.clamp(0.0, n_f) as usize).max(first))
}

/// One widget ready for the rasterizer's inner loop.
struct Job {
    shape: Prepared,
    opacity: f64,
    softness: f64,
    color: [f64; 3],
    columns: (usize, usize),
    rows: (usize, usize),
}

impl Tf2d {
    /// Rasterizes the TF into a `width` × `height` table over `domain` (see [`Table2d`] for the
    /// layout). Each widget is evaluated only over the texels of its bounding box, rows in
    /// parallel; every entry equals [`Tf2d::rgba_at`] at its texel centre, rounded to f32.
    pub fn rasterize(&self, domain: &Domain2d, width: usize, height: usize) -> Table2d {
        let mut rgba = vec![[0.0_f32; 4]; width * height];
        if width == 0 || height == 0 {
            return Table2d {
                domain: *domain,
                width,
                height,
                rgba,
            };
        }
        let jobs: Vec<Job> = self
            .widgets
            .iter()
            // A widget of zero opacity adds exactly nothing to either sum.
            .filter(|w| w.opacity != 0.0)
            .map(|w| {
                let b = w.bounds(domain);
                Job {
                    shape: Prepared::new(&w.shape, domain, true),
                    opacity: w.opacity,
                    softness: w.softness,
                    color: w.color,
                    columns: texel_span(domain.value, b[0], width),
                    rows: texel_span(domain.gradient, b[1], height),
                }
            })
            .collect();
        let values: Vec<f64> = (0..width)
            .map(|i| texel_coordinate(domain.value, i, width))
            .collect();
        rgba.par_chunks_mut(width)
            .enumerate()
            .with_min_len(8)
            .for_each_init(
                || vec![Accumulator::default(); width],
                |acc, (j, row)| {
                    let g = texel_coordinate(domain.gradient, j, height);
                    acc.fill(Accumulator::default());
                    for job in &jobs {
                        if !(job.rows.0..job.rows.1).contains(&j) {
                            continue;
                        }
                        let (i0, i1) = job.columns;
                        let acc = &mut acc[i0..i1];
                        job.shape.for_each_in_row(g, &values[i0..i1], |i, d| {
                            acc[i].add(job.opacity * edge_weight(d, job.softness), job.color);
                        });
                    }
                    for (out, a) in row.iter_mut().zip(acc.iter()) {
                        *out = a.finish().map(|x| x as f32);
                    }
                },
            );
        Table2d {
            domain: *domain,
            width,
            height,
            rgba,
        }
    }
}
