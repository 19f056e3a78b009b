//! The live smoke simulation in the viewer, driven headlessly through
//! egui_kittest: the timeline steps the solver, the Reset button and a changed
//! smoke control restart it from the first frame, and a bad value is refused with
//! its key while the image stays (CPU rendering).

use crate::common;
use egui::Role;
use egui_kittest::kittest::Queryable;
use std::time::Duration;
use volscope::scene::DensityDesc;
use volscope::viewer::ViewerApp;

type Harness = egui_kittest::Harness<'static, ViewerApp>;

/// The smoke_plume preset at 24 x 24 pixels on a small grid, at frame 4.
fn harness() -> Harness {
    let mut o = common::viewer_options("smoke_plume", 24);
    let DensityDesc::Smoke(s) = &mut o.scene.medium.density else { panic!("smoke_plume is a smoke scene") };
    s.resolution = [12, 16, 12];
    o.scene.animation.frame = Some(4);
    o.scene.render.steps = 16;
    o.scene.render.bake_light = 16;
    egui_kittest::Harness::builder().with_size(egui::vec2(1300.0, 1200.0)).build_eframe(move |cc| ViewerApp::new(cc, o))
}

/// The simulation step of the latest full-size image on screen.
fn shown(a: &ViewerApp) -> Option<i64> {
    let s = a.snapshot();
    if s.preview || s.frames == 0 || s.generation != a.generation() {
        return None;
    }
    s.scene.as_ref()?.frame()
}

fn wait_shown(h: &mut Harness, frame: i64) {
    common::wait_for(h, &format!("step {frame} on screen"), Duration::from_secs(60), |a| shown(a) == Some(frame));
    let s = h.state().snapshot().clone();
    let smoke = s.scene.as_ref().unwrap().smoke.as_ref().expect("a smoke frame");
    assert_eq!(smoke.step, frame as u64, "the solver stepped to the frame shown");
}

fn resolution(a: &ViewerApp) -> [u32; 3] {
    match &a.scene().medium.density {
        DensityDesc::Smoke(s) => s.resolution,
        other => panic!("{other:?}"),
    }
}

#[test]
fn the_timeline_steps_the_solver_and_the_controls_restart_it() {
    let mut h = harness();
    wait_shown(&mut h, 4);
    h.get_by_role_and_label(Role::Button, ">").click_accesskit();
    wait_shown(&mut h, 5);
    // Reset: back to the first frame, the smoke from rest.
    h.get_by_role_and_label(Role::Button, "Reset").click_accesskit();
    wait_shown(&mut h, 1);
    h.key_press(egui::Key::ArrowRight);
    h.key_press(egui::Key::ArrowRight);
    wait_shown(&mut h, 3);
    // Another resolution restarts the simulation at the first frame.
    common::choose(&mut h, "resolution", "32 on the longest axis");
    h.run_steps(2);
    assert_eq!(resolution(h.state()), [24, 32, 24], "the scene's proportions kept");
    wait_shown(&mut h, 1);
    let active = h.state().snapshot().scene.as_ref().unwrap().smoke.as_ref().unwrap().density.stats().active_voxels;
    assert!(active > 0, "the emitter's first step put smoke in");
}

#[test]
fn a_bad_smoke_value_is_refused_naming_its_key_and_the_image_stays() {
    let mut h = harness();
    wait_shown(&mut h, 4);
    if let DensityDesc::Smoke(s) = &mut h.state_mut().scene_mut().medium.density {
        s.density_dissipation = -1.0;
    }
    common::wait_for(&mut h, "the error", Duration::from_secs(30), |a| a.snapshot().error.is_some());
    let e = h.state().snapshot().error.clone().unwrap();
    assert!(e.contains("medium.density.density_dissipation"), "{e}");
    assert!(h.state().snapshot().image.is_some(), "the last good image stays");
}
