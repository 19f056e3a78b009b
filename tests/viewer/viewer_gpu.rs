//! The viewer's GPU backend driven headlessly through egui_kittest with a wgpu
//! renderer (lavapipe in CI): the image comes straight from the GPU's texture, the
//! backend switches live, a GPU failure falls back to the CPU with a notice, and
//! an albedo drag shows the GPU render's order layers reweighted at once.

use crate::common;
use egui::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use std::time::Duration;
use volscope::viewer::{Backend, BackendChoice, ViewerApp, ViewerOptions};

fn harness(preset: &str, w: u32, h: u32, overrides: &[&str]) -> Harness<'static, ViewerApp> {
    harness_on(BackendChoice::Gpu, preset, w, h, overrides)
}

fn harness_on(choice: BackendChoice, preset: &str, w: u32, h: u32, overrides: &[&str]) -> Harness<'static, ViewerApp> {
    common::gpu();
    let mut o = ViewerOptions::preset(preset).unwrap();
    o.backend = choice;
    o.width = w;
    o.height = h;
    let set: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    o.scene = volscope::scene::load::apply_overrides(&o.scene, &set).unwrap();
    Harness::builder().with_size(egui::vec2(1300.0, 1000.0)).wgpu().build_eframe(move |cc| ViewerApp::new(cc, o))
}

fn wait_for(h: &mut Harness<'static, ViewerApp>, what: &str, cond: impl Fn(&ViewerApp) -> bool) {
    common::wait_for(h, what, Duration::from_secs(90), cond)
}

#[test]
#[ignore = "needs a GPU adapter (lavapipe: mesa-vulkan-drivers); run with --include-ignored"]
fn the_gpu_image_is_shown_from_its_texture() {
    let mut h = harness("scratchapixel_homogeneous", 64, 64, &[]);
    assert_eq!(h.state().backend(), Backend::Gpu, "--backend gpu starts on the GPU when the window has wgpu");
    wait_for(&mut h, "GPU frames", |a| {
        (a.shown().backend, a.shown().from_gpu_texture) == (Backend::Gpu, true) && a.shown().frames >= 4
    });
    // The background of the scene, as the display pass encodes it, covers a good
    // part of the window: the texture the compute shader wrote is what egui drew.
    let scene = h.state().scene().clone();
    let bg = scene.background.to_vec3();
    let scale = (scene.display.exposure as f32).exp2();
    let expected = [bg.x, bg.y, bg.z].map(|c| volscope::display::display_u8(c, scale, scene.display.tonemap));
    let shot = h.render().expect("render the UI");
    let matching = shot.pixels().filter(|p| (0..3).all(|i| (p.0[i] as i32 - expected[i] as i32).abs() <= 2)).count();
    let area = shot.width() as usize * shot.height() as usize;
    if matching < area / 20 {
        let dir = common::output_dir();
        let _ = shot.save(dir.join("viewer-gpu-actual.png"));
        panic!("only {matching} of {area} pixels show the background {expected:?}; see {}", dir.display());
    }
}

#[test]
#[ignore = "needs a GPU adapter (lavapipe: mesa-vulkan-drivers); run with --include-ignored"]
fn the_backend_switches_live_in_the_panel() {
    let mut h = harness("homogeneous_sphere", 48, 48, &[]);
    wait_for(&mut h, "GPU frames", |a| a.shown().backend == Backend::Gpu && a.shown().frames >= 2);
    let g = h.state().generation();
    h.get_by_role_and_label(Role::ComboBox, "backend").click_accesskit();
    h.run_steps(2);
    h.get_by_role_and_label(Role::Button, "CPU (rayon)").click_accesskit();
    h.step();
    assert_eq!(h.state().backend(), Backend::Cpu);
    assert!(h.state().generation() > g, "switching restarts the accumulation");
    wait_for(&mut h, "CPU frames", |a| {
        (a.shown().backend, a.shown().from_gpu_texture) == (Backend::Cpu, false) && a.shown().frames >= 2
    });
    // The popup may still be open from the first choice; open it only if not.
    if h.query_by_label("GPU (wgpu compute)").is_none() {
        h.get_by_role_and_label(Role::ComboBox, "backend").click_accesskit();
        h.run_steps(2);
    }
    h.get_by_label("GPU (wgpu compute)").click_accesskit();
    h.step();
    wait_for(&mut h, "GPU frames again", |a| {
        (a.shown().backend, a.shown().from_gpu_texture) == (Backend::Gpu, true) && a.shown().frames >= 2
    });
}

#[test]
#[ignore = "needs a GPU adapter (lavapipe: mesa-vulkan-drivers); run with --include-ignored"]
fn a_gpu_failure_falls_back_to_the_cpu_with_a_notice() {
    // 2048 x 1400 pixels need a 138 MB accumulation buffer, above the 128 MiB
    // storage-buffer limit of the test renderer's device: the GPU refuses it.
    let mut h = harness("homogeneous_sphere", 2048, 1400, &["render.steps=1"]);
    wait_for(&mut h, "the fallback", |a| {
        a.notice().is_some_and(|n| n.error && n.text.contains("GPU backend unavailable"))
    });
    let text = h.state().notice().unwrap().text.clone();
    assert!(text.contains("bytes"), "the notice says what did not fit: {text}");
    assert_eq!(h.state().backend(), Backend::Cpu);
    wait_for(&mut h, "a CPU frame", |a| a.shown().backend == Backend::Cpu && a.shown().frames >= 1);
}

