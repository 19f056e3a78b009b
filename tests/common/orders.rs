//! Scenes and comparisons the order-layer tests share (`tests/render/orders.rs`
//! on the CPU, `tests/gpu/gpu_orders.rs` on the GPU).
//!
//! Albedos here are dyadic fractions at a sigma_t that is one too (sigma_t 4,
//! albedo 255/256 or 15/16), so that f32(sigma_a) + f32(sigma_s) is the same
//! sigma_t at every albedo: the paths (which read only sigma_t and g) are then
//! the same bit for bit, and a reweighted render can be held to a fresh one
//! with the same seed to rounding.

use glam::Vec3;
use volscope::output::RgbImage;

/// ms_cloud's medium (forward scattering, a noise cloud, sky and sun) given by
/// extinction and albedo, small and unbaked.
pub const CLOUD: &str = r#"
background = [0.2, 0.32, 0.6]
background_lights = true
[medium]
sigma_t = 4.0
albedo = 0.99609375
g = 0.8
density = { kind = "noise", scale = 4.0, frequency = 1.8, octaves = 4, offset = 0.1, falloff_start = 0.6, falloff_end = 1.0, seed = 3 }
[light]
dir_to_light = [0.6, 0.5, -0.6]
irradiance = [4.0, 3.9, 3.7]
[render]
integrator = "volpath"
max_bounces = 64
"#;

/// The `emissive` preset's cloud under volpath, at sigma_t 2.
pub const EMISSIVE: &str = r#"
[medium]
sigma_t = 2.0
albedo = 0.25
emission = [3.0, 0.9, 0.15]
density = { kind = "noise", scale = 3.0, frequency = 2.2, octaves = 5, offset = 0.05, falloff_start = 0.4, falloff_end = 1.0, seed = 5 }
[light]
dir_to_light = [-0.5, 1.0, 0.6]
irradiance = [0.6, 0.8, 1.2]
[render]
integrator = "volpath"
max_bounces = 16
"#;

/// Largest |a - b| relative to max(|b|, floor) over pixels and channels.
pub fn max_rel_diff(a: &RgbImage, b: &RgbImage, floor: f32) -> f32 {
    a.pixels
        .iter()
        .zip(&b.pixels)
        .map(|(x, y)| ((*x - *y).abs() / y.abs().max(Vec3::splat(floor))).max_element())
        .fold(0.0, f32::max)
}

/// Per 8x8 block (channel sums): (values, standard errors) of `acc`'s mean.
fn blocks(mean: &RgbImage, se: &RgbImage) -> Vec<(f64, f64)> {
    let (w, h) = (mean.width as usize, mean.height as usize);
    let mut out = Vec::new();
    for by in (0..h).step_by(8) {
        for bx in (0..w).step_by(8) {
            let (mut v, mut var) = (0.0, 0.0);
            for y in by..(by + 8).min(h) {
                for x in bx..(bx + 8).min(w) {
                    let i = y * w + x;
                    v += mean.pixels[i].element_sum() as f64;
                    // Channels of a pixel are correlated: their errors add (the
                    // larger bound of |r + g + b|'s error).
                    var += (se.pixels[i].element_sum() as f64).powi(2);
                }
            }
            out.push((v, var.sqrt()));
        }
    }
    out
}

/// Asserts that images `a` and `b` (each a mean with its per-pixel standard
/// errors) agree within 4 standard errors of their difference in every 8x8
/// block (channel sums) and in the whole image: for Gaussian errors a false
/// alarm once in 16,000 blocks. `label` names the comparison.
pub fn blocks_agree(label: &str, a: (&RgbImage, &RgbImage), b: (&RgbImage, &RgbImage)) {
    let (ours, theirs) = (blocks(a.0, a.1), blocks(b.0, b.1));
    let (mut sum, mut var, mut total) = (0.0, 0.0, 0.0);
    for (i, ((x, sx), (y, sy))) in ours.iter().zip(&theirs).enumerate() {
        let se = (sx * sx + sy * sy).sqrt();
        assert!((x - y).abs() <= 4.0 * se, "{label}: block {i}: {x} vs {y} (se {se})");
        (sum, var, total) = (sum + x - y, var + se * se, total + y);
    }
    assert!(sum.abs() <= 4.0 * var.sqrt(), "{label}: mean off by {sum} (se {})", var.sqrt());
    eprintln!("{label}: image sum {total:.3}, off by {sum:.4} (se {:.4})", var.sqrt());
}
