//! The vocabulary of progressive rendering that every renderer shares: the size
//! of an image, the timing of one frame, and what a one-call render takes. The
//! backends (`backend`) and the GPU renderer (`gpu`) both speak it, so neither
//! needs the other for it.

use crate::integrator::KernelPath;
use crate::render_scene::RenderScene;
use std::sync::Arc;
use std::time::Duration;

/// Image size in pixels.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct ImageSize {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
}

impl ImageSize {
    /// `width` x `height`.
    pub fn new(width: u32, height: u32) -> Self {
        Self { width, height }
    }

    /// Pixels in the image.
    pub fn pixels(&self) -> u64 {
        self.width as u64 * self.height as u64
    }
}

/// How long one frame took.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameTiming {
    /// Wall time from the start of the frame (its submission, on the GPU) to its
    /// completion, as the CPU saw it.
    pub wall: Duration,
    /// Time between the GPU compute pass's start and end timestamps, when the
    /// backend is the GPU and the adapter has timestamp queries.
    pub gpu: Option<Duration>,
}

/// What a one-call render (`backend::run`, `gpu::run`) renders.
#[derive(Clone, Debug)]
pub struct RunInputs {
    /// The scene.
    pub scene: Arc<RenderScene>,
    /// Image size.
    pub size: ImageSize,
    /// Frames to accumulate.
    pub frames: u32,
    /// Specialised or general kernel.
    pub path: KernelPath,
}
