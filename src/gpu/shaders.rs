//! The WGSL sources, embedded at build time and composed into modules.
//!
//! How it works: WGSL has no includes, so each module is the concatenation of the
//! shared pieces it needs (structs, RNG, phase function, noise, shapes, grids)
//! followed by its entry points. Module-scope declarations in WGSL may be used
//! before they appear, so a piece can call a function (`grid_fetch`) or read a
//! binding (`perm_table`) that the entry-point file declares.

macro_rules! shader {
    ($name:literal) => {
        include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/shaders/", $name))
    };
}

/// The progressive renderer (`render_frame`).
pub const RENDER: &str = concat!(
    shader!("gpu_types.wgsl"),
    shader!("rng.wgsl"),
    shader!("phase.wgsl"),
    shader!("shape.wgsl"),
    shader!("noise.wgsl"),
    shader!("grid.wgsl"),
    shader!("render.wgsl"),
);

/// The display pass (`resolve_display`).
pub const DISPLAY: &str = concat!(shader!("gpu_types.wgsl"), shader!("display.wgsl"));

/// The test kernels (`rng_kernel`, `phase_kernel`, `noise_kernel`).
pub const KERNELS: &str = concat!(
    shader!("gpu_types.wgsl"),
    shader!("rng.wgsl"),
    shader!("phase.wgsl"),
    shader!("shape.wgsl"),
    shader!("noise.wgsl"),
    shader!("kernels.wgsl"),
);

/// Every module with its name, for validation.
pub const ALL: [(&str, &str); 3] = [("render", RENDER), ("display", DISPLAY), ("kernels", KERNELS)];
