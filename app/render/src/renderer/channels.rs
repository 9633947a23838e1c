//! A multi-channel image in the renderer: one 1D TF (and for pre-integration one table) per
//! drawn channel, stacked into the textures the scalar classification binds (`lut`, `table`),
//! and each channel's coordinate mapping in the uniforms. Post-classification, pre-integration,
//! the 2D TF (each channel's own, over its |∇|, its f″ or another channel's value) and the
//! intensity projections draw channels; pre-classification, iso-surfaces, the queries and the
//! path tracer take one scalar field and refuse them.

use voltf_core::occupancy::VisibleValues;
use voltf_core::preint::PreintTable;
use voltf_core::preset::Technique;
use voltf_core::tf::Lut1d;

use crate::error::RenderError;
use crate::passes::raycast::RaycastUniforms;
use crate::renderer::{
    Renderer, SkipSource, TF2D_AXIS_CHANNEL, TF2D_AXIS_GRADIENT, TF2D_AXIS_NONE, TF2D_AXIS_SECOND,
    check_range,
};
use crate::scene::channel_recipe::{ChannelAxis, ChannelTf2d};
use crate::tables::channel_tables::{self, ChannelTf2dMap};
use crate::volume::empty_space::SkipTexture;

impl Renderer {
    /// How many channels the uploaded volume holds (1: a scalar volume).
    pub fn channels(&self) -> u8 {
        self.gpu.channels
    }

    /// Sets every drawn channel's 1D TF, in the order the channels were uploaded (all of one
    /// length).
    pub fn set_channel_luts(&mut self, luts: &[Lut1d]) -> Result<(), RenderError> {
        self.check_channel_count("1D TFs", luts.len())?;
        for lut in luts {
            check_range("a channel's 1D TF", lut.range)?;
        }
        let stacked = channel_tables::upload_luts(&self.device, &self.queue, luts)?;
        self.lut = Some(stacked.texture);
        // Row 1 is channel 1's TF here, not a corrected row.
        self.lut_corrected = None;
        self.channel_ranges.lut = stacked.ranges;
        self.channel_ranges.lut_visible = luts.iter().map(VisibleValues::of_lut).collect();
        self.lut_columns = None;
        self.set_visible(SkipSource::Lut, VisibleValues::of_lut(&luts[0]));
        Ok(())
    }

    /// Sets every drawn channel's pre-integrated table (all of one size, step and opacity unit
    /// distance); frames must step by that step.
    pub fn set_channel_tables(&mut self, tables: &[PreintTable]) -> Result<(), RenderError> {
        self.check_channel_count("pre-integrated tables", tables.len())?;
        let first = &tables[0].params;
        for table in tables {
            check_range("a channel's pre-integrated table", table.params.range)?;
            let differs = |a: f64, b: f64| (a - b).abs() > 1e-9 * b.abs();
            if differs(table.params.step_len_world, first.step_len_world)
                || differs(
                    table.params.opacity_unit_distance,
                    first.opacity_unit_distance,
                )
            {
                return Err(RenderError::Params(
                    "the channels' pre-integrated tables differ in step or opacity unit distance"
                        .to_owned(),
                ));
            }
        }
        let stacked = channel_tables::upload_tables(&self.device, &self.queue, tables)?;
        self.table = Some((
            stacked.texture,
            first.step_len_world,
            first.opacity_unit_distance,
        ));
        self.channel_ranges.table = stacked.ranges;
        self.channel_ranges.table_visible = tables.iter().map(VisibleValues::of_preint).collect();
        self.set_visible(SkipSource::Table, VisibleValues::of_preint(&tables[0]));
        Ok(())
    }

    /// Sets every drawn channel's classification for [`Technique::Tf2d`]: its 2D TF, or `None`
    /// for its 1D TF ([`Renderer::set_channel_luts`]); the 2D TFs one layer of one size. An
    /// axis may read the channel's own |∇| or f″ or another drawn channel's value.
    pub fn set_channel_tf2d(&mut self, tables: &[Option<ChannelTf2d>]) -> Result<(), RenderError> {
        self.check_channel_count("2D TFs", tables.len())?;
        if self.channel_ranges.lut_visible.len() != tables.len() {
            return Err(RenderError::MissingTable("the channels' 1D TFs"));
        }
        let channels = tables.len();
        for table in tables.iter().flatten() {
            check_range("a channel's 2D TF value axis", table.table.domain.value)?;
            check_range(
                "a channel's 2D TF vertical axis",
                table.table.domain.gradient,
            )?;
            for axis in [Some(table.axis), table.third].into_iter().flatten() {
                if let ChannelAxis::Drawn(slot) = axis
                    && slot >= channels
                {
                    return Err(RenderError::Params(format!(
                        "a channel's 2D TF reads drawn channel {slot} of {channels}"
                    )));
                }
            }
            if table.third.is_some() {
                check_range("a channel's 2D TF third axis", table.table.third_range)?;
            }
        }
        let texture = channel_tables::upload_tf2d(&self.device, &self.queue, tables)?;
        self.tf2d = Some(texture);
        self.tf2d_columns = None;
        self.channel_ranges.tf2d = tables
            .iter()
            .map(|t| {
                t.as_ref().map(|t| ChannelTf2dMap {
                    value: t.table.domain.value,
                    vertical: t.table.domain.gradient,
                    axis: t.axis,
                    third: t.third.map(|third| (third, t.table.third_range)),
                })
            })
            .collect();
        // Bricks have no bound on |∇|, f″ or another channel here: a value column with any
        // colour is visible.
        self.channel_ranges.tf2d_visible = tables
            .iter()
            .zip(&self.channel_ranges.lut_visible)
            .map(|(t, lut)| {
                t.as_ref().map_or_else(
                    || lut.clone(),
                    |t| {
                        let mut table = t.table.clone();
                        table.axis = voltf_core::tf::two_d::Axis::SecondDerivative;
                        VisibleValues::of_tf2d(&table)
                    },
                )
            })
            .collect();
        let first = self.channel_ranges.tf2d_visible[0].clone();
        self.set_visible(SkipSource::Tf2d, first);
        Ok(())
    }

