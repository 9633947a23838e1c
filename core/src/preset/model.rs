//! Checks and conversions on a whole [`Preset`]: validation, sorting, resolving relative
//! positions against a value range.

use super::channels::ChannelTf;
use super::definition::{Positions, Preset};
use super::error::PresetProblem;
use crate::tf::IsoTable;
use crate::tf::two_d::Axis;
use crate::tf::{Tf2d, WidgetShape};

/// The largest pre-integrated table size a preset may ask for.
pub const MAX_TABLE_SIZE: usize = 4096;

impl Preset {
    /// Checks every number a renderer or table builder relies on; the error names the key.
    pub fn validate(&self) -> Result<(), PresetProblem> {
        if let Some([lo, hi]) = self.value_range
            && !(lo.is_finite() && hi.is_finite() && lo < hi)
        {
            return Err(PresetProblem::key(
                "value_range",
                format!("[{lo}, {hi}] is not a finite range with low < high"),
            ));
        }
        let unit = self.opacity_unit_distance;
        if !(unit.is_finite() && unit > 0.0) {
            return Err(PresetProblem::key(
                "opacity_unit_distance",
                format!("{unit} is not a positive distance"),
            ));
        }
        let step = self.render.step;
        if !(step.is_finite() && step > 0.0) {
            return Err(PresetProblem::key(
                "render.step",
                format!("{step} is not a positive step"),
            ));
        }
        let shading = &self.render.shading;
        for (key, value) in [
            ("render.shading.shadows.strength", shading.shadows.strength),
            ("render.shading.shadows.softness", shading.shadows.softness),
            (
                "render.shading.ambient_occlusion.strength",
                shading.ambient_occlusion.strength,
            ),
        ] {
            if !(0.0..=1.0).contains(&value) {
                return Err(PresetProblem::key(
                    key,
                    format!("{value} is outside [0, 1]"),
                ));
            }
        }
        let radius = shading.ambient_occlusion.radius;
        if !(radius.is_finite() && radius > 0.0) {
            return Err(PresetProblem::key(
                "render.shading.ambient_occlusion.radius",
                format!("{radius} is not a positive distance"),
            ));
        }
        let environment = &shading.environment;
        if !(environment.strength.is_finite() && environment.strength >= 0.0) {
            return Err(PresetProblem::key(
                "render.shading.environment.strength",
                format!("{} is not a finite strength ≥ 0", environment.strength),
            ));
        }
        if !environment.rotation_deg.is_finite() {
            return Err(PresetProblem::key(
                "render.shading.environment.rotation_deg",
                format!("{} is not a finite angle", environment.rotation_deg),
            ));
        }
        if environment.map.is_empty() {
            return Err(PresetProblem::key(
                "render.shading.environment.map",
                "is empty: give studio, sky or the path of a .hdr or .png file".to_owned(),
            ));
        }
        let tracing = self.render.path_tracing;
        for (key, value) in [
            ("render.path_tracing.samples", tracing.samples),
            ("render.path_tracing.bounces", tracing.bounces),
        ] {
            let most = if key.ends_with("bounces") {
                1000
            } else {
                1 << 20
            };
            if !(1..=most).contains(&value) {
                return Err(PresetProblem::key(
                    key,
                    format!("{value} is outside 1..={most}"),
                ));
            }
        }
        if let Some((key, why)) = tracing.light.problem() {
            return Err(PresetProblem::key(
                format!("render.path_tracing.light.{key}"),
                why,
            ));
        }
        let size = self.render.preintegration.size;
        if !(2..=MAX_TABLE_SIZE).contains(&size) {
            return Err(PresetProblem::key(
                "render.preintegration.size",
                format!("{size} is outside 2..={MAX_TABLE_SIZE}"),
            ));
        }
        self.tf1d
            .validate()
            .map_err(|e| PresetProblem::key("tf1d", e.to_string()))?;
        self.tf2d
            .validate()
            .map_err(|e| PresetProblem::key("tf2d", e.to_string()))?;
        IsoTable::new(self.iso.clone()).map_err(|e| PresetProblem::key("iso", e.to_string()))?;
        super::channels::validate(&self.channels)?;
        super::labels::validate(&self.labels)?;
        Ok(())
    }

    /// Validates, then sorts the node lists and the iso-surfaces by value (stable), the form
    /// every reader returns.
    pub fn normalized(mut self) -> Result<Self, PresetProblem> {
        self.validate()?;
        self.tf1d.sort();
        for channel in &mut self.channels {
            channel.tf1d.sort();
        }
        self.iso.sort_by(|a, b| a.value.total_cmp(&b.value));
        Ok(self)
    }

