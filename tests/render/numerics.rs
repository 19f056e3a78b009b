//! Numerical tests of the CPU integrator against analytic answers and against
//! itself: Beer-Lambert, quadrature order, marching direction, jitter, roulette.

use crate::common::*;
use glam::{DVec3, Vec3};
use volscope::backend::ProgressiveRenderer;
use volscope::integrator::{KernelFeatures, KernelPath, trace};
use volscope::output::RgbImage;
use volscope::rng::PixelSampler;
use volscope::stats::RunningStats;

// ---------------------------------------------------------------- Beer-Lambert

/// Chord length of the f64 ray (o, d) through the unit-ish sphere (c, r).
fn sphere_chord(o: DVec3, d: DVec3, c: DVec3, r: f64) -> f64 {
    let oc = o - c;
    let b = oc.dot(d);
    let disc = b * b - (oc.length_squared() - r * r);
    if disc <= 0.0 {
        return 0.0;
    }
    let s = disc.sqrt();
    ((-b + s).max(0.0) - (-b - s).max(0.0)).max(0.0)
}

fn box_chord(o: DVec3, d: DVec3, lo: DVec3, hi: DVec3) -> f64 {
    let inv = d.recip();
    let a = (lo - o) * inv;
    let b = (hi - o) * inv;
    let t0 = a.min(b).max_element().max(0.0);
    let t1 = a.max(b).min_element();
    (t1 - t0).max(0.0)
}

/// Per-pixel mean and variance of exp(-sigma_t chord) over a 32 x 32 stratified
/// grid of points in the pixel, with the camera model recomputed in f64.
fn analytic_transmittance(
    w: u32,
    h: u32,
    eye: DVec3,
    target: DVec3,
    fov_deg: f64,
    chord: impl Fn(DVec3, DVec3) -> f64,
    sigma_t: f64,
) -> Vec<(f64, f64)> {
    let fwd = (target - eye).normalize();
    let right = fwd.cross(DVec3::Y).normalize();
    let up = right.cross(fwd);
    let t = (fov_deg.to_radians() * 0.5).tan();
    let aspect = w as f64 / h as f64;
    let m = 32;
    let mut out = Vec::new();
    for y in 0..h {
        for x in 0..w {
            let mut s = RunningStats::default();
            for j in 0..m {
                for i in 0..m {
                    let px = x as f64 + (i as f64 + 0.5) / m as f64;
                    let py = y as f64 + (j as f64 + 0.5) / m as f64;
                    let nx = (2.0 * px / w as f64 - 1.0) * t * aspect;
                    let ny = (1.0 - 2.0 * py / h as f64) * t;
                    let d = (fwd + right * nx + up * ny).normalize();
                    s.push((-sigma_t * chord(eye, d)).exp());
                }
            }
            out.push((s.mean(), s.variance()));
        }
    }
    out
}

fn check_beer_lambert(name: &str, toml: &str, chord: impl Fn(DVec3, DVec3) -> f64, eye: DVec3) {
    let (w, h, frames) = (24, 20, 64);
    let sigma_t = 0.7 + 0.0; // sigma_a 0.7, sigma_s 0
    // The tolerance below is the standard error of independent samples: the
    // independent sampler, whose pixel points are that. (A stratified sampler's
    // error on a silhouette pixel is not bounded by it: one of 64 net points may
    // land in a sliver a thousandth of the pixel wide.)
    let img = render(scene(toml, &["render.sampler=independent"]), w, h, frames);
    let reference = analytic_transmittance(w, h, eye, DVec3::ZERO, 40.0, &chord, sigma_t);
    let mut worst = 0.0f64;
    for (i, (p, (mean, var))) in img.pixels.iter().zip(&reference).enumerate() {
        // Sampling error of a mean of `frames` uniform points: 5 standard errors,
        // plus 1e-5 for f32 arithmetic and the 32x32 reference's own quadrature.
        let tol = 5.0 * (var / frames as f64).sqrt() + 1e-5;
        for c in 0..3 {
            let err = (p[c] as f64 - mean).abs();
            worst = worst.max(err / tol);
            if err > tol {
                let expected = RgbImage {
                    width: w,
                    height: h,
                    pixels: reference.iter().map(|(m, _)| Vec3::splat(*m as f32)).collect(),
                };
                let dir = write_failure_images(name, &img, &expected);
                panic!(
                    "{name}: pixel {i} channel {c}: {} vs analytic {mean} (tol {tol}); images in {}",
                    p[c],
                    dir.display()
                );
            }
        }
    }
    assert!(worst > 0.0);
}

