//! The library of named colour maps.
//!
//! Sources:
//! - viridis, magma, inferno, plasma, cividis, turbo, greys: the `colorous` crate (matplotlib's
//!   perceptual maps, Google's Turbo polynomial, `ColorBrewer`'s Greys as d3 interpolates them),
//!   sampled at [`SAMPLED_STOPS`] evenly spaced stops so that linear RGB interpolation between
//!   the stops stays within 1/255 of the crate's own evaluation (`tests/all/tf1d.rs` checks it);
//! - cool-to-warm, black-body, x-ray: ParaView's presets "Cool to Warm" (Moreland's diverging
//!   map, interpolated in Diverging space), "Black-Body Radiation" and "X Ray", node for node as
//!   ParaView's `ColorMaps.json` lists them;
//! - grayscale: black to white, linear in RGB.
//!
//! Maps are defined over t ∈ [0, 1]; [`Colormap::color_nodes`] places them across a data range.

use super::color_space::ColorSpace;
use super::one_d::{ColorNode, Tf1d};

/// The number of stops at which the `colorous` maps are sampled.
pub const SAMPLED_STOPS: usize = 256;

/// A named colour map: colour nodes over the normalized range t ∈ [0, 1], and the space to
/// interpolate them in.
#[derive(Clone, Debug, PartialEq)]
pub struct Colormap {
    /// The canonical name: lower case, words joined by hyphens (`"cool-to-warm"`).
    pub name: &'static str,
    /// The space in which the nodes are interpolated.
    pub color_space: ColorSpace,
    /// (t, rgb) pairs, sorted by t, from t = 0 to t = 1.
    pub nodes: Vec<(f64, [f64; 3])>,
}

/// How a map is defined.
enum Source {
    /// Sampled from a `colorous` gradient.
    Colorous(colorous::Gradient),
    /// Listed nodes (t, r, g, b) in a colour space.
    Nodes(ColorSpace, &'static [(f64, [f64; 3])]),
}

/// One entry of the library: canonical name, other accepted names, definition.
struct Entry {
    name: &'static str,
    aliases: &'static [&'static str],
    source: Source,
}

/// ParaView's "Cool to Warm" (`RGBPoints` of its preset; Diverging space).
const COOL_TO_WARM: &[(f64, [f64; 3])] = &[
    (
        0.0,
        [0.231_372_549_02, 0.298_039_215_686, 0.752_941_176_471],
    ),
    (0.5, [0.865, 0.865, 0.865]),
    (
        1.0,
        [0.705_882_352_941, 0.015_686_274_509_8, 0.149_019_607_843],
    ),
];

/// ParaView's "Black-Body Radiation" (RGB space).
const BLACK_BODY: &[(f64, [f64; 3])] = &[
    (0.0, [0.0, 0.0, 0.0]),
    (0.4, [0.901_960_784_314, 0.0, 0.0]),
    (0.8, [0.901_960_784_314, 0.901_960_784_314, 0.0]),
    (1.0, [1.0, 1.0, 1.0]),
];

/// ParaView's "X Ray" (RGB space): white to black.
const X_RAY: &[(f64, [f64; 3])] = &[(0.0, [1.0, 1.0, 1.0]), (1.0, [0.0, 0.0, 0.0])];

/// Black to white.
const GRAYSCALE: &[(f64, [f64; 3])] = &[(0.0, [0.0, 0.0, 0.0]), (1.0, [1.0, 1.0, 1.0])];

