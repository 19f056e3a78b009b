//! The WGSL sources, embedded at build time and composed into modules.
//!
//! How it works: WGSL has no includes, so each module is the concatenation of the
//! generated prelude ([`super::prelude::wgsl_prelude`]: the constants Rust and WGSL
//! share, written from the Rust values) and the shared pieces it needs, followed by
//! the file with its entry points and bindings. Module-scope declarations in WGSL
//! may be used before they appear, so a piece can call a function (`grid_fetch`) or
//! read a binding (`perm_table`, `scene`) that the entry-point file declares. Each
//! module is composed once, on first use.
//!
//! The pieces under `shaders/` are laid out like the Rust modules they port, with
//! the same names: `integrator/ray_march.wgsl` is `src/integrator/ray_march/`,
//! `integrator/volpath.wgsl`, `integrator/tracking.wgsl` and
//! `integrator/orders.wgsl` are their namesakes,
//! `integrator/features.wgsl` holds the pipeline constants of
//! `src/integrator/features.rs`, `medium/{medium,phase,sampling,dda}.wgsl` are
//! `src/medium/{mod,phase,sampling}.rs` and `src/medium/majorant/dda.rs`,
//! `density/{noise,grid,sparse}.wgsl` are `src/density/`, and `camera.wgsl`,
//! `emission.wgsl`, `shape.wgsl`, `rng.wgsl` and `gpu_types.wgsl` are
//! `src/camera.rs`, `src/emission.rs`, `src/shape.rs`, `src/rng.rs` and
//! `src/gpu/gpu_types.rs`. `render_entry.wgsl` has the renderer's entry point
//! and bindings, `display.wgsl` the display pass, `denoise.wgsl` the denoiser
//! of `src/denoise/`, `kernels.wgsl` the test kernels.
//! WGSL has one namespace: a Rust item keeps its bare name unless that would
//! clash or say too little, and then takes its type or module as a prefix
//! (`Stream::get` is `stream_get`, `volpath::trace` is `volpath_trace`). The
//! Rust <-> WGSL name tables are in the module docs of
//! `src/integrator/ray_march/mod.rs`, `src/integrator/volpath.rs`,
//! `src/integrator/tracking.rs`, `src/integrator/decomposition.rs` and
//! `src/medium/mod.rs`; a test below holds every
//! WGSL name they give to a declaration of the render module.

use std::sync::LazyLock;

macro_rules! shader {
    ($name:literal) => {
        include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/shaders/", $name))
    };
}

fn compose(pieces: &[&str]) -> String {
    let mut s = super::prelude::wgsl_prelude();
    for p in pieces {
        s.push_str(p);
    }
    s
}

/// The pieces the renderer and the test kernels share, in order.
const MARCHER_PIECES: [&str; 5] = [
    shader!("gpu_types.wgsl"),
    shader!("rng.wgsl"),
    shader!("medium/phase.wgsl"),
    shader!("shape.wgsl"),
    shader!("density/noise.wgsl"),
];

/// The render module's own pieces after [`MARCHER_PIECES`], in order: the
/// density fields, the camera and emission, the medium, the integrators
/// (features, the ray marcher, tracking, orders, volpath), then the entry point and
/// bindings.
const RENDER_PIECES: [&str; 13] = [
    shader!("density/grid.wgsl"),
    shader!("density/sparse.wgsl"),
    shader!("camera.wgsl"),
    shader!("emission.wgsl"),
    shader!("medium/medium.wgsl"),
    shader!("medium/sampling.wgsl"),
    shader!("medium/dda.wgsl"),
    shader!("integrator/features.wgsl"),
    shader!("integrator/ray_march.wgsl"),
    shader!("integrator/tracking.wgsl"),
    shader!("integrator/orders.wgsl"),
    shader!("integrator/volpath.wgsl"),
    shader!("render_entry.wgsl"),
];

static RENDER: LazyLock<String> = LazyLock::new(|| {
    let pieces: Vec<&str> = MARCHER_PIECES.iter().chain(&RENDER_PIECES).copied().collect();
    compose(&pieces)
});

static DISPLAY: LazyLock<String> = LazyLock::new(|| compose(&[shader!("gpu_types.wgsl"), shader!("display.wgsl")]));

static DENOISE: LazyLock<String> = LazyLock::new(|| compose(&[shader!("gpu_types.wgsl"), shader!("denoise.wgsl")]));

#[cfg(any(test, feature = "test-support"))]
static KERNELS: LazyLock<String> = LazyLock::new(|| {
    let [a, b, c, d, e] = MARCHER_PIECES;
    compose(&[a, b, c, d, e, shader!("kernels.wgsl")])
});

