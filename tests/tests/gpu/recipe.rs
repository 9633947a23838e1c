//! The one recipe from preset to frame, and the shared device: `Recipe::new` against values
//! derived by hand from the preset and the volume, `GpuContext` handing every renderer of a
//! volume the same upload, and a frame from the shared upload equal to one from a renderer
//! that uploaded the volume itself.

#![allow(
    clippy::unwrap_used,
    clippy::float_cmp,
    reason = "test code: a panic is a failure, and exact values are the point"
)]

use std::sync::Arc;

use voltf_core::io::LoadOptions;
use voltf_core::preint::preintegrate_tf;
use voltf_core::preset::{PreintegrationMode, Preset};
use voltf_core::tf::{IsoSurface, OpacityNode};
use voltf_core::{Progress, Volume};
use voltf_render::{
    GpuContext, OrbitCamera, Recipe, Renderer, SceneTables, Technique, Uploaded, Versioned, View,
};
use voltf_tests::gpu::test_gpu;

/// The phantom: u16 values 0…4000, spacing 1 × 1 × 2.
fn phantom() -> Volume {
    voltf_core::io::load(
        "sample:phantom?size=24",
        &LoadOptions::default(),
        &Progress::new(),
    )
    .unwrap()
}

fn iso(value: f64, enabled: bool) -> IsoSurface {
    IsoSurface {
        value,
        front: [1.0, 0.5, 0.2, 0.8],
        back: [0.2, 0.5, 1.0, 0.8],
        enabled,
    }
}

/// Opacity 0 → 0.5 over [0, 4000], six iso-surfaces (one disabled), a 128² table, step ¾.
fn preset() -> Preset {
    let mut preset = Preset {
        value_range: Some([0.0, 4000.0]),
        iso: vec![
            iso(500.0, true),
            iso(1000.0, false),
            iso(1500.0, true),
            iso(2000.0, true),
            iso(2500.0, true),
            iso(3000.0, true),
        ],
        ..Preset::default()
    };
    preset.tf1d.opacity = vec![
        OpacityNode::linear(0.0, 0.0),
        OpacityNode::linear(4000.0, 0.5),
    ];
    preset.render.step = 0.75;
    preset.render.preintegration.size = 128;
    preset.render.preintegration.mode = PreintegrationMode::Fast;
    preset.render.shading.enabled = true;
    preset.render.background = [0.25, 0.5, 0.75];
    preset
}

fn view() -> View {
    View {
        camera: OrbitCamera::default(),
        size: [48, 40],
    }
}

#[test]
fn the_recipe_follows_the_preset_and_the_volume() {
    let volume = phantom();
    let preset = preset();
    let recipe = Recipe::new(&volume, &preset, Technique::Preintegrated);
    assert_eq!(recipe.range, [0.0, 4000.0]);
    // max(N, 1024) entries; the step is ¾ of the smallest spacing (1 of 1 × 1 × 2).
    assert_eq!(recipe.lut.rgba.len(), 1024);
    assert_eq!(recipe.params(&view()).step_len_world, 0.75);
    assert_eq!(recipe.params(&view()).size, [48, 40]);
    assert!(recipe.params(&view()).shading);
    assert_eq!(recipe.params(&view()).background, [0.25, 0.5, 0.75]);
    // Five enabled surfaces: the shader shades the first four at their crossing.
    assert_eq!(recipe.shaded_iso, vec![500.0, 1500.0, 2000.0, 2500.0]);
    assert_eq!(recipe.unshaded_iso, 1);
    let spec = recipe.table.as_ref().unwrap();
    assert_eq!(spec.params.size, 128);
    assert_eq!(spec.params.step_len_world, 0.75);
    assert_eq!(spec.params.mode, PreintegrationMode::Fast);
    assert_eq!(spec.iso.len(), 6);
    assert_eq!(
        spec.tf, recipe.preset.tf1d,
        "the table integrates the TF itself"
    );
    // The LUT's opacity at the top texel centre: 0.5 · (4000 − 4000/2048) / 4000.
    let top = recipe.lut.rgba[1023][3];
    assert!((f64::from(top) - 0.5 * (1.0 - 1.0 / 2048.0)).abs() < 1e-6);

    // Iso alone: the same table spec without the TF's opacity, colour kept.
    let iso = Recipe::new(&volume, &preset, Technique::Iso);
    let spec = iso.table.unwrap();
    for k in 0..=40 {
        let x = 100.0 * f64::from(k);
        assert_eq!(spec.tf.opacity_at(x), 0.0);
        assert_eq!(spec.tf.color_at(x), recipe.preset.tf1d.color_at(x));
    }
    // Post-classification needs no table; the 2D domain spans [0, max |∇|] (or [0, 1]).
    let post = Recipe::new(&volume, &preset, Technique::Post);
    assert!(post.table.is_none());
    assert_eq!(post.tf2d_domain(37.5).gradient, [0.0, 37.5]);
    assert_eq!(post.tf2d_domain(0.0).gradient, [0.0, 1.0]);
    assert_eq!(post.tf2d_domain(37.5).value, [0.0, 4000.0]);
}

