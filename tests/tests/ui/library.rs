//! The preset library pane in the workbench: thumbnails render on the current volume in the
//! background (each equal to a frame rendered directly with the same preset), clicking one
//! applies it as one undo step, and the user's presets save, rename and delete in the config
//! folder; opening another volume renders them again.

#![allow(
    clippy::unwrap_used,
    clippy::float_cmp,
    reason = "test code: a panic is a failure, and exact values are the point"
)]

use std::sync::Arc;

use egui_kittest::Harness;
use egui_kittest::kittest::Queryable as _;
use voltf::gui::Workbench;
use voltf::gui::dock::{Dock, Pane};
use voltf::gui::library::thumbnails::THUMBNAIL_PX;
use voltf::gui::workbench::session::LIBRARY_DIR;
use voltf_render::{GpuContext, Recipe, SceneTables, View};
use voltf_tests::gpu::test_gpu;

use super::support::wait_until;

fn harness(config: &std::path::Path) -> Harness<'static, Workbench> {
    let mut harness = Harness::builder()
        .with_size(egui::vec2(1400.0, 860.0))
        .build_ui_state(
            |ui, workbench: &mut Workbench| workbench.ui(ui),
            Workbench::default(),
        );
    harness
        .state_mut()
        .start_session(Some(config.join("session.json")));
    harness
}

fn open(harness: &mut Harness<'_, Workbench>, volume: &str) {
    let ctx = harness.ctx.clone();
    harness.state_mut().open(&ctx, volume);
    wait_until(harness, "loading", |wb| {
        !wb.is_busy() && wb.loaded().is_some()
    });
}

/// The frame the thumbnail should be: the preset rendered directly at the thumbnail's size.
fn direct_render(wb: &Workbench, preset: &voltf_core::preset::Preset) -> voltf_render::Image {
    let loaded = wb.loaded().unwrap();
    let volume = Arc::clone(&loaded.volume);
    let view = View {
        camera: wb.viewport.camera,
        size: [THUMBNAIL_PX, THUMBNAIL_PX],
    };
    let recipe = Recipe::new(&volume, preset, preset.render.technique);
    let spec = recipe.table.clone().unwrap();
    let table = voltf_core::preint::preintegrate_tf(
        &spec.tf,
        &spec.iso,
        &spec.params,
        &voltf_core::Progress::new(),
    )
    .unwrap();
    let gradient_max = loaded.histogram_2d.gradient_range[1];
    let tables = SceneTables::of_recipe(
        &recipe,
        &voltf_render::FieldRanges::gradient(gradient_max),
        Some(table),
        1,
    );
    let gpu = GpuContext::headless(
        voltf_render::device::AdapterPreference::Hardware,
        wb.budget.options(),
    )
    .unwrap();
    gpu.render_image(&loaded.scene, &tables, &recipe.params(&view))
        .unwrap()
}

/// The largest difference of two frames' bytes, levels.
fn worst_difference(a: &voltf_render::Image, b: &voltf_render::Image) -> u8 {
    a.rgba8
        .iter()
        .zip(&b.rgba8)
        .map(|(x, y)| x.abs_diff(*y))
        .max()
        .unwrap()
}

#[test]
fn thumbnails_render_on_the_volume_and_a_click_applies_one_undo_step() {
    if test_gpu("library thumbnails").is_none() {
        return;
    }
    let config = tempfile::tempdir().unwrap();
    let mut harness = harness(config.path());
    open(&mut harness, "sample:phantom?size=48");
    harness.get_by_label("Library").click();
    harness.run_steps(2);
    let names = harness.state().library.builtin_names();
    assert!(names.len() >= 7, "{names:?}");
    wait_until(&mut harness, "the built-in thumbnails", |wb| {
        wb.library.thumbnail_count() == names.len() && !wb.library.is_rendering()
    });

    // Each thumbnail is the preset's frame on this volume.
    let wb = harness.state();
    let histogram = &wb.loaded().unwrap().histogram_1d;
    let bone = wb.library.preset_for("CT bone", histogram).unwrap();
    // The phantom holds no value below −500: CT presets move up by 1000 HU.
    let design = &voltf_core::preset::library::builtin::all()[0].preset;
    assert_eq!(bone.tf1d.opacity[1].x, design.tf1d.opacity[1].x + 1000.0);
    let thumbnail = wb.library.thumbnail("CT bone").unwrap();
    let direct = direct_render(wb, &bone);
    assert_eq!(thumbnail.size, direct.size);
    let worst = worst_difference(thumbnail, &direct);
    assert!(
        worst <= 2,
        "thumbnail differs from the direct frame by {worst} levels"
    );
    let skin = wb.library.thumbnail("CT skin").unwrap();
    assert_ne!(
        skin.rgba8, thumbnail.rgba8,
        "different presets, different pictures"
    );

    // Click applies, one undo step.
    let before = harness.state().doc.preset().clone();
    harness.get_by_label("Apply preset CT bone").click();
    harness.run_steps(2);
    assert_eq!(harness.state().doc.preset(), &bone);
    harness.state_mut().doc.undo();
    assert_eq!(harness.state().doc.preset(), &before);

    // Another volume: the thumbnails are dropped and rendered again on it.
    open(&mut harness, "sample:hydrogen?size=24");
    harness.run_steps(2);
    assert!(harness.state().library.thumbnail_count() < names.len());
    wait_until(&mut harness, "the thumbnails on the new volume", |wb| {
        wb.library.thumbnail_count() == names.len()
    });
}