#[test]
fn beer_lambert_sphere_matches_the_pixel_averaged_analytic_transmittance() {
    let toml = "background = 1.0\n[medium]\nsigma_a = 0.7\nsigma_s = 0.0\n[render]\nsteps = 7\n";
    check_beer_lambert(
        "beer_lambert_sphere",
        toml,
        |o, d| sphere_chord(o, d, DVec3::ZERO, 1.0),
        DVec3::new(0.0, 0.0, 4.0),
    );
}

#[test]
fn beer_lambert_box_matches_the_pixel_averaged_analytic_transmittance() {
    let eye = DVec3::new(2.0, 1.5, 3.0);
    let toml = "background = 1.0\n[camera]\neye = [2.0, 1.5, 3.0]\n[volume]\nshape = \"box\"\nmin = [-0.9, -0.6, -1.0]\nmax = [0.9, 0.6, 1.0]\n[medium]\nsigma_a = 0.7\nsigma_s = 0.0\n";
    let (lo, hi) = (DVec3::new(-0.9, -0.6, -1.0), DVec3::new(0.9, 0.6, 1.0));
    check_beer_lambert("beer_lambert_box", toml, move |o, d| box_chord(o, d, lo, hi), eye);
}

#[test]
fn beer_lambert_through_pixel_centres_is_exact_to_rounding() {
    let toml = "background = [1.0, 0.5, 2.0]\n[medium]\nsigma_a = [0.2, 0.7, 3.0]\nsigma_s = 0.0\n[render]\npixel_jitter = false\nsteps = 13\n";
    let img = render(scene(toml, &[]), 16, 16, 1);
    let reference = analytic_transmittance(16, 16, DVec3::new(0.0, 0.0, 4.0), DVec3::ZERO, 40.0, |_, _| 0.0, 0.0);
    assert_eq!(reference.len(), 256);
    let cam = volscope::camera::Camera::look_at(Vec3::new(0.0, 0.0, 4.0), Vec3::ZERO, Vec3::Y, 40.0).unwrap();
    for y in 0..16 {
        for x in 0..16 {
            let d = cam.ray(x as f32 + 0.5, y as f32 + 0.5, 16, 16).dir.as_dvec3();
            let chord = sphere_chord(DVec3::new(0.0, 0.0, 4.0), d, DVec3::ZERO, 1.0);
            let expected = DVec3::new(1.0, 0.5, 2.0) * DVec3::new(-0.2 * chord, -0.7 * chord, -3.0 * chord).exp();
            let got = img.at(x, y).as_dvec3();
            assert!(
                (got - expected).abs().max_element() < 2e-6 + 1e-5 * expected.max_element(),
                "({x}, {y}): {got} vs {expected}"
            );
        }
    }
}

// ---------------------------------------------------------- quadrature order

const HOMOGENEOUS: &str = "[medium]\nsigma_a = 0.5\nsigma_s = 1.0\n[light]\ndir_to_light = [1.0, 1.0, 1.0]\nirradiance = 3.0\n[render]\njitter = false\npixel_jitter = false\n";

