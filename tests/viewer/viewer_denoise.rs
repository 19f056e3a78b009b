//! The denoise stage of the viewer, driven headlessly through egui_kittest on
//! the real `ViewerApp` and its render worker (CPU): a volpath scene is shown
//! denoised by default, exactly as the library's denoiser makes it from the
//! same frames, and the status bar says so; the switch and the raw | denoised
//! split change what is shown without restarting the accumulation; a
//! screenshot saves the raw and the denoised EXR side by side.

use crate::common;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use std::sync::Arc;
use std::time::Duration;
use volscope::backend::Backend;
use volscope::denoise::{DenoiseSettings, denoise};
use volscope::display::{DisplaySettings, display_rgba8};
use volscope::output::RgbImage;
use volscope::viewer::ViewerApp;
use volscope::viewer::worker::ShownImage;

type H = Harness<'static, ViewerApp>;

const SIZE: u32 = 48;
const SPP: u32 = 6;

fn wait_for(h: &mut H, what: &str, cond: impl Fn(&ViewerApp) -> bool) {
    common::wait_for(h, what, Duration::from_secs(180), cond)
}

/// The CPU image bytes on screen.
fn shown_rgba(a: &ViewerApp) -> Arc<Vec<u8>> {
    match &a.snapshot().image {
        Some(ShownImage::Cpu { rgba, .. }) => rgba.clone(),
        other => panic!("no CPU image on screen: {other:?}"),
    }
}

/// The raw mean and its denoised image, as the library makes them from the
/// same frames the viewer accumulated (the CPU renderer is deterministic).
fn expected(a: &ViewerApp) -> (RgbImage, RgbImage, DisplaySettings) {
    let scene = a.snapshot().scene.clone().expect("a scene");
    let display = DisplaySettings::of(&scene.scene.display);
    let acc = common::accumulate(Backend::Cpu, scene, SIZE, SIZE, SPP);
    (acc.mean(), denoise(&acc, &DenoiseSettings::default()), display)
}

/// The left and right halves of RGBA rows `width` pixels wide.
fn halves(rgba: &[u8], width: usize) -> (Vec<u8>, Vec<u8>) {
    let (mut left, mut right) = (Vec::new(), Vec::new());
    for row in rgba.chunks_exact(width * 4) {
        left.extend_from_slice(&row[..width / 2 * 4]);
        right.extend_from_slice(&row[width / 2 * 4..]);
    }
    (left, right)
}

#[test]
fn a_volpath_scene_is_shown_denoised_and_the_switch_and_split_keep_the_accumulation() {
    let mut h = common::viewer_harness("ms_cloud", SIZE);
    h.state_mut().set_max_spp(SPP);
    wait_for(&mut h, "the finished accumulation, denoised", |a| {
        let s = a.snapshot();
        !s.preview && s.frames == SPP && s.denoised.is_some_and(|d| d.frames == SPP)
    });
    let generation = h.state().snapshot().generation;
    let (raw, denoised, display) = expected(h.state());
    assert_eq!(h.state().snapshot().linear.as_deref(), Some(&raw), "the accumulation stays raw");
    assert_ne!(raw, denoised, "the denoiser changed the noisy cloud");
    let denoised_rgba = display_rgba8(&denoised, &display, None);
    let raw_rgba = display_rgba8(&raw, &display, None);
    assert!(*shown_rgba(h.state()) == denoised_rgba, "what is shown is the library's denoised image");
    h.step();
    assert!(h.query_by_label_contains(&format!("denoised ({SPP} spp")).is_some(), "the status bar says so");

    // Off: the raw mean, at once, from the same accumulation.
    h.get_by_label("denoise the image shown").click_accesskit();
    wait_for(&mut h, "the raw image", |a| a.snapshot().denoised.is_none());
    assert!(*shown_rgba(h.state()) == raw_rgba, "the raw mean is shown");
    assert_eq!(h.state().snapshot().generation, generation, "no new job: the accumulation was kept");
    assert_eq!(h.state().snapshot().frames, SPP);

    // On again, split: raw on the left half, denoised on the right.
    h.get_by_label("denoise the image shown").click_accesskit();
    h.step();
    h.get_by_label("split: raw | denoised").click_accesskit();
    wait_for(&mut h, "the split", |a| a.snapshot().denoised.is_some_and(|d| d.split));
    let (left, right) = halves(&shown_rgba(h.state()), SIZE as usize);
    assert_eq!(left, halves(&raw_rgba, SIZE as usize).0, "raw on the left");
    assert_eq!(right, halves(&denoised_rgba, SIZE as usize).1, "denoised on the right");
    assert_eq!(h.state().snapshot().generation, generation, "still the same accumulation");
    h.step();
    assert!(h.query_by_label_contains("raw | denoised split").is_some(), "the status bar says so");
}

#[test]
fn a_denoised_screenshot_saves_the_raw_and_the_denoised_exr() {
    let dir = common::temp_dir("viewer-denoised-shot");
    let mut h = common::viewer_harness("ms_cloud", SIZE);
    h.state_mut().set_max_spp(SPP);
    h.state_mut().set_screenshot_dir(&dir);
    wait_for(&mut h, "the finished accumulation", |a| a.snapshot().frames == SPP && !a.snapshot().preview);
    h.get_by_label("Save screenshot (Ctrl+S)").click_accesskit();
    wait_for(&mut h, "the screenshot", |a| a.notice().is_some());
    let notice = h.state().notice().unwrap();
    assert!(!notice.error && notice.text.contains(".denoised.exr"), "{}", notice.text);
    let mut names: Vec<String> =
        std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
    names.sort();
    assert_eq!(names.len(), 4, "png, exr, denoised exr, toml: {names:?}");
    let (raw, denoised, _) = expected(h.state());
    let read = |suffix: &str| {
        let name = names.iter().find(|n| n.ends_with(suffix) && (suffix != ".exr" || !n.contains(".denoised")));
        let img = image::open(dir.join(name.unwrap())).unwrap().into_rgb32f();
        img.pixels().map(|p| glam::Vec3::new(p[0], p[1], p[2])).collect::<Vec<_>>()
    };
    assert_eq!(read(".denoised.exr"), denoised.pixels, "the denoised EXR");
    assert_eq!(read(".exr"), raw.pixels, "the raw EXR: the accumulator's mean");
}
