//! Every WGSL module (the files of `shaders/` joined as voltf-render joins them) parses and
//! validates with naga on the CPU, so a broken shader fails CI without a GPU; every file is in
//! a module; and the Rust uniform structs have the WGSL structs' fields, offsets and sizes
//! (naga's layouter).

#![allow(
    clippy::unwrap_used,
    clippy::float_cmp,
    reason = "test code: a panic is a failure, and exact values are the point"
)]

use std::path::{Path, PathBuf};

use voltf_render::passes::blit::BlitUniforms;
use voltf_render::passes::light_volume::LightPassUniforms;
use voltf_render::passes::query::QueryRecord;
use voltf_render::passes::raycast::RaycastUniforms;
use voltf_render::shaders::{ALL, BLIT, LIGHT, RAYCAST};

/// Every `.wgsl` file under `dir`, relative to it, with `/` separators.
fn wgsl_files(dir: &Path, prefix: &str, out: &mut Vec<String>) {
    let entries =
        std::fs::read_dir(dir).unwrap_or_else(|e| panic!("cannot list {}: {e}", dir.display()));
    for entry in entries {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        if path.is_dir() {
            wgsl_files(&path, &format!("{prefix}{name}/"), out);
        } else if path.extension().is_some_and(|e| e == "wgsl") {
            out.push(format!("{prefix}{name}"));
        }
    }
}

fn validate(name: &str, source: &str) -> Result<naga::Module, String> {
    let module = naga::front::wgsl::parse_str(source)
        .map_err(|e| format!("{name}: {}", e.emit_to_string(source)))?;
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::default(),
    )
    .validate(&module)
    .map_err(|e| format!("{name}: {}", e.emit_to_string(source)))?;
    Ok(module)
}

#[test]
fn every_shader_validates() {
    let failures: Vec<String> = ALL
        .iter()
        .filter_map(|m| validate(m.name, m.source).err())
        .collect();
    assert!(
        failures.is_empty(),
        "invalid shaders:\n{}",
        failures.join("\n")
    );
}

#[test]
fn every_wgsl_file_is_in_a_module() {
    let dir: PathBuf = voltf_tests::data::workspace_root().join("shaders");
    let mut files = Vec::new();
    wgsl_files(&dir, "", &mut files);
    files.sort();
    assert!(!files.is_empty(), "no WGSL files found in shaders/");
    let mut joined: Vec<String> = ALL
        .iter()
        .flat_map(|m| m.files.iter().map(|f| (*f).to_owned()))
        .collect();
    joined.sort();
    joined.dedup();
    assert_eq!(files, joined, "shaders/ and the joined modules disagree");
    // Each module is its files' concatenation, in order.
    for module in ALL {
        let text: String = module
            .files
            .iter()
            .map(|f| std::fs::read_to_string(dir.join(f)).unwrap())
            .collect();
        assert_eq!(
            text, module.source,
            "{} is not its files joined",
            module.name
        );
    }
}

/// The WGSL struct `name`'s members (name, byte offset) and size, from naga's layouter.
fn wgsl_layout(module: &naga::Module, name: &str) -> (Vec<(String, usize)>, usize) {
    let mut layouter = naga::proc::Layouter::default();
    layouter.update(module.to_ctx()).unwrap();
    let (handle, ty) = module
        .types
        .iter()
        .find(|(_, ty)| ty.name.as_deref() == Some(name))
        .unwrap_or_else(|| panic!("no struct {name}"));
    let naga::TypeInner::Struct { members, span } = &ty.inner else {
        panic!("{name} is not a struct");
    };
    assert_eq!(layouter[handle].size, *span);
    let fields = members
        .iter()
        .map(|m| (m.name.clone().unwrap(), m.offset as usize))
        .collect();
    (fields, *span as usize)
}

fn rust_fields(fields: &[(&str, usize)]) -> Vec<(String, usize)> {
    fields.iter().map(|(n, o)| ((*n).to_owned(), *o)).collect()
}

#[test]
fn raycast_uniforms_match_the_wgsl_struct() {
    let module = validate(RAYCAST.name, RAYCAST.source).unwrap();
    let (fields, size) = wgsl_layout(&module, "Params");
    assert_eq!(fields, rust_fields(RaycastUniforms::FIELDS));
    assert_eq!(size, size_of::<RaycastUniforms>());
}

#[test]
fn the_query_record_matches_the_wgsl_struct() {
    let module = validate(RAYCAST.name, RAYCAST.source).unwrap();
    let (fields, size) = wgsl_layout(&module, "Query");
    assert_eq!(fields, rust_fields(QueryRecord::FIELDS));
    assert_eq!(size, size_of::<QueryRecord>());
}

#[test]
fn light_pass_uniforms_match_the_wgsl_struct() {
    let module = validate(LIGHT.name, LIGHT.source).unwrap();
    let (fields, size) = wgsl_layout(&module, "LightPass");
    assert_eq!(fields, rust_fields(LightPassUniforms::FIELDS));
    assert_eq!(size, size_of::<LightPassUniforms>());
}

#[test]
fn blit_uniforms_match_the_wgsl_struct() {
    let module = validate(BLIT.name, BLIT.source).unwrap();
    let (fields, size) = wgsl_layout(&module, "Blit");
    let rust = [
        ("origin_px", std::mem::offset_of!(BlitUniforms, origin_px)),
        ("size_px", std::mem::offset_of!(BlitUniforms, size_px)),
        (
            "background_rgb",
            std::mem::offset_of!(BlitUniforms, background_rgb),
        ),
        (
            "srgb_target",
            std::mem::offset_of!(BlitUniforms, srgb_target),
        ),
    ];
    assert_eq!(fields, rust_fields(&rust));
    assert_eq!(size, size_of::<BlitUniforms>());
}

#[test]
fn a_layout_mismatch_is_caught() {
    // The comparison must be able to fail: a struct with a vec3 after a scalar gets padding
    // the Rust twin would not have.
    let source = "struct P { a: f32, b: vec3<f32> } @group(0) @binding(0) var<uniform> p: P;";
    let module = validate("mismatch", source).unwrap();
    let (fields, size) = wgsl_layout(&module, "P");
    assert_ne!(fields, vec![("a".to_owned(), 0), ("b".to_owned(), 4)]);
    assert_eq!(size, 32);
}

#[test]
fn a_broken_shader_is_caught() {
    // The check above must be able to fail: a type error must not validate.
    let source = "@compute @workgroup_size(1) fn main() { let x: f32 = vec3<u32>(1u); }";
    let parsed = naga::front::wgsl::parse_str(source);
    let invalid = match parsed {
        Err(_) => true,
        Ok(module) => naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::default(),
        )
        .validate(&module)
        .is_err(),
    };
    assert!(invalid);
}
