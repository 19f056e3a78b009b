//! Instant albedo edits in the worker: a volpath render's accumulation by
//! scattering order, kept as a base, shows the image at another albedo at once
//! (reweighted order by order) while frames at the new albedo render. A child
//! module of `worker`.
//!
//! How it works: a full job of a volpath scene, on either backend, keeps order
//! layers 0..=K beside its accumulation
//! ([`crate::backend::ProgressiveRenderer::set_orders`], K from
//! [`viewer_orders`]; on the GPU the layers are read back only when copied
//! here, see `src/gpu/orders.rs`). Its layers (and a copy of its plain accumulation, for the
//! denoiser's noise estimate) become the [`AlbedoBase`] at every doubling of its
//! frames ([`Worker::refresh_albedo_base`]: a newer job abandons the frame in
//! flight, which clears the accumulation) and when it ends whole
//! ([`Worker::keep_albedo_base`]), unless the base already holds the same scene
//! up to the albedo with more frames. When a new job's scene differs from the base's
//! only in how the same extinction splits into absorption and scattering
//! ([`albedo_free`] equal), [`Worker::reweighted_for`] makes the base's image at
//! the new albedo ([`crate::order_accumulator::OrderAccumulator::reweighted`],
//! a sum over the pixels' layers: milliseconds) and the job shows it, denoised
//! as the raw image would be (weighed by the base's per-pixel noise: the paths,
//! and so the noise, are the base's), until its own accumulation holds as many
//! frames as the base; a preview job (a drag) renders nothing more. The image
//! is exact to rounding where K covers every order of the render; orders above
//! K share a rest layer scaled as order K + 1, and the viewer's K keeps that
//! share small (the 1 %, measured in docs/volpath.md).

use super::Worker;
use crate::accumulator::Accumulator;
use crate::backend::{ImageSize, ProgressiveRenderer};
use crate::limits::ORDER_DEFAULT;
use crate::order_accumulator::{OrderAccumulator, medium_albedo};
use crate::output::RgbImage;
use crate::render_scene::RenderScene;
use crate::scene::{IntegratorKind, Rgb, Scene};
use glam::Vec3;
use std::sync::Arc;

/// The most bytes of order layers the viewer keeps per set (the renderer's and
/// the base's make two): K is lowered until the layers fit, so a large image
/// still gets instant albedo edits, only with fewer exact orders.
const ORDER_BYTES_CAP: usize = 512 << 20;
/// Below this K the rest layer holds too much of a cloud's light for the
/// reweighted image to be worth showing (docs/volpath.md has the shares).
const MIN_ORDERS: u32 = 8;

/// K of the order layers the viewer keeps at `size` for `scene`: the
/// library's default, lowered to fit [`ORDER_BYTES_CAP`]; `None` for a scene
/// that is not volpath, or an image too large for [`MIN_ORDERS`].
pub fn viewer_orders(scene: &Scene, size: ImageSize) -> Option<u32> {
    if scene.render.integrator != IntegratorKind::Volpath {
        return None;
    }
    let emission = scene.medium.emission.is_some();
    let pixels = size.pixels() as usize;
    (MIN_ORDERS..=ORDER_DEFAULT)
        .rev()
        .find(|k| pixels * OrderAccumulator::bytes_per_pixel(*k, emission) <= ORDER_BYTES_CAP)
}

/// `scene` as far as volpath's paths go: what a job renders
/// ([`Scene::render_part`]) with the coefficients given as their sum, sigma_t,
/// rounded to the renderer's f32: two scenes equal here differ at most in
/// their albedo.
pub fn albedo_free(scene: &Scene) -> Scene {
    let mut s = scene.render_part();
    let (sigma_t, _) = s.medium.extinction();
    s.medium.sigma_a = Rgb(sigma_t.0.map(|c| c as f32 as f64));
    s.medium.sigma_s = Rgb::grey(0.0);
    s
}

/// Order layers of an ended volpath job, to show other albedos at once.
pub(super) struct AlbedoBase {
    /// Its scene up to the albedo ([`albedo_free`]).
    key: Scene,
    size: ImageSize,
    orders: OrderAccumulator,
    /// Its plain accumulation (the same frames): the denoiser's noise estimate,
    /// shared with every job it is shown for (a drag makes one per step).
    accumulation: Arc<Accumulator>,
}

/// The image a job shows until its own accumulation catches up.
pub(super) struct Reweighted {
    /// The base's image at the job's albedo (raw).
    pub image: Arc<RgbImage>,
    /// The base's frames: the job shows its own image from this many on.
    pub frames: u32,
    /// The albedo the base was rendered at.
    pub from: Vec3,
    /// The base's accumulation, whose per-pixel noise weighs the denoiser.
    pub accumulation: Arc<Accumulator>,
}

