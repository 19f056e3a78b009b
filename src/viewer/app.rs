//! `ViewerApp`: the eframe application. It owns the sub-states (the scene being
//! edited, the output settings, the probe, the compare mode, what is on screen,
//! the lesson session) and, each UI frame, takes the worker's latest snapshot
//! and events, draws the panels (one file each), and hands the edited scene to
//! the worker link, which submits a job when anything that changes the image
//! changed.
//!
//! How it works: the panels dock around the image: the status bar at the
//! bottom, the controls on the left, the ray probe and the Lessons panel on the
//! right; the image takes what is left.
//! CPU images arrive as display bytes and are uploaded to one egui texture; GPU
//! images are already in a wgpu texture that the worker registered with egui's
//! renderer, and only its id crosses over. What arrives from the worker is
//! handled in `app_receive.rs`, the lessons and the welcome in
//! `app_lessons.rs`, the accessors tests use in `app_access.rs` (child modules,
//! so they see the sub-states).

pub use super::options::ViewerOptions;

use super::backend_choice::{AdapterSummary, resolve};
use super::convergence_ui::{compare_ui, convergence_plots_ui};
use super::denoise_ui::{denoise_shown_for, denoise_ui, denoise_view};
use super::image_ui::{ImageShown, image_ui};
use super::integrator_ui::integrator_ui;
use super::lessons_ui::{LessonsView, Section};
use super::light_ui::{camera_ui, light_ui};
use super::link::{Request, WorkerLink};
use super::measure::{Measure, MeasureStep};
use super::medium_ui::medium_ui;
use super::output_ui::output_ui;
use super::probe_ui::probe_ui;
use super::scene_file_ui::scene_file_ui;
use super::state::{CompareState, Notice, OutputSettings, ProbeState, SceneEdit, Shown};
use super::status_ui::{Status, status_ui};
use super::timeline_ui::{TimelineKeys, TimelineState, advance, timeline_ui};
use super::worker::{GpuTarget, ShownImage};
use crate::SceneSource;
use crate::display::{CompareMode, DisplaySettings};
use crate::lessons::LessonSession;
use crate::scene::Scene;
use egui::{Key, KeyboardShortcut, Modifiers, Ui};
use std::time::Instant;

/// The viewer application.
pub struct ViewerApp {
    edit: SceneEdit,
    output: OutputSettings,
    link: WorkerLink,
    shown: Shown,
    probe: ProbeState,
    compare: CompareState,
    /// The denoised image is shown as a raw | denoised split.
    denoise_split: bool,
    notice: Option<Notice>,
    /// A screenshot waits for the worker's read-back of the current image.
    pending_screenshot: bool,
    ui_ms: f64,
    measure: Option<Measure>,
    /// The open lesson, its check and its split screen.
    lessons: LessonSession,
    /// The Lessons panel's own state.
    lessons_view: LessonsView,
    /// The open lesson's controls that the last frame drew framed.
    highlighted: Vec<&'static str>,
    /// The welcome window is shown.
    welcome: bool,
    /// Where the image was drawn in the last frame, for overlays.
    image_rect: Option<egui::Rect>,
    /// The timeline of a sequence scene.
    timeline: TimelineState,
}

fn display_of(scene: &Scene, compare: &CompareState) -> DisplaySettings {
    DisplaySettings {
        compare: compare.mode,
        difference_gain: compare.difference_gain,
        ..DisplaySettings::of(&scene.display)
    }
}

impl ViewerApp {
    /// Creates the app and starts its render worker.
    pub fn new(cc: &eframe::CreationContext<'_>, o: ViewerOptions) -> Self {
        let ctx = cc.egui_ctx.clone();
        let gpu = cc.wgpu_render_state.as_ref().map(GpuTarget::from_render_state);
        let gpu_unavailable = gpu.is_none().then(|| "needs the wgpu renderer; this window runs on OpenGL".to_string());
        let rs = cc.wgpu_render_state.as_ref();
        let window_adapter = rs.map(|rs| AdapterSummary::of(&rs.adapter.get_info()));
        let adapters: Vec<AdapterSummary> =
            rs.iter().flat_map(|rs| &rs.available_adapters).map(|a| AdapterSummary::of(&a.get_info())).collect();
        let resolved = resolve(o.backend, window_adapter.as_ref(), &adapters);
        let compare = CompareState::default();
        let link = WorkerLink::start(display_of(&o.scene, &compare), gpu, move || ctx.request_repaint());
        let (show_lessons, lesson) = (o.show_lessons, o.lesson);
        let mut app = Self {
            edit: SceneEdit::new(o.scene, o.source),
            output: OutputSettings {
                width: o.width,
                height: o.height,
                fit: true,
                max_spp: 4096,
                backend: resolved.backend,
                backend_why: resolved.why,
                gpu_unavailable,
                screenshot_dir: o.screenshot_dir.display().to_string(),
            },
            link,
            shown: Shown::default(),
            probe: ProbeState::default(),
            compare,
            denoise_split: false,
            notice: None,
            pending_screenshot: false,
            ui_ms: 0.0,
            measure: o.measure_changes.map(Measure::new),
            lessons: LessonSession::default(),
            lessons_view: LessonsView { shown: show_lessons || lesson.is_some(), ..Default::default() },
            highlighted: Vec::new(),
            welcome: o.welcome,
            image_rect: None,
            timeline: TimelineState::default(),
        };
        if let Some(n) = lesson {
            match crate::lessons::all().iter().position(|l| l.number == n) {
                Some(i) => app.open_lesson(i),
                None => app.notice = Some(Notice::error(format!("there is no lesson {n}"))),
            }
        }
        app
    }

