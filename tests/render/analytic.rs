//! Closed-form answers the marcher must reproduce, and the bias jitter leaves:
//!
//! - emission of a purely absorbing homogeneous medium: a ray through a chord of
//!   length l sees Le (1 - exp(-sigma_a d l)), which the energy-conserving
//!   quadrature gives exactly at any step count;
//! - heterogeneous transmittance: a grid whose values are linear along x is
//!   reproduced exactly by trilinear interpolation between the outermost voxel
//!   centres (and is constant beyond them, by the clamp-to-edge rule), so
//!   exp(-sigma_t * integral of d) has a closed form, and midpoint samples on
//!   subsegments whose ends fall on those centres integrate it exactly;
//! - Jensen's inequality: a jittered sample of a linear density gives an unbiased
//!   optical depth, but exp of it is biased upward; the bias is computed in closed
//!   form and measured;
//! - backward marching ignores termination, and says so.

use crate::common;
use glam::{UVec3, Vec3};
use volscope::camera::Ray;
use volscope::density::{Grid, optical_depth, vol_file};
use volscope::integrator::{KernelFeatures, KernelPath, trace};
use volscope::rng::PixelSampler;
use volscope::{AssetSource, RenderScene};

/// The linear grid: d = A + B x over the box [0, 1] x [-0.5, 0.5]^2, NX voxels
/// along x (two along y and z, all equal).
const A: f64 = 0.4;
const B: f64 = 2.0;
const NX: u32 = 16;

fn linear_grid() -> Grid {
    let res = UVec3::new(NX, 2, 2);
    let data = (0..res.x * res.y * res.z)
        .map(|i| {
            let x = ((i % NX) as f64 + 0.5) / NX as f64;
            (A + B * x) as f32
        })
        .collect();
    Grid::new(res, data, Vec3::new(0.0, -0.5, -0.5), Vec3::new(1.0, 0.5, 0.5)).unwrap()
}

/// The exact integral of the interpolated density along x from 0 to `x`
/// (constant at the edge values within half a voxel of the faces).
fn exact_depth(x: f64) -> f64 {
    let (c0, c1) = (0.5 / NX as f64, 1.0 - 0.5 / NX as f64);
    let d = |x: f64| A + B * x;
    let xa = x.min(c0);
    let mut depth = d(c0) * xa;
    if x > c0 {
        let xb = x.min(c1);
        depth += A * (xb - c0) + 0.5 * B * (xb * xb - c0 * c0);
    }
    if x > c1 {
        depth += d(c1) * (x - c1);
    }
    depth
}

/// A box-volume scene with the linear grid (written as a .vol in a temp folder).
fn grid_scene(overrides: &[&str]) -> RenderScene {
    let dir = common::temp_dir("analytic-grid");
    vol_file::write_vol(&dir.join("linear.vol"), &linear_grid(), true).unwrap();
    let text = "background = [1.0, 1.0, 1.0]\n[volume]\nshape = \"box\"\nmin = [0.0, -0.5, -0.5]\nmax = [1.0, 0.5, 0.5]\n\
                [medium]\nsigma_a = 1.5\nsigma_s = 0.0\ndensity = { kind = \"grid\", path = \"linear.vol\" }\n\
                [render]\njitter = false\npixel_jitter = false\n";
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let s = volscope::scene::load::parse_scene_with_overrides(text, "linear grid", &o).unwrap();
    RenderScene::build(&s, &AssetSource::Dir(dir)).unwrap()
}

/// Radiance along +x through the box at (y, z) from outside.
fn along_x(s: &RenderScene, y: f32, z: f32, frame: u32) -> Vec3 {
    let ray = Ray { origin: Vec3::new(-1.0, y, z), dir: Vec3::X };
    let f = KernelFeatures::for_scene(s, KernelPath::Specialized);
    trace(s, &f, &ray, &PixelSampler::new(7, frame, s.settings.seed))
}

