// Henyey-Greenstein phase function, as src/medium/phase.rs: cos_theta is the cosine
// between the propagation direction and the direction toward the light (g > 0
// scatters forward, toward the light). The denominator is written so that it
// never cancels near the forward (g > 0) or backward (g < 0) peak.
// `PhaseFunction::eval` with the kernel's choice of phase function is
// medium/medium.wgsl `phase_eval()` (this file is shared with the test kernels,
// which have no `HG` constant).

const INV_4PI: f32 = 0.07957747154594767;

fn henyey_greenstein(g: f32, cos_theta: f32) -> f32 {
    let c = clamp(cos_theta, -1.0, 1.0);
    var denom: f32;
    if g >= 0.0 {
        denom = (1.0 - g) * (1.0 - g) + 2.0 * g * (1.0 - c);
    } else {
        denom = (1.0 + g) * (1.0 + g) - 2.0 * g * (1.0 + c);
    }
    return (1.0 - g * g) * INV_4PI / (denom * sqrt(denom));
}

// A direction w with density henyey_greenstein(g, dot(ray_dir, w)), from two
// uniform numbers: src/medium/phase.rs `sample_henyey_greenstein`, operation for
// operation (including glam's `any_orthonormal_pair`, the frame of Duff et al.).
fn sample_henyey_greenstein(ray_dir: vec3<f32>, g: f32, u1: f32, u2: f32) -> vec3<f32> {
    var cos_theta: f32;
    if abs(g) < 1e-3 {
        cos_theta = 1.0 - 2.0 * u1;
    } else {
        let s = (1.0 - g * g) / (1.0 - g + 2.0 * g * u1);
        cos_theta = clamp((1.0 + g * g - s * s) / (2.0 * g), -1.0, 1.0);
    }
    let sin_theta = sqrt(max(1.0 - cos_theta * cos_theta, 0.0));
    let phi = 6.283185307179586 * u2;
    // Rust's signum: +1 for +0.
    let sign = select(-1.0, 1.0, ray_dir.z >= 0.0);
    let a = -1.0 / (sign + ray_dir.z);
    let b = ray_dir.x * ray_dir.y * a;
    let t = vec3<f32>(1.0 + sign * ray_dir.x * ray_dir.x * a, sign * b, -sign * ray_dir.x);
    let bt = vec3<f32>(b, sign + ray_dir.y * ray_dir.y * a, -ray_dir.y);
    return normalize(t * (sin_theta * cos(phi)) + bt * (sin_theta * sin(phi)) + ray_dir * cos_theta);
}
