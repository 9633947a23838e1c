//! The WGSL modules, joined at build time from the stage files in `shaders/` (`concat!` of
//! `include_str!`s, so a module is one string in the binary and no file is read at run time).
//! Each file names the files whose items it uses on an `// imports:` line; a CPU test checks
//! that they are joined before it and that it uses nothing else.

/// One shader module: its name, the files it is joined from (relative to `shaders/`, in
/// order) and the joined source.
#[derive(Clone, Copy, Debug)]
pub struct ShaderModule {
    /// A short name, also the module's label.
    pub name: &'static str,
    /// The files joined, in order.
    pub files: &'static [&'static str],
    /// The joined WGSL source.
    pub source: &'static str,
}

/// Joins files of `shaders/` into a [`ShaderModule`].
macro_rules! joined {
    ($name:literal: $($file:literal),+ $(,)?) => {
        ShaderModule {
            name: $name,
            files: &[$($file),+],
            source: concat!($(include_str!(concat!("../../../shaders/", $file))),+),
        }
    };
}

/// Volume ray casting: the full-screen triangle, then the stages (the channels' classification
/// after the scalar one, the queries and the channels' march before the march).
pub const RAYCAST: ShaderModule = joined!("raycast":
    "fullscreen.wgsl",
    "raycast/params.wgsl",
    "raycast/reconstruct.wgsl",
    "raycast/classify.wgsl",
    "raycast/channels.wgsl",
    "raycast/environment.wgsl",
    "raycast/shade.wgsl",
    "raycast/query.wgsl",
    "raycast/labels.wgsl",
    "raycast/label_shading.wgsl",
    "raycast/channel_march.wgsl",
    "raycast/march.wgsl",
);

/// The light and occlusion volumes' compute passes: the ray caster's parameters,
/// reconstruction and classification, then the sweep and the occlusion kernels.
pub const LIGHT: ShaderModule = joined!("light":
    "raycast/params.wgsl",
    "raycast/reconstruct.wgsl",
    "raycast/classify.wgsl",
    "raycast/channels.wgsl",
    "raycast/labels.wgsl",
    "raycast/light.wgsl",
);

/// Progressive path tracing: the ray caster's parameters, reconstruction, classification and
/// environment, then the tracer.
pub const PATHTRACE: ShaderModule = joined!("pathtrace":
    "raycast/params.wgsl",
    "raycast/reconstruct.wgsl",
    "raycast/classify.wgsl",
    "raycast/environment.wgsl",
    "raycast/pathtrace.wgsl",
);

/// The viewport composite: the full-screen triangle, then the blit.
pub const BLIT: ShaderModule = joined!("blit": "fullscreen.wgsl", "blit.wgsl");

/// The tests' probe that copies a 3D texture into a buffer.
pub const TEXTURE_PROBE: ShaderModule = joined!("texture_probe": "texture_probe.wgsl");

/// Every module; together their files are every WGSL file in `shaders/`.
pub const ALL: [ShaderModule; 5] = [RAYCAST, LIGHT, PATHTRACE, BLIT, TEXTURE_PROBE];