#[test]
fn a_context_uploads_each_volume_once() {
    let Some(gpu) = test_gpu("a_context_uploads_each_volume_once") else {
        return;
    };
    let context = GpuContext::new(
        gpu.device.clone(),
        gpu.queue.clone(),
        voltf_render::RendererOptions::default(),
    );
    let volume = Arc::new(phantom());
    let other = Arc::new(phantom());
    let first = context.volume(&volume).unwrap();
    let second = context.volume(&volume).unwrap();
    assert!(Arc::ptr_eq(&first, &second));
    let renderer = context.renderer(&volume).unwrap();
    assert!(Arc::ptr_eq(renderer.gpu_volume(), &first));
    // An equal volume in another allocation is another volume.
    assert!(!Arc::ptr_eq(&context.volume(&other).unwrap(), &first));
    // The context holds uploads weakly: once no renderer uses one, it is freed.
    let weak = Arc::downgrade(&first);
    drop((first, second, renderer));
    assert!(weak.upgrade().is_none());
}

#[test]
fn a_frame_from_the_shared_upload_equals_one_from_its_own() {
    let Some(gpu) = test_gpu("a_frame_from_the_shared_upload_equals_one_from_its_own") else {
        return;
    };
    let volume = Arc::new(phantom());
    let recipe = Recipe::new(&volume, &preset(), Technique::Preintegrated);
    let spec = recipe.table.as_ref().unwrap();
    let table = preintegrate_tf(&spec.tf, &spec.iso, &spec.params, &Progress::new()).unwrap();
    let tables = SceneTables {
        lut: Some(Versioned {
            generation: 1,
            serial: 1,
            value: Arc::new(recipe.lut.clone()),
        }),
        table: Some(Versioned {
            generation: 1,
            serial: 2,
            value: Arc::new(table),
        }),
        tf2d: None,
        environment: None,
        channels: None,
        labels: None,
        label_styles: None,
        table_iso: recipe.shaded_iso.clone().into(),
    };
    let context = GpuContext::new(
        gpu.device.clone(),
        gpu.queue.clone(),
        voltf_render::RendererOptions::default(),
    );
    // The viewport's renderer holds the upload while the export renders from it.
    let _viewport = context.renderer(&volume).unwrap();
    let shared = context
        .render_image(&volume, &tables, &recipe.params(&view()))
        .unwrap();

    let mut own = Renderer::new(&gpu.device, &gpu.queue, &volume).unwrap();
    Uploaded::default()
        .sync(&mut own, &volume, &tables, Technique::Preintegrated)
        .unwrap();
    let alone = own.render(&recipe.params(&view())).unwrap();
    assert_eq!(shared, alone);
    // Not a blank frame: the volume covers the centre, the corner shows the background.
    assert_ne!(shared.pixel(24, 20), shared.pixel(0, 0));
}

#[test]
fn two_contexts_upload_with_their_own_budgets() {
    let Some(gpu) = test_gpu("two_contexts_upload_with_their_own_budgets") else {
        return;
    };
    let volume = Arc::new(phantom());
    let roomy = GpuContext::new(
        gpu.device.clone(),
        gpu.queue.clone(),
        voltf_render::RendererOptions::default(),
    );
    // 24³ voxels take 54 KiB as r32float: 8 KiB holds one eighth of them (downsampled by 2).
    let tight_options = voltf_render::RendererOptions {
        max_texture_bytes: 8 << 10,
        bricking: voltf_render::Bricking::Never,
        gradient_texture: false,
        ..voltf_render::RendererOptions::default()
    };
    let other = gpu.another_device();
    let tight = GpuContext::new(other.device.clone(), other.queue.clone(), tight_options);
    let whole = roomy.volume(&volume).unwrap();
    let small = tight.volume(&volume).unwrap();
    assert_eq!(whole.texture.downsample, 1);
    assert_eq!(whole.texture.dims, [24, 24, 24]);
    assert_eq!(small.texture.downsample, 2);
    assert_eq!(small.texture.dims, [12, 12, 12]);
    assert_eq!(tight.options(), tight_options);
    // New options apply to later uploads only.
    roomy.set_options(tight_options);
    assert_eq!(roomy.volume(&volume).unwrap().texture.downsample, 1);
    let later = Arc::new(phantom());
    assert_eq!(roomy.volume(&later).unwrap().texture.downsample, 2);
}
