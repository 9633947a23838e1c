//! Golden images: every technique (and shading, a clip box with the outline, the tricubic
//! filter, MIP, orthographic projection, shadows, translucent shadows and ambient occlusion; MinIP and the average of the phantom fall mostly below
//! its TF's window and are checked against their CPU reference in `intensity.rs` instead) rendered on lavapipe from `sample:phantom?size=48` at 96 × 96 px and compared with
//! the PNGs in `tests/golden/`, tolerantly (see [`MAX_CHANNEL_DIFF`]).
//!
//! `UPDATE_GOLDEN=1 cargo test --release -p voltf-tests --test gpu golden` rewrites the PNGs; look
//! at every one before committing it.

#![allow(
    clippy::unwrap_used,
    clippy::print_stderr,
    reason = "test code: a panic is a failure, and the measured numbers are printed"
)]

use std::path::PathBuf;

use voltf_core::io::LoadOptions;
use voltf_core::preint::{PreintParams, preintegrate};
use voltf_core::tf::{Domain2d, IsoSurface, Lut1d, Table2d};
use voltf_core::{Progress, Volume};
use voltf_render::{
    ClipBox, Filter, Image, Light, Occlusion, OrbitCamera, Projection, RenderParams, Renderer,
    Shadows, Technique,
};
use voltf_tests::gpu::test_gpu;

/// Tolerances, in 8-bit levels, kept here only. Lavapipe gave bit-identical frames run to run
/// (0 levels over repeated runs of this test on one machine, and with `LP_NUM_THREADS=1`
/// against the default thread count); another LLVM or CPU vector width
/// may round differently, mostly at silhouettes and iso-surface edges, so a pixel may differ
/// by up to `MAX_CHANNEL_DIFF` on any channel, at most `MAX_DIFFERING_FRACTION` of the pixels
/// may differ by more than `SMALL_DIFF`, and the RMSE over all channels must stay under
/// `MAX_RMSE`.
const MAX_CHANNEL_DIFF: u8 = 64;
/// A difference at or below this counts as rounding.
const SMALL_DIFF: u8 = 3;
/// The share of pixels allowed to differ by more than [`SMALL_DIFF`].
const MAX_DIFFERING_FRACTION: f64 = 0.02;
/// The largest RMSE over all channels.
const MAX_RMSE: f64 = 1.5;

/// The image size, pixels.
const SIZE: [u32; 2] = [96, 96];

fn golden_dir() -> PathBuf {
    voltf_tests::data::workspace_root().join("tests/golden")
}

fn phantom() -> Volume {
    voltf_core::io::load(
        "sample:phantom?size=48",
        &LoadOptions::default(),
        &Progress::new(),
    )
    .unwrap()
}

/// Piecewise-linear interpolation through `(x, value)` points, clamped at the ends.
fn piecewise(points: &[(f64, f64)], x: f64) -> f64 {
    let Some(&(x0, v0)) = points.first() else {
        return 0.0;
    };
    if x <= x0 {
        return v0;
    }
    for w in points.windows(2) {
        let ((a, va), (b, vb)) = (w[0], w[1]);
        if x <= b {
            return va + (vb - va) * (x - a) / (b - a);
        }
    }
    points.last().map_or(0.0, |p| p.1)
}

/// The phantom's TF over [0, 4000]: faint tissue, reddish vessels, opaque bone.
fn phantom_lut() -> Lut1d {
    let range = [0.0, 4000.0];
    let n = 512;
    let opacity = [
        (0.0, 0.0),
        (800.0, 0.0),
        (1000.0, 0.02),
        (1200.0, 0.02),
        (1600.0, 0.4),
        (2400.0, 0.8),
        (4000.0, 1.0),
    ];
    let red = [(0.0, 0.9), (1700.0, 1.0), (2600.0, 1.0)];
    let green = [(0.0, 0.7), (1300.0, 0.5), (1700.0, 0.1), (2600.0, 1.0)];
    let blue = [(0.0, 0.6), (1300.0, 0.4), (1700.0, 0.1), (2600.0, 0.9)];
    let rgba = (0..n)
        .map(|k| {
            let x = Lut1d::texel_center(range, n, k);
            [
                piecewise(&red, x) as f32,
                piecewise(&green, x) as f32,
                piecewise(&blue, x) as f32,
                piecewise(&opacity, x) as f32,
            ]
        })
        .collect();
    Lut1d { range, rgba }
}

/// The bone shell and the vessels as iso-surfaces.
fn phantom_iso() -> [IsoSurface; 2] {
    [
        IsoSurface {
            value: 2000.0,
            front: [1.0, 0.95, 0.85, 1.0],
            back: [0.8, 0.3, 0.2, 1.0],
            enabled: true,
        },
        IsoSurface {
            value: 600.0,
            front: [0.4, 0.6, 1.0, 0.25],
            back: [0.4, 0.6, 1.0, 0.25],
            enabled: true,
        },
    ]
}

