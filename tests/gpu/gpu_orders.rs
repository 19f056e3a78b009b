//! Order layers on the GPU (`GpuRenderer::set_orders`, `src/gpu/orders.rs`):
//! their sum against the GPU's own plain accumulation, the reweighted image
//! against fresh GPU renders and the CPU's reweighted image, the white
//! furnace, the plain render unchanged by them, and a K too large for the
//! device refused. Small images (16x16 to 32x32) keep each test within
//! seconds on lavapipe.

use crate::common::orders::{CLOUD, EMISSIVE, blocks_agree, max_rel_diff};
use crate::common::{gpu, scene};
use glam::Vec3;
use std::sync::Arc;
use volscope::RenderScene;
use volscope::accumulator::Accumulator;
use volscope::backend::{ProgressiveRenderer, render_frames};
use volscope::gpu::GpuRenderer;
use volscope::integrator::KernelPath;
use volscope::order_accumulator::{OrderAccumulator, medium_albedo};

/// `frames` GPU frames of `scene` at `size` x `size` with layers 0..=`k`
/// (`None`: none): (plain accumulation, layers).
fn gpu_render(scene: RenderScene, size: u32, frames: u32, k: Option<u32>) -> (Accumulator, Option<OrderAccumulator>) {
    gpu_render_on(KernelPath::Specialized, scene, size, frames, k)
}

/// [`gpu_render`] on the kernel `path`.
fn gpu_render_on(
    path: KernelPath,
    scene: RenderScene,
    size: u32,
    frames: u32,
    k: Option<u32>,
) -> (Accumulator, Option<OrderAccumulator>) {
    let mut r = GpuRenderer::new(&gpu(), Arc::new(scene), size, size).unwrap();
    r.set_kernel_path(path).unwrap();
    ProgressiveRenderer::set_orders(&mut r, k).unwrap();
    render_frames(&mut r, frames, |_| {}).unwrap();
    (r.read_accumulator().unwrap(), r.order_layers().unwrap())
}

fn cpu_render(scene: RenderScene, size: u32, frames: u32, k: Option<u32>) -> (Accumulator, Option<OrderAccumulator>) {
    let mut r = volscope::backend::CpuRenderer::new(Arc::new(scene), size, size);
    ProgressiveRenderer::set_orders(&mut r, k).unwrap();
    render_frames(&mut r, frames, |_| {}).unwrap();
    (r.accumulation().clone(), r.order_layers().unwrap())
}

#[test]
#[ignore = "needs a GPU adapter (lavapipe in CI)"]
fn gpu_order_layers_sum_to_the_gpu_plain_accumulation() {
    // Tolerance (src/gpu/orders.rs): each layer sums N frames in f32, off by
    // at most about N 2^-24 of itself; a plain sample is the f32 sum of its
    // path's contributions (up to max_bounces + 1 light terms and the
    // emission terms, ~64 additions, ~64 2^-24), Kahan-summed over frames;
    // emission differs by the rounding of sigma_a against sigma_t (1 - albedo).
    // Twice (N + 64) 2^-24 covers them; a contribution missing from the
    // layers, or counted at the wrong kind, is far larger.
    let frames = 64;
    let tol = 2.0 * (frames as f32 + 64.0) * 2f32.powi(-24);
    // The general kernel reports (black) emission for every medium: it gets
    // emission layers too.
    let general = KernelPath::General;
    for (name, text, path) in [
        ("cloud", CLOUD, KernelPath::Specialized),
        ("emissive", EMISSIVE, KernelPath::Specialized),
        ("cloud, general kernel", CLOUD, general),
    ] {
        let s = scene(text, &["render.max_bounces=16"]);
        let a = medium_albedo(&s.medium);
        let k = 4;
        let (acc, orders) = gpu_render_on(path, s, 16, frames, Some(k));
        let orders = orders.expect("a volpath scene has order layers");
        assert_eq!((orders.frames(), orders.max_order()), (acc.frames(), k));
        let sum = orders.reweighted(a, a).unwrap();
        let d = max_rel_diff(&sum, &acc.mean(), 1e-4);
        eprintln!("{name}: layers vs plain, max relative difference {d:e} (tolerance {tol:e})");
        assert!(d < tol, "{name}: layers differ from the plain image by {d:e} relative (tolerance {tol:e})");
        let total: f32 = sum.pixels.iter().map(|p| p.element_sum()).sum();
        assert!(total > 0.0, "{name}: a black image proves nothing");
        assert!(orders.share_above(0) > 0.0, "{name}: some light must have scattered");
    }
}

