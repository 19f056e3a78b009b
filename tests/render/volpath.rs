//! volpath against what it must equal: the converged ray marcher at one bounce,
//! the white furnace, the analytic absorbing medium, itself with a looser
//! majorant or a constant grid; and more bounces never darken.
//!
//! "Within noise" is [`volscope::metrics::compare_noisy`]: image means within 4
//! standard errors of their difference (a false alarm once in 16,000 runs for
//! Gaussian errors) and a per-pixel RMS difference within 1.5x what the two
//! renders' own noise explains (an unbiased pair gives about 1; a bias of the
//! size of the noise gives sqrt(2) and more).

use crate::common;
use crate::common::{accumulate, preset_with_small_bakes, scene};
use std::sync::Arc;
use volscope::backend::Backend;
use volscope::backend::ImageSize;
use volscope::integrator::tracking::{Collision, RayRole, TrackObserver};
use volscope::integrator::{KernelFeatures, KernelPath};
use volscope::metrics::compare_noisy;
use volscope::scene::load::parse_scene_with_overrides;
use volscope::{AssetSource, RenderScene};

pub(crate) fn build(s: &volscope::scene::Scene, overrides: &[&str]) -> RenderScene {
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let text = s.to_toml().unwrap();
    let s = parse_scene_with_overrides(&text, "test", &o).unwrap();
    RenderScene::build(&s, &AssetSource::Embedded).unwrap()
}

pub(crate) fn assert_within_noise(
    name: &str,
    a: &volscope::accumulator::Accumulator,
    b: &volscope::accumulator::Accumulator,
) {
    let d = compare_noisy(a, b);
    if d.z.abs() >= 4.0 || d.rmse_ratio() >= 1.5 {
        let dir = common::write_failure_images(name, &a.mean(), &b.mean());
        panic!("{name}: {d:?} (rmse ratio {:.3}); images in {}", d.rmse_ratio(), dir.display());
    }
    eprintln!("{name}: z {:.2}, rmse ratio {:.3}, means {:.5} {:.5}", d.z, d.rmse_ratio(), d.mean_a, d.mean_b);
}

#[test]
fn one_bounce_equals_the_converged_ray_marcher_on_every_preset() {
    for (name, _) in volscope::presets::PRESETS {
        let s = preset_with_small_bakes(name);
        // The marcher converged: fine steps, light marched (a baked light is an
        // interpolation, another bias), no cut-off; named, since the volpath
        // presets (ms_cloud, white_furnace) choose volpath themselves.
        let marcher = build(
            &s,
            &[
                "render.integrator=\"ray_march\"",
                "render.steps=256",
                "render.light_steps=96",
                "render.bake_light=0",
                "render.termination=\"none\"",
            ],
        );
        let volpath = build(&s, &["render.integrator=\"volpath\"", "render.max_bounces=1"]);
        let (w, h) = (24, 24);
        let reference = accumulate(Backend::Cpu, Arc::new(marcher), w, h, 64);
        let estimate = accumulate(Backend::Cpu, Arc::new(volpath), w, h, 1024);
        assert_within_noise(&format!("volpath-vs-marcher-{name}"), &estimate, &reference);
    }
}

pub(crate) const FURNACE_SPHERE: &str = r#"
background = 1.0
background_lights = true
[medium]
sigma_a = 0.0
sigma_s = 4.0
density = { kind = "noise", scale = 2.0, offset = 0.3 }
[light]
irradiance = 0.0
[render]
integrator = "volpath"
max_bounces = 100000
"#;

