//! Accumulation by scattering order and reweighting to another albedo
//! (`volscope::order_accumulator`), against the plain accumulation and fresh
//! renders at the new albedo.
//!
//! Albedos here are dyadic fractions at a sigma_t that is one too (sigma_t 4,
//! albedo 255/256 or 15/16), so that f32(sigma_a) + f32(sigma_s) is the same
//! sigma_t at every albedo: the paths (which read only sigma_t and g) are then
//! the same bit for bit, and a reweighted render can be held to a fresh one
//! with the same seed to rounding.

use crate::common::orders::{CLOUD, EMISSIVE, blocks_agree, max_rel_diff};
use crate::common::scene;
use glam::Vec3;
use std::sync::Arc;
use volscope::RenderScene;
use volscope::accumulator::Accumulator;
use volscope::backend::cpu::CpuRenderer;
use volscope::backend::render_frames;
use volscope::integrator::orders::Contribution;
use volscope::order_accumulator::{OrderAccumulator, OrderError, medium_albedo};
use volscope::output::RgbImage;

/// `frames` frames of `scene` with order layers 0..=`k`: (plain, layers).
fn render_orders(scene: RenderScene, size: u32, frames: u32, k: u32) -> (Accumulator, OrderAccumulator) {
    let mut r = CpuRenderer::new(Arc::new(scene), size, size);
    r.set_orders(Some(k)).unwrap();
    render_frames(&mut r, frames, |_| {}).unwrap();
    let orders = r.orders().expect("a volpath scene has order layers").clone();
    (r.accumulation().clone(), orders)
}

fn plain(scene: RenderScene, size: u32, frames: u32) -> Accumulator {
    let mut r = CpuRenderer::new(Arc::new(scene), size, size);
    render_frames(&mut r, frames, |_| {}).unwrap();
    r.accumulation().clone()
}

fn albedo_of(s: &RenderScene) -> Vec3 {
    medium_albedo(&s.medium)
}

#[test]
fn order_layers_sum_to_the_plain_accumulation() {
    // K = 4 below max_bounces = 16: the rest layer holds orders 5..=16.
    // Tolerance: a plain sample is the f32 sum of its path's contributions, the
    // layers add each contribution in f64, so they differ by the f32 rounding
    // of that sum (tens of additions, ~1e-6 relative), and emission by the
    // rounding of sigma_a against sigma_t (1 - albedo); 1e-5 relative covers
    // both, while a contribution missing from the layers is far larger.
    for (name, text, k) in [("cloud", CLOUD, 4), ("emissive", EMISSIVE, 4), ("cloud K=64", CLOUD, 64)] {
        let s = scene(text, &["render.max_bounces=16"]);
        let a = albedo_of(&s);
        let (acc, orders) = render_orders(s, 16, 4, k);
        assert_eq!(orders.frames(), acc.frames());
        let sum = orders.reweighted(a, a).unwrap();
        let d = max_rel_diff(&sum, &acc.mean(), 1e-4);
        assert!(d < 1e-5, "{name}: layers differ from the plain image by {d:e} relative");
        let mean = |i: &RgbImage| i.pixels.iter().map(|p| p.element_sum() as f64).sum::<f64>();
        assert!(mean(&sum) > 0.0, "{name}: a black image proves nothing");
    }
}

/// Renders `text` at its albedo with layers 0..=K (K = max_bounces: exact),
/// reweights to `albedo_to` (set by `--set medium.albedo`, sigma_t kept), and
/// compares with fresh renders at that albedo: the same seed (the same paths:
/// equal to rounding) and another seed (within 4 standard errors per 8x8 block
/// and in the mean).
fn reweighting_matches_fresh_renders(name: &str, text: &str, albedo_to: &str, size: u32, frames: u32) {
    let from = scene(text, &[]);
    let k = from.settings.max_bounces;
    let a = albedo_of(&from);
    let (_, orders) = render_orders(from, size, frames, k);
    let to = |seed: &str| scene(text, &[&format!("medium.albedo={albedo_to}"), &format!("render.seed={seed}")]);
    let a_to = albedo_of(&to("0"));
    let reweighted = orders.reweighted(a, a_to).unwrap();

    let same_seed = plain(to("0"), size, frames);
    // f32 products of per-collision weights against one f64 power: ~1e-7 per
    // collision over up to 64 bounces and their null collisions.
    let d = max_rel_diff(&reweighted, &same_seed.mean(), 1e-3);
    assert!(d < 1e-3, "{name}: reweighted differs from the same paths at albedo {albedo_to} by {d:e}");

    // The reweighted image follows the same-seed render's paths, so its noise
    // is that render's; the fresh one is independent. 4 standard errors of the
    // difference: a false alarm once in 16,000 blocks for Gaussian errors.
    let other = plain(to("1"), size, frames);
    let label = format!("{name} -> {albedo_to}: reweighted vs fresh");
    blocks_agree(&label, (&reweighted, &same_seed.std_error()), (&other.mean(), &other.std_error()));
}

