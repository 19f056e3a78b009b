//! From linear radiance to what a screen or a PNG shows: exposure, the tone map,
//! the sRGB curve, 8 bits; and the compare modes that show an image against a
//! stored reference. The one definition of display colours: PNG files
//! (`output`), the viewer's CPU path and, mirrored line for line, the GPU's
//! display pass (`shaders/display.wgsl`) all follow it, and a test holds the GPU
//! to it.
//!
//! How it works: [`display_u8`] maps one channel: radiance * 2^exposure, NaN and
//! negatives to 0, the tone map ([`Tonemap::Clamp`] clamps to [0, 1],
//! [`Tonemap::Reinhard`] is x / (1 + x), with +inf mapped to 1), then the sRGB
//! transfer curve and rounding to the nearest of 256 levels. [`shown_radiance`]
//! applies a [`CompareMode`] first: the difference view shows |image - reference|
//! times a gain, the split view the reference on the left half (columns
//! x < width / 2).

use crate::rgb_image::RgbImage;
use crate::scene::{DisplayDesc, Tonemap};
use glam::Vec3;

/// How an image is shown against a stored reference.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum CompareMode {
    /// The image alone.
    #[default]
    Off,
    /// |image - reference| times the gain.
    Difference,
    /// Reference on the left half, the image on the right.
    Split,
}

/// Everything that turns linear radiance into display colours; changing it never
/// restarts accumulation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DisplaySettings {
    /// Stops: radiance is multiplied by 2^exposure_stops.
    pub exposure_stops: f32,
    /// Tone map after exposure.
    pub tonemap: Tonemap,
    /// What to show against the reference (when one is stored).
    pub compare: CompareMode,
    /// Multiplies |image - reference| in [`CompareMode::Difference`].
    pub difference_gain: f32,
}

impl DisplaySettings {
    /// Exposure and tone map alone, no compare mode (files, screenshots).
    pub fn plain(exposure_stops: f32, tonemap: Tonemap) -> Self {
        Self { exposure_stops, tonemap, compare: CompareMode::Off, difference_gain: 1.0 }
    }

    /// A scene's `[display]`, no compare mode.
    pub fn of(display: &DisplayDesc) -> Self {
        Self::plain(display.exposure as f32, display.tonemap)
    }
}

/// The sRGB transfer curve (linear [0, 1] to encoded [0, 1]).
pub fn srgb_encode(linear: f32) -> f32 {
    if linear <= 0.003_130_8 { 12.92 * linear } else { 1.055 * linear.powf(1.0 / 2.4) - 0.055 }
}

/// Display value of one channel: exposure, tone map, sRGB, 8 bits. NaN maps to 0.
pub fn display_u8(radiance: f32, exposure_scale: f32, tonemap: Tonemap) -> u8 {
    let x = radiance * exposure_scale;
    let x = if x.is_nan() { 0.0 } else { x.max(0.0) };
    let mapped = match tonemap {
        Tonemap::Clamp => x.min(1.0),
        Tonemap::Reinhard => {
            if x.is_infinite() {
                1.0
            } else {
                x / (1.0 + x)
            }
        }
    };
    (srgb_encode(mapped) * 255.0 + 0.5).clamp(0.0, 255.0) as u8
}

/// The radiance shown at pixel `index` of `image` under `mode` (the image's own
/// value unless a reference of the same size is given).
pub fn shown_radiance(
    image: &RgbImage,
    index: usize,
    mode: CompareMode,
    gain: f32,
    reference: Option<&RgbImage>,
) -> Vec3 {
    let p = image.pixels[index];
    match (mode, reference) {
        (CompareMode::Difference, Some(r)) => (p - r.pixels[index]).abs() * gain,
        (CompareMode::Split, Some(r)) if (index as u32 % image.width) < image.width / 2 => r.pixels[index],
        _ => p,
    }
}

/// 8-bit sRGB RGB bytes of an image (row-major, 3 bytes a pixel).
pub fn display_rgb8(image: &RgbImage, exposure_stops: f32, tonemap: Tonemap) -> Vec<u8> {
    let scale = exposure_stops.exp2();
    image.pixels.iter().flat_map(|p| [p.x, p.y, p.z].map(|c| display_u8(c, scale, tonemap))).collect()
}

/// RGBA8 bytes (alpha 255) of `image` as the viewer shows it: `settings` with
/// its compare mode against `reference` (ignored unless the sizes match).
pub fn display_rgba8(image: &RgbImage, settings: &DisplaySettings, reference: Option<&RgbImage>) -> Vec<u8> {
    let scale = settings.exposure_stops.exp2();
    let reference = reference.filter(|r| r.width == image.width && r.height == image.height);
    let mut out = Vec::with_capacity(image.pixels.len() * 4);
    for i in 0..image.pixels.len() {
        let p = shown_radiance(image, i, settings.compare, settings.difference_gain, reference);
        let t = settings.tonemap;
        out.extend_from_slice(&[display_u8(p.x, scale, t), display_u8(p.y, scale, t), display_u8(p.z, scale, t), 255]);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_curve_endpoints_and_known_values() {
        assert_eq!(display_u8(0.0, 1.0, Tonemap::Clamp), 0);
        assert_eq!(display_u8(1.0, 1.0, Tonemap::Clamp), 255);
        assert_eq!(display_u8(7.0, 1.0, Tonemap::Clamp), 255);
        // 18% grey encodes to about 118/255.
        assert_eq!(display_u8(0.18, 1.0, Tonemap::Clamp), 118);
        // One stop of exposure doubles the radiance.
        assert_eq!(display_u8(0.09, 2.0, Tonemap::Clamp), 118);
        assert_eq!(display_u8(f32::NAN, 1.0, Tonemap::Clamp), 0);
        assert_eq!(display_u8(1.0, 1.0, Tonemap::Reinhard), display_u8(0.5, 1.0, Tonemap::Clamp));
        assert_eq!(display_u8(f32::INFINITY, 1.0, Tonemap::Reinhard), 255);
    }

    #[test]
    fn compare_modes_show_the_difference_and_the_split() {
        let img = RgbImage { width: 2, height: 1, pixels: vec![Vec3::splat(0.5), Vec3::splat(0.5)] };
        let reference = RgbImage { width: 2, height: 1, pixels: vec![Vec3::splat(0.25), Vec3::splat(0.0)] };
        let s =
            |compare| DisplaySettings { compare, difference_gain: 2.0, ..DisplaySettings::plain(0.0, Tonemap::Clamp) };
        let px = |mode, r: Option<&RgbImage>| display_rgba8(&img, &s(mode), r);
        let v = |x: f32| display_u8(x, 1.0, Tonemap::Clamp);
        assert_eq!(px(CompareMode::Off, Some(&reference))[..4], [v(0.5), v(0.5), v(0.5), 255]);
        assert_eq!(px(CompareMode::Difference, Some(&reference))[0], v(0.5));
        assert_eq!(px(CompareMode::Difference, Some(&reference))[4], 255);
        let split = px(CompareMode::Split, Some(&reference));
        assert_eq!((split[0], split[4]), (v(0.25), v(0.5)), "reference left, image right");
        // No reference (or one of another size): the image itself.
        assert_eq!(px(CompareMode::Difference, None)[0], v(0.5));
    }
}
