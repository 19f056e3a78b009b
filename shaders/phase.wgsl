// Henyey-Greenstein phase function, as src/phase.rs: cos_theta is the cosine
// between the propagation direction and the direction toward the light (g > 0
// scatters forward, toward the light). The denominator is written so that it
// never cancels near the forward (g > 0) or backward (g < 0) peak.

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
