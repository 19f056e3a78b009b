//! The Lessons window driven headlessly through egui_kittest: the real
//! `ViewerApp` and its render worker (CPU rendering, no GPU or display needed).
//! For every lesson: click the Lessons button, then the lesson's entry; check
//! its scene was loaded, its probe pinned, its controls framed and the sections
//! without them folded away; let it render until the live check has a result,
//! and assert that it passes and is shown.

use crate::common;
use egui::Role;
use egui_kittest::kittest::Queryable;
use std::collections::BTreeSet;
use std::time::Duration;
use volscope::display::CompareMode;
use volscope::lessons;
use volscope::scene::{March, Rgb};
use volscope::viewer::ViewerApp;

type H = egui_kittest::Harness<'static, ViewerApp>;

/// The image size of the harness.
const SIZE: u32 = 48;

/// Opens lesson `number` through the UI; asserts its scene was loaded.
fn open_lesson(number: u32) -> H {
    let mut h = common::viewer_harness("scratchapixel_noise", SIZE);
    h.step();
    assert!(!h.state().lessons_shown());
    h.get_by_role_and_label(Role::Button, "Lessons").click_accesskit();
    h.run_steps(2);
    assert!(h.state().lessons_shown(), "the Lessons button shows the window");
    let lesson = lessons::by_number(number).unwrap();
    h.get_by_role_and_label(Role::Button, &lesson.label()).click_accesskit();
    h.run_steps(3);
    assert_eq!(h.state().lesson(), Some(number));
    assert_eq!(*h.state().scene(), lesson.scene().unwrap(), "the lesson's scene is loaded");
    h
}

/// Steps until the open lesson's check has a result, then returns its text after asserting it passes.
fn check_passes(h: &mut H) -> String {
    common::wait_for(h, "the lesson's check", Duration::from_secs(180), |a| a.lesson_check().is_some());
    h.step();
    let r = h.state().lesson_check().unwrap().clone();
    eprintln!("lesson {:?}: {}", h.state().lesson(), r.text);
    assert!(r.pass, "{}", r.text);
    assert!(h.query_by_label_contains("passes: ").is_some(), "the result is shown in the window");
    r.text
}

/// Everything every lesson must do: its controls framed (all of them, and no
/// others), the probe pinned where it says, and its check passing. Returns the
/// check's text.
fn lesson_holds(number: u32) -> (H, String) {
    let mut h = open_lesson(number);
    let lesson = lessons::by_number(number).unwrap();
    h.run_steps(2);
    let framed: BTreeSet<&str> = h.state().highlighted_controls().iter().copied().collect();
    let wanted: BTreeSet<&str> = lesson.controls.iter().copied().collect();
    assert_eq!(framed, wanted, "lesson {number}: the framed controls are the lesson's");
    if let Some(px) = lesson.probe_pixel(SIZE, SIZE) {
        common::wait_for(&mut h, "the pinned probe", Duration::from_secs(60), |a| a.probe().is_some());
        assert_eq!(h.state().probe().unwrap().pixel, px, "the probe is pinned where the lesson needs it");
    }
    let text = check_passes(&mut h);
    (h, text)
}

#[test]
fn lesson_1_absorption_matches_beer_lambert_at_the_pinned_centre() {
    let (h, text) = lesson_holds(1);
    let s = h.state().scene();
    assert_eq!(s.medium.sigma_s, Rgb::grey(0.0), "absorption only");
    assert_eq!(s.medium.sigma_a, Rgb::grey(0.8));
    assert_eq!(h.state().probe().unwrap().pixel, (24, 24), "pinned at the image centre");
    assert!(text.contains("relative difference"), "{text}");
}

#[test]
fn lesson_1_folds_away_the_sections_it_does_not_use_until_show_all() {
    let mut h = open_lesson(1);
    h.run_steps(2);
    assert!(h.query_by_label("Medium").is_some(), "the lesson's own section stays");
    for folded in ["Integrator", "Light and display", "Camera", "Convergence"] {
        assert!(h.query_by_label(folded).is_none(), "{folded} is folded away in lesson 1");
    }
    h.get_by_label("show all controls").click_accesskit();
    h.run_steps(2);
    for shown in ["Integrator", "Light and display", "Camera", "Convergence"] {
        assert!(h.query_by_label(shown).is_some(), "{shown} is back with show all controls");
    }
}

#[test]
fn lesson_2_energy_conserving_beats_riemann_at_few_steps() {
    let (_, text) = lesson_holds(2);
    assert!(text.contains("Riemann") && text.contains("energy-conserving"), "{text}");
}

