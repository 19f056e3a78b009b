//! The panels' logarithmic sliders driven as a user would, through egui_kittest
//! on the real `ViewerApp`: a real 24-point drag of the pointer on sigma_s of
//! `ms_cloud` (the drag of issue 23, which took sigma_s from 4.0 to 0.020), the
//! same drag with Shift held, a value typed into the slider's box, and the
//! rails fitted around the loaded scene's values.
//!
//! The bound on a drag: the rail shows three decades over its travel (egui's
//! slider width less a handle radius at either end, 84 points at the default
//! style), so 24 points multiply the value by 1000^(24 / travel), x7.2; the
//! test allows up to one decade (x10), where the old slider, eight decades over
//! the same travel, moved it x200. With Shift the drag moves a tenth as far
//! along the rail: the logarithm of the ratio is a tenth of the full drag's.

use crate::common;
use egui::{Event, Modifiers, PointerButton, Pos2, Role, vec2};
use egui_kittest::Harness;
use egui_kittest::kittest::{NodeT, Queryable};
use volscope::scene::Rgb;
use volscope::viewer::ViewerApp;

/// Points of pointer travel in a drag (issue 23's figure).
const DRAG_PX: f32 = 24.0;

fn sigma_s(h: &Harness<'static, ViewerApp>) -> f64 {
    let s = &h.state().scene().medium.sigma_s;
    assert!(s.is_grey(), "sigma_s is edited grey: {s:?}");
    s.0[0]
}

/// The rail's rect and its travel in points (egui's inset: a handle radius of
/// height / 2.5 at either end).
fn rail(h: &Harness<'static, ViewerApp>, label: &str) -> (egui::Rect, f32) {
    let rect = h.get_by_role_and_label(Role::Slider, label).rect();
    (rect, rect.width() - 2.0 * rect.height() / 2.5)
}

/// Presses at `from`, moves the pointer left by [`DRAG_PX`] in six steps (a
/// frame each) and releases, with `modifiers` held throughout. Returns the
/// value after the press and after the release.
fn drag_left(h: &mut Harness<'static, ViewerApp>, from: Pos2, modifiers: Modifiers) -> (f64, f64) {
    h.event(Event::ModifiersChanged(modifiers));
    h.event(Event::PointerMoved(from));
    h.event(Event::PointerButton { pos: from, button: PointerButton::Primary, pressed: true, modifiers });
    h.step();
    let pressed = sigma_s(h);
    let mut at = from;
    for _ in 0..6 {
        at -= vec2(DRAG_PX / 6.0, 0.0);
        h.event(Event::PointerMoved(at));
        h.step();
    }
    h.event(Event::PointerButton { pos: at, button: PointerButton::Primary, pressed: false, modifiers });
    h.event(Event::ModifiersChanged(Modifiers::NONE));
    h.step();
    (pressed, sigma_s(h))
}

fn ms_cloud() -> Harness<'static, ViewerApp> {
    let mut h = common::viewer_harness("ms_cloud", 32);
    h.run_steps(3);
    assert_eq!(sigma_s(&h), 4.0, "ms_cloud's sigma_s as loaded");
    h
}

#[test]
fn a_24_point_drag_on_sigma_s_changes_it_by_at_most_a_decade() {
    let mut h = ms_cloud();
    let (rect, travel_px) = rail(&h, "sigma_s");
    assert!(h.get_by_role_and_label(Role::Slider, "sigma_s").rect().max.y < 1200.0, "the rail is on screen");
    let (pressed, dragged) = drag_left(&mut h, rect.center(), Modifiers::NONE);
    // A press jumps to the pointer: the rail's middle, 10^0.5 on 0.1..100.
    assert!((pressed / 10f64.sqrt() - 1.0).abs() < 0.05, "the press at the middle gave {pressed}");
    let ratio = pressed / dragged;
    let expected = 1000f64.powf(f64::from(DRAG_PX / travel_px));
    eprintln!("24 points of drag on a {travel_px}-point travel: sigma_s {pressed} -> {dragged}, x{ratio:.3}");
    assert!(ratio <= 10.0, "24 points took sigma_s from {pressed} to {dragged}: x{ratio:.2}, over a decade");
    // Half a point of rounding (the roundest value near the pointer) either end.
    let slack = 1000f64.powf(f64::from(1.0 / travel_px)) * 1.001;
    assert!(
        (expected / slack..=expected * slack).contains(&ratio),
        "x{ratio:.3} for 24 of {travel_px} points, expected x{expected:.3}"
    );
}

