//! Helpers shared by the integration tests.
//!
//! Each test binary (`tests/<concern>/main.rs`) includes this file as
//! `#[path = "../common/mod.rs"] mod common;` and its modules reach it as
//! `crate::common`; Cargo builds only `tests/*.rs` and `tests/*/main.rs` as test
//! binaries, so this folder is not one. Each binary uses only some helpers,
//! hence `allow(dead_code)`.
//!
//! Tests that need a GPU adapter or a display are marked
//! `#[ignore = "needs a GPU adapter ..."]`: `cargo test` lists them as ignored
//! where a reader sees it, and CI runs them with `-- --include-ignored`, where a
//! missing adapter fails them ([`gpu`] panics).
#![allow(dead_code)]

pub mod motion_blur;
pub mod orders;

use std::path::PathBuf;
use std::process::{Command, Output};
use std::sync::Arc;
use std::time::{Duration, Instant};
use volscope::backend::{self, Backend, ImageSize, ProgressiveRenderer};
use volscope::output::{RgbImage, save_image};
use volscope::scene::Tonemap;
use volscope::scene::load::parse_scene_with_overrides;
use volscope::{AssetSource, RenderScene};

/// Builds a scene from TOML text plus overrides (grids relative to the temp dir).
pub fn scene(text: &str, overrides: &[&str]) -> RenderScene {
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let s = parse_scene_with_overrides(text, "test", &o).unwrap();
    RenderScene::build(&s, &AssetSource::Dir(std::env::temp_dir())).unwrap()
}

/// Builds an embedded preset with overrides.
pub fn preset(name: &str, overrides: &[&str]) -> RenderScene {
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    volscope::load_preset(name, &o).unwrap()
}

/// A preset's scene description with small bakes (32-cell density, 16-cell light),
/// which keep the many renders of the extremes tests quick.
pub fn preset_with_small_bakes(name: &str) -> volscope::scene::Scene {
    let text = volscope::presets::preset_text(name).unwrap();
    let o = ["render.bake_density=32".to_string(), "render.bake_light=16".to_string()];
    parse_scene_with_overrides(text, name, &o).unwrap()
}

/// Renders `frames` frames on the CPU.
pub fn render(scene: RenderScene, w: u32, h: u32, frames: u32) -> RgbImage {
    volscope::backend::cpu::render_image(Arc::new(scene), w, h, frames)
}

/// Where failing tests leave their images.
pub fn output_dir() -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("test-output");
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Writes `actual`, `expected` and a 10x amplified |difference| as EXR and PNG
/// under [`output_dir`] and returns the folder, for failure messages.
pub fn write_failure_images(name: &str, actual: &RgbImage, expected: &RgbImage) -> PathBuf {
    let dir = output_dir();
    let diff = RgbImage {
        width: actual.width,
        height: actual.height,
        pixels: actual.pixels.iter().zip(&expected.pixels).map(|(a, b)| (*a - *b).abs() * 10.0).collect(),
    };
    for (suffix, img) in [("actual", actual), ("expected", expected), ("diff_x10", &diff)] {
        for ext in ["exr", "png"] {
            let _ = save_image(img, &dir.join(format!("{name}-{suffix}.{ext}")), 0.0, Tonemap::Clamp, true);
        }
    }
    dir
}

/// The shared headless GPU context. Only tests marked as needing a GPU call this, so reaching it without an adapter is a failure, not a skip.
pub fn gpu() -> volscope::gpu::GpuContext {
    use std::sync::OnceLock;
    static CTX: OnceLock<Result<volscope::gpu::GpuContext, String>> = OnceLock::new();
    match CTX.get_or_init(|| volscope::gpu::GpuContext::new_headless().map_err(|e| e.to_string())) {
        Ok(c) => c.clone(),
        Err(e) => {
            panic!("this GPU test needs an adapter and found none: {e} (install mesa-vulkan-drivers for lavapipe)")
        }
    }
}

/// A renderer of `backend` for `scene` (the GPU one on the shared context).
pub fn open(backend: Backend, scene: Arc<RenderScene>, w: u32, h: u32) -> Box<dyn ProgressiveRenderer> {
    let ctx = (backend == Backend::Gpu).then(gpu);
    backend::open(backend, ctx.as_ref(), scene, ImageSize::new(w, h)).unwrap()
}

/// Renders `frames` frames of `scene` on `backend` and returns the mean.
pub fn render_on(backend: Backend, scene: Arc<RenderScene>, w: u32, h: u32, frames: u32) -> RgbImage {
    let mut r = open(backend, scene, w, h);
    backend::render_frames(r.as_mut(), frames, |_| {}).unwrap();
    r.mean().unwrap()
}

