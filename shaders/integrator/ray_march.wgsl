// The progressive renderer: one camera ray per pixel per frame through the
// single-scattering ray marcher, added into the accumulation buffer. A port of
// src/integrator/ and src/backend/cpu.rs (read their `//!` docs for the maths,
// and the Rust <-> WGSL name table in src/integrator/mod.rs); the structs are in
// gpu_types.wgsl (see src/gpu/gpu_types.rs).
//
// Specialisation: the pipeline-overridable constants below are set per scene from
// the one `KernelFeatures` of src/integrator/features.rs (src/gpu/pipeline.rs), so a homogeneous medium compiles no density lookup and uses
// the closed-form light transmittance, an isotropic medium compiles no HG, a medium
// without emission no emission term, and so on. Branches on them are constant
// once the pipeline is created, and the driver removes the dead ones.

// Keep in sync with `pipeline_constants` in src/gpu/pipeline.rs. The enums' values
// are named in the prelude (DENSITY_KIND_GRID, ...: `WgslCode`, src/wgsl_code.rs).
override SHAPE_BOX: bool = false;
// Constant, procedural noise, voxel grid or sparse brick grid.
override DENSITY_KIND: u32 = 0u;
// With EMIT: constant Le, blackbody of a temperature grid, or colour times a grid.
override EMISSION_KIND: u32 = 0u;
// Closed form (homogeneous), marched, or baked optical depth.
override LIGHT_KIND: u32 = 0u;
override SCATTER: bool = true;
override EMIT: bool = false;
override HG: bool = true;
// None, cut-off or Russian roulette.
override TERMINATION: u32 = 0u;
override BACKWARD: bool = false;
override ENERGY_CONSERVING: bool = false;
override JITTER: bool = true;
override PIXEL_JITTER: bool = true;
// volpath (volpath.wgsl) instead of the ray marcher.
override VOLPATH: bool = false;
// The background lights the medium (`background_lights`).
override ENV: bool = false;

@group(0) @binding(0) var<uniform> scene: SceneParams;
@group(0) @binding(1) var<uniform> frame_params: FrameParams;
@group(0) @binding(2) var<storage, read_write> accum: array<AccumPixel>;
@group(0) @binding(3) var<storage, read> density_data: array<f32>;
@group(0) @binding(4) var<storage, read> light_depth_data: array<f32>;
@group(0) @binding(5) var<storage, read> perm_table: array<u32, 256>;
// (max, min) density per majorant cell, x fastest (volpath).
@group(0) @binding(6) var<storage, read> majorant_data: array<vec2<f32>>;
// The blue-noise mask's ranks (src/rng/blue_noise.rs), read by rng.wgsl.
@group(0) @binding(7) var<storage, read> blue_noise_mask: array<u32>;
// The density buffer again, as words: the sparse grids' tables (sparse.wgsl).
@group(0) @binding(8) var<storage, read> density_words: array<u32>;

// MAX_DENSITY (the density clamp), SERIES_BELOW (where the energy-conserving
// weight and `attenuation()` switch to their series) and MAX_STEPS come from the
// generated prelude (src/limits.rs), with the reasons for their values.
// Marching loops are unrolled four times by hand. Mesa's lavapipe (the CPU
// Vulkan driver the tests run on) stops a shader's loops after 65535 iterations
// in all, counted over every loop of a batch of SIMD lanes (a hang guard,
// LP_MAX_TGSI_LOOP_ITERATIONS); unrolling lets a 100000-step march, or 128 steps
// with 32 light steps of 5-octave noise, stay under it. Real GPUs have no such
// limit, and the unrolling costs nothing there.
const UNROLL: u32 = 4u;

fn grid_fetch(which: u32, index: u32) -> f32 {
    if which == 0u {
        return density_data[index];
    }
    return light_depth_data[index];
}

fn sparse_value(index: u32) -> f32 {
    return density_data[index];
}

fn sparse_index(index: u32) -> u32 {
    return density_words[index];
}

