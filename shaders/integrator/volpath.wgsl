// volpath: null-scattering path tracing, a port of src/integrator/volpath.rs
// (read its `//!` doc for the estimator), with the random numbers of the layout in
// src/rng.rs, number for number. `Volpath::trace` is `volpath_trace()` and
// `Volpath::shadow` is `volpath_shadow()`; the tracking they do is
// integrator/tracking.wgsl, the majorant segments medium/dda.wgsl, the medium
// medium/medium.wgsl and medium/sampling.wgsl. With ORDERS, each contribution
// also goes to `order_add()` (integrator/orders.wgsl) at its scattering order.
//
// How it works: a megakernel: one invocation follows its camera path to the end.
// A wavefront design (queues of rays per stage) pays off where stages have very
// different costs and shading is heavy; here every stage is the same tracking
// loop over the same density lookups, so a wavefront would move the same
// divergence into queue traffic. The megakernel stays one readable port of the
// CPU code; the price is that lanes whose paths end early idle until the longest
// path of their workgroup ends, which `volscope bench` shows as paths per second.
// Rust's `track` closure (what happens at a tentative collision) is the body of
// the `while track(...)` loop below.
//
// Lavapipe (the CPU Vulkan the tests run on) ends a shader's loops after 65535
// iterations in all (see `UNROLL` in integrator/ray_march.wgsl); the tests'
// volpath scenes stay far below. Real GPUs have no such limit.

// Transmittance along `ray` to the volume's exit (volpath.rs `Volpath::shadow`):
// closed form for a homogeneous medium, else the ESTIMATOR (tracking.wgsl
// `transmittance()`) drawing from the stream `key`.
fn volpath_shadow(ray: Ray, key: u32) -> vec3<f32> {
    let span = intersect_shape(scene, SHAPE_BOX, ray.origin, ray.dir);
    if !(span.y > span.x) {
        return vec3<f32>(1.0);
    }
    if DENSITY_KIND == DENSITY_KIND_CONSTANT {
        let d = min(scene.density, MAX_DENSITY);
        return exp(-(scene.sigma_t * (d * (span.y - span.x))));
    }
    var rng = Cursor(key, 0u);
    return transmittance(ray, span, &rng);
}

// Radiance arriving at the camera along `camera_ray` (volpath.rs `Volpath::trace`).
fn volpath_trace(camera_ray: Ray, pixel: u32) -> vec3<f32> {
    var radiance = vec3<f32>(0.0);
    var beta = vec3<f32>(1.0);
    // beta with every albedo factor left out: what roulette reads (volpath.rs).
    var beta_free = vec3<f32>(1.0);
    var ray = camera_ray;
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
            var dda = dda_new(ray, span.x, span.y);
            var tau = -1.0;
            loop {
                if dda.done || scattered || absorbed {
                    break;
                }
                let seg = dda_next(&dda);
                let sigma_bar = sigma_bar(seg.max);
                if !(sigma_bar > 0.0) {
                    continue;
                }
                var t = seg.t0;
                while track(&t, &tau, sigma_bar, seg.t1, &rng) {
                    let x = ray.origin + ray.dir * t;
                    // The part of the medium tracked: all of it for delta tracking.
                    let c = component(x, seg, sigma_bar, &rng);
                    let sigma_bar = c.sigma_bar;
                    if EMIT {
                        radiance += beta * c.sigma_a * emission_radiance(x) / sigma_bar;
                        if ORDERS {
                            order_add(bounce, CONTRIBUTION_EMISSION, beta * c.sigma_t * emission_radiance(x) / sigma_bar);
                        }
                    }
                    // Real collisions scatter weighted by the albedo (volpath.rs).
                    let p_real = real_collision_probability(mean_t * c.density, sigma_bar);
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
                        beta *= c.sigma_s / (sigma_bar * p_s);
                        beta_free *= c.sigma_t / (sigma_bar * p_s);
                        p = x;
                        scattered = true;
                        break;
                    }
                    let w = max(vec3<f32>(sigma_bar) - c.sigma_t, vec3<f32>(0.0)) / (sigma_bar * p_n);
                    beta *= w;
                    beta_free *= w;
                }
            }
        }
        if absorbed {
            return radiance;
        }
        if !scattered {
            if bounce == 0u || ENV {
                let l = beta * scene.background;
                radiance += l;
                if ORDERS {
                    order_add(bounce, CONTRIBUTION_LIGHT, l);
                }
            }
            return radiance;
        }
        if bounce == scene.max_bounces {
            return radiance;
        }
        bounce += 1u;
        let b = bounce - 1u;
        if max3(scene.irradiance) > 0.0 {
            let to_light = Ray(p, scene.dir_to_light);
            let tr = volpath_shadow(to_light, stream_key(pixel, path_stream(b, PATH_SHADOW)));
            let l = beta * phase_eval(dot(ray.dir, scene.dir_to_light)) * scene.irradiance * tr;
            radiance += l;
            if ORDERS {
                order_add(bounce, CONTRIBUTION_LIGHT, l);
            }
        }
        if bounce == scene.max_bounces && !ENV {
            return radiance;
        }
        let dir_rng = stream_key(pixel, path_stream(b, PATH_DIRECTION));
        let u = stream_get_2d(dir_rng, 0u);
        let dir = sample_henyey_greenstein(ray.dir, g, u.x, u.y);
        if bounce == scene.max_bounces {
            let key = stream_key(pixel, path_stream(b, PATH_ENV));
            let env = Ray(p, dir);
            let l = beta * scene.background * volpath_shadow(env, key);
            if ORDERS {
                order_add(bounce, CONTRIBUTION_LIGHT, l);
            }
            return radiance + l;
        }
        if bounce >= PATH_ROULETTE_AFTER {
            let q = min(max3(beta_free), 1.0);
            if !(stream_get(dir_rng, 2u) < q) {
                return radiance;
            }
            beta /= q;
            beta_free /= q;
        }
        ray = Ray(p, dir);
    }
    return radiance;
}
