//! Feedback while the image is being made, driven headlessly through
//! egui_kittest on the real `ViewerApp` and its render worker (CPU): the
//! stale-image mark after a change of scene, preview frames while a slider is
//! held with the pointer, the full image after release (and at N spp exactly the
//! image a plain render gives, so the preview frame a full job shows first is not
//! in it), and the ray probe computed by the worker without restarting the
//! accumulation when the pin moves, nor waiting for the frame in flight.

use crate::common;
use egui::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use std::time::{Duration, Instant};
use volscope::viewer::ViewerApp;
use volscope::viewer::worker::ShownImage;

type H = Harness<'static, ViewerApp>;

fn wait_for(h: &mut H, what: &str, cond: impl Fn(&ViewerApp) -> bool) {
    common::wait_for(h, what, Duration::from_secs(120), cond)
}

/// The size of the image on screen, in pixels.
fn image_size(a: &ViewerApp) -> Option<[usize; 2]> {
    match &a.snapshot().image {
        Some(ShownImage::Cpu { size, .. } | ShownImage::Gpu { size, .. }) => Some(*size),
        None => None,
    }
}

#[test]
fn a_new_scene_marks_the_old_image_stale_until_its_first_image() {
    let mut h = common::viewer_harness("homogeneous_sphere", 96);
    wait_for(&mut h, "2 frames", |a| a.shown().frames >= 2 && a.stale_image().is_none());
    assert!(h.query_by_label_contains(": building").is_none(), "no mark on an up-to-date image");
    h.state_mut().set_max_spp(6);
    common::choose(&mut h, "preset", "baked_cloud");
    // The very frame the preset was chosen: the old image is marked, with the
    // new scene's name and what is under way (its light transmittance is baked).
    let mark = h.state().stale_image().expect("the old image is marked stale at once");
    assert_eq!(mark, "baked_cloud: building and baking");
    assert!(h.query_by_label_contains("baked_cloud: ").is_some(), "the mark is drawn: {mark}");
    assert!(h.state().shown().generation < h.state().generation(), "the image on screen is the old scene's");
    let g = h.state().generation();
    // The first image of the new scene is a frame at the preview size, shown
    // as a preview; the mark goes with it.
    wait_for(&mut h, "the new scene's first image", |a| a.shown().generation == g);
    let first = if h.state().shown().preview { image_size(h.state()) } else { None };
    assert!(h.state().stale_image().is_none(), "the mark goes with the new image");
    h.step();
    assert!(h.query_by_label_contains("baked_cloud: ").is_none(), "the mark is no longer drawn");
    // Then the full-size accumulation, which holds only its own frames: at 6
    // spp it is bit for bit the plain CPU render of the same scene.
    wait_for(&mut h, "6 full-size frames", |a| {
        let s = a.snapshot();
        s.generation == g && !s.preview && s.linear_frames == 6
    });
    assert_eq!(image_size(h.state()), Some([96, 96]));
    let s = h.state().snapshot().clone();
    let scene = s.scene.clone().unwrap();
    let expected = volscope::backend::cpu::render_image(scene, 96, 96, 6);
    assert!(s.linear.as_deref() == Some(&expected), "the full image at 6 spp is the plain render's");
    if let Some(size) = first {
        assert_eq!(size, [24, 24], "a preview frame is a quarter of the size per axis");
    }
}

/// Where on the slider labelled `label` a pointer at fraction `f` of its width points.
fn slider_at(h: &H, label: &str, f: f32) -> egui::Pos2 {
    let r = h.get_by_role_and_label(Role::Slider, label).rect();
    egui::pos2(r.left() + f * r.width(), r.center().y)
}

#[test]
fn a_held_slider_drag_shows_previews_that_follow_it_then_the_full_image() {
    // The ray marcher at 512x512 with 256 steps a ray: a preview frame (128x128)
    // takes tens of milliseconds, as on the busy machine of the issue, while a
    // UI step takes a few: every step of the drag sends a newer job.
    let mut h = common::viewer_harness("scratchapixel_noise", 512);
    h.state_mut().scene_mut().render.steps = 256;
    wait_for(&mut h, "a full frame", |a| a.shown().frames >= 1 && !a.shown().preview);
    let start = slider_at(&h, "sigma_s", 0.5);
    h.hover_at(start);
    h.step();
    h.drag_at(start);
    h.step();
    // Move the pointer back and forth along the slider for 2 s, one small step
    // per UI frame, the button held all the while.
    let mut previews = Vec::new();
    let began = Instant::now();
    let mut i = 0u32;
    let mut sent_at_1_s = None;
    while began.elapsed() < Duration::from_secs(2) {
        if began.elapsed() >= Duration::from_secs(1) && sent_at_1_s.is_none() {
            sent_at_1_s = Some(h.state().generation());
        }
        i += 1;
        let phase = (i % 40) as f32 / 40.0;
        let f = 0.3 + 0.4 * (1.0 - (2.0 * phase - 1.0).abs());
        h.hover_at(slider_at(&h, "sigma_s", f));
        h.step();
        let s = h.state().shown();
        if s.preview && previews.last() != Some(&s.generation) {
            previews.push(s.generation);
        }
        std::thread::sleep(Duration::from_millis(1));
    }
    let sent_during_drag = h.state().generation();
    assert!(
        previews.len() >= 5,
        "preview images arrive while the pointer is held ({} UI frames, jobs up to {sent_during_drag}): {previews:?}",
        i
    );
    assert!(previews.windows(2).all(|w| w[0] < w[1]), "each preview is of a newer position: {previews:?}");
    let (mid, last) = (sent_at_1_s.unwrap(), *previews.last().unwrap());
    assert!(
        last > mid,
        "previews of positions after the first second arrive before the second ends: {mid}, {previews:?}"
    );
    // On release the full image of the last position comes, at full size.
    let end = slider_at(&h, "sigma_s", 0.5);
    h.hover_at(end);
    h.step();
    h.drop_at(end);
    h.step();
    let g = h.state().generation();
    assert!(g > sent_during_drag, "the release sends the full job");
    wait_for(&mut h, "the full image after release", |a| a.shown().generation == g && !a.shown().preview);
    assert_eq!(image_size(h.state()), Some([512, 512]));
}