/// The progressive renderer (`render_frame`).
pub fn render() -> &'static str {
    &RENDER
}

/// The display pass (`resolve_display`).
pub fn display() -> &'static str {
    &DISPLAY
}

/// The denoiser (`denoise_load`, `prefilter_variance`, `atrous_step`).
pub fn denoise() -> &'static str {
    &DENOISE
}

/// The test kernels (`rng_kernel`, `phase_kernel`, `noise_kernel`).
#[cfg(any(test, feature = "test-support"))]
pub fn kernels() -> &'static str {
    &KERNELS
}

/// Every module with its name, for validation.
#[cfg(any(test, feature = "test-support"))]
pub fn all() -> [(&'static str, &'static str); 4] {
    [("render", render()), ("display", display()), ("denoise", denoise()), ("kernels", kernels())]
}

#[cfg(test)]
mod tests {
    use super::*;
    use naga::valid::{Capabilities, ValidationFlags, Validator};
    use std::collections::BTreeSet;

    fn parse(name: &str, source: &str) -> (naga::Module, naga::valid::ModuleInfo) {
        let module =
            naga::front::wgsl::parse_str(source).unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(source)));
        let info = Validator::new(ValidationFlags::all(), Capabilities::default())
            .validate(&module)
            .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(source)));
        (module, info)
    }

    /// The Rust modules whose `//!` docs carry a Rust <-> WGSL name table.
    const NAME_TABLES: [(&str, &str); 6] = [
        ("src/integrator/ray_march/mod.rs", include_str!("../integrator/ray_march/mod.rs")),
        ("src/integrator/volpath.rs", include_str!("../integrator/volpath.rs")),
        ("src/integrator/tracking.rs", include_str!("../integrator/tracking.rs")),
        ("src/integrator/decomposition.rs", include_str!("../integrator/decomposition.rs")),
        ("src/medium/mod.rs", include_str!("../medium/mod.rs")),
        ("src/medium/motion.rs", include_str!("../medium/motion.rs")),
    ];

    /// The WGSL cells of the `| Rust | WGSL |` table in the `//!` doc of `source`
    /// (rows after the header and the `|---|---|` line, each of exactly two cells).
    fn wgsl_cells<'a>(file: &str, source: &'a str) -> Vec<&'a str> {
        let rows: Vec<&str> = source
            .lines()
            .filter_map(|l| l.trim_start().strip_prefix("//!"))
            .map(str::trim)
            .filter(|l| l.starts_with('|'))
            .collect();
        assert!(rows.first() == Some(&"| Rust | WGSL |"), "{file}: no `| Rust | WGSL |` table");
        rows.iter()
            .skip(2)
            .map(|row| {
                let cells: Vec<&str> = row.trim_matches('|').split('|').collect();
                assert_eq!(cells.len(), 2, "{file}: a table row needs two cells: {row}");
                cells[1]
            })
            .collect()
    }

    /// The identifiers inside the backticks of a cell, each with the identifier
    /// before it when it follows a `.` (`MajorantSegment.max` gives `max` with
    /// `MajorantSegment`). `()` and operators separate identifiers; numbers are
    /// skipped.
    fn backticked_names(cell: &str) -> Vec<(Option<String>, String)> {
        let mut names = Vec::new();
        for span in cell.split('`').skip(1).step_by(2) {
            let mut prev: Option<String> = None;
            let mut rest = span;
            while let Some(start) = rest.find(|c: char| c.is_ascii_alphanumeric() || c == '_') {
                let after_dot = rest[..start].ends_with('.');
                let token = &rest[start..];
                let len = token.find(|c: char| !(c.is_ascii_alphanumeric() || c == '_')).unwrap_or(token.len());
                let ident = token[..len].to_string();
                rest = &token[len..];
                if !ident.starts_with(|c: char| c.is_ascii_digit()) {
                    names.push((if after_dot { prev.clone() } else { None }, ident.clone()));
                }
                prev = Some(ident);
            }
        }
        names
    }

    /// Fields of the struct `ty`.
    fn members(module: &naga::Module, ty: naga::Handle<naga::Type>) -> Vec<String> {
        match &module.types[ty].inner {
            naga::TypeInner::Struct { members, .. } => members.iter().filter_map(|m| m.name.clone()).collect(),
            _ => Vec::new(),
        }
    }

    /// What the name tables may name: every declaration of the composed render
    /// module as naga parsed it (so a name that only a comment mentions does not
    /// count), and the fields of each struct.
    struct Declared {
        /// Functions, entry points, structs, `const`s, `override`s and
        /// module-scope `var`s.
        module_scope: BTreeSet<String>,
        /// Arguments, `let`s and `var`s of every function.
        locals: BTreeSet<String>,
        /// Fields of any struct.
        any_field: BTreeSet<String>,
    }

    impl Declared {
        fn of(module: &naga::Module) -> Self {
            let mut module_scope = BTreeSet::new();
            let mut locals = BTreeSet::new();
            let mut any_field = BTreeSet::new();
            let functions =
                module.functions.iter().map(|(_, f)| f).chain(module.entry_points.iter().map(|e| &e.function));
            for f in functions {
                module_scope.extend(f.name.clone());
                locals.extend(f.arguments.iter().filter_map(|a| a.name.clone()));
                locals.extend(f.local_variables.iter().filter_map(|(_, v)| v.name.clone()));
                locals.extend(f.named_expressions.values().cloned());
            }
            module_scope.extend(module.entry_points.iter().map(|e| e.name.clone()));
            for (h, ty) in module.types.iter() {
                if let naga::TypeInner::Struct { .. } = ty.inner {
                    module_scope.extend(ty.name.clone());
                    any_field.extend(members(module, h));
                }
            }
            module_scope.extend(module.constants.iter().filter_map(|(_, c)| c.name.clone()));
            module_scope.extend(module.overrides.iter().filter_map(|(_, o)| o.name.clone()));
            module_scope.extend(module.global_variables.iter().filter_map(|(_, v)| v.name.clone()));
            Self { module_scope, locals, any_field }
        }

        /// Whether `field` is a field of `base`: of the struct `base`, of the
        /// struct type of the module-scope variable `base`, or (`base` a local)
        /// of any struct.
        fn has_field(&self, module: &naga::Module, base: &str, field: &str) -> bool {
            let named = |n: &str| module.types.iter().find(|(_, t)| t.name.as_deref() == Some(n)).map(|(h, _)| h);
            let global = module.global_variables.iter().find(|(_, v)| v.name.as_deref() == Some(base));
            match (named(base), global) {
                (Some(ty), _) => members(module, ty).iter().any(|m| m == field),
                (None, Some((_, v))) => members(module, v.ty).iter().any(|m| m == field),
                (None, None) => self.any_field.contains(field),
            }
        }
    }

    /// Each name the WGSL column of a name table gives is declared in the
    /// composed render module.
    ///
    /// The rule: the WGSL cell of every row of the `| Rust | WGSL |` tables in
    /// [`NAME_TABLES`] is read for the identifiers inside its backticks (so
    /// `subsegment()` is `subsegment`, and `LIGHT_KIND == LIGHT_KIND_BAKED` is two
    /// names; prose outside backticks is not read, so paths and remarks go there).
    /// An identifier counts as declared when naga's parse of the render module
    /// has it as a function, entry point, struct, `const`, `override` or
    /// module-scope `var`, or as an argument, `let` or `var` of some function
    /// (the tables name a few locals). An identifier after a `.` is a field: it
    /// must be a field of the struct before the dot (`MajorantSegment.max`), of
    /// the struct type of the module-scope variable before it (`scene.sigma_t`),
    /// or, after a local (`seg.max`), of some struct. Every table must name
    /// something.
    #[test]
    fn every_name_in_the_name_tables_is_declared_in_wgsl() {
        let (module, _) = parse("render", render());
        let declared = Declared::of(&module);
        let mut missing = Vec::new();
        for (file, source) in NAME_TABLES {
            let cells = wgsl_cells(file, source);
            let names: Vec<_> = cells.iter().flat_map(|c| backticked_names(c)).collect();
            assert!(names.len() >= 5, "{file}: its name table names almost nothing ({} names)", names.len());
            for (base, name) in names {
                let ok = match &base {
                    Some(b) => declared.has_field(&module, b, &name),
                    None => declared.module_scope.contains(&name) || declared.locals.contains(&name),
                };
                if !ok {
                    missing.push(match base {
                        Some(b) => format!("{file}: `{b}.{name}`: no field `{name}` of `{b}`"),
                        None => format!("{file}: `{name}` is not declared in the WGSL"),
                    });
                }
            }
        }
        assert!(missing.is_empty(), "names in the tables that the render module lacks:\n{}", missing.join("\n"));
    }

    #[test]
    fn names_are_read_from_backticks_with_their_fields() {
        let names = backticked_names("`subsegment()`, `MajorantSegment.max` and `LIGHT_KIND == 1`, not this");
        let expect =
            [(None, "subsegment"), (None, "MajorantSegment"), (Some("MajorantSegment"), "max"), (None, "LIGHT_KIND")];
        let expect: Vec<_> = expect.iter().map(|(b, n)| (b.map(str::to_string), n.to_string())).collect();
        assert_eq!(names, expect);
    }
}
