//! Files in and out of the viewer, driven through egui_kittest: grid files
//! (`.vdb`, `.vol`) opened as scenes of their own, refused files and paths
//! with their messages, and screenshots by Ctrl+S into a folder made on
//! demand, whose TOML records spp, seed and backend and renders the same image
//! again.

use crate::common;
use egui::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use std::path::{Path, PathBuf};
use std::time::Duration;
use volscope::SceneSource;
use volscope::scene::DensityDesc;
use volscope::viewer::ViewerApp;

fn asset(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(name)
}

/// Types `path` in the Scene panel's file box and clicks Open.
fn open(h: &mut Harness<'static, ViewerApp>, path: &Path) {
    h.state_mut().set_scene_path(path);
    h.step();
    h.get_by_role_and_label(Role::Button, "Open").click_accesskit();
    h.run_steps(2);
}

#[test]
fn grid_files_open_as_scenes_of_their_own() {
    let mut h = common::viewer_harness("homogeneous_sphere", 32);
    h.step();
    open(&mut h, &asset("assets/vdb/two_grids.vdb"));
    let notice = h.state().notice().cloned();
    assert_eq!(notice.as_ref().map(|n| n.error), Some(false), "{notice:?}");
    // two_grids.vdb holds a "temperature" grid: the guessed roles make it the emission.
    assert!(notice.unwrap().text.contains("blackbody emission from \"temperature\""));
    let scene = h.state().scene().clone();
    let DensityDesc::Vdb(v) = &scene.medium.density else { panic!("not a vdb density: {:?}", scene.medium.density) };
    assert_eq!(v.grid.as_deref(), Some("density"), "the file's first choice of grid");
    assert!(PathBuf::from(&v.path).is_absolute(), "{}", v.path);
    // The scene is the one made for the file (the camera looks at the grid's box),
    // not the sphere's with a new density.
    assert_eq!(scene, SceneSource::GridFile(asset("assets/vdb/two_grids.vdb")).describe(&[]).unwrap());
    let names: Vec<&str> = h.state().vdb_grids().iter().map(|g| g.name.as_str()).collect();
    assert_eq!(names, ["density", "temperature"], "the grid chooser lists the file's grids");
    assert!(h.query_by_role_and_label(Role::ComboBox, "density").is_some(), "the grid table is shown");
    common::wait_for(&mut h, "a frame of the vdb scene", Duration::from_secs(60), |a| {
        a.shown().frames >= 1 && a.snapshot().scene.as_ref().is_some_and(|s| s.density_report.is_some())
    });

    open(&mut h, &asset("assets/grids/cloud64.vol"));
    assert_eq!(h.state().notice().map(|n| n.error), Some(false), "{:?}", h.state().notice());
    assert!(matches!(h.state().scene().medium.density, DensityDesc::Grid(_)));
    assert_eq!(h.state().scene().volume.max, Some([1.0; 3]), "the volume is the file's box");
    common::wait_for(&mut h, "a frame of the vol scene", Duration::from_secs(60), |a| {
        a.shown().frames >= 1 && a.snapshot().error.is_none()
    });
}

#[test]
fn a_failed_open_says_why_and_keeps_the_scene() {
    let mut h = common::viewer_harness("homogeneous_sphere", 32);
    h.step();
    let before = h.state().scene().clone();
    let readme = asset("assets/vdb/README.md");
    for (path, expected) in [
        (PathBuf::from("/nonexistent/cloud.toml"), "/nonexistent/cloud.toml".to_string()),
        (readme.clone(), format!("{}: volscope opens scene files (.toml)", readme.display())),
        (asset("assets/vdb/nope.vdb"), "nope.vdb".to_string()),
        (PathBuf::new(), "Type the path".to_string()),
    ] {
        open(&mut h, &path);
        let notice = h.state().notice().cloned().unwrap_or_else(|| panic!("no notice for {path:?}"));
        assert!(notice.error && notice.text.contains(&expected), "{path:?}: {notice:?}");
        assert_eq!(h.state().scene(), &before, "{path:?}: the scene is kept");
    }
}