#[test]
fn the_users_presets_save_rename_and_delete_in_the_config_folder() {
    if test_gpu("library files").is_none() {
        return;
    }
    let config = tempfile::tempdir().unwrap();
    let folder = config.path().join(LIBRARY_DIR);
    let mut harness = harness(config.path());
    open(&mut harness, "sample:hydrogen?size=24");
    harness
        .state_mut()
        .doc
        .edit("rename", |p| p.name = "work in progress".into());
    // The library as one large pane (clicks land on what is on screen).
    let mut dock = Dock::tabs(&Pane::ALL);
    dock.show(Pane::Library);
    harness.state_mut().dock = dock;
    harness.run_steps(2);
    harness.state_mut().library.save_name = "My hydrogen".into();
    harness.get_by_label("Save to library").click();
    harness.run_steps(2);
    let saved = folder.join("my-hydrogen.json");
    assert!(saved.is_file(), "{} not written", saved.display());
    let on_disk = voltf_core::preset::files::load(&saved, None, None)
        .unwrap()
        .preset;
    assert_eq!(on_disk.name, "My hydrogen");
    assert_eq!(on_disk.tf1d, harness.state().doc.preset().tf1d);
    wait_until(&mut harness, "the saved preset's thumbnail", |wb| {
        wb.library.thumbnail("My hydrogen").is_some()
    });

    harness.get_by_label("Rename").click();
    harness.run_steps(3);

    // The old name is selected: typing replaces it.
    harness.get_by_label("new name").type_text("Renamed");
    harness.run_steps(1);
    harness.get_by_label("OK").click();
    harness.run_steps(3);
    assert!(!saved.exists());
    assert!(folder.join("renamed.json").is_file());
    assert_eq!(
        harness.state().library.user_presets()[0].preset.name,
        "Renamed"
    );

    harness.get_by_label("Delete").click();
    harness.run_steps(2);
    assert!(folder.join("renamed.json").is_file(), "asks first");
    harness.get_by_label("Really delete").click();
    harness.run_steps(2);
    assert!(!folder.join("renamed.json").exists());
    assert!(harness.state().library.user_presets().is_empty());
}

/// On a multi-channel image a saved preset with `channels` gets a thumbnail of every channel
/// it shows, drawn together: the frame rendered directly from the channels and their tables.
#[test]
fn a_channel_presets_thumbnail_draws_its_channels() {
    if test_gpu("library channel thumbnails").is_none() {
        return;
    }
    let config = tempfile::tempdir().unwrap();
    let mut harness = harness(config.path());
    let zarr = voltf_tests::data::test_data().join("channels/two-channel.zarr");
    open(&mut harness, zarr.to_str().unwrap());
    let preset = harness.state().doc.preset().clone();
    assert_eq!(preset.channels.len(), 2, "a TF per channel");
    harness
        .state_mut()
        .library
        .save(&preset, "Two channels")
        .unwrap();
    harness.get_by_label("Library").click();
    harness.run_steps(2);
    wait_until(&mut harness, "the channel preset's thumbnail", |wb| {
        wb.library.thumbnail("Two channels").is_some()
    });
    let wb = harness.state();
    let saved = &wb.library.user_presets()[0].preset;
    let loaded = wb.loaded().unwrap();
    let channels = loaded.channels.as_ref().unwrap();
    let drawn = voltf_render::DrawnChannels::of_shared(&channels.volumes, saved).unwrap();
    let first = Arc::clone(&drawn.channels()[0].1);
    let technique = saved.render.technique;
    let recipe = Recipe::new(&first, saved, technique);
    let ranges = loaded.field_ranges();
    let (channel_tables, failed) = voltf_render::ChannelTables::build(
        voltf_render::channel_recipes(saved, &drawn, technique, &ranges),
        technique,
        &voltf_core::Progress::new(),
    );
    assert!(failed.is_none());
    let tables = SceneTables::of_recipe(&recipe, &ranges, None, 1).with_channels(channel_tables, 1);
    let view = View {
        camera: wb.viewport.camera,
        size: [THUMBNAIL_PX, THUMBNAIL_PX],
    };
    let gpu = GpuContext::headless(
        voltf_render::device::AdapterPreference::Hardware,
        wb.budget.options(),
    )
    .unwrap();
    let direct = gpu
        .render_image(
            voltf_render::SceneVolume::Channels(drawn),
            &tables,
            &recipe.params(&view),
        )
        .unwrap();
    let thumbnail = wb.library.thumbnail("Two channels").unwrap();
    let worst = worst_difference(thumbnail, &direct);
    assert!(
        worst <= 2,
        "thumbnail differs from the direct frame by {worst} levels"
    );
    // The ramp's magenta (channel 1): a thumbnail of channel 0 alone has none (its ball is
    // green).
    let magenta = thumbnail
        .rgba8
        .chunks(4)
        .map(|p| [p[0], p[1], p[2]].map(i32::from))
        .filter(|[r, g, b]| *r > g + 40 && *b > g + 40)
        .count();
    assert!(magenta > 100, "{magenta} magenta px");
}