/// The reweighted GPU image at `albedo_to` against a GPU render at that albedo
/// with the same seed (the same paths: equal to rounding) and against the
/// CPU's reweighted image of the same scene at another seed (within noise).
fn gpu_reweighting_agrees(text: &str, albedo_to: &str, size: u32, frames: u32) {
    let from = |seed: &str| scene(text, &[&format!("render.seed={seed}")]);
    let to = |seed: &str| scene(text, &[&format!("medium.albedo={albedo_to}"), &format!("render.seed={seed}")]);
    let (a, a_to) = (medium_albedo(&from("0").medium), medium_albedo(&to("0").medium));
    let k = from("0").settings.max_bounces;

    let (_, orders) = gpu_render(from("0"), size, frames, Some(k));
    let gpu_image = orders.unwrap().reweighted(a, a_to).unwrap();
    let (gpu_same, _) = gpu_render(to("0"), size, frames, None);
    // f32 products of per-collision weights against one f64 power (the CPU
    // test's bound): ~1e-7 per collision over up to 64 bounces and their nulls.
    let d = max_rel_diff(&gpu_image, &gpu_same.mean(), 1e-3);
    assert!(d < 1e-3, "-> {albedo_to}: GPU reweighted differs from the same paths at that albedo by {d:e}");

    let (_, cpu_orders) = cpu_render(from("101"), size, frames, Some(k));
    let cpu_image = cpu_orders.unwrap().reweighted(a, a_to).unwrap();
    // Each reweighted image has the noise of a render at albedo_to with its paths.
    let (cpu_same, _) = cpu_render(to("101"), size, frames, None);
    let label = format!("-> {albedo_to}: GPU reweighted vs CPU reweighted");
    blocks_agree(&label, (&gpu_image, &gpu_same.std_error()), (&cpu_image, &cpu_same.std_error()));
}

#[test]
#[ignore = "needs a GPU adapter (lavapipe in CI)"]
fn gpu_reweighted_cloud_agrees_with_fresh_gpu_renders_and_the_cpu() {
    // Down (255/256 -> 15/16); max_bounces 16 = K: exact.
    let text = CLOUD.replace("max_bounces = 64", "max_bounces = 16");
    gpu_reweighting_agrees(&text, "0.9375", 24, 16);
    // Up, with emission layers: 1/4 -> 1/2.
    gpu_reweighting_agrees(EMISSIVE, "0.5", 24, 16);
}

#[test]
#[ignore = "needs a GPU adapter (lavapipe in CI)"]
fn gpu_white_furnace_reweighted_to_albedo_1_stays_1() {
    // The cloud at albedo 1 under a background of 1 and no sun, bounces
    // unlimited (no path is cut short): every pixel is 1. K = 16 is far below
    // the paths' orders: the rest layer gets 1^17 = 1.
    let s = scene(CLOUD, &["medium.albedo=1.0", "background=1.0", "light.irradiance=0.0", "render.max_bounces=100000"]);
    assert_eq!(medium_albedo(&s.medium), Vec3::ONE);
    let (_, orders) = gpu_render(s, 16, 16, Some(16));
    let orders = orders.unwrap();
    let image = orders.reweighted(Vec3::ONE, Vec3::ONE).unwrap();
    for p in &image.pixels {
        // beta = 1 but for the f32 rounding of each collision's weight (~1e-7)
        // over the path, and 16 f32 frame sums per layer: 1e-4 leaves room for
        // a thousand collisions.
        assert!((*p - 1.0).abs().max_element() < 1e-4, "{p}");
    }
    assert!(orders.share_above(16) > 0.0, "the rest layer must hold light for this to test it");
}

