//! volpath on the GPU against volpath on the CPU. Paths branch on rounding (a
//! collision a ulp earlier or later picks another event), so the two agree
//! statistically, not bit for bit: on every preset, with max_bounces 1 and 8,
//! image means within 4 standard errors of their difference and a per-pixel RMS
//! difference within 1.5x the combined noise (see tests/render/volpath.rs for why
//! these thresholds), and with decomposition tracking of the free flights. The
//! renders use different seeds, so that shared random numbers cannot make them
//! agree better than their noise.

use crate::common;
use crate::common::{accumulate, preset_with_small_bakes};
use std::sync::Arc;
use volscope::backend::Backend;
use volscope::metrics::compare_noisy;
use volscope::scene::load::parse_scene_with_overrides;
use volscope::{AssetSource, RenderScene};

fn build(s: &volscope::scene::Scene, overrides: &[String]) -> RenderScene {
    let s = parse_scene_with_overrides(&s.to_toml().unwrap(), "test", overrides).unwrap();
    RenderScene::build(&s, &AssetSource::Embedded).unwrap()
}

fn agree(name: &str, overrides: &[String]) {
    let s = preset_with_small_bakes(name);
    let mut cpu_o = overrides.to_vec();
    cpu_o.push("render.seed=101".into());
    let (w, h) = (16, 16);
    let cpu = accumulate(Backend::Cpu, Arc::new(build(&s, &cpu_o)), w, h, 1024);
    let gpu = accumulate(Backend::Gpu, Arc::new(build(&s, overrides)), w, h, 256);
    let d = compare_noisy(&gpu, &cpu);
    let label = format!("gpu-volpath-{name}-{}", overrides.join(" "));
    if d.z.abs() >= 4.0 || d.rmse_ratio() >= 1.5 {
        let dir = common::write_failure_images(&label.replace([' ', '"', '='], "_"), &gpu.mean(), &cpu.mean());
        panic!("{label}: {d:?} (rmse ratio {:.3}); images in {}", d.rmse_ratio(), dir.display());
    }
    eprintln!("{label}: z {:.2}, rmse ratio {:.3}, means {:.5} {:.5}", d.z, d.rmse_ratio(), d.mean_a, d.mean_b);
}

#[test]
#[ignore = "needs a GPU adapter (lavapipe: mesa-vulkan-drivers); run with --include-ignored"]
fn gpu_volpath_agrees_with_the_cpu_on_every_preset() {
    for (name, _) in volscope::presets::PRESETS {
        for bounces in [1, 8] {
            agree(name, &["render.integrator=\"volpath\"".into(), format!("render.max_bounces={bounces}")]);
        }
    }
}

#[test]
#[ignore = "needs a GPU adapter (lavapipe: mesa-vulkan-drivers); run with --include-ignored"]
fn gpu_estimators_environment_and_marcher_environment_agree_with_the_cpu() {
    let vp = |rest: &[&str]| {
        let mut v = vec!["render.integrator=\"volpath\"".to_string(), "render.max_bounces=4".to_string()];
        v.extend(rest.iter().map(|s| s.to_string()));
        v
    };
    for estimator in ["delta", "residual_ratio"] {
        agree("scratchapixel_noise", &vp(&[&format!("render.transmittance=\"{estimator}\"")]));
    }
    agree("dense_cloud", &vp(&["background_lights=true", "render.majorant_scale=3.0"]));
    agree("baked_cloud", &vp(&["background_lights=true", "render.majorant_res=4"]));
    // The ray marcher's environment light, which the GPU computes in render.wgsl.
    for name in ["homogeneous_sphere", "scratchapixel_noise"] {
        agree(name, &["background_lights=true".into(), "background=[0.5, 0.7, 1.0]".into()]);
    }
}

#[test]
#[ignore = "needs a GPU adapter (lavapipe: mesa-vulkan-drivers); run with --include-ignored"]
fn gpu_decomposition_tracking_agrees_with_the_cpu() {
    let set = |rest: &[&str]| {
        let mut v = vec![
            "render.integrator=\"volpath\"".to_string(),
            "render.max_bounces=8".to_string(),
            "render.free_flight=\"decomposition\"".to_string(),
        ];
        v.extend(rest.iter().map(|s| s.to_string()));
        v
    };
    agree("ms_cloud", &set(&[]));
    // Chromatic: control collisions that are null ones; and a looser majorant.
    agree("dense_cloud", &set(&["medium.sigma_s=[1.0, 2.0, 3.0]", "render.majorant_scale=2.0"]));
}
