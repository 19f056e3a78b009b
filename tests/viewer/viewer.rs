//! The viewer driven headlessly through egui_kittest: the real `ViewerApp` with
//! its real render worker, on a small image so frames come quickly.

use crate::common;
use egui::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use std::time::Duration;
use volscope::viewer::ViewerApp;
use volscope::viewer::worker::ShownImage;

fn harness(preset: &str) -> Harness<'static, ViewerApp> {
    harness_sized(preset, 48)
}

fn harness_sized(preset: &str, size: u32) -> Harness<'static, ViewerApp> {
    common::viewer_harness(preset, size)
}

/// Steps the UI until `cond` holds (the worker renders in the background).
fn wait_for(h: &mut Harness<'static, ViewerApp>, what: &str, cond: impl Fn(&ViewerApp) -> bool) {
    common::wait_for(h, what, Duration::from_secs(60), cond)
}

#[test]
fn moving_a_slider_restarts_accumulation() {
    // Large enough that 30 frames take far longer than one UI step.
    let mut h = harness_sized("homogeneous_sphere", 128);
    wait_for(&mut h, "30 accumulated frames", |a| a.shown().frames >= 30);
    let before = h.state().generation();
    h.get_by_role_and_label(Role::Slider, "sigma_s").set_value_accesskit(2.5);
    h.step();
    assert_eq!(h.state().scene().medium.sigma_s, volscope::scene::Rgb::grey(2.5));
    assert!(h.state().generation() > before, "a new job is sent at once");
    let g = h.state().generation();
    wait_for(&mut h, "an image of the new parameters", |a| a.shown().generation == g);
    assert!(h.state().shown().frames < 30, "accumulation restarted: {:?}", h.state().shown());
    wait_for(&mut h, "refinement after the change", |a| a.shown().generation == g && a.shown().frames >= 3);
}

#[test]
fn exposure_changes_the_display_without_restarting() {
    let mut h = harness("homogeneous_sphere");
    wait_for(&mut h, "4 frames", |a| a.shown().frames >= 4);
    let g = h.state().generation();
    // The pixel shown at the image centre, and what it would show at `stops`.
    let centre = |a: &ViewerApp, stops: f32| -> Option<(u8, u8)> {
        let s = a.snapshot();
        let (Some(ShownImage::Cpu { size, rgba }), Some(linear)) = (&s.image, &s.linear) else { return None };
        let i = (size[1] / 2) * size[0] + size[0] / 2;
        let expected = volscope::display::display_u8(linear.pixels[i].y, stops.exp2(), a.scene().display.tonemap);
        Some((rgba[i * 4 + 1], expected))
    };
    let (shown, _) = centre(h.state(), 0.0).unwrap();
    assert_eq!(centre(h.state(), 0.0).map(|c| c.1), Some(shown), "at 0 stops the display is the plain mapping");
    assert!(shown > 0 && shown < 200, "the centre is lit and not saturated: {shown}");
    h.get_by_role_and_label(Role::Slider, "exposure (stops)").set_value_accesskit(1.0);
    h.step();
    assert_eq!(h.state().generation(), g, "exposure does not restart accumulation");
    // One stop brighter on screen: the displayed byte is the mapping of twice the radiance.
    wait_for(&mut h, "the displayed pixels at +1 stop", |a| {
        centre(a, 1.0).is_some_and(|(shown, expected)| shown == expected && shown != centre(a, 0.0).unwrap().1)
    });
    assert_eq!(h.state().generation(), g);
}

#[test]
fn noise_controls_appear_only_for_noise_scenes() {
    let mut h = harness("homogeneous_sphere");
    h.step();
    assert!(h.query_by_role_and_label(Role::Slider, "frequency").is_none());
    assert!(h.query_by_role_and_label(Role::Slider, "light steps").is_none(), "homogeneous media need no light steps");
    assert!(h.query_by_role_and_label(Role::Slider, "density").is_some());
    let mut h = harness("scratchapixel_noise");
    h.step();
    for label in ["frequency", "octaves", "lacunarity", "gain", "offset", "light steps", "bake density cells"] {
        assert!(h.query_by_role_and_label(Role::Slider, label).is_some(), "{label}");
    }
    // A bake is on or off; on, its slider offers only resolutions the renderer accepts.
    assert!(h.query_by_role_and_label(Role::CheckBox, "bake density").is_some());
    // Termination parameters only when termination is on; d only for roulette.
    assert!(h.query_by_role_and_label(Role::Slider, "threshold").is_none());
    h.state_mut().scene_mut().render.termination = volscope::scene::Termination::Cutoff;
    h.step();
    assert!(h.query_by_role_and_label(Role::Slider, "threshold").is_some());
    assert!(h.query_by_role_and_label(Role::Slider, "d").is_none());
    h.state_mut().scene_mut().render.termination = volscope::scene::Termination::Roulette;
    h.step();
    assert!(h.query_by_role_and_label(Role::Slider, "d").is_some());
    // Backward marching cannot stop early: the termination controls give way to a
    // note, and the status bar shows the scene's warning.
    assert!(h.query_by_label_contains("has no effect with render.march").is_none());
    h.state_mut().scene_mut().render.march = volscope::scene::March::Backward;
    h.step();
    assert!(h.query_by_role_and_label(Role::Slider, "d").is_none());
    assert!(h.query_by_label_contains("Backward marching cannot terminate early").is_some());
    assert!(h.query_by_label_contains("has no effect with render.march").is_some(), "the warning is shown");
}