const LIBRARY: &[Entry] = &[
    Entry {
        name: "viridis",
        aliases: &[],
        source: Source::Colorous(colorous::VIRIDIS),
    },
    Entry {
        name: "magma",
        aliases: &[],
        source: Source::Colorous(colorous::MAGMA),
    },
    Entry {
        name: "inferno",
        aliases: &[],
        source: Source::Colorous(colorous::INFERNO),
    },
    Entry {
        name: "plasma",
        aliases: &[],
        source: Source::Colorous(colorous::PLASMA),
    },
    Entry {
        name: "cividis",
        aliases: &[],
        source: Source::Colorous(colorous::CIVIDIS),
    },
    Entry {
        name: "turbo",
        aliases: &[],
        source: Source::Colorous(colorous::TURBO),
    },
    Entry {
        name: "grayscale",
        aliases: &["greyscale", "gray", "grey"],
        source: Source::Nodes(ColorSpace::Rgb, GRAYSCALE),
    },
    Entry {
        name: "greys",
        aliases: &["grays"],
        source: Source::Colorous(colorous::GREYS),
    },
    Entry {
        name: "cool-to-warm",
        aliases: &[],
        source: Source::Nodes(ColorSpace::Diverging, COOL_TO_WARM),
    },
    Entry {
        name: "black-body",
        aliases: &["black-body radiation", "blackbody"],
        source: Source::Nodes(ColorSpace::Rgb, BLACK_BODY),
    },
    Entry {
        name: "x-ray",
        aliases: &[],
        source: Source::Nodes(ColorSpace::Rgb, X_RAY),
    },
];

/// The canonical names of every map, in library order.
pub fn names() -> impl Iterator<Item = &'static str> {
    LIBRARY.iter().map(|e| e.name)
}

/// Every map of the library, in the order of [`names`].
pub fn all() -> Vec<Colormap> {
    LIBRARY.iter().map(Entry::build).collect()
}

/// The map called `name`, ignoring case, spaces, underscores and hyphens (`"Cool to Warm"`,
/// `"cool_to_warm"` and `"CoolToWarm"` all find `cool-to-warm`); ParaView's preset names for
/// the maps taken from it are accepted too (`"Black-Body Radiation"`, `"X Ray"`).
pub fn by_name(name: &str) -> Option<Colormap> {
    let key = normalize(name);
    LIBRARY
        .iter()
        .find(|e| normalize(e.name) == key || e.aliases.iter().any(|a| normalize(a) == key))
        .map(Entry::build)
}

/// Lower case without spaces, underscores or hyphens.
fn normalize(name: &str) -> String {
    name.chars()
        .filter(|c| !matches!(c, ' ' | '_' | '-'))
        .flat_map(char::to_lowercase)
        .collect()
}

impl Entry {
    fn build(&self) -> Colormap {
        let (color_space, nodes) = match &self.source {
            Source::Colorous(gradient) => {
                let last = (SAMPLED_STOPS - 1) as f64;
                let nodes = (0..SAMPLED_STOPS)
                    .map(|i| {
                        let t = i as f64 / last;
                        (t, colorous_rgb(gradient, t))
                    })
                    .collect();
                (ColorSpace::Rgb, nodes)
            }
            Source::Nodes(space, nodes) => (*space, nodes.to_vec()),
        };
        Colormap {
            name: self.name,
            color_space,
            nodes,
        }
    }
}

/// A `colorous` gradient at t as floats in [0, 1].
pub fn colorous_rgb(gradient: &colorous::Gradient, t: f64) -> [f64; 3] {
    let c = gradient.eval_continuous(t);
    [c.r, c.g, c.b].map(|v| f64::from(v) / 255.0)
}

impl Colormap {
    /// The map's nodes placed across the data range `range`: t ↦ (1 − t)·lo + t·hi, so that the
    /// first node lands exactly on `range[0]` and the last exactly on `range[1]`.
    pub fn color_nodes(&self, range: [f64; 2]) -> Vec<ColorNode> {
        let [lo, hi] = range;
        self.nodes
            .iter()
            .map(|&(t, rgb)| ColorNode {
                x: (1.0 - t) * lo + t * hi,
                rgb,
            })
            .collect()
    }

    /// Replaces the colour nodes and colour space of `tf` with this map across `range`, leaving
    /// its opacity alone.
    pub fn apply(&self, tf: &mut Tf1d, range: [f64; 2]) {
        tf.colors = self.color_nodes(range);
        tf.color_space = self.color_space;
    }

    /// The map's colour at t ∈ [0, 1] (clamped outside), interpolated in its colour space.
    pub fn color_at(&self, t: f64) -> [f64; 3] {
        let tf = Tf1d {
            color_space: self.color_space,
            colors: self.color_nodes([0.0, 1.0]),
            ..Tf1d::default()
        };
        tf.color_at(t)
    }
}
