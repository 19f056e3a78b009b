//! A cache Blender wrote itself (`tests/fixtures/blender`, Z-up, with a
//! staggered velocity) opened as a new user opens it: it stands upright and
//! glows from its flame with no click, the auto bake makes its dense copy, and
//! the shutter slider is there because the file has a velocity (and is not for
//! a file without one). CPU rendering.

use crate::common;
use egui::Role;
use egui_kittest::kittest::Queryable;
use std::path::{Path, PathBuf};
use std::time::Duration;
use volscope::scene::{BlackbodyDesc, DensityDesc, EmissionDesc, UpAxis};
use volscope::viewer::ViewerApp;

type Harness = egui_kittest::Harness<'static, ViewerApp>;

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(name)
}

fn open(h: &mut Harness, path: &Path) {
    h.state_mut().set_scene_path(path);
    h.step();
    h.get_by_role_and_label(Role::Button, "Open").click_accesskit();
    h.run_steps(2);
    assert_eq!(h.state().notice().map(|n| n.error), Some(false), "{:?}", h.state().notice());
}

#[test]
fn a_blender_cache_opens_upright_glowing_and_with_a_shutter() {
    let mut h = common::viewer_harness("homogeneous_sphere", 24);
    h.step();
    assert!(h.query_by_label("shutter").is_none(), "no shutter for a density without a velocity");
    open(&mut h, &fixture("tests/fixtures/blender/fluid_data_0012.vdb"));
    let scene = h.state().scene().clone();
    let DensityDesc::Vdb(v) = &scene.medium.density else { panic!("{:?}", scene.medium.density) };
    assert_eq!(v.up, UpAxis::Z, "Blender's Z-up, guessed from its grids");
    assert_eq!(scene.medium.emission, Some(EmissionDesc::Blackbody(BlackbodyDesc::blender_flame("flame"))));
    // Built: the auto bake's dense copy, and the plume's long side (z in the
    // file, 24 voxels against 20) now along y.
    common::wait_for(&mut h, "the Blender frame built", Duration::from_secs(60), |a| {
        a.snapshot().frames >= 1 && a.snapshot().generation == a.generation()
    });
    let snapshot = h.state().snapshot().clone();
    let built = snapshot.scene.as_ref().unwrap();
    let (lo, hi) = built.shape.bounds();
    let e = hi - lo;
    assert!(e.y > e.x && e.y > e.z, "upright: the volume's extent {e}");
    assert!(
        built.density_report.as_deref().is_some_and(|r| r.contains("auto bake: density dense")),
        "{:?}",
        built.density_report
    );
    // Blender's velocity unit, guessed, and its slider beside the shutter.
    assert!((scene.render.velocity_scale - 2.5 * 2.0 / 48.0).abs() < 1e-6, "{}", scene.render.velocity_scale);
    assert!(
        h.query_all_by_label("velocity scale").next().is_some(),
        "the velocity unit is shown for a file with a velocity"
    );
    // The shutter slider, for the file's velocity: it sets render.shutter.
    h.get_by_role_and_label(Role::Slider, "shutter").set_value_accesskit(0.5);
    h.run_steps(2);
    assert_eq!(h.state().scene().render.shutter, 0.5);
    common::wait_for(&mut h, "the blurred frame", Duration::from_secs(120), |a| {
        a.snapshot().frames >= 1 && a.snapshot().generation == a.generation() && a.snapshot().error.is_none()
    });
    // A file without a velocity grid: no shutter.
    open(&mut h, &fixture("assets/vdb/two_grids.vdb"));
    h.run_steps(2);
    assert!(h.query_by_label("shutter").is_none(), "no velocity grid, no shutter");
    assert!(h.query_all_by_label("velocity scale").next().is_none(), "no velocity grid, no velocity unit");
}

#[test]
fn the_probe_plots_the_blender_velocity_along_the_ray_without_a_shutter() {
    let mut h = common::viewer_harness("homogeneous_sphere", 24);
    h.step();
    open(&mut h, &fixture("tests/fixtures/blender/fluid_data_0012.vdb"));
    assert_eq!(h.state().scene().render.shutter, 0.0);
    common::wait_for(&mut h, "a full frame of the Blender file", Duration::from_secs(60), |a| {
        a.snapshot().frames >= 1 && !a.snapshot().preview && a.snapshot().generation == a.generation()
    });
    h.get_by_role(Role::Image).click();
    common::wait_for(&mut h, "the probe", Duration::from_secs(60), |a| a.probe().is_some());
    h.step();
    let p = h.state().probe().unwrap();
    let speeds: Vec<f32> = p.curve.iter().filter_map(|c| c.speed_along_ray).collect();
    assert_eq!(speeds.len(), p.curve.len(), "every point carries the speed along the ray");
    assert!(speeds.iter().any(|v| v.abs() > 1e-3), "the plume moves: {speeds:?}");
    assert!(h.query_by_label("speed along the ray v . dir (units/s, from the velocity grid)").is_some());
}
