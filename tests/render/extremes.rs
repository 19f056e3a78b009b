//! Stability at the extremes: every pixel stays finite, non-negative and (for a
//! non-emissive medium without roulette) below the physical bound
//! `background + phase(cos) * E`, whatever the coefficients, asymmetry, step
//! counts, thresholds, geometry or grid contents.

use crate::common;
use crate::common::*;
use glam::{UVec3, Vec3};
use volscope::camera::Ray;
use volscope::density::{Grid, vol_file};
use volscope::integrator::{KernelFeatures, KernelPath, trace};
use volscope::medium::phase::henyey_greenstein;
use volscope::output::RgbImage;
use volscope::rng::PixelSampler;

const BASE: &str = "background = [0.2, 0.3, 0.4]\n[light]\ndir_to_light = [0.3, 0.5, -1.0]\nirradiance = 4.0\n";

fn check(label: &str, s: volscope::RenderScene, w: u32, h: u32, frames: u32) -> RgbImage {
    let emits = s.medium.emission.is_some();
    let roulette = s.settings.termination == volscope::scene::Termination::Roulette;
    let (bg, e, g, l) = (s.background, s.light.irradiance, s.medium.phase.g(), s.light.dir_to_light);
    let cam = s.camera;
    let img = render(s, w, h, frames);
    for y in 0..h {
        for x in 0..w {
            let p = img.at(x, y);
            assert!(p.is_finite() && p.min_element() >= 0.0, "{label}: pixel ({x}, {y}) = {p}");
            if !emits && !roulette {
                // The largest phase value over the pixel's footprint bounds the scattering.
                let mut bound = Vec3::ZERO;
                for (u, v) in [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0), (0.5, 0.5)] {
                    let d = cam.ray(x as f32 + u, y as f32 + v, w, h).dir;
                    bound = bound.max(
                        bg + henyey_greenstein(g, d.dot(l)).max(henyey_greenstein(g, 1.0f32.min(d.dot(l) + 0.01))) * e,
                    );
                }
                assert!(p.cmple(bound * 1.001 + 1e-6).all(), "{label}: pixel ({x}, {y}) = {p} above the bound {bound}");
            }
        }
    }
    img
}

#[test]
fn coefficients_from_zero_to_a_million() {
    for a in ["0", "1e-8", "1e6"] {
        for s in ["0", "1e-8", "1e6"] {
            for q in ["riemann", "energy_conserving"] {
                let o =
                    [format!("medium.sigma_a={a}"), format!("medium.sigma_s={s}"), format!("render.quadrature={q}")];
                let o: Vec<&str> = o.iter().map(String::as_str).collect();
                check(&format!("sigma_a {a} sigma_s {s} {q}"), scene(BASE, &o), 8, 8, 2);
                let mut n = o.clone();
                n.push("medium.density={ kind = \"noise\" }");
                check(&format!("noise sigma_a {a} sigma_s {s} {q}"), scene(BASE, &n), 6, 6, 1);
            }
        }
    }
}

#[test]
fn zero_coefficients_leave_the_background_untouched() {
    let img = check("vacuum", scene(BASE, &["medium.sigma_a=0", "medium.sigma_s=0"]), 6, 6, 1);
    for p in &img.pixels {
        assert_eq!(*p, Vec3::new(0.2, 0.3, 0.4));
    }
}

#[test]
fn asymmetry_near_the_limits_and_refused_at_them() {
    for g in ["-0.9999", "0.9999", "-0.999999", "0.999999"] {
        let o = format!("medium.g={g}");
        // The light direction within the image so the forward peak is sampled.
        check(&format!("g {g}"), scene(BASE, &[&o, "light.dir_to_light=[0.01, 0.0, 1.0]"]), 8, 8, 2);
        check(&format!("g {g} backlit"), scene(BASE, &[&o]), 8, 8, 2);
    }
    for g in ["-1", "1", "1.5", "nan", "inf"] {
        let s = volscope::scene::load::parse_scene_with_overrides(BASE, "t", &[format!("medium.g={g}")]).unwrap();
        let e = volscope::RenderScene::build(&s, &volscope::AssetSource::Embedded).unwrap_err().to_string();
        assert!(e.contains("medium.g"), "g = {g}: {e}");
    }
}

