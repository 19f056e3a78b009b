//! Instant albedo edits, driven headlessly through egui_kittest on the real
//! `ViewerApp` and its render worker (CPU): after a volpath render, a held drag
//! of the albedo slider (the Medium panel as extinction and albedo) shows the
//! earlier render (still accumulating when the drag began) reweighted to each
//! new albedo, exactly as the library's order layers of the same frames give
//! it, without rendering a preview frame; on release the render at the new
//! albedo accumulates, and once it holds as many frames it is shown, bit for bit
//! the plain render at that albedo.

use crate::common;
use egui::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use std::sync::Arc;
use std::time::{Duration, Instant};
use volscope::backend::CpuRenderer;
use volscope::limits::ORDER_DEFAULT;
use volscope::order_accumulator::medium_albedo;
use volscope::viewer::ViewerApp;

type H = Harness<'static, ViewerApp>;

const SIZE: u32 = 40;
/// Frames of the first render before the drag (it goes on rendering: the drag
/// abandons a frame in flight, as with a user).
const SPP: u32 = 8;

fn wait_for(h: &mut H, what: &str, cond: impl Fn(&ViewerApp) -> bool) {
    common::wait_for(h, what, Duration::from_secs(180), cond)
}

/// The point at fraction `f` along the slider labelled `label` (also used by
/// viewer_gpu.rs's GPU drag).
pub(crate) fn slider_at(h: &H, label: &str, f: f32) -> egui::Pos2 {
    let r = h.get_by_role_and_label(Role::Slider, label).rect();
    egui::pos2(r.left() + f * r.width(), r.center().y)
}

/// Shows the Medium panel as extinction and albedo and presses the pointer on
/// the albedo slider near its right end (albedo 0.99), held.
pub(crate) fn grab_albedo_slider(h: &mut H) {
    h.get_by_label("extinction, albedo").click_accesskit();
    h.step();
    let start = slider_at(h, "albedo", 0.99);
    h.hover_at(start);
    h.step();
    h.drag_at(start);
    h.step();
}

#[test]
fn an_albedo_drag_shows_the_reweighted_render_then_the_render_at_the_new_albedo() {
    let mut h = common::viewer_harness("ms_cloud", SIZE);
    h.state_mut().set_max_spp(1_000_000);
    wait_for(&mut h, "the first render", |a| a.snapshot().frames >= SPP && !a.snapshot().preview);
    let base_scene = h.state().snapshot().scene.clone().unwrap();
    let from = medium_albedo(&base_scene.medium);
    let mut base: Option<(u32, CpuRenderer)> = None;

    grab_albedo_slider(&mut h);
    // Held: each step moves the pointer left along the slider (albedo falling).
    let mut seen = 0;
    let mut latencies_ms = Vec::new();
    for i in 1..=12 {
        let f = 0.99 - 0.02 * i as f32;
        h.hover_at(slider_at(&h, "albedo", f));
        let moved = Instant::now();
        h.step();
        let g = h.state().generation();
        wait_for(&mut h, "the reweighted image of the new albedo", |a| {
            a.snapshot().generation == g && a.snapshot().reweighted.is_some()
        });
        latencies_ms.push(moved.elapsed().as_secs_f64() * 1e3);
        let s = h.state().snapshot().clone();
        let frames = s.reweighted.unwrap().frames;
        assert!(frames >= SPP, "reweighted from the first render's frames, at least {SPP}: {frames}");
        assert!(!s.preview, "a full-size image, not a preview frame");
        assert!(s.denoised.is_none(), "shown raw while the pointer is held (a denoise would lag the mouse)");
        // The library's order layers of the same frames (the CPU renderer is
        // deterministic), to hold the viewer's reweighted images to.
        if base.as_ref().is_none_or(|(n, _)| *n != frames) {
            let mut r = CpuRenderer::new(base_scene.clone(), SIZE, SIZE);
            r.set_orders(Some(ORDER_DEFAULT)).unwrap();
            volscope::backend::render_frames(&mut r, frames, |_| {}).unwrap();
            base = Some((frames, r));
        }
        let to = medium_albedo(&s.scene.as_ref().unwrap().medium);
        let expected = base.as_ref().unwrap().1.orders().unwrap().reweighted(from, to).unwrap();
        assert!(s.linear.as_deref() == Some(&expected), "step {i}: the library's reweighting of the same frames");
        seen += 1;
    }
    assert_eq!(seen, 12);
    eprintln!("albedo drag: change to reweighted image {latencies_ms:.1?} ms (harness steps, not a timed goal)");
    h.step();
    let frames = base.as_ref().unwrap().0;
    assert!(h.query_by_label_contains(&format!("reweighted from {frames} spp")).is_some(), "the status bar says so");

    // Release, with a cap below the base's frames: the full job shows the
    // reweighted image, now denoised, and cannot catch up.
    h.state_mut().set_max_spp(2);
    let end = slider_at(&h, "albedo", 0.99 - 0.02 * 12.0);
    h.drop_at(end);
    h.step();
    let g = h.state().generation();
    wait_for(&mut h, "the reweighted image, denoised on release", |a| {
        let s = a.snapshot();
        s.generation == g && s.reweighted.is_some() && s.denoised.is_some() && !s.preview
    });
    // Without the cap the render at the last albedo takes over once it has as
    // many frames.
    h.state_mut().set_max_spp(1_000_000);
    h.step();
    let g = h.state().generation();
    wait_for(&mut h, "the render at the new albedo", |a| {
        let s = a.snapshot();
        s.generation == g && s.reweighted.is_none() && s.linear_frames >= frames
    });
    let s = h.state().snapshot().clone();
    let scene = s.scene.clone().unwrap();
    assert_ne!(medium_albedo(&scene.medium), from, "the albedo changed");
    let fresh = volscope::backend::cpu::render_image(Arc::clone(&scene), SIZE, SIZE, s.linear_frames);
    assert!(s.linear.as_deref() == Some(&fresh), "the plain render at the new albedo, bit for bit");
}
