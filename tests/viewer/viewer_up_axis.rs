//! The viewer's up-axis choice for a vdb density (Y up / Z up beside the
//! density grid chooser): a click sets `VdbDesc::up` and the scene is rebuilt
//! with the grid turned (CPU rendering).

use crate::common;
use egui::Role;
use egui_kittest::kittest::Queryable;
use std::time::Duration;
use volscope::density::Density;
use volscope::scene::{DensityDesc, UpAxis};

fn up(a: &volscope::viewer::ViewerApp) -> UpAxis {
    match &a.scene().medium.density {
        DensityDesc::Vdb(v) => v.up,
        other => panic!("not a vdb density: {other:?}"),
    }
}

/// Whether the built scene's density grid is turned (its map not diagonal).
fn built_turned(a: &volscope::viewer::ViewerApp) -> Option<bool> {
    match &a.snapshot().scene.as_ref()?.medium.density {
        Density::Sparse(g) => Some(!g.placement().is_diagonal()),
        _ => None,
    }
}

#[test]
fn z_up_turns_a_vdb_density_and_y_up_turns_it_back() {
    // The sparse grid itself (the auto bake's dense copy would hide its map).
    let mut o = common::viewer_options("vdb_plume", 32);
    o.scene.render.auto_bake = false;
    let mut h = egui_kittest::Harness::builder()
        .with_size(egui::vec2(1300.0, 1200.0))
        .build_eframe(move |cc| volscope::viewer::ViewerApp::new(cc, o));
    h.run_steps(2);
    assert_eq!(up(h.state()), UpAxis::Y);
    h.get_by_role_and_label(Role::Button, "Z up").click_accesskit();
    h.run_steps(2);
    assert_eq!(up(h.state()), UpAxis::Z);
    common::wait_for(&mut h, "the turned scene built", Duration::from_secs(60), |a| built_turned(a) == Some(true));
    h.get_by_role_and_label(Role::Button, "Y up").click_accesskit();
    h.run_steps(2);
    assert_eq!(up(h.state()), UpAxis::Y);
    common::wait_for(&mut h, "the unturned scene built", Duration::from_secs(60), |a| built_turned(a) == Some(false));
}