    /// Puts `scene` (from `source`) in the editor, and forgets what belonged to
    /// the scene before: the pinned probe, the open lesson and its check, a
    /// split screen being made, the compare reference, the welcome.
    fn scene_loaded(&mut self, scene: Scene, source: SceneSource) {
        self.replace_scene(scene, source);
        self.lessons.close();
    }

    /// [`Self::scene_loaded`] but for the open lesson, which stays (a lesson
    /// being opened loads its scene so).
    fn replace_scene(&mut self, scene: Scene, source: SceneSource) {
        let path = std::mem::take(&mut self.edit.scene_path);
        self.edit = SceneEdit::new(scene, source);
        self.edit.scene_path = path;
        self.forget_view_state();
    }

    /// What a new scene makes stale in the view: the pinned probe, the
    /// compare reference, the welcome.
    fn forget_view_state(&mut self) {
        self.probe.unpin();
        self.welcome = false;
        self.clear_compare();
    }

    /// Turns the compare mode off and drops the stored reference.
    fn clear_compare(&mut self) {
        self.compare = CompareState { difference_gain: self.compare.difference_gain, ..Default::default() };
        self.link.worker.set_reference(None);
    }

    /// The Convergence section: the plots and the compare mode.
    fn convergence_ui(&mut self, ui: &mut Ui) {
        convergence_plots_ui(ui, &self.shown.snapshot.history);
        ui.separator();
        let mut clear = false;
        let c = &mut self.compare;
        let store = compare_ui(ui, &mut c.mode, &mut c.difference_gain, c.reference_label.as_deref(), &mut clear);
        if store {
            let snap = &self.shown.snapshot;
            match snap.linear.clone().filter(|_| !snap.preview) {
                Some(img) => {
                    self.compare.reference_label =
                        Some(format!("{} spp of generation {}", snap.linear_frames, snap.generation));
                    self.link.worker.set_reference(Some(img));
                }
                None => self.notice = Some(Notice::error("No full-resolution image to store yet")),
            }
        }
        if clear {
            self.clear_compare();
        }
    }

