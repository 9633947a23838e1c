//! `voltf render --labels PATH`: a segmentation drawn with the volume. The label file is read
//! by any volume reader, checked (whole numbers from 0 to 65 535), put on the volume's grid (a
//! note when it had to be resampled by nearest neighbour through the patient frame), and drawn
//! as the preset's `labels` say — else the colour table `--label-colors` names, else every
//! label the map holds in distinct colours.

use std::path::Path;

use anyhow::Context as _;
use voltf_core::labels::{LabelMap, color_table};
use voltf_core::preset::{LabelStyle, default_label_styles};
use voltf_core::{Progress, Volume};
use voltf_render::Renderer;

use super::common;

/// Reads the label map at `spec`, puts it on `volume`'s grid and sets it and its styles on
/// `renderer`.
pub fn attach(
    renderer: &mut Renderer,
    volume: &Volume,
    spec: &str,
    colors: Option<&Path>,
    preset_styles: &[LabelStyle],
    progress: &Progress,
) -> anyhow::Result<()> {
    let file = voltf_core::io::load(spec, &voltf_core::io::LoadOptions::default(), progress)?;
    let (map, same_grid) =
        LabelMap::on_grid_of(&file, volume).map_err(|e| anyhow::anyhow!("{spec}: {e}"))?;
    if !same_grid {
        common::note(
            Path::new(spec),
            &format!(
                "the label map's grid ({:?} voxels) is not the volume's ({:?}): resampled onto \
                 it by nearest neighbour through both placements",
                file.dims(),
                volume.dims()
            ),
        );
    }
    let styles = if !preset_styles.is_empty() {
        preset_styles.to_vec()
    } else if let Some(path) = colors {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("{}: cannot read the colour table", path.display()))?;
        color_table::read(&text).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?
    } else {
        default_label_styles(map.present())
    };
    renderer
        .set_labels(&map)
        .and_then(|()| renderer.set_label_styles(&styles))
        .with_context(|| format!("{spec}: cannot draw the label map"))?;
    Ok(())
}
