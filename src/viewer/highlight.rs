//! Highlighted controls: the open lesson names the scene keys of the controls it
//! introduces (`render.jitter`), and the panels frame those controls in the
//! accent colour.
//!
//! How it works: each UI frame the app stores the lesson's keys in the egui
//! context ([`set_highlights`]) before the panels draw. A panel passes each
//! control's response through [`mark`] with the control's scene key; a key on
//! the list gets a rounded frame painted around the control, and is recorded
//! as drawn with where its frame went, so tests can ask which highlighted
//! controls really are on screen and where ([`drawn_highlights`],
//! [`drawn_highlight_rects`]). The panels know nothing of lessons: only keys.

use egui::{Context, Id, Rect, Response, Stroke, StrokeKind, Ui};

/// The colour of a highlight frame.
const HIGHLIGHT: egui::Color32 = egui::Color32::from_rgb(255, 190, 40);

/// What the context holds: the keys to highlight, and those drawn this frame
/// with the screen rectangle of their frame (the first, for a key drawn twice).
#[derive(Clone, Default)]
struct Highlights {
    keys: &'static [&'static str],
    drawn: Vec<(&'static str, Rect)>,
}

fn id() -> Id {
    Id::unique("volscope highlighted controls")
}

/// Sets the keys to highlight from now on (empty: none) and forgets which were
/// drawn; call once per frame before the panels draw.
pub fn set_highlights(ctx: &Context, keys: &'static [&'static str]) {
    ctx.data_mut(|d| d.insert_temp(id(), Highlights { keys, drawn: Vec::new() }));
}

/// The highlighted keys whose controls were drawn since [`set_highlights`].
pub fn drawn_highlights(ctx: &Context) -> Vec<&'static str> {
    drawn_highlight_rects(ctx).into_iter().map(|(key, _)| key).collect()
}

/// The highlighted keys drawn since [`set_highlights`], each with the screen
/// rectangle of its frame, in the order drawn.
pub fn drawn_highlight_rects(ctx: &Context) -> Vec<(&'static str, Rect)> {
    ctx.data(|d| d.get_temp::<Highlights>(id())).map(|h| h.drawn).unwrap_or_default()
}

/// Frames `response`'s control when `key` is highlighted; returns the response.
pub fn mark(ui: &Ui, key: &'static str, response: Response) -> Response {
    let ctx = ui.ctx();
    let Some(mut h) = ctx.data(|d| d.get_temp::<Highlights>(id())) else { return response };
    if h.keys.contains(&key) {
        let frame = response.rect.expand(2.0);
        ui.painter().rect_stroke(frame, 4.0, Stroke::new(2.0, HIGHLIGHT), StrokeKind::Outside);
        if !h.drawn.iter().any(|(k, _)| *k == key) {
            h.drawn.push((key, frame));
            ctx.data_mut(|d| d.insert_temp(id(), h));
        }
    }
    response
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_listed_keys_are_recorded_and_setting_again_forgets_them() {
        let ctx = Context::default();
        set_highlights(&ctx, &["render.jitter"]);
        let mut label = Rect::NOTHING;
        let mut out = ctx.run_ui(Default::default(), |ui| {
            let r = ui.label("jitter");
            label = r.rect;
            mark(ui, "render.jitter", r.clone());
            mark(ui, "render.steps", r);
        });
        out.textures_delta.clear();
        assert_eq!(drawn_highlights(&ctx), vec!["render.jitter"]);
        assert_eq!(drawn_highlight_rects(&ctx), vec![("render.jitter", label.expand(2.0))], "the frame's rectangle");
        set_highlights(&ctx, &[]);
        assert!(drawn_highlights(&ctx).is_empty());
    }
}
