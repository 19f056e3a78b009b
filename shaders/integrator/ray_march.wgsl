// The single-scattering ray marcher, a port of src/integrator/ray_march/ (read
// its `//!` docs for the maths, and the Rust <-> WGSL name table in
// src/integrator/ray_march/mod.rs): the quadrature (quadrature.rs: `Factors`,
// `factors()`, `energy_conserving_weight()`), the light transmittance (light.rs:
// `light_transmittance()`, by the strategy `LIGHT_KIND` names), the march
// (march.rs: `MarchInputs`, `subsegment()`, `MarchState`, `forward_step()`,
// `backward_step()`, `env_transmittance()`, `env_depth()`), the octaves (octaves.rs: `octave_sum()`,
// `set_octave_weights()`) and `ray_march_trace()` (mod.rs
// `trace`, with the loops of `Marcher::march`).
//
// How it works: [t0, t1] of the camera ray is cut into n equal subsegments, one
// sample each; `subsegment()` gives a subsegment's attenuation and weighted
// source, and the march combines them forward (carrying T, with termination) or
// backward (compositing). What the CPU decides by monomorphising (density field,
// light strategy, scatter, emit, quadrature, direction, termination) the
// pipeline constants of integrator/features.wgsl decide here.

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

// Optical depth toward the light (sigma_t times the density integral), by the
// strategy LIGHT_KIND names (light.rs `LightTransmittance::depth`).
fn light_depth(p: vec3<f32>, step: u32, pixel: u32) -> vec3<f32> {
    let dir = scene.dir_to_light;
    if LIGHT_KIND == LIGHT_KIND_BAKED {
        return scene.sigma_t * grid_lookup(scene.light_depth, 1u, p);
    }
    let t = intersect_shape(scene, SHAPE_BOX, p, dir);
    if LIGHT_KIND == LIGHT_KIND_CLOSED_FORM {
        let chord = select(0.0, t.y - t.x, t.y > t.x);
        return (scene.sigma_t * scene.density) * chord;
    }
    if !(t.y > t.x) {
        return vec3<f32>(0.0);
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
    return scene.sigma_t * min(depth * dl, MAX_DENSITY);
}

// exp(-light_depth()), and 1 where a marched light ray misses the volume (a
// grazing sample): exactly 1, as the marcher had it before the depth was
// split out, whatever the driver's exp(-0) gives.
fn light_transmittance(p: vec3<f32>, step: u32, pixel: u32) -> vec3<f32> {
    if LIGHT_KIND == LIGHT_KIND_MARCHED {
        let t = intersect_shape(scene, SHAPE_BOX, p, scene.dir_to_light);
        if !(t.y > t.x) {
            return vec3<f32>(1.0);
        }
    }
    return exp(-light_depth(p, step, pixel));
}

// The environment direction of camera sample i, drawn from the phase function.
fn env_direction(ray: Ray, i: u32, pixel: u32) -> vec3<f32> {
    let dirs = stream_key(pixel, STREAM_ENV_DIR);
    var g = 0.0;
    if HG {
        g = scene.g;
    }
    let u = stream_get_2d(dirs, i);
    return sample_henyey_greenstein(ray.dir, g, u.x, u.y);
}

// Transmittance from `p` (density `d`) along the environment direction `w`
// of camera sample i: exp(-env_depth()), and exactly 1 where a marched ray
// misses the volume (as `light_transmittance()`).
fn env_transmittance(p: vec3<f32>, w: vec3<f32>, d: f32, i: u32, pixel: u32) -> vec3<f32> {
    if DENSITY_KIND != DENSITY_KIND_CONSTANT {
        let t = intersect_shape(scene, SHAPE_BOX, p, w);
        if !(t.y > t.x) {
            return vec3<f32>(1.0);
        }
    }
    return exp(-env_depth(p, w, d, i, pixel));
}

// Optical depth from `p` (density `d`) along the environment direction `w`
// of camera sample i (march.rs `env_depth`).
fn env_depth(p: vec3<f32>, w: vec3<f32>, d: f32, i: u32, pixel: u32) -> vec3<f32> {
    let t = intersect_shape(scene, SHAPE_BOX, p, w);
    if DENSITY_KIND == DENSITY_KIND_CONSTANT {
        let chord = select(0.0, t.y - t.x, t.y > t.x);
        return scene.sigma_t * (d * chord);
    }
    if !(t.y > t.x) {
        return vec3<f32>(0.0);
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
    return scene.sigma_t * min(depth * dl, MAX_DENSITY);
}

// The octaves of multiple scattering (octaves.rs), where OCTAVES > 1: per ray,
// a^i p(g c^i, cos theta) E (`MarchInputs.octave_sun`) and a^i background
// (`OctaveSet.env_weights`), set by `ray_march_trace()`.
var<private> octave_sun: array<vec3<f32>, MAX_OCTAVES>;
var<private> octave_env: array<vec3<f32>, MAX_OCTAVES>;

// sum over the octaves of weight_i exp(-b^i depth), the weights of the
// environment or of the sun (octaves.rs `octave_sum`).
fn octave_sum(env: bool, depth: vec3<f32>) -> vec3<f32> {
    var sum = vec3<f32>(0.0);
    var b_pow = 1.0;
    for (var i = 0u; i < OCTAVES; i++) {
        sum += select(octave_sun[i], octave_env[i], env) * attenuation(b_pow * depth);
        b_pow *= scene.octave_b;
    }
    return sum;
}

// The per-ray octave weights (octaves.rs `OctaveSet::sun_weights`, and
// `env_weights`).
fn set_octave_weights(cos_theta: f32) {
    var a_pow = 1.0;
    var g = scene.g;
    for (var i = 0u; i < OCTAVES; i++) {
        var phase = INV_4PI;
        if HG {
            phase = henyey_greenstein(g, cos_theta);
        }
        octave_sun[i] = (a_pow * phase) * scene.irradiance;
        octave_env[i] = a_pow * scene.background;
        a_pow *= scene.octave_a;
        g *= scene.octave_c;
    }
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


fn factors(d: f32, dx: f32) -> Factors {
    let sigma_t = scene.sigma_t * d;
    let att = attenuation(sigma_t * dx);
    if ENERGY_CONSERVING {
        return Factors(att, energy_conserving_weight(sigma_t, dx));
    }
    return Factors(att, att * dx);
}

fn subsegment(ray: Ray, t0: f32, dx: f32, i: u32, constant: Factors, phase_irradiance: vec3<f32>, pixel: u32, cam: u32) -> Subsegment {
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
        // (w * d sigma_s) <= 1 first, so huge coefficients never meet a huge
        // phase value in one product.
        let scattered = f.weight * (scene.sigma_s * d);
        if OCTAVES > 1u {
            src += scattered * octave_sum(false, light_depth(p, i, pixel));
            if ENV {
                src += scattered * octave_sum(true, env_depth(p, env_direction(ray, i, pixel), d, i, pixel));
            }
        } else {
            let light_t = light_transmittance(p, i, pixel);
            src += scattered * phase_irradiance * light_t;
            if ENV {
                src += scattered * scene.background * env_transmittance(p, env_direction(ray, i, pixel), d, i, pixel);
            }
        }
    }
    if EMIT {
        src += (f.weight * (scene.sigma_a * d)) * emission_radiance(p);
    }
    return Subsegment(f.attenuation, src);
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
    phase_irradiance: vec3<f32>,
    pixel: u32,
    cam: u32,
    roulette: u32,
}

// Forward marching: T carried from t0, then termination.
fn forward_step(st: ptr<function, MarchState>, m: MarchInputs, i: u32) {
    if (*st).done {
        return;
    }
    let s = subsegment(m.ray, m.t0, m.dx, i, m.constant, m.phase_irradiance, m.pixel, m.cam);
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
    let s = subsegment(m.ray, m.t0, m.dx, i, m.constant, m.phase_irradiance, m.pixel, m.cam);
    (*st).radiance = (*st).radiance * s.attenuation + s.weighted_source;
    (*st).transmittance *= s.attenuation;
}

// Radiance arriving at the ray's origin (ray_march/mod.rs `trace`).
fn ray_march_trace(ray: Ray, pixel: u32) -> vec3<f32> {
    let hit = intersect_shape(scene, SHAPE_BOX, ray.origin, ray.dir);
    if !(hit.y > hit.x) {
        return scene.background;
    }
    let t0 = hit.x;
    let t1 = hit.y;
    var phase_irradiance = vec3<f32>(0.0);
    if SCATTER {
        var phase = INV_4PI;
        if HG {
            phase = henyey_greenstein(scene.g, dot(ray.dir, scene.dir_to_light));
        }
        phase_irradiance = phase * scene.irradiance;
        if OCTAVES > 1u {
            set_octave_weights(dot(ray.dir, scene.dir_to_light));
        }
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
    let m = MarchInputs(ray, t0, dx, constant, phase_irradiance, pixel, cam, stream_key(pixel, STREAM_ROULETTE));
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
