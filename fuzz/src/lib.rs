//! The checks behind the fuzz targets: write the input where a user's file would be, read it
//! with voltf-core's own entry points, and assert the input contract (README, "Input
//! contract"): an error is one line, a volume's numbers agree with each other, an accepted
//! preset validates. A panic, an abort or libFuzzer's `-malloc_limit_mb` is a finding.
//!
//! The same entry points and checks as the mutation harness `core/tests/hostile.rs`, which
//! runs in CI on stable Rust; these targets let libFuzzer's coverage guidance go further.

use std::path::Path;

use voltf_core::Progress;
use voltf_core::io::LoadOptions;
use voltf_core::preset::{PresetFormat, files};

/// Writes `data` as `file` (and `companion` beside it) in a fresh folder, loads `load` (or
/// `file`) as a volume and checks the result.
pub fn volume(file: &str, data: &[u8], companion: Option<(&str, &[u8])>, load: Option<&str>) {
    let dir = tempfile::tempdir().expect("a temporary folder");
    std::fs::write(dir.path().join(file), data).expect("write the input");
    if let Some((name, bytes)) = companion {
        std::fs::write(dir.path().join(name), bytes).expect("write the companion");
    }
    let path = dir.path().join(load.unwrap_or(file));
    let Some(path) = path.to_str() else { return };
    match voltf_core::io::load(path, &LoadOptions::default(), &Progress::new()) {
        Ok(volume) => {
            let [x, y, z] = volume.dims();
            assert_eq!(volume.data().len(), x * y * z, "voxel count");
            assert!(
                volume.spacing().iter().all(|s| s.is_finite() && *s > 0.0),
                "spacing {:?}",
                volume.spacing()
            );
            let [lo, hi] = volume.range();
            assert!(lo <= hi || volume.nonfinite() > 0, "range");
        }
        Err(e) => one_line(&e.to_string()),
    }
}

/// The preset formats a preset input's first byte chooses from, with a file name each.
const PRESET_FILES: [(PresetFormat, &str); 7] = [
    (PresetFormat::Native, "preset.json"),
    (PresetFormat::Paraview, "paraview.json"),
    (PresetFormat::SlicerXml, "presets.xml"),
    (PresetFormat::SlicerVpJson, "preset.vp.json"),
    (PresetFormat::Voreen, "preset.tfi"),
    (PresetFormat::Inviwo, "preset.itf"),
    (PresetFormat::Tuvok1dt, "preset.1dt"),
];

/// `data[0]` picks a preset format (beyond the seven: detection from the file), the rest is
/// the file; reads it and checks every preset it yields.
pub fn preset(data: &[u8]) {
    let Some((&selector, text)) = data.split_first() else {
        return;
    };
    let (format, name) = match PRESET_FILES.get(usize::from(selector)) {
        Some(&(format, name)) => (Some(format), name),
        None => (None, PRESET_FILES[usize::from(selector) % 7].1),
    };
    let dir = tempfile::tempdir().expect("a temporary folder");
    let path = dir.path().join(name);
    std::fs::write(&path, text).expect("write the input");
    read_presets(&path, format);
}

fn read_presets(path: &Path, format: Option<PresetFormat>) {
    match files::read_file(path, format) {
        Ok(presets) => {
            for imported in presets {
                if let Err(e) = imported.preset.validate() {
                    panic!("accepted an invalid preset: {e}");
                }
            }
        }
        Err(e) => one_line(&e.to_string()),
    }
}

fn one_line(text: &str) {
    assert!(!text.contains('\n'), "a multi-line error: {text}");
}