/// A 2D TF that shows boundaries: opaque where |∇| is large, coloured by value.
fn phantom_tf2d(gradient_max: f64) -> Table2d {
    let (width, height) = (128, 64);
    let rgba = (0..height)
        .flat_map(|j| {
            (0..width).map(move |i| {
                let v = (i as f64 + 0.5) / width as f64;
                let g = (j as f64 + 0.5) / height as f64;
                // Boundaries inside the torso (values above the tissue's), not its skin.
                let inside = ((v - 0.3) / 0.05).clamp(0.0, 1.0);
                let a = ((g - 0.1) / 0.2).clamp(0.0, 1.0) * 0.8 * inside;
                [v as f32 * 1.5, 1.0 - v as f32, 0.4, a as f32]
            })
        })
        .collect();
    Table2d {
        domain: Domain2d {
            value: [0.0, 4000.0],
            gradient: [0.0, gradient_max],
        },
        width,
        height,
        depth: 1,
        third_range: [0.0, 1.0],
        axis: voltf_core::tf::two_d::Axis::GradientMagnitude,
        third: None,
        rgba,
    }
}

/// One golden frame.
struct Case {
    name: &'static str,
    params: RenderParams,
    /// The table holds only the iso-surfaces (the 1D TF's opacity is zeroed).
    iso_only: bool,
}

fn cases() -> Vec<Case> {
    let base = RenderParams {
        size: SIZE,
        camera: OrbitCamera {
            azimuth_deg: 30.0,
            elevation_deg: 20.0,
            zoom: 1.3,
            pan: [0.0; 2],
        },
        step_len_world: 1.0,
        opacity_unit_distance: 1.0,
        background: [0.05, 0.05, 0.1],
        ..RenderParams::default()
    };
    let with = |technique, shading| RenderParams {
        technique,
        shading,
        ..base
    };
    let case = |name, params| Case {
        name,
        params,
        iso_only: false,
    };
    vec![
        case("pre", with(Technique::Pre, false)),
        case("post", with(Technique::Post, false)),
        case("preintegrated", with(Technique::Preintegrated, false)),
        case("tf2d", with(Technique::Tf2d, false)),
        Case {
            name: "iso",
            params: with(Technique::Iso, false),
            iso_only: true,
        },
        case("post_shaded", with(Technique::Post, true)),
        case("preintegrated_shaded", with(Technique::Preintegrated, true)),
        case("tf2d_shaded", with(Technique::Tf2d, true)),
        Case {
            name: "iso_shaded_fixed_light",
            params: RenderParams {
                light: Light::Fixed {
                    direction: [1.0, -1.0, -0.5],
                },
                ..with(Technique::Iso, true)
            },
            iso_only: true,
        },
        case(
            "clipped_outline",
            RenderParams {
                clip: ClipBox {
                    min: [0.0, 0.0, 0.35],
                    max: [0.6, 1.0, 1.0],
                },
                outline: Some([1.0, 0.85, 0.2]),
                camera: OrbitCamera {
                    zoom: 1.0,
                    pan: [0.0; 2],
                    ..base.camera
                },
                ..with(Technique::Preintegrated, true)
            },
        ),
        case(
            "post_tricubic_shaded",
            RenderParams {
                filter: Filter::TricubicBspline,
                ..with(Technique::Post, true)
            },
        ),
        case("mip", with(Technique::Mip, false)),
        case(
            "clip_plane_outline",
            RenderParams {
                clip_planes: {
                    let mut planes = [voltf_render::ClipPlane::default(); 6];
                    planes[0] = voltf_render::ClipPlane {
                        point: [0.5, 0.45, 0.5],
                        normal: [-0.6, 0.5, -0.62],
                        enabled: true,
                    };
                    planes
                },
                outline: Some([1.0, 0.85, 0.2]),
                ..with(Technique::Preintegrated, true)
            },
        ),
        case(
            "post_orthographic",
            RenderParams {
                projection: Projection::Orthographic,
                ..with(Technique::Post, false)
            },
        ),
        case(
            "post_shaded_shadows",
            RenderParams {
                light: Light::Fixed {
                    direction: [0.6, -1.0, -0.3],
                },
                shadows: Some(Shadows {
                    strength: 1.0,
                    softness: 0.0,
                }),
                ..with(Technique::Post, true)
            },
        ),
        case(
            "preintegrated_translucent_shadows",
            RenderParams {
                light: Light::Fixed {
                    direction: [0.6, -1.0, -0.3],
                },
                shadows: Some(Shadows {
                    strength: 0.9,
                    softness: 0.8,
                }),
                ..with(Technique::Preintegrated, true)
            },
        ),
        Case {
            name: "iso_shaded_shadows_occlusion",
            params: RenderParams {
                light: Light::Fixed {
                    direction: [1.0, -1.0, -0.5],
                },
                shadows: Some(Shadows {
                    strength: 0.8,
                    softness: 0.0,
                }),
                occlusion: Some(Occlusion {
                    radius_world: 4.0,
                    strength: 0.9,
                }),
                ..with(Technique::Iso, true)
            },
            iso_only: true,
        },
        case(
            "post_occlusion",
            RenderParams {
                occlusion: Some(Occlusion {
                    radius_world: 4.0,
                    strength: 1.0,
                }),
                ..with(Technique::Post, false)
            },
        ),
    ]
}