    /// The value range the tables span: the preset's own, or else `volume_range`.
    pub fn domain(&self, volume_range: [f64; 2]) -> [f64; 2] {
        self.value_range.unwrap_or(volume_range)
    }

    /// This preset with absolute positions: relative ones (fractions of the value range) are
    /// mapped onto [`Preset::domain`]`(volume_range)`; absolute presets come back unchanged.
    /// Each channel resolves against its own `value_range`, else `volume_range`
    /// ([`Preset::resolved_for_channels`] gives each channel its range).
    pub fn resolved(&self, volume_range: [f64; 2]) -> Self {
        self.resolved_for_channels(&[volume_range])
    }

    /// [`Preset::resolved`] for an image whose channel `c` spans `channel_ranges[c]`: the
    /// top-level TFs resolve against channel 0's range, each channel against its own
    /// `value_range`, else its channel's range (else channel 0's).
    pub fn resolved_for_channels(&self, channel_ranges: &[[f64; 2]]) -> Self {
        if self.positions == Positions::Absolute {
            return self.clone();
        }
        let first = channel_ranges.first().copied().unwrap_or([0.0, 1.0]);
        let [lo, hi] = self.domain(first);
        let mut out = self.clone();
        out.positions = Positions::Absolute;
        out.tf1d = self.tf1d.rescaled([0.0, 1.0], [lo, hi]);
        let channel_range = |c: usize| channel_ranges.get(c).copied().unwrap_or(first);
        out.tf2d = resolved_tf2d(&self.tf2d, [lo, hi], channel_range);
        for iso in &mut out.iso {
            iso.value = lo + iso.value * (hi - lo);
        }
        out.channels = self
            .channels
            .iter()
            .map(|entry| {
                let range = channel_ranges.get(entry.channel).copied().unwrap_or(first);
                let domain = entry.domain(range);
                ChannelTf {
                    tf1d: entry.tf1d.rescaled([0.0, 1.0], domain),
                    tf2d: resolved_tf2d(&entry.tf2d, domain, channel_range),
                    ..entry.clone()
                }
            })
            .collect();
        out
    }
}

/// A relative 2D TF's widgets with their value axis mapped from [0, 1] onto `[lo, hi]`, a
/// channel's axis (vertical or third) onto that channel's range; |∇f| and f″ stay absolute.
fn resolved_tf2d(
    tf2d: &Tf2d,
    [lo, hi]: [f64; 2],
    channel_range: impl Fn(usize) -> [f64; 2],
) -> Tf2d {
    let span = hi - lo;
    let at = |t: f64| lo + t * span;
    // The vertical axis's map t ↦ y_lo + t·y_span, identity unless it is a channel.
    let [y_lo, y_span] = match tf2d.axis {
        Axis::Channel(c) => {
            let [a, b] = channel_range(c);
            [a, b - a]
        }
        _ => [0.0, 1.0],
    };
    let at_y = |t: f64| y_lo + t * y_span;
    let mut out = tf2d.clone();
    for widget in &mut out.widgets {
        match &mut widget.shape {
            WidgetShape::Triangle {
                value,
                half_width,
                gradient_top,
                gradient_bottom,
            } => {
                *value = at(*value);
                *half_width *= span;
                *gradient_top = at_y(*gradient_top);
                *gradient_bottom = at_y(*gradient_bottom);
            }
            WidgetShape::Box { value, gradient } => {
                *value = value.map(at);
                *gradient = gradient.map(at_y);
            }
            WidgetShape::Ellipse { center, radii, .. } => {
                center[0] = at(center[0]);
                radii[0] *= span;
                center[1] = at_y(center[1]);
                radii[1] *= y_span;
            }
            WidgetShape::Polygon { points } => {
                for p in points {
                    p[0] = at(p[0]);
                    p[1] = at_y(p[1]);
                }
            }
        }
        if let (Some(Axis::Channel(c)), Some(window)) = (tf2d.third, &mut widget.window) {
            let [a, b] = channel_range(c);
            window.range = window.range.map(|t| a + t * (b - a));
        }
    }
    out
}

impl Preset {
    /// The one-channel preset that draws `channel` as this preset's entry for it does: its
    /// TFs and value range at the top level, no channel list (a view of one channel is a
    /// scalar view, with every technique). `None` when the preset does not list the channel.
    pub fn channel_preset(&self, channel: usize) -> Option<Self> {
        let entry = self.channels.iter().find(|e| e.channel == channel)?;
        Some(Self {
            name: if entry.name.is_empty() {
                self.name.clone()
            } else {
                entry.name.clone()
            },
            value_range: entry.value_range,
            tf1d: entry.tf1d.clone(),
            tf2d: entry.tf2d.clone(),
            channels: Vec::new(),
            ..self.clone()
        })
    }
}