#[test]
fn a_linear_grid_has_its_closed_form_transmittance() {
    // 2 NX subsegments: every subsegment end that matters falls on a voxel centre.
    let s = grid_scene(&[&format!("render.steps={}", 2 * NX)]);
    let expected = (-1.5 * exact_depth(1.0)).exp();
    for (y, z) in [(0.0, 0.0), (0.3, -0.2), (-0.45, 0.45)] {
        let t = along_x(&s, y, z, 0).x as f64;
        let rel = (t - expected).abs() / expected;
        assert!(rel < 1e-5, "T at ({y}, {z}): {t} against exp(-sigma tau) = {expected} ({rel:.1e} relative)");
    }
    // The one optical-depth routine (marched light, bakes, the probe) integrates it
    // exactly too, from outside the box, part-way in, and across it.
    let ray = Ray { origin: Vec3::new(0.0, 0.1, 0.0), dir: Vec3::X };
    for (x1, steps) in [(0.5f32, NX), (1.0, 2 * NX)] {
        let got = optical_depth(&linear_grid(), &ray, 0.0, x1, steps, None) as f64;
        let want = exact_depth(x1 as f64);
        assert!((got - want).abs() < 1e-5 * want, "depth to {x1}: {got} vs {want}");
    }
    // One subsegment over [0, 0.5] straddles the clamp zone at x < 0.5 / NX, where
    // the midpoint rule is no longer exact: the comparison can fail. (Across the
    // whole box the two clamp zones' errors cancel, by symmetry.)
    let straddling = optical_depth(&linear_grid(), &ray, 0.0, 0.5, 1, None) as f64;
    let want = exact_depth(0.5);
    assert!((straddling - want).abs() / want > 1e-3, "{straddling} vs {want}");
}

#[test]
fn an_absorbing_medium_emits_le_times_its_opacity() {
    // Purely absorbing homogeneous sphere (sigma_s = 0), Le = (2, 1, 0.5), black
    // background. Per ray: Le (1 - exp(-sigma_a d l)) with l the chord.
    let (sigma_a, density) = (0.8f64, 1.25f64);
    let le = Vec3::new(2.0, 1.0, 0.5);
    let text = "[medium]\nsigma_a = 0.8\nsigma_s = 0.0\ndensity = 1.25\nemission = [2.0, 1.0, 0.5]\n\
                [render]\njitter = false\npixel_jitter = false\nquadrature = \"energy_conserving\"\n";
    for steps in [1u32, 7, 64] {
        let s = common::scene(text, &[&format!("render.steps={steps}")]);
        let (w, h) = (24u32, 18u32);
        let img = common::render(s.clone(), w, h, 1);
        let mut lit = 0;
        for y in 0..h {
            for x in 0..w {
                let ray = s.camera.ray(x as f32 + 0.5, y as f32 + 0.5, w, h);
                let (o, d) = (ray.origin.as_dvec3(), ray.dir.as_dvec3());
                // Chord of the unit sphere, in f64.
                let b = o.dot(d);
                let disc = b * b - (o.length_squared() - 1.0);
                let chord = if disc > 0.0 { 2.0 * disc.sqrt() } else { 0.0 };
                let opacity = 1.0 - (-sigma_a * density * chord).exp();
                let expected = le.as_dvec3() * opacity;
                let got = img.at(x, y).as_dvec3();
                let err = (got - expected).abs().max_element();
                assert!(
                    err <= 2e-6 + 1e-5 * expected.max_element(),
                    "{steps} steps, pixel ({x}, {y}): {got} vs {expected}"
                );
                lit += (opacity > 0.1) as u32;
            }
        }
        assert!(lit > 50, "the sphere covers the image centre");
    }
    // The Riemann sum is first order: with one step it is far off, with many close.
    let riemann = |steps: u32| {
        let s = common::scene(text, &["render.quadrature=riemann", &format!("render.steps={steps}")]);
        common::render(s, 1, 1, 1).pixels[0].x as f64
    };
    let exact = 2.0 * (1.0 - (-sigma_a * density * 2.0).exp());
    assert!((riemann(1) - exact).abs() > 0.3 * exact);
    assert!((riemann(4096) - exact).abs() < 1e-3 * exact);
}

/// The interpolated density at x: linear between the outermost voxel centres,
/// the edge values beyond them.
fn interpolated(x: f64) -> f64 {
    let (c0, c1) = (0.5 / NX as f64, 1.0 - 0.5 / NX as f64);
    A + B * x.clamp(c0, c1)
}

