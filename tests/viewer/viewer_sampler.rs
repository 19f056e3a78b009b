//! The viewer's sampler combo, the ray marcher's "skip empty space" checkbox and
//! the fitted slope under the convergence plot, driven headlessly through
//! egui_kittest. The CPU backend renders (no GPU or display needed: the harness
//! has no wgpu renderer, so the viewer starts on the CPU).

use crate::common;
use egui::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::{NodeT, Queryable};
use std::time::Duration;
use volscope::rng::SamplerKind;
use volscope::scene::IntegratorKind;
use volscope::viewer::ViewerApp;

fn harness(preset: &str, size: u32) -> Harness<'static, ViewerApp> {
    common::viewer_harness(preset, size)
}

fn wait_for(h: &mut Harness<'static, ViewerApp>, what: &str, cond: impl Fn(&ViewerApp) -> bool) {
    common::wait_for(h, what, Duration::from_secs(90), cond)
}

fn choose(h: &mut Harness<'static, ViewerApp>, combo: &str, option: &str) {
    common::choose(h, combo, option)
}

fn shows_skip_empty(h: &Harness<'static, ViewerApp>) -> bool {
    h.query_by_role_and_label(Role::CheckBox, "skip empty space").is_some()
}

#[test]
fn the_sampler_combo_edits_the_scene_and_restarts_accumulation() {
    let mut h = harness("homogeneous_sphere", 32);
    wait_for(&mut h, "a full frame", |a| a.shown().frames >= 1 && !a.shown().preview);
    assert_eq!(h.state().scene().render.sampler, SamplerKind::Sobol, "the preset keeps the default");
    assert!(h.query_by_role_and_label(Role::ComboBox, "sampler").is_some(), "the ray marcher shows the sampler");

    for (option, kind) in [("independent", SamplerKind::Independent), ("blue noise", SamplerKind::BlueNoise)] {
        let before = h.state().generation();
        choose(&mut h, "sampler", option);
        assert_eq!(h.state().scene().render.sampler, kind, "choosing {option}");
        assert!(h.state().generation() > before, "choosing {option} sends a new job at once");
        let g = h.state().generation();
        wait_for(&mut h, "frames of the new sampler", |a| a.shown().generation == g && a.shown().frames >= 2);
        assert!(h.state().snapshot().error.is_none(), "{:?}", h.state().snapshot().error);
    }

    // Every sampler is offered, under both integrators.
    h.state_mut().scene_mut().render.integrator = IntegratorKind::Volpath;
    h.run_steps(2);
    assert!(h.query_by_role_and_label(Role::ComboBox, "sampler").is_some(), "volpath shows the sampler");
    choose(&mut h, "sampler", "independent");
    assert_eq!(h.state().scene().render.sampler, SamplerKind::Independent);
    choose(&mut h, "sampler", "sobol");
    assert_eq!(h.state().scene().render.sampler, SamplerKind::Sobol);
    assert_eq!(h.state().scene().render.integrator, IntegratorKind::Volpath, "the sampler leaves the integrator");
}

#[test]
fn skip_empty_space_shows_only_for_a_heterogeneous_ray_march() {
    let mut h = harness("baked_cloud", 24);
    h.run_steps(2);
    assert_eq!(h.state().scene().render.integrator, IntegratorKind::RayMarch, "baked_cloud is ray-marched");
    assert!(shows_skip_empty(&h), "a grid density under the ray marcher shows the checkbox");
    assert!(h.state().scene().render.skip_empty, "on by default");
    let before = h.state().generation();
    h.get_by_role_and_label(Role::CheckBox, "skip empty space").click_accesskit();
    h.step();
    assert!(!h.state().scene().render.skip_empty, "the checkbox edits render.skip_empty");
    assert!(h.state().generation() > before, "and restarts the accumulation");

    // volpath has no use for it: hidden, and its value kept.
    h.state_mut().scene_mut().render.integrator = IntegratorKind::Volpath;
    h.run_steps(2);
    assert!(!shows_skip_empty(&h), "volpath hides the checkbox");
    h.state_mut().scene_mut().render.integrator = IntegratorKind::RayMarch;
    h.run_steps(2);
    assert!(shows_skip_empty(&h), "back on the ray marcher it is shown again");
    assert!(!h.state().scene().render.skip_empty, "with the value it had");

    // A noise density is heterogeneous too.
    let mut h = harness("scratchapixel_noise", 24);
    h.run_steps(2);
    assert!(shows_skip_empty(&h), "a noise density under the ray marcher shows the checkbox");

    // A homogeneous medium has no empty cells to skip.
    let mut h = harness("homogeneous_sphere", 24);
    h.run_steps(2);
    assert_eq!(h.state().scene().render.integrator, IntegratorKind::RayMarch);
    assert!(h.query_by_role_and_label(Role::Slider, "steps").is_some(), "the ray marcher's controls are drawn");
    assert!(!shows_skip_empty(&h), "a homogeneous medium hides the checkbox");
}

/// The number after `prefix` in the first label that starts with it.
fn number_after(h: &Harness<'static, ViewerApp>, prefix: &str) -> Option<f64> {
    let node = h.query_by_label_contains(prefix)?;
    // egui gives a label's text as the node's value (its label is empty).
    let text = node.accesskit_node().label().or_else(|| node.value())?;
    let rest = text.split(prefix).nth(1)?;
    rest.split_whitespace().next()?.parse().ok()
}

#[test]
fn the_convergence_plot_shows_the_fitted_noise_slope() {
    let mut h = harness("homogeneous_sphere", 32);
    h.get_by_label("Convergence").click_accesskit();
    h.run_steps(2);
    assert!(h.query_by_label("log10 error against log10 frames").is_some(), "the section opened");
    wait_for(&mut h, "a history of 16 frames", |a| a.history().last().is_some_and(|p| p.frames >= 16));
    h.step();
    let shown = number_after(&h, "noise slope ").expect("a label with the noise slope");
    // What the label should say: the library's fit over the same points.
    let mut curve = volscope::convergence::Curve::default();
    for p in h.state().history() {
        curve.push(p.frames, p.secs, p.noise_rms);
    }
    let expected = curve.slope();
    // The history may have grown by a point since the label was drawn.
    assert!((shown - expected).abs() < 0.05, "label {shown}, fit of the history {expected}");
    // Independent jittered frames: the standard error falls as 1/sqrt(frames).
    assert!((-0.7..=-0.3).contains(&shown), "noise slope {shown}");
    assert!(h.query_by_label_contains("RMSE slope").is_none(), "no reference, no RMSE slope");

    // With a reference stored, a new accumulation (another seed) plots its RMSE
    // against it, and the RMSE's slope is shown too.
    h.get_by_label("Store current image as reference").click_accesskit();
    h.step();
    h.state_mut().scene_mut().render.seed += 1;
    h.step();
    let g = h.state().generation();
    wait_for(&mut h, "8 frames against the reference", |a| {
        a.shown().generation == g && a.history().iter().filter(|p| p.reference_rmse.is_some()).count() >= 8
    });
    h.step();
    let rmse = number_after(&h, "RMSE slope ").expect("a label with the RMSE slope");
    assert!(rmse.is_finite() && rmse < 0.0, "the RMSE falls at first: slope {rmse}");
}