/// Clicks the image at fraction (`fx`, `fy`) of its rectangle, with the pointer.
fn click_image(h: &mut H, fx: f32, fy: f32) -> (u32, u32) {
    let r = h.state().image_rect().expect("an image is drawn");
    let p = r.min + egui::vec2(fx * r.width(), fy * r.height());
    h.hover_at(p);
    h.step();
    h.drag_at(p);
    h.step();
    h.drop_at(p);
    h.step();
    h.state().probe_pixel().expect("the click pins a pixel")
}

#[test]
fn the_worker_probes_the_pinned_pixel_and_moving_it_keeps_the_accumulation() {
    let mut h = common::viewer_harness("scratchapixel_noise", 128);
    wait_for(&mut h, "2 full frames", |a| a.shown().frames >= 2 && !a.shown().preview);
    let first = click_image(&mut h, 0.5, 0.5);
    wait_for(&mut h, "the probe", |a| a.probe().is_some());
    let g = h.state().generation();
    // The worker computed it, for the job on screen and the pixel pinned.
    let s = h.state().snapshot().clone();
    let r = s.probe.as_deref().unwrap();
    assert_eq!((r.generation, r.pixel), (g, first));
    let expected = volscope::probe::probe_pixel(s.scene.as_ref().unwrap(), first.0, first.1, 128, 128);
    assert_eq!(r.probe, expected, "the probe of the pinned pixel in the scene rendered");
    // Pin another pixel: a new probe, and the same accumulation goes on.
    let frames = h.state().shown().frames;
    let second = click_image(&mut h, 0.4, 0.6);
    assert_ne!(second, first);
    let mut last = frames;
    common::wait_for(&mut h, "the moved probe", Duration::from_secs(120), |a| {
        a.probe().is_some_and(|p| p.pixel == second)
    });
    assert_eq!(h.state().generation(), g, "moving the pin sends no job");
    wait_for(&mut h, "more frames", |a| a.shown().frames >= frames + 2);
    for _ in 0..20 {
        h.step();
        let now = h.state().shown();
        assert_eq!(now.generation, g);
        assert!(now.frames >= last, "the frame count never falls: {last} -> {}", now.frames);
        last = now.frames;
    }
    let s = h.state().snapshot().clone();
    let expected = volscope::probe::probe_pixel(s.scene.as_ref().unwrap(), second.0, second.1, 128, 128);
    assert_eq!(s.probe.as_deref().and_then(|r| r.probe.clone()), expected);
    // Unpinning clears it.
    h.key_press(egui::Key::Escape);
    wait_for(&mut h, "the probe cleared", |a| a.snapshot().probe.is_none());
    assert!(h.query_by_label("Ray probe").is_none());
}

#[test]
fn a_pin_is_probed_at_once_even_in_the_middle_of_a_long_cpu_frame() {
    // 256 steps a ray at 512x512: a full frame takes several hundred milliseconds.
    let mut h = common::viewer_harness("scratchapixel_noise", 512);
    h.state_mut().scene_mut().render.steps = 256;
    wait_for(&mut h, "a full frame", |a| a.shown().frames >= 1 && !a.shown().preview);
    // Just after a frame is shown, the next one has only begun.
    let frames = h.state().shown().frames;
    wait_for(&mut h, "the next frame", |a| a.shown().frames > frames);
    let frame_ms = h.state().snapshot().frame_ms;
    let clicked = Instant::now();
    click_image(&mut h, 0.5, 0.5);
    wait_for(&mut h, "the probe", |a| a.probe().is_some());
    let probe_ms = clicked.elapsed().as_secs_f64() * 1e3;
    assert!(
        probe_ms < 0.5 * frame_ms,
        "the probe came {probe_ms:.0} ms after the click, with frames of {frame_ms:.0} ms: it waited for the frame"
    );
}

#[test]
fn a_volpath_scene_is_previewed_by_the_octave_marcher_while_a_slider_is_held() {
    let mut h = common::viewer_harness("ms_cloud", 64);
    wait_for(&mut h, "a full volpath frame", |a| a.shown().frames >= 1 && !a.shown().preview);
    let integrator = |a: &volscope::viewer::ViewerApp| {
        let s = a.snapshot().scene.clone().unwrap();
        (s.settings.integrator, s.settings.octaves.count, a.shown().preview)
    };
    assert_eq!(integrator(h.state()).0, volscope::scene::IntegratorKind::Volpath);
    let start = slider_at(&h, "g", 0.6);
    h.hover_at(start);
    h.step();
    h.drag_at(start);
    h.step();
    h.hover_at(slider_at(&h, "g", 0.7));
    h.step();
    wait_for(&mut h, "a preview", |a| a.shown().preview);
    let (kind, octaves, _) = integrator(h.state());
    assert_eq!(kind, volscope::scene::IntegratorKind::RayMarch, "the held drag's preview is the ray marcher");
    assert_eq!(octaves, volscope::integrator::ray_march::octaves::FITTED_COUNT, "with the fitted octaves");
    h.drop_at(slider_at(&h, "g", 0.7));
    wait_for(&mut h, "the full image", |a| a.shown().frames >= 1 && !a.shown().preview);
    assert_eq!(integrator(h.state()).0, volscope::scene::IntegratorKind::Volpath, "volpath on release");
}
