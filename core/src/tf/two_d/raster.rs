//! Rasterization of the 2D TF into a W × H RGBA table sampled at texel centres, or into D such
//! layers over the third axis (Kniss's 3D TF) when its widgets carry windows.

use rayon::prelude::*;

use super::axes::Axis;
use super::coverage::{Accumulator, Prepared, edge_weight};
use super::domain::Domain2d;
use super::domain::texel_coordinate;
use super::widget::Tf2d;

/// A rasterized 2D TF: `depth` layers of `width` × `height` non-premultiplied RGBA entries,
/// row-major, one row per bin of the vertical axis with row 0 at its low end, layer 0 at the
/// third axis's low end. Entry (i, j, k) is the TF at the texel centre
/// [`Domain2d::texel_center`]`(i, j, width, height)` and third-axis value
/// `third_range[0] + (third_range[1] − third_range[0])(k + ½)/depth`; a TF without windows
/// is one layer.
#[derive(Clone, Debug, PartialEq)]
pub struct Table2d {
    /// The plane the table spans.
    pub domain: Domain2d,
    /// Entries along the value axis.
    pub width: usize,
    /// Entries along the vertical axis.
    pub height: usize,
    /// Layers along the third axis (1 without one).
    pub depth: usize,
    /// The third axis's [lo, hi] the layers span ([0, 1] without one).
    pub third_range: [f64; 2],
    /// What the vertical axis measures (the TF's [`Tf2d::axis`]).
    pub axis: Axis,
    /// What the layers' axis measures (the TF's [`Tf2d::third`] when it was rasterized in
    /// layers, else `None`).
    pub third: Option<Axis>,
    /// `width * height * depth` entries, index `(k * height + j) * width + i`: the layers stacked
    /// as one `width` × `height · depth` image.
    pub rgba: Vec<[f32; 4]>,
}

impl Table2d {
    /// Entry (i, j) of layer 0: column i (value), row j (vertical axis); `None` outside.
    pub fn get(&self, i: usize, j: usize) -> Option<[f32; 4]> {
        self.get_3d(i, j, 0)
    }

    /// Entry (i, j) of layer k; `None` outside the table.
    pub fn get_3d(&self, i: usize, j: usize, k: usize) -> Option<[f32; 4]> {
        if i < self.width && j < self.height && k < self.depth {
            self.rgba
                .get((k * self.height + j) * self.width + i)
                .copied()
        } else {
            None
        }
    }

    /// The third-axis value of layer k's centre.
    pub fn layer_center(&self, k: usize) -> f64 {
        texel_coordinate(self.third_range, k, self.depth)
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
    softness: f64,
    color: [f64; 3],
    columns: (usize, usize),
    rows: (usize, usize),
    /// The widget's opacity times its window's weight at each layer's centre.
    opacity_per_layer: Vec<f64>,
}

impl Tf2d {
    /// Rasterizes the TF into a `width` × `height` table over `domain` (see [`Table2d`] for the
    /// layout), third-axis windows not applied. Each widget is evaluated only over the texels
    /// of its bounding box, rows in parallel; every entry equals [`Tf2d::rgba_at`] at its
    /// texel centre, rounded to f32.
    pub fn rasterize(&self, domain: &Domain2d, width: usize, height: usize) -> Table2d {
        self.rasterize_layers(domain, None, width, height, 1)
    }

    /// Rasterizes the TF into `depth` layers over the third axis's `third_range`: entry
    /// (i, j, k) equals [`Tf2d::rgba_at_3d`] at its texel centre and layer centre, rounded to f32.
    pub fn rasterize_3d(
        &self,
        domain: &Domain2d,
        third_range: [f64; 2],
        width: usize,
        height: usize,
        depth: usize,
    ) -> Table2d {
        self.rasterize_layers(domain, Some(third_range), width, height, depth)
    }

    fn rasterize_layers(
        &self,
        domain: &Domain2d,
        third_range: Option<[f64; 2]>,
        width: usize,
        height: usize,
        depth: usize,
    ) -> Table2d {
        let depth = depth.max(1);
        let range = third_range.unwrap_or([0.0, 1.0]);
        let mut rgba = vec![[0.0_f32; 4]; width * height * depth];
        let windows = third_range.is_some() && self.third.is_some();
        let table = |rgba| Table2d {
            domain: *domain,
            width,
            height,
            depth,
            third_range: range,
            axis: self.axis,
            third: if windows { self.third } else { None },
            rgba,
        };
        if width == 0 || height == 0 {
            return table(rgba);
        }
        let jobs: Vec<Job> = self
            .widgets
            .iter()
            .map(|w| {
                let b = w.bounds(domain);
                let opacity_per_layer = (0..depth)
                    .map(|k| match (windows, w.window) {
                        (true, Some(window)) => {
                            w.opacity * window.weight(texel_coordinate(range, k, depth))
                        }
                        _ => w.opacity,
                    })
                    .collect();
                Job {
                    shape: Prepared::new(&w.shape, domain, true),
                    softness: w.softness,
                    color: w.color,
                    columns: texel_span(domain.value, b[0], width),
                    rows: texel_span(domain.gradient, b[1], height),
                    opacity_per_layer,
                }
            })
            // A widget of zero opacity adds exactly nothing to either sum.
            .filter(|job| job.opacity_per_layer.iter().any(|&a| a != 0.0))
            .collect();
        let values: Vec<f64> = (0..width)
            .map(|i| texel_coordinate(domain.value, i, width))
            .collect();
        rgba.par_chunks_mut(width)
            .enumerate()
            .with_min_len(8)
            .for_each_init(
                || vec![Accumulator::default(); width],
                |acc, (row_index, row)| {
                    let (k, j) = (row_index / height, row_index % height);
                    let g = texel_coordinate(domain.gradient, j, height);
                    acc.fill(Accumulator::default());
                    for job in &jobs {
                        let opacity = job.opacity_per_layer[k];
                        if opacity == 0.0 || !(job.rows.0..job.rows.1).contains(&j) {
                            continue;
                        }
                        let (i0, i1) = job.columns;
                        let acc = &mut acc[i0..i1];
                        job.shape.for_each_in_row(g, &values[i0..i1], |i, d| {
                            acc[i].add(opacity * edge_weight(d, job.softness), job.color);
                        });
                    }
                    for (out, a) in row.iter_mut().zip(acc.iter()) {
                        *out = a.finish().map(|x| x as f32);
                    }
                },
            );
        table(rgba)
    }
}
