// The participating medium, as src/medium/mod.rs: what the medium is at a point
// and what a majorant bound becomes as a sampling density. The coefficients at
// density 1 (`Medium::sigma_a`, `sigma_s`, `sigma_t`) are `scene.sigma_a`,
// `scene.sigma_s`, `scene.sigma_t`; `Medium::sigma_bar_scale` is
// `scene.sigma_scale` (as `MediumView::sigma_scale`).
//
// How it works: `density_at()` is `MediumView::density_at`, the density field the
// pipeline was specialised for (`DENSITY_KIND`: constant, density/noise.wgsl,
// density/grid.wgsl or density/sparse.wgsl) clamped to MAX_DENSITY there and
// nowhere else. `MediumView::at` (`MediumProperties`) has no struct here: the
// integrators multiply the coefficients by `density_at()` where they use them.
// `sigma_bar()` turns a majorant segment's density bound into tracking's sampling
// density. `attenuation()` is Beer-Lambert with a series for tiny depths (below).
// `phase_eval()` is the kernel's phase function (`Medium::phase_for(HG)`,
// medium/phase.wgsl) evaluated.

// Motion blur (src/medium/motion.rs): the sample's time in the shutter,
// seconds from the frame (`Motion::time`), set by `sample_time()` before the
// integrator runs; 0 elsewhere (the test kernels).
var<private> dt_secs: f32 = 0.0;

// `Motion::time`: (xi - 1/2) * shutter_secs with xi number 0 of STREAM_TIME.
fn sample_time(pixel: u32) -> f32 {
    return (stream_get(stream_key(pixel, STREAM_TIME), 0u) - 0.5) * motion.shutter_secs;
}

// `VelocityField::at`: the three component grids less their offset, through
// the grid-to-world matrix.
fn velocity_at(p: vec3<f32>) -> vec3<f32> {
    let o = motion.offset;
    let raw = vec3<f32>(
        sparse_lookup(motion.velocity_x, p) - o,
        sparse_lookup(motion.velocity_y, p) - o,
        sparse_lookup(motion.velocity_z, p) - o,
    );
    return motion.linear_x * raw.x + motion.linear_y * raw.y + motion.linear_z * raw.z;
}

// `DensityField::read_point` (`Moved`): where a lookup at p reads the medium,
// moved back along the velocity to the sample's time; p without MOTION.
fn read_point(p: vec3<f32>) -> vec3<f32> {
    if MOTION {
        return p - velocity_at(p) * dt_secs;
    }
    return p;
}

fn density_at(p_frame: vec3<f32>) -> f32 {
    let p = read_point(p_frame);
    if DENSITY_KIND == DENSITY_KIND_SPARSE {
        return min(sparse_lookup(scene.sparse, p), MAX_DENSITY);
    } else if DENSITY_KIND == DENSITY_KIND_NOISE {
        return min(noise_density(scene, SHAPE_BOX, p), MAX_DENSITY);
    } else if DENSITY_KIND == DENSITY_KIND_GRID {
        return min(grid_lookup(scene.density_grid, 0u, p), MAX_DENSITY);
    }
    return min(scene.density, MAX_DENSITY);
}

// The sampling density over a majorant segment whose density bound is `bound`
// (`MediumView::sigma_bar`): bound * max_c sigma_t(c) * majorant_scale.
fn sigma_bar(bound: f32) -> f32 {
    return bound * scene.sigma_scale;
}

// exp(-x) per channel (`attenuation` in src/medium/mod.rs). Vulkan lets `exp` be off
// by 3 + 2|x| ulp, and the march multiplies n attenuations together, so for thin
// subsegments (where n is large) a biased ulp compounds: 1e5 steps of a 1e-6
// relative bias are 10%. Below x = SERIES_BELOW the Taylor series to x^4
// (truncation x^5 / 120 = 2e-10 relative) is correctly rounded in practice, as
// the CPU's `expf` is. The CPU calls `exp` throughout: the two differ by rounding
// only, which the agreement tests bound.
fn attenuation(x: vec3<f32>) -> vec3<f32> {
    let series = 1.0 - x * (1.0 - x * (0.5 - x * (1.0 / 6.0 - x * (1.0 / 24.0))));
    return select(exp(-x), series, x < vec3<f32>(SERIES_BELOW));
}

// The largest channel (glam's `Vec3::max_element`).
fn max3(v: vec3<f32>) -> f32 {
    return max(v.x, max(v.y, v.z));
}

// `medium.phase.eval(cos_theta)` with the phase function `Medium::phase_for(HG)`:
// Henyey-Greenstein, or isotropic without HG.
fn phase_eval(cos_theta: f32) -> f32 {
    if HG {
        return henyey_greenstein(scene.g, cos_theta);
    }
    return INV_4PI;
}
