//! Lesson 13, orders of scattering and denoising. One CPU render of the cloud
//! kept by scattering order ([`crate::order_accumulator`]) shows what each
//! order adds: the light that scattered once, twice, and three times or more;
//! and the denoiser turns the same render's noisy mean into a clean image.
//!
//! How it works: [`render_orders`] renders the running scene on the CPU with
//! order layers 0, 1, 2 and the rest (K = 2, so the rest layer is exactly
//! orders 3+). The check renders it at [`CHECK_SIZE_PX`] for [`CHECK_FRAMES`]
//! frames and passes when the layers add up to the plain image (within
//! [`SUM_TOLERANCE`]) and orders 3+ carry more than [`MIN_HIGH_SHARE`] of the
//! scattered light over the cloud; it also reports the denoiser's shift of the
//! mean over the cloud. `--figures` writes the order images and a
//! raw | denoised split of one render ([`figure_images`]).

use super::{CheckInput, CheckResult, Lesson, LessonImages, max_relative_difference, mean_over, no_plots};
use crate::accumulator::Accumulator;
use crate::backend::cpu::CpuRenderer;
use crate::denoise::{DenoiseSettings, denoise, settings_for};
use crate::integrator::orders::Contribution;
use crate::order_accumulator::OrderAccumulator;
use crate::output::RgbImage;
use crate::render_scene::RenderScene;
use crate::scene::IntegratorKind;
use glam::Vec3;
use std::sync::Arc;

/// K of the lesson's renders: layers for orders 0, 1 and 2, and the rest
/// layer (index 3) holds exactly orders 3 and above.
const MAX_ORDER: u32 = 2;
/// The check's image side in pixels: small, so it runs in about a second on the CPU.
const CHECK_SIZE_PX: u32 = 32;
/// The check's frames (samples per pixel).
const CHECK_FRAMES: u32 = 8;
/// How far (relative, per channel) the layers' sum may differ from the plain
/// image: both are f64 sums of the same f32 contributions, added in another
/// order (per contribution against per sample), so only f32 rounding of the
/// means is left (~1e-7); 1e-4 leaves room and still catches a lost order.
const SUM_TOLERANCE: f32 = 1e-4;
/// Below this radiance a pixel's channel is not compared (black in both).
const SUM_FLOOR: f32 = 1e-6;
/// The least share of the scattered light over the cloud that orders 3+ must
/// carry for the lesson's point (most of a bright cloud's light has scattered
/// many times). Measured at 32x32, 8 spp: the lesson's cloud gives 0.68; at albedo
/// 0.5 (sigma_a = sigma_s = 2) the share falls to 0.16 and the check fails.
const MIN_HIGH_SHARE: f64 = 0.5;

/// The lesson.
pub const LESSON: Lesson = Lesson {
    number: 13,
    title: "Orders of scattering, and denoising",
    text: "Sort volpath's light by how many times it scattered before it reached the eye: order 0 is \
           the sky seen straight through, order 1 what single scattering gives, order 2 the light that \
           bounced twice, and so on. In a bright cloud (albedo 0.9975) the high orders carry most of the \
           light, which is why single scattering alone looks dark and hard.\n\n\
           The albedo a enters an order-k path only as a^k: kept by order, one render gives the image at \
           any other albedo at once, each order scaled by (a'/a)^k. Lowering the albedo takes away the high \
           orders first.\n\n\
           Many bounces mean noisy pixels. The denoiser averages each pixel with neighbours that agree \
           with it within their standard errors, and leaves real edges alone; the accumulation itself \
           stays raw and unbiased.",
    formula: "L = Σ_k L_k,  L_k ∝ a^k\nL(a') = Σ_k (a'/a)^k L_k",
    what_to_try: &[
        "In the Medium panel, choose \"extinction, albedo\" and drag the albedo: the image follows at once, \
         reweighted by order, then the new render takes over.",
        "Lower the albedo to 0.5: the cloud darkens and the check fails, orders 3+ no longer carry most of \
         the light.",
        "Set max bounces to 2 (Integrator, under show all controls): orders 3+ are gone, the cloud \
         turns dark and hard, and the check fails.",
        "In Denoise, tick \"split: raw | denoised\": raw noise on the left, the filtered image on the right.",
        "Turn denoising off and on while the frames accumulate: the filter matters most at few frames.",
    ],
    preset: "ms_cloud",
    // sigma_s 3.99 rather than 4: sigma_t = 4 and albedo = 0.9975 exactly,
    // which the albedo slider (four decimals) shows as it is; ms_cloud's
    // 4.01 and 0.99751 would be rounded, and so edited, by merely showing it.
    overrides: &["medium.sigma_s=3.99"],
    probe_at: None,
    check,
    reads_accumulation: false,
    controls: &["medium.albedo", "denoise.enabled"],
    compare: None,
    figure_pair: None,
    plots: no_plots,
    images: Some(LessonImages {
        names: &[
            ("order1", "light scattered exactly once (order 1) of one CPU render kept by order"),
            ("order2", "light scattered exactly twice (order 2) of the same render"),
            ("order3plus", "light scattered three times or more (orders 3+, the rest layer at K = 2)"),
            ("raw_denoised", "the same render's mean raw (left half) and denoised (right half), as the split shows"),
        ],
        render: figure_images,
    }),
};

