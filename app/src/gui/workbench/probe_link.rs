//! The main viewport's queries linked to the editors: its probe (a value marker in the 1D
//! editor, a cross at (value, |∇|) in the 2D editor), its visibility histogram (computed while
//! the 1D editor's checkbox is on), Shift+click "classify here" as one undo step, and a plain
//! click on a label map's surface selecting that label in the Labels pane.

use voltf_core::histogram::Histogram2d;
use voltf_core::preset::{Preset, Technique};
use voltf_core::tf::{Gaussian, Widget2d};
use voltf_render::passes::query::ProbeHit;

use super::Workbench;
use crate::gui::document::Document;
use crate::gui::editors::Tab;
use crate::gui::editors::tf1d::Selection1d;
use crate::gui::editors::tf1d::transform::PositionMap;
use crate::gui::editors::tf2d::editor_domain;

/// A classify-here Gaussian's width, as a fraction of the preset's value domain.
pub const GAUSSIAN_WIDTH_FRACTION: f64 = 0.03;
/// Its height (peak opacity).
pub const GAUSSIAN_HEIGHT: f64 = 0.5;
/// A classify-here ellipse's radii, as fractions of the 2D editor's value and |∇| axes.
pub const ELLIPSE_RADII_FRACTION: [f64; 2] = [0.05, 0.08];

/// What "classify here" added.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Classified {
    /// Gaussian `k` of the 1D TF.
    Gaussian(usize),
    /// Widget `k` of the 2D TF.
    Ellipse(usize),
}

/// Adds, as one undo step, a Gaussian centred at the probed value (a 1D technique) or an
/// ellipse widget centred at the probed (value, |∇|) (the 2D TF technique), coloured by the 1D
/// TF there.
pub fn classify_here(
    doc: &mut Document,
    hit: &ProbeHit,
    technique: Technique,
    histogram_2d: &Histogram2d,
) -> Classified {
    let preset: &Preset = doc.preset();
    let map = PositionMap::new(preset, histogram_2d.value_range);
    let position = map.from_data(hit.value);
    // The probe reports (value, |∇f|): a 2D TF over another axis gets the 1D TF's treatment.
    if technique == Technique::Tf2d && preset.tf2d.axis.is_gradient_magnitude() {
        let domain = editor_domain(preset, histogram_2d);
        let dv = domain.value[1] - domain.value[0];
        let dg = domain.gradient[1] - domain.gradient[0];
        let mut widget = Widget2d::ellipse(
            [position, hit.gradient_magnitude],
            [
                ELLIPSE_RADII_FRACTION[0] * dv,
                ELLIPSE_RADII_FRACTION[1] * dg,
            ],
            0.0,
        );
        let rgba = preset.tf1d.sampler().rgba_at(position);
        widget.color = [rgba[0], rgba[1], rgba[2]].map(f64::from);
        let k = preset.tf2d.widgets.len();
        doc.edit(
            &format!(
                "classify here: ellipse at value {:.4}, |grad| {:.4}",
                hit.value, hit.gradient_magnitude
            ),
            |p| p.tf2d.widgets.push(widget),
        );
        Classified::Ellipse(k)
    } else {
        let width = map.length_from_data(GAUSSIAN_WIDTH_FRACTION * (map.domain[1] - map.domain[0]));
        let k = preset.tf1d.gaussians.len();
        doc.edit(
            &format!("classify here: Gaussian at value {:.4}", hit.value),
            |p| {
                p.tf1d
                    .gaussians
                    .push(Gaussian::new(position, GAUSSIAN_HEIGHT, width));
            },
        );
        Classified::Gaussian(k)
    }
}

impl Workbench {
    /// Hands the main viewport's probe and visibility histogram to the editors, tells the
    /// viewport whether to compute the histogram, and applies a Shift+click.
    pub(super) fn link_probe(&mut self) {
        let Some(loaded) = &self.loaded else {
            return;
        };
        let overlay = &mut self.editors.tf1d.overlay;
        self.viewport.probing.want_visibility = overlay.show_visibility && self.compare.is_none();
        let hit = self.viewport.probing.hit;
        overlay.visibility = self.viewport.report().visibility;
        overlay.probe_value = hit.map(|h| h.value);
        self.editors.tf2d.probe_point = hit.map(|h| [h.value, h.gradient_magnitude]);
        self.viewport.probing.picking = self.scene.label_map().is_some();
        if let Some(hit) = self.viewport.probing.take_picked()
            && let Some(map) = self.scene.label_map()
        {
            match map.label_near(hit.voxel) {
                Some(label) => {
                    let label = u32::from(label);
                    self.label_pick.label = Some(label);
                    self.label_pick.from_viewport = true;
                    let name = self
                        .doc
                        .preset()
                        .labels
                        .iter()
                        .find(|s| s.label == label)
                        .map_or("", |s| s.name.as_str());
                    let text = format!("label {label} {name}").trim_end().to_owned();
                    self.toasts.push((text, std::time::Instant::now()));
                }
                None => self.label_pick.label = None,
            }
        }
        if let Some(hit) = self.viewport.probing.take_classify() {
            let technique = self.viewport.technique(self.doc.preset());
            match classify_here(&mut self.doc, &hit, technique, &loaded.histogram_2d) {
                Classified::Gaussian(k) => {
                    self.editors.tab = Tab::Tf1d;
                    self.editors.tf1d.selection = Some(Selection1d::Gaussian(k));
                }
                Classified::Ellipse(k) => {
                    self.editors.tab = Tab::Tf2d;
                    self.editors.tf2d.selection = Some(k);
                }
            }
        }
    }
}
