//! The image: the accumulating render, scaled to the panel or one pixel per
//! screen pixel; drag to orbit, wheel to zoom, click to pin the ray probe.

use super::orbit::orbit;
use super::state::{OutputSettings, ProbeState};
use crate::scene::Scene;
use egui::{Sense, Ui};

/// Draws `texture` (or `placeholder` when there is none yet) and applies the
/// camera and probe interactions to `scene` and `probe`; returns where the
/// image was drawn (`None` for the placeholder).
pub fn image_ui(
    ui: &mut Ui,
    texture: Option<egui::TextureId>,
    placeholder: &str,
    out: &OutputSettings,
    scene: &mut Scene,
    probe: &mut ProbeState,
) -> Option<egui::Rect> {
    let Some(id) = texture else {
        ui.centered_and_justified(|ui| ui.label(placeholder));
        return None;
    };
    let aspect = out.width as f32 / out.height as f32;
    let avail = ui.available_size();
    let size = if out.fit {
        let w = avail.x.min(avail.y * aspect);
        egui::vec2(w, w / aspect)
    } else {
        egui::vec2(out.width as f32, out.height as f32) / ui.ctx().pixels_per_point()
    };
    let resp = egui::ScrollArea::both()
        .show(ui, |ui| ui.add(egui::Image::new((id, size)).sense(Sense::click_and_drag())))
        .inner
        .on_hover_text("Drag to orbit, wheel to zoom, click to probe a ray, R to reset the camera");
    let d = resp.drag_delta();
    // A press held still is not a drag: orbiting by zero would still move the eye
    // by rounding, and every move sends a new job.
    if resp.dragged() && d != egui::Vec2::ZERO {
        let c = &mut scene.camera;
        c.eye = orbit(c.eye, c.target, -d.x as f64 * 0.4, d.y as f64 * 0.4, 1.0);
    }
    if resp.hovered() {
        let scroll = ui.input(|i| i.smooth_scroll_delta.y);
        if scroll != 0.0 {
            let c = &mut scene.camera;
            c.eye = orbit(c.eye, c.target, 0.0, 0.0, (-scroll as f64 * 0.002).exp());
        }
    }
    if resp.clicked()
        && let Some(p) = resp.interact_pointer_pos()
    {
        let rel = (p - resp.rect.min) / resp.rect.size();
        let x = ((rel.x * out.width as f32) as u32).min(out.width - 1);
        let y = ((rel.y * out.height as f32) as u32).min(out.height - 1);
        probe.pixel = Some((x, y));
        probe.computed_for = None;
    }
    if let Some((x, y)) = probe.pixel {
        let r = resp.rect;
        let at = r.min
            + egui::vec2(
                (x as f32 + 0.5) / out.width as f32 * r.width(),
                (y as f32 + 0.5) / out.height as f32 * r.height(),
            );
        ui.painter().circle_stroke(at, 5.0, egui::Stroke::new(1.5, egui::Color32::YELLOW));
    }
    Some(resp.rect)
}
