//! Every WGSL module parses and validates with naga (no GPU needed), for every
//! specialisation of the render shader, and its shared structs have the layout
//! that src/gpu/gpu_types.rs pins.

use naga::valid::{Capabilities, ValidationFlags, Validator};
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
    for (name, source) in shaders::all() {
        let (module, _) = parse(name, source);
        assert!(!module.entry_points.is_empty(), "{name} has no entry point");
    }
}

#[test]
fn every_specialisation_of_the_render_shader_validates() {
    let (module, info) = parse("render", shaders::render());
    let set = volscope::gpu::covering_set();
    // 4 densities x (36 marcher + 12 volpath), each emission kind among them.
    assert_eq!(set.len(), 192);
    for kind in volscope::emission::EmissionKind::ALL {
        assert!(set.iter().any(|f| f.shared.emit && f.shared.emission == kind), "{kind:?}");
    }
    for (i, f) in set.into_iter().enumerate() {
        let mut constants = naga::back::PipelineConstants::default();
        // Order layers (K = 4) on every other specialisation, off on the rest.
        let orders = volscope::gpu::order_constants((i % 2 == 1).then_some(4));
        for (k, v) in volscope::gpu::pipeline_constants(&f).into_iter().chain(orders) {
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
            .unwrap_or_else(|e| panic!("{f}: {}", e.emit_to_string(shaders::render())));
    }
}

#[test]
fn shared_structs_match_gpu_types_rs() {
    for (name, source) in shaders::all() {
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
    let (module, _) = parse("render", shaders::render());
    for (n, _) in SHARED_STRUCT_SIZES {
        assert!(module.types.iter().any(|(_, t)| t.name.as_deref() == Some(n)), "{n} missing from WGSL");
    }
}

#[test]
fn the_generated_prelude_gives_wgsl_the_rust_values() {
    // The constants WGSL reads come from src/limits.rs; evaluate them through naga.
    let (module, _) = parse("render", shaders::render());
    let value = |name: &str| -> naga::Literal {
        let (_, c) =
            module.constants.iter().find(|(_, c)| c.name.as_deref() == Some(name)).unwrap_or_else(|| panic!("{name}"));
        match module.global_expressions[c.init] {
            naga::Expression::Literal(l) => l,
            ref e => panic!("{name}: {e:?}"),
        }
    };
    assert_eq!(value("MAX_DENSITY"), naga::Literal::F32(volscope::limits::MAX_DENSITY));
    assert_eq!(value("SERIES_BELOW"), naga::Literal::F32(volscope::limits::SERIES_BELOW));
    assert_eq!(value("MAX_STEPS"), naga::Literal::U32(volscope::limits::MAX_STEPS));
    assert_eq!(value("WORKGROUP_SIZE"), naga::Literal::U32(volscope::limits::WORKGROUP_SIZE));
    assert_eq!(value("STREAM_LIGHT_BASE"), naga::Literal::U32(volscope::rng::STREAM_LIGHT_BASE));
    use volscope::rng;
    for (name, v) in [
        ("STREAM_ENV_DIR", rng::STREAM_ENV_DIR),
        ("STREAM_ENV_LIGHT_BASE", rng::STREAM_ENV_LIGHT_BASE),
        ("STREAM_PATH_BASE", rng::STREAM_PATH_BASE),
        ("PATH_STREAMS", rng::PATH_STREAMS),
        ("PATH_FLIGHT", rng::PATH_FLIGHT),
        ("PATH_SHADOW", rng::PATH_SHADOW),
        ("PATH_DIRECTION", rng::PATH_DIRECTION),
        ("PATH_ENV", rng::PATH_ENV),
        ("PATH_ROULETTE_AFTER", volscope::limits::PATH_ROULETTE_AFTER),
    ] {
        assert_eq!(value(name), naga::Literal::U32(v), "{name}");
    }
    assert_eq!(value("SHADOW_ROULETTE_BELOW"), naga::Literal::F32(volscope::limits::SHADOW_ROULETTE_BELOW));
    assert_eq!(value("SHADOW_ROULETTE_SURVIVE"), naga::Literal::F32(volscope::limits::SHADOW_ROULETTE_SURVIVE));
    let entry = module.entry_points.iter().find(|e| e.name == "render_frame").unwrap();
    let n = volscope::limits::WORKGROUP_SIZE;
    assert_eq!(entry.workgroup_size, [n, n, 1], "the dispatch divides by the same size");
    let (display, _) = parse("display", shaders::display());
    let entry = display.entry_points.iter().find(|e| e.name == "resolve_display").unwrap();
    assert_eq!(entry.workgroup_size, [n, n, 1]);
    let (denoise, _) = parse("denoise", shaders::denoise());
    for name in ["denoise_load", "prefilter_variance", "atrous_step"] {
        let entry = denoise.entry_points.iter().find(|e| e.name == name).unwrap();
        assert_eq!(entry.workgroup_size, [n, n, 1], "{name}");
    }
    let (kernels, _) = parse("kernels", shaders::kernels());
    for e in &kernels.entry_points {
        assert_eq!(e.workgroup_size, [volscope::limits::KERNEL_WORKGROUP_SIZE, 1, 1], "{}", e.name);
    }
}

#[test]
fn the_denoise_shader_has_the_rust_constants() {
    // shaders/denoise.wgsl writes its constants out; they must be src/denoise/atrous.rs's.
    use volscope::denoise::atrous;
    let (module, _) = parse("denoise", shaders::denoise());
    let init = |name: &str| {
        let (_, c) =
            module.constants.iter().find(|(_, c)| c.name.as_deref() == Some(name)).unwrap_or_else(|| panic!("{name}"));
        c.init
    };
    let literal = |h: naga::Handle<naga::Expression>| match module.global_expressions[h] {
        naga::Expression::Literal(naga::Literal::F32(v)) => v,
        ref e => panic!("{e:?}"),
    };
    assert_eq!(literal(init("EXACT_RELATIVE_ERROR")), atrous::EXACT_RELATIVE_ERROR);
    assert_eq!(literal(init("F32_MIN_POSITIVE")), f32::MIN_POSITIVE);
    for (name, rust) in [("B3_TAPS", &atrous::B3_TAPS[..]), ("PREFILTER_TAPS", &atrous::PREFILTER_TAPS[..])] {
        let naga::Expression::Compose { ref components, .. } = module.global_expressions[init(name)] else {
            panic!("{name} is not an array literal")
        };
        let wgsl: Vec<f32> = components.iter().map(|h| literal(*h)).collect();
        assert_eq!(wgsl, rust, "{name}");
    }
}