// Emitted radiance at p, as `Emission::radiance` in src/emission.rs: scene.emission
// is the constant, the blackbody intensity or the grid-scale colour.
fn emission_at(p: vec3<f32>) -> vec3<f32> {
    if EMISSION_KIND == EMISSION_KIND_BLACKBODY {
        let t = (sparse_lookup(scene.emission_grid, p) - scene.temperature_offset) * scene.temperature_scale;
        // As BlackbodyTable::lookup: 0 below MIN_TEMPERATURE_K (and NaN), linear in T.
        if !(t >= BLACKBODY_MIN_K) {
            return vec3<f32>(0.0);
        }
        let last = f32(BLACKBODY_ENTRIES - 1u);
        let f = min(t * scene.blackbody_entries_per_kelvin, last);
        let i = min(u32(f), BLACKBODY_ENTRIES - 2u);
        let frac = f - f32(i);
        let o = scene.blackbody_offset + 4u * i;
        let a = vec3<f32>(density_data[o], density_data[o + 1u], density_data[o + 2u]);
        let b = vec3<f32>(density_data[o + 4u], density_data[o + 5u], density_data[o + 6u]);
        return scene.emission * mix(a, b, vec3<f32>(frac));
    } else if EMISSION_KIND == EMISSION_KIND_GRID_SCALE {
        return scene.emission * sparse_lookup(scene.emission_grid, p);
    }
    return scene.emission;
}

fn density_at(p: vec3<f32>) -> f32 {
    if DENSITY_KIND == DENSITY_KIND_SPARSE {
        return min(sparse_lookup(scene.sparse, p), MAX_DENSITY);
    } else if DENSITY_KIND == DENSITY_KIND_NOISE {
        return min(noise_density(scene, SHAPE_BOX, p), MAX_DENSITY);
    } else if DENSITY_KIND == DENSITY_KIND_GRID {
        return min(grid_lookup(scene.density_grid, 0u, p), MAX_DENSITY);
    }
    return min(scene.density, MAX_DENSITY);
}

// (1 - exp(-s dx)) / s, finite for every s >= 0.
fn ec_weight_1(s: f32, dx: f32) -> f32 {
    let x = s * dx;
    if x < SERIES_BELOW {
        return dx * (1.0 - x * (0.5 - x * (1.0 / 6.0 - x * (1.0 / 24.0))));
    }
    return (1.0 - exp(-x)) / s;
}

fn energy_conserving_weight(sigma_t: vec3<f32>, dx: f32) -> vec3<f32> {
    return vec3<f32>(ec_weight_1(sigma_t.x, dx), ec_weight_1(sigma_t.y, dx), ec_weight_1(sigma_t.z, dx));
}

// Density at light sample j.
fn light_sample(p: vec3<f32>, dir: vec3<f32>, t0: f32, dl: f32, stream: u32, j: u32) -> f32 {
    var u = 0.5;
    if JITTER {
        u = stream_get(stream, j);
    }
    return density_at(p + dir * (t0 + (f32(j) + u) * dl));
}

fn light_transmittance(p: vec3<f32>, step: u32, pixel: u32) -> vec3<f32> {
    let dir = scene.dir_to_light;
    if LIGHT_KIND == LIGHT_KIND_BAKED {
        return exp(-(scene.sigma_t * grid_lookup(scene.light_depth, 1u, p)));
    }
    let t = intersect_shape(scene, SHAPE_BOX, p, dir);
    if LIGHT_KIND == LIGHT_KIND_CLOSED_FORM {
        let chord = select(0.0, t.y - t.x, t.y > t.x);
        return exp(-((scene.sigma_t * scene.density) * chord));
    }
    if !(t.y > t.x) {
        return vec3<f32>(1.0);
    }
    let dl = (t.y - t.x) / f32(scene.light_steps);
    let stream = stream_key(pixel, STREAM_LIGHT_BASE + step);
    var depth = 0.0;
    let n = scene.light_steps;
    for (var j = 0u; j < n; j += UNROLL) {
        depth += light_sample(p, dir, t.x, dl, stream, j);
        if j + 1u < n {
            depth += light_sample(p, dir, t.x, dl, stream, j + 1u);
        }
        if j + 2u < n {
            depth += light_sample(p, dir, t.x, dl, stream, j + 2u);
        }
        if j + 3u < n {
            depth += light_sample(p, dir, t.x, dl, stream, j + 3u);
        }
    }
    return exp(-(scene.sigma_t * min(depth * dl, MAX_DENSITY)));
}

