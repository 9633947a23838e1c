//! The 2D value × gradient-magnitude histogram as a log-scaled image in a plot with real axes.

use egui_plot::{Plot, PlotImage, PlotPoint};
use voltf_core::histogram::{Histogram2d, log_normalized};

/// The histogram's texture, rebuilt only when the histogram changes.
#[derive(Default)]
pub struct HistogramImage {
    texture: Option<egui::TextureHandle>,
    /// Identity of the histogram the texture shows (its counts' address and length).
    shown: Option<(usize, usize)>,
}

impl HistogramImage {
    /// Uploads `histogram` as a texture when it is not the one already shown.
    pub fn update(&mut self, ctx: &egui::Context, histogram: &Histogram2d) {
        let key = (histogram.counts.as_ptr() as usize, histogram.counts.len());
        if self.shown == Some(key) && self.texture.is_some() {
            return;
        }
        let image = colour_image(histogram);
        self.texture = Some(ctx.load_texture("histogram_2d", image, egui::TextureOptions::NEAREST));
        self.shown = Some(key);
    }
}

/// Log-scaled counts through the inferno colour map; gradient 0 at the bottom row.
fn colour_image(histogram: &Histogram2d) -> egui::ColorImage {
    let (w, h) = (histogram.value_bins, histogram.gradient_bins);
    let levels = log_normalized(&histogram.counts);
    let mut pixels = vec![egui::Color32::BLACK; w * h];
    for g in 0..h {
        for v in 0..w {
            let level = levels[g * w + v];
            let c = colorous::INFERNO.eval_continuous(f64::from(level));
            pixels[(h - 1 - g) * w + v] = egui::Color32::from_rgb(c.r, c.g, c.b);
        }
    }
    egui::ColorImage::new([w, h], pixels)
}

/// Draws the histogram image with value on x and gradient magnitude on y, in data units;
/// `value_range` limits the value axis ("zoom to data").
pub fn histogram_2d_ui(
    ui: &mut egui::Ui,
    histogram: &Histogram2d,
    image: &HistogramImage,
    value_range: Option<[f64; 2]>,
) {
    let Some(texture) = &image.texture else {
        return;
    };
    let [lo, hi] = histogram.value_range;
    let [g0, g1] = histogram.gradient_range;
    let (width, height) = (
        (hi - lo).max(f64::MIN_POSITIVE),
        (g1 - g0).max(f64::MIN_POSITIVE),
    );
    Plot::new("histogram_2d")
        .allow_scroll(false)
        .x_axis_label("value")
        .y_axis_label("gradient magnitude (per mm)")
        .show(ui, |plot_ui| {
            if let Some([lo, hi]) = value_range {
                plot_ui.set_plot_bounds_x(lo..=hi);
            }
            plot_ui.image(PlotImage::new(
                "counts",
                texture.id(),
                PlotPoint::new(lo + width / 2.0, g0 + height / 2.0),
                [width as f32, height as f32],
            ));
        });
}
