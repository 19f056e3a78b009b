// volpath: null-scattering path tracing, a port of src/integrator/volpath.rs
// (the estimator), src/integrator/tracking.rs (delta tracking and the shadow-ray
// estimators) and src/medium/majorant/dda.rs (the DDA), with the random numbers of the
// layout in src/rng.rs, number for number. Part of the render module: it uses
// its bindings (`majorant_data`), `density_at`, `Ray` and `max3`.
//
// A megakernel: one invocation follows its camera path to the end. A wavefront
// design (queues of rays per stage) pays off where stages have very different
// costs and shading is heavy; here every stage is the same tracking loop over
// the same density lookups, so a wavefront would move the same divergence into
// queue traffic. The megakernel stays one readable port of the CPU code; the
// price is that lanes whose paths end early idle until the longest path of
// their workgroup ends, which `volscope bench` shows as paths per second.
//
// Lavapipe (the CPU Vulkan the tests run on) ends a shader's loops after 65535
// iterations in all (see render.wgsl); the tests' volpath scenes stay far
// below. Real GPUs have no such limit.

// ESTIMATOR: ESTIMATOR_RATIO, ESTIMATOR_DELTA or ESTIMATOR_RESIDUAL_RATIO
// (the codes of `WgslCode` in src/wgsl_code.rs, named in the prelude).
override ESTIMATOR: u32 = 0u;

const F32_MAX: f32 = 3.4028234663852886e38;

// A piece of a ray with constant density bounds (MajorantSegment).
struct Segment {
    t0: f32,
    t1: f32,
    max_density: f32,
    min_density: f32,
}

// The DDA's state (src/medium/majorant/dda.rs `Dda`).
struct Dda {
    cell: vec3<i32>,
    step: vec3<i32>,
    t_next: vec3<f32>,
    t_delta: vec3<f32>,
    t: f32,
    t_end: f32,
    done: bool,
}

// A stream read in order (src/rng.rs `Cursor`).
struct Cursor {
    key: u32,
    index: u32,
}

fn cursor_next(c: ptr<function, Cursor>) -> f32 {
    let v = stream_get((*c).key, (*c).index);
    (*c).index += 1u;
    return v;
}

fn path_stream(bounce: u32, kind: u32) -> u32 {
    return STREAM_PATH_BASE + bounce * PATH_STREAMS + kind;
}

fn exponential(u: f32) -> f32 {
    return -log(1.0 - u);
}

fn majorant_resolution() -> vec3<i32> {
    return vec3<i32>(i32(scene.majorant.res_x), i32(scene.majorant.res_y), i32(scene.majorant.res_z));
}

fn majorant_cell(c: vec3<i32>) -> vec2<f32> {
    let g = scene.majorant;
    return majorant_data[(u32(c.z) * g.res_y + u32(c.y)) * g.res_x + u32(c.x)];
}

// The segments of [t0, t1] of `ray`. A homogeneous medium has one, with its
// density as both bounds.
fn dda_start(ray: Ray, t0: f32, t1: f32) -> Dda {
    var d = Dda(vec3<i32>(0), vec3<i32>(0), vec3<f32>(F32_MAX), vec3<f32>(F32_MAX), t0, t1, !(t1 > t0));
    if DENSITY_KIND == DENSITY_KIND_CONSTANT {
        return d;
    }
    let g = scene.majorant;
    let cpu = g.voxels_per_unit;
    let p = ray.origin + ray.dir * t0;
    let last = majorant_resolution() - vec3<i32>(1);
    let gc = min(max(floor((p - g.min) * cpu), vec3<f32>(0.0)), vec3<f32>(last));
    d.cell = vec3<i32>(gc);
    let positive = ray.dir > vec3<f32>(0.0);
    let moving = ray.dir != vec3<f32>(0.0);
    let face = g.min + (vec3<f32>(d.cell) + select(vec3<f32>(0.0), vec3<f32>(1.0), positive)) / cpu;
    let dir = select(vec3<f32>(1.0), ray.dir, moving);
    d.step = select(vec3<i32>(0), select(vec3<i32>(-1), vec3<i32>(1), positive), moving);
    d.t_next = select(vec3<f32>(F32_MAX), t0 + max((face - p) / dir, vec3<f32>(0.0)), moving);
    d.t_delta = select(vec3<f32>(F32_MAX), 1.0 / (cpu * abs(dir)), moving);
    return d;
}