#[test]
fn white_furnace_every_pixel_is_one() {
    let grid_dir = common::temp_dir("furnace");
    let grid = grid_dir.join("ramp.vol");
    write_ramp_grid(&grid);
    let box_text = format!(
        "background = 1.0\nbackground_lights = true\n[volume]\nshape = \"box\"\nmin = [-1.0, -1.0, -1.0]\nmax = [1.0, 1.0, 1.0]\n\
         [medium]\nsigma_a = 0.0\nsigma_s = 3.0\ndensity = {{ kind = \"grid\", path = \"{}\" }}\n[light]\nirradiance = 0.0\n\
         [render]\nintegrator = \"volpath\"\nmax_bounces = 100000\n",
        grid.display()
    );
    for (label, text) in [("sphere", FURNACE_SPHERE.to_string()), ("grid", box_text)] {
        for g in ["-0.9", "0.0", "0.9"] {
            let s = scene(&text, &[&format!("medium.g={g}")]);
            let acc = accumulate(Backend::Cpu, Arc::new(s), 16, 16, 64);
            let mean = acc.mean();
            let image_mean =
                mean.pixels.iter().map(|p| p.element_sum() as f64).sum::<f64>() / (3 * mean.pixels.len()) as f64;
            assert!((image_mean - 1.0).abs() < 1e-3, "{label} g {g}: image mean {image_mean}");
            let se = acc.std_error();
            for (p, e) in mean.pixels.iter().zip(&se.pixels) {
                let tol = 4.0 * e.max_element() + 1e-3;
                assert!((*p - 1.0).abs().max_element() <= tol, "{label} g {g}: pixel {p} (se {e})");
            }
        }
    }
}

/// A 16^3 grid rising from 0 to 2 along x, with a hole of zeros.
fn write_ramp_grid(path: &std::path::Path) {
    let n = 16u32;
    let mut data = Vec::new();
    for z in 0..n {
        for y in 0..n {
            for x in 0..n {
                let hole = (4..8).contains(&x) && (4..8).contains(&y);
                data.push(if hole { 0.0 } else { 2.0 * x as f32 / (n - 1) as f32 + 0.1 * (z % 3) as f32 });
            }
        }
    }
    let grid =
        volscope::density::Grid::new(glam::UVec3::splat(n), data, glam::Vec3::splat(-1.0), glam::Vec3::ONE).unwrap();
    volscope::density::vol_file::write_vol(path, &grid, true).unwrap();
}

/// Per-pixel closed form of an emitting, absorbing (and scattering) homogeneous
/// sphere seen through pixel centres: L = bg e^(-s_t l) + s_a Le (1 - e^(-s_t l)) / s_t.
#[test]
fn zero_bounces_and_pure_absorption_match_the_closed_form() {
    let text = r#"
background = [0.2, 0.5, 0.9]
[medium]
sigma_a = [0.3, 1.0, 2.5]
sigma_s = [1.0, 0.4, 0.2]
emission = [2.0, 1.0, 0.5]
[render]
integrator = "volpath"
pixel_jitter = false
"#;
    for (label, overrides) in [
        ("scattering, 0 bounces", vec!["render.max_bounces=0"]),
        ("absorbing, 8 bounces", vec!["render.max_bounces=8", "medium.sigma_s=0.0"]),
    ] {
        let s = scene(text, &overrides);
        let (w, h) = (16, 16);
        let acc = accumulate(Backend::Cpu, Arc::new(s.clone()), w, h, 2048);
        let (mean, se) = (acc.mean(), acc.std_error());
        let m = &s.medium;
        let le = m.emission.as_ref().unwrap().factor();
        let (mut z_sum, mut count) = (0.0f64, 0);
        for y in 0..h {
            for x in 0..w {
                let ray = s.camera.ray(x as f32 + 0.5, y as f32 + 0.5, w, h);
                let l = s.shape.intersect(&ray).map_or(0.0, |(a, b)| b - a);
                let t = (-m.sigma_t * l).exp();
                let exact = s.background * t + m.sigma_a * le * (glam::Vec3::ONE - t) / m.sigma_t;
                let got = mean.at(x, y);
                let e = se.at(x, y);
                for c in 0..3 {
                    let z = (got[c] - exact[c]) as f64 / (e[c] as f64).max(1e-6);
                    assert!(
                        z.abs() < 5.0,
                        "{label}: pixel ({x}, {y}) channel {c}: {} vs {} (se {})",
                        got[c],
                        exact[c],
                        e[c]
                    );
                    z_sum += z;
                    count += 1;
                }
            }
        }
        // Over all pixels the errors average out: no systematic offset.
        let z_mean = z_sum / count as f64 * (count as f64).sqrt();
        assert!(z_mean.abs() < 4.0, "{label}: mean z {z_mean}");
    }
}

