//! The timeline under the image, for a scene that plays frames (an OpenVDB
//! sequence): play / pause, step, first / last, a scrub slider, the frame and
//! its time, loop and frames per second, and a strip of which frames the cache
//! holds (and which failed).
//!
//! How it works: [`TimelineState`] finds the scene's [`Timeline`] again only when
//! what it depends on changes (the density and `[animation]`), so listing the
//! sequence's folder is not a per-frame cost. The playhead is the scene's own
//! `animation.frame`: moving it is a scene edit like any other, and the worker
//! link sends the job; while playing, as a preview job (a quarter of the size
//! per axis, as while a control is held), and at full size once paused.
//! Playback plays every frame, at most `fps` a second: it advances once the
//! frame shown is the playhead's (or its build failed), and a second of
//! frames per `fps` has passed; so on a machine too slow
//! for the rate it plays slower instead of skipping frames, and the status shows
//! the rate reached. Space plays and pauses, the arrow keys step, Home and End go
//! to the ends (when no text field has the keyboard).

use super::worker::Snapshot;
use crate::AssetSource;
use crate::scene::Scene;
use crate::sequence::Timeline;
use crate::sequence::cache::CacheStats;
use egui::{Key, Ui};
use std::time::{Duration, Instant};

/// The timeline's state between UI frames.
#[derive(Default)]
pub struct TimelineState {
    /// What the timeline was found from, and what was found.
    found: Option<(String, Result<Timeline, String>)>,
    /// Playing (not paused).
    pub playing: bool,
    /// When the playhead last moved during playback.
    last_step: Option<Instant>,
    /// Playback steps in the last second, for the rate reached.
    steps: Vec<Instant>,
}

impl TimelineState {
    /// The timeline of `scene`, found again when its density or animation changed.
    pub fn refresh(&mut self, scene: &Scene, assets: &AssetSource) -> Option<&Timeline> {
        let key = format!("{:?} {:?} {assets:?}", scene.medium.density, {
            let mut a = scene.animation.clone();
            a.frame = None; // the playhead moves without a new listing
            a
        });
        if self.found.as_ref().is_none_or(|(k, _)| *k != key) {
            let found = match Timeline::of(scene, assets) {
                Ok(Some(t)) => Ok(t),
                Ok(None) => Err(String::new()),
                Err(e) => Err(e.to_string()),
            };
            if found.is_err() {
                self.playing = false;
            }
            self.found = Some((key, found));
        }
        self.found.as_ref().and_then(|(_, f)| f.as_ref().ok())
    }

    /// True when the scene plays files (a sequence, whose frames go through the
    /// frame cache), not a simulation.
    pub fn plays_files(&self) -> bool {
        self.found.as_ref().is_some_and(|(_, f)| f.as_ref().is_ok_and(|t| t.pattern.is_some()))
    }

    /// Frames per second reached by playback over the last second.
    pub fn rate_fps(&self) -> Option<f64> {
        let n = self.steps.len();
        if !self.playing || n < 3 {
            return None;
        }
        let span = self.steps[n - 1].duration_since(self.steps[0]).as_secs_f64();
        (span > 0.0).then(|| (n - 1) as f64 / span)
    }
}

/// The frame shown now (the worker's latest full image), if it is of a sequence.
fn shown_frame(snap: &Snapshot) -> Option<i64> {
    snap.scene.as_ref()?.frame()
}

/// The timeline's keys pressed this UI frame.
#[derive(Clone, Copy, Debug, Default)]
pub struct TimelineKeys {
    /// Space: play or pause.
    pub play: bool,
    /// Left arrow: one frame back.
    pub back: bool,
    /// Right arrow: one frame on.
    pub on: bool,
    /// Home: the first frame.
    pub first: bool,
    /// End: the last frame.
    pub last: bool,
}

impl TimelineKeys {
    /// The keys of `ctx`'s input this frame (none while a text field has the keyboard).
    pub fn of(ctx: &egui::Context) -> Self {
        if ctx.egui_wants_keyboard_input() {
            return Self::default();
        }
        ctx.input(|i| Self {
            play: i.key_pressed(Key::Space),
            back: i.key_pressed(Key::ArrowLeft),
            on: i.key_pressed(Key::ArrowRight),
            first: i.key_pressed(Key::Home),
            last: i.key_pressed(Key::End),
        })
    }
}

