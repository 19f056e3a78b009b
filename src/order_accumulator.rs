//! Progressive accumulation by scattering order, and the image at another
//! albedo from it, at once.
//!
//! How it works: volpath's paths depend on sigma_t and g, not on how sigma_t
//! splits into absorption and scattering (real collisions scatter carrying the
//! albedo in the throughput; roulette reads the albedo-free throughput: see
//! [`crate::integrator::volpath`]). A contribution at scattering order k is
//! albedo^k (per channel) times a value free of the albedo; emission is
//! albedo^k (1 - albedo) times one. So per pixel this keeps f64 sums of the
//! contributions (from [`crate::integrator::orders::OrderSink`]) for each order
//! 0..=K and one "rest" layer for the orders above K, for light and, where the
//! medium emits, for emission reported without its (1 - albedo) factor. The
//! image at albedo a' of a render at albedo a is then, per channel with r = a'/a,
//!
//!   sum_k r^k L_k + (1 - a') sum_k r^k E_k, with r^(K+1) for the rest layers.
//!
//! That is exact (to rounding) when K covers every order (`render.max_bounces`
//! <= K). Otherwise the rest is an approximation: its orders K+1, K+2, ... all
//! get the factor r^(K+1), too large for a' < a and too small for a' > a;
//! [`OrderAccumulator::rest_share`] says how much of the image that touches, and
//! the caller flags it (the issue asks for K with a rest under 1 % of the
//! light: [`crate::limits::ORDER_DEFAULT`]).
//!
//! A render at albedo 0 (in any channel) cannot be reweighted: volpath absorbs
//! at every real collision of a medium that does not scatter, and a channel of
//! albedo 0 carries nothing past order 0, so there is nothing to scale up.
//!
//! Memory: 24 bytes (an f64 RGB sum) per layer and pixel, K + 2 layers for light
//! and K + 2 more for emission: [`OrderAccumulator::bytes_per_pixel`]. The sums
//! are f64 for the reason [`crate::accumulator`] gives (f32 sums drift after
//! ~1e4 frames), and so that the layers add up to the plain accumulation to f64
//! rounding of the same f32 samples. There are no sums of squares: the
//! reweighted image's noise is that of a fresh render at a' (same paths).

use crate::integrator::orders::{Contribution, OrderSink};
use crate::limits::{ORDER_MAX, ORDER_MAX_BYTES};
use crate::medium::Medium;
use crate::output::RgbImage;
use glam::{DVec3, Vec3};
use rayon::prelude::*;

/// Why order layers cannot be made or reweighted.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum OrderError {
    /// K outside [`ORDER_MAX`].
    #[error(
        "orders: K = {max_order} is outside [{lo}, {hi}] (each order is a layer of 24 bytes a pixel per kind; \
         orders above K share the rest layer)",
        lo = ORDER_MAX.start(),
        hi = ORDER_MAX.end()
    )]
    MaxOrder {
        /// The K asked for.
        max_order: u32,
    },
    /// The layers would need more than [`ORDER_MAX_BYTES`].
    #[error(
        "orders: K = {max_order} at {width}x{height} needs {bytes} bytes of layers, over the {max} accepted: \
         lower K or the resolution",
        max = ORDER_MAX_BYTES
    )]
    TooLarge {
        /// The K asked for.
        max_order: u32,
        /// Image width in pixels.
        width: u32,
        /// Image height in pixels.
        height: u32,
        /// What the layers would take.
        bytes: usize,
    },
    /// An albedo outside [0, 1] or not finite.
    #[error("{which} = {albedo:?}: an albedo must be in [0, 1] in every channel")]
    Albedo {
        /// `albedo_from` or `albedo_to`.
        which: &'static str,
        /// The value given.
        albedo: [f32; 3],
    },
    /// A render at albedo 0 has no scattered light to scale.
    #[error(
        "albedo_from = {albedo:?}: channel {channel} is 0, and a render at albedo 0 cannot be reweighted \
         (volpath absorbs at every real collision there: no path carries light past order 0)"
    )]
    ZeroAlbedo {
        /// The render's albedo.
        albedo: [f32; 3],
        /// The first channel at 0 (0 = red).
        channel: usize,
    },
}

/// The albedo sigma_s / sigma_t of `medium` per channel; 1 in a channel with
/// sigma_t = 0, which has no medium and so nothing past order 0 to reweight.
pub fn medium_albedo(medium: &Medium) -> Vec3 {
    Vec3::select(medium.sigma_t.cmpgt(Vec3::ZERO), medium.sigma_s / medium.sigma_t, Vec3::ONE)
}