#[test]
#[ignore = "needs a GPU adapter (lavapipe: mesa-vulkan-drivers); run with --include-ignored"]
fn a_gpu_screenshot_saves_the_image_on_screen() {
    let mut h = harness("scratchapixel_homogeneous", 40, 32, &[]);
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("viewer-gpu-shots");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    h.state_mut().set_screenshot_dir(&dir);
    wait_for(&mut h, "GPU frames", |a| {
        (a.shown().backend, a.shown().from_gpu_texture) == (Backend::Gpu, true) && a.shown().frames >= 3
    });
    // The shortcut: the panel's button may be scrolled below this window's edge.
    h.key_combination_modifiers(egui::Modifiers::COMMAND, &[egui::Key::S]);
    // The worker copies the current GPU image back first; the files follow.
    wait_for(&mut h, "the saved notice", |a| a.notice().is_some_and(|n| !n.error && n.text.starts_with("Saved")));
    let names: Vec<String> =
        std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
    assert_eq!(names.len(), 3, "{names:?}");
    let exr = names.iter().find(|n| n.ends_with(".exr")).unwrap();
    let img = image::open(dir.join(exr)).unwrap().into_rgb32f();
    assert_eq!((img.width(), img.height()), (40, 32));
    // The top-left corner misses the volume: the background, as the GPU summed it.
    let bg = h.state().scene().background.to_vec3();
    let p = img.get_pixel(0, 0).0;
    assert!((p[0] - bg.x).abs() < 1e-6 && (p[2] - bg.z).abs() < 1e-6, "{p:?} vs {bg}");
}

#[test]
#[ignore = "needs a GPU adapter (lavapipe: mesa-vulkan-drivers); run with --include-ignored"]
fn auto_renders_on_the_cpu_when_the_only_adapter_is_a_software_one() {
    let software = common::gpu().adapter_info.is_some_and(|i| i.device_type == wgpu::DeviceType::Cpu);
    let mut h = harness_on(BackendChoice::Auto, "homogeneous_sphere", 32, 32, &[]);
    wait_for(&mut h, "a frame", |a| a.shown().frames >= 1);
    h.step();
    if software {
        // lavapipe (CI, this machine): the CPU, and the status bar says why.
        assert_eq!(h.state().backend(), Backend::Cpu);
        assert!(
            h.query_by_label_contains("CPU: the only GPU adapter is a software renderer").is_some(),
            "the status bar names the backend and why"
        );
    } else {
        assert_eq!(h.state().backend(), Backend::Gpu, "a hardware adapter: the GPU");
        assert!(h.query_by_label_contains("GPU: hardware adapter").is_some());
    }
}

#[test]
#[ignore = "needs a GPU adapter (lavapipe: mesa-vulkan-drivers); run with --include-ignored"]
fn a_gpu_albedo_drag_shows_the_gpu_render_reweighted() {
    // viewer_albedo.rs's drag on the GPU backend: the reweighted image comes
    // from the GPU renderer's order layers (read back at a doubling of its
    // frames), equal to the library's GPU layers of the same frames reweighted.
    use crate::viewer_albedo::{grab_albedo_slider, slider_at};
    use volscope::order_accumulator::medium_albedo;
    let (size, spp) = (32, 4);
    let mut h = harness("ms_cloud", size, size, &[]);
    h.state_mut().set_max_spp(1_000_000);
    wait_for(&mut h, "the first GPU render", |a| a.snapshot().frames >= spp && !a.snapshot().preview);
    assert_eq!(h.state().backend(), Backend::Gpu);
    let base_scene = h.state().snapshot().scene.clone().unwrap();
    let from = medium_albedo(&base_scene.medium);
    grab_albedo_slider(&mut h);
    for i in 1..=3 {
        h.hover_at(slider_at(&h, "albedo", 0.99 - 0.03 * i as f32));
        h.step();
        let g = h.state().generation();
        wait_for(&mut h, "the reweighted image of the new albedo", |a| {
            a.snapshot().generation == g && a.snapshot().reweighted.is_some()
        });
        let s = h.state().snapshot().clone();
        let frames = s.reweighted.unwrap().frames;
        assert!(frames >= spp && !s.preview, "the GPU render's {frames} frames, full size");
        let mut r = volscope::gpu::GpuRenderer::new(&common::gpu(), base_scene.clone(), size, size).unwrap();
        r.set_orders(Some(volscope::limits::ORDER_DEFAULT)).unwrap();
        volscope::backend::render_frames(&mut r, frames, |_| {}).unwrap();
        let to = medium_albedo(&s.scene.as_ref().unwrap().medium);
        let expected = r.orders().unwrap().unwrap().reweighted(from, to).unwrap();
        // The same shader and frames on another device of the same driver:
        // equal but for the order of float operations the driver may pick.
        let d = common::orders::max_rel_diff(s.linear.as_deref().unwrap(), &expected, 1e-3);
        assert!(d < 1e-5, "step {i}: the GPU layers of the same frames reweighted, off by {d:e}");
    }
    h.drop_at(slider_at(&h, "albedo", 0.9));
    h.step();
}
