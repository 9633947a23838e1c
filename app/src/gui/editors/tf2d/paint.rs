//! Drawing the 2D editor: the log-scaled histogram and the rasterized 2D TF as textures, the
//! widgets' outlines and the selected widget's handles, all as core computes them.

use egui::{Color32, ColorImage, Shape, Stroke, TextureHandle, TextureOptions, pos2, vec2};
use voltf_core::histogram::{Histogram2d, log_normalized};
use voltf_core::tf::Tf2d;
use voltf_core::tf::two_d::{Domain2d, HandleKind};

use super::transform::PlotTransform2d;

/// Resolution of the TF overlay (value × |∇| entries).
const OVERLAY_SIZE: [usize; 2] = [192, 96];

/// Sides an ellipse outline is drawn with.
const ELLIPSE_SEGMENTS: usize = 64;

/// What the overlay was drawn for: the TF's version (generation, channel) and the domain's bits.
type OverlayKey = ((u64, Option<usize>), [u64; 4]);

/// The textures of the 2D plot, re-made only when what they show changes.
#[derive(Default)]
pub struct Tf2dTextures {
    histogram: Option<(HistogramKey, TextureHandle)>,
    overlay: Option<(OverlayKey, TextureHandle)>,
}

#[derive(Clone, Copy, Debug, PartialEq)]
struct HistogramKey {
    bins: [usize; 2],
    total: u64,
    value_range: [f64; 2],
    gradient_range: [f64; 2],
}

/// The histogram as a grey image, log(1 + count) normalized, |∇| increasing upwards.
pub fn histogram_image(histogram: &Histogram2d) -> ColorImage {
    let (nv, ng) = (histogram.value_bins, histogram.gradient_bins);
    let levels = log_normalized(&histogram.counts);
    let mut pixels = Vec::with_capacity(nv * ng);
    for g in (0..ng).rev() {
        for v in 0..nv {
            // Row g of the counts is gradient bin g (see Histogram2d::count).
            let level = levels.get(g * nv + v).copied().unwrap_or(0.0);
            pixels.push(Color32::from_gray(
                (level.clamp(0.0, 1.0) * 235.0).round() as u8
            ));
        }
    }
    ColorImage::new([nv, ng], pixels)
}

/// The 2D TF rasterized by core over `domain`, as an image to draw over the histogram:
/// colour with the TF's opacity as alpha, |∇| increasing upwards.
pub fn overlay_image(tf: &Tf2d, domain: &Domain2d) -> ColorImage {
    let [w, h] = OVERLAY_SIZE;
    let table = tf.rasterize(domain, w, h);
    let mut pixels = Vec::with_capacity(w * h);
    for j in (0..h).rev() {
        for i in 0..w {
            let [r, g, b, a] = table.get(i, j).unwrap_or_default();
            let byte = |x: f32| (x.clamp(0.0, 1.0) * 255.0).round() as u8;
            pixels.push(Color32::from_rgba_unmultiplied(
                byte(r),
                byte(g),
                byte(b),
                byte(a),
            ));
        }
    }
    ColorImage::new([w, h], pixels)
}

/// Draws the plot: histogram, TF overlay, outlines, and handles of the `selected` widget.
/// `relative`: the preset's positions are fractions of its domain; `tf_key` names the TF's
/// version (the document's generation and the channel it belongs to).
#[allow(
    clippy::too_many_arguments,
    reason = "one call site passes each part of the plot it draws"
)]
pub fn plot_ui(
    ui: &egui::Ui,
    t: &PlotTransform2d,
    tf: &Tf2d,
    relative: bool,
    tf_key: (u64, Option<usize>),
    histogram: &Histogram2d,
    selected: Option<usize>,
    textures: &mut Tf2dTextures,
) {
    let ctx = ui.ctx().clone();
    let key = HistogramKey {
        bins: [histogram.value_bins, histogram.gradient_bins],
        total: histogram.total(),
        value_range: histogram.value_range,
        gradient_range: histogram.gradient_range,
    };
    if textures.histogram.as_ref().is_none_or(|(k, _)| *k != key) {
        let image = histogram_image(histogram);
        textures.histogram = Some((
            key,
            ctx.load_texture("tf2d_histogram", image, TextureOptions::NEAREST),
        ));
    }
    let domain_bits = [
        t.domain.value[0].to_bits(),
        t.domain.value[1].to_bits(),
        t.domain.gradient[0].to_bits(),
        t.domain.gradient[1].to_bits(),
    ];
    let overlay_key = (tf_key, domain_bits);
    if textures
        .overlay
        .as_ref()
        .is_none_or(|(k, _)| *k != overlay_key)
    {
        let image = overlay_image(tf, &t.domain);
        textures.overlay = Some((
            overlay_key,
            ctx.load_texture("tf2d_overlay", image, TextureOptions::LINEAR),
        ));
    }
    let painter = ui.painter_at(t.rect);
    painter.rect_filled(t.rect, 0.0, Color32::BLACK);
    let uv = egui::Rect::from_min_max(pos2(0.0, 0.0), pos2(1.0, 1.0));
    // The histogram spans its own value range, which may differ from the preset's domain.
    if let Some((_, texture)) = &textures.histogram {
        let lo = t.screen([histogram.value_range[0], histogram.gradient_range[1]]);
        let hi = t.screen([histogram.value_range[1], histogram.gradient_range[0]]);
        // A relative preset's plane is the unit interval over the histogram's whole range.
        let rect = if relative {
            t.rect
        } else {
            egui::Rect::from_two_pos(lo, hi)
        };
        painter.image(texture.id(), rect, uv, Color32::WHITE);
    }
    if let Some((_, texture)) = &textures.overlay {
        painter.image(texture.id(), t.rect, uv, Color32::WHITE);
    }
    for (k, widget) in tf.widgets.iter().enumerate() {
        let outline: Vec<egui::Pos2> = widget
            .outline(&t.domain, ELLIPSE_SEGMENTS)
            .into_iter()
            .map(|p| t.screen(p))
            .collect();
        let is_selected = selected == Some(k);
        let stroke = if is_selected {
            Stroke::new(2.0, Color32::YELLOW)
        } else {
            Stroke::new(1.0, Color32::from_gray(200))
        };
        painter.add(Shape::line(outline, stroke));
        if !is_selected {
            continue;
        }
        for handle in widget.handles(&t.domain) {
            let p = t.screen(handle.pos);
            match handle.kind {
                HandleKind::Rotate => {
                    painter.circle(
                        p,
                        5.0,
                        Color32::from_rgb(80, 160, 255),
                        Stroke::new(1.0, Color32::BLACK),
                    );
                }
                HandleKind::Move | HandleKind::ResizeAxis => {
                    painter.circle(p, 4.5, Color32::WHITE, Stroke::new(1.0, Color32::BLACK));
                }
                HandleKind::ResizeValue | HandleKind::ResizeGradient | HandleKind::ResizeCorner => {
                    painter.rect(
                        egui::Rect::from_center_size(p, vec2(8.0, 8.0)),
                        0.0,
                        Color32::WHITE,
                        Stroke::new(1.0, Color32::BLACK),
                        egui::StrokeKind::Middle,
                    );
                }
            }
        }
    }
}