/// Runs the `volscope` binary with `args` and extra environment.
pub fn volscope_env<S: AsRef<std::ffi::OsStr>>(args: &[S], env: &[(&str, &str)]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_volscope")).args(args).envs(env.iter().copied()).output().unwrap()
}

/// Runs the `volscope` binary with `args`.
pub fn volscope<S: AsRef<std::ffi::OsStr>>(args: &[S]) -> Output {
    volscope_env(args, &[])
}

/// A fresh folder under the test target's temp dir.
pub fn temp_dir(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A scene file `seq.toml` in `dir` playing the fixture sequence
/// `tests/fixtures/sequence/blob_####.vdb` (four frames, copied beside it) in
/// the box [-1, 1]^3, with `steps` camera steps, `light_steps` light steps and
/// `extra` TOML after the density table.
pub fn sequence_scene(dir: &std::path::Path, steps: u32, light_steps: u32, extra: &str) -> PathBuf {
    let fixtures = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/sequence");
    for f in 1..=4 {
        let name = format!("blob_{f:04}.vdb");
        std::fs::copy(fixtures.join(&name), dir.join(&name)).unwrap();
    }
    let scene = dir.join("seq.toml");
    let text = format!(
        "[volume]\nshape = \"box\"\nmin = [-1, -1, -1]\nmax = [1, 1, 1]\n[render]\nsteps = {steps}\n\
         light_steps = {light_steps}\n[medium.density]\nkind = \"vdb\"\npath = \"blob_####.vdb\"\n{extra}"
    );
    std::fs::write(&scene, text).unwrap();
    scene
}

/// The viewer's options for `preset` at `size` x `size`, with small bakes (which
/// keep noise scenes quick to (re)build in tests).
pub fn viewer_options(preset: &str, size: u32) -> volscope::viewer::ViewerOptions {
    let mut o = volscope::viewer::ViewerOptions::preset(preset).unwrap();
    o.width = size;
    o.height = size;
    o.scene.render.bake_density = o.scene.render.bake_density.min(48);
    o.scene.render.bake_light = o.scene.render.bake_light.min(32);
    o
}

/// A kittest harness of the viewer on `preset` at `size` (CPU rendering).
/// 1200 px tall: the whole controls panel, its Output and Convergence sections
/// included, fits without scrolling (pointer clicks need the widget on screen).
pub fn viewer_harness(preset: &str, size: u32) -> egui_kittest::Harness<'static, volscope::viewer::ViewerApp> {
    let o = viewer_options(preset, size);
    egui_kittest::Harness::builder()
        .with_size(egui::vec2(1300.0, 1200.0))
        .build_eframe(move |cc| volscope::viewer::ViewerApp::new(cc, o))
}

/// Chooses `option` in the combo box `combo` through accessibility, as a click would.
pub fn choose(h: &mut egui_kittest::Harness<'static, volscope::viewer::ViewerApp>, combo: &str, option: &str) {
    use egui::accesskit::Role;
    use egui_kittest::kittest::Queryable;
    if h.query_by_role_and_label(Role::Button, option).is_none() {
        h.get_by_role_and_label(Role::ComboBox, combo).click_accesskit();
        h.run_steps(2);
    }
    h.get_by_role_and_label(Role::Button, option).click_accesskit();
    h.step();
}

/// Steps a kittest harness of the viewer until `cond` holds (the worker renders in
/// the background), failing after `timeout`.
pub fn wait_for(
    h: &mut egui_kittest::Harness<'static, volscope::viewer::ViewerApp>,
    what: &str,
    timeout: Duration,
    cond: impl Fn(&volscope::viewer::ViewerApp) -> bool,
) {
    let start = Instant::now();
    while start.elapsed() < timeout {
        h.step();
        if cond(h.state()) {
            return;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    panic!("timed out waiting for {what}; shown = {:?}", h.state().shown());
}

/// Renders `frames` frames of `scene` on `backend` and returns the accumulation
/// (mean and per-pixel noise), for comparisons within noise.
pub fn accumulate(
    backend: Backend,
    scene: Arc<RenderScene>,
    w: u32,
    h: u32,
    frames: u32,
) -> volscope::accumulator::Accumulator {
    let mut r = open(backend, scene, w, h);
    backend::render_frames(r.as_mut(), frames, |_| {}).unwrap();
    r.accumulator().unwrap().into_owned()
}
