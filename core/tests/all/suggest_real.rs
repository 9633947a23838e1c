//! The suggestion on the real scans of `tests/data` against class means made outside voltf
//! (`tests/data/suggest-reference/make_reference.py`: a Gaussian mixture per scan, the classes
//! named, each boundary a user looks for written as the pair of class means it lies between).
//!
//! - every reference boundary is found (strong where the reference says so) within the middle
//!   of its transition: |value − midpoint| ≤ [`MIDDLE_FRACTION`]·Δ;
//! - each reference boundary takes a found boundary of its own;
//! - no strong boundary lies on a material or outside every transition (noise and padding do
//!   not crowd in);
//! - each strong boundary's σ is of the order of the voxel size;
//! - on the CT, the voxels each strong boundary's suggested widget classifies are one coherent
//!   surface: the largest 26-connected component holds at least half of them.

#![allow(
    clippy::unwrap_used,
    clippy::print_stdout,
    reason = "test code: a panic is a failure, and the measured sizes are printed"
)]

use std::path::PathBuf;

use voltf_core::histogram::boundary::boundary_stats;
use voltf_core::tf::Domain2d;
use voltf_core::tf::suggest::{Boundary, boundaries, suggested_widgets};
use voltf_core::{Progress, Volume};

/// A boundary's value may lie this fraction of its transition Δ from the midpoint.
const MIDDLE_FRACTION: f64 = 0.3;
/// A strong boundary lies at least this fraction of a transition's Δ from its class means.
const MATERIAL_MARGIN: f64 = 0.1;

fn data() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../tests/data")
}