#[test]
fn more_bounces_never_darken() {
    let s = preset_with_small_bakes("dense_cloud");
    let mut previous: Option<volscope::accumulator::Accumulator> = None;
    for b in [0, 1, 2, 4, 8] {
        let r = build(&s, &["render.integrator=\"volpath\"", &format!("render.max_bounces={b}")]);
        let acc = accumulate(Backend::Cpu, Arc::new(r), 16, 16, 128);
        if let Some(p) = &previous {
            let d = compare_noisy(&acc, p);
            assert!(d.z > -4.0, "max_bounces {b} is darker than the one before: {d:?}");
            assert!(d.mean_a > d.mean_b, "max_bounces {b} adds nothing to a scattering medium: {d:?}");
        }
        previous = Some(acc);
    }
}

#[test]
fn a_constant_grid_equals_the_homogeneous_medium() {
    let dir = common::temp_dir("constant-grid");
    let path = dir.join("ones.vol");
    let grid =
        volscope::density::Grid::new(glam::UVec3::new(5, 4, 3), vec![1.5; 60], glam::Vec3::ZERO, glam::Vec3::ONE)
            .unwrap();
    volscope::density::vol_file::write_vol(&path, &grid, true).unwrap();
    let common = "[volume]\nshape = \"box\"\nmin = [-1.0, -0.8, -0.6]\nmax = [1.0, 0.8, 0.6]\n\
                  [medium]\nsigma_a = [0.2, 0.3, 0.1]\nsigma_s = [1.0, 0.8, 1.2]\ng = 0.5\n\
                  [render]\nintegrator = \"volpath\"\nmax_bounces = 8\n";
    let homogeneous = scene(common, &["medium.density=1.5"]);
    let gridded = scene(common, &[&format!("medium.density={{ kind = \"grid\", path = \"{}\" }}", path.display())]);
    // Different seeds: renders that shared their random numbers would agree more
    // closely than their noise says, and hide a bias.
    let homogeneous = build(&homogeneous.scene, &["render.seed=7"]);
    let a = accumulate(Backend::Cpu, Arc::new(homogeneous), 24, 24, 512);
    let b = accumulate(Backend::Cpu, Arc::new(gridded), 24, 24, 512);
    assert_within_noise("constant-grid", &b, &a);
}

/// Counts tentative collisions: one density lookup each.
#[derive(Default)]
struct Lookups(u64);

impl volscope::integrator::MarchObserver for Lookups {}

impl TrackObserver for Lookups {
    fn collision(&mut self, _role: RayRole, _t: f32, _what: Collision) {
        self.0 += 1;
    }
}

/// Frame 0 of every pixel of a `w` x `h` image of `s`, traced for `observer`.
pub(crate) fn trace_frame<O: volscope::integrator::Observer>(s: &RenderScene, w: u32, h: u32, observer: &mut O) {
    let f = KernelFeatures::for_scene(s, KernelPath::Specialized);
    for y in 0..h {
        for x in 0..w {
            let (ray, sampler) = volscope::backend::cpu::camera_sample(s, x, y, ImageSize::new(w, h), 0);
            volscope::integrator::trace(s, &f, &ray, &sampler, observer);
        }
    }
}

fn count_lookups(s: &RenderScene, w: u32, h: u32) -> u64 {
    let mut count = Lookups::default();
    trace_frame(s, w, h, &mut count);
    count.0
}