/// Per-pixel sums of volpath's contributions by scattering order; see the
/// module doc.
#[derive(Clone, Debug)]
pub struct OrderAccumulator {
    width: u32,
    height: u32,
    max_order: u32,
    emission: bool,
    albedo: Vec3,
    /// Per pixel: light orders 0..=K, light rest, then (with `emission`)
    /// emission orders 0..=K, emission rest.
    sums: Vec<DVec3>,
    frames: u32,
}

/// Where a pixel's layers lie in a row of [`OrderAccumulator::rows_mut`].
#[derive(Clone, Copy, Debug)]
pub struct OrderLayout {
    per_pixel: usize,
    per_kind: usize,
}

impl OrderLayout {
    /// The sink of pixel `x` of `row`.
    pub fn pixel(self, row: &mut [DVec3], x: u32) -> PixelOrders<'_> {
        let start = x as usize * self.per_pixel;
        PixelOrders { layers: &mut row[start..start + self.per_pixel], per_kind: self.per_kind }
    }
}

/// One pixel's layers as the [`OrderSink`] of its sample.
pub struct PixelOrders<'a> {
    /// K + 2 light layers, then K + 2 emission layers or none.
    layers: &'a mut [DVec3],
    /// K + 2.
    per_kind: usize,
}

impl OrderSink for PixelOrders<'_> {
    #[inline]
    fn add(&mut self, order: u32, kind: Contribution, value: Vec3) {
        // Orders above K (index K + 1 = per_kind - 1) go to the rest layer.
        let i = (order as usize).min(self.per_kind - 1);
        let i = match kind {
            Contribution::Light => i,
            Contribution::Emission => self.per_kind + i,
        };
        // Emission into a render without emission layers cannot happen (the
        // renderer makes them when the medium emits); drop it rather than panic.
        if let Some(s) = self.layers.get_mut(i) {
            *s += value.as_dvec3();
        }
    }
}

impl OrderAccumulator {
    /// Bytes of layers per pixel at K = `max_order`, with emission layers or not.
    pub fn bytes_per_pixel(max_order: u32, emission: bool) -> usize {
        (max_order as usize + 2) * (1 + emission as usize) * std::mem::size_of::<DVec3>()
    }

    /// Empty layers for orders 0..=`max_order` (K) and the rest, for a render of
    /// a medium of albedo `albedo` ([`medium_albedo`]), with emission layers if
    /// `emission`. K must be in [`ORDER_MAX`] and the layers fit [`ORDER_MAX_BYTES`].
    pub fn new(width: u32, height: u32, max_order: u32, emission: bool, albedo: Vec3) -> Result<Self, OrderError> {
        if !ORDER_MAX.contains(&max_order) {
            return Err(OrderError::MaxOrder { max_order });
        }
        let bytes = (width as usize * height as usize).saturating_mul(Self::bytes_per_pixel(max_order, emission));
        if bytes > ORDER_MAX_BYTES {
            return Err(OrderError::TooLarge { max_order, width, height, bytes });
        }
        let n = bytes / std::mem::size_of::<DVec3>();
        Ok(Self { width, height, max_order, emission, albedo, sums: vec![DVec3::ZERO; n], frames: 0 })
    }

    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// K: orders 0..=K have a layer each, higher ones share the rest layer.
    pub fn max_order(&self) -> u32 {
        self.max_order
    }

    /// Layers per kind: K + 2 (orders 0..=K, then the rest at index K + 1).
    pub fn layers(&self) -> usize {
        self.max_order as usize + 2
    }

    /// The medium emits: emission layers are kept.
    pub fn has_emission(&self) -> bool {
        self.emission
    }

    /// The albedo of the medium the layers were rendered with.
    pub fn albedo(&self) -> Vec3 {
        self.albedo
    }

    /// Frames added so far (samples per pixel).
    pub fn frames(&self) -> u32 {
        self.frames
    }

    /// Forgets every frame, for a render at `albedo` next.
    pub fn clear(&mut self, albedo: Vec3) {
        self.sums.fill(DVec3::ZERO);
        self.albedo = albedo;
        self.frames = 0;
    }

    /// Replaces the sums by those of a render of `frames` frames whose layer
    /// `layer` (light orders 0..=K, the light rest, then the emission layers
    /// likewise) of pixel `pixel` (row-major) sums to `sum(pixel, layer)`: how
    /// layers summed elsewhere come in (the GPU's,
    /// [`crate::gpu::GpuRenderer::orders`]).
    pub fn set_sums(&mut self, frames: u32, sum: impl Fn(usize, usize) -> DVec3 + Sync) {
        let n = self.per_pixel();
        self.sums.par_chunks_mut(n.max(1)).enumerate().for_each(|(pixel, layers)| {
            for (layer, s) in layers.iter_mut().enumerate() {
                *s = sum(pixel, layer);
            }
        });
        self.frames = frames;
    }

