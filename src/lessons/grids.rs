//! Lesson 9, voxel grids and OpenVDB files. A grid stores the density at the
//! corners of a lattice of voxels and blends the eight around a point
//! (trilinear interpolation); a sparse grid stores only the bricks of 8³ voxels
//! that hold anything, and the marcher can step over the empty ones.
//!
//! The check, on the running scene's vdb grid: (1) at the middle of the pinned
//! ray it blends the eight voxels itself and compares the result with the
//! density the renderer looked up; (2) it renders 32x32 for one frame without
//! jitter with empty-space skipping off and on and compares the images (they
//! must agree to 1e-5: a skipped cell has density 0); (3) it reports the
//! grid's bytes against a dense grid over the active voxels' box.

use super::{AbCompare, CheckInput, CheckResult, Lesson, max_relative_difference, no_plots, render_with};
use crate::density::{Density, SparseGrid};
use glam::IVec3;

/// The lesson.
pub const LESSON: Lesson = Lesson {
    number: 9,
    title: "Voxel grids and OpenVDB files",
    text: "A simulation or a modelling tool hands the renderer a density grid: values at the \
           corners of a lattice of voxels. Between corners the renderer blends the eight around the \
           point, weighted by how close it is to each (trilinear interpolation), so the density is \
           continuous and the probe's curve is piecewise smooth.\n\n\
           Most of a smoke plume's box is empty. OpenVDB files store only the 8³-voxel leaves that \
           hold smoke, and volscope keeps them as bricks behind a two-level table, so memory goes \
           with the smoke, not the box. The same table tells the marcher which cells are empty: \
           with 'skip empty space' it steps over them without a lookup, and the image stays the \
           same. This file also holds a temperature grid, which glows as a blackbody.",
    formula: "ρ(x) = Σ_(i,j,k ∈ {0,1}) w_i(f_x) w_j(f_y) w_k(f_z) ρ[⌊g⌋ + (i,j,k)],   w_0(f) = 1 − f,  w_1(f) = f\ng = index coordinates of x,   f = g − ⌊g⌋",
    what_to_try: &[
        "Pin the probe across the plume: the density curve rises and falls between voxel corners.",
        "Toggle 'skip empty space' and compare the frame time: the image does not change.",
        "Raise the density scale: the plume goes opaque and the glow is hidden inside it.",
    ],
    preset: "vdb_plume",
    // The lesson is the sparse grid's lookup: no dense copy by the auto bake.
    overrides: &["render.auto_bake=false"],
    probe_at: Some((0.5, 0.5)),
    check,
    reads_accumulation: false,
    controls: &["medium.density.scale", "render.skip_empty"],
    compare: Some(AbCompare {
        a_label: "marching every cell",
        a: &["render.skip_empty=false"],
        b_label: "skipping empty space",
        b: &["render.skip_empty=true"],
    }),
    plots: no_plots,
    images: None,
    figure_pair: None,
};

/// The trilinear blend of the eight voxels around index point `g`, by the
/// lesson's formula.
pub fn trilinear(grid: &SparseGrid, g: glam::Vec3) -> f32 {
    let base = g.floor();
    let f = g - base;
    let base = base.as_ivec3();
    let mut sum = 0.0;
    for corner in 0..8 {
        let o = IVec3::new(corner & 1, (corner >> 1) & 1, corner >> 2);
        let w = |axis: usize| if o[axis] == 1 { f[axis] } else { 1.0 - f[axis] };
        sum += w(0) * w(1) * w(2) * grid.voxel(base + o);
    }
    sum
}

/// Interpolation at the probe's middle within 1e-5 and skipping unchanged.
fn check(i: &CheckInput<'_>) -> Option<CheckResult> {
    let Density::Sparse(grid) = &i.scene.medium.density else {
        return Some(CheckResult::new(false, "needs a vdb density (a sparse grid)"));
    };
    let p = i.probe?;
    let mid = p.curve.get(p.curve.len() / 2)?;
    let (w, h) = i.image_size;
    let ray = i.scene.camera.ray(p.pixel.0 as f32 + 0.5, p.pixel.1 as f32 + 0.5, w, h);
    let x = ray.origin + ray.dir * mid.t;
    let blended = trilinear(grid, grid.index_of(x));
    let interp_err = (blended - mid.density).abs() / blended.abs().max(mid.density.abs()).max(1e-6);
    let render = |skip: bool| {
        render_with(i.scene, 32, 1, |s| {
            s.skip_empty = skip;
            s.jitter = false;
            s.pixel_jitter = false;
        })
    };
    let skip_diff = max_relative_difference(&render(false), &render(true), 1e-6)?;
    let stats = grid.stats();
    let dense_bytes = grid.active_index_bounds().map_or(0, |(lo, hi)| {
        let d = (hi - lo + IVec3::ONE).as_u64vec3();
        d.x * d.y * d.z * 4
    });
    let mib = |b: u64| b as f64 / (1024.0 * 1024.0);
    Some(CheckResult::new(
        interp_err <= 1e-5 && skip_diff <= 1e-5,
        format!(
            "at t = {:.3}: the eight voxels blend to {blended:.5}, the renderer looked up {:.5} (relative \
             difference {interp_err:.1e}); skipping empty space changes the image by at most {skip_diff:.1e} \
             (both pass at <= 1e-5); {} bricks in {:.2} MiB against {:.2} MiB dense over the active box",
            mid.t,
            mid.density,
            stats.bricks,
            mib(stats.bytes),
            mib(dense_bytes)
        ),
    ))
}