#[test]
fn reweighting_a_cloud_matches_fresh_renders_at_the_new_albedo() {
    // Down (255/256 -> 15/16) and up (-> 1).
    for to in ["0.9375", "1.0"] {
        reweighting_matches_fresh_renders("cloud", CLOUD, to, 48, 16);
    }
}

#[test]
fn reweighting_emission_matches_fresh_renders_at_the_new_albedo() {
    // 1/4 -> 1/2, and from albedo 1, whose render emits nothing, to 1/4.
    reweighting_matches_fresh_renders("emissive", EMISSIVE, "0.5", 32, 32);
    let white = EMISSIVE.replace("albedo = 0.25", "albedo = 1.0");
    reweighting_matches_fresh_renders("emissive at albedo 1", &white, "0.25", 32, 32);
}

#[test]
fn the_white_furnace_reweighted_to_albedo_1_stays_1() {
    // K = 16, far below the bounces allowed (no path is cut short, so no
    // shadow ray estimates the environment): the rest layer is reweighted by 1^17 = 1.
    // tests/render/volpath.rs's furnace (sigma_a 0, sigma_s 4), given again by
    // its albedo through --set: sigma_t 4 kept.
    let s = scene(crate::volpath::FURNACE_SPHERE, &["medium.albedo=1.0"]);
    assert_eq!(albedo_of(&s), Vec3::ONE);
    let (_, orders) = render_orders(s, 16, 32, 16);
    let image = orders.reweighted(Vec3::ONE, Vec3::ONE).unwrap();
    for p in &image.pixels {
        // A furnace sample is beta * 1 with beta = 1 but for the f32 rounding of
        // each collision's weight (sigma_s / (sigma_bar P_s), ~1e-7) over the
        // path: 1e-4 leaves room for a thousand collisions.
        assert!((*p - 1.0).abs().max_element() < 1e-4, "{p}");
    }
    // Its orders: the camera rays that miss are order 0; the rest add up to 1.
    let order0 = orders.layer(Contribution::Light, 0);
    assert!(order0.pixels.iter().any(|p| p.x < 0.99), "some light must have scattered");
}

#[test]
fn bad_orders_and_albedos_are_refused() {
    let mut r = CpuRenderer::new(Arc::new(scene(CLOUD, &[])), 8, 8);
    let k = volscope::limits::ORDER_MAX.end() + 1;
    let e = r.set_orders(Some(k)).unwrap_err();
    assert_eq!(e, OrderError::MaxOrder { max_order: k });
    assert!(r.orders().is_none());
    // A ray-marched scene has no orders (asked for, none kept).
    let mut m = CpuRenderer::new(Arc::new(scene(CLOUD, &["render.integrator=ray_march"])), 8, 8);
    m.set_orders(Some(4)).unwrap();
    assert!(m.orders().is_none());
    // A render at albedo 0 cannot be reweighted: volpath absorbs there.
    let (_, orders) = render_orders(scene(CLOUD, &["medium.albedo=0", "render.max_bounces=2"]), 8, 1, 2);
    let e = orders.reweighted(Vec3::ZERO, Vec3::splat(0.5)).unwrap_err().to_string();
    assert!(e.contains("albedo_from") && e.contains("absorbs"), "{e}");
    let e = orders.reweighted(Vec3::splat(0.5), Vec3::splat(1.01)).unwrap_err().to_string();
    assert!(e.contains("albedo_to") && e.contains("[0, 1]"), "{e}");
}

