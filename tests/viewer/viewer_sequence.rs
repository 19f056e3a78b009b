//! The timeline of an OpenVDB sequence driven headlessly through egui_kittest:
//! stepping, the keys, playback (with its wrap), pausing and the scrub slider
//! change the frame the worker shows, and the frame shown holds that frame's
//! density (CPU rendering).
//!
//! The fixture `tests/fixtures/sequence/blob_####.vdb` (four frames) holds a blob
//! whose centre rises 0.25 world units per frame from y = -0.375.

use crate::common;
use egui::Role;
use egui_kittest::kittest::Queryable;
use std::time::Duration;
use volscope::density::DensityField;
use volscope::viewer::ViewerApp;

type Harness = egui_kittest::Harness<'static, ViewerApp>;

fn harness() -> Harness {
    let dir = common::temp_dir("viewer-sequence");
    let scene = common::sequence_scene(&dir, 16, 4, "[animation]\nfps = 30\n");
    let mut o = volscope::viewer::ViewerOptions::new(volscope::SceneSource::File(scene)).unwrap();
    (o.width, o.height) = (32, 32);
    // The timeline is under test, not the bakes: each frame's build stays as
    // cheap as the sparse grid's, so playback keeps pace on a loaded machine.
    o.scene.render.auto_bake = false;
    egui_kittest::Harness::builder().with_size(egui::vec2(1300.0, 1200.0)).build_eframe(move |cc| ViewerApp::new(cc, o))
}

/// The frame of the latest image on screen (full size when paused, a preview
/// while playing).
fn shown(a: &ViewerApp) -> Option<i64> {
    let s = a.snapshot();
    if s.frames == 0 || s.generation != a.generation() {
        return None;
    }
    s.scene.as_ref()?.shown_frame.as_ref().map(|f| f.frame)
}

fn wait_shown(h: &mut Harness, frame: i64) {
    common::wait_for(h, &format!("frame {frame} on screen"), Duration::from_secs(30), |a| shown(a) == Some(frame));
    // The scene of the image holds that frame's blob at its own height.
    let s = h.state().snapshot().clone();
    let d = &s.scene.as_ref().unwrap().medium.density;
    let y = -0.375 + 0.25 * (frame - 1) as f32;
    assert!(d.density(glam::Vec3::new(0.0, y, 0.0)) > 3.0, "frame {frame}'s density at its centre");
}

#[test]
fn stepping_keys_and_playback_change_the_frame_shown() {
    let mut h = harness();
    wait_shown(&mut h, 1);
    // The step button.
    h.get_by_role_and_label(Role::Button, ">").click_accesskit();
    wait_shown(&mut h, 2);
    // End, then Left arrow.
    h.key_press(egui::Key::End);
    wait_shown(&mut h, 4);
    h.key_press(egui::Key::ArrowLeft);
    wait_shown(&mut h, 3);
    // Space plays: every frame in turn, each shown before the next, wrapping
    // from the last to the first.
    h.key_press(egui::Key::Space);
    let (mut heads, mut images) = (vec![3], vec![3]);
    let start = std::time::Instant::now();
    while heads.len() < 4 {
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "playback stalled: playheads {heads:?}, shown {images:?}, error {:?}",
            h.state().snapshot().error
        );
        h.step();
        let a = h.state();
        if let Some(f) = a.scene().animation.frame
            && heads.last() != Some(&f)
        {
            heads.push(f);
        }
        if let Some(f) = shown(a)
            && images.last() != Some(&f)
        {
            images.push(f);
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    assert_eq!(heads, [3, 4, 1, 2], "every frame in order, wrapping (error {:?})", h.state().snapshot().error);
    assert_eq!(&images[..3], [3, 4, 1], "each frame was on screen before the playhead left it");
    // Space again pauses: the frame then stays.
    h.key_press(egui::Key::Space);
    h.run_steps(2);
    let paused_at = h.state().scene().animation.frame;
    for _ in 0..40 {
        h.step();
        std::thread::sleep(Duration::from_millis(5));
    }
    assert_eq!(h.state().scene().animation.frame, paused_at, "paused: the playhead stays");
    // Paused, the frame converges at full size.
    common::wait_for(&mut h, "the full-size image", Duration::from_secs(30), |a| {
        !a.snapshot().preview && a.snapshot().frames >= 2
    });
    // The scrub slider jumps to a frame (one that is not the paused one), and
    // that frame's density is shown; a second scrub goes back.
    let target = if paused_at == Some(2) { 4 } else { 2 };
    h.get_by_role_and_label(Role::Slider, "frame").set_value_accesskit(target as f64);
    wait_shown(&mut h, target);
    assert_eq!(h.state().scene().animation.frame, Some(target), "the scrub moved the playhead");
    h.get_by_role_and_label(Role::Slider, "frame").set_value_accesskit(1.0);
    wait_shown(&mut h, 1);
}
