//! The viewer's volpath controls driven headlessly through egui_kittest: the
//! integrator combo swaps the ray marcher's controls for volpath's, max bounces
//! reaches the renderer, the estimator and majorant controls follow the density,
//! the background can light the medium, and the ray probe shows volpath's
//! collisions. The CPU backend renders (no GPU needed); the last test repeats the
//! switch on the GPU backend and is ignored without an adapter.

use crate::common;
use egui::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use std::time::Duration;
use volscope::scene::IntegratorKind;
use volscope::viewer::{Backend, ViewerApp};

/// The ray marcher's controls: (role, label).
const RAY_MARCH_ONLY: &[(Role, &str)] = &[
    (Role::Slider, "steps"),
    (Role::Slider, "light steps"),
    (Role::CheckBox, "jitter"),
    (Role::ComboBox, "march"),
    (Role::ComboBox, "quadrature"),
    (Role::ComboBox, "termination"),
    (Role::CheckBox, "bake light"),
];

/// volpath's controls for a heterogeneous density.
const VOLPATH_ONLY: &[(Role, &str)] = &[
    (Role::Slider, "max bounces"),
    (Role::SpinButton, "max bounces, typed"),
    (Role::ComboBox, "transmittance"),
    (Role::Slider, "majorant cells"),
    (Role::Slider, "majorant scale"),
];

/// What both integrators show.
const SHARED: &[(Role, &str)] =
    &[(Role::CheckBox, "pixel jitter"), (Role::CheckBox, "bake density"), (Role::CheckBox, "lights the medium")];

fn harness(preset: &str, size: u32, wgpu: bool) -> Harness<'static, ViewerApp> {
    let mut o = common::viewer_options(preset, size);
    if wgpu {
        // The GPU backend itself, also on a software adapter (auto would take the CPU).
        o.backend = volscope::viewer::BackendChoice::Gpu;
    }
    let b = Harness::builder().with_size(egui::vec2(1300.0, 1000.0));
    let b = if wgpu {
        common::gpu();
        b.wgpu()
    } else {
        b
    };
    b.build_eframe(move |cc| ViewerApp::new(cc, o))
}

fn wait_for(h: &mut Harness<'static, ViewerApp>, what: &str, cond: impl Fn(&ViewerApp) -> bool) {
    common::wait_for(h, what, Duration::from_secs(90), cond)
}

fn shows(h: &Harness<'static, ViewerApp>, (role, label): (Role, &str)) -> bool {
    h.query_by_role_and_label(role, label).is_some()
}

/// Mean radiance of the full-resolution image on screen from job `generation`
/// with at least `frames` frames, once there is one.
fn mean_of(a: &ViewerApp, generation: u64, frames: u32) -> Option<f64> {
    let s = a.snapshot();
    let img = s.linear.as_ref().filter(|_| s.generation == generation && s.frames >= frames && !s.preview)?;
    Some(img.pixels.iter().map(|p| p.element_sum() as f64).sum::<f64>() / (3 * img.pixels.len()) as f64)
}

fn choose(h: &mut Harness<'static, ViewerApp>, combo: &str, option: &str) {
    common::choose(h, combo, option)
}

#[test]
fn switching_to_volpath_swaps_the_controls_and_max_bounces_reaches_the_image() {
    let mut h = harness("scratchapixel_noise", 32, false);
    wait_for(&mut h, "a ray-marched frame", |a| a.shown().frames >= 1 && !a.shown().preview);
    for &c in RAY_MARCH_ONLY.iter().chain(SHARED) {
        assert!(shows(&h, c), "the ray marcher shows {c:?}");
    }
    for &c in VOLPATH_ONLY {
        assert!(!shows(&h, c), "the ray marcher hides {c:?}");
    }

    let before = h.state().generation();
    choose(&mut h, "integrator", "volpath");
    assert_eq!(h.state().scene().render.integrator, IntegratorKind::Volpath);
    assert!(h.state().generation() > before, "a new job is sent at once");
    h.step();
    for &c in VOLPATH_ONLY.iter().chain(SHARED) {
        assert!(shows(&h, c), "volpath shows {c:?}");
    }
    for &c in RAY_MARCH_ONLY {
        assert!(!shows(&h, c), "volpath hides {c:?}");
    }
    // The seed is shared too (a labelled number field).
    assert!(h.query_by_role_and_label(Role::SpinButton, "seed").is_some());

    // Zero bounces: the cloud only attenuates the background. Eight: its light
    // is added, so the image is brighter, and frames accumulate on each setting.
    h.get_by_role_and_label(Role::Slider, "max bounces").set_value_accesskit(0.0);
    h.step();
    assert_eq!(h.state().scene().render.max_bounces, 0);
    let g0 = h.state().generation();
    wait_for(&mut h, "4 frames at 0 bounces", |a| mean_of(a, g0, 4).is_some());
    let dark = mean_of(h.state(), g0, 4).unwrap();
    h.get_by_role_and_label(Role::Slider, "max bounces").set_value_accesskit(8.0);
    h.step();
    assert_eq!(h.state().scene().render.max_bounces, 8);
    let g8 = h.state().generation();
    assert!(g8 > g0, "changing max bounces restarts the accumulation");
    wait_for(&mut h, "4 frames at 8 bounces", |a| mean_of(a, g8, 4).is_some());
    let lit = mean_of(h.state(), g8, 4).unwrap();
    assert!(lit > dark + 0.01, "8 bounces ({lit}) should be brighter than 0 ({dark})");
    wait_for(&mut h, "more frames at 8 bounces", |a| a.shown().generation == g8 && a.shown().frames >= 8);

    // The typed field reaches beyond the slider's end, and the slider keeps it.
    h.get_by_role_and_label(Role::SpinButton, "max bounces, typed").set_value_accesskit(1_000_000.0);
    h.run_steps(3);
    assert_eq!(h.state().scene().render.max_bounces, 1_000_000);

    // The estimator and the majorant reach the scene; so does the background light.
    choose(&mut h, "transmittance", "residual ratio tracking");
    assert_eq!(h.state().scene().render.transmittance, volscope::scene::TransmittanceEstimator::ResidualRatio);
    h.get_by_role_and_label(Role::Slider, "majorant cells").set_value_accesskit(4.0);
    h.get_by_role_and_label(Role::Slider, "majorant scale").set_value_accesskit(3.0);
    h.step();
    assert_eq!(h.state().scene().render.majorant_res, 4);
    assert_eq!(h.state().scene().render.majorant_scale, 3.0);
    assert!(!h.state().scene().background_lights);
    h.get_by_role_and_label(Role::CheckBox, "lights the medium").click_accesskit();
    h.step();
    assert!(h.state().scene().background_lights);
    let g = h.state().generation();
    wait_for(&mut h, "frames of the last settings", |a| a.shown().generation == g && a.shown().frames >= 2);
    assert!(h.state().snapshot().error.is_none(), "{:?}", h.state().snapshot().error);

    // Back to the ray marcher: its controls, with their values, come back.
    choose(&mut h, "integrator", "ray march");
    h.step();
    assert_eq!(h.state().scene().render.integrator, IntegratorKind::RayMarch);
    for &c in RAY_MARCH_ONLY {
        assert!(shows(&h, c), "the ray marcher shows {c:?} again");
    }
}