// Transmittance from `p` (density `d`) along the environment direction of
// camera sample i (march.rs `env_transmittance`).
fn env_transmittance(ray: Ray, p: vec3<f32>, d: f32, i: u32, pixel: u32) -> vec3<f32> {
    let dirs = stream_key(pixel, STREAM_ENV_DIR);
    var g = 0.0;
    if HG {
        g = scene.g;
    }
    let u = stream_get_2d(dirs, i);
    let w = sample_henyey_greenstein(ray.dir, g, u.x, u.y);
    let t = intersect_shape(scene, SHAPE_BOX, p, w);
    if DENSITY_KIND == DENSITY_KIND_CONSTANT {
        let chord = select(0.0, t.y - t.x, t.y > t.x);
        return exp(-(scene.sigma_t * (d * chord)));
    }
    if !(t.y > t.x) {
        return vec3<f32>(1.0);
    }
    let dl = (t.y - t.x) / f32(scene.light_steps);
    let stream = stream_key(pixel, STREAM_ENV_LIGHT_BASE + i);
    var depth = 0.0;
    let n = scene.light_steps;
    for (var j = 0u; j < n; j += UNROLL) {
        depth += light_sample(p, w, t.x, dl, stream, j);
        if j + 1u < n {
            depth += light_sample(p, w, t.x, dl, stream, j + 1u);
        }
        if j + 2u < n {
            depth += light_sample(p, w, t.x, dl, stream, j + 2u);
        }
        if j + 3u < n {
            depth += light_sample(p, w, t.x, dl, stream, j + 3u);
        }
    }
    return exp(-(scene.sigma_t * min(depth * dl, MAX_DENSITY)));
}

fn step_count(length: f32) -> u32 {
    if scene.step_length > 0.0 {
        return clamp(u32(ceil(length / scene.step_length)), 1u, MAX_STEPS);
    }
    return scene.steps;
}

// Attenuation and weighted source w * S of one subsegment.
struct Subsegment {
    attenuation: vec3<f32>,
    weighted_source: vec3<f32>,
}

struct Factors {
    attenuation: vec3<f32>,
    weight: vec3<f32>,
}

// exp(-x) per channel for the subsegment attenuation. Vulkan lets `exp` be off
// by 3 + 2|x| ulp, and the march multiplies n attenuations together, so for thin
// subsegments (where n is large) a biased ulp compounds: 1e5 steps of a 1e-6
// relative bias are 10%. Below x = SERIES_BELOW the Taylor series to x^4
// (truncation x^5 / 120 = 2e-10 relative) is correctly rounded in practice, as
// the CPU's `expf` is. The CPU (src/integrator/quadrature.rs `attenuation`) calls
// `exp` throughout: the two differ by rounding only, which the agreement tests bound.
fn attenuation(x: vec3<f32>) -> vec3<f32> {
    let series = 1.0 - x * (1.0 - x * (0.5 - x * (1.0 / 6.0 - x * (1.0 / 24.0))));
    return select(exp(-x), series, x < vec3<f32>(SERIES_BELOW));
}

fn factors(d: f32, dx: f32) -> Factors {
    let sigma_t = scene.sigma_t * d;
    let att = attenuation(sigma_t * dx);
    if ENERGY_CONSERVING {
        return Factors(att, energy_conserving_weight(sigma_t, dx));
    }
    return Factors(att, att * dx);
}