fn dda_next(d: ptr<function, Dda>) -> Segment {
    if DENSITY_KIND == DENSITY_KIND_CONSTANT {
        (*d).done = true;
        return Segment((*d).t, (*d).t_end, scene.majorant_max, scene.majorant_min);
    }
    let bounds = majorant_cell((*d).cell);
    let tn = (*d).t_next;
    var axis = 2;
    if tn.x <= tn.y && tn.x <= tn.z {
        axis = 0;
    } else if tn.y <= tn.z {
        axis = 1;
    }
    let exit = tn[axis];
    let next_cell = (*d).cell[axis] + (*d).step[axis];
    var end = exit;
    if exit >= (*d).t_end || next_cell < 0 || next_cell >= majorant_resolution()[axis] {
        (*d).done = true;
        end = (*d).t_end;
    } else {
        (*d).cell[axis] = next_cell;
        (*d).t_next[axis] += (*d).t_delta[axis];
    }
    let seg = Segment((*d).t, end, bounds.x, bounds.y);
    (*d).t = end;
    return seg;
}

// One step of tracking.rs `track` within a segment ending at `t1` with sampling
// density `sigma`: moves `t` to the next tentative collision and returns true,
// or spends the segment's optical depth from the budget `tau` and returns false.
// The budget (drawn when it is negative) carries over to the next segment.
fn next_collision(t: ptr<function, f32>, tau: ptr<function, f32>, sigma: f32, t1: f32, rng: ptr<function, Cursor>) -> bool {
    if *tau < 0.0 {
        *tau = exponential(cursor_next(rng));
    }
    let budget = sigma * (t1 - *t);
    if *tau >= budget {
        *tau -= budget;
        return false;
    }
    *t += *tau / sigma;
    *tau = -1.0;
    return true;
}

// Transmittance from `origin` along `dir` to the volume's exit: closed form for
// a homogeneous medium, else the ESTIMATOR (tracking.rs `transmittance`).
fn shadow_transmittance(origin: vec3<f32>, dir: vec3<f32>, key: u32) -> vec3<f32> {
    let span = intersect_shape(scene, SHAPE_BOX, origin, dir);
    if !(span.y > span.x) {
        return vec3<f32>(1.0);
    }
    if DENSITY_KIND == DENSITY_KIND_CONSTANT {
        let d = min(scene.density, MAX_DENSITY);
        return exp(-(scene.sigma_t * (d * (span.y - span.x))));
    }
    let ray = Ray(origin, dir);
    var dda = dda_start(ray, span.x, span.y);
    var rng = Cursor(key, 0u);
    var tr = vec3<f32>(1.0);
    var control_depth = 0.0;
    var tau = -1.0;
    let max_sigma_t = max3(scene.sigma_t);
    loop {
        if dda.done {
            break;
        }
        let seg = dda_next(&dda);
        var sigma = seg.max_density * scene.sigma_scale;
        if ESTIMATOR == ESTIMATOR_RESIDUAL_RATIO {
            sigma = max(seg.max_density * scene.sigma_scale - seg.min_density * max_sigma_t, 0.0);
            control_depth += seg.min_density * (seg.t1 - seg.t0);
        }
        if !(sigma > 0.0) {
            continue;
        }
        var t = seg.t0;
        while next_collision(&t, &tau, sigma, seg.t1, &rng) {
            let d = density_at(origin + dir * t);
            if ESTIMATOR == ESTIMATOR_DELTA {
                let sigma_t = scene.sigma_t * d;
                let p_real = min((sigma_t.x + sigma_t.y + sigma_t.z) / (3.0 * sigma), 1.0);
                if cursor_next(&rng) < p_real {
                    return vec3<f32>(0.0);
                }
                tr *= max(vec3<f32>(1.0) - sigma_t / sigma, vec3<f32>(0.0)) / (1.0 - p_real);
            } else {
                var residual = d;
                if ESTIMATOR == ESTIMATOR_RESIDUAL_RATIO {
                    residual = d - seg.min_density;
                }
                tr *= max(vec3<f32>(1.0) - scene.sigma_t * (residual / sigma), vec3<f32>(0.0));
                if max3(tr) < SHADOW_ROULETTE_BELOW {
                    if cursor_next(&rng) < SHADOW_ROULETTE_SURVIVE {
                        tr /= SHADOW_ROULETTE_SURVIVE;
                    } else {
                        return vec3<f32>(0.0);
                    }
                }
            }
        }
    }
    if ESTIMATOR == ESTIMATOR_RESIDUAL_RATIO {
        tr *= exp(-(scene.sigma_t * min(control_depth, MAX_DENSITY)));
    }
    return tr;
}