#[test]
fn a_homogeneous_medium_hides_the_estimator_and_the_majorant() {
    let mut h = harness("homogeneous_sphere", 32, false);
    h.state_mut().scene_mut().render.integrator = IntegratorKind::Volpath;
    h.step();
    h.step();
    assert!(shows(&h, (Role::Slider, "max bounces")));
    for label in ["transmittance", "majorant cells", "majorant scale"] {
        assert!(h.query_by_label(label).is_none(), "a homogeneous medium needs no {label}");
    }
    assert!(h.query_by_label_contains("closed-form transmittance").is_some());
    for &c in RAY_MARCH_ONLY {
        assert!(!shows(&h, c), "volpath hides {c:?}");
    }
}

#[test]
fn the_probe_shows_volpaths_collisions_and_majorant() {
    let mut h = harness("ms_cloud", 32, false);
    assert_eq!(h.state().scene().render.integrator, IntegratorKind::Volpath, "ms_cloud is a volpath preset");
    wait_for(&mut h, "a full frame", |a| a.shown().frames >= 1 && !a.shown().preview);
    h.get_by_role(Role::Image).click();
    wait_for(&mut h, "the probe", |a| a.probe().is_some_and(|p| p.volpath.is_some()));
    h.step();
    let p = h.state().probe().unwrap();
    assert!(p.samples.is_empty());
    let v = p.volpath.as_ref().unwrap();
    assert!(!v.collisions.is_empty() && !v.segments.is_empty(), "{v:?}");
    for title in [
        "density d(t)",
        "transmittance T(t) from t0",
        "volpath: tentative collisions on the camera ray and the majorant sigma_maj",
    ] {
        assert!(h.query_by_label(title).is_some(), "{title}");
    }
    for title in ["light transmittance at each sample", "contribution per sample and running sum"] {
        assert!(h.query_by_label(title).is_none(), "the ray marcher's {title} is hidden");
    }
    assert!(h.query_by_label_contains("tentative collisions on the camera ray (").is_some());
    // It follows the settings: a looser majorant, more collisions along the same ray.
    let before = v.collisions.len();
    h.state_mut().scene_mut().render.majorant_scale = 8.0;
    wait_for(&mut h, "the probe to update", |a| {
        a.probe().and_then(|p| p.volpath.as_ref()).is_some_and(|v| v.collisions.len() > before)
    });
}

#[test]
#[ignore = "needs a GPU adapter (lavapipe: mesa-vulkan-drivers); run with --include-ignored"]
fn volpath_renders_on_the_gpu_backend_from_its_texture() {
    let mut h = harness("scratchapixel_noise", 32, true);
    assert_eq!(h.state().backend(), Backend::Gpu);
    wait_for(&mut h, "GPU frames", |a| a.shown().backend == Backend::Gpu && a.shown().frames >= 2);
    choose(&mut h, "integrator", "volpath");
    h.get_by_role_and_label(Role::Slider, "max bounces").set_value_accesskit(8.0);
    h.step();
    let g = h.state().generation();
    wait_for(&mut h, "GPU volpath frames", |a| {
        let s = a.shown();
        s.generation == g && (s.backend, s.from_gpu_texture) == (Backend::Gpu, true) && s.frames >= 4
    });
    assert!(h.state().notice().is_none(), "no fallback: {:?}", h.state().notice());
}
