//! Label maps: which volumes are label maps (whole numbers 0–65 535, refused naming the
//! voxel), putting a map on a volume's grid (as it is, or resampled by nearest neighbour
//! through both placements — checked against a brute-force lookup), the colour tables of
//! Slicer and ITK-SNAP, and the preset's `labels` and `channels` keys.

#![allow(
    clippy::unwrap_used,
    clippy::float_cmp,
    reason = "test code: a panic is a failure; the values compared are exact"
)]

use voltf_core::labels::{LabelError, LabelMap, color_table};
use voltf_core::orientation::{Orientation, PatientFrame};
use voltf_core::preset::{ChannelTf, LabelStyle, Positions, Preset, default_label_styles, native};
use voltf_core::tf::{OpacityNode, Tf1d};
use voltf_core::{Volume, VoxelData};

fn volume(dims: [usize; 3], data: VoxelData) -> Volume {
    Volume::new("v", dims, [1.0; 3], data).unwrap()
}

#[test]
fn a_label_map_holds_whole_numbers_from_0_to_65535() {
    let map = LabelMap::from_volume(&volume([2, 1, 1], VoxelData::U8(vec![0, 7]))).unwrap();
    assert_eq!(map.labels(), [0, 7]);
    assert_eq!(map.present(), [7]);
    let floats = volume([3, 1, 1], VoxelData::F32(vec![0.0, 3.0, 65535.0]));
    assert_eq!(
        LabelMap::from_volume(&floats).unwrap().labels(),
        [0, 3, 65535]
    );
    for (data, x, value) in [
        (VoxelData::F32(vec![0.0, 0.5, 1.0]), 1, 0.5),
        (
            VoxelData::F32(vec![0.0, 1.0, 2_147_483_648.0]),
            2,
            2_147_483_648.0,
        ),
        (VoxelData::F32(vec![f32::NAN, 1.0, 1.0]), 0, f64::NAN),
        (VoxelData::I16(vec![1, 1, -3]), 2, -3.0),
    ] {
        let err = LabelMap::from_volume(&volume([3, 1, 1], data)).unwrap_err();
        let LabelError::NotALabel {
            x: got_x,
            value: got,
            ..
        } = err
        else {
            panic!("{err:?}");
        };
        assert_eq!(got_x, x);
        assert!(got == value || (got.is_nan() && value.is_nan()), "{got}");
    }
}

/// A volume placed in LPS with `directions` (unit axes) and `origin`, spacing `spacing`.
fn placed(
    dims: [usize; 3],
    spacing: [f64; 3],
    directions: [[f64; 3]; 3],
    origin: [f64; 3],
    data: VoxelData,
) -> Volume {
    Volume::new("v", dims, spacing, data)
        .unwrap()
        .with_orientation(Orientation {
            origin,
            directions,
            frame: Some(PatientFrame::Lps),
        })
}

