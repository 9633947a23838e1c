//! Every WGSL module (the files of `shaders/` joined as voltf-render joins them) parses and
//! validates with naga on the CPU, so a broken shader fails CI without a GPU; every file is in
//! a module; every file says what it uses of the others (`// imports: a.wgsl, b.wgsl`, each
//! joined before it), and uses nothing else; the Rust bind group layouts have the WGSL's
//! bindings (group, index and kind); and the Rust uniform structs have the WGSL structs'
//! fields, offsets and sizes (naga's layouter).

#![allow(
    clippy::unwrap_used,
    clippy::float_cmp,
    reason = "test code: a panic is a failure, and exact values are the point"
)]

use std::path::{Path, PathBuf};

use voltf_render::passes::blit::BlitUniforms;
use voltf_render::passes::light_volume::LightPassUniforms;
use voltf_render::passes::path_trace::PathPassUniforms;
use voltf_render::passes::query::QueryRecord;
use voltf_render::passes::raycast::RaycastUniforms;
use voltf_render::shaders::{ALL, BLIT, LIGHT, PATHTRACE, RAYCAST};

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
fn path_pass_uniforms_match_the_wgsl_struct() {
    let module = validate(PATHTRACE.name, PATHTRACE.source).unwrap();
    let (fields, size) = wgsl_layout(&module, "PathPass");
    assert_eq!(fields, rust_fields(PathPassUniforms::FIELDS));
    assert_eq!(size, size_of::<PathPassUniforms>());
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

/// `text` without `//` comments.
fn without_comments(text: &str) -> String {
    text.lines()
        .map(|l| l.find("//").map_or(l, |i| &l[..i]))
        .collect::<Vec<_>>()
        .join("\n")
}

/// The identifiers of `text`.
fn identifiers(text: &str) -> std::collections::HashSet<&str> {
    text.split(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
        .filter(|w| w.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_'))
        .collect()
}

/// The names a file declares at module scope: `fn`, `struct`, `const`, `override`, `alias` and
/// `var` items, which start at the beginning of a line (after their attributes).
fn declared(text: &str) -> std::collections::HashSet<String> {
    let mut names = std::collections::HashSet::new();
    for line in text.lines().filter(|l| !l.starts_with(char::is_whitespace)) {
        let mut rest = line;
        while let Some(after) = rest.strip_prefix('@') {
            // An attribute: a name, maybe with arguments.
            let end = after
                .find(|c: char| c == '(' || c.is_whitespace())
                .unwrap_or(after.len());
            rest = &after[end..];
            if rest.starts_with('(') {
                rest = &rest[rest.find(')').map_or(rest.len(), |i| i + 1)..];
            }
            rest = rest.trim_start();
        }
        for keyword in ["fn ", "struct ", "const ", "override ", "alias ", "var "] {
            if let Some(tail) = rest.strip_prefix(keyword) {
                let tail = tail.trim_start();
                names.insert(
                    tail.chars()
                        .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                        .collect(),
                );
            }
        }
        if let Some(tail) = rest.strip_prefix("var<") {
            let tail = tail[tail.find('>').map_or(tail.len(), |i| i + 1)..].trim_start();
            names.insert(
                tail.chars()
                    .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                    .collect(),
            );
        }
    }
    names
}

/// A file's `// imports: a.wgsl, b.wgsl` (or `none`) line.
fn imports(file: &str, text: &str) -> Result<Vec<String>, String> {
    let line = text
        .lines()
        .find_map(|l| l.strip_prefix("// imports:"))
        .ok_or_else(|| format!("{file}: no `// imports:` line"))?;
    let line = line.trim();
    Ok(if line == "none" {
        Vec::new()
    } else {
        line.split(',').map(|s| s.trim().to_owned()).collect()
    })
}

#[test]
fn every_shader_file_imports_what_it_uses_and_nothing_else() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shaders");
    let mut failures = Vec::new();
    for module in ALL {
        let texts: Vec<String> = module
            .files
            .iter()
            .map(|f| std::fs::read_to_string(dir.join(f)).unwrap())
            .collect();
        let decls: Vec<_> = texts
            .iter()
            .map(|t| declared(&without_comments(t)))
            .collect();
        for (i, (file, text)) in module.files.iter().zip(&texts).enumerate() {
            let listed = match imports(file, text) {
                Ok(listed) => listed,
                Err(e) => {
                    failures.push(e);
                    continue;
                }
            };
            for import in &listed {
                if !module.files[..i].contains(&import.as_str()) {
                    failures.push(format!(
                        "{}: {file} imports {import}, which the module does not join before it",
                        module.name
                    ));
                }
            }
            let code = without_comments(text);
            let used = identifiers(&code);
            for (j, other) in module.files.iter().enumerate() {
                if j == i {
                    continue;
                }
                let mut needed: Vec<&String> = decls[j]
                    .iter()
                    .filter(|n| used.contains(n.as_str()) && !decls[i].contains(*n))
                    .collect();
                needed.sort();
                let imported = listed.iter().any(|l| l == other);
                if !needed.is_empty() && !imported {
                    failures.push(format!(
                        "{}: {file} uses {needed:?} of {other} without importing it",
                        module.name
                    ));
                }
                if needed.is_empty() && imported {
                    failures.push(format!(
                        "{}: {file} imports {other} but uses nothing of it",
                        module.name
                    ));
                }
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn the_import_check_finds_a_missing_import() {
    // A file that calls a function of another file it does not list: the check's own parts
    // see the use and the declaration.
    let lib = "fn helper() -> f32 { return 1.0; }\n@group(0) @binding(1) var<uniform> u: f32;";
    let user = "// imports: none\nfn main_fn() -> f32 { return helper() + u; }";
    let decls = declared(&without_comments(lib));
    assert!(decls.contains("helper") && decls.contains("u"));
    let code = without_comments(user);
    let used = identifiers(&code);
    assert!(used.contains("helper") && used.contains("u"));
    assert_eq!(imports("user.wgsl", user).unwrap(), Vec::<String>::new());
    assert!(imports("lib.wgsl", lib).is_err());
}

/// What a WGSL global at a binding is, in words.
fn wgsl_kind(module: &naga::Module, var: &naga::GlobalVariable) -> String {
    match var.space {
        naga::AddressSpace::Uniform => "uniform".to_owned(),
        naga::AddressSpace::Storage { access } => {
            if access.contains(naga::StorageAccess::STORE) {
                "storage read_write".to_owned()
            } else {
                "storage read".to_owned()
            }
        }
        naga::AddressSpace::Handle => match &module.types[var.ty].inner {
            naga::TypeInner::Image {
                dim,
                arrayed,
                class: naga::ImageClass::Sampled { kind, .. },
            } => format!(
                "texture {dim:?}{} {kind:?}",
                if *arrayed { " array" } else { "" }
            ),
            naga::TypeInner::Image {
                class: naga::ImageClass::Storage { format, .. },
                ..
            } => format!("storage texture {format:?}"),
            naga::TypeInner::Sampler { .. } => "sampler".to_owned(),
            other => format!("{other:?}"),
        },
        other => format!("{other:?}"),
    }
}

/// What a Rust layout entry binds, in the words of [`wgsl_kind`].
fn entry_kind(entry: &wgpu::BindGroupLayoutEntry) -> String {
    match entry.ty {
        wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            ..
        } => "uniform".to_owned(),
        wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only },
            ..
        } => if read_only {
            "storage read"
        } else {
            "storage read_write"
        }
        .to_owned(),
        wgpu::BindingType::Texture {
            sample_type,
            view_dimension,
            ..
        } => {
            let dim = match view_dimension {
                wgpu::TextureViewDimension::D2 => "D2",
                wgpu::TextureViewDimension::D2Array => "D2 array",
                wgpu::TextureViewDimension::D3 => "D3",
                other => return format!("{other:?}"),
            };
            let kind = match sample_type {
                wgpu::TextureSampleType::Float { .. } => "Float",
                wgpu::TextureSampleType::Uint => "Uint",
                wgpu::TextureSampleType::Sint => "Sint",
                wgpu::TextureSampleType::Depth => "Depth",
            };
            format!("texture {dim} {kind}")
        }
        wgpu::BindingType::Sampler(_) => "sampler".to_owned(),
        wgpu::BindingType::StorageTexture { format, .. } => {
            format!("storage texture {format:?}")
        }
        other => format!("{other:?}"),
    }
}

/// The differences between `module`'s bindings in `group` and `entries`; with `shared`, the
/// layout is another module's too, and entries the module does not declare are fine.
fn binding_differences(
    name: &str,
    source: &str,
    group: u32,
    entries: &[wgpu::BindGroupLayoutEntry],
    shared: bool,
) -> Vec<String> {
    let module = naga::front::wgsl::parse_str(source).unwrap();
    let mut wgsl: Vec<(u32, String)> = module
        .global_variables
        .iter()
        .filter_map(|(_, v)| {
            let b = v.binding.as_ref()?;
            (b.group == group).then(|| (b.binding, wgsl_kind(&module, v)))
        })
        .collect();
    wgsl.sort();
    let mut rust: Vec<(u32, String)> = entries.iter().map(|e| (e.binding, entry_kind(e))).collect();
    rust.sort();
    let mut differences = Vec::new();
    for w in &wgsl {
        if !rust.contains(w) {
            differences.push(format!(
                "{name} group {group}: WGSL binds {w:?}, Rust does not"
            ));
        }
    }
    for r in rust.iter().filter(|_| !shared) {
        if !wgsl.contains(r) {
            differences.push(format!(
                "{name} group {group}: Rust binds {r:?}, WGSL does not"
            ));
        }
    }
    differences
}

#[test]
fn the_bind_group_layouts_match_the_shaders_bindings() {
    use voltf_render::passes::raycast_groups as groups;
    use voltf_render::passes::{blit, light_volume};
    let mut differences = Vec::new();
    for filterable in [false, true] {
        let shared: [(u32, Vec<wgpu::BindGroupLayoutEntry>); 3] = [
            (groups::FRAME, groups::frame_entries().to_vec()),
            (groups::VOLUME, groups::volume_entries(filterable).to_vec()),
            (
                groups::CLASSIFICATION,
                groups::classification_entries().to_vec(),
            ),
        ];
        for (group, entries) in &shared {
            differences.extend(binding_differences(
                "raycast",
                RAYCAST.source,
                *group,
                entries,
                false,
            ));
            // The light passes and the path tracer share groups 0–2.
            differences.extend(binding_differences(
                "light",
                LIGHT.source,
                *group,
                entries,
                true,
            ));
            differences.extend(binding_differences(
                "pathtrace",
                PATHTRACE.source,
                *group,
                entries,
                true,
            ));
        }
    }
    differences.extend(binding_differences(
        "raycast",
        RAYCAST.source,
        groups::LIGHTING,
        &groups::lighting_entries(),
        false,
    ));
    // Their own outputs at group 3.
    differences.extend(binding_differences(
        "light",
        LIGHT.source,
        groups::LIGHTING,
        &light_volume::pass_layout_entries(),
        false,
    ));
    differences.extend(binding_differences(
        "pathtrace",
        PATHTRACE.source,
        groups::LIGHTING,
        &voltf_render::passes::path_trace::pass_layout_entries(),
        false,
    ));
    differences.extend(binding_differences(
        "blit",
        BLIT.source,
        0,
        &blit::layout_entries(),
        false,
    ));
    assert!(differences.is_empty(), "{}", differences.join("\n"));
    // And the comparison sees a difference: the blit's layout against the ray caster's, and
    // the classification group's at the volume's index.
    assert!(
        !binding_differences("blit", BLIT.source, 0, &groups::volume_entries(true), false)
            .is_empty()
    );
    assert!(
        !binding_differences(
            "raycast",
            RAYCAST.source,
            groups::VOLUME,
            &groups::classification_entries(),
            false
        )
        .is_empty()
    );
}
