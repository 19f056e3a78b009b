//! The Medium panel's grid table driven headlessly through egui_kittest: a
//! Blender-named `.vdb` (written here by volscope's writer) opens with the
//! roles guessed, a role combo takes the emission away and gives it to
//! another grid, and "As Blender's Principled Volume" sets the flame's
//! blackbody back, which brightens the image (CPU rendering).

use crate::common;
use egui::Role;
use egui_kittest::kittest::Queryable;
use glam::{DVec3, IVec3, UVec3};
use std::time::Duration;
use volscope::scene::{BlackbodyDesc, EmissionDesc};
use volscope::vdb::write::{DenseVoxels, GridToWrite, WriteCompression, cell_centred_transform, encode_vdb};

/// A Blender 3.4 Mantaflow file's grids (its names and order): a 6^3 cube of
/// thin smoke (0.3), its flame 1 and its temperature 2 in the middle 4^3, and a
/// velocity.
fn blender_file() -> std::path::PathBuf {
    let dims = UVec3::splat(6);
    let xf = cell_centred_transform(DVec3::ZERO, DVec3::ONE, dims);
    let inner = |i: u32| {
        let c = [i % 6, (i / 6) % 6, i / 36];
        c.iter().all(|&x| (1..5).contains(&x))
    };
    let field =
        |inside: f32, outside: f32| -> Vec<f32> { (0..216).map(|i| if inner(i) { inside } else { outside }).collect() };
    let scalar = |name: &str, values: Vec<f32>| {
        let d = DenseVoxels { origin: IVec3::ZERO, dims, values };
        GridToWrite::fog_volume(name, xf, volscope::vdb::write::sparse_from_dense(&d, 0.0, None).unwrap())
    };
    let v = DenseVoxels { origin: IVec3::ZERO, dims, values: vec![[0.0, 0.0, 1.0]; 216] };
    let grids = [
        GridToWrite::velocity("velocity", xf, volscope::vdb::write::sparse_from_dense(&v, [0.0; 3], None).unwrap()),
        scalar("density", field(0.3, 0.3)),
        scalar("shadow", field(0.5, 0.5)),
        scalar("temperature", field(2.0, 0.0)),
        scalar("flame", field(1.0, 0.0)),
    ];
    let dir = common::temp_dir("viewer-roles");
    let path = dir.join("fluid_data_0001.vdb");
    std::fs::write(&path, encode_vdb(&grids, WriteCompression::None).unwrap()).unwrap();
    path
}

/// The mean green of the linear image shown, once `frames` frames of the
/// current generation are in.
fn mean_after(h: &mut egui_kittest::Harness<'static, volscope::viewer::ViewerApp>, what: &str) -> f32 {
    let g = h.state().generation();
    common::wait_for(h, what, Duration::from_secs(120), |a| a.shown().generation == g && a.shown().frames >= 2);
    let linear = h.state().snapshot().linear.clone().unwrap();
    linear.pixels.iter().map(|p| p.y).sum::<f32>() / linear.pixels.len() as f32
}

/// Opens the role combo of `grid` and picks `role` (always opening it:
/// `common::choose` would click a same-named item of a popup left open).
fn pick(h: &mut egui_kittest::Harness<'static, volscope::viewer::ViewerApp>, grid: &str, role: &str) {
    h.get_by_role_and_label(Role::ComboBox, grid).click_accesskit();
    h.run_steps(2);
    h.get_by_role_and_label(Role::Button, role).click_accesskit();
    h.run_steps(2);
}

#[test]
fn the_grid_table_moves_roles_and_the_blender_button_sets_the_flame_blackbody() {
    let mut h = common::viewer_harness("homogeneous_sphere", 24);
    h.step();
    assert!(h.query_by_label_contains("Principled Volume").is_none(), "no grid table for a density that is not a vdb");
    h.state_mut().set_scene_path(&blender_file());
    h.step();
    h.get_by_role_and_label(Role::Button, "Open").click_accesskit();
    h.run_steps(2);
    assert_eq!(h.state().notice().map(|n| n.error), Some(false), "{:?}", h.state().notice());
    let flame = Some(EmissionDesc::Blackbody(BlackbodyDesc::blender_flame("flame")));
    assert_eq!(h.state().scene().medium.emission, flame, "the guess: Blender's flame");
    // Every scalar grid has a role combo; the vector grid is listed without one.
    for grid in ["density", "shadow", "temperature", "flame"] {
        assert!(h.query_by_role_and_label(Role::ComboBox, grid).is_some(), "{grid}");
    }
    assert!(h.query_by_label_contains("velocity: no role").is_some());
    let with_flame = mean_after(&mut h, "the guessed scene");

    // The flame unused: no emission, a darker image.
    pick(&mut h, "flame", "unused");
    assert_eq!(h.state().scene().medium.emission, None);
    let without = mean_after(&mut h, "the scene without emission");
    // 3000 K glows about as bright as the lit smoke here: 5 % is far above the
    // difference two renders of the same seed without emission could show.
    assert!(with_flame > without * 1.05, "the flame glows: {with_flame} against {without}");
    // The temperature as emission by colour.
    pick(&mut h, "temperature", "emission by colour");
    assert!(
        matches!(&h.state().scene().medium.emission, Some(EmissionDesc::GridScale(g)) if g.grid == "temperature"),
        "{:?}",
        h.state().scene().medium.emission
    );

    // One click: Blender's Principled Volume again, and the glow with it.
    h.get_by_role_and_label(Role::Button, "As Blender's Principled Volume").click_accesskit();
    h.run_steps(2);
    assert_eq!(h.state().scene().medium.emission, flame);
    let again = mean_after(&mut h, "the Blender mapping");
    assert!(again > without * 1.05, "the button's glow: {again} against {without}");
}
