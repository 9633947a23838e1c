//! The live GPU viewport in egui_kittest's wgpu harness (lavapipe in CI): the app starts through
//! `build_eframe` as eframe starts it, the bridge ray-casts the sample into the viewport rect,
//! switching technique changes the image, dragging orbits the camera, a patient volume opens
//! from the front with view buttons and an orientation marker, and a clip plane cuts the view.

#![allow(
    clippy::unwrap_used,
    clippy::float_cmp,
    reason = "test code: a panic is a failure, and exact values are the point"
)]

use std::time::{Duration, Instant};

use crate::app_support::app;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable as _;
use voltf::gui::WorkbenchApp;
use voltf_render::TableState;
use voltf_render::Technique;

/// Steps until the volume is loaded and the viewport's tables are ready. From then on each
/// frame is drawn whole, in one UI frame: these tests look at the pixels (frames drawn in shares
/// equal them, tests/gpu/bands.rs; the UI side is tests/ui/progressive.rs).
fn wait_ready(harness: &mut Harness<'_, WorkbenchApp>) {
    harness.state_mut().workbench.viewport.progressive = false;
    let start = Instant::now();
    loop {
        harness.step();
        let wb = &harness.state().workbench;
        let table_ready = !matches!(wb.scene.table_state, TableState::Pending(_));
        // Settled: frames are drawn at full resolution again after edits and drags.
        if !wb.is_busy() && wb.loaded().is_some() && table_ready && wb.viewport.is_settled() {
            break;
        }
        assert!(
            wb.error().is_none(),
            "the app reported an error: {:?}",
            wb.error()
        );
        assert!(
            start.elapsed() < Duration::from_mins(3),
            "the sample and its tables did not get ready"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
    harness.run_steps(2);
}

/// Renders the window until the viewport's frame is finished (it is drawn a share per UI
/// frame) and returns the viewport's pixels (RGB rows) and its size.
pub(crate) fn viewport_pixels(harness: &mut Harness<'_, WorkbenchApp>) -> (Vec<[u8; 3]>, [u32; 2]) {
    let start = Instant::now();
    let image = loop {
        let image = harness.render().expect("the wgpu harness renders");
        if !harness.state().workbench.viewport.report().in_progress() {
            break image;
        }
        assert!(
            start.elapsed() < Duration::from_mins(2),
            "the viewport's frame did not finish"
        );
        harness.step();
    };
    let rect = harness
        .state()
        .workbench
        .viewport
        .last_rect
        .expect("the viewport was laid out");
    let ppp = harness.ctx.pixels_per_point();
    let x0 = (rect.min.x * ppp).round() as u32;
    let y0 = (rect.min.y * ppp).round() as u32;
    let w = (rect.width() * ppp).round() as u32;
    let h = (rect.height() * ppp).round() as u32;
    let mut out = Vec::with_capacity((w * h) as usize);
    for y in y0..y0 + h {
        for x in x0..x0 + w {
            let p = image.get_pixel(x.min(image.width() - 1), y.min(image.height() - 1));
            out.push([p[0], p[1], p[2]]);
        }
    }
    (out, [w, h])
}

/// The preset's background as the frame stores it (RGBA8 of the linear value, as written by
/// the ray caster and shown by the blit without conversion on a non-sRGB target).
fn background(harness: &Harness<'_, WorkbenchApp>) -> [u8; 3] {
    let bg = harness.state().workbench.doc.preset().render.background;
    bg.map(|c| (c * 255.0).round() as u8)
}

fn differs(a: [u8; 3], b: [u8; 3], tolerance: u8) -> bool {
    a.iter().zip(b).any(|(x, y)| x.abs_diff(y) > tolerance)
}

/// How many pixels differ by more than 2 in some channel.
fn changed_pixels(before: &[[u8; 3]], after: &[[u8; 3]]) -> usize {
    before
        .iter()
        .zip(after)
        .filter(|(a, b)| differs(**a, **b, 2))
        .count()
}

#[test]
fn the_app_starts_on_the_default_sample_and_renders_it() {
    let Some(mut harness) = app(
        voltf::gui::DEFAULT_VOLUME,
        "the_app_starts_on_the_default_sample_and_renders_it",
    ) else {
        return;
    };
    wait_ready(&mut harness);
    let (pixels, [w, h]) = viewport_pixels(&mut harness);
    let report = harness.state().workbench.viewport.report();
    assert!(report.error.is_none(), "viewport error: {:?}", report.error);
    assert_eq!(report.technique, Some(Technique::Preintegrated));
    assert!(report.frames > 0);
    let bg = background(&harness);
    let lit = pixels.iter().filter(|&&p| differs(p, bg, 3)).count();
    let total = (w * h) as usize;
    // The volume covers a good part of the view, but not all of it: the corners are background.
    assert!(
        lit * 50 > total,
        "only {lit} of {total} viewport pixels differ from the background {bg:?}"
    );
    for (x, y) in [(2, 2), (w - 3, 2), (2, h - 3), (w - 3, h - 3)] {
        let p = pixels[(y * w + x) as usize];
        assert!(
            !differs(p, bg, 3),
            "corner ({x}, {y}) is {p:?}, not the background {bg:?}"
        );
    }
}

#[test]
fn switching_technique_changes_the_image_and_is_an_undo_step() {
    let Some(mut harness) = app(
        "sample:hydrogen?size=48",
        "switching_technique_changes_the_image_and_is_an_undo_step",
    ) else {
        return;
    };
    wait_ready(&mut harness);
    let (before, size) = viewport_pixels(&mut harness);
    assert_eq!(
        harness.state().workbench.viewport.report().technique,
        Some(Technique::Preintegrated)
    );

    harness
        .get_by_label("Classification technique (a preset render setting)")
        .click();
    harness.run_steps(2);
    harness.get_by_label("pre-classified").click();
    harness.run_steps(2);
    assert_eq!(
        harness.state().workbench.doc.preset().render.technique,
        Technique::Pre
    );
    assert!(harness.state().workbench.doc.can_undo());
    wait_ready(&mut harness);
    let (after, size_after) = viewport_pixels(&mut harness);
    assert_eq!(size, size_after);
    let report = harness.state().workbench.viewport.report();
    assert!(report.error.is_none(), "viewport error: {:?}", report.error);
    assert_eq!(report.technique, Some(Technique::Pre));
    let changed = changed_pixels(&before, &after);
    assert!(
        changed > before.len() / 200,
        "only {changed} of {} pixels changed between techniques",
        before.len()
    );

    // Undo brings the technique back.
    harness.state_mut().workbench.doc.undo();
    harness.run_steps(2);
    assert_eq!(
        harness.state().workbench.doc.preset().render.technique,
        Technique::Preintegrated
    );
}

#[test]
fn dragging_orbits_the_camera_and_reset_view_restores_it() {
    let Some(mut harness) = app(
        "sample:hydrogen?size=32",
        "dragging_orbits_the_camera_and_reset_view_restores_it",
    ) else {
        return;
    };
    wait_ready(&mut harness);
    let (before, _) = viewport_pixels(&mut harness);
    let camera0 = harness.state().workbench.viewport.camera;
    let rect = harness.state().workbench.viewport.last_rect.unwrap();
    let start = rect.center();
    harness.hover_at(start);
    harness.step();
    harness.drag_at(start);
    harness.step();
    // 50 points right and 20 down, in steps (egui needs movement past its drag threshold).
    for i in 1..=10 {
        harness.hover_at(start + egui::vec2(5.0 * i as f32, 2.0 * i as f32));
        harness.step();
    }
    harness.drop_at(start + egui::vec2(50.0, 20.0));
    harness.run_steps(2);
    wait_ready(&mut harness);
    let camera = harness.state().workbench.viewport.camera;
    // 0.4° per point: 50 points left-to-right turn the azimuth by −20°, 20 down lift it by 8°.
    // egui starts a drag only after a few points of movement, so allow one step's worth.
    let d_az = camera.azimuth_deg - camera0.azimuth_deg;
    let d_el = camera.elevation_deg - camera0.elevation_deg;
    assert!((-20.5..=-17.5).contains(&d_az), "azimuth moved by {d_az}°");
    assert!((6.5..=8.5).contains(&d_el), "elevation moved by {d_el}°");
    assert_eq!(camera.zoom, camera0.zoom);

    let (after, _) = viewport_pixels(&mut harness);
    let changed = changed_pixels(&before, &after);
    assert!(changed > 0, "orbiting did not change the image");

    // A camera move is not an undo step.
    assert!(!harness.state().workbench.doc.can_undo());

    harness.get_by_label("Reset view").click();
    harness.run_steps(2);
    assert_eq!(harness.state().workbench.viewport.camera, camera0);
}

/// The x centroid (pixels) of the pixels that differ from the background.
fn centroid_x(pixels: &[[u8; 3]], size: [u32; 2], background: [u8; 3]) -> f64 {
    let (mut sum, mut count) = (0.0, 0usize);
    for (i, p) in pixels.iter().enumerate() {
        if differs(*p, background, 8) {
            sum += (i % size[0] as usize) as f64;
            count += 1;
        }
    }
    assert!(count > 0, "the volume is not in view");
    sum / count as f64
}

#[test]
fn right_dragging_pans_the_camera_and_the_volume_follows_the_pointer() {
    let Some(mut harness) = app(
        "sample:hydrogen?size=32",
        "right_dragging_pans_the_camera_and_the_volume_follows_the_pointer",
    ) else {
        return;
    };
    wait_ready(&mut harness);
    let bg = background(&harness);
    let (before, size) = viewport_pixels(&mut harness);
    let x_before = centroid_x(&before, size, bg);
    let camera0 = harness.state().workbench.viewport.camera;
    let rect = harness.state().workbench.viewport.last_rect.unwrap();
    let start = rect.center();
    let press = |harness: &Harness<'_, WorkbenchApp>, pos, pressed| {
        harness.event(egui::Event::PointerButton {
            pos,
            button: egui::PointerButton::Secondary,
            pressed,
            modifiers: egui::Modifiers::NONE,
        });
    };
    harness.hover_at(start);
    harness.step();
    press(&harness, start, true);
    harness.step();
    // 60 points to the right, in steps (egui starts a drag past a small threshold).
    for i in 1..=12 {
        harness.hover_at(start + egui::vec2(5.0 * i as f32, 0.0));
        harness.step();
    }
    press(&harness, start + egui::vec2(60.0, 0.0), false);
    harness.run_steps(2);
    wait_ready(&mut harness);
    let camera = harness.state().workbench.viewport.camera;
    // Hand-derived: a drag of half the view's height pans by one half height, against the
    // drag (the orbit's centre moves left so the volume moves right). Allow one step's worth
    // for egui's drag threshold.
    let half_height = f64::from(rect.height()) / 2.0;
    let pan_x = camera.pan[0] - camera0.pan[0];
    assert!(
        (-60.0 / half_height..=-50.0 / half_height).contains(&pan_x),
        "pan moved by {pan_x} half heights"
    );
    assert!(camera.pan[1].abs() < 1e-12);
    assert_eq!(
        (camera.azimuth_deg, camera.elevation_deg, camera.zoom),
        (camera0.azimuth_deg, camera0.elevation_deg, camera0.zoom),
        "panning must not orbit or zoom"
    );
    // The view is rendered anew with the camera moved: the volume's centroid follows the
    // pointer by about the drag (exactly at the orbit's centre; perspective spreads the rest).
    let (after, size_after) = viewport_pixels(&mut harness);
    assert_eq!(size, size_after);
    let shift_px = centroid_x(&after, size, bg) - x_before;
    let drag_px = -pan_x * half_height * f64::from(harness.ctx.pixels_per_point());
    assert!(
        (0.6 * drag_px..=1.4 * drag_px).contains(&shift_px),
        "the volume moved {shift_px} px for a {drag_px} px pan"
    );
    assert!(!harness.state().workbench.doc.can_undo());
    harness.get_by_label("Reset view").click();
    harness.run_steps(2);
    assert_eq!(harness.state().workbench.viewport.camera, camera0);
}

/// A patient volume opens in the anterior view; the view buttons turn the camera to that side
/// (keeping the zoom) and change the image; the orientation marker is drawn in the lower-left
/// corner (its red R arm); "Reset view" returns to the anterior view.
#[test]
fn a_patient_volume_opens_from_the_front_and_the_view_buttons_turn_it() {
    let path = voltf_tests::data::test_file("orientation/object-dicom");
    let volume: &'static str = Box::leak(path.to_string_lossy().into_owned().into_boxed_str());
    let Some(mut harness) = app(
        volume,
        "a_patient_volume_opens_from_the_front_and_the_view_buttons_turn_it",
    ) else {
        return;
    };
    wait_ready(&mut harness);
    let front = harness.state().workbench.viewport.camera;
    assert_eq!([front.azimuth_deg, front.elevation_deg], [0.0, 0.0]);
    let (before, [w, h]) = viewport_pixels(&mut harness);
    let marker_red = (h.saturating_sub(80)..h)
        .flat_map(|y| (0..80.min(w)).map(move |x| (x, y)))
        .filter(|&(x, y)| {
            let [r, g, b] = before[(y * w + x) as usize];
            r > 180 && g < 120 && b < 120
        })
        .count();
    assert!(
        marker_red > 10,
        "the marker's R arm ({marker_red} red pixels)"
    );

    harness.get_by_label("S").click();
    harness.run_steps(2);
    wait_ready(&mut harness);
    let top = harness.state().workbench.viewport.camera;
    assert_eq!([top.azimuth_deg, top.elevation_deg], [0.0, 90.0]);
    assert_eq!(top.zoom, front.zoom);
    let (after, _) = viewport_pixels(&mut harness);
    let changed = changed_pixels(&before, &after);
    assert!(changed > 100, "the superior view changed {changed} pixels");

    harness.get_by_label("L").click();
    harness.run_steps(2);
    let side = harness.state().workbench.viewport.camera;
    assert_eq!([side.azimuth_deg, side.elevation_deg], [90.0, 0.0]);

    harness.get_by_label("Reset view").click();
    harness.run_steps(2);
    assert_eq!(harness.state().workbench.viewport.camera, front);
}

#[test]
fn a_clip_plane_cuts_the_view_is_outlined_flips_and_goes() {
    let Some(mut harness) = app(
        voltf::gui::DEFAULT_VOLUME,
        "a_clip_plane_cuts_the_view_is_outlined_flips_and_goes",
    ) else {
        return;
    };
    // Full resolution always, so frames compare pixel for pixel.
    harness.state_mut().workbench.viewport.adaptive_resolution = false;
    wait_ready(&mut harness);
    let generation = harness.state().workbench.doc.generation();
    let (whole, _) = viewport_pixels(&mut harness);
    let outline = |pixels: &[[u8; 3]]| {
        pixels
            .iter()
            .filter(|p| p[0] > 230 && (170..230).contains(&p[1]) && p[2] < 100)
            .count()
    };
    assert_eq!(outline(&whole), 0, "an outline before any plane");

    harness.get_by_label("+ plane").click();
    harness.run_steps(2);
    wait_ready(&mut harness);
    let planes = harness.state().workbench.viewport.clip.planes.clone();
    assert_eq!(planes.len(), 1);
    assert!(planes[0].enabled);
    assert_eq!(planes[0].point, [0.5; 3]);
    let (cut, _) = viewport_pixels(&mut harness);
    let changed = changed_pixels(&whole, &cut);
    assert!(changed > 1000, "the plane changed {changed} pixels");
    assert!(
        outline(&cut) > 50,
        "the plane's outline: {} pixels",
        outline(&cut)
    );

    harness.get_by_label("flip").click();
    harness.run_steps(2);
    wait_ready(&mut harness);
    let flipped = harness.state().workbench.viewport.clip.planes[0].normal;
    assert_eq!(flipped, planes[0].normal.map(|c| -c));
    let (other_half, _) = viewport_pixels(&mut harness);
    assert!(
        changed_pixels(&cut, &other_half) > 1000,
        "flipping changed nothing"
    );

    // Off: no outline, and the other half back.
    harness.get_by_label("1").click();
    harness.run_steps(2);
    wait_ready(&mut harness);
    assert!(!harness.state().workbench.viewport.clip.planes[0].enabled);
    let (off, _) = viewport_pixels(&mut harness);
    assert_eq!(outline(&off), 0);
    assert!(
        changed_pixels(&other_half, &off) > 1000,
        "switched off, the plane still cuts"
    );

    // Removed: the plane's row goes, the view is the whole volume as at first.
    harness.get_by_label("x").click();
    harness.run_steps(2);
    wait_ready(&mut harness);
    assert!(harness.state().workbench.viewport.clip.planes.is_empty());
    let (again, [w, h]) = viewport_pixels(&mut harness);
    let changed = changed_pixels(&whole, &again);
    // The button's tooltip, still hovered, may cover a few pixels of the view.
    assert!(
        changed * 1000 < (w * h) as usize,
        "without the plane {changed} of {} pixels differ from the first frame",
        w * h
    );
    // View state, not an edit of the preset.
    assert_eq!(harness.state().workbench.doc.generation(), generation);
}

#[test]
fn shadows_and_occlusion_switch_on_in_the_control_row_as_undo_steps() {
    let Some(mut harness) = app(
        "sample:hydrogen?size=48",
        "shadows_and_occlusion_switch_on_in_the_control_row_as_undo_steps",
    ) else {
        return;
    };
    harness.state_mut().workbench.viewport.adaptive_resolution = false;
    wait_ready(&mut harness);
    let (unlit, _) = viewport_pixels(&mut harness);

    harness.get_by_label("shadows").click();
    harness.run_steps(2);
    let shading = harness
        .state()
        .workbench
        .doc
        .preset()
        .render
        .shading
        .clone();
    assert!(
        shading.shadows.enabled,
        "the checkbox did not switch shadows on"
    );
    assert!(harness.state().workbench.doc.can_undo());
    wait_ready(&mut harness);
    let (shadowed, _) = viewport_pixels(&mut harness);
    let report = harness.state().workbench.viewport.report();
    assert!(report.error.is_none(), "viewport error: {:?}", report.error);
    let changed = changed_pixels(&unlit, &shadowed);
    assert!(changed > 200, "shadows changed only {changed} pixels");
    // The translucency slider appears with shadows on.
    assert!(harness.query_all_by_label("translucency").next().is_some());

    harness.get_by_label("AO").click();
    harness.run_steps(2);
    assert!(
        harness
            .state()
            .workbench
            .doc
            .preset()
            .render
            .shading
            .ambient_occlusion
            .enabled
    );
    wait_ready(&mut harness);
    let (occluded, _) = viewport_pixels(&mut harness);
    assert!(
        changed_pixels(&shadowed, &occluded) > 200,
        "ambient occlusion changed nothing"
    );

    // Two undo steps bring the unlit preset and image back.
    harness.state_mut().workbench.doc.undo();
    harness.state_mut().workbench.doc.undo();
    harness.run_steps(2);
    let shading = harness
        .state()
        .workbench
        .doc
        .preset()
        .render
        .shading
        .clone();
    assert!(!shading.shadows.enabled && !shading.ambient_occlusion.enabled);
    wait_ready(&mut harness);
    let (again, [w, h]) = viewport_pixels(&mut harness);
    let changed = changed_pixels(&unlit, &again);
    assert!(
        changed * 1000 < (w * h) as usize,
        "after undo {changed} of {} pixels differ from the unlit frame",
        w * h
    );
}

#[test]
fn environment_lighting_switches_on_and_turns_as_undo_steps() {
    let Some(mut harness) = app(
        "sample:hydrogen?size=48",
        "environment_lighting_switches_on_and_turns_as_undo_steps",
    ) else {
        return;
    };
    harness.state_mut().workbench.viewport.adaptive_resolution = false;
    wait_ready(&mut harness);
    let (headlight, _) = viewport_pixels(&mut harness);
    let before = harness.state().workbench.doc.preset().clone();

    harness.get_by_label("environment").click();
    harness.run_steps(2);
    let shading = harness
        .state()
        .workbench
        .doc
        .preset()
        .render
        .shading
        .clone();
    assert!(
        shading.environment.enabled && shading.enabled,
        "{shading:?}"
    );
    assert_eq!(shading.environment.map, "studio");
    wait_ready(&mut harness);
    assert_eq!(
        harness.state().workbench.scene.environment_state(),
        voltf_render::EnvironmentState::Ready
    );
    let report = harness.state().workbench.viewport.report();
    assert!(report.error.is_none(), "viewport error: {:?}", report.error);
    let (studio, _) = viewport_pixels(&mut harness);
    let changed = changed_pixels(&headlight, &studio);
    assert!(
        changed > 200,
        "the environment changed only {changed} pixels"
    );

    // The sky lights it differently.
    harness
        .get_by(|n| n.value().is_some_and(|v| v == "studio"))
        .click();
    harness.run_steps(2);
    harness.get_by_label("sky").click();
    harness.run_steps(2);
    assert_eq!(
        harness
            .state()
            .workbench
            .doc
            .preset()
            .render
            .shading
            .environment
            .map,
        "sky"
    );
    wait_ready(&mut harness);
    let (sky, _) = viewport_pixels(&mut harness);
    assert!(
        changed_pixels(&studio, &sky) > 200,
        "the sky looks like the studio"
    );

    // Two undo steps: the preset and the image as they were.
    harness.state_mut().workbench.doc.undo();
    harness.state_mut().workbench.doc.undo();
    harness.run_steps(2);
    assert_eq!(*harness.state().workbench.doc.preset(), before);
    wait_ready(&mut harness);
    let (again, [w, h]) = viewport_pixels(&mut harness);
    let changed = changed_pixels(&headlight, &again);
    assert!(
        changed * 1000 < (w * h) as usize,
        "after undo {changed} of {} pixels differ from the first frame",
        w * h
    );
}

#[test]
fn ctrl_drag_window_levels_the_whole_tf_in_one_undo_step() {
    let Some(mut harness) = app(
        "sample:hydrogen?size=32",
        "ctrl_drag_window_levels_the_whole_tf_in_one_undo_step",
    ) else {
        return;
    };
    wait_ready(&mut harness);
    let before = harness.state().workbench.doc.preset().clone();
    let camera0 = harness.state().workbench.viewport.camera;
    let range = harness.state().workbench.loaded().unwrap().volume.range();
    let rect = harness.state().workbench.viewport.last_rect.unwrap();
    let start = rect.center();
    harness.event(egui::Event::ModifiersChanged(egui::Modifiers::COMMAND));
    harness.hover_at(start);
    harness.step();
    harness.drag_at(start);
    harness.step();
    // 60 points right and 40 up, in steps.
    for i in 1..=10 {
        harness.hover_at(start + egui::vec2(6.0 * i as f32, -4.0 * i as f32));
        harness.step();
    }
    harness.drop_at(start + egui::vec2(60.0, -40.0));
    harness.event(egui::Event::ModifiersChanged(egui::Modifiers::NONE));
    harness.run_steps(2);
    let after = harness.state().workbench.doc.preset().clone();
    // The camera stayed; the TF moved right and its opacities grew.
    assert_eq!(harness.state().workbench.viewport.camera, camera0);
    let [lo, hi] = before.domain(range);
    let shift = after.tf1d.opacity[0].x - before.tf1d.opacity[0].x;
    // egui starts the drag after a few points: allow one step (6 points) short.
    let (full, short) = (
        60.0 / f64::from(rect.width()) * (hi - lo),
        54.0 / f64::from(rect.width()) * (hi - lo),
    );
    assert!(
        shift <= full * 1.0001 && shift >= short * 0.9999,
        "shifted by {shift}, the drag asks {short}–{full}"
    );
    for (a, b) in before.tf1d.opacity.iter().zip(&after.tf1d.opacity) {
        assert!(
            (b.x - a.x - shift).abs() < 1e-9 * (hi - lo),
            "nodes moved unequally"
        );
        if a.a > 0.0 && a.a < 0.5 {
            let scale = b.a / a.a;
            let (most, least) = (
                2f64.powf(40.0 / f64::from(rect.height())),
                2f64.powf(36.0 / f64::from(rect.height())),
            );
            assert!(
                scale <= most * 1.0001 && scale >= least * 0.9999,
                "opacity scaled by {scale}, the drag asks {least}–{most}"
            );
        }
    }
    for (a, b) in before.tf1d.colors.iter().zip(&after.tf1d.colors) {
        assert!(
            (b.x - a.x - shift).abs() < 1e-9 * (hi - lo),
            "colours did not follow"
        );
    }
    // One undo step brings the TF back.
    harness.state_mut().workbench.doc.undo();
    assert_eq!(harness.state().workbench.doc.preset(), &before);
    assert!(!harness.state().workbench.doc.can_undo());
}

#[test]
fn editing_the_2d_tf_under_another_technique_says_so_and_switches() {
    let Some(mut harness) = app(
        "sample:hydrogen?size=32",
        "editing_the_2d_tf_under_another_technique_says_so_and_switches",
    ) else {
        return;
    };
    wait_ready(&mut harness);
    assert_eq!(
        harness.state().workbench.doc.preset().render.technique,
        Technique::Preintegrated
    );
    assert!(
        harness
            .query_all_by_label_contains("Switch to")
            .next()
            .is_none(),
        "a note before any edit"
    );
    harness.get_by_label("2D TF").click();
    harness.run_steps(2);
    harness.get_by_label("+ Triangle").click();
    harness.run_steps(3);
    assert_eq!(harness.state().workbench.doc.preset().tf2d.widgets.len(), 1);
    assert_eq!(
        harness.state().workbench.viewport.hidden_edit,
        Some(voltf::gui::viewport::HiddenEdit::Tf2d)
    );
    let switch = harness
        .query_all_by_label_contains("Switch to")
        .next()
        .expect("no switch button");
    switch.click();
    harness.run_steps(3);
    assert_eq!(
        harness.state().workbench.doc.preset().render.technique,
        Technique::Tf2d
    );
    assert!(harness.state().workbench.viewport.hidden_edit.is_none());
    assert!(
        harness
            .query_all_by_label_contains("Switch to")
            .next()
            .is_none()
    );
}