/// The single-scattered radiance along (o, d) through the homogeneous unit sphere,
/// integrated in f64 by composite Simpson with 20000 intervals (error ~1e-14).
fn analytic_single_scatter(o: DVec3, d: DVec3) -> f64 {
    let (sigma_s, sigma_t, e) = (1.0, 1.5, 3.0);
    let l = DVec3::ONE.normalize();
    let phase = 1.0 / (4.0 * std::f64::consts::PI);
    let b = o.dot(d);
    let disc = b * b - (o.length_squared() - 1.0);
    let (t0, t1) = (-b - disc.sqrt(), -b + disc.sqrt());
    let f = |t: f64| {
        let x = o + d * t;
        let bl = x.dot(l);
        let exit = -bl + (bl * bl - (x.length_squared() - 1.0)).max(0.0).sqrt();
        sigma_s * phase * e * (-sigma_t * (t - t0)).exp() * (-sigma_t * exit).exp()
    };
    let n = 20_000;
    let h = (t1 - t0) / n as f64;
    let mut s = f(t0) + f(t1);
    for i in 1..n {
        s += f(t0 + i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
    }
    s * h / 3.0
}

use volscope::stats::fitted_order;

fn errors_for(quadrature: &str, steps: &[u32]) -> Vec<(u32, f64)> {
    let cam = volscope::camera::Camera::look_at(Vec3::new(0.0, 0.0, 4.0), Vec3::ZERO, Vec3::Y, 40.0).unwrap();
    // A few rays through the sphere, off-centre so the light path length varies.
    let rays: Vec<_> = [(0.5f32, 0.5f32), (0.3, 0.6), (0.62, 0.4), (0.45, 0.3)]
        .iter()
        .map(|(u, v)| cam.ray(u * 64.0, v * 64.0, 64, 64))
        .collect();
    steps
        .iter()
        .map(|&n| {
            let s = scene(HOMOGENEOUS, &[&format!("render.quadrature={quadrature}"), &format!("render.steps={n}")]);
            let err: f64 = rays
                .iter()
                .map(|r| {
                    let got = trace(
                        &s,
                        &KernelFeatures::for_scene(&s, KernelPath::Specialized),
                        r,
                        &PixelSampler::new(0, 0, 0),
                    )
                    .x as f64;
                    let want = analytic_single_scatter(r.origin.as_dvec3(), r.dir.as_dvec3());
                    (got - want).abs() / want
                })
                .sum::<f64>()
                / rays.len() as f64;
            (n, err)
        })
        .collect()
}

#[test]
fn riemann_sum_converges_at_first_order() {
    let e = errors_for("riemann", &[4, 8, 16, 32, 64, 128, 256]);
    let order = fitted_order(&e);
    assert!((0.9..=1.1).contains(&order), "Riemann order {order}: {e:?}");
}

#[test]
fn energy_conserving_quadrature_converges_at_second_order_to_the_analytic_integral() {
    // Past the first few (optically thick, dx * sigma_t ~ 0.75) step counts.
    let e = errors_for("energy_conserving", &[16, 32, 64, 128, 256]);
    let order = fitted_order(&e);
    assert!((1.8..=2.2).contains(&order), "energy-conserving order {order}: {e:?}");
    // And it converges to the analytic value itself (not merely to something).
    let fine = errors_for("energy_conserving", &[1024]);
    assert!(fine[0].1 < 2e-5, "relative error at 1024 steps: {}", fine[0].1);
}

// ------------------------------------------------------ marching and sampling

const NOISE: &str = "background = [0.5, 0.6, 0.7]\n[medium]\nsigma_a = 0.5\nsigma_s = [0.5, 0.8, 1.0]\ng = 0.4\nemission = [0.2, 0.1, 0.0]\ndensity = { kind = \"noise\" }\n[light]\ndir_to_light = [-0.3, 0.7, 0.6]\nirradiance = 20.0\n[render]\nsteps = 48\nlight_steps = 8\n";

#[test]
fn forward_and_backward_marching_give_the_same_image_for_the_same_samples() {
    for quadrature in ["riemann", "energy_conserving"] {
        let q = format!("render.quadrature={quadrature}");
        let f = render(scene(NOISE, &[&q, "render.march=forward"]), 20, 20, 2);
        let b = render(scene(NOISE, &[&q, "render.march=backward"]), 20, 20, 2);
        for (i, (x, y)) in f.pixels.iter().zip(&b.pixels).enumerate() {
            // Same terms summed in the other order: f32 rounding of 48 products.
            let tol = 1e-6 + 2e-5 * x.max_element();
            if (*x - *y).abs().max_element() > tol {
                let dir = write_failure_images(&format!("march_{quadrature}"), &b, &f);
                panic!("{quadrature} pixel {i}: forward {x} backward {y}; images in {}", dir.display());
            }
        }
    }
}

/// Mean and standard error over `frames` frames of one pixel's samples.
fn pixel_stats(s: &volscope::RenderScene, x: u32, y: u32, frames: u32) -> RunningStats {
    let mut st = RunningStats::default();
    for f in 0..frames {
        let features = KernelFeatures::for_scene(s, KernelPath::Specialized);
        let size = volscope::backend::ImageSize::new(16, 16);
        st.push(volscope::backend::cpu::render_pixel(s, &features, x, y, size, f).y as f64);
    }
    st
}

#[test]
fn jittered_marching_converges_to_the_integral_where_midpoints_alias() {
    // An optically thin, high-frequency medium marched with only 3 subsegments:
    // midpoints land on arbitrary bumps of the noise (a fixed, aliased error);
    // jittered samples average to the integral.
    let thin = "[medium]\nsigma_a = 0.0\nsigma_s = 0.01\ndensity = { kind = \"noise\", frequency = 9.0, octaves = 3 }\n[light]\nirradiance = 10.0\n[render]\npixel_jitter = false\nsteps = 3\nlight_steps = 2\n";
    let reference = scene(thin, &["render.jitter=false", "render.steps=20000", "render.light_steps=64"]);
    let midpoint = scene(thin, &["render.jitter=false"]);
    let jittered = scene(thin, &["render.jitter=true"]);
    let (mut mid_err, mut jit_err, mut jit_bound, mut total) = (0.0, 0.0, 0.0, 0.0);
    for (x, y) in [(8, 8), (6, 9), (10, 7), (7, 6), (9, 10), (5, 8)] {
        let r = pixel_stats(&reference, x, y, 1).mean();
        let m = pixel_stats(&midpoint, x, y, 1).mean();
        let j = pixel_stats(&jittered, x, y, 4000);
        mid_err += (m - r).abs();
        jit_err += (j.mean() - r).abs();
        // 4 standard errors, plus 1% of the value for the non-linear (second order in
        // optical depth ~0.05) terms that jitter does not average out.
        jit_bound += 4.0 * j.std_error() + 0.01 * r;
        total += r;
    }
    assert!(jit_err < jit_bound, "jittered error {jit_err} above bound {jit_bound} (sum of values {total})");
    assert!(mid_err > 3.0 * jit_bound, "midpoint error {mid_err} should be far above the jittered bound {jit_bound}");
}

#[test]
fn russian_roulette_is_unbiased_and_the_cut_off_is_not() {
    // A dense sphere in front of a bright background; deterministic marching, so the
    // only randomness is the roulette's.
    let dense = "background = 1.0\n[medium]\nsigma_a = 1.0\nsigma_s = 2.0\n[light]\ndir_to_light = [0.0, 0.0, 1.0]\nirradiance = 5.0\n[render]\njitter = false\npixel_jitter = false\nsteps = 64\n";
    let exact = pixel_stats(&scene(dense, &[]), 8, 8, 1).mean();
    let roulette = pixel_stats(
        &scene(dense, &["render.termination=roulette", "render.roulette_threshold=0.2", "render.roulette_d=3"]),
        8,
        8,
        40_000,
    );
    let cutoff =
        pixel_stats(&scene(dense, &["render.termination=cutoff", "render.roulette_threshold=0.2"]), 8, 8, 1).mean();
    let z = (roulette.mean() - exact) / roulette.std_error();
    assert!(z.abs() < 4.0, "roulette mean {} vs exact {exact}: {z} standard errors", roulette.mean());
    assert!(roulette.std_error() > 0.0);
    let bias = (cutoff - exact) / exact;
    assert!(bias < -0.05, "cut-off should lose radiance: relative bias {bias}");
    assert!(bias.abs() > 50.0 * roulette.std_error() / exact);
}

#[test]
fn specialised_kernels_match_the_general_path() {
    for (toml, name) in [(HOMOGENEOUS, "homogeneous"), (NOISE, "noise")] {
        let s = std::sync::Arc::new(scene(toml, &["render.jitter=true"]));
        let mut fast = volscope::backend::CpuRenderer::new(s.clone(), 12, 12);
        fast.render_batch(1, &|| false).unwrap();
        let mut general = volscope::backend::CpuRenderer::new(s, 12, 12);
        general.set_kernel_path(KernelPath::General).unwrap();
        if name == "homogeneous" {
            // Marched light instead of the closed form, HG instead of 1 / 4pi.
            assert_ne!(general.features(), fast.features(), "the general path does more work");
        }
        general.render_batch(1, &|| false).unwrap();
        let (a, b) = (fast.mean().unwrap(), general.mean().unwrap());
        for (x, y) in a.pixels.iter().zip(&b.pixels) {
            assert!((*x - *y).abs().max_element() <= 1e-5 * (1.0 + x.max_element()), "{name}: {x} vs {y}");
        }
    }
}