    /// The controls panel's sections (those an open lesson uses, unless all are asked for).
    fn controls_ui(&mut self, ui: &mut Ui) {
        egui::CollapsingHeader::new("Scene").default_open(true).show(ui, |ui| {
            let outcome = scene_file_ui(ui, &mut self.edit);
            if outcome.loaded {
                // A new scene: the pinned ray, the open lesson and a lesson's
                // split screen belong to the old one.
                self.forget_view_state();
                self.lessons.close();
            }
            if let Some(n) = outcome.notice {
                self.notice = Some(n);
            }
        });
        // An open lesson folds away the sections that hold none of its controls.
        let lesson = self.lessons.lesson();
        let folding = lesson.filter(|_| !self.lessons_view.show_all);
        if let Some(l) = lesson {
            ui.horizontal(|ui| {
                ui.label(format!("Lesson {}: its controls are framed", l.number));
                ui.checkbox(&mut self.lessons_view.show_all, "show all controls")
                    .on_hover_text("Show every section of the panel, not only those the lesson uses");
            });
        }
        let shows = |section: Section| folding.is_none_or(|l| l.controls.iter().any(|k| Section::of(k) == section));
        let e = &mut self.edit;
        if shows(Section::Medium) {
            egui::CollapsingHeader::new("Medium")
                .default_open(true)
                .show(ui, |ui| medium_ui(ui, &mut e.scene, &e.initial_scene, &mut e.coefficients, &e.vdb_grids));
        }
        if shows(Section::Integrator) {
            egui::CollapsingHeader::new("Integrator")
                .default_open(true)
                .show(ui, |ui| integrator_ui(ui, &mut e.scene, &e.initial_scene, &e.vdb_grids));
        }
        if shows(Section::Integrator) && denoise_shown_for(&e.scene) {
            let split = &mut self.denoise_split;
            egui::CollapsingHeader::new("Denoise")
                .default_open(true)
                .show(ui, |ui| denoise_ui(ui, &mut e.scene, split));
        }
        if shows(Section::Light) {
            egui::CollapsingHeader::new("Light and display")
                .default_open(true)
                .show(ui, |ui| light_ui(ui, &mut e.scene, &e.initial_scene));
        }
        if shows(Section::Camera) {
            egui::CollapsingHeader::new("Camera").default_open(false).show(ui, |ui| {
                if camera_ui(ui, &mut e.scene) {
                    e.scene.camera = e.initial_scene.camera.clone();
                }
            });
        }
        let shot = egui::CollapsingHeader::new("Output")
            .default_open(true)
            .show(ui, |ui| output_ui(ui, &mut self.output))
            .body_returned
            .unwrap_or(false);
        if shot {
            self.screenshot();
        }
        if shows(Section::Convergence) {
            let section = egui::CollapsingHeader::new("Convergence")
                .default_open(folding.is_some())
                .show(ui, |ui| self.convergence_ui(ui));
            super::highlight::mark(ui, "convergence", section.header_response);
        }
    }

    /// The `--measure` harness' next step.
    fn measure_step(&mut self, ctx: &egui::Context) {
        let Some(m) = &mut self.measure else { return };
        let s = &self.shown.snapshot;
        let size = format!("{}x{}", self.output.width, self.output.height);
        match m.next(s.frames, &size) {
            MeasureStep::Wait => {}
            MeasureStep::Finished => {
                ctx.send_viewport_cmd(egui::ViewportCommand::Close);
                self.measure = None;
                return;
            }
            MeasureStep::Change { preview, up } => {
                let sigma = &mut self.edit.scene.medium.sigma_s;
                *sigma = crate::scene::Rgb(sigma.0.map(|v| if up { v * 1.05 } else { v / 1.05 }));
                // Send now, as a drag (preview) or a release (full) would.
                self.sync(preview);
                if let Some(m) = &mut self.measure {
                    m.changed(self.link.generation(), preview);
                }
            }
        }
        ctx.request_repaint();
    }

    /// Hands the edited scene to the worker link.
    fn sync(&mut self, pointer_down: bool) {
        let request = Request {
            scene: &self.edit.scene,
            assets: &self.edit.assets(),
            size: self.output.size(),
            max_spp: self.output.max_spp,
            backend: self.output.backend,
            display: display_of(&self.edit.scene, &self.compare),
            denoise: denoise_view(&self.edit.scene, self.denoise_split),
            probe_pixel: self.probe.pixel,
            loaded: &self.edit.initial_scene,
        };
        self.link.sync(&request, pointer_down);
    }

    /// The ray probe panel, while the pinned pixel's probe is in the worker's
    /// snapshot; greyed while it belongs to the scene loaded before.
    fn probe_panel_ui(&mut self, ui: &mut Ui) {
        let snap = self.shown.snapshot.clone();
        let Some(result) = self.probe.of(&snap) else { return };
        let Some(p) = &result.probe else { return };
        let stale = result.generation < self.link.scene_generation();
        // Narrower beside the Lessons panel, so that the image keeps room.
        let width = if self.lessons_view.shown { 300.0 } else { 380.0 };
        let unpin =
            egui::Panel::right("probe").resizable(true).default_size(width).show(ui, |ui| probe_ui(ui, p, stale));
        if unpin.inner {
            self.probe.unpin();
        }
    }

    /// The timeline under the image, for a sequence scene; playback and its keys.
    fn timeline_panel_ui(&mut self, ui: &mut Ui) {
        let assets = self.edit.assets();
        let Some(t) = self.timeline.refresh(&self.edit.scene, &assets).cloned() else { return };
        let keys = TimelineKeys::of(ui.ctx());
        advance(&mut self.timeline, &t, &mut self.edit.scene, &self.shown.snapshot, keys);
        let stats = self.link.worker.frame_cache_stats();
        egui::Panel::bottom("timeline").show(ui, |ui| {
            timeline_ui(ui, &mut self.timeline, &t, &mut self.edit.scene, &stats);
        });
        if self.timeline.playing {
            // Wake for the next frame's time even when no snapshot arrives.
            ui.ctx().request_repaint_after(std::time::Duration::from_secs_f64(0.5 / t.fps));
        }
    }

