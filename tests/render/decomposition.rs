//! volpath with `render.free_flight = "decomposition"` against delta tracking
//! (the default) and the white furnace: decomposition tracking changes which
//! collisions cost a density lookup, not the image's expectation.
//!
//! "Within noise" is tests/render/volpath.rs's `assert_within_noise`: image means
//! within 4 standard errors of their difference and a per-pixel RMS difference
//! within 1.5x what the two renders' own noise explains; the renders use
//! different seeds, so shared random numbers cannot hide a bias.

use crate::common;
use crate::common::{accumulate, preset_with_small_bakes, scene};
use crate::volpath::{assert_within_noise, build};
use std::sync::Arc;
use volscope::RenderScene;
use volscope::backend::Backend;
use volscope::integrator::tracking::{Collision, RayRole, TrackObserver};

/// A 16^3 grid over [-1, 1]^3 with a floor of 0.6 (a minorant for the control
/// in every cell) and bumps up to 2.6 (a residual to look up).
fn write_floor_grid(path: &std::path::Path) {
    let n = 16u32;
    let data = (0..n * n * n)
        .map(|i| {
            let (x, y, z) = (i % n, (i / n) % n, i / (n * n));
            0.6 + 2.0 * (((x * 7 + y * 3 + z * 5) % 11) as f32 / 10.0).powi(2)
        })
        .collect();
    let grid =
        volscope::density::Grid::new(glam::UVec3::splat(n), data, glam::Vec3::splat(-1.0), glam::Vec3::ONE).unwrap();
    volscope::density::vol_file::write_vol(path, &grid, true).unwrap();
}

/// A box scene of `rest` (top-level keys and tables) and the floor grid with
/// `medium`'s coefficients; the grid is written under `label` (one per test:
/// tests run at once).
fn floor_grid_scene(label: &str, medium: &str, rest: &str) -> String {
    let dir = common::temp_dir(&format!("decomposition-{label}"));
    let path = dir.join("floor.vol");
    write_floor_grid(&path);
    format!(
        "{rest}\n[volume]\nshape = \"box\"\nmin = [-1.0, -1.0, -1.0]\nmax = [1.0, 1.0, 1.0]\n\
         [medium]\n{medium}\ndensity = {{ kind = \"grid\", path = \"{}\" }}\n",
        path.display()
    )
}

#[test]
fn decomposition_tracking_keeps_the_white_furnace_at_one() {
    let furnace = "background = 1.0\nbackground_lights = true\n[light]\nirradiance = 0.0\n\
                   [render]\nintegrator = \"volpath\"\nmax_bounces = 100000";
    // Grey (every weight 1: each pixel within its noise), and chromatic (whose
    // control collisions are also null ones): its null weights have heavy tails
    // (delta tracking's too), which make a pixel's standard error unreliable
    // over 64 frames, so only the image mean is held to 4 standard errors.
    for sigma_s in ["3.0", "[2.0, 3.0, 4.0]"] {
        for g in ["-0.9", "0.0", "0.9"] {
            let text = floor_grid_scene("furnace", &format!("sigma_a = 0.0\nsigma_s = {sigma_s}\ng = {g}"), furnace);
            for free_flight in ["delta", "decomposition"] {
                let set = [format!("render.free_flight=\"{free_flight}\"")];
                let s = scene(&text, &[&set[0]]);
                let acc = accumulate(Backend::Cpu, Arc::new(s), 16, 16, 128);
                let (mean, se) = (acc.mean(), acc.std_error());
                let n = 3.0 * mean.pixels.len() as f64;
                let image_mean = mean.pixels.iter().map(|p| p.element_sum() as f64).sum::<f64>() / n;
                // The pixels' errors are independent: the mean's is their root sum of squares over n.
                let image_se = se.pixels.iter().map(|e| e.length_squared() as f64).sum::<f64>().sqrt() / n;
                let label = format!("{free_flight}, sigma_s {sigma_s}, g {g}");
                eprintln!("{label}: image mean {image_mean:.5} (se {image_se:.5})");
                assert!((image_mean - 1.0).abs() < 4.0 * image_se + 1e-3, "{label}: image mean {image_mean}");
                if sigma_s.starts_with('[') {
                    continue;
                }
                for (p, e) in mean.pixels.iter().zip(&se.pixels) {
                    let tol = 4.0 * e.max_element() + 1e-3;
                    assert!((*p - 1.0).abs().max_element() <= tol, "{label}: pixel {p} (se {e})");
                }
            }
        }
    }
}