#[test]
#[ignore = "needs a GPU adapter (lavapipe in CI)"]
fn gpu_orders_leave_the_plain_image_bit_identical_and_follow_the_renderer() {
    let cloud = Arc::new(scene(CLOUD, &["render.max_bounces=8"]));
    let bits =
        |a: &Accumulator| a.mean().pixels.iter().flat_map(|p| p.to_array()).map(f32::to_bits).collect::<Vec<_>>();
    let mut r = GpuRenderer::new(&gpu(), cloud.clone(), 16, 16).unwrap();
    render_frames(&mut r, 8, |_| {}).unwrap();
    let plain = bits(&r.read_accumulator().unwrap());
    assert!(!r.has_orders(), "off by default");
    // On: the same plain image (the order writes change no arithmetic of it).
    r.set_orders(Some(4)).unwrap();
    assert_eq!(r.frames(), 0, "set_orders clears");
    render_frames(&mut r, 8, |_| {}).unwrap();
    assert!(bits(&r.read_accumulator().unwrap()) == plain, "orders on changed the plain image");
    let taken = r.take_orders().unwrap().unwrap();
    assert_eq!((taken.frames(), r.frames()), (8, 0));
    // Off again: bit-identical to the run that never had them.
    r.set_orders(None).unwrap();
    render_frames(&mut r, 8, |_| {}).unwrap();
    assert!(bits(&r.read_accumulator().unwrap()) == plain, "orders off changed the plain image");
    assert!(r.orders().unwrap().is_none());
    // K stays asked for across scenes: none for the ray marcher, fresh ones
    // at its albedo for a volpath scene (emission layers: the layer-sum test).
    r.set_orders(Some(4)).unwrap();
    r.set_scene(Arc::new(scene(CLOUD, &["render.integrator=ray_march", "render.max_bounces=8"]))).unwrap();
    assert!(!r.has_orders());
    r.set_scene(Arc::new(scene(CLOUD, &["medium.albedo=0.5", "render.max_bounces=8"]))).unwrap();
    render_frames(&mut r, 1, |_| {}).unwrap();
    let o = r.orders().unwrap().unwrap();
    assert!(!o.has_emission() && o.frames() == 1 && o.albedo() == Vec3::splat(0.5));
}

#[test]
#[ignore = "needs a GPU adapter (lavapipe in CI)"]
fn gpu_orders_over_the_device_limit_are_refused_naming_k_size_and_limit() {
    let ctx = gpu();
    let limits = ctx.device.limits();
    let limit = limits.max_storage_buffer_binding_size.min(limits.max_buffer_size);
    eprintln!("device limit: {limit} bytes per storage buffer");
    // A single row wide enough that K = 64's layers (66 x 12 bytes a pixel)
    // pass the limit while the accumulation (48 bytes a pixel) stays far below.
    let k = 64;
    let pixels = limit / volscope::gpu::layer_bytes(1, k, false) + 1;
    // Rows as long as the device dispatches (65,535 workgroups of 8 wide).
    let height = pixels.div_ceil(65_535 * 8);
    let (width, height) = (pixels.div_ceil(height) as u32, height as u32);
    let mut r = GpuRenderer::new(&ctx, Arc::new(scene(CLOUD, &[])), width, height).unwrap();
    let e = r.set_orders(Some(k)).unwrap_err().to_string();
    for part in [format!("K = {k}"), format!("{width} x {height}"), limit.to_string()] {
        assert!(e.contains(&part), "{e} should name {part}");
    }
    assert!(!r.has_orders());
    let e = r.set_orders(Some(volscope::limits::ORDER_MAX.end() + 1)).unwrap_err().to_string();
    assert!(e.contains("K = 65"), "{e}");
}

#[test]
#[ignore = "measurement: the order layers' size, read-back time and frame cost at 512x512 on this adapter"]
fn gpu_orders_cost_at_512() {
    // ms_cloud at 512x512; frames alternate orders off and
    // on in one process, best of 3 each (a shared machine: timings are noisy).
    let s = volscope::load_preset("ms_cloud", &[]).unwrap();
    // The viewer's K at 512x512 for a cloud without emission (worker_albedo.rs).
    let k = volscope::limits::ORDER_DEFAULT;
    let mut r = GpuRenderer::new(&gpu(), Arc::new(s), 512, 512).unwrap();
    let ms = |d: std::time::Duration| d.as_secs_f64() * 1e3;
    let (mut off, mut on, mut read) = (f64::INFINITY, f64::INFINITY, f64::INFINITY);
    for _ in 0..3 {
        r.set_orders(None).unwrap();
        off = off.min(ms(r.time_frame().unwrap().wall));
        r.set_orders(Some(k)).unwrap();
        on = on.min(ms(r.time_frame().unwrap().wall));
        let start = std::time::Instant::now();
        let o = r.orders().unwrap().unwrap();
        read = read.min(ms(start.elapsed()));
        assert_eq!(o.frames(), 1);
    }
    let mb = volscope::gpu::layer_bytes(512 * 512, k, false) as f64 / 1e6;
    eprintln!("K = {k}: {mb:.1} MB of layers; frame {off:.0} ms off, {on:.0} ms on; read-back {read:.0} ms");
}