struct Ray {
    origin: vec3<f32>,
    dir: vec3<f32>,
}

fn subsegment(ray: Ray, t0: f32, dx: f32, i: u32, constant: Factors, pe: vec3<f32>, pixel: u32, cam: u32) -> Subsegment {
    var u = 0.5;
    if JITTER {
        u = stream_get(cam, i);
    }
    let p = ray.origin + ray.dir * (t0 + (f32(i) + u) * dx);
    var d: f32;
    var f: Factors;
    if DENSITY_KIND == DENSITY_KIND_CONSTANT {
        d = min(scene.density, MAX_DENSITY);
        f = constant;
    } else {
        d = density_at(p);
        if d <= 0.0 {
            return Subsegment(vec3<f32>(1.0), vec3<f32>(0.0));
        }
        f = factors(d, dx);
    }
    var src = vec3<f32>(0.0);
    if SCATTER {
        let light_t = light_transmittance(p, i, pixel);
        // (w * d sigma_s) <= 1 first, so huge coefficients never meet a huge
        // phase value in one product.
        src += (f.weight * (scene.sigma_s * d)) * pe * light_t;
        if ENV {
            src += (f.weight * (scene.sigma_s * d)) * scene.background * env_transmittance(ray, p, d, i, pixel);
        }
    }
    if EMIT {
        src += (f.weight * (scene.sigma_a * d)) * emission_at(p);
    }
    return Subsegment(f.attenuation, src);
}

fn max3(v: vec3<f32>) -> f32 {
    return max(v.x, max(v.y, v.z));
}

// What a march carries from subsegment to subsegment.
struct MarchState {
    radiance: vec3<f32>,
    transmittance: vec3<f32>,
    // Terminated (cut off, or killed by roulette).
    done: bool,
}

// What every subsegment of one ray shares.
struct MarchInputs {
    ray: Ray,
    t0: f32,
    dx: f32,
    constant: Factors,
    pe: vec3<f32>,
    pixel: u32,
    cam: u32,
    roulette: u32,
}

// Forward marching: T carried from t0, then termination.
fn forward_step(st: ptr<function, MarchState>, m: MarchInputs, i: u32) {
    if (*st).done {
        return;
    }
    let s = subsegment(m.ray, m.t0, m.dx, i, m.constant, m.pe, m.pixel, m.cam);
    (*st).radiance += (*st).transmittance * s.weighted_source;
    (*st).transmittance *= s.attenuation;
    if TERMINATION != TERMINATION_NONE && max3((*st).transmittance) < scene.roulette_threshold {
        if TERMINATION == TERMINATION_CUTOFF {
            // Cut-off: the rest of the ray is treated as opaque (biased dark).
            (*st).transmittance = vec3<f32>(0.0);
            (*st).done = true;
            return;
        }
        // Survive with probability 1/d: u < 1/d written as u * d < 1.
        if stream_get(m.roulette, i) * scene.roulette_d < 1.0 {
            (*st).transmittance *= scene.roulette_d;
        } else {
            (*st).transmittance = vec3<f32>(0.0);
            (*st).done = true;
        }
    }
}

// Backward marching: composite L = L * att + w S from t1 toward t0.
fn backward_step(st: ptr<function, MarchState>, m: MarchInputs, i: u32) {
    let s = subsegment(m.ray, m.t0, m.dx, i, m.constant, m.pe, m.pixel, m.cam);
    (*st).radiance = (*st).radiance * s.attenuation + s.weighted_source;
    (*st).transmittance *= s.attenuation;
}