    /// The texture of the image on screen.
    fn texture_id(&self) -> Option<egui::TextureId> {
        match &self.shown.snapshot.image {
            Some(ShownImage::Gpu { texture, .. }) => Some(*texture),
            Some(ShownImage::Cpu { .. }) => self.shown.texture.as_ref().map(|t| t.id()),
            None => None,
        }
    }
}

/// What tests read of the app (behind `test-support`).
#[cfg(any(test, feature = "test-support"))]
#[path = "app_access.rs"]
mod access;

#[path = "app_lessons.rs"]
mod lessons_glue;

#[path = "app_receive.rs"]
mod receive;

impl eframe::App for ViewerApp {
    fn ui(&mut self, ui: &mut Ui, _frame: &mut eframe::Frame) {
        let start = Instant::now();
        let ctx = ui.ctx().clone();
        self.receive(&ctx);
        // Read outside `input`: the context's locks are not re-entrant.
        let typing = ctx.egui_wants_keyboard_input();
        let (reset, unpin) = ui.input(|i| (!typing && i.key_pressed(Key::R), !typing && i.key_pressed(Key::Escape)));
        // The modifiers of the key event itself, not those held at the end of the
        // frame: a quick Ctrl+S (xdotool, a fast typist) releases Ctrl within the
        // same frame, and `i.modifiers` then no longer has it.
        let shot = ctx.input_mut(|i| i.consume_shortcut(&KeyboardShortcut::new(Modifiers::COMMAND, Key::S)));
        if reset {
            self.edit.scene.camera = self.edit.initial_scene.camera.clone();
        }
        if shot {
            self.screenshot();
        }
        if unpin {
            self.probe.unpin();
        }
        self.check_lesson(&ctx);
        let keys = self.lessons.lesson().map_or(&[][..], |l| l.controls);
        super::highlight::set_highlights(&ctx, keys);
        if self.welcome {
            self.welcome_window_ui(&ctx);
        }

        egui::Panel::bottom("status").show(ui, |ui| {
            let status = Status {
                snapshot: &self.shown.snapshot,
                output: &self.output,
                ui_ms: self.ui_ms,
                last_latency_ms: self.shown.last_latency_ms,
                source_label: &match self.lessons.lesson() {
                    Some(l) => format!("lesson {} ({})", l.label(), self.edit.source.label()),
                    None => self.edit.source.label(),
                },
                warnings: self.edit.scene.warnings(),
                notice: self.notice.as_ref(),
                frame_cache: self.timeline.plays_files().then(|| self.link.worker.frame_cache_stats()),
            };
            status_ui(ui, &status)
        });
        self.timeline_panel_ui(ui);
        egui::Panel::left("controls").resizable(true).default_size(340.0).show(ui, |ui| {
            egui::ScrollArea::vertical().show(ui, |ui| self.controls_ui(ui));
        });
        self.highlighted = super::highlight::drawn_highlights(&ctx);
        self.probe_panel_ui(ui);
        // Docked between the image and the probe: beside the image, never on it.
        self.lessons_panel_ui(ui);
        let texture = self.texture_id();
        let placeholder = self.shown.snapshot.error.clone().unwrap_or_else(|| "Rendering...".into());
        let stale = self.stale_label();
        let shown = ImageShown { texture, placeholder: &placeholder, stale: stale.as_deref() };
        self.image_rect = egui::CentralPanel::default()
            .show(ui, |ui| image_ui(ui, &shown, &self.output, &mut self.edit.scene, &mut self.probe))
            .inner;
        self.split_labels_ui(&ctx);

        let measuring_drag = self.measure.as_ref().is_some_and(Measure::holds_pointer);
        let pointer_down = ui.input(|i| i.pointer.any_down()) || measuring_drag;
        // While a sequence or simulation plays, each frame is a preview (a
        // quarter of the size per axis, small bakes): playback follows the
        // frame rate; paused, the frame converges at full size.
        self.sync(pointer_down || self.timeline.playing);
        self.measure_step(&ctx);
        let ms = start.elapsed().as_secs_f64() * 1e3;
        self.ui_ms = ms;
        if let Some(m) = &mut self.measure {
            m.ui_frame(ms);
        }
        // The compare mode applies only while a reference is stored.
        if self.compare.reference_label.is_none() {
            self.compare.mode = CompareMode::Off;
        }
    }
}
