//! Every WGSL file in `shaders/` parses and validates with naga on the CPU, so a broken shader
//! fails CI without a GPU.

#![allow(
    clippy::unwrap_used,
    clippy::float_cmp,
    reason = "test code: a panic is a failure, and exact values are the point"
)]

use std::path::PathBuf;

fn shader_files() -> Vec<PathBuf> {
    let dir = voltf_tests::data::workspace_root().join("shaders");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("cannot list {}: {e}", dir.display()))
        .filter_map(|entry| entry.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "wgsl"))
        .collect();
    files.sort();
    files
}

#[test]
fn every_shader_validates() {
    let files = shader_files();
    assert!(!files.is_empty(), "no WGSL files found in shaders/");
    let mut failures = Vec::new();
    for path in &files {
        let source = std::fs::read_to_string(path).unwrap();
        let module = match naga::front::wgsl::parse_str(&source) {
            Ok(m) => m,
            Err(e) => {
                failures.push(format!("{}: {}", path.display(), e.emit_to_string(&source)));
                continue;
            }
        };
        let mut validator = naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::default(),
        );
        if let Err(e) = validator.validate(&module) {
            failures.push(format!("{}: {}", path.display(), e.emit_to_string(&source)));
        }
    }
    assert!(
        failures.is_empty(),
        "invalid shaders:\n{}",
        failures.join("\n")
    );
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