#[test]
fn lesson_3_in_scattering_matches_the_closed_form_light_transmittance() {
    let (_, text) = lesson_holds(3);
    assert!(text.contains("closed-form light transmittance"), "{text}");
}

#[test]
fn lesson_4_forward_and_backward_marching_agree() {
    let (mut h, text) = lesson_holds(4);
    assert!(!h.state().scene().render.jitter && h.state().scene().render.march == March::Forward);
    assert!(text.contains("forward and backward"), "{text}");
    // Switching the march live changes nothing the check measures.
    h.state_mut().scene_mut().render.march = March::Backward;
    h.step();
    common::wait_for(&mut h, "a check of the backward scene", Duration::from_secs(120), |a| {
        a.lesson_check().is_some()
            && a.snapshot().scene.as_ref().is_some_and(|s| s.scene.render.march == March::Backward)
    });
    check_passes(&mut h);
}

#[test]
fn lesson_5_the_phase_function_is_normalised_with_mean_cosine_g_and_plotted() {
    let (h, text) = lesson_holds(5);
    assert!(text.contains("∫p dω = 1.0000"), "{text}");
    assert!(
        h.query_by_label_contains("Henyey-Greenstein phase function, g = 0.80").is_some(),
        "the polar plot is shown"
    );
}

#[test]
fn lesson_6_jitter_lowers_banding() {
    let (h, _) = lesson_holds(6);
    let r = &h.state().scene().render;
    assert_eq!(r.step_length, Some(0.5));
    assert!(!r.jitter, "the lesson starts with the bands showing");
}

#[test]
fn lesson_6_split_screen_shows_jitter_off_against_on() {
    let mut h = open_lesson(6);
    h.get_by_label_contains("Split screen: jitter off | jitter on").click_accesskit();
    h.step();
    assert!(!h.state().scene().render.jitter, "A first: jitter off");
    common::wait_for(&mut h, "A stored and B applied", Duration::from_secs(120), |a| a.scene().render.jitter);
    h.run_steps(2);
    assert_eq!(h.state().compare_mode(), CompareMode::Split, "A on the left, B on the right");
    assert!(h.state().notice().is_some_and(|n| n.text.contains("Split screen")), "{:?}", h.state().notice());
}

#[test]
fn lesson_7_cut_off_is_biased_and_roulette_is_not() {
    let (_, text) = lesson_holds(7);
    assert!(text.contains("cut-off bias -"), "cut-off darkens: {text}");
}

#[test]
fn lesson_8_the_bakes_change_the_cloud_by_little() {
    let (_, text) = lesson_holds(8);
    assert!(text.contains("relative RMS difference"), "{text}");
}

#[test]
fn lesson_9_the_grid_blends_eight_voxels_and_skipping_changes_nothing() {
    let (_, text) = lesson_holds(9);
    assert!(text.contains("eight voxels") && text.contains("bricks"), "{text}");
}

#[test]
fn lesson_10_the_error_falls_as_the_steps_grow() {
    let (h, text) = lesson_holds(10);
    assert!(text.contains("64 steps"), "{text}");
    assert!(h.query_by_label("Convergence").is_some(), "the convergence plot is open for this lesson");
}

#[test]
fn lesson_11_ratio_and_delta_tracking_are_unbiased_and_ratio_is_quieter() {
    let (_, text) = lesson_holds(11);
    assert!(text.contains("ratio tracking") && text.contains("delta tracking"), "{text}");
}

#[test]
fn lesson_12_the_white_furnace_is_flat() {
    let (_, text) = lesson_holds(12);
    assert!(text.contains("with one bounce"), "{text}");
}

#[test]
fn opening_another_scene_closes_the_lesson() {
    let mut h = open_lesson(1);
    h.get_by_label("show all controls").click_accesskit();
    h.run_steps(2);
    common::choose(&mut h, "preset", "homogeneous_sphere");
    h.run_steps(2);
    assert_eq!(h.state().lesson(), None);
    assert!(h.state().lesson_check().is_none());
    assert!(h.state().highlighted_controls().is_empty(), "nothing framed without a lesson");
}

#[test]
fn every_lesson_has_a_test_here_and_its_text() {
    let numbers: Vec<u32> = lessons::all().iter().map(|l| l.number).collect();
    assert_eq!(numbers, (1..=12).collect::<Vec<_>>(), "each has a lesson_N test above");
    for l in lessons::all() {
        assert!(!l.title.is_empty() && !l.text.is_empty() && !l.formula.is_empty() && !l.what_to_try.is_empty());
        assert!(!l.controls.is_empty(), "{}: introduces controls", l.label());
        l.scene().unwrap_or_else(|e| panic!("{}: {e}", l.label()));
    }
}

