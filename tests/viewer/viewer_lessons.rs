//! The Lessons panel driven headlessly through egui_kittest: the real
//! `ViewerApp` and its render worker (CPU rendering, no GPU or display needed).
//! For every lesson: click the Lessons button, then the lesson's entry; check
//! its scene was loaded, its probe pinned, its controls framed and the sections
//! without them folded away; let it render until the live check has a result,
//! and assert that it passes and is shown. At the window sizes of a laptop
//! (1280x800, 1024x700), every lesson's panel lies beside the image and its
//! framed controls, its text within its width, its check in the window; the
//! split screen labels the image's halves and counts A's frames.

use crate::common;
use egui::{Rect, Role};
use egui_kittest::kittest::{NodeT, Queryable};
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

/// Clicks lesson 6's split-screen button (jitter off | jitter on); returns
/// the progress line A shows in that frame (in the Lessons panel, and on the
/// image once there is one).
fn start_split(h: &mut H) -> Vec<String> {
    h.get_by_label_contains("Split screen: jitter off | jitter on").click_accesskit();
    h.step();
    let mut progress: Vec<String> = shown_texts(h, "/16 spp").into_iter().map(|(text, _)| text).collect();
    progress.dedup();
    progress
}

/// The texts of the nodes whose label contains `text` and which lie on the
/// image, with their rectangles.
fn on_image(h: &H, text: &'static str) -> Vec<(String, Rect)> {
    let Some(image) = h.state().image_rect() else { return Vec::new() };
    shown_texts(h, text).into_iter().filter(|(_, r)| image.contains_rect(*r)).collect()
}

/// The texts of the nodes whose label contains `text`, with their rectangles.
fn shown_texts(h: &H, text: &'static str) -> Vec<(String, Rect)> {
    h.query_all_by_label_contains(text)
        .map(|n| {
            // A label's text is its accesskit value.
            let node = n.accesskit_node();
            (node.label().filter(|l| !l.is_empty()).or_else(|| node.value()).unwrap_or_default(), n.rect())
        })
        .collect()
}

