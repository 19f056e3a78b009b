//! What a lesson's split screen says on the image itself: which setting each
//! half shows ("A: jitter off" over the left half, "B: jitter on" over the
//! right) and how far the renders have got (A's frames out of the frames it
//! is stored at, with the time left at the current frame rate; then the
//! frames of both halves).
//!
//! How it works: the app draws the image, notes where ([`egui::Rect`]), and
//! then calls [`split_overlay_ui`] with the lesson's comparison and a
//! [`SplitView`] (the session's [`SplitState`] and the frames and frame time
//! of the image on screen). Each text is a small dark-backed [`egui::Area`]
//! in the foreground, placed at a corner of its half and wrapped to the
//! half's width; the areas take no clicks, so dragging and probing the image
//! work through them. [`split_progress_text`] is the progress line, which the
//! Lessons panel shows as well.

use crate::lessons::{AbCompare, SplitState};
use egui::{Align2, Color32, Context, Id, Order, Pos2, Rect, RichText, vec2};

/// Where a lesson's split screen stands, with what the image on screen says of it.
#[derive(Clone, Copy, Debug)]
pub struct SplitView {
    /// The session's split screen.
    pub state: SplitState,
    /// Milliseconds per frame of the image on screen's last batch.
    pub frame_ms: f64,
    /// Frames of the image on screen (B's, once B shows).
    pub frames: u32,
}

/// The gap between a label and the image's edge, in points.
const MARGIN_PX: f32 = 6.0;

/// The progress line of `view`: "A: 5/16 spp, about 7 s left" while A renders
/// (the time from the frames left and the frame time), "A: 16 spp | B: 37
/// spp" once B shows; `None` when the split screen is off.
pub fn split_progress_text(view: &SplitView) -> Option<String> {
    match view.state {
        SplitState::Off => None,
        SplitState::RenderingA(p) if p.frames == 0 => Some(if p.preview {
            format!("A: 0/{} spp, its preview shown", p.target)
        } else {
            format!("A: 0/{} spp, starting", p.target)
        }),
        SplitState::RenderingA(p) => {
            let left_secs = f64::from(p.target.saturating_sub(p.frames)) * view.frame_ms / 1e3;
            Some(format!("A: {}/{} spp, {}", p.frames, p.target, time_left_text(left_secs)))
        }
        SplitState::On { a_frames } => Some(format!("A: {a_frames} spp | B: {} spp", view.frames)),
    }
}

/// "about 7 s left", rounded up to the second ("about 3 min left" from two
/// minutes on); "under 1 s left" below one second.
fn time_left_text(secs: f64) -> String {
    if secs < 1.0 {
        "under 1 s left".into()
    } else if secs < 120.0 {
        format!("about {} s left", secs.ceil())
    } else {
        format!("about {} min left", (secs / 60.0).ceil())
    }
}

/// Draws the split screen's labels and progress over `image` (where the image
/// was drawn): A's label at the top left, B's at the top right once B shows,
/// the progress line at the bottom centre. Nothing while it is off.
pub fn split_overlay_ui(ctx: &Context, image: Rect, ab: &AbCompare, view: &SplitView) {
    let Some(progress) = split_progress_text(view) else { return };
    let half_px = (image.width() / 2.0 - 2.0 * MARGIN_PX).max(1.0);
    let a = format!("A: {}", ab.a_label);
    overlay_text_ui(ctx, "split A", image.left_top() + vec2(MARGIN_PX, MARGIN_PX), Align2::LEFT_TOP, half_px, &a);
    if let SplitState::On { .. } = view.state {
        let b = format!("B: {}", ab.b_label);
        let at = image.right_top() + vec2(-MARGIN_PX, MARGIN_PX);
        overlay_text_ui(ctx, "split B", at, Align2::RIGHT_TOP, half_px, &b);
    }
    let bottom = image.center_bottom() + vec2(0.0, -MARGIN_PX);
    let wide_px = (image.width() - 2.0 * MARGIN_PX).max(1.0);
    overlay_text_ui(ctx, "split progress", bottom, Align2::CENTER_BOTTOM, wide_px, &progress);
}

/// One text in the foreground, its `pivot` corner at `at`, at most `max_px` wide.
fn overlay_text_ui(ctx: &Context, id: &str, at: Pos2, pivot: Align2, max_px: f32, text: &str) {
    egui::Area::new(Id::unique(id)).order(Order::Foreground).fixed_pos(at).pivot(pivot).interactable(false).show(
        ctx,
        |ui| {
            ui.set_max_width(max_px);
            egui::Frame::new().fill(Color32::from_black_alpha(170)).corner_radius(4.0).inner_margin(4.0).show(
                ui,
                |ui| {
                    ui.add(egui::Label::new(RichText::new(text).color(Color32::WHITE)).wrap());
                },
            );
        },
    );
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lessons::AbProgress;

    fn rendering_a(frames: u32, preview: bool, frame_ms: f64) -> SplitView {
        SplitView { state: SplitState::RenderingA(AbProgress { frames, target: 16, preview }), frame_ms, frames }
    }

    #[test]
    fn the_progress_counts_a_estimates_the_time_left_then_counts_both_halves() {
        let text = |v: SplitView| split_progress_text(&v).unwrap_or_default();
        assert_eq!(split_progress_text(&SplitView { state: SplitState::Off, frame_ms: 9.0, frames: 3 }), None);
        assert_eq!(text(rendering_a(0, true, 500.0)), "A: 0/16 spp, its preview shown");
        assert_eq!(text(rendering_a(0, false, 500.0)), "A: 0/16 spp, starting");
        // 11 frames left at 640 ms: 7.04 s, rounded up.
        assert_eq!(text(rendering_a(5, false, 640.0)), "A: 5/16 spp, about 8 s left");
        assert_eq!(text(rendering_a(15, false, 30.0)), "A: 15/16 spp, under 1 s left");
        assert_eq!(text(rendering_a(1, false, 20_000.0)), "A: 1/16 spp, about 5 min left");
        let on = SplitView { state: SplitState::On { a_frames: 16 }, frame_ms: 50.0, frames: 37 };
        assert_eq!(text(on), "A: 16 spp | B: 37 spp");
    }
}