fn encode_png(image: &Image) -> Vec<u8> {
    voltf::png::encode_rgba8(image.size, &image.rgba8).unwrap()
}

/// How `got` differs from `want`: (largest channel difference, share of pixels beyond
/// [`SMALL_DIFF`], RMSE over all channels).
fn difference(got: &[u8], want: &[u8]) -> (u8, f64, f64) {
    let mut worst = 0u8;
    let mut differing = 0usize;
    let mut sum_sq = 0.0;
    for (g, w) in got.chunks_exact(4).zip(want.chunks_exact(4)) {
        let d = g
            .iter()
            .zip(w)
            .map(|(&a, &b)| a.abs_diff(b))
            .max()
            .unwrap_or(0);
        worst = worst.max(d);
        if d > SMALL_DIFF {
            differing += 1;
        }
        sum_sq += g
            .iter()
            .zip(w)
            .map(|(&a, &b)| (f64::from(a) - f64::from(b)).powi(2))
            .sum::<f64>();
    }
    let pixels = (got.len() / 4).max(1);
    (
        worst,
        differing as f64 / pixels as f64,
        (sum_sq / got.len().max(1) as f64).sqrt(),
    )
}

#[test]
fn frames_match_the_golden_images() {
    let Some(gpu) = test_gpu("frames_match_the_golden_images") else {
        return;
    };
    let update = std::env::var("UPDATE_GOLDEN").is_ok_and(|v| v.trim() == "1");
    let volume = phantom();
    let mut renderer = Renderer::new(&gpu.device, &gpu.queue, &volume).unwrap();
    let lut = phantom_lut();
    renderer.set_tf_lut(&lut).unwrap();
    renderer.set_preclassified(&volume, &lut).unwrap();
    let gradient_max =
        voltf_core::gradient::max_gradient_magnitude(&volume, &Progress::new()).unwrap();
    renderer.set_tf2d(&phantom_tf2d(gradient_max)).unwrap();
    let iso = phantom_iso();
    let table =
        |lut: &Lut1d| preintegrate(lut, &iso, &PreintParams::new(256, lut.range, 1.0)).unwrap();
    let full_table = table(&lut);
    let mut iso_lut = lut.clone();
    for entry in &mut iso_lut.rgba {
        entry[3] = 0.0;
    }
    let iso_table = table(&iso_lut);
    renderer.set_iso_values(&iso.map(|s| s.value)).unwrap();

    let dir = golden_dir();
    let mut failures = Vec::new();
    for case in cases() {
        renderer
            .set_preint_table(if case.iso_only {
                &iso_table
            } else {
                &full_table
            })
            .unwrap();
        let image = renderer.render(&case.params).unwrap();
        // The frame must show the phantom, not a blank background.
        let background = image.pixel(0, 0);
        let content = image
            .rgba8
            .chunks_exact(4)
            .filter(|p| p.iter().zip(background).any(|(&a, b)| a.abs_diff(b) > 8))
            .count();
        assert!(
            content > 500,
            "{}: only {content} px show the volume",
            case.name
        );
        let path = dir.join(format!("{}.png", case.name));
        if update {
            std::fs::create_dir_all(&dir).unwrap();
            std::fs::write(&path, encode_png(&image)).unwrap();
            eprintln!("wrote {}", path.display());
            continue;
        }
        let Ok(golden) = image::open(&path) else {
            failures.push(format!(
                "{}: missing; run UPDATE_GOLDEN=1 cargo test --release -p voltf-tests --test \
                 golden",
                path.display()
            ));
            continue;
        };
        let golden = golden.to_rgba8();
        if golden.dimensions() != (image.size[0], image.size[1]) {
            failures.push(format!(
                "{}: golden is {:?}, the frame {:?}",
                case.name,
                golden.dimensions(),
                image.size
            ));
            continue;
        }
        let (worst, fraction, rmse) = difference(&image.rgba8, golden.as_raw());
        eprintln!(
            "{}: largest channel difference {worst}, {:.2} % of pixels beyond {SMALL_DIFF}, \
             RMSE {rmse:.3} levels",
            case.name,
            100.0 * fraction
        );
        if worst > MAX_CHANNEL_DIFF || fraction > MAX_DIFFERING_FRACTION || rmse > MAX_RMSE {
            let actual = std::env::temp_dir().join(format!("voltf-golden-{}.png", case.name));
            std::fs::write(&actual, encode_png(&image)).unwrap();
            failures.push(format!(
                "{}: largest difference {worst} (≤ {MAX_CHANNEL_DIFF}), {:.2} % beyond \
                 {SMALL_DIFF} (≤ {:.2} %), RMSE {rmse:.3} (≤ {MAX_RMSE}); the frame is at {}",
                case.name,
                100.0 * fraction,
                100.0 * MAX_DIFFERING_FRACTION,
                actual.display()
            ));
        }
    }
    assert!(
        failures.is_empty(),
        "golden mismatches:\n{}",
        failures.join("\n")
    );
}

