//! The image: the accumulating render, scaled to the panel or one pixel per
//! screen pixel; drag to orbit, wheel to zoom, click to pin the ray probe.
//!
//! How it works: the texture is drawn as one sensing `egui::Image`, whose
//! rectangle is returned for overlays. While the image belongs to the scene
//! loaded before (the new one is being built, baked or rendered), it is drawn
//! dimmed under a spinner and a line saying what is under way, so a new scene
//! answers within a frame even when its bake takes seconds.

use super::orbit::orbit;
use super::state::{OutputSettings, ProbeState};
use crate::scene::Scene;
use egui::{Color32, Sense, Ui};

/// Grey the stale image is tinted with: dim enough to read as "old", light
/// enough that the user still sees what it was.
const STALE_TINT: Color32 = Color32::from_gray(90);

/// What the image shows.
#[derive(Clone, Copy, Debug)]
pub struct ImageShown<'a> {
    /// The texture of the image on screen, if one arrived yet.
    pub texture: Option<egui::TextureId>,
    /// Said in place of the image until one arrives.
    pub placeholder: &'a str,
    /// What is under way while the image belongs to the scene before (for the
    /// stale-image mark), if it does.
    pub stale: Option<&'a str>,
}

/// Draws the image of `shown` (or its placeholder) and applies the camera and
/// probe interactions to `scene` and `probe`; returns where the image was
/// drawn (`None` with the placeholder).
pub fn image_ui(
    ui: &mut Ui,
    shown: &ImageShown,
    out: &OutputSettings,
    scene: &mut Scene,
    probe: &mut ProbeState,
) -> Option<egui::Rect> {
    let Some(id) = shown.texture else {
        match shown.stale {
            Some(what) => working_ui(ui, ui.available_rect_before_wrap(), what),
            None => {
                ui.centered_and_justified(|ui| ui.label(shown.placeholder));
            }
        }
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
    let tint = if shown.stale.is_some() { STALE_TINT } else { Color32::WHITE };
    let resp = egui::ScrollArea::both()
        .show(ui, |ui| ui.add(egui::Image::new((id, size)).tint(tint).sense(Sense::click_and_drag())))
        .inner
        .on_hover_text("Drag to orbit, wheel to zoom, click to probe a ray, R to reset the camera");
    if let Some(what) = shown.stale {
        working_ui(ui, resp.rect, what);
    }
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
    }
    if let Some((x, y)) = probe.pixel {
        let r = resp.rect;
        let at = r.min
            + egui::vec2(
                (x as f32 + 0.5) / out.width as f32 * r.width(),
                (y as f32 + 0.5) / out.height as f32 * r.height(),
            );
        ui.painter().circle_stroke(at, 5.0, egui::Stroke::new(1.5, Color32::YELLOW));
    }
    Some(resp.rect)
}

/// A spinner and `what` is under way, on a frame centred on `rect` that reads
/// over any image; it takes no clicks, so the image under it still orbits.
fn working_ui(ui: &Ui, rect: egui::Rect, what: &str) {
    egui::Area::new(ui.scope_id().with("stale image mark"))
        .fixed_pos(rect.center())
        .pivot(egui::Align2::CENTER_CENTER)
        .order(egui::Order::Foreground)
        .interactable(false)
        .show(ui.ctx(), |ui| {
            egui::Frame::popup(ui.style()).show(ui, |ui| {
                ui.horizontal(|ui| {
                    ui.spinner();
                    ui.label(what);
                });
            });
        });
}