#[test]
fn a_screenshot_in_a_lesson_also_saves_the_probe_plot() {
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("lesson-shots");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let mut h = open_lesson(1);
    h.state_mut().set_screenshot_dir(&dir);
    common::wait_for(&mut h, "the pinned probe", Duration::from_secs(60), |a| a.probe().is_some());
    h.get_by_label("show all controls").click_accesskit();
    h.run_steps(2);
    h.get_by_label("Save screenshot (Ctrl+S)").click_accesskit();
    h.step();
    common::wait_for(&mut h, "the screenshot", Duration::from_secs(60), |a| a.notice().is_some());
    let notice = h.state().notice().unwrap();
    assert!(!notice.error && notice.text.contains("probe plot"), "{}", notice.text);
    let plot = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.to_string_lossy().ends_with("_probe.png"))
        .expect("a _probe.png beside the screenshot");
    let img = image::open(&plot).unwrap();
    assert_eq!((img.width(), img.height()), (900, 600));
}

#[test]
fn the_welcome_offers_the_lessons_and_the_presets() {
    let mut o = common::viewer_options("homogeneous_sphere", SIZE);
    o.welcome = true;
    let mut h = egui_kittest::Harness::builder()
        .with_size(egui::vec2(1280.0, 860.0))
        .build_eframe(move |cc| ViewerApp::new(cc, o.clone()));
    h.run_steps(2);
    assert!(h.query_by_label("Welcome to volscope").is_some(), "the welcome is shown");
    for (name, _) in volscope::presets::PRESETS {
        assert!(h.query_by_label(name).is_some(), "preset {name} is offered");
    }
    h.get_by_label("Start lesson 1: Light through a medium").click_accesskit();
    h.run_steps(2);
    assert_eq!(h.state().lesson(), Some(1));
    assert!(h.state().lessons_shown());
    assert!(h.query_by_label("Welcome to volscope").is_none(), "the welcome closes");
}

#[test]
fn the_welcome_loads_a_chosen_preset() {
    let mut o = common::viewer_options("homogeneous_sphere", SIZE);
    o.welcome = true;
    let mut h = egui_kittest::Harness::builder()
        .with_size(egui::vec2(1280.0, 860.0))
        .build_eframe(move |cc| ViewerApp::new(cc, o.clone()));
    h.run_steps(2);
    h.get_by_role_and_label(Role::Button, "white_furnace").click_accesskit();
    h.run_steps(2);
    let expected =
        volscope::scene::load::parse_scene(volscope::presets::preset_text("white_furnace").unwrap(), "x").unwrap();
    assert_eq!(*h.state().scene(), expected);
    assert!(h.query_by_label("Welcome to volscope").is_none());
}

#[test]
fn the_split_screen_ignores_display_edits_turns_off_and_cancels_on_scene_edits() {
    let mut h = open_lesson(6);
    h.get_by_label_contains("Split screen: jitter off | jitter on").click_accesskit();
    h.step();
    // Exposure only changes the display: A's render goes on and B follows.
    h.state_mut().scene_mut().display.exposure = 1.0;
    common::wait_for(&mut h, "A stored and B applied", Duration::from_secs(120), |a| a.scene().render.jitter);
    h.run_steps(2);
    assert_eq!(h.state().compare_mode(), CompareMode::Split);
    h.get_by_label("Split screen off").click_accesskit();
    h.run_steps(2);
    assert_eq!(h.state().compare_mode(), CompareMode::Off, "the button turns the split screen off");
    // An edit of what renders while A renders cancels, with a notice.
    h.get_by_label_contains("Split screen: jitter off | jitter on").click_accesskit();
    h.step();
    h.state_mut().scene_mut().render.seed += 1;
    h.run_steps(3);
    assert!(
        h.state().notice().is_some_and(|n| n.error && n.text.contains("cancelled")),
        "{:?}",
        h.state().notice().map(|n| &n.text)
    );
    assert_eq!(h.state().compare_mode(), CompareMode::Off);
    // Opening another lesson starts without the old comparison.
    h.get_by_label("All lessons").click_accesskit();
    h.run_steps(2);
    h.get_by_role_and_label(Role::Button, &lessons::by_number(5).unwrap().label()).click_accesskit();
    h.run_steps(2);
    assert_eq!((h.state().lesson(), h.state().compare_mode()), (Some(5), CompareMode::Off));
}