/// Steps until lesson 6's split screen has stored A and shows B; returns
/// `progress` with the progress lines A showed meanwhile ("A: k/16 spp..."),
/// in order.
fn wait_for_b(h: &mut H, mut progress: Vec<String>) -> Vec<String> {
    let start = std::time::Instant::now();
    while !h.state().scene().render.jitter {
        assert!(start.elapsed() < Duration::from_secs(120), "timed out waiting for A stored and B applied");
        h.step();
        for (text, _) in shown_texts(h, "/16 spp") {
            if progress.last() != Some(&text) {
                progress.push(text);
            }
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    h.run_steps(2);
    assert_eq!(h.state().compare_mode(), CompareMode::Split, "A on the left, B on the right");
    progress
}

#[test]
fn lesson_6_split_screen_shows_jitter_off_against_on() {
    let mut h = open_lesson(6);
    // Jitter on first, so that A (jitter off) is a new job whose count starts at 0.
    h.state_mut().scene_mut().render.jitter = true;
    h.step();
    let first = start_split(&mut h);
    assert!(!h.state().scene().render.jitter, "A first: jitter off");
    let progress = wait_for_b(&mut h, first);
    assert!(h.state().notice().is_some_and(|n| n.text.contains("Split screen")), "{:?}", h.state().notice());
    // While A rendered, its frames were counted out of 16, from 0.
    assert!(progress.first().is_some_and(|p| p.starts_with("A: 0/16 spp")), "{progress:?}");
    assert!(progress.iter().all(|p| p.starts_with("A: ")), "{progress:?}");
    // Then each half is labelled over itself, and both halves' frames are counted.
    let image = h.state().image_rect().expect("the image is drawn");
    let label = |text| match on_image(&h, text).as_slice() {
        [(_, r)] => *r,
        other => panic!("{text:?} should be shown once on the image: {other:?}"),
    };
    let (a, b) = (label("A: jitter off"), label("B: jitter on"));
    assert!(a.max.x <= image.center().x && b.min.x >= image.center().x, "A {a:?}, B {b:?} on {image:?}");
    let both = on_image(&h, " spp | B: ");
    let a_frames = both.first().and_then(|(t, _)| t.strip_prefix("A: ")?.split(' ').next()?.parse::<u32>().ok());
    assert!(both.len() == 1 && a_frames >= Some(16), "A stored at 16 frames or more: {both:?}");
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
fn lesson_13_orders_three_and_up_carry_most_of_the_cloud_and_the_albedo_is_framed() {
    let (h, text) = lesson_holds(13);
    assert!(text.contains("orders 3+") && text.contains("denoising moves"), "{text}");
    assert!(h.query_by_label("split: raw | denoised").is_some(), "the Denoise section offers the split");
}

#[test]
fn lesson_14_the_simulation_keeps_its_mass_and_buoyancy_lifts_the_smoke() {
    let (h, text) = lesson_holds(14);
    assert!(text.contains("advection changed its mass") && text.contains("buoyancy lifted"), "{text}");
    assert!(matches!(h.state().scene().medium.density, volscope::scene::DensityDesc::Smoke(_)), "a smoke scene");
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
    assert_eq!(numbers, (1..=14).collect::<Vec<_>>(), "each has a lesson_N test above");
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

/// A harness of the viewer at `width` x `height` points on `preset`, with the
/// welcome window when `welcome`.
fn harness_at(preset: &str, width: f32, height: f32, welcome: bool) -> H {
    let mut o = common::viewer_options(preset, SIZE);
    o.welcome = welcome;
    egui_kittest::Harness::builder()
        .with_size(egui::vec2(width, height))
        .build_eframe(move |cc| ViewerApp::new(cc, o.clone()))
}

#[test]
fn the_welcome_offers_the_lessons_and_the_presets() {
    let mut h = harness_at("homogeneous_sphere", 1280.0, 860.0, true);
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
    let mut h = harness_at("homogeneous_sphere", 1280.0, 860.0, true);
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
    let first = start_split(&mut h);
    // Exposure only changes the display: A's render goes on and B follows.
    h.state_mut().scene_mut().display.exposure = 1.0;
    wait_for_b(&mut h, first);
    h.get_by_label("Split screen off").click_accesskit();
    h.run_steps(2);
    assert_eq!(h.state().compare_mode(), CompareMode::Off, "the button turns the split screen off");
    // An edit of what renders while A renders cancels, with a notice.
    start_split(&mut h);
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

/// Overlap of `a` and `b` with an area (panels that merely touch do not overlap).
fn overlaps(a: Rect, b: Rect) -> bool {
    let i = a.intersect(b);
    i.width() > 0.0 && i.height() > 0.0
}

/// Opens every lesson in turn in a `width` x `height` window, with its probe
/// pinned where it pins one and "All lessons" expanded, and asserts the
/// panel's layout: the image beside the panel and at least `min_image_px`
/// wide, the framed controls in the window and off the panel, the check (and
/// the split-screen button) in the window, the text within the panel's width,
/// the panel where it was a few frames before.
fn every_lesson_is_laid_out_beside_the_image(width: f32, height: f32, min_image_px: f32) {
    let window = Rect::from_min_size(egui::Pos2::ZERO, egui::vec2(width, height));
    let mut h = harness_at("scratchapixel_noise", width, height, false);
    h.step();
    h.get_by_role_and_label(Role::Button, "Lessons").click_accesskit();
    h.run_steps(2);
    for lesson in lessons::all() {
        let n = lesson.number;
        if h.query_by_role_and_label(Role::Button, &lesson.label()).is_none() {
            h.get_by_label("All lessons").click_accesskit();
            h.run_steps(2);
        }
        h.get_by_role_and_label(Role::Button, &lesson.label()).click_accesskit();
        h.run_steps(2);
        assert_eq!(h.state().lesson(), Some(n));
        let pinned = |a: &ViewerApp| lesson.probe_at.is_none() || a.probe().is_some();
        common::wait_for(&mut h, "the image and the pinned probe", Duration::from_secs(60), |a| {
            a.image_rect().is_some() && pinned(a)
        });
        // Opening a lesson folds the list: expand it, the worst case for the
        // foot; and let the controls panel scroll the framed ones into view.
        h.get_by_label("All lessons").click_accesskit();
        h.run_steps(8);
        assert!(h.query_by_role_and_label(Role::Button, &lessons::all()[0].label()).is_some(), "lesson {n}: list");
        let panel = h.state().lessons_panel_rect().expect("the panel is shown");
        let image = h.state().image_rect().expect("the image is drawn");
        let at = format!("lesson {n} at {width}x{height}: panel {panel:?}, image {image:?}");
        assert!(!overlaps(panel, image), "{at}: the panel covers the image");
        assert!(image.width() >= min_image_px && window.contains_rect(image), "{at}: the image is hidden");
        let framed = ViewerApp::framed_control_rects(&h.ctx);
        assert_eq!(framed.len(), lesson.controls.len(), "{at}: framed {framed:?}");
        let span = framed.iter().fold(Rect::NOTHING, |u, (_, r)| u.union(*r));
        eprintln!("{at}: framed controls span {:.0} px of height from y {:.0}", span.height(), span.min.y);
        for (key, r) in framed {
            assert!(window.contains_rect(r) && !overlaps(r, panel), "{at}: {key} framed at {r:?}");
        }
        let mut foot = vec![h.get_by_label("Live check").rect()];
        if let Some(ab) = &lesson.compare {
            foot.push(h.get_by_label(&format!("Split screen: {} | {}", ab.a_label, ab.b_label)).rect());
        }
        for r in foot {
            assert!(window.contains_rect(r) && panel.contains_rect(r), "{at}: the foot is at {r:?}");
        }
        let tries: Vec<String> = lesson.what_to_try.iter().map(|t| format!("• {t}")).collect();
        for text in tries.iter().map(String::as_str).chain([lesson.formula]) {
            let r = h.get_by_label(text).rect();
            assert!(panel.x_range().contains(r.min.x) && panel.x_range().contains(r.max.x), "{at}: {text:?} at {r:?}");
        }
        h.run_steps(3);
        assert_eq!(h.state().lessons_panel_rect(), Some(panel), "{at}: the panel moved by itself");
    }
}

#[test]
fn every_lessons_panel_lies_beside_the_image_and_its_controls_at_1280x800() {
    every_lesson_is_laid_out_beside_the_image(1280.0, 800.0, 250.0);
}

#[test]
fn every_lessons_panel_lies_beside_the_image_and_its_controls_at_1024x700() {
    every_lesson_is_laid_out_beside_the_image(1024.0, 700.0, 120.0);
}