#[test]
fn decomposition_tracking_agrees_with_delta_tracking() {
    // A chromatic, emitting, absorbing grid with a floor: every part of the
    // estimator (control nulls, emission at control collisions), lit by the sun.
    let text = floor_grid_scene(
        "agree",
        "sigma_a = [0.3, 0.6, 0.1]\nsigma_s = [1.2, 0.7, 2.0]\ng = 0.4\nemission = [1.5, 0.8, 0.3]",
        "background = [0.2, 0.3, 0.5]\n[render]\nintegrator = \"volpath\"\nmax_bounces = 16",
    );
    let delta = accumulate(Backend::Cpu, Arc::new(scene(&text, &[])), 24, 24, 512);
    for scale in ["1.0", "3.0"] {
        let set = [r#"render.free_flight="decomposition""#, "render.seed=5", &format!("render.majorant_scale={scale}")];
        let decomposition = accumulate(Backend::Cpu, Arc::new(scene(&text, &set)), 24, 24, 512);
        assert_within_noise(&format!("decomposition-vs-delta-floor-grid-x{scale}"), &decomposition, &delta);
    }
    // The presets decomposition is meant for: a baked cloud and multiple scattering.
    for name in ["ms_cloud", "dense_cloud"] {
        let s = preset_with_small_bakes(name);
        let vp = ["render.integrator=\"volpath\"", "render.max_bounces=8"];
        let delta = accumulate(Backend::Cpu, Arc::new(build(&s, &vp)), 20, 20, 256);
        let set = [&vp[..], &[r#"render.free_flight="decomposition""#, "render.seed=5"]].concat();
        let decomposition = accumulate(Backend::Cpu, Arc::new(build(&s, &set)), 20, 20, 256);
        assert_within_noise(&format!("decomposition-vs-delta-{name}"), &decomposition, &delta);
    }
}

/// The path segments' density lookups (tentative collisions that are not the
/// control's) and control collisions; shadow rays are not counted.
#[derive(Default)]
struct Lookups {
    lookups: u64,
    control: u64,
}

impl volscope::integrator::MarchObserver for Lookups {}

impl TrackObserver for Lookups {
    fn collision(&mut self, role: RayRole, _t: f32, _what: Collision) {
        self.lookups += u64::from(matches!(role, RayRole::Path { .. }));
    }
    fn control(&mut self, role: RayRole, _t: f32, _what: Collision) {
        self.control += u64::from(matches!(role, RayRole::Path { .. }));
    }
}

fn count(s: &RenderScene, w: u32, h: u32) -> Lookups {
    let mut count = Lookups::default();
    crate::volpath::trace_frame(s, w, h, &mut count);
    count
}

#[test]
fn decomposition_tracking_saves_lookups_where_the_minorant_is_high() {
    let text = floor_grid_scene(
        "lookups",
        "sigma_a = 0.1\nsigma_s = 3.0",
        "background = 0.5\n[render]\nintegrator = \"volpath\"\nmax_bounces = 16",
    );
    let delta = count(&scene(&text, &[]), 24, 24);
    let decomposition = count(&scene(&text, &[r#"render.free_flight="decomposition""#]), 24, 24);
    eprintln!(
        "path lookups: delta {}, decomposition {} (and {} control collisions)",
        delta.lookups, decomposition.lookups, decomposition.control
    );
    assert_eq!(delta.control, 0, "delta tracking has no control collisions");
    // The path lookups fall by the control's share (the floor of 0.6 of a
    // density up to 2.6).
    assert!(decomposition.control > 0, "no control collisions");
    assert!(
        (decomposition.lookups as f64) < 0.9 * delta.lookups as f64,
        "lookups: decomposition {} vs delta {}",
        decomposition.lookups,
        delta.lookups
    );
}

#[test]
fn a_bad_free_flight_is_refused_with_the_key_named() {
    let o = vec![r#"render.free_flight="ratio""#.to_string()];
    let Err(err) = volscope::load_preset("ms_cloud", &o) else { panic!("free_flight = \"ratio\" accepted") };
    let msg = format!("{err:#}");
    assert!(msg.contains("free_flight"), "the error should name render.free_flight: {msg}");
    let o = vec![r#"render.free_flight="decomposition""#.to_string()];
    assert!(volscope::load_preset("ms_cloud", &o).is_ok());
}
