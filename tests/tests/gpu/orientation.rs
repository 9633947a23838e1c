//! Patient orientation: one asymmetric object written by nibabel (NIfTI, array axes L, I, A)
//! and by pydicom (an LPS axial series in shuffled files) renders the same from every named
//! view, and each view shows the object's parts on the sides derived by hand from where the
//! generator put them (`tests/data/orientation/make_pair.py`).

#![allow(clippy::unwrap_used, reason = "test code: a panic is a failure")]

use std::sync::Arc;

use voltf_core::io::LoadOptions;
use voltf_core::preset::Preset;
use voltf_core::tf::{ColorNode, OpacityNode};
use voltf_core::{Progress, Volume};
use voltf_render::{AnatomicalView, GpuContext, Image, OrbitCamera, Placement, Technique, View};
use voltf_tests::data::test_file;
use voltf_tests::gpu::test_gpu;

const SIZE: u32 = 96;

fn load(name: &str) -> Arc<Volume> {
    let path = test_file(&format!("orientation/{name}"));
    Arc::new(
        voltf_core::io::load(
            &path.to_string_lossy(),
            &LoadOptions::default(),
            &Progress::new(),
        )
        .unwrap(),
    )
}

/// Body (400) faint blue, spheres (1000) red, rod (1600) green: no boundary between two other
/// parts passes through the rod's colour.
fn preset() -> Preset {
    let mut preset = Preset {
        value_range: Some([0.0, 1600.0]),
        opacity_unit_distance: 2.0,
        ..Preset::default()
    };
    preset.tf1d.opacity = vec![
        OpacityNode::linear(0.0, 0.0),
        OpacityNode::linear(300.0, 0.0),
        OpacityNode::linear(400.0, 0.02),
        OpacityNode::linear(600.0, 0.02),
        OpacityNode::linear(1000.0, 0.6),
        OpacityNode::linear(1600.0, 0.9),
    ];
    preset.tf1d.colors = vec![
        ColorNode {
            x: 400.0,
            rgb: [0.3, 0.5, 1.0],
        },
        ColorNode {
            x: 1000.0,
            rgb: [1.0, 0.3, 0.2],
        },
        ColorNode {
            x: 1250.0,
            rgb: [1.0, 0.3, 0.2],
        },
        ColorNode {
            x: 1600.0,
            rgb: [0.2, 1.0, 0.3],
        },
    ];
    preset.render.technique = Technique::Post;
    preset.render.step = 0.5;
    preset.render.shading.enabled = false;
    preset
}

fn render(context: &GpuContext, volume: &Arc<Volume>, view: AnatomicalView) -> Image {
    voltf_tests::gpu::render_with_lut(
        context,
        volume,
        &preset(),
        Technique::Post,
        &View {
            camera: OrbitCamera::looking_from(view),
            size: [SIZE, SIZE],
        },
    )
}

/// The centroid (x, y from the top, as fractions of the image) of the rod's green pixels.
fn green_centroid(image: &Image) -> [f64; 2] {
    let (mut sx, mut sy, mut n) = (0.0, 0.0, 0.0);
    for y in 0..SIZE {
        for x in 0..SIZE {
            let [r, g, b, _] = image.pixel(x, y).map(i32::from);
            if g > r + 30 && g > b + 10 {
                sx += f64::from(x) + 0.5;
                sy += f64::from(y) + 0.5;
                n += 1.0;
            }
        }
    }
    assert!(n >= 8.0, "the rod is visible ({n} green pixels)");
    [sx / n / f64::from(SIZE), sy / n / f64::from(SIZE)]
}

#[test]
fn a_nifti_and_a_dicom_series_of_one_object_render_alike_from_every_view() {
    let Some(gpu) =
        test_gpu("a_nifti_and_a_dicom_series_of_one_object_render_alike_from_every_view")
    else {
        return;
    };
    let nifti = load("object.nii.gz");
    let dicom = load("object-dicom");
    // Different arrays (axes permuted and flipped), one object.
    assert_eq!(nifti.dims(), [40, 36, 44]);
    assert_eq!(dicom.dims(), [40, 44, 36]);
    assert!(Placement::of(&nifti).patient && Placement::of(&dicom).patient);
    let context = GpuContext::new(
        gpu.device.clone(),
        gpu.queue.clone(),
        voltf_render::RendererOptions::default(),
    );
    for view in AnatomicalView::ALL {
        let a = render(&context, &nifti, view);
        let b = render(&context, &dicom, view);
        let (mut worst, mut differing) = (0, 0);
        for (p, q) in a.rgba8.iter().zip(&b.rgba8) {
            let d = p.abs_diff(*q);
            worst = worst.max(d);
            differing += usize::from(d > 0);
        }
        // Samples fall on the same physical points; only float rounding in the two
        // placements differs.
        assert!(
            worst <= 2 && differing * 100 <= a.rgba8.len(),
            "view {}: largest difference {worst}, {differing} channels differ",
            view.letter()
        );

        // The rod lies posterior on the patient's left (R = −20, A = −22 mm, radius 5 mm, along S).
        let [x, y] = green_centroid(&a);
        let (left, right, bottom) = (x < 0.45, x > 0.55, y > 0.55);
        let expected = match view {
            // From the front the patient's left is on the screen's right, and from the left
            // side posterior is on the right; from behind and from the right, on the left.
            AnatomicalView::Anterior | AnatomicalView::Left => right,
            AnatomicalView::Posterior | AnatomicalView::Right => left,
            // From above (anterior up) the patient's left is on the screen's left and
            // posterior at the bottom; from below, left is on the right.
            AnatomicalView::Superior => left && bottom,
            AnatomicalView::Inferior => right && bottom,
        };
        assert!(
            expected,
            "view {}: the rod's centroid is at ({x:.2}, {y:.2})",
            view.letter()
        );
    }
}

/// Head up: from the front the small sphere (superior, S = +20 mm) is the highest red part,
/// above the image's middle; upside down it would be below.
#[test]
fn the_anterior_view_has_the_head_up() {
    let Some(gpu) = test_gpu("the_anterior_view_has_the_head_up") else {
        return;
    };
    let context = GpuContext::new(
        gpu.device.clone(),
        gpu.queue.clone(),
        voltf_render::RendererOptions::default(),
    );
    let image = render(&context, &load("object-dicom"), AnatomicalView::Anterior);
    let top_red = (0..SIZE).find(|&y| {
        (0..SIZE).any(|x| {
            let [r, g, b, _] = image.pixel(x, y).map(i32::from);
            r > g + 40 && r > b + 40
        })
    });
    let top_red = top_red.unwrap();
    assert!(
        f64::from(top_red) < 0.35 * f64::from(SIZE),
        "highest red row {top_red}"
    );
}

/// The axis codes voltf reads agree with the writers': nibabel's `aff2axcodes` of the NIfTI
/// affine is (L, I, A) (printed by `make_pair.py`), and the DICOM series runs columns towards
/// L, rows towards P and slices (sorted by position) towards S.
#[test]
fn the_files_axis_codes_are_the_writers() {
    let codes = |v: &Volume| {
        v.orientation()
            .and_then(voltf_core::Orientation::axis_codes)
    };
    assert_eq!(codes(&load("object.nii.gz")), Some(['L', 'I', 'A']));
    assert_eq!(codes(&load("object-dicom")), Some(['L', 'P', 'S']));
}