#[test]
fn one_step_and_a_hundred_thousand() {
    for steps in ["1", "100000"] {
        for q in ["riemann", "energy_conserving"] {
            let o = [format!("render.steps={steps}"), format!("render.quadrature={q}")];
            check(&format!("steps {steps} {q}"), scene(BASE, &[&o[0], &o[1]]), 4, 4, 1);
        }
    }
    check("light steps 1", scene(BASE, &["medium.density={ kind = \"noise\" }", "render.light_steps=1"]), 4, 4, 1);
}

#[test]
fn thresholds_and_roulette_factors_at_their_limits() {
    for t in ["cutoff", "roulette"] {
        for thr in ["0", "1"] {
            for d in ["1", "1e6"] {
                let o = [
                    format!("render.termination={t}"),
                    format!("render.roulette_threshold={thr}"),
                    format!("render.roulette_d={d}"),
                    "medium.sigma_s=3".into(),
                ];
                let o: Vec<&str> = o.iter().map(String::as_str).collect();
                check(&format!("{t} threshold {thr} d {d}"), scene(BASE, &o), 8, 8, 3);
            }
        }
    }
}

#[test]
fn grazing_rays_and_a_camera_inside() {
    let s = scene(BASE, &["medium.sigma_s=2"]);
    for dy in [0.0f32, 1e-7, -1e-7, 1e-4] {
        for y in [1.0f32, -1.0] {
            // Tangent to the unit sphere at (0, +-1, 0), and a hair either side.
            let r = Ray { origin: Vec3::new(0.0, y + dy, 4.0), dir: Vec3::NEG_Z };
            let v = trace(
                &s,
                &KernelFeatures::for_scene(&s, KernelPath::Specialized),
                &r,
                &PixelSampler::new(0, 0, 0),
                &mut (),
            );
            assert!(v.is_finite() && v.min_element() >= 0.0, "grazing at {y}+{dy}: {v}");
        }
    }
    check("inside", scene(BASE, &["camera.eye=[0.0, 0.1, 0.3]", "camera.fov_y_deg=120"]), 8, 8, 2);
    check(
        "inside box",
        scene(BASE, &["volume.shape=box", "camera.eye=[0.2, 0.1, 0.3]", "medium.density={ kind = \"noise\" }"]),
        6,
        6,
        1,
    );
}

fn grid_scene(name: &str, value: f32) -> volscope::RenderScene {
    let grid = Grid::new(UVec3::new(4, 3, 5), vec![value; 60], Vec3::ZERO, Vec3::ONE).unwrap();
    let path = std::env::temp_dir().join(format!("volscope-extreme-{name}-{}.vol", std::process::id()));
    vol_file::write_vol(&path, &grid, true).unwrap();
    let p = path.file_name().unwrap().to_string_lossy().into_owned();
    scene(BASE, &["volume.shape=box", &format!("medium.density={{ kind = \"grid\", path = \"{p}\" }}")])
}

#[test]
fn empty_grid_is_vacuum_and_huge_grid_values_stay_finite() {
    let empty = check("empty grid", grid_scene("empty", 0.0), 6, 6, 1);
    assert!(empty.pixels.iter().all(|p| *p == Vec3::new(0.2, 0.3, 0.4)));
    check("huge grid", grid_scene("huge", 1e30), 6, 6, 2);
    check("max grid", grid_scene("max", f32::MAX), 6, 6, 1);
}

#[test]
fn every_preset_passes_the_extremes_report() {
    // The cases `volscope study --extremes` reports, asserted for every preset
    // (with small bakes so the test stays quick).
    for (name, _) in volscope::presets::PRESETS {
        let scene = common::preset_with_small_bakes(name);
        let mut cache = volscope::render_scene::BakeCache::default();
        for case in volscope::study::extremes::cases() {
            let r = volscope::study::extremes::run_case(&case_inputs(&scene, &case), &mut cache).unwrap();
            assert!(r.passes(), "{name}: {r:?}");
        }
    }
}

fn case_inputs<'a>(
    scene: &'a volscope::scene::Scene,
    case: &'a volscope::study::extremes::ExtremeCase,
) -> volscope::study::extremes::CaseInputs<'a> {
    volscope::study::extremes::CaseInputs { scene, assets: &volscope::AssetSource::Embedded, case, width: 6, height: 6 }
}
