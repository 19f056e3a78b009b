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
//! [`drawn_highlight_rects`]). For the first [`SCROLL_FRAMES`] frames with
//! new keys (a lesson just opened), each mark also asks the scroll area
//! around the controls to bring every frame drawn so far into view, the first
//! at its top, so a lesson's controls low in a long panel are on screen
//! without a search. The panels know nothing of
//! lessons: only keys.

use egui::{Context, Id, Rect, Response, Stroke, StrokeKind, Ui};

/// The colour of a highlight frame.
const HIGHLIGHT: egui::Color32 = egui::Color32::from_rgb(255, 190, 40);

/// For how many frames after the keys change the frames are scrolled into
/// view: the sections a lesson folds or unfolds move the controls for egui's
/// collapse animation (a twelfth of a second, 5 frames at 60 Hz), and the
/// scroll must follow them until they settle (in the tests, within 8 frames of
/// opening a lesson); 30 frames, half a second at 60 Hz, leave room for that,
/// and after that the user scrolls.
pub const SCROLL_FRAMES: u32 = 30;

/// What the context holds: the keys to highlight, those drawn this frame
/// with the screen rectangle of their frame (the first, for a key drawn
/// twice), and how many more frames scroll them into view.
#[derive(Clone, Default)]
struct Highlights {
    keys: &'static [&'static str],
    drawn: Vec<(&'static str, Rect)>,
    scroll_frames: u32,
}

fn id() -> Id {
    Id::unique("volscope highlighted controls")
}

/// Sets the keys to highlight from now on (empty: none) and forgets which were
/// drawn; call once per frame before the panels draw. Keys other than the last
/// frame's are scrolled into view as they are drawn, this frame and the next
/// [`SCROLL_FRAMES`] − 1.
pub fn set_highlights(ctx: &Context, keys: &'static [&'static str]) {
    let before = ctx.data(|d| d.get_temp::<Highlights>(id())).unwrap_or_default();
    let scroll_frames = if keys == before.keys { before.scroll_frames.saturating_sub(1) } else { SCROLL_FRAMES };
    let scroll_frames = if keys.is_empty() { 0 } else { scroll_frames };
    ctx.data_mut(|d| d.insert_temp(id(), Highlights { keys, drawn: Vec::new(), scroll_frames }));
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
            if h.scroll_frames > 0 {
                // Every frame drawn so far, at once (the last request of the
                // frame wins, so it must hold the earlier ones), from the top
                // of the scroll area, when some are out of view. The top: a
                // position in the panel, the same however often it is asked
                // for while the last request is still being applied, and the
                // first control in view when they are taller than the area.
                let all = h.drawn.iter().fold(Rect::NOTHING, |u, (_, r)| u.union(*r));
                let clip = ui.clip_rect();
                if !clip.y_range().contains(all.min.y) || !clip.y_range().contains(all.max.y) {
                    let (top, none) = (Some(egui::Align::TOP), egui::style::ScrollAnimation::none());
                    ui.scroll_to_rect_animation(all, top, none);
                }
            }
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