/// A CPU render of a scene kept by order: the plain accumulation and the
/// order layers (K = [`MAX_ORDER`]).
pub struct OrderRender {
    /// The plain accumulation.
    pub plain: Accumulator,
    /// The same frames by order.
    pub orders: OrderAccumulator,
}

impl OrderRender {
    /// The image of layer `index` (order, or the rest at K + 1): light plus
    /// emission with its (1 - albedo) factor.
    pub fn order_image(&self, index: usize) -> RgbImage {
        let mut light = self.orders.layer(Contribution::Light, index);
        if self.orders.has_emission() {
            let emit = Vec3::ONE - self.orders.albedo();
            let e = self.orders.layer(Contribution::Emission, index);
            light.pixels.iter_mut().zip(&e.pixels).for_each(|(l, e)| *l += emit * *e);
        }
        light
    }
}

/// Renders `scene` at `size_px` x `size_px` for `frames` frames on the CPU
/// with order layers; `None` for a scene that keeps none (the ray marcher).
pub fn render_orders(scene: &RenderScene, size_px: u32, frames: u32) -> Option<OrderRender> {
    let mut r = CpuRenderer::new(Arc::new(scene.clone()), size_px, size_px);
    r.set_orders(Some(MAX_ORDER)).ok()?;
    for _ in 0..frames {
        r.render_frame(&|| false)?;
    }
    let plain = r.accumulation().clone();
    Some(OrderRender { plain, orders: r.take_orders()? })
}

/// The denoise settings of `scene`'s `[denoise]`, or the defaults.
fn denoise_settings(scene: &RenderScene) -> DenoiseSettings {
    settings_for(&scene.scene).unwrap_or_default()
}

/// Orders 1, 2, 3+ and the raw | denoised split of one render (black images
/// for a scene without order layers).
fn figure_images(scene: &RenderScene, size_px: u32, frames: u32) -> Vec<RgbImage> {
    let Some(r) = render_orders(scene, size_px, frames) else {
        let black =
            RgbImage { width: size_px, height: size_px, pixels: vec![Vec3::ZERO; (size_px * size_px) as usize] };
        return vec![black; 4];
    };
    let raw = r.plain.mean();
    let denoised = denoise(&r.plain, &denoise_settings(scene));
    let half = raw.width / 2;
    let pixels = raw
        .pixels
        .iter()
        .zip(&denoised.pixels)
        .enumerate()
        .map(|(i, (a, b))| if (i as u32 % raw.width) < half { *a } else { *b })
        .collect();
    let split = RgbImage { width: raw.width, height: raw.height, pixels };
    vec![r.order_image(1), r.order_image(2), r.order_image(MAX_ORDER as usize + 1), split]
}

