//! The volume's metadata, with units.

use crate::gui::loaded::Loaded;

/// Shows name, dimensions, spacing, type, range and memory of the loaded volume.
pub fn info_ui(ui: &mut egui::Ui, loaded: &Loaded) {
    let v = &loaded.volume;
    let [x, y, z] = v.dims();
    let [sx, sy, sz] = v.spacing();
    let [lo, hi] = v.range();
    ui.heading("Volume");
    egui::Grid::new("volume_info")
        .num_columns(2)
        .striped(true)
        .show(ui, |ui| {
            let mut row = |key: &str, value: String| {
                ui.label(key);
                ui.label(value);
                ui.end_row();
            };
            row("name", v.name().to_owned());
            row("dimensions", format!("{x} × {y} × {z} voxels"));
            row("spacing", format!("{sx:.4} × {sy:.4} × {sz:.4} mm"));
            row(
                "extent",
                format!(
                    "{:.1} × {:.1} × {:.1} mm",
                    sx * x as f64,
                    sy * y as f64,
                    sz * z as f64
                ),
            );
            row("orientation", orientation_text(v.orientation()));
            row("type", v.voxel_type().name().to_owned());
            row("range", format!("{lo} … {hi}"));
            row("non-finite", format!("{} voxels", v.nonfinite()));
            row(
                "memory",
                format!(
                    "{:.1} MiB",
                    (v.voxel_count() * v.voxel_type().size_bytes()) as f64 / (1024.0 * 1024.0)
                ),
            );
            let g = loaded.histogram_2d.gradient_range[1];
            row("max gradient", format!("{g:.4} per mm"));
        });
}

/// "axes L I A (file in RAS), shown in RAS", or why the volume is shown along its own axes.
fn orientation_text(orientation: Option<&voltf_core::Orientation>) -> String {
    let Some(o) = orientation else {
        return "none: shown along its axes".to_owned();
    };
    match (o.frame, o.axis_codes()) {
        (Some(frame), Some(codes)) => format!(
            "axes {} {} {} (file in {}), patient view",
            codes[0],
            codes[1],
            codes[2],
            frame.short_name()
        ),
        _ => "no patient frame: shown along its axes".to_owned(),
    }
}
