//! [`RgbImage`]: linear RGB radiance per pixel, the image every renderer
//! produces and every consumer (files, display, metrics) reads.

use glam::Vec3;

/// An RGB float image in row-major order, rows top to bottom.
#[derive(Clone, Debug, PartialEq)]
pub struct RgbImage {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width * height` linear radiance values.
    pub pixels: Vec<Vec3>,
}

impl RgbImage {
    /// Pixel at (x, y).
    pub fn at(&self, x: u32, y: u32) -> Vec3 {
        self.pixels[(y * self.width + x) as usize]
    }
}
