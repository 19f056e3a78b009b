//! The lessons in [`ViewerApp`]: what the app forwards between the Lessons
//! panel, the welcome window and the [`crate::lessons::LessonSession`], and
//! what it does with the session's answers. A child module of `app`, so it
//! sees the app's sub-states.
//!
//! How it works: each UI frame the app polls the session's check and tells it
//! what is on screen ([`ViewerApp::check_lesson`], from the worker's snapshot
//! and the probe); [`ViewerApp::lessons_panel_ui`] docks the panel right of the
//! image, draws it ([`lessons_ui`]) and forwards the click: a lesson to open
//! ([`ViewerApp::open_lesson`] loads the scene the session returns and pins
//! the probe), the split screen to start or end; then it takes the split
//! screen a step on. An [`AbStep`] is carried out by [`ViewerApp::apply_ab`]:
//! the scene edited, the compare reference stored or dropped, a notice.
//! [`ViewerApp::split_labels_ui`], called once the image is drawn, labels its
//! halves and shows the split screen's progress on it.

use super::super::lessons_ui::{LessonsAction, lessons_toggle_ui, lessons_ui};
use super::super::split_overlay_ui::{SplitView, split_overlay_ui};
use super::super::state::{Notice, OutputSettings, ProbeState, Shown};
use super::super::welcome_ui::{WelcomeChoice, welcome_ui};
use super::ViewerApp;
use crate::SceneSource;
use crate::display::CompareMode;
use crate::lessons::{AbStep, OnScreen};
use egui::Ui;

/// The Lessons panel's width unless the window is narrow, in points.
const PANEL_PX: f32 = 300.0;
/// The narrowest the Lessons panel gets, in points: about 25 characters a
/// line, still a readable column of text.
const MIN_PANEL_PX: f32 = 180.0;
/// The width the Lessons panel always leaves of what it is docked in, in
/// points: the image's 128 px at the least plus the central panel's margins,
/// so that in a narrow window with the probe pinned the image shrinks but
/// never disappears.
const IMAGE_RESERVE_PX: f32 = 144.0;

impl ViewerApp {
    /// Opens lesson `index` of [`crate::lessons::all`]: loads its scene as the
    /// Scene panel's preset chooser does and pins the probe where it needs it.
    pub(super) fn open_lesson(&mut self, index: usize) {
        match self.lessons.open(index, (self.output.width, self.output.height)) {
            Ok(o) => {
                self.replace_scene(o.scene, o.source);
                self.probe.pixel = o.probe_pixel;
                // A lesson that frames the albedo edits the medium as extinction and albedo.
                let frames_albedo =
                    crate::lessons::all().get(index).is_some_and(|l| l.controls.contains(&"medium.albedo"));
                self.edit.coefficients.as_extinction |= frames_albedo;
            }
            Err(e) => self.notice = Some(Notice::error(e.to_string())),
        }
    }

    /// Takes the open lesson's check result when it arrives, and starts its
    /// check on the image on screen when it has not measured it yet.
    pub(super) fn check_lesson(&mut self, ctx: &egui::Context) {
        self.lessons.poll_check();
        let ctx = ctx.clone();
        let shown = on_screen(&self.shown, &self.output, &self.probe, self.link.generation());
        self.lessons.frame_shown(&shown, move || ctx.request_repaint());
    }

    /// Does what the split screen's step asks.
    fn apply_ab(&mut self, step: AbStep) {
        match step {
            AbStep::Wait => {}
            AbStep::RenderA(a) => {
                self.clear_compare();
                self.edit.scene = a;
            }
            AbStep::ShowB { reference, reference_label, b, notice } => {
                self.compare.reference_label = Some(reference_label);
                self.link.worker.set_reference(Some(reference));
                self.compare.mode = CompareMode::Split;
                self.edit.scene = b;
                self.notice = Some(Notice::info(notice));
            }
            AbStep::Failed(message) => self.notice = Some(Notice::error(message)),
        }
    }

    /// Where the open lesson's split screen stands, with the frames and frame
    /// time of the image on screen (no frames for a preview, or for an image
    /// of an older job: B's count starts when B's image shows).
    fn split_view(&self) -> SplitView {
        let snap = &self.shown.snapshot;
        let latest = snap.generation == self.link.generation() && !snap.preview;
        SplitView {
            state: self.lessons.split_state(self.compare.mode == CompareMode::Split),
            frame_ms: snap.frame_ms,
            frames: if latest { snap.frames } else { 0 },
        }
    }