fn reference() -> serde_json::Value {
    let text = std::fs::read_to_string(data().join("suggest-reference/reference.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

fn load(file: &str) -> Volume {
    let path = data().join(file);
    voltf_core::io::load(
        path.to_str().unwrap(),
        &voltf_core::io::LoadOptions::default(),
        &Progress::new(),
    )
    .unwrap()
}

fn suggest(volume: &Volume) -> Vec<Boundary> {
    let stats = boundary_stats(volume, 256, &Progress::new()).unwrap();
    boundaries(&stats, stats.blur_sigma(), 0.6)
}

fn scan<'a>(reference: &'a serde_json::Value, file: &str) -> &'a serde_json::Value {
    reference["scans"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["file"] == file)
        .unwrap()
}

fn pair(b: &serde_json::Value) -> [f64; 2] {
    let m = b["means"].as_array().unwrap();
    [m[0].as_f64().unwrap(), m[1].as_f64().unwrap()]
}

/// The reference boundaries are found in the middle of their transitions, and every strong
/// boundary found lies in one.
fn check_scan(file: &str) -> (Volume, Vec<Boundary>) {
    let reference = reference();
    let scan = scan(&reference, file);
    let volume = load(file);
    let found = suggest(&volume);
    let expected = scan["boundaries"].as_array().unwrap();
    // Each reference boundary takes its own found boundary: the nearest not taken yet.
    let mut taken = vec![false; found.len()];
    for b in expected {
        let [lo, hi] = pair(b);
        let mid = 0.5 * (lo + hi);
        let tolerance = MIDDLE_FRACTION * (hi - lo);
        let must_be_strong = b["strong"].as_bool().unwrap();
        let hit = (0..found.len())
            .filter(|&k| !taken[k] && (found[k].strong || !must_be_strong))
            .min_by(|&x, &y| {
                (found[x].value - mid)
                    .abs()
                    .total_cmp(&(found[y].value - mid).abs())
            });
        let k =
            hit.unwrap_or_else(|| panic!("{file}: nothing left for {} ({found:#?})", b["name"]));
        taken[k] = true;
        let hit = &found[k];
        assert!(
            (hit.value - mid).abs() <= tolerance,
            "{file}: {} (classes at {lo:.1} and {hi:.1}): the nearest {}boundary is at {:.1}, \
             {:.1} from the midpoint {mid:.1} (allowed {tolerance:.1}); found {found:#?}",
            b["name"],
            if must_be_strong { "strong " } else { "" },
            hit.value,
            (hit.value - mid).abs()
        );
    }
    // No strong boundary sits on a material (where noise peaks): each lies inside a transition,
    // at least MATERIAL_MARGIN of its Δ from both class means.
    for f in found.iter().filter(|f| f.strong) {
        let inside = expected.iter().any(|b| {
            let [lo, hi] = pair(b);
            let margin = MATERIAL_MARGIN * (hi - lo);
            f.value > lo + margin && f.value < hi - margin
        });
        assert!(
            inside,
            "{file}: the strong boundary at {:.1} lies on a material or outside every \
             transition of the reference",
            f.value
        );
        let spacing = volume.spacing();
        let (fine, coarse) = (
            spacing.iter().copied().fold(f64::INFINITY, f64::min),
            spacing.iter().copied().fold(0.0, f64::max),
        );
        assert!(
            f.sigma >= 0.25 * fine && f.sigma <= 4.0 * coarse,
            "{file}: σ {:.3} of the boundary at {:.1} against voxels of {spacing:?}",
            f.sigma,
            f.value
        );
    }
    (volume, found)
}

#[test]
fn ct_head_air_skin_and_tissue_bone_are_strong_and_in_their_transitions() {
    let (volume, found) = check_scan("ct-head-headsq.nrrd");
    coherent_widgets(&volume, &found);
}

#[test]
fn t1_brain_csf_grey_and_grey_white_are_found() {
    check_scan("t1-brain.nii.gz");
}

#[test]
fn mri_head_background_and_tissue_boundaries_are_found() {
    check_scan("mri-head-128x128x84.nrrd");
}

/// Each strong boundary's widget classifies a coherent region: its largest 26-connected
/// component holds at least half of the voxels it takes (speckle would not).
fn coherent_widgets(volume: &Volume, found: &[Boundary]) {
    let gradients = voltf_core::gradient::magnitude_volume(volume, &Progress::new()).unwrap();
    let g_max = gradients.iter().copied().fold(0.0_f32, f32::max);
    let domain = Domain2d::new(volume.range(), [0.0, f64::from(g_max)]);
    let [nx, ny, nz] = volume.dims();
    let widgets = suggested_widgets(found, 0.6);
    let strong: Vec<&Boundary> = found.iter().filter(|b| b.strong).collect();
    assert_eq!(widgets.len(), strong.len());
    for (widget, b) in widgets.iter().zip(strong) {
        let mut taken = vec![false; nx * ny * nz];
        for z in 0..nz {
            for y in 0..ny {
                for x in 0..nx {
                    let k = x + nx * (y + ny * z);
                    let p = [volume.value(x, y, z), f64::from(gradients[k])];
                    taken[k] = widget.weight_at(p, &domain) > 0.0;
                }
            }
        }
        let total = taken.iter().filter(|&&t| t).count();
        assert!(
            total > 100,
            "the widget of {:.1} takes {total} voxels",
            b.value
        );
        let largest = largest_component(&taken, [nx, ny, nz]);
        println!(
            "boundary at {:.1}: its widget takes {total} voxels, {largest} in the largest component",
            b.value
        );
        assert!(
            2 * largest >= total,
            "the widget of the boundary at {:.1}: its largest component holds {largest} of \
             {total} voxels",
            b.value
        );
    }
}

/// The size of the largest 26-connected component of `mask`.
fn largest_component(mask: &[bool], [nx, ny, nz]: [usize; 3]) -> usize {
    let mut seen = vec![false; mask.len()];
    let mut largest = 0;
    let mut stack = Vec::new();
    for start in 0..mask.len() {
        if !mask[start] || seen[start] {
            continue;
        }
        seen[start] = true;
        stack.push(start);
        let mut size = 0;
        while let Some(k) = stack.pop() {
            size += 1;
            let (x, y, z) = (k % nx, (k / nx) % ny, k / (nx * ny));
            for dz in -1_isize..=1 {
                for dy in -1_isize..=1 {
                    for dx in -1_isize..=1 {
                        let (Some(xx), Some(yy), Some(zz)) = (
                            x.checked_add_signed(dx),
                            y.checked_add_signed(dy),
                            z.checked_add_signed(dz),
                        ) else {
                            continue;
                        };
                        if xx >= nx || yy >= ny || zz >= nz {
                            continue;
                        }
                        let n = xx + nx * (yy + ny * zz);
                        if mask[n] && !seen[n] {
                            seen[n] = true;
                            stack.push(n);
                        }
                    }
                }
            }
        }
        largest = largest.max(size);
    }
    largest
}
