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
// (src/integrator/decomposition.rs `Component`): its density (the whole
// medium's at the point for delta tracking), its rate, and whether it is the
// minorant's control (decided with no density lookup).
struct Component {
    density: f32,
    sigma_bar: f32,
    control: bool,
}

// decomposition.rs `component`: under FREE_FLIGHT_DELTA the density at `x`
// and `sigma_bar`; under FREE_FLIGHT_DECOMPOSITION the control (the segment's
// minorant at rate mu_c = min * max sigma_t, chosen with probability
// mu_c / sigma_bar, no lookup) or the residual above it at rate sigma_bar - mu_c.
fn component(x: vec3<f32>, seg: MajorantSegment, sigma_bar: f32, rng: ptr<function, Cursor>) -> Component {
    if FREE_FLIGHT == FREE_FLIGHT_DELTA {
        return Component(density_at(x), sigma_bar, false);
    }
    let mu_c = min(seg.min * max3(scene.sigma_t), sigma_bar);
    let mu_r = sigma_bar - mu_c;
    // No number where the choice is certain (as in Rust).
    var control = false;
    if mu_c > 0.0 {
        control = mu_r <= 0.0 || cursor_next(rng) * sigma_bar < mu_c;
    }
    if control {
        return Component(seg.min, mu_c, true);
    }
    return Component(max(density_at(x) - seg.min, 0.0), mu_r, false);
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
