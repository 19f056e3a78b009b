//! Every WGSL module parses and validates with naga (no GPU needed), for every
//! specialisation of the render shader, and its shared structs have the layout
//! that src/gpu/gpu_types.rs pins.

use naga::valid::{Capabilities, ValidationFlags, Validator};
use volscope::gpu::KernelFeatures;
use volscope::gpu::gpu_types::{FIELD_OFFSETS, SHARED_STRUCT_SIZES};
use volscope::gpu::shaders;

fn parse(name: &str, source: &str) -> (naga::Module, naga::valid::ModuleInfo) {
    let module =
        naga::front::wgsl::parse_str(source).unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(source)));
    let info = Validator::new(ValidationFlags::all(), Capabilities::default())
        .validate(&module)
        .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(source)));
    (module, info)
}

#[test]
fn every_module_parses_and_validates() {
    for (name, source) in shaders::ALL {
        let (module, _) = parse(name, source);
        assert!(!module.entry_points.is_empty(), "{name} has no entry point");
    }
}

#[test]
fn every_specialisation_of_the_render_shader_validates() {
    let (module, info) = parse("render", shaders::RENDER);
    let set = KernelFeatures::covering_set();
    assert_eq!(set.len(), 108);
    for f in set {
        let mut constants = naga::back::PipelineConstants::default();
        for (k, v) in f.constants() {
            constants.insert(k.to_string(), v);
        }
        // Every constant the Rust side sets exists in the shader, and vice versa.
        assert_eq!(constants.len(), module.overrides.len(), "{f}");
        let (m, _) = naga::back::pipeline_constants::process_overrides(
            &module,
            &info,
            Some((naga::ShaderStage::Compute, "render_frame")),
            &constants,
        )
        .unwrap_or_else(|e| panic!("{f}: {e}"));
        Validator::new(ValidationFlags::all(), Capabilities::default())
            .validate(&m)
            .unwrap_or_else(|e| panic!("{f}: {}", e.emit_to_string(shaders::RENDER)));
    }
}

#[test]
fn shared_structs_match_gpu_types_rs() {
    for (name, source) in shaders::ALL {
        let (module, _) = parse(name, source);
        let mut layouter = naga::proc::Layouter::default();
        layouter.update(module.to_ctx()).unwrap();
        for (handle, ty) in module.types.iter() {
            let Some(ty_name) = ty.name.as_deref() else { continue };
            let naga::TypeInner::Struct { members, span } = &ty.inner else { continue };
            let Some((_, size)) = SHARED_STRUCT_SIZES.iter().find(|(n, _)| *n == ty_name) else { continue };
            assert_eq!(*span as usize, *size, "{name}: size of {ty_name}");
            assert_eq!(layouter[handle].size as usize, *size, "{name}: layout size of {ty_name}");
            let rust: Vec<(&str, usize)> =
                FIELD_OFFSETS.iter().filter(|(t, _, _)| *t == ty_name).map(|(_, f, o)| (*f, *o)).collect();
            let wgsl: Vec<(&str, usize)> =
                members.iter().map(|m| (m.name.as_deref().unwrap_or("?"), m.offset as usize)).collect();
            assert_eq!(wgsl, rust, "{name}: fields of {ty_name}");
        }
    }
    // Every shared struct is declared in the render module.
    let (module, _) = parse("render", shaders::RENDER);
    for (n, _) in SHARED_STRUCT_SIZES {
        assert!(module.types.iter().any(|(_, t)| t.name.as_deref() == Some(n)), "{n} missing from WGSL");
    }
}