// Radiance arriving at the ray's origin.
fn trace(ray: Ray, pixel: u32) -> vec3<f32> {
    let hit = intersect_shape(scene, SHAPE_BOX, ray.origin, ray.dir);
    if !(hit.y > hit.x) {
        return scene.background;
    }
    let t0 = hit.x;
    let t1 = hit.y;
    var pe = vec3<f32>(0.0);
    if SCATTER {
        var phase = INV_4PI;
        if HG {
            phase = henyey_greenstein(scene.g, dot(ray.dir, scene.dir_to_light));
        }
        pe = phase * scene.irradiance;
    }
    let n = step_count(t1 - t0);
    let dx = (t1 - t0) / f32(n);
    let cam = stream_key(pixel, STREAM_CAMERA);
    var constant = Factors(vec3<f32>(1.0), vec3<f32>(0.0));
    if DENSITY_KIND == DENSITY_KIND_CONSTANT {
        let d0 = min(scene.density, MAX_DENSITY);
        if d0 <= 0.0 {
            // Every subsegment is empty: vacuum.
            return scene.background;
        }
        constant = factors(d0, dx);
    }
    var st = MarchState(vec3<f32>(0.0), vec3<f32>(1.0), false);
    let m = MarchInputs(ray, t0, dx, constant, pe, pixel, cam, stream_key(pixel, STREAM_ROULETTE));
    if BACKWARD {
        for (var k = 0u; k < n; k += UNROLL) {
            backward_step(&st, m, n - 1u - k);
            if k + 1u < n {
                backward_step(&st, m, n - 2u - k);
            }
            if k + 2u < n {
                backward_step(&st, m, n - 3u - k);
            }
            if k + 3u < n {
                backward_step(&st, m, n - 4u - k);
            }
        }
    } else {
        for (var i = 0u; i < n && !st.done; i += UNROLL) {
            forward_step(&st, m, i);
            if i + 1u < n {
                forward_step(&st, m, i + 1u);
            }
            if i + 2u < n {
                forward_step(&st, m, i + 2u);
            }
            if i + 3u < n {
                forward_step(&st, m, i + 3u);
            }
        }
    }
    let radiance = st.radiance;
    let transmittance = st.transmittance;
    return scene.background * transmittance + radiance;
}

fn camera_ray(x_px: f32, y_px: f32) -> Ray {
    let w = f32(scene.width);
    let h = f32(scene.height);
    let aspect = w / h;
    let ndc_x = 2.0 * x_px / w - 1.0;
    let ndc_y = 1.0 - 2.0 * y_px / h;
    let local = vec3<f32>(ndc_x * scene.tan_half_fov_y * aspect, ndc_y * scene.tan_half_fov_y, 1.0);
    let dir = scene.cam_right * local.x + scene.cam_up * local.y + scene.cam_forward * local.z;
    return Ray(scene.eye, normalize(dir));
}

@compute @workgroup_size(WORKGROUP_SIZE, WORKGROUP_SIZE, 1)
fn render_frame(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x >= scene.width || id.y >= scene.height {
        return;
    }
    let index = id.y * scene.width + id.x;
    let pixel = pixel_sampler(id.xy, index, frame_params.frame, scene.seed);
    var u = 0.5;
    var v = 0.5;
    if PIXEL_JITTER {
        let uv = stream_get_2d(stream_key(pixel, STREAM_PIXEL), 0u);
        u = uv.x;
        v = uv.y;
    }
    let ray = camera_ray(f32(id.x) + u, f32(id.y) + v);
    var radiance: vec3<f32>;
    if VOLPATH {
        radiance = trace_volpath(ray, pixel);
    } else {
        radiance = trace(ray, pixel);
    }
    // Kahan summation: `compensation` carries what the f32 sum rounded away. A
    // compiler that reassociates floats (lavapipe's LLVM does) folds
    // (t - sum) - y to 0, since t = sum + y; routing t through a select on a
    // uniform it cannot know (`_pad0` is always 0) keeps the subtraction real.
    let a = accum[index];
    let sample = vec4<f32>(radiance, 0.0);
    let y = sample - a.compensation;
    let t = a.sum + y;
    let t_opaque = select(t, y, frame_params._pad0 != 0u);
    accum[index] = AccumPixel(t, (t_opaque - a.sum) - y, a.sum_sq + sample * sample);
}