#[test]
fn screenshots_write_three_files_and_never_overwrite() {
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("viewer-shots");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let mut h = harness("homogeneous_sphere");
    h.state_mut().set_screenshot_dir(&dir);
    wait_for(&mut h, "2 frames", |a| a.shown().frames >= 2);
    for n in 1..=2 {
        h.get_by_label("Save screenshot (Ctrl+S)").click();
        h.step();
        // The image is read back by the worker; the file is written when it arrives.
        wait_for(&mut h, "the screenshot", |a| {
            std::fs::read_dir(&dir).map(|d| d.count()).unwrap_or(0) >= 3 * n && a.notice().is_some()
        });
        assert_eq!(h.state().notice().map(|n| n.error), Some(false), "{:?}", h.state().notice());
    }
    let mut names: Vec<String> =
        std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
    names.sort();
    assert_eq!(names.len(), 6, "{names:?}");
    for ext in ["png", "exr", "toml"] {
        assert_eq!(names.iter().filter(|n| n.ends_with(ext)).count(), 2, "{names:?}");
    }
    // The saved scene re-renders through the CLI's loader.
    let toml = names.iter().find(|n| n.ends_with(".toml")).unwrap();
    volscope::SceneSource::File(dir.join(toml)).load(&[]).unwrap();
    let png = image::open(dir.join(names.iter().find(|n| n.ends_with(".png")).unwrap())).unwrap();
    assert_eq!(png.width(), 48);
}

#[test]
fn clicking_the_image_pins_a_probe_with_its_plots() {
    let mut h = harness("scratchapixel_noise");
    wait_for(&mut h, "a full frame", |a| a.shown().frames >= 1 && !a.shown().preview);
    assert!(h.query_by_label("Ray probe").is_none());
    h.get_by_role(Role::Image).click();
    wait_for(&mut h, "the probe", |a| a.probe().is_some());
    h.step();
    let p = h.state().probe().unwrap();
    assert_eq!(p.samples.len(), 64);
    assert!(h.query_by_label("Ray probe").is_some());
    for title in [
        "density d(t)",
        "transmittance T(t) from t0",
        "light transmittance at each sample",
        "contribution per sample and running sum",
    ] {
        assert!(h.query_by_label(title).is_some(), "{title}");
    }
    // It follows the parameters: more steps, more samples.
    h.state_mut().scene_mut().render.steps = 20;
    wait_for(&mut h, "the probe to update", |a| a.probe().is_some_and(|p| p.samples.len() == 20));
}

#[test]
fn convergence_panel_plots_the_error_and_compares_against_a_reference() {
    let mut h = harness("homogeneous_sphere");
    wait_for(&mut h, "16 frames", |a| a.shown().frames >= 16);
    h.get_by_label("Convergence").click();
    h.step();
    assert!(h.query_by_label("log10 error against log10 frames").is_some());
    assert!(h.query_by_label("log10 error against seconds").is_some());
    // The estimated noise falls as frames accumulate (1/sqrt(frames) for an unbiased setting).
    let hist = h.state().history().to_vec();
    let (first, last) = (hist.iter().find(|p| p.frames == 2).unwrap(), hist.last().unwrap());
    assert!(last.noise_rms < 0.6 * first.noise_rms, "{first:?} -> {last:?}");
    // Below the panel's fold: click through accessibility rather than the pointer.
    h.get_by_label("Store current image as reference").click_accesskit();
    h.step();
    h.step();
    assert!(h.query_by_role_and_label(Role::ComboBox, "compare").is_some());
    // A different setting now reports its error against the stored image.
    h.state_mut().scene_mut().render.steps = 2;
    h.step();
    let g = h.state().generation();
    wait_for(&mut h, "an RMSE against the reference", |a| {
        a.shown().generation == g && a.history().last().is_some_and(|p| p.reference_rmse.is_some_and(|e| e > 0.0))
    });
}
