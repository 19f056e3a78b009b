//! The presets and the density paths: every preset builds and renders finite, a
//! grid of constant density renders like the homogeneous medium, and baking a
//! noise density costs only a bounded error.

use crate::common::*;
use glam::{UVec3, Vec3};
use volscope::density::{Grid, vol_file};
use volscope::metrics::compare;

#[test]
fn every_preset_builds_and_renders_finite_images() {
    for (name, _) in volscope::presets::PRESETS {
        // Smaller bakes keep the test quick; the presets' own sizes are benchmarked.
        let s =
            preset(name, &["render.bake_density=0", "render.bake_light=0", "render.steps=16", "render.light_steps=4"]);
        // One volpath sample of a pixel may be exactly the background (a path that
        // escapes at weight 1 with nothing from its shadow rays): average a few.
        let frames = if s.settings.integrator == volscope::scene::IntegratorKind::Volpath { 8 } else { 1 };
        let img = render(s, 12, 12, frames);
        assert!(img.pixels.iter().all(|p| p.is_finite() && p.min_element() >= 0.0), "{name}");
        let centre = img.at(6, 6);
        let corner = img.at(0, 0);
        if *name == "white_furnace" {
            // The furnace is invisible by design: light is neither made nor lost,
            // so the cloud shows the background, 1, like the corner.
            assert!((centre - corner).abs().max_element() < 1e-3, "{name}: {centre} against {corner}");
        } else {
            // Somewhere in the middle of the image (a thin plume may miss the
            // very centre at 12 x 12).
            let visible = (3..9).any(|y| (3..9).any(|x| img.at(x, y) != corner));
            assert!(visible, "{name}: the volume should be visible ({centre} against {corner})");
        }
    }
}

#[test]
fn presets_match_the_conventions_reference_parameters() {
    let s = preset("homogeneous_sphere", &[]);
    assert_eq!(s.medium.sigma_a, Vec3::splat(0.5));
    assert_eq!(s.medium.sigma_s, Vec3::splat(1.0));
    assert!((s.light.dir_to_light - Vec3::ONE.normalize()).length() < 1e-6);
    let s = preset("scratchapixel_homogeneous", &[]);
    assert!(matches!(s.medium.density, volscope::density::Density::Constant(d) if d == 1.25));
    assert_eq!(s.background, Vec3::new(0.572, 0.772, 0.921));
    assert_eq!(s.light.irradiance, Vec3::splat(13.0));
    let s = preset("scratchapixel_noise", &[]);
    assert_eq!(s.light.irradiance, Vec3::splat(20.0));
    assert_eq!(preset("backlit_anisotropic", &[]).medium.g, 0.8);
    assert!(preset("emissive", &[]).medium.emission.is_some());
}

#[test]
fn a_constant_grid_renders_like_the_homogeneous_medium() {
    // Marched light through a constant grid against the closed form.
    let grid = Grid::new(UVec3::new(3, 4, 5), vec![1.5; 60], Vec3::ZERO, Vec3::ONE).unwrap();
    let name = format!("volscope-const-{}.vol", std::process::id());
    vol_file::write_vol(&std::env::temp_dir().join(&name), &grid, true).unwrap();
    let base = "[camera]\neye = [2.0, 1.0, 3.0]\n[volume]\nshape = \"box\"\nmin = [-1.0, -0.8, -1.0]\nmax = [1.0, 0.8, 1.0]\n[medium]\nsigma_a = 0.3\nsigma_s = 0.9\n[light]\ndir_to_light = [0.2, 1.0, 0.4]\n[render]\nlight_steps = 8\n";
    let homogeneous = render(scene(base, &["medium.density=1.5"]), 16, 16, 2);
    let gridded =
        render(scene(base, &[&format!("medium.density={{ kind = \"grid\", path = \"{name}\" }}")]), 16, 16, 2);
    let d = compare(&gridded, &homogeneous);
    if d.max_abs > 1e-5 {
        let dir = write_failure_images("constant_grid", &gridded, &homogeneous);
        panic!("{d:?}; images in {}", dir.display());
    }
}

#[test]
fn baking_the_noise_costs_a_bounded_error() {
    // Deterministic samples, so the difference is the bake alone.
    let fixed = ["render.jitter=false", "render.pixel_jitter=false", "render.steps=32", "render.light_steps=8"];
    let mut direct_o = fixed.to_vec();
    direct_o.extend(["render.bake_density=0", "render.bake_light=0"]);
    let direct = render(preset("scratchapixel_noise", &direct_o), 32, 32, 1);
    let mut baked_o = fixed.to_vec();
    baked_o.extend(["render.bake_density=256", "render.bake_light=128"]);
    let baked = render(preset("scratchapixel_noise", &baked_o), 32, 32, 1);
    let d = compare(&baked, &direct);
    // README's benchmark reports the figure; this bounds it: RMSE under 2% of the
    // mean radiance (the background, seen through, dominates the mean).
    if d.rmse > 0.02 * d.reference_mean {
        let dir = write_failure_images("bake", &baked, &direct);
        panic!("{d:?}; images in {}", dir.display());
    }
}
