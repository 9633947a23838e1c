//! Window/level of a whole transfer function, as Slicer's "Shift" and vtk.js's gesture: every
//! position moves along the value axis, every opacity scales.

use super::definition::Preset;

impl Preset {
    /// This preset with every position of its TFs moved by `shift` (in the preset's own
    /// positions: data values, or fractions of the domain for a relative preset) — colour and
    /// opacity nodes, Gaussian centres, 2D widgets along the value axis, iso values — and every
    /// opacity scaled by `opacity_scale` (≥ 0) and clamped to [0, 1]: opacity nodes, Gaussian
    /// heights, 2D widget opacities. Iso-surface colours, the render settings and the value
    /// range stay.
    pub fn window_leveled(&self, shift: f64, opacity_scale: f64) -> Self {
        let scale = |a: f64| (a * opacity_scale.max(0.0)).clamp(0.0, 1.0);
        let mut out = self.clone();
        for c in &mut out.tf1d.colors {
            c.x += shift;
        }
        for n in &mut out.tf1d.opacity {
            n.x += shift;
            n.a = scale(n.a);
        }
        for g in &mut out.tf1d.gaussians {
            g.position += shift;
            g.height = scale(g.height);
        }
        for w in &mut out.tf2d.widgets {
            w.translate([shift, 0.0]);
            w.opacity = scale(w.opacity);
        }
        for s in &mut out.iso {
            s.value += shift;
        }
        out
    }
}