    /// An error unless `count` tables are one per uploaded channel.
    fn check_channel_count(&self, what: &str, count: usize) -> Result<(), RenderError> {
        let channels = usize::from(self.gpu.channels);
        if channels < 2 || count != channels {
            return Err(RenderError::Params(format!(
                "{count} channel {what} for a volume of {channels} channel(s)"
            )));
        }
        Ok(())
    }

    /// Refuses what a multi-channel frame cannot draw: a technique of one scalar field.
    pub(super) fn check_channel_technique(&self, technique: Technique) -> Result<(), RenderError> {
        if self.gpu.channels < 2 {
            return Ok(());
        }
        match technique {
            Technique::Post
            | Technique::Preintegrated
            | Technique::Tf2d
            | Technique::Mip
            | Technique::Minip
            | Technique::Average => Ok(()),
            Technique::Pre | Technique::Iso => Err(RenderError::Params(format!(
                "the {} technique classifies one channel; a multi-channel view draws post, \
                 preintegrated, tf2d, mip, minip or average",
                technique.name()
            ))),
        }
    }

    /// What each drawn channel's classification by `source` may colour.
    pub(super) fn channel_visible(&self, source: SkipSource) -> &[VisibleValues] {
        match source {
            SkipSource::Table => &self.channel_ranges.table_visible,
            SkipSource::Tf2d => &self.channel_ranges.tf2d_visible,
            _ => &self.channel_ranges.lut_visible,
        }
    }

    /// The distance texture of a multi-channel frame classified by `source` with `filter`:
    /// a brick is empty when no channel's table colours its range.
    pub(super) fn channel_skip_texture(
        &self,
        source: SkipSource,
        tricubic: bool,
    ) -> Result<SkipTexture, RenderError> {
        let visible = self.channel_visible(source);
        let bricks: Vec<_> = self
            .gpu
            .channel_bricks
            .iter()
            .map(|b| b.for_filter(tricubic))
            .collect();
        SkipTexture::build_channels(
            &self.device,
            &self.queue,
            &bricks,
            visible,
            self.labels.boundaries.as_deref(),
        )
    }

    /// The channels' coordinate mappings: channel i's texel t is the value lo + t · span
    /// ([`GpuVolume::channel_texels`](crate::volume::gpu_volume::GpuVolume)), a table over
    /// [d0, d1] reads it at (lo + t · span − d0) / (d1 − d0). Nothing for a scalar volume.
    pub(super) fn channel_uniforms(
        &self,
        uniforms: &mut RaycastUniforms,
    ) -> Result<(), RenderError> {
        let channels = usize::from(self.gpu.channels);
        if channels < 2 {
            return Ok(());
        }
        if self.channel_ranges.lut.len() != channels {
            return Err(RenderError::MissingTable("the channels' 1D TFs"));
        }
        let texels = &self.gpu.channel_texels;
        let map = |i: usize, [d0, d1]: [f64; 2]| {
            let [lo, span] = texels.get(i).copied().unwrap_or([0.0, 1.0]);
            let width = d1 - d0;
            [(span / width) as f32, ((lo - d0) / width) as f32]
        };
        for (i, &range) in self.channel_ranges.lut.iter().enumerate() {
            [
                uniforms.channel_lut_scale[i],
                uniforms.channel_lut_offset[i],
            ] = map(i, range);
        }
        for (i, &range) in self.channel_ranges.table.iter().enumerate() {
            [
                uniforms.channel_table_scale[i],
                uniforms.channel_table_offset[i],
            ] = map(i, range);
        }
        uniforms.channel_tf2d_axis = [TF2D_AXIS_NONE; 4];
        uniforms.channel_tf2d_third_axis = [TF2D_AXIS_NONE; 4];
        for (i, one) in self.channel_ranges.tf2d.iter().enumerate() {
            let Some(one) = one else { continue };
            [
                uniforms.channel_tf2d_u_scale[i],
                uniforms.channel_tf2d_u_offset[i],
            ] = map(i, one.value);
            // A derivative of texel t is span · (its derivative) in data units; a drawn
            // channel's value maps as that channel's texels do.
            let axis_map = |axis: ChannelAxis, [d0, d1]: [f64; 2]| match axis {
                ChannelAxis::GradientMagnitude | ChannelAxis::SecondDerivative => {
                    let span = texels.get(i).map_or(1.0, |t| t[1]);
                    let width = d1 - d0;
                    let code = if axis == ChannelAxis::GradientMagnitude {
                        TF2D_AXIS_GRADIENT
                    } else {
                        TF2D_AXIS_SECOND
                    };
                    (code, [(span / width) as f32, (-d0 / width) as f32])
                }
                ChannelAxis::Drawn(j) => (TF2D_AXIS_CHANNEL + j as u32, map(j, [d0, d1])),
            };
            let (code, [scale, offset]) = axis_map(one.axis, one.vertical);
            uniforms.channel_tf2d_axis[i] = code;
            uniforms.channel_tf2d_v_scale[i] = scale;
            uniforms.channel_tf2d_v_offset[i] = offset;
            if let Some((third, range)) = one.third {
                let (code, [scale, offset]) = axis_map(third, range);
                uniforms.channel_tf2d_third_axis[i] = code;
                uniforms.channel_tf2d_w_scale[i] = scale;
                uniforms.channel_tf2d_w_offset[i] = offset;
            }
        }
        Ok(())
    }
}