    /// Rows of layers for parallel writers, one slice per image row, with the
    /// layout that splits a row into pixels ([`OrderLayout::pixel`]); call
    /// [`Self::finish_frame`] after.
    pub fn rows_mut(&mut self) -> (OrderLayout, impl IndexedParallelIterator<Item = &mut [DVec3]>) {
        let layout = OrderLayout { per_pixel: self.per_pixel(), per_kind: self.layers() };
        let row = self.width as usize * layout.per_pixel;
        (layout, self.sums.par_chunks_mut(row.max(1)))
    }

    /// Counts one more frame after its samples were added through [`Self::rows_mut`].
    pub fn finish_frame(&mut self) {
        self.frames += 1;
    }

    fn per_pixel(&self) -> usize {
        self.layers() * (1 + self.emission as usize)
    }

    /// The mean of one layer: `index` 0..=K is that order, K + 1 the rest.
    /// Emission layers hold emission without its (1 - albedo) factor; a render
    /// without emission has black ones.
    pub fn layer(&self, kind: Contribution, index: usize) -> RgbImage {
        let index = index.min(self.layers() - 1);
        let offset = match (kind, self.emission) {
            (Contribution::Light, _) => Some(index),
            (Contribution::Emission, true) => Some(self.layers() + index),
            (Contribution::Emission, false) => None,
        };
        let inv = self.inv_frames();
        let n = self.per_pixel();
        let pixels = match offset {
            Some(o) => self.sums.chunks(n).map(|p| (p[o] * inv).as_vec3()).collect(),
            None => vec![Vec3::ZERO; self.width as usize * self.height as usize],
        };
        RgbImage { width: self.width, height: self.height, pixels }
    }

    fn inv_frames(&self) -> f64 {
        if self.frames == 0 { 0.0 } else { 1.0 / self.frames as f64 }
    }

    /// Per-layer weights (light then emission) for the image at `albedo_to` of
    /// layers rendered at `albedo_from`, checked.
    fn weights(&self, albedo_from: Vec3, albedo_to: Vec3) -> Result<Vec<DVec3>, OrderError> {
        for (which, a) in [("albedo_from", albedo_from), ("albedo_to", albedo_to)] {
            if !(a.is_finite() && a.cmpge(Vec3::ZERO).all() && a.cmple(Vec3::ONE).all()) {
                return Err(OrderError::Albedo { which, albedo: a.to_array() });
            }
        }
        if let Some(channel) = albedo_from.to_array().iter().position(|&c| c == 0.0) {
            return Err(OrderError::ZeroAlbedo { albedo: albedo_from.to_array(), channel });
        }
        let (from, to) = (albedo_from.as_dvec3(), albedo_to.as_dvec3());
        let r = to / from;
        let mut w = Vec::with_capacity(self.per_pixel());
        let mut rk = DVec3::ONE;
        for _ in 0..self.layers() {
            w.push(rk);
            rk *= r;
        }
        if self.emission {
            let emit = DVec3::ONE - to;
            w.extend_from_within(..);
            for e in &mut w[self.layers()..] {
                *e *= emit;
            }
        }
        Ok(w)
    }

    /// The mean image at `albedo_to` (per channel) of these layers, rendered at
    /// `albedo_from`: exact to rounding when K covers every order of the render
    /// (`render.max_bounces` <= K), else with the rest layer scaled by
    /// (a'/a)^(K+1) (see [`Self::rest_share`]). `reweighted(a, a)` is the image
    /// as rendered. Refused for an albedo outside [0, 1] and for `albedo_from`
    /// 0 in any channel.
    pub fn reweighted(&self, albedo_from: Vec3, albedo_to: Vec3) -> Result<RgbImage, OrderError> {
        let w = self.weights(albedo_from, albedo_to)?;
        let inv = self.inv_frames();
        let pixels = self
            .sums
            .par_chunks(self.per_pixel())
            .map(|p| (p.iter().zip(&w).map(|(s, w)| *s * *w).sum::<DVec3>() * inv).as_vec3())
            .collect();
        Ok(RgbImage { width: self.width, height: self.height, pixels })
    }

    /// The share of the image (light, and emission with its (1 - albedo) at the
    /// render's albedo; summed over pixels and channels) in orders above
    /// `order`: with `order` = K, the rest layer's share, which
    /// [`Self::reweighted`] only approximates. 0 for an empty image.
    pub fn share_above(&self, order: u32) -> f64 {
        let emit = DVec3::ONE - self.albedo.as_dvec3();
        let (mut above, mut all) = (0.0, 0.0);
        for p in self.sums.chunks(self.per_pixel()) {
            for (i, s) in p.iter().enumerate() {
                let (k, s) = if i < self.layers() { (i, *s) } else { (i - self.layers(), *s * emit) };
                let v = s.element_sum();
                all += v;
                if k > order as usize {
                    above += v;
                }
            }
        }
        if all > 0.0 { above / all } else { 0.0 }
    }

