//! The preset library: the built-in presets read, validate and land on a volume's values as
//! documented; the user's folder saves, lists, renames and deletes atomically, and reports a
//! broken file by name.

#![allow(
    clippy::unwrap_used,
    clippy::float_cmp,
    reason = "test code: a panic is a failure, and exact values are the point"
)]

use voltf_core::histogram::Histogram1d;
use voltf_core::preset::library::{Modality, UserLibrary, builtin, file_stem};
use voltf_core::preset::{Positions, Preset, native};
use voltf_core::tf::OpacityNode;

/// A histogram of 100 bins over `range` with `count` voxels in each of `bins`.
fn histogram(range: [f64; 2], bins: std::ops::Range<usize>, count: u64) -> Histogram1d {
    let mut counts = vec![0; 100];
    for b in bins {
        counts[b] = count;
    }
    Histogram1d { range, counts }
}

#[test]
fn the_seven_built_in_presets_read_and_round_trip() {
    let all = builtin::all();
    let names: Vec<&str> = all.iter().map(|b| b.preset.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "CT bone",
            "CT skin",
            "CT muscle",
            "CT lung",
            "CT angio (vessels)",
            "MR default",
            "MR T1 brain"
        ]
    );
    for b in &all {
        let text = native::write(&b.preset).unwrap();
        let back = native::read(&text).unwrap().swap_remove(0).preset;
        assert_eq!(back, b.preset, "{}", b.preset.name);
        assert!(b.preset.tf1d.opacity.iter().any(|n| n.a > 0.1));
        let relative = b.preset.positions == Positions::Relative;
        assert_eq!(relative, b.modality == Modality::Mr, "{}", b.preset.name);
    }
}

#[test]
fn ct_presets_shift_onto_unsigned_storage_and_stay_on_hounsfield_units() {
    let hu = histogram([-1024.0, 3071.0], 0..100, 10);
    let unsigned = histogram([0.0, 4000.0], 0..100, 10);
    assert_eq!(builtin::ct_offset(&hu), 0.0);
    assert_eq!(builtin::ct_offset(&unsigned), 1000.0);
    let bone = builtin::all()
        .into_iter()
        .find(|b| b.preset.name == "CT bone")
        .unwrap();
    for (offset, h) in [(0.0, &hu), (1000.0, &unsigned)] {
        let on = bone.for_volume(h, builtin::ct_offset(h));
        let design: Vec<f64> = bone.preset.tf1d.opacity.iter().map(|n| n.x).collect();
        let placed: Vec<f64> = on.tf1d.opacity.iter().map(|n| n.x).collect();
        let expected: Vec<f64> = design.iter().map(|x| x + offset).collect();
        assert_eq!(placed, expected);
        let alphas = |p: &Preset| p.tf1d.opacity.iter().map(|n| n.a).collect::<Vec<_>>();
        assert_eq!(alphas(&on), alphas(&bone.preset));
    }
}

#[test]
fn mr_presets_span_the_central_values_not_the_outliers() {
    // Voxels fill bins 20..60 of [0, 100] plus one far outlier bin at 99: the central 99 %
    // spans about [20, 60].
    let mut h = histogram([0.0, 100.0], 20..60, 1000);
    h.counts[99] = 1;
    let mr = builtin::all()
        .into_iter()
        .find(|b| b.preset.name == "MR default")
        .unwrap();
    let on = mr.for_volume(&h, 0.0);
    assert_eq!(on.positions, Positions::Absolute);
    let first = on.tf1d.opacity.first().unwrap().x;
    let last = on.tf1d.opacity.last().unwrap().x;
    assert!((first - 20.0).abs() <= 1.0, "first node at {first}");
    assert!((last - 60.0).abs() <= 1.0, "last node at {last}");
}

#[test]
fn the_user_library_saves_lists_renames_and_deletes() {
    let dir = tempfile::tempdir().unwrap();
    let library = UserLibrary::new(dir.path().join("library"));
    assert!(
        library.list().0.is_empty(),
        "a missing folder is an empty library"
    );
    let mut preset = Preset {
        name: "My bone / v2".into(),
        ..Preset::default()
    };
    preset.tf1d.opacity = vec![OpacityNode::linear(0.0, 0.0), OpacityNode::linear(9.0, 0.7)];
    let first = library.save(&preset).unwrap();
    let second = library.save(&preset).unwrap();
    assert_eq!(first.path.file_name().unwrap(), "my-bone-v2.json");
    assert_eq!(second.path.file_name().unwrap(), "my-bone-v2-2.json");
    let (listed, errors) = library.list();
    assert!(errors.is_empty());
    assert_eq!(listed.len(), 2);
    assert_eq!(listed[0].preset, preset);

    let renamed = library.rename(&first, "Aardvark").unwrap();
    assert!(!first.path.exists());
    assert_eq!(renamed.path.file_name().unwrap(), "aardvark.json");
    let (listed, _) = library.list();
    assert_eq!(listed[0].preset.name, "Aardvark", "sorted by name");
    assert_eq!(listed[0].preset.tf1d, preset.tf1d);

    library.delete(&second).unwrap();
    assert!(!second.path.exists());
    assert_eq!(library.list().0.len(), 1);

    std::fs::write(library.dir().join("broken.json"), "{ not json").unwrap();
    let (listed, errors) = library.list();
    assert_eq!(listed.len(), 1);
    assert_eq!(errors.len(), 1);
    assert!(
        errors[0].to_string().contains("broken.json"),
        "{}",
        errors[0]
    );
}

#[test]
fn file_stems_keep_letters_and_digits() {
    assert_eq!(file_stem("CT angio (vessels)"), "ct-angio-vessels");
    assert_eq!(file_stem("  ***  "), "preset");
    assert_eq!(file_stem("Knochen-Ä 3"), "knochen-ä-3");
}
