//! A label map drawn with the renderer's volume: its texture and table
//! ([`crate::tables::labels`]), set with [`Renderer::set_labels`] and
//! [`Renderer::set_label_styles`].

use voltf_core::Progress;
use voltf_core::bricks::BrickRanges;
use voltf_core::labels::LabelMap;
use voltf_core::preset::LabelStyle;

use crate::error::RenderError;
use crate::passes::raycast::RaycastUniforms;
use crate::renderer::Renderer;
use crate::tables::labels;

impl Renderer {
    /// Draws `map` with the volume: a segmentation over the volume's box (any grid; usually
    /// the volume's, [`LabelMap::on_grid_of`]). Its labels are drawn as the styles say
    /// ([`Renderer::set_label_styles`]; none until then). With a volume in one texture (a
    /// scalar volume or the channels of a multi-channel image), not with bricks.
    pub fn set_labels(&mut self, map: &LabelMap) -> Result<(), RenderError> {
        if self.gpu.pool.is_some() {
            return Err(RenderError::Volume {
                dims: map.dims(),
                why: "a label map is drawn with a volume in one texture; this one is bricked"
                    .to_owned(),
            });
        }
        self.labels.texture = labels::upload_labels(&self.device, &self.queue, map)?;
        self.labels.set = true;
        self.labels.boundaries = self.label_boundaries(map);
        self.tables_generation += 1;
        self.skip = std::array::from_fn(|_| [None, None]);
        Ok(())
    }

    /// How each label is drawn: listed visible labels as surfaces of their colour and opacity,
    /// the rest hidden; labels with `show_intensity` restrict the intensity TF to their inside.
    pub fn set_label_styles(&mut self, styles: &[LabelStyle]) -> Result<(), RenderError> {
        let table = labels::upload_table(&self.device, &self.queue, styles)?;
        // The light passes read which labels show the intensity and the surfaces' opacities.
        if table.shown != self.labels.table.shown
            || table.surface_alpha != self.labels.table.surface_alpha
        {
            self.tables_generation += 1;
        }
        self.labels.table = table;
        Ok(())
    }

    /// Which bricks of the empty-space grid hold a label boundary, when the map is on the
    /// texture's grid.
    fn label_boundaries(&self, map: &LabelMap) -> Option<Vec<bool>> {
        let grid = &self.gpu.bricks.trilinear;
        if map.dims() != self.gpu.texture.dims.map(|d| d as usize) {
            return None;
        }
        let ranges =
            BrickRanges::of_voxels(map.labels(), map.dims(), grid.brick, 1, &Progress::new())
                .ok()?;
        (ranges.counts == grid.counts)
            .then(|| ranges.ranges.iter().map(|[lo, hi]| hi > lo).collect())
    }

    /// Stops drawing a label map (its styles kept for the next).
    pub fn clear_labels(&mut self) -> Result<(), RenderError> {
        self.labels.texture = labels::placeholder_labels(&self.device, &self.queue)?;
        self.labels.set = false;
        self.labels.boundaries = None;
        self.tables_generation += 1;
        self.skip = std::array::from_fn(|_| [None, None]);
        Ok(())
    }

    /// Whether a label map is drawn.
    pub fn has_labels(&self) -> bool {
        self.labels.set
    }

    /// The label part of the uniforms.
    pub(super) fn label_uniforms(&self, uniforms: &mut RaycastUniforms) {
        uniforms.label_count = self.labels.table.count;
        uniforms.label_restrict = u32::from(self.labels.table.restrict);
    }
}