#[test]
fn the_comparison_catches_a_changed_frame() {
    // The tolerances are not so loose that a visibly different frame passes: a frame one
    // level off everywhere passes, the same frame with a 6 × 6 px block changed does not.
    let n = (SIZE[0] * SIZE[1] * 4) as usize;
    let want = vec![100u8; n];
    let mut got: Vec<u8> = want.iter().map(|v| v + 1).collect();
    let (worst, fraction, rmse) = difference(&got, &want);
    assert!(worst <= MAX_CHANNEL_DIFF && fraction <= MAX_DIFFERING_FRACTION && rmse <= MAX_RMSE);
    for y in 40..46 {
        for x in 40..46 {
            let i = ((y * SIZE[0] + x) * 4) as usize;
            got[i] = 200;
        }
    }
    let (worst, fraction, rmse) = difference(&got, &want);
    assert!(worst > MAX_CHANNEL_DIFF || fraction > MAX_DIFFERING_FRACTION || rmse > MAX_RMSE);
}

/// The 2D TF "Suggest" gives for the real head CT (`voltf suggest --2d`), rendered as `voltf
/// render` does from the front: the skin surface (red) over the skull (yellow and blue), no
/// speckled cloud. The golden image was looked at; `UPDATE_GOLDEN=1` rewrites it.
#[test]
fn the_ct_suggestion_shows_the_skin_surface() {
    if test_gpu("the_ct_suggestion_shows_the_skin_surface").is_none() {
        return;
    }
    let update = std::env::var("UPDATE_GOLDEN").is_ok_and(|v| v.trim() == "1");
    let path = voltf_tests::data::workspace_root().join("tests/data/ct-head-headsq.nrrd");
    let progress = Progress::new();
    let volume =
        voltf_core::io::load(path.to_str().unwrap(), &LoadOptions::default(), &progress).unwrap();
    let histogram = voltf_core::histogram::histogram_1d(&volume, 256, &progress).unwrap();
    let stats = voltf_core::histogram::boundary::boundary_stats(&volume, 256, &progress).unwrap();
    let suggestion = voltf::cli::suggest::suggest(
        volume.name(),
        volume.diagonal_world(),
        &histogram,
        &stats,
        1.0,
        0.6,
        true,
    )
    .unwrap();
    let words: Vec<String> = [
        "ct",
        "--preset",
        "(in memory)",
        "--out",
        "(in memory).png",
        "--size",
        "128x128",
        "--view",
        "A",
    ]
    .map(str::to_owned)
    .to_vec();
    let args = voltf::cli::render::render_args(&words).unwrap();
    let (size, rgba) =
        voltf::cli::render::render_image(&args, std::sync::Arc::new(volume), suggestion.preset)
            .unwrap();
    let golden_path = golden_dir().join("suggest_ct_tf2d.png");
    let png = voltf::png::encode_rgba8(size, &rgba).unwrap();
    if update {
        std::fs::write(&golden_path, &png).unwrap();
        eprintln!("wrote {}", golden_path.display());
        return;
    }
    let golden = image::open(&golden_path).unwrap().to_rgba8();
    assert_eq!(golden.dimensions(), (size[0], size[1]));
    let (worst, fraction, rmse) = difference(&rgba, golden.as_raw());
    eprintln!(
        "suggest_ct_tf2d: largest channel difference {worst}, {:.2} % of pixels beyond \
         {SMALL_DIFF}, RMSE {rmse:.3} levels",
        100.0 * fraction
    );
    if worst > MAX_CHANNEL_DIFF || fraction > MAX_DIFFERING_FRACTION || rmse > MAX_RMSE {
        let actual = std::env::temp_dir().join("voltf-golden-suggest_ct_tf2d.png");
        std::fs::write(&actual, &png).unwrap();
        panic!(
            "suggest_ct_tf2d: largest difference {worst}, {:.2} % beyond {SMALL_DIFF}, RMSE \
             {rmse:.3}; the frame is at {}",
            100.0 * fraction,
            actual.display()
        );
    }
}