#[test]
fn ctrl_s_saves_into_a_new_folder_and_the_toml_renders_the_same_image() {
    let root = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("viewer-ctrl-s");
    let _ = std::fs::remove_dir_all(&root);
    let dir = root.join("new").join("folder");
    let mut h = common::viewer_harness("homogeneous_sphere", 32);
    h.state_mut().set_screenshot_dir(&dir);
    common::wait_for(&mut h, "3 frames", Duration::from_secs(60), |a| a.shown().frames >= 3);
    // Ctrl pressed and released within one frame, as xdotool or a quick hand does.
    h.key_combination_modifiers(egui::Modifiers::COMMAND, &[egui::Key::S]);
    h.step();
    let files = |d: &Path| std::fs::read_dir(d).map(|d| d.count()).unwrap_or(0);
    common::wait_for(&mut h, "the screenshot", Duration::from_secs(60), |a| files(&dir) >= 3 && a.notice().is_some());
    assert_eq!(h.state().notice().map(|n| n.error), Some(false), "{:?}", h.state().notice());
    let path = |ext: &str| {
        std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .find(|p| p.extension().is_some_and(|e| e == ext))
            .unwrap()
    };
    let toml = std::fs::read_to_string(path("toml")).unwrap();
    let first = toml.lines().next().unwrap();
    let spp: u32 = first
        .strip_prefix("# Saved by the volscope viewer: ")
        .and_then(|r| r.split(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no spp in {first:?}"));
    assert!(spp >= 3, "{first}");
    assert!(first.contains(", seed 0, backend cpu, 32x32."), "{first}");
    assert!(toml.contains("seed = 0"), "render.seed is in the scene itself:\n{toml}");
    // The recorded spp and seed are the image's: rendering the saved scene with
    // them gives the saved EXR exactly (same sampler, same frames, f32 EXR).
    let built = SceneSource::File(path("toml")).load(&[]).unwrap();
    let again = volscope::backend::cpu::render_image(std::sync::Arc::new(built), 32, 32, spp);
    let exr = image::open(path("exr")).unwrap().into_rgb32f();
    let diff = again
        .pixels
        .iter()
        .zip(exr.pixels())
        .map(|(a, e)| (a.x - e.0[0]).abs().max((a.y - e.0[1]).abs()))
        .fold(0.0f32, f32::max);
    assert_eq!(diff, 0.0, "the saved EXR is the saved scene at {spp} spp");

    // A file where the folder should be is refused with its path; nothing is lost.
    let blocked = root.join("a-file");
    std::fs::write(&blocked, b"keep me").unwrap();
    h.state_mut().set_screenshot_dir(&blocked);
    h.key_combination_modifiers(egui::Modifiers::COMMAND, &[egui::Key::S]);
    h.step();
    common::wait_for(&mut h, "the refusal", Duration::from_secs(60), |a| a.notice().is_some_and(|n| n.error));
    assert!(h.state().notice().unwrap().text.contains("a-file"), "{:?}", h.state().notice());
    assert_eq!(std::fs::read(&blocked).unwrap(), b"keep me");
}

#[test]
fn a_screenshot_before_the_first_full_frame_saves_nothing_and_says_so() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("viewer-too-early");
    let _ = std::fs::remove_dir_all(&dir);
    // Volpath at 160x160 with many bounces: the first full-resolution frame takes
    // hundreds of milliseconds, the preview-size frame before it a few dozen.
    let mut h = common::viewer_harness("ms_cloud", 160);
    h.state_mut().set_screenshot_dir(&dir);
    common::wait_for(&mut h, "the preview-size first frame", Duration::from_secs(60), |a| {
        a.shown().preview && a.snapshot().image.is_some()
    });
    h.key_combination_modifiers(egui::Modifiers::COMMAND, &[egui::Key::S]);
    h.step();
    common::wait_for(&mut h, "the answer", Duration::from_secs(60), |a| a.notice().is_some());
    let notice = h.state().notice().cloned().unwrap();
    // The read-back can only be answered with an image once a full frame exists;
    // if the frame finished in between, a saved screenshot is the right answer.
    if notice.error {
        assert!(notice.text.contains("Nothing to save yet"), "{notice:?}");
        assert_eq!(std::fs::read_dir(&dir).map(|d| d.count()).unwrap_or(0), 0, "no black image is written");
    } else {
        let toml = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .find(|p| p.extension().is_some_and(|e| e == "toml"))
            .unwrap();
        let text = std::fs::read_to_string(toml).unwrap();
        assert!(!text.starts_with("# Saved by the volscope viewer: 0 spp"), "a screenshot of no frames:\n{text}");
    }
}
