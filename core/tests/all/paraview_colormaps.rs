//! Every colour map of ParaView's `ColorMaps.json` (as vtk.js ships it) read by voltf and
//! evaluated against VTK 9.7.2's own `vtkColorTransferFunction`, configured as ParaView's
//! lookup table configures it (`tests/data/paraview-colormaps/`: the presets, the colours VTK
//! computed, and the script that computed them).

use std::collections::HashMap;

use serde::Deserialize;
use voltf_core::preset::paraview;

#[derive(Deserialize)]
struct Reference {
    vtk: String,
    maps: Vec<Map>,
}

#[derive(Deserialize)]
struct Map {
    name: String,
    /// `[x, r, g, b]` as `vtkColorTransferFunction::GetColor(x)` returned them.
    samples: Vec<[f64; 4]>,
}

fn read(name: &str) -> String {
    let path = format!(
        "{}/../tests/data/paraview-colormaps/{name}",
        env!("CARGO_MANIFEST_DIR")
    );
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// The largest colour-component difference VTK and voltf may have: both evaluate the same
/// formulas in double precision, so only the order of operations differs.
const TOLERANCE: f64 = 1e-9;

#[test]
fn every_paraview_colour_map_matches_vtk() {
    let reference: Reference = serde_json::from_str(&read("vtk-reference.json")).unwrap();
    assert_eq!(reference.vtk, "9.7.2");
    let presets = paraview::read(&read("ColorMaps.json")).unwrap();
    assert_eq!(presets.len(), 191, "every preset of the file is read");
    // Names repeat between a continuous map and a categorical one ("Blues"): key the maps with
    // colour points.
    let by_name: HashMap<&str, &voltf_core::preset::Preset> = presets
        .iter()
        .filter(|i| !i.preset.tf1d.colors.is_empty())
        .map(|i| (i.preset.name.as_str(), &i.preset))
        .collect();
    // Every map with RGBPoints has a reference (the others are categorical).
    let with_points = presets
        .iter()
        .filter(|i| !i.preset.tf1d.colors.is_empty())
        .count();
    assert_eq!(reference.maps.len(), with_points);
    assert_eq!(with_points, 124);

    let mut failures = Vec::new();
    let mut samples = 0;
    for map in &reference.maps {
        let preset = by_name[map.name.as_str()];
        let mut worst = (0.0_f64, 0.0, [0.0; 3], [0.0; 3]);
        for &[x, r, g, b] in &map.samples {
            let ours = preset.tf1d.color_at(x);
            let diff = (0..3)
                .map(|c| (ours[c] - [r, g, b][c]).abs())
                .fold(0.0, f64::max);
            if diff > worst.0 {
                worst = (diff, x, ours, [r, g, b]);
            }
            samples += 1;
        }
        if worst.0 > TOLERANCE {
            failures.push(format!(
                "{} ({:?}): off by {:.3e} at x = {}: voltf {:?}, VTK {:?}",
                map.name, preset.tf1d.color_space, worst.0, worst.1, worst.2, worst.3
            ));
        }
    }
    assert!(samples > 6000);
    assert!(
        failures.is_empty(),
        "{} of {} maps differ from VTK:\n{}",
        failures.len(),
        reference.maps.len(),
        failures.join("\n")
    );
}