/// The layers add up to the plain image and orders 3+ carry most of the
/// scattered light over the cloud; reports the shares and the denoiser's shift.
fn check(i: &CheckInput<'_>) -> Option<CheckResult> {
    let s = i.scene;
    if s.settings.integrator != IntegratorKind::Volpath {
        return Some(CheckResult::new(false, "only volpath keeps its light by order: choose volpath"));
    }
    let Some(r) = render_orders(s, CHECK_SIZE_PX, CHECK_FRAMES) else {
        return Some(CheckResult::new(false, "the CPU render kept no order layers"));
    };
    let layers: Vec<RgbImage> = (0..=MAX_ORDER as usize + 1).map(|k| r.order_image(k)).collect();
    let plain = r.plain.mean();
    let mut sum = layers[0].clone();
    for l in &layers[1..] {
        sum.pixels.iter_mut().zip(&l.pixels).for_each(|(s, v)| *s += *v);
    }
    let worst = max_relative_difference(&sum, &plain, SUM_FLOOR)?;
    let cloud = super::volume_pixels(s, CHECK_SIZE_PX, CHECK_SIZE_PX);
    let by_order: Vec<f64> = layers.iter().map(|l| mean_over(l, &cloud)).collect();
    let scattered: f64 = by_order[1..].iter().sum();
    if cloud.is_empty() || scattered <= 0.0 {
        return Some(CheckResult::new(false, "no pixel sees scattered light from the cloud"));
    }
    let share = |k: usize| by_order[k] / scattered;
    let raw_mean = mean_over(&plain, &cloud);
    let denoised_mean = mean_over(&denoise(&r.plain, &denoise_settings(s)), &cloud);
    let shift = if raw_mean > 0.0 { denoised_mean / raw_mean - 1.0 } else { 0.0 };
    let high = share(3);
    Some(CheckResult::new(
        worst <= SUM_TOLERANCE && high > MIN_HIGH_SHARE,
        format!(
            "{CHECK_SIZE_PX}x{CHECK_SIZE_PX}, {CHECK_FRAMES} frames: of the scattered light over the cloud, order 1 \
             carries {:.1} %, order 2 {:.1} %, orders 3+ {:.1} % (passes above {:.0} %); the layers add up to the \
             plain image within {worst:.1e} (passes within {SUM_TOLERANCE:.0e}); denoising moves the cloud's mean \
             by {:+.2} %",
            100.0 * share(1),
            100.0 * share(2),
            100.0 * high,
            100.0 * MIN_HIGH_SHARE,
            100.0 * shift
        ),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::AssetSource;

    fn built(overrides: &[&str]) -> RenderScene {
        let o: Vec<String> = LESSON.overrides.iter().chain(overrides).map(|s| s.to_string()).collect();
        let scene = crate::SceneSource::preset(LESSON.preset).describe(&o).unwrap();
        RenderScene::build(&scene, &AssetSource::Embedded).unwrap()
    }

    fn run(scene: &RenderScene) -> CheckResult {
        let input = CheckInput { scene, mean: None, frames: 0, probe: None, image_size: (48, 48) };
        let r = check(&input).unwrap();
        eprintln!("{}", r.text);
        r
    }

    #[test]
    fn the_check_passes_on_the_bright_cloud_and_fails_at_albedo_one_half() {
        assert!(run(&built(&[])).pass);
        let dark = run(&built(&["medium.sigma_a=2", "medium.sigma_s=2"]));
        assert!(!dark.pass && dark.text.contains("orders 3+"), "{}", dark.text);
    }

    #[test]
    fn the_ray_marcher_fails_the_check() {
        let r = run(&built(&["render.integrator=\"ray_march\""]));
        assert!(!r.pass && r.text.contains("volpath"), "{}", r.text);
    }

    #[test]
    fn the_figure_images_are_the_order_layers_and_the_split() {
        let scene = built(&[]);
        let images = figure_images(&scene, 16, 4);
        assert_eq!(images.len(), LESSON.images.map_or(0, |i| i.names.len()));
        let r = render_orders(&scene, 16, 4).unwrap();
        assert_eq!(images[0], r.order_image(1), "same seed, same render");
        let (raw, split) = (r.plain.mean(), &images[3]);
        assert_eq!(split.pixels[0], raw.pixels[0], "the left half is raw");
        let denoised = denoise(&r.plain, &DenoiseSettings::default());
        assert_eq!(split.pixels[15], denoised.pixels[15], "the right half is denoised");
        let total: f64 = images[..3].iter().map(|i| mean_over(i, &(0..256).collect::<Vec<_>>())).sum();
        assert!(total > 0.0, "the cloud scatters light");
    }
}