fn phase_value(cos_theta: f32) -> f32 {
    if HG {
        return henyey_greenstein(scene.g, cos_theta);
    }
    return INV_4PI;
}

// Radiance arriving at the camera along `camera` (volpath.rs `Volpath::trace`).
fn trace_volpath(camera: Ray, pixel: u32) -> vec3<f32> {
    var radiance = vec3<f32>(0.0);
    var beta = vec3<f32>(1.0);
    var ray = camera;
    var bounce = 0u;
    let mean_t = (scene.sigma_t.x + scene.sigma_t.y + scene.sigma_t.z) / 3.0;
    let scatters = max3(scene.sigma_s) > 0.0;
    var g = 0.0;
    if HG {
        g = scene.g;
    }
    loop {
        var scattered = false;
        var absorbed = false;
        var p = vec3<f32>(0.0);
        let span = intersect_shape(scene, SHAPE_BOX, ray.origin, ray.dir);
        if span.y > span.x {
            var rng = Cursor(stream_key(pixel, path_stream(bounce, PATH_FLIGHT)), 0u);
            var dda = dda_start(ray, span.x, span.y);
            var tau = -1.0;
            loop {
                if dda.done || scattered || absorbed {
                    break;
                }
                let seg = dda_next(&dda);
                let sigma = seg.max_density * scene.sigma_scale;
                if !(sigma > 0.0) {
                    continue;
                }
                var t = seg.t0;
                while next_collision(&t, &tau, sigma, seg.t1, &rng) {
                    let x = ray.origin + ray.dir * t;
                    let d = density_at(x);
                    if EMIT {
                        radiance += beta * (scene.sigma_a * d) * emission_at(x) / sigma;
                    }
                    // Real collisions scatter weighted by the albedo (volpath.rs).
                    let p_real = min(mean_t * d / sigma, 1.0);
                    var p_a = 0.0;
                    var p_s = p_real;
                    if !scatters {
                        p_a = p_real;
                        p_s = 0.0;
                    }
                    let p_n = 1.0 - p_a - p_s;
                    let u = cursor_next(&rng);
                    if u < p_a {
                        absorbed = true;
                        break;
                    }
                    if u < p_a + p_s {
                        beta *= (scene.sigma_s * d) / (sigma * p_s);
                        p = x;
                        scattered = true;
                        break;
                    }
                    beta *= max(vec3<f32>(sigma) - scene.sigma_t * d, vec3<f32>(0.0)) / (sigma * p_n);
                }
            }
        }
        if absorbed {
            return radiance;
        }
        if !scattered {
            if bounce == 0u || ENV {
                radiance += beta * scene.background;
            }
            return radiance;
        }
        if bounce == scene.max_bounces {
            return radiance;
        }
        bounce += 1u;
        let b = bounce - 1u;
        if max3(scene.irradiance) > 0.0 {
            let tr = shadow_transmittance(p, scene.dir_to_light, stream_key(pixel, path_stream(b, PATH_SHADOW)));
            radiance += beta * phase_value(dot(ray.dir, scene.dir_to_light)) * scene.irradiance * tr;
        }
        if bounce == scene.max_bounces && !ENV {
            return radiance;
        }
        let dirs = stream_key(pixel, path_stream(b, PATH_DIRECTION));
        let u = stream_get_2d(dirs, 0u);
        let dir = sample_henyey_greenstein(ray.dir, g, u.x, u.y);
        if bounce == scene.max_bounces {
            let key = stream_key(pixel, path_stream(b, PATH_ENV));
            radiance += beta * scene.background * shadow_transmittance(p, dir, key);
            return radiance;
        }
        if bounce >= PATH_ROULETTE_AFTER {
            let q = min(max3(beta), 1.0);
            if !(stream_get(dirs, 2u) < q) {
                return radiance;
            }
            beta /= q;
        }
        ray = Ray(p, dir);
    }
    return radiance;
}