    /// The split screen's labels and progress over the image drawn this frame,
    /// while the open lesson's split screen renders A or shows A and B.
    pub(super) fn split_labels_ui(&self, ctx: &egui::Context) {
        let ab = self.lessons.lesson().and_then(|l| l.compare);
        if let (Some(image), Some(ab)) = (self.image_rect, ab) {
            split_overlay_ui(ctx, image, &ab, &self.split_view());
        }
    }

    /// The Lessons panel, docked right of the image while shown, and what its
    /// clicks do; then the split screen's next step.
    pub(super) fn lessons_panel_ui(&mut self, ui: &mut Ui) {
        let mut action = LessonsAction::default();
        self.lessons_view.panel_rect = None;
        if !self.lessons_view.shown {
            // Hidden, the switch floats at the window's top right (over the probe
            // panel's header or the image's margin): a bar of its own would take
            // height from the panels. Shown, it heads the panel.
            egui::Area::new(egui::Id::unique("lessons toggle"))
                .anchor(egui::Align2::RIGHT_TOP, [-8.0, 6.0])
                .show(ui.ctx(), |ui| self.lessons_view.shown = lessons_toggle_ui(ui, false));
        } else {
            // The lesson's figures, computed only while the panel shows them.
            let plots = match (self.lessons.lesson(), self.shown.snapshot.scene.as_ref()) {
                (Some(l), Some(scene)) => (l.plots)(scene),
                _ => Vec::new(),
            };
            let split = self.split_view();
            let max_px = (ui.available_width() - IMAGE_RESERVE_PX).max(MIN_PANEL_PX);
            let panel = egui::Panel::right("lessons")
                .resizable(true)
                .default_size(PANEL_PX.min(max_px))
                .min_size(MIN_PANEL_PX)
                .max_size(max_px)
                .show(ui, |ui| lessons_ui(ui, &self.lessons, &split, &plots));
            self.lessons_view.panel_rect = Some(panel.response.rect);
            action = panel.inner;
        }
        if action.hide {
            self.lessons_view.shown = false;
        }
        if let Some(i) = action.open {
            self.open_lesson(i);
        } else if action.compare {
            let step = self.lessons.start_ab(&self.edit.scene);
            self.apply_ab(step);
        } else if action.split_off {
            self.lessons.cancel_ab();
            self.clear_compare();
        }
        let shown = on_screen(&self.shown, &self.output, &self.probe, self.link.generation());
        let step = self.lessons.advance_ab(&self.edit.scene, &shown);
        self.apply_ab(step);
    }

    /// The welcome window, and what its choice does.
    pub(super) fn welcome_window_ui(&mut self, ctx: &egui::Context) {
        let choice = egui::Window::new("Welcome to volscope")
            .anchor(egui::Align2::CENTER_CENTER, [0.0, 0.0])
            .collapsible(false)
            .resizable(false)
            .default_width(520.0)
            .show(ctx, welcome_ui)
            .and_then(|r| r.inner)
            .flatten();
        match choice {
            None => {}
            Some(WelcomeChoice::Close) => self.welcome = false,
            Some(WelcomeChoice::StartLessons) => {
                self.welcome = false;
                self.lessons_view.shown = true;
                self.open_lesson(0);
            }
            Some(WelcomeChoice::Preset(name)) => {
                self.welcome = false;
                let source = SceneSource::preset(name);
                match source.describe(&[]) {
                    Ok(scene) => self.scene_loaded(scene, source),
                    Err(e) => self.notice = Some(Notice::error(format!("preset {name}: {e}"))),
                }
            }
        }
    }
}

/// What the session reads of the image on screen: the worker's snapshot in
/// `shown` (the probe of the pinned pixel included, computed by the worker),
/// with `latest_generation` the latest job sent, the output size and limit.
fn on_screen<'a>(
    shown: &'a Shown,
    output: &OutputSettings,
    probe: &'a ProbeState,
    latest_generation: u64,
) -> OnScreen<'a> {
    let snap = &shown.snapshot;
    OnScreen {
        scene: snap.scene.as_ref(),
        generation: snap.generation,
        latest_generation,
        preview: snap.preview,
        frames: snap.linear_frames,
        mean: snap.linear.as_ref(),
        max_frames: output.max_spp,
        error: snap.error.as_deref(),
        probe: probe.probe(snap),
        probe_for: probe.of(snap).map(|r| (r.generation, r.pixel)),
        image_size: (output.width, output.height),
    }
}