impl Worker<'_> {
    /// Keeps the order layers of `renderer` (the full-size renderer of an ended
    /// `job_scene` job) as the base, unless the base holds the same scene up to
    /// the albedo with as many frames or more. A job ended by a newer one
    /// usually has none left: abandoning its frame in flight cleared its
    /// accumulation, layers included; [`Self::refresh_albedo_base`] copied them
    /// before.
    pub(super) fn keep_albedo_base(&mut self, renderer: &mut dyn ProgressiveRenderer, job_scene: &Scene) {
        self.store_albedo_base(renderer, job_scene, true);
    }

    /// After a full-size batch of a job of `job_scene`: at 2, 4, 8, ... frames
    /// (each doubling), copies `renderer`'s order layers and accumulation into
    /// the base, so that the base holds at least half of the frames whenever
    /// an edit abandons the frame in flight, for one copy of the layers
    /// (milliseconds to tens of them) per doubling.
    pub(super) fn refresh_albedo_base(&mut self, renderer: &mut dyn ProgressiveRenderer, job_scene: &Scene) {
        let frames = renderer.frames();
        if frames >= 2 && frames.is_power_of_two() {
            self.store_albedo_base(renderer, job_scene, false);
        }
    }

    /// The base from `renderer`'s layers, moved out (`take`) or copied, when
    /// they hold more frames than the base of the same scene up to the albedo.
    fn store_albedo_base(&mut self, renderer: &mut dyn ProgressiveRenderer, job_scene: &Scene, take: bool) {
        let size = renderer.size();
        // The layers hold the renderer's frames (both are cleared together).
        let frames = if renderer.has_orders() { renderer.frames() } else { 0 };
        if frames == 0 {
            return;
        }
        let key = albedo_free(job_scene);
        let better =
            self.albedo_base.as_ref().is_none_or(|b| b.key != key || b.size != size || b.orders.frames() < frames);
        if !better {
            return;
        }
        // Only the GPU's read-backs can fail: then no base (a lost device
        // surfaces at the next batch).
        let Ok(accumulation) = renderer.accumulator().map(|a| Arc::new(a.into_owned())) else {
            return;
        };
        let orders = if take { renderer.take_order_layers() } else { renderer.order_layers() };
        if let Ok(Some(orders)) = orders {
            self.albedo_base = Some(AlbedoBase { key, size, orders, accumulation });
        }
    }

    /// The base's image at `scene`'s albedo, when the base is the same scene up
    /// to the albedo at `size` (and its albedo can be reweighted: not 0).
    pub(super) fn reweighted_for(&self, job_scene: &Scene, scene: &RenderScene, size: ImageSize) -> Option<Reweighted> {
        let base = self.albedo_base.as_ref()?;
        if base.size != size || base.key != albedo_free(job_scene) {
            return None;
        }
        let (from, to) = (base.orders.albedo(), medium_albedo(&scene.medium));
        let image = match &self.threads {
            Some(t) => t.install(|| base.orders.reweighted(from, to)),
            None => base.orders.reweighted(from, to),
        }
        .ok()?;
        Some(Reweighted {
            image: Arc::new(image),
            frames: base.orders.frames(),
            from,
            accumulation: base.accumulation.clone(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scenes_that_differ_only_in_the_albedo_are_equal_without_it() {
        let mut a = Scene::default();
        a.render.integrator = IntegratorKind::Volpath;
        a.medium.set_extinction(Rgb::grey(4.0), Rgb::grey(0.99)).unwrap();
        let mut b = a.clone();
        b.medium.set_extinction(Rgb::grey(4.0), Rgb([0.5, 0.9, 0.999])).unwrap();
        assert_eq!(albedo_free(&a), albedo_free(&b), "only the split of sigma_t differs");
        b.medium.set_extinction(Rgb::grey(4.5), Rgb::grey(0.99)).unwrap();
        assert_ne!(albedo_free(&a), albedo_free(&b), "another extinction: other paths");
        let mut c = a.clone();
        c.medium.g = 0.5;
        assert_ne!(albedo_free(&a), albedo_free(&c), "another phase function: other paths");
        let mut d = a.clone();
        d.display.exposure = 2.0;
        assert_eq!(albedo_free(&a), albedo_free(&d), "display keys are not rendered");
    }

    #[test]
    fn the_viewer_keeps_fewer_orders_for_a_large_image_and_none_for_the_marcher() {
        let mut s = Scene::default();
        assert_eq!(viewer_orders(&s, ImageSize::new(512, 512)), None, "the ray marcher has no orders");
        s.render.integrator = IntegratorKind::Volpath;
        assert_eq!(viewer_orders(&s, ImageSize::new(512, 512)), Some(ORDER_DEFAULT));
        let k = viewer_orders(&s, ImageSize::new(1920, 1080)).unwrap();
        assert!((MIN_ORDERS..ORDER_DEFAULT).contains(&k), "{k}");
        assert!(1920 * 1080 * OrderAccumulator::bytes_per_pixel(k, false) <= ORDER_BYTES_CAP);
        assert_eq!(viewer_orders(&s, ImageSize::new(8192, 8192)), None, "too large for useful layers");
    }
}
