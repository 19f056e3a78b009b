//! The WGSL sources, embedded at build time and composed into modules.
//!
//! How it works: WGSL has no includes, so each module is the concatenation of the
//! generated prelude ([`super::prelude::wgsl_prelude`]: the constants Rust and WGSL
//! share, written from the Rust values) and the shared pieces it needs (structs,
//! RNG, phase function, noise, shapes, grids), followed by its entry points.
//! Module-scope declarations in WGSL may be used before they appear, so a piece
//! can call a function (`grid_fetch`) or read a binding (`perm_table`) that the
//! entry-point file declares. Each module is composed once, on first use.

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

static RENDER: LazyLock<String> = LazyLock::new(|| {
    let [a, b, c, d, e] = MARCHER_PIECES;
    compose(&[
        a,
        b,
        c,
        d,
        e,
        shader!("density/grid.wgsl"),
        shader!("density/sparse.wgsl"),
        shader!("integrator/ray_march.wgsl"),
        shader!("integrator/volpath.wgsl"),
    ])
});

static DISPLAY: LazyLock<String> = LazyLock::new(|| compose(&[shader!("gpu_types.wgsl"), shader!("display.wgsl")]));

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

/// The test kernels (`rng_kernel`, `phase_kernel`, `noise_kernel`).
#[cfg(any(test, feature = "test-support"))]
pub fn kernels() -> &'static str {
    &KERNELS
}

/// Every module with its name, for validation.
#[cfg(any(test, feature = "test-support"))]
pub fn all() -> [(&'static str, &'static str); 3] {
    [("render", render()), ("display", display()), ("kernels", kernels())]
}
