//! The viewer's OpenVDB support driven headlessly through egui_kittest: opening a
//! `.vdb` through the Scene panel's Open button, the grid chooser, and the status
//! bar's voxel count (CPU rendering).

use crate::common;
use egui::Role;
use egui_kittest::kittest::Queryable;
use std::path::PathBuf;
use std::time::Duration;
use volscope::scene::DensityDesc;

fn vdb_grid(a: &volscope::viewer::ViewerApp) -> Option<String> {
    match &a.scene().medium.density {
        DensityDesc::Vdb(v) => v.grid.clone(),
        other => panic!("not a vdb density: {other:?}"),
    }
}

#[test]
fn opening_a_vdb_lists_its_grids_and_shows_its_voxels() {
    let mut h = common::viewer_harness("homogeneous_sphere", 32);
    h.step();
    let camera = h.state().scene().camera.clone();
    let file = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/vdb/two_grids.vdb");
    // The path typed in the Scene panel, then its Open button (as a click would).
    h.state_mut().set_scene_path(&file);
    h.step();
    h.get_by_role_and_label(Role::Button, "Open").click_accesskit();
    h.run_steps(2);
    assert_eq!(h.state().notice().map(|n| n.error), Some(false), "{:?}", h.state().notice());
    let DensityDesc::Vdb(v) = &h.state().scene().medium.density else { panic!("not a vdb density") };
    assert!(PathBuf::from(&v.path).is_absolute(), "{}", v.path);
    assert_eq!(v.grid.as_deref(), Some("density"), "the first choice");
    assert_eq!(h.state().scene().volume, Default::default(), "the volume defaults to the grid's box");
    assert_ne!(h.state().scene().camera, camera, "a scene of its own: the camera frames the grid");
    let names: Vec<&str> = h.state().vdb_grids().iter().map(|g| g.name.as_str()).collect();
    assert_eq!(names, ["density", "temperature"]);
    // The file has a temperature grid (in kelvin: up to 2000): it glows by blackbody.
    let kelvin = volscope::scene::BlackbodyDesc::kelvin("temperature");
    assert_eq!(h.state().scene().medium.emission, Some(volscope::scene::EmissionDesc::Blackbody(kelvin)));

    // The status bar shows the sparse grid's active voxels once it is built.
    common::wait_for(&mut h, "the vdb scene built", Duration::from_secs(60), |a| {
        a.snapshot().scene.as_ref().is_some_and(|s| s.density_report.is_some())
    });
    h.step();
    assert!(h.query_by_label_contains("7208 active voxels").is_some(), "the status bar shows the voxel count");

    // The grid table gives each float grid a role; making one the density sets VdbDesc::grid.
    h.get_by_role_and_label(Role::ComboBox, "temperature").click_accesskit();
    h.run_steps(2);
    for role in ["density", "emission by blackbody", "emission by colour", "unused"] {
        assert!(h.query_by_role_and_label(Role::Button, role).is_some(), "{role}");
    }
    common::choose(&mut h, "temperature", "density");
    h.step();
    assert_eq!(vdb_grid(h.state()).as_deref(), Some("temperature"));
}

#[test]
fn blackbody_emission_gets_its_sliders() {
    let mut h = common::viewer_harness("homogeneous_sphere", 32);
    let file = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/vdb/two_grids.vdb");
    h.state_mut().set_scene_path(&file);
    h.step();
    h.get_by_role_and_label(Role::Button, "Open").click_accesskit();
    h.run_steps(2);
    // The guessed blackbody from "temperature" (see the test above) has its sliders.
    assert!(matches!(h.state().scene().medium.emission, Some(volscope::scene::EmissionDesc::Blackbody(_))));
    for label in ["intensity", "kelvin scale", "kelvin offset"] {
        assert!(h.query_by_role_and_label(Role::Slider, label).is_some(), "{label}");
    }
    h.get_by_role_and_label(Role::Slider, "kelvin scale").set_value_accesskit(2.0);
    h.step();
    let Some(volscope::scene::EmissionDesc::Blackbody(b)) = &h.state().scene().medium.emission else { panic!() };
    assert_eq!(b.scale, 2.0);
}