#[test]
fn with_shift_held_the_same_drag_moves_a_tenth_as_far() {
    let mut h = ms_cloud();
    let (rect, travel_px) = rail(&h, "sigma_s");
    let (pressed, dragged) = drag_left(&mut h, rect.center(), Modifiers::SHIFT);
    assert_eq!(pressed, 4.0, "with Shift a press adjusts from the value, without a jump");
    let ratio = pressed / dragged;
    let full = 1000f64.powf(f64::from(DRAG_PX / travel_px));
    assert!(ratio > 1.0, "the fine drag moved sigma_s: {pressed} to {dragged}");
    let tenth = ratio.ln() / full.ln();
    eprintln!("24 points of Shift drag: sigma_s {pressed} -> {dragged}, x{ratio:.4} ({tenth:.3} of x{full:.3} in log)");
    assert!((0.07..=0.13).contains(&tenth), "x{ratio:.4} with Shift is {tenth:.3} of a full drag's x{full:.3} in log");
}

/// Clicks the number box of the slider `label`, types `text` and presses Enter.
fn type_into(h: &mut Harness<'static, ViewerApp>, label: &str, text: &str) {
    h.get_by_role_and_label(Role::SpinButton, label).click();
    h.run_steps(3);
    // The click selected the box's text: typing replaces it.
    h.event(Event::Text(text.into()));
    h.run_steps(2);
    h.key_press(egui::Key::Enter);
    h.run_steps(3);
}

#[test]
fn a_typed_value_is_set_exactly() {
    let mut h = ms_cloud();
    type_into(&mut h, "sigma_s", "0.37");
    assert_eq!(h.state().scene().medium.sigma_s, Rgb::grey(0.37));
    // Beyond the rail (0.1 to 100 for ms_cloud), within what may be typed.
    type_into(&mut h, "sigma_s", "2500");
    assert_eq!(h.state().scene().medium.sigma_s, Rgb::grey(2500.0));
}

/// The rail's ends as accessibility reports them (its left end is 0 where the
/// quantity may be 0).
fn ends(h: &Harness<'static, ViewerApp>, label: &str) -> (f64, f64) {
    let n = h.get_by_role_and_label(Role::Slider, label);
    let node = n.accesskit_node();
    (node.min_numeric_value().unwrap_or(f64::NAN), node.max_numeric_value().unwrap_or(f64::NAN))
}

#[test]
fn the_rails_fit_the_loaded_scene_and_stay_put_while_dragged() {
    let mut h = ms_cloud();
    // sigma_s 4 and density scale 8 on 0.1..100, sigma_a 0.01 on 0.001..1,
    // the irradiance 4 on 0.1..100: three decades each, 0 at the left end.
    for (label, hi) in [("sigma_s", 100.0), ("sigma_a", 1.0), ("density scale", 100.0), ("irradiance", 100.0)] {
        let (lo, top) = ends(&h, label);
        assert!(lo == 0.0 && (top / hi - 1.0).abs() < 1e-9, "{label}: rail {lo}..{top}, expected 0..{hi}");
    }
    // The rail is the loaded value's, not the dragged one's: dragged to its
    // right end, sigma_s is 100 on the same rail (a rail fitted around the
    // value would now end at 10^4).
    let (rect, _) = rail(&h, "sigma_s");
    let right = rect.right_center() - vec2(2.0, 0.0);
    let button = |pos, pressed| Event::PointerButton {
        pos,
        button: PointerButton::Primary,
        pressed,
        modifiers: Modifiers::NONE,
    };
    h.event(Event::PointerMoved(rect.center()));
    h.event(button(rect.center(), true));
    h.step();
    h.event(Event::PointerMoved(right));
    h.step();
    assert_eq!(sigma_s(&h), 100.0, "dragged to the right end");
    assert_eq!(ends(&h, "sigma_s").1, 100.0, "the rail stays while dragged");
    h.event(button(right, false));
    h.run_steps(2);
    assert_eq!(ends(&h, "sigma_s").1, 100.0, "and after the release");
    // A value set beyond the rail widens it by decades once nothing is dragged.
    h.get_by_role_and_label(Role::Slider, "sigma_s").set_value_accesskit(3000.0);
    h.run_steps(2);
    assert_eq!(sigma_s(&h), 3000.0);
    assert_eq!(ends(&h, "sigma_s").1, 1e4);
    // Another preset, another fit: dense_cloud's irradiance 26 sits on 1..1000.
    common::choose(&mut h, "preset", "dense_cloud");
    h.run_steps(2);
    let (lo, hi) = ends(&h, "irradiance");
    assert!(lo == 0.0 && (hi / 1000.0 - 1.0).abs() < 1e-9, "dense_cloud irradiance rail {lo}..{hi}");
}