/// Moves the playhead as playback and the keys say; true when it moved.
pub fn advance(
    state: &mut TimelineState,
    t: &Timeline,
    scene: &mut Scene,
    snap: &Snapshot,
    keys: TimelineKeys,
) -> bool {
    let frame = scene.animation.frame.unwrap_or(t.first).clamp(t.first, t.last);
    let mut to = frame;
    if keys.play {
        state.playing = !state.playing;
        state.last_step = None;
        if state.playing && frame == t.last && !t.looping {
            to = t.first; // play again from the start
        }
    }
    let stepped = [
        (keys.back, (frame - 1).max(t.first)),
        (keys.on, (frame + 1).min(t.last)),
        (keys.first, t.first),
        (keys.last, t.last),
    ];
    for (pressed, target) in stepped {
        if pressed {
            to = target;
            state.playing = false;
        }
    }
    if state.playing && to == frame {
        let period = Duration::from_secs_f64(1.0 / t.fps);
        // Playing, the frames are previews (the link sends them as while a
        // control is held); the first one of the playhead's frame moves it on.
        let shown = (shown_frame(snap) == Some(frame) && snap.frames > 0) || snap.error.is_some();
        let due = state.last_step.is_none_or(|at| at.elapsed() >= period);
        if shown && due {
            to = t.next(frame);
            if to == frame {
                state.playing = false; // held at the end
            }
            let now = Instant::now();
            state.last_step = Some(now);
            state.steps.push(now);
            state.steps.retain(|s| now.duration_since(*s) < Duration::from_secs(1));
        }
    }
    let moved = to != frame;
    if moved || scene.animation.frame.is_some_and(|f| f != frame) {
        scene.animation.frame = Some(to);
    }
    moved
}

/// Draws the timeline; edits the scene's `animation.frame`, `loop` and `fps`.
pub fn timeline_ui(ui: &mut Ui, state: &mut TimelineState, t: &Timeline, scene: &mut Scene, cache: &CacheStats) {
    let frame = scene.animation.frame.unwrap_or(t.first).clamp(t.first, t.last);
    ui.horizontal(|ui| {
        let mut to: Option<i64> = None;
        let mut go = |ui: &mut Ui, label: &str, tip: &str, target: i64| {
            if ui.button(label).on_hover_text(tip).clicked() {
                to = Some(target);
            }
        };
        go(ui, "|<", "First frame (Home)", t.first);
        go(ui, "<", "One frame back (Left arrow)", (frame - 1).max(t.first));
        let play = if state.playing { "Pause" } else { "Play" };
        let play_clicked = ui.button(play).on_hover_text("Play or pause (Space)").clicked();
        go(ui, ">", "One frame on (Right arrow)", (frame + 1).min(t.last));
        go(ui, ">|", "Last frame (End)", t.last);
        if play_clicked {
            state.playing = !state.playing;
            state.last_step = None;
        }
        if let Some(target) = to {
            scene.animation.frame = Some(target);
            state.playing = false;
        }
        let mut f = frame;
        let width = (ui.available_width() - 330.0).max(120.0);
        ui.spacing_mut().slider_width = width;
        let scrub = ui.add(egui::Slider::new(&mut f, t.first..=t.last).text("frame").integer());
        if scrub.changed() {
            scene.animation.frame = Some(f);
            state.playing = false;
        }
        ui.label(format!("{:.2} s", t.time_secs(f)));
        ui.checkbox(&mut scene.animation.looping, "loop")
            .on_hover_text("Play again from the first frame after the last");
        ui.add(egui::DragValue::new(&mut scene.animation.fps).range(1.0..=120.0).speed(0.2).suffix(" fps"))
            .on_hover_text("Frames per second of playback (animation.fps)");
    });
    cache_strip_ui(ui, t, cache, frame);
    ui.horizontal_wrapped(|ui| {
        let cached = if t.pattern.is_some() { format!(", {} in the cache", cache.frames.len()) } else { String::new() };
        ui.label(format!("{}: frames {} to {}{cached}", t.label(), t.first, t.last));
        if let Some(fps) = state.rate_fps() {
            ui.label(format!("playing at {fps:.1} fps"));
        }
        if !t.missing.is_empty() {
            ui.colored_label(ui.visuals().warn_fg_color, format!("no file{}", t.describe_missing()));
        }
        if let Some((f, why)) = cache.failed.first() {
            ui.colored_label(ui.visuals().warn_fg_color, format!("frame {f} failed to load: {why}"));
        }
    });
}

/// A strip under the slider: one cell per frame, filled where the cache holds
/// it, red where it failed, with the playhead marked.
fn cache_strip_ui(ui: &mut Ui, t: &Timeline, cache: &CacheStats, frame: i64) {
    let (rect, _) = ui.allocate_exact_size(egui::vec2(ui.available_width(), 6.0), egui::Sense::hover());
    let painter = ui.painter_at(rect);
    painter.rect_filled(rect, 0.0, ui.visuals().extreme_bg_color);
    let n = t.len() as f32;
    let cell = |f: i64| {
        let x0 = rect.left() + rect.width() * (f - t.first) as f32 / n;
        egui::Rect::from_min_max(egui::pos2(x0, rect.top()), egui::pos2(x0 + rect.width() / n, rect.bottom()))
    };
    for &f in &cache.frames {
        painter.rect_filled(cell(f), 0.0, egui::Color32::from_rgb(70, 150, 90));
    }
    for (f, _) in &cache.failed {
        painter.rect_filled(cell(*f), 0.0, egui::Color32::from_rgb(190, 60, 60));
    }
    for &f in &t.missing {
        painter.rect_filled(cell(f), 0.0, egui::Color32::from_rgb(120, 60, 60));
    }
    painter.rect_filled(cell(frame).expand2(egui::vec2(0.5, 1.0)), 0.0, ui.visuals().strong_text_color());
}
