//! The GPU backend's display textures: the display pass of
//! [`crate::gpu::DisplayTarget`] into a texture registered with egui's renderer.
//!
//! How it works: one target (texture, display pipeline, egui id) is kept per image
//! size, for the full image and the preview, so that switching between them while
//! a slider is dragged builds nothing. A reference image for the compare modes is
//! uploaded to a target the first time it is shown after the reference changed.
//! With the denoise stage on, a slot's [`GpuDenoiser`] (made the first time it
//! is asked for) runs on the accumulation from two frames on, before the display
//! pass shows its output (or the raw | denoised split): each time the image is
//! shown, since on a GPU a denoise costs far less than the batch before it.

use super::messages::DenoiseView;
use super::messages::GpuTarget;
use crate::backend::ImageSize;
use crate::display::DisplaySettings;
use crate::gpu::{DisplayTarget, GpuDenoiser, GpuError, GpuRenderer};
use crate::output::RgbImage;

/// Targets kept: the full image and the preview.
const TARGETS: usize = 2;

struct Slot {
    size: ImageSize,
    target: DisplayTarget,
    texture_id: egui::TextureId,
    /// The current reference was uploaded to this target.
    reference_sent: bool,
    /// The denoiser of this size, once denoising was asked for.
    denoiser: Option<GpuDenoiser>,
}

/// The display textures of the GPU backend and their egui ids.
#[derive(Default)]
pub(super) struct GpuDisplay {
    slots: Vec<Slot>,
}

impl GpuDisplay {
    /// The reference changed: every target uploads it again when next shown.
    pub(super) fn reference_changed(&mut self) {
        for s in &mut self.slots {
            s.reference_sent = false;
        }
    }

    /// Runs the display pass of `renderer` into the texture of its size, of
    /// the denoised image when `denoise` asks for it and there are two frames
    /// (then the second value is true).
    pub(super) fn show(
        &mut self,
        gpu: &GpuTarget,
        renderer: &GpuRenderer,
        d: &DisplaySettings,
        reference: Option<&RgbImage>,
        denoise: Option<&DenoiseView>,
    ) -> Result<(egui::TextureId, bool), GpuError> {
        let size = renderer.size();
        let i = match self.slots.iter().position(|s| s.size == size) {
            Some(i) => i,
            None => {
                let target = DisplayTarget::new(&gpu.ctx, size.width, size.height)?;
                let filter = eframe::egui_wgpu::wgpu::FilterMode::Nearest;
                let mut egui_renderer = gpu.egui_renderer.write();
                let texture_id = if self.slots.len() >= TARGETS {
                    // Re-use the oldest slot's egui id for the new texture.
                    let old = self.slots.remove(0);
                    egui_renderer.update_egui_texture_from_wgpu_texture(
                        &gpu.ctx.device,
                        target.view(),
                        filter,
                        old.texture_id,
                    );
                    old.texture_id
                } else {
                    egui_renderer.register_native_texture(&gpu.ctx.device, target.view(), filter)
                };
                self.slots.push(Slot { size, target, texture_id, reference_sent: false, denoiser: None });
                self.slots.len() - 1
            }
        };
        let slot = &mut self.slots[i];
        if !slot.reference_sent {
            slot.target.set_reference(reference);
            slot.reference_sent = true;
        }
        let Some(view) = denoise.filter(|_| renderer.frames() >= 2) else {
            slot.target.resolve(renderer, d)?;
            return Ok((slot.texture_id, false));
        };
        let denoiser = match &mut slot.denoiser {
            Some(dn) => dn,
            none => none.insert(GpuDenoiser::new(&gpu.ctx, size.width, size.height)?),
        };
        denoiser.run(renderer, &view.settings)?;
        if view.split {
            slot.target.resolve_denoised_split(renderer, denoiser, d)?;
        } else {
            slot.target.resolve_denoised(renderer, denoiser, d)?;
        }
        Ok((slot.texture_id, true))
    }
}