    /// The rest layer's share of the image: [`Self::share_above`] K.
    pub fn rest_share(&self) -> f64 {
        self.share_above(self.max_order)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn filled(max_order: u32, emission: bool) -> OrderAccumulator {
        let mut acc = OrderAccumulator::new(2, 1, max_order, emission, Vec3::splat(0.5)).unwrap();
        let (layout, _) = acc.rows_mut();
        for x in 0..2 {
            let mut p = layout.pixel(&mut acc.sums, x);
            for k in 0..6 {
                p.add(k, Contribution::Light, Vec3::splat(0.5f32.powi(k as i32)));
                p.add(k, Contribution::Emission, Vec3::new(1.0, 2.0, 3.0) * 0.5f32.powi(k as i32));
            }
        }
        acc.finish_frame();
        acc
    }

    #[test]
    fn reweighting_scales_order_k_by_the_albedo_ratio_to_the_k() {
        // Light 0.5^k at albedo 0.5 for k = 0..=5: to albedo 1 every order is 1.
        let acc = filled(8, false);
        let at_1 = acc.reweighted(Vec3::splat(0.5), Vec3::ONE).unwrap();
        assert_eq!(at_1.pixels[0], Vec3::splat(6.0));
        let same = acc.reweighted(Vec3::splat(0.5), Vec3::splat(0.5)).unwrap();
        assert_eq!(same.pixels[1], Vec3::splat(2.0 - 0.5f32.powi(5)));
        // Emission layers: (1 - a') times the reweighted sum; at a' = 1 nothing.
        let acc = filled(8, true);
        let e = acc.reweighted(Vec3::splat(0.5), Vec3::splat(0.25)).unwrap().pixels[0];
        let series: f64 = (0..6).map(|k| 0.25f64.powi(k)).sum();
        let want = series + 0.75 * series * 3.0;
        assert!((e.z as f64 - want).abs() < 1e-6, "{e} {want}");
        assert_eq!(acc.reweighted(Vec3::splat(0.5), Vec3::ONE).unwrap().pixels[0], Vec3::splat(6.0));
    }

    #[test]
    fn orders_above_k_share_the_rest_layer_scaled_by_r_to_the_k_plus_1() {
        let acc = filled(2, false);
        // Rest holds 0.5^3 + 0.5^4 + 0.5^5 = 0.21875 of 1.96875.
        assert!((acc.rest_share() - 0.21875 / 1.96875).abs() < 1e-12);
        assert!((acc.share_above(0) - (1.96875 - 1.0) / 1.96875).abs() < 1e-12);
        assert_eq!(acc.layer(Contribution::Light, 3).pixels[0], Vec3::splat(0.21875));
        let up = acc.reweighted(Vec3::splat(0.5), Vec3::ONE).unwrap().pixels[0];
        // 1 + 1 + 1 + 0.21875 * 2^3: the stated approximation.
        assert_eq!(up, Vec3::splat(3.0 + 0.21875 * 8.0));
    }

    #[test]
    fn bad_k_and_bad_albedos_are_refused() {
        let k = ORDER_MAX.end() + 1;
        let e = OrderAccumulator::new(4, 4, k, false, Vec3::ONE).unwrap_err();
        assert_eq!(e, OrderError::MaxOrder { max_order: k });
        assert!(e.to_string().contains(&format!("K = {k}")), "{e}");
        let e = OrderAccumulator::new(100_000, 100_000, 4, false, Vec3::ONE).unwrap_err();
        assert!(matches!(e, OrderError::TooLarge { .. }), "{e}");
        let acc = filled(4, true);
        let e = acc.reweighted(Vec3::new(0.5, 0.0, 0.5), Vec3::splat(0.5)).unwrap_err();
        assert_eq!(e, OrderError::ZeroAlbedo { albedo: [0.5, 0.0, 0.5], channel: 1 });
        for (from, to, which) in [
            (Vec3::splat(1.5), Vec3::ONE, "albedo_from"),
            (Vec3::ONE, Vec3::new(0.5, -0.1, 0.5), "albedo_to"),
            (Vec3::ONE, Vec3::splat(f32::NAN), "albedo_to"),
        ] {
            let e = acc.reweighted(from, to).unwrap_err();
            assert!(matches!(e, OrderError::Albedo { which: w, .. } if w == which), "{e}");
            assert!(e.to_string().contains(which), "{e}");
        }
    }

    #[test]
    fn bytes_per_pixel_counts_both_kinds() {
        assert_eq!(OrderAccumulator::bytes_per_pixel(16, false), 18 * 24);
        assert_eq!(OrderAccumulator::bytes_per_pixel(16, true), 36 * 24);
    }
}
