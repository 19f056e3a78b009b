//! The GPU backend's display texture: the display pass of
//! [`crate::gpu::DisplayTarget`] into a texture registered with egui's renderer,
//! re-registered when the size changes.

use super::worker::GpuTarget;
use crate::display::DisplaySettings;
use crate::gpu::{DisplayTarget, GpuError, GpuRenderer};
use crate::output::RgbImage;

/// The display texture of the GPU backend and its egui id.
#[derive(Default)]
pub(super) struct GpuDisplay {
    target: Option<DisplayTarget>,
    texture_id: Option<egui::TextureId>,
    /// The reference was uploaded to the current texture.
    pub(super) reference_sent: bool,
}

impl GpuDisplay {
    /// Runs the display pass of `renderer` into the registered texture.
    pub(super) fn show(
        &mut self,
        gpu: &GpuTarget,
        renderer: &GpuRenderer,
        d: &DisplaySettings,
        reference: Option<&RgbImage>,
    ) -> Result<egui::TextureId, GpuError> {
        let size = (renderer.size().width, renderer.size().height);
        if self.target.as_ref().is_none_or(|t| t.size() != size) {
            let target = DisplayTarget::new(&gpu.ctx, size.0, size.1)?;
            let mut egui_renderer = gpu.egui_renderer.write();
            let filter = eframe::egui_wgpu::wgpu::FilterMode::Nearest;
            let id = match self.texture_id {
                Some(id) => {
                    egui_renderer.update_egui_texture_from_wgpu_texture(&gpu.ctx.device, target.view(), filter, id);
                    id
                }
                None => egui_renderer.register_native_texture(&gpu.ctx.device, target.view(), filter),
            };
            self.texture_id = Some(id);
            self.target = Some(target);
            self.reference_sent = false;
        }
        let (Some(target), Some(id)) = (self.target.as_mut(), self.texture_id) else {
            return Err(GpuError::Operation { operation: "display", message: "no display texture".into() });
        };
        if !self.reference_sent {
            target.set_reference(reference);
            self.reference_sent = true;
        }
        target.resolve(renderer, d)?;
        Ok(id)
    }
}