const AXES: [[f64; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

#[test]
fn a_map_on_another_placement_is_resampled_by_nearest_neighbour() {
    let dims = [6, 5, 4];
    let n = dims.iter().product::<usize>();
    let labels: Vec<u8> = (0..n).map(|i| (i * 7 % 5) as u8).collect();
    let ct = placed(
        dims,
        [1.0, 1.0, 2.0],
        AXES,
        [10.0, 20.0, 30.0],
        VoxelData::F32(vec![0.0; n]),
    );
    // The same grid and placement: as it is.
    let same = placed(
        dims,
        [1.0, 1.0, 2.0],
        AXES,
        [10.0, 20.0, 30.0],
        VoxelData::U8(labels.clone()),
    );
    let (map, as_is) = LabelMap::on_grid_of(&same, &ct).unwrap();
    assert!(as_is);
    assert_eq!(
        map.labels().iter().map(|&l| l as u8).collect::<Vec<_>>(),
        labels
    );
    // Stored with x reversed (its first voxel at the far side, x running the other way): the
    // same labels land on the same places.
    let flipped_data: Vec<u8> = (0..n)
        .map(|i| {
            let (x, rest) = (i % 6, i / 6);
            labels[rest * 6 + (5 - x)]
        })
        .collect();
    let flipped = placed(
        dims,
        [1.0, 1.0, 2.0],
        [[-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        [15.0, 20.0, 30.0],
        VoxelData::U8(flipped_data),
    );
    let (map, as_is) = LabelMap::on_grid_of(&flipped, &ct).unwrap();
    assert!(!as_is);
    assert_eq!(
        map.labels().iter().map(|&l| l as u8).collect::<Vec<_>>(),
        labels
    );
    // A map at twice the spacing: each CT voxel takes the nearest map voxel's label.
    let coarse_dims = [3, 3, 2];
    let coarse: Vec<u8> = (0..18).map(|i| i as u8 + 1).collect();
    let coarse_map = placed(
        coarse_dims,
        [2.0, 2.0, 4.0],
        AXES,
        [10.0, 20.0, 30.0],
        VoxelData::U8(coarse.clone()),
    );
    let (map, as_is) = LabelMap::on_grid_of(&coarse_map, &ct).unwrap();
    assert!(!as_is);
    for z in 0..4 {
        for y in 0..5 {
            for x in 0..6 {
                // World offset (x, y, 2z); nearest coarse voxel: round(offset / coarse spacing).
                let q = [x as f64 / 2.0, y as f64 / 2.0, z as f64 * 2.0 / 4.0].map(f64::round);
                let want = if q[0] < 3.0 && q[1] < 3.0 && q[2] < 2.0 {
                    coarse[(q[2] as usize * 3 + q[1] as usize) * 3 + q[0] as usize]
                } else {
                    0
                };
                assert_eq!(map.label(x, y, z), u16::from(want), "({x}, {y}, {z})");
            }
        }
    }
    // No frame and another grid: refused; placed beside the volume: refused.
    let loose = volume([3, 3, 3], VoxelData::U8(vec![1; 27]));
    assert!(matches!(
        LabelMap::on_grid_of(&loose, &ct),
        Err(LabelError::Grid { .. })
    ));
    let away = placed(
        [3, 3, 3],
        [1.0; 3],
        AXES,
        [500.0, 0.0, 0.0],
        VoxelData::U8(vec![1; 27]),
    );
    assert_eq!(
        LabelMap::on_grid_of(&away, &ct).unwrap_err(),
        LabelError::Outside
    );
    // A sheared (gantry-tilted) placement is not resampled through.
    let s = std::f64::consts::FRAC_1_SQRT_2;
    let tilted = placed(
        [3, 3, 3],
        [1.0; 3],
        [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, s, s]],
        [10.0, 20.0, 30.0],
        VoxelData::U8(vec![1; 27]),
    );
    assert_eq!(
        LabelMap::on_grid_of(&tilted, &ct).unwrap_err(),
        LabelError::Sheared
    );
}

#[test]
fn slicer_and_itk_snap_colour_tables_name_the_labels() {
    let slicer = "# Color table file GenericAnatomyColors.ctbl\n# 3 values\n\
                  0 Background 0 0 0 0\n1 tissue 128 174 128 255\n2 bone 241 214 145 128\n";
    let styles = color_table::read(slicer).unwrap();
    assert_eq!(styles.len(), 3);
    assert!(!styles[0].visible, "the background is hidden");
    assert_eq!(styles[1].name, "tissue");
    assert_eq!(styles[1].rgb, [128.0 / 255.0, 174.0 / 255.0, 128.0 / 255.0]);
    assert!((styles[2].opacity - 128.0 / 255.0).abs() < 1e-12);
    let itk = "# ITK-SnAP Label Description File\n\
               0 0 0 0 0 0 0 \"Clear Label\"\n\
               1 255 0 0 1 1 1 \"Left ventricle\"\n\
               5 0 0 255 0.5 0 1 \"Hidden one\"\n";
    let styles = color_table::read(itk).unwrap();
    assert_eq!(styles[1].name, "Left ventricle");
    assert_eq!((styles[1].rgb, styles[1].visible), ([1.0, 0.0, 0.0], true));
    assert_eq!(
        (styles[2].label, styles[2].opacity, styles[2].visible),
        (5, 0.5, false)
    );
    for (text, line, must) in [
        (
            "1 a 1 2 3 255\n2147483648 b 1 2 3 255\n",
            2,
            "outside 0..=65535",
        ),
        ("1 a 1 2 3 255\n1 b 1 2 3 255\n", 2, "listed twice"),
        ("1 a 1 2 300 255\n", 1, "outside 0..=255"),
        ("1 255 0 0 1.5 1 1 \"x\"\n", 1, "outside 0..=1"),
        ("# only comments\n", 0, "no label entries"),
    ] {
        let err = color_table::read(text).unwrap_err();
        assert_eq!(err.line, line, "{text:?}: {err}");
        assert!(err.to_string().contains(must), "{text:?}: {err}");
    }
}

#[test]
fn presets_keep_their_labels_and_channels() {
    let tf = Tf1d {
        opacity: vec![
            OpacityNode::linear(0.25, 0.0),
            OpacityNode::linear(0.75, 0.5),
        ],
        ..Tf1d::default()
    };
    let preset = Preset {
        name: "two".into(),
        positions: Positions::Relative,
        labels: vec![
            LabelStyle {
                name: "skull".into(),
                opacity: 0.5,
                show_intensity: true,
                ..LabelStyle::new(3, [1.0, 0.5, 0.0])
            },
            LabelStyle::new(9, [0.0, 0.0, 1.0]),
        ],
        channels: vec![
            ChannelTf {
                name: "DAPI".into(),
                ..ChannelTf::new(1, tf.clone())
            },
            ChannelTf {
                visible: false,
                value_range: Some([10.0, 20.0]),
                ..ChannelTf::new(0, tf)
            },
        ],
        ..Preset::default()
    };
    let text = native::write(&preset).unwrap();
    let back = native::read(&text).unwrap().remove(0).preset;
    assert_eq!(back, preset);
    // Relative positions: each channel over its own range (channel 1: [0, 200]; channel 0
    // its value_range [10, 20]).
    let resolved = back.resolved_for_channels(&[[0.0, 100.0], [0.0, 200.0]]);
    assert_eq!(resolved.channels[0].tf1d.opacity[1].x, 150.0);
    assert_eq!(resolved.channels[1].tf1d.opacity[0].x, 12.5);
    // The one-channel preset of channel 1.
    let one = back.channel_preset(1).unwrap();
    assert!(one.channels.is_empty());
    assert_eq!(one.name, "DAPI");
    // Default colours differ between labels.
    let defaults = default_label_styles(&[1, 2, 3]);
    assert!(defaults[0].rgb != defaults[1].rgb && defaults[1].rgb != defaults[2].rgb);

    for (edit, must) in [
        ((r#""label": 9"#, r#""label": 70000"#), "labels[1].label"),
        ((r#""label": 9"#, r#""label": 3"#), "listed twice"),
        (
            (r#""channel": 1"#, r#""channel": 16"#),
            "channels[0].channel",
        ),
        (
            (r#""channel": 1"#, r#""channel": 0"#),
            "channels[1].channel",
        ),
    ] {
        let bad = text.replace(edit.0, edit.1);
        assert_ne!(bad, text, "{edit:?} did not apply");
        let err = native::read(&bad).unwrap_err().to_string();
        assert!(err.contains(must), "{edit:?}: {err}");
    }
}

/// A point picks the label it lies in, or beside a surface the label most voxels around it
/// hold; nothing outside the map or in the background.
#[test]
fn a_point_picks_the_label_at_or_beside_it() {
    // 4 × 3 × 1: labels 2 2 0 0 / 2 5 0 0 / 0 0 0 0 (x fastest).
    let data = vec![2.0, 2.0, 0.0, 0.0, 2.0, 5.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    let map = LabelMap::from_volume(&volume([4, 3, 1], VoxelData::F32(data))).unwrap();
    assert_eq!(
        map.label_near([1.2, 0.9, 0.0]),
        Some(5),
        "voxel (1, 1) itself"
    );
    assert_eq!(map.label_near([0.4, 0.0, 0.2]), Some(2));
    // Voxel (2, 1) is 0; around it (x 1–3, y 0–2): 2 at (1, 0), 5 at (1, 1): a tie, the
    // smaller wins.
    assert_eq!(map.label_near([2.0, 1.0, 0.0]), Some(2));
    // Voxel (2, 0) is 0; around it: 2 at (1, 0), 5 at (1, 1): the same tie.
    assert_eq!(map.label_near([2.1, 0.2, 0.0]), Some(2));
    // Voxel (3, 2): only zeros within one voxel.
    assert_eq!(map.label_near([3.0, 2.0, 0.0]), None);
    assert_eq!(map.label_near([-0.6, 0.0, 0.0]), None, "outside");
    assert_eq!(map.label_near([0.0, f64::NAN, 0.0]), None);
}
