// Tracking against a majorant, as src/integrator/tracking.rs (read its `//!` doc
// for the maths): free-flight sampling, the part of the medium a decomposition
// tracking collision belongs to (src/integrator/decomposition.rs), and the three
// transmittance estimators of volpath's shadow rays.
//
// How it works: Rust's `track` walks the segments of a ray and calls a closure
// at each tentative collision; WGSL has no closures, so `track()` is one step of
// it (within one segment, true at the next tentative collision) and each caller
// writes the walk out: a loop over `dda_next()` segments with its sampling
// density `sigma`, and `while track(...)` within each. The budget `tau` (drawn
// when it is negative) carries over from segment to segment, as in Rust.
// `transmittance()` is `transmittance`, with the estimator the pipeline was
// specialised for (`ESTIMATOR`): its branches are `ratio_tracking`,
// `delta_tracking` and `residual_ratio_tracking` (`ratio_tracking_with` with
// CONTROL), operation for operation.

// The part of the medium a tentative collision is tracked against
// (src/integrator/decomposition.rs `Component`, whose `at` is the coefficients
// and `density` here): the whole medium at the point for delta tracking, its
// rate, and whether it is the minorant's control (decided with no lookup).
struct Component {
    sigma_a: vec3<f32>,
    sigma_s: vec3<f32>,
    sigma_t: vec3<f32>,
    density: f32,
    sigma_bar: f32,
    control: bool,
}

// decomposition.rs `component`, operation for operation: under
// FREE_FLIGHT_DELTA, or without a control (mu_c = min * min_c sigma_t = 0), the
// medium at `x` against `sigma_bar`; under FREE_FLIGHT_DECOMPOSITION the grey
// control at rate mu_c (chosen with probability mu_c / sigma_bar, no lookup) or
// the residual at rate sigma_bar - mu_c, each with the medium's albedo.
fn component(x: vec3<f32>, seg: MajorantSegment, sigma_bar: f32, rng: ptr<function, Cursor>) -> Component {
    var mu_c = 0.0;
    if FREE_FLIGHT == FREE_FLIGHT_DECOMPOSITION {
        mu_c = min(seg.min * min(scene.sigma_t.x, min(scene.sigma_t.y, scene.sigma_t.z)), sigma_bar);
    }
    if mu_c <= 0.0 {
        let d = density_at(x);
        return Component(scene.sigma_a * d, scene.sigma_s * d, scene.sigma_t * d, d, sigma_bar, false);
    }
    let mu_r = sigma_bar - mu_c;
    // No number where the choice is certain (as in Rust).
    let control = mu_r <= 0.0 || cursor_next(rng) * sigma_bar < mu_c;
    let mean_t = (scene.sigma_t.x + scene.sigma_t.y + scene.sigma_t.z) / 3.0;
    var sigma_t = vec3<f32>(mu_c);
    // Padded by 4 ulp (1.1920929e-7 is f32's epsilon): volpath's P_r rounds
    // to 1 (as in Rust).
    var density = mu_c / mean_t * (1.0 + 4.0 * 1.1920929e-7);
    var rate = mu_c;
    if !control {
        let d = density_at(x);
        sigma_t = max(scene.sigma_t * d - vec3<f32>(mu_c), vec3<f32>(0.0));
        density = max(d - mu_c / mean_t, 0.0);
        rate = mu_r;
    }
    return Component(
        sigma_t * (scene.sigma_a / scene.sigma_t),
        sigma_t * (scene.sigma_s / scene.sigma_t),
        sigma_t,
        density,
        rate,
        control,
    );
}

// One step of tracking.rs `track` within a segment ending at `t1` with sampling
// density `sigma`: moves `t` to the next tentative collision and returns true,
// or spends the segment's optical depth from the budget `tau` and returns false.
// The budget (drawn when it is negative) carries over to the next segment.
fn track(t: ptr<function, f32>, tau: ptr<function, f32>, sigma: f32, t1: f32, rng: ptr<function, Cursor>) -> bool {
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

// The ESTIMATOR's estimate of the transmittance over `span` of `ray` through a
// heterogeneous medium (tracking.rs `transmittance`), drawing from `rng`.
fn transmittance(ray: Ray, span: vec2<f32>, rng: ptr<function, Cursor>) -> vec3<f32> {
    var dda = dda_new(ray, span.x, span.y);
    var tr = vec3<f32>(1.0);
    var control_depth = 0.0;
    var tau = -1.0;
    let max_sigma_t = max3(scene.sigma_t);
    loop {
        if dda.done {
            break;
        }
        let seg = dda_next(&dda);
        var sigma = sigma_bar(seg.max);
        if ESTIMATOR == ESTIMATOR_RESIDUAL_RATIO {
            sigma = max(sigma_bar(seg.max) - seg.min * max_sigma_t, 0.0);
            control_depth += seg.min * (seg.t1 - seg.t0);
        }
        if !(sigma > 0.0) {
            continue;
        }
        var t = seg.t0;
        while track(&t, &tau, sigma, seg.t1, rng) {
            let d = density_at(ray.origin + ray.dir * t);
            if ESTIMATOR == ESTIMATOR_DELTA {
                let sigma_t = scene.sigma_t * d;
                let p_real = min((sigma_t.x + sigma_t.y + sigma_t.z) / (3.0 * sigma), 1.0);
                if cursor_next(rng) < p_real {
                    return vec3<f32>(0.0);
                }
                tr *= max(vec3<f32>(1.0) - sigma_t / sigma, vec3<f32>(0.0)) / (1.0 - p_real);
            } else {
                var residual = d;
                if ESTIMATOR == ESTIMATOR_RESIDUAL_RATIO {
                    residual = d - seg.min;
                }
                tr *= max(vec3<f32>(1.0) - scene.sigma_t * (residual / sigma), vec3<f32>(0.0));
                if max3(tr) < SHADOW_ROULETTE_BELOW {
                    if cursor_next(rng) < SHADOW_ROULETTE_SURVIVE {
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