#[test]
fn an_inflated_majorant_changes_the_cost_not_the_image() {
    let s = preset_with_small_bakes("scratchapixel_noise");
    let tight = build(&s, &["render.integrator=\"volpath\"", "render.max_bounces=4"]);
    let reference = accumulate(Backend::Cpu, Arc::new(tight.clone()), 24, 24, 512);
    let base = count_lookups(&tight, 24, 24);
    for (scale, estimator) in [("2.0", "ratio"), ("10.0", "ratio"), ("10.0", "residual_ratio"), ("2.0", "delta")] {
        let loose = build(
            &s,
            &[
                "render.integrator=\"volpath\"",
                "render.max_bounces=4",
                "render.seed=3",
                &format!("render.majorant_scale={scale}"),
                &format!("render.transmittance=\"{estimator}\""),
            ],
        );
        let acc = accumulate(Backend::Cpu, Arc::new(loose.clone()), 24, 24, 512);
        assert_within_noise(&format!("majorant-x{scale}-{estimator}"), &acc, &reference);
        let lookups = count_lookups(&loose, 24, 24);
        let factor: f64 = scale.parse().unwrap();
        assert!(
            lookups as f64 > 0.6 * factor * base as f64,
            "a majorant {scale}x looser should cost about {scale}x the lookups: {lookups} vs {base}"
        );
    }
}

#[test]
fn the_environment_light_is_the_same_in_both_integrators() {
    // The background lights the medium: the marcher's one phase-sampled direction
    // per sample against volpath's single scattering.
    for name in ["homogeneous_sphere", "scratchapixel_noise", "backlit_anisotropic"] {
        let s = preset_with_small_bakes(name);
        let env = ["background_lights=true", "background=[0.6, 0.8, 1.0]"];
        let marcher =
            build(&s, &[&env[..], &["render.steps=256", "render.light_steps=96", "render.bake_light=0"]].concat());
        let volpath = build(
            &s,
            &[&env[..], &["render.integrator=\"volpath\"", "render.max_bounces=1", "render.seed=9"]].concat(),
        );
        let reference = accumulate(Backend::Cpu, Arc::new(marcher), 20, 20, 128);
        let estimate = accumulate(Backend::Cpu, Arc::new(volpath), 20, 20, 1024);
        assert_within_noise(&format!("environment-{name}"), &estimate, &reference);
        // And the environment adds light: brighter than the same scene unlit by it.
        let unlit = build(&s, &["background=[0.6, 0.8, 1.0]", "render.integrator=\"volpath\"", "render.max_bounces=1"]);
        let dark = accumulate(Backend::Cpu, Arc::new(unlit), 20, 20, 256);
        assert!(compare_noisy(&estimate, &dark).z > 8.0, "{name}: the environment should light the medium");
    }
}

#[test]
fn bad_volpath_settings_are_refused_with_the_key_named() {
    for (setting, key) in [
        ("render.max_bounces=-1", "render.max_bounces"),
        ("render.max_bounces=1000001", "render.max_bounces"),
        ("render.majorant_res=0", "render.majorant_res"),
        ("render.majorant_res=257", "render.majorant_res"),
        ("render.majorant_scale=0.5", "render.majorant_scale"),
        ("render.majorant_scale=nan", "render.majorant_scale"),
        ("render.integrator=\"pathtracer\"", "integrator"),
        ("render.transmittance=\"exact\"", "transmittance"),
    ] {
        let o = vec![setting.to_string()];
        let err = volscope::load_preset("homogeneous_sphere", &o).err().unwrap_or_else(|| panic!("{setting} accepted"));
        let msg = format!("{err:#}");
        assert!(msg.contains(key), "{setting}: the error should name {key}: {msg}");
    }
    // The largest value is accepted: roulette ends the paths.
    let o = vec!["render.max_bounces=1000000".to_string(), "render.integrator=\"volpath\"".to_string()];
    assert!(volscope::load_preset("homogeneous_sphere", &o).is_ok());
}