/// E[exp(-sigma d(x_u) l)] for x_u uniform in [a, a + l]: the mean of the
/// subsegment's attenuation over its jittered sample, by a 20000-point midpoint
/// rule in f64 (error ~1e-10 relative for these smooth integrands).
fn expected_jittered(a: f64, l: f64, sigma: f64) -> f64 {
    let n = 20_000;
    (0..n).map(|k| (-sigma * l * interpolated(a + (k as f64 + 0.5) / n as f64 * l)).exp()).sum::<f64>() / n as f64
}

#[test]
fn jittered_transmittance_is_biased_upward_and_the_bias_falls_with_steps() {
    // Jitter makes the optical depth of each subsegment an unbiased estimate, but
    // T = exp(-depth) is convex in it, so E[T] > exp(-E[depth]) (Jensen): jitter
    // trades banding for noise *and* a small upward bias, which more frames do not
    // remove and more steps shrink.
    let sigma = 1.5;
    let frames = 40_000u32;
    let exact = (-sigma * exact_depth(1.0)).exp();
    let mut biases = Vec::new();
    for steps in [1u32, 2, 4] {
        let s = grid_scene(&["render.jitter=true", &format!("render.steps={steps}")]);
        let mut stats = volscope::stats::RunningStats::default();
        for f in 0..frames {
            stats.push(along_x(&s, 0.0, 0.0, f).x as f64);
        }
        // Each subsegment's sample is independent: E[T] is the product of the means.
        let l = 1.0 / steps as f64;
        let expected: f64 = (0..steps).map(|i| expected_jittered(i as f64 * l, l, sigma)).product();
        let z = (stats.mean() - expected) / stats.std_error();
        assert!(z.abs() < 4.0, "{steps} steps: mean {} vs E[T] {expected} ({z:.1} standard errors)", stats.mean());
        let measured = (stats.mean() - exact) / exact;
        assert!((stats.mean() - exact) / stats.std_error() > 4.0, "{steps} steps: bias {measured:.2e} not above noise");
        let bias = expected / exact - 1.0;
        eprintln!(
            "jitter bias, {steps} step(s): E[T] = {expected:.6} against exp(-tau) = {exact:.6}: {bias:+.3e} relative (measured {measured:+.3e} over {frames} frames)"
        );
        biases.push(bias);
    }
    // The bias is the variance of the depth estimate over two, to first order, and
    // that falls as the cube of the subsegment length: halving it divides the bias
    // by about eight (measured: 8.9 and 8.3).
    for w in biases.windows(2) {
        assert!(w[1] > 0.0 && w[1] < 0.4 * w[0], "the bias falls with steps: {biases:?}");
    }
}

#[test]
fn backward_marching_ignores_termination_and_says_so() {
    let text = "[medium]\ndensity = { kind = \"noise\" }\n[render]\nsteps = 24\nmarch = \"backward\"\n";
    let with = |o: &[&str]| common::scene(text, o);
    let none = common::render(with(&["render.termination=none"]), 12, 12, 2);
    for t in ["cutoff", "roulette"] {
        let scene = with(&[&format!("render.termination={t}"), "render.roulette_threshold=0.5"]);
        // The warning names both keys.
        let w = scene.scene.warnings();
        assert!(w.iter().any(|m| m.contains("render.termination") && m.contains("backward")), "{t}: {w:?}");
        // And the image is the one without termination, bit for bit.
        assert_eq!(common::render(scene, 12, 12, 2), none, "{t}");
    }
    // Forward marching with termination has no such warning.
    let fwd = with(&["render.march=forward", "render.termination=cutoff"]);
    assert!(fwd.scene.warnings().is_empty(), "{:?}", fwd.scene.warnings());
    // The CLI prints it.
    let d = common::temp_dir("analytic-warning");
    let out = d.join("w.exr");
    let o = common::volscope(&[
        "render",
        "--preset",
        "homogeneous_sphere",
        "--set",
        "render.march=backward",
        "--set",
        "render.termination=roulette",
        "--width",
        "4",
        "--height",
        "4",
        "--spp",
        "1",
        "-q",
        "--out",
        out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("warning") && err.contains("backward"), "{err}");
}