#[test]
fn a_scene_of_sigma_t_and_albedo_renders_as_its_sigma_a_and_sigma_s() {
    // Not dyadic: the split goes through f64 rounding.
    let ab = "[medium]\nsigma_a = 0.3\nsigma_s = [0.9, 0.7, 0.2]\ndensity = { kind = \"noise\" }\n";
    let (t, albedo) =
        volscope::scene::extinction_of(volscope::scene::Rgb::grey(0.3), volscope::scene::Rgb([0.9, 0.7, 0.2]));
    let ta = format!("[medium]\nsigma_t = {:?}\nalbedo = {:?}\ndensity = {{ kind = \"noise\" }}\n", t.0, albedo.0);
    for integrator in ["volpath", "ray_march"] {
        let o = [format!("render.integrator={integrator}")];
        let o: Vec<&str> = o.iter().map(String::as_str).collect();
        let (x, y) = (scene(ab, &o), scene(&ta, &o));
        let ulps = |a: Vec3, b: Vec3| (0..3).map(|c| a[c].to_bits().abs_diff(b[c].to_bits())).max().unwrap_or(0);
        assert!(ulps(x.medium.sigma_a, y.medium.sigma_a) <= 1 && ulps(x.medium.sigma_s, y.medium.sigma_s) <= 1);
        let (ix, iy) = (plain(x, 12, 2).mean(), plain(y, 12, 2).mean());
        let worst = ix.pixels.iter().zip(&iy.pixels).map(|(a, b)| ulps(*a, *b)).max().unwrap_or(0);
        assert!(worst <= 1, "{integrator}: images differ by {worst} ulps");
    }
}

#[test]
#[ignore = "measurement (minutes): the share of ms_cloud's light above K, for the table in docs/volpath.md"]
fn share_of_ms_cloud_light_above_k() {
    let frames = std::env::var("ORDER_FRAMES").ok().and_then(|f| f.parse().ok()).unwrap_or(64);
    let s = volscope::load_preset("ms_cloud", &[]).unwrap();
    let start = std::time::Instant::now();
    let (_, orders) = render_orders(s, 128, frames, 64);
    eprintln!("ms_cloud 128x128, {frames} frames, {:.1} s", start.elapsed().as_secs_f64());
    for k in [0, 1, 2, 4, 8, 16, 32, 64] {
        eprintln!("K = {k}: {:.3} % of the light above K", 100.0 * orders.share_above(k));
    }
}

#[test]
fn order_layers_follow_the_renderer_s_frames_and_scenes() {
    use volscope::backend::ProgressiveRenderer;
    let cloud = Arc::new(scene(CLOUD, &["render.max_bounces=4"]));
    let mut r = CpuRenderer::new(cloud.clone(), 8, 8);
    assert!(r.orders().is_none(), "off by default");
    r.set_orders(Some(4)).unwrap();
    render_frames(&mut r, 2, |_| {}).unwrap();
    assert_eq!(r.orders().map(OrderAccumulator::frames), Some(2));
    // Taken out with its frames; the renderer starts both accumulations afresh.
    let taken = r.take_orders().unwrap();
    assert_eq!((taken.frames(), r.frames(), r.orders().map(OrderAccumulator::frames)), (2, 0, Some(0)));
    render_frames(&mut r, 1, |_| {}).unwrap();
    r.clear().unwrap();
    assert_eq!(r.orders().map(OrderAccumulator::frames), Some(0));
    // A ray-marched scene has none; K stays asked for, and a volpath scene
    // gets fresh layers at its albedo.
    r.set_scene(Arc::new(scene(CLOUD, &["render.integrator=ray_march"]))).unwrap();
    assert!(r.orders().is_none());
    r.set_scene(Arc::new(scene(CLOUD, &["medium.albedo=0.5"]))).unwrap();
    assert_eq!(r.orders().map(OrderAccumulator::albedo), Some(Vec3::splat(0.5)));
    r.set_orders(None).unwrap();
    assert!(r.orders().is_none());
}

#[test]
#[ignore = "measurement: how long reweighting a 512x512 image with the default K takes"]
fn reweighting_time_at_512() {
    let k = volscope::limits::ORDER_DEFAULT;
    for emission in [false, true] {
        let orders = OrderAccumulator::new(512, 512, k, emission, Vec3::splat(0.9975)).unwrap();
        let mut best = f64::INFINITY;
        for _ in 0..5 {
            let start = std::time::Instant::now();
            let image = orders.reweighted(Vec3::splat(0.9975), Vec3::splat(0.99)).unwrap();
            best = best.min(start.elapsed().as_secs_f64() * 1e3);
            assert_eq!(image.pixels.len(), 512 * 512);
        }
        eprintln!("512x512, K = {k}, emission {emission}: reweighted in {best:.1} ms (best of 5)");
    }
}
