//! `ViewerApp`: the eframe application. It owns the sub-states (the scene being
//! edited, the output settings, the probe, the compare mode, what is on screen)
//! and, each UI frame, takes the worker's latest snapshot and events, draws the
//! panels (one file each), and hands the edited scene to the worker link, which
//! submits a job when anything that changes the image changed.
//!
//! CPU images arrive as display bytes and are uploaded to one egui texture; GPU
//! images are already in a wgpu texture that the worker registered with egui's
//! renderer, and only its id crosses over.
//!
//! (About 700 lines: the composition of the sub-states and the panels, each panel
//! in a file of its own; the accessors tests use are in `app_access.rs`.)

use super::convergence_ui::{compare_ui, convergence_plots_ui};
use super::image_ui::image_ui;
use super::integrator_ui::integrator_ui;
use super::lessons::{self, CheckInput};
use super::lessons_ui::{AbPending, LessonShown, LessonsState, PendingCheck, Section, SplitState, lessons_ui};
use super::light_ui::{camera_ui, light_ui};
use super::link::{Request, WorkerLink};
use super::measure::{Measure, MeasureStep, PendingChange};
use super::medium_ui::medium_ui;
use super::output_ui::output_ui;
use super::probe_ui::probe_ui;
use super::scene_file_ui::scene_file_ui;
use super::screenshot::save_screenshot;
use super::state::{CompareState, Notice, OutputSettings, ProbeState, SceneEdit, Shown};
use super::status_ui::{Status, status_ui};
use super::welcome_ui::{WelcomeChoice, welcome_ui};
use super::worker::{GpuTarget, ShownImage, WorkerEvent};
use crate::SceneSource;
use crate::backend::Backend;
use crate::display::{CompareMode, DisplaySettings};
use crate::output::RgbImage;
use crate::probe::probe_pixel;
use crate::scene::Scene;
use egui::{Key, TextureOptions, Ui};
use std::path::PathBuf;
use std::sync::Arc;
use std::time::{Instant, SystemTime, UNIX_EPOCH};

/// How the viewer starts.
#[derive(Clone, Debug)]
pub struct ViewerOptions {
    /// The scene as described (overrides applied).
    pub scene: Scene,
    /// Where it came from (its grid paths resolve there; the status bar names it).
    pub source: SceneSource,
    /// Render resolution.
    pub width: u32,
    /// Render resolution.
    pub height: u32,
    /// Folder for screenshots.
    pub screenshot_dir: PathBuf,
    /// Run the built-in timing measurement with this many changes, print it, exit.
    pub measure_changes: Option<u32>,
    /// The backend to start on ([`Backend::Gpu`] for [`Self::preset`] and
    /// `volscope view`); the GPU falls back to the CPU when the window has no wgpu
    /// device.
    pub backend: Backend,
    /// Show the Lessons window at start.
    pub show_lessons: bool,
    /// Open the lesson of this number at start (its scene replaces [`Self::scene`]).
    pub lesson: Option<u32>,
    /// Show the welcome window (volscope started with no arguments).
    pub welcome: bool,
}

impl ViewerOptions {
    /// Options for an embedded preset at 512x512, screenshots in the current folder.
    pub fn preset(name: &str) -> Result<Self, crate::LoadError> {
        Self::new(SceneSource::preset(name))
    }

    /// Options for the scene `source` describes at 512x512, screenshots in the
    /// current folder, on the GPU.
    pub fn new(source: SceneSource) -> Result<Self, crate::LoadError> {
        Ok(Self {
            scene: source.describe(&[])?,
            source,
            width: 512,
            height: 512,
            screenshot_dir: PathBuf::from("."),
            measure_changes: None,
            backend: Backend::Gpu,
            show_lessons: false,
            lesson: None,
            welcome: false,
        })
    }
}

/// Frames A renders before a lesson's split screen stores it (the GPU
/// reaches them in a blink; on the CPU a second or so at 512x512).
const AB_FRAMES: u32 = 16;

/// The viewer application.
pub struct ViewerApp {
    edit: SceneEdit,
    output: OutputSettings,
    link: WorkerLink,
    shown: Shown,
    probe: ProbeState,
    compare: CompareState,
    notice: Option<Notice>,
    /// A screenshot waits for the worker's read-back of the current image.
    pending_screenshot: bool,
    ui_ms: f64,
    measure: Option<Measure>,
    lessons: LessonsState,
    /// The open lesson's controls that the last frame drew framed.
    highlighted: Vec<&'static str>,
    /// The welcome window is shown.
    welcome: bool,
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
        let backend = if gpu.is_some() { o.backend } else { Backend::Cpu };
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
                backend,
                gpu_unavailable,
                screenshot_dir: o.screenshot_dir.display().to_string(),
            },
            link,
            shown: Shown::default(),
            probe: ProbeState::default(),
            compare,
            notice: None,
            pending_screenshot: false,
            ui_ms: 0.0,
            measure: o.measure_changes.map(Measure::new),
            lessons: LessonsState { shown: show_lessons || lesson.is_some(), ..Default::default() },
            highlighted: Vec::new(),
            welcome: o.welcome,
        };
        if let Some(n) = lesson {
            match lessons::all().iter().position(|l| l.number == n) {
                Some(i) => app.open_lesson(i),
                None => app.notice = Some(Notice::error(format!("there is no lesson {n}"))),
            }
        }
        app
    }

    /// Opens lesson `index` of [`lessons::all`]: loads its scene as the Scene
    /// panel's preset chooser does and pins the probe where it needs it.
    fn open_lesson(&mut self, index: usize) {
        let Some(l) = lessons::all().get(index) else { return };
        match l.scene() {
            Ok(scene) => {
                self.scene_loaded(scene, SceneSource::preset(l.preset));
                self.probe.pixel = l.probe_pixel(self.output.width, self.output.height);
                self.lessons.current = Some(index);
            }
            Err(e) => self.notice = Some(Notice::error(format!("lesson {}: {e}", l.label()))),
        }
    }

    /// Puts `scene` (from `source`) in the editor, and forgets what belonged to
    /// the scene before: the pinned probe, the open lesson and its check, a
    /// split screen being made, the compare reference, the welcome.
    fn scene_loaded(&mut self, scene: Scene, source: SceneSource) {
        let path = std::mem::take(&mut self.edit.scene_path);
        self.edit = SceneEdit::new(scene, source);
        self.edit.scene_path = path;
        self.forget_scene_state();
    }

    /// What [`Self::scene_loaded`] forgets (the Scene panel loads scenes itself).
    fn forget_scene_state(&mut self) {
        self.probe.unpin();
        self.lessons.current = None;
        self.lessons.result = None;
        self.lessons.checked_for = None;
        self.lessons.ab = None;
        self.welcome = false;
        self.clear_compare();
    }

    /// Turns the compare mode off and drops the stored reference.
    fn clear_compare(&mut self) {
        self.compare = CompareState { difference_gain: self.compare.difference_gain, ..Default::default() };
        self.link.worker.set_reference(None);
    }

    /// Runs the open lesson's check on the latest full image of the latest job,
    /// once per generation and probe computation (and, for a check that reads
    /// the accumulation, each time the frame count doubles and at the last
    /// frame), on a thread of its own: a check may render comparison images,
    /// and the UI must not wait. One check runs at a time: a check of a lesson
    /// closed meanwhile finishes and is dropped.
    fn check_lesson(&mut self, ctx: &egui::Context) {
        if let Some(pending) = &self.lessons.pending {
            let result = match pending.result.try_recv() {
                Ok(r) => r,
                Err(std::sync::mpsc::TryRecvError::Empty) => return,
                Err(std::sync::mpsc::TryRecvError::Disconnected) => {
                    Some(lessons::CheckResult::new(false, "the check stopped without a result"))
                }
            };
            if Some(pending.lesson) == self.lessons.current {
                // `None`: nothing to measure on this image (no probe on the volume).
                self.lessons.result = result;
                self.lessons.checked_for = Some(pending.key);
            }
            self.lessons.pending = None;
        }
        let Some(index) = self.lessons.current else { return };
        let Some(l) = lessons::all().get(index) else { return };
        let snap = &self.shown.snapshot;
        let Some(scene) = snap.scene.clone() else { return };
        if snap.preview || snap.generation != self.link.generation() || snap.linear_frames == 0 {
            return;
        }
        let probe =
            self.probe.probe.clone().filter(|_| self.probe.computed_for.is_some_and(|c| c.0 == snap.generation));
        let frames = snap.linear_frames;
        let frames_bucket = match (l.reads_accumulation, frames >= self.output.max_spp) {
            (false, _) => 0,
            (true, true) => u32::MAX,
            (true, false) => frames.ilog2(),
        };
        let key = (snap.generation, probe.as_ref().and(self.probe.computed_for), frames_bucket);
        if self.lessons.checked_for == Some(key) {
            return;
        }
        let (mean, check) = (snap.linear.clone(), l.check);
        let image_size = (self.output.width, self.output.height);
        let (tx, rx) = std::sync::mpsc::channel();
        let ctx = ctx.clone();
        let spawned = std::thread::Builder::new().name("lesson check".into()).spawn(move || {
            let input = CheckInput { scene: &scene, mean: mean.as_deref(), frames, probe: probe.as_ref(), image_size };
            // The receiver may be gone (the app closed): nothing to tell then.
            let _ = tx.send(check(&input));
            ctx.request_repaint();
        });
        match spawned {
            Ok(_) => self.lessons.pending = Some(PendingCheck { key, lesson: index, result: rx }),
            Err(e) => {
                self.lessons.result = Some(lessons::CheckResult::new(false, format!("could not start the check: {e}")));
                self.lessons.checked_for = Some(key);
            }
        }
    }

    /// Starts the open lesson's split-screen comparison: A's settings are
    /// applied and rendered first ([`Self::advance_ab`] takes it from there).
    fn start_ab(&mut self) {
        let Some(ab) = self.lessons.current.and_then(|i| lessons::all().get(i)).and_then(|l| l.compare) else {
            return;
        };
        let a: Vec<String> = ab.a.iter().map(|s| s.to_string()).collect();
        match crate::scene::load::apply_overrides(&self.edit.scene, &a) {
            Ok(scene) => {
                self.clear_compare();
                self.lessons.ab = Some(AbPending { a: scene.clone() });
                self.edit.scene = scene;
            }
            Err(e) => self.notice = Some(Notice::error(format!("split screen: {e}"))),
        }
    }

    /// Once A has [`AB_FRAMES`] frames in its mean: stores it as the reference,
    /// applies B's settings and turns the split screen on (A left, B right).
    /// Gives up, with a notice, when the scene is edited away from A meanwhile
    /// or A cannot be built.
    fn advance_ab(&mut self) {
        let Some(pending) = &self.lessons.ab else { return };
        let Some(ab) = self.lessons.current.and_then(|i| lessons::all().get(i)).and_then(|l| l.compare) else {
            self.lessons.ab = None;
            return;
        };
        // Display settings (exposure, tone map) send no job: compare what renders.
        let a = super::link::render_part(&pending.a);
        if super::link::render_part(&self.edit.scene) != a {
            self.lessons.ab = None;
            self.notice = Some(Notice::error("Split screen cancelled: the scene changed while A was rendering"));
            return;
        }
        let snap = &self.shown.snapshot;
        if let Some(e) = snap.error.as_ref().filter(|_| snap.generation != self.link.generation()) {
            let text = format!("Split screen cancelled: A could not be rendered: {e}");
            self.lessons.ab = None;
            self.notice = Some(Notice::error(text));
            return;
        }
        let settled = snap.scene.as_ref().is_some_and(|s| super::link::render_part(&s.scene) == a)
            && snap.generation == self.link.generation()
            && !snap.preview
            && snap.linear_frames >= AB_FRAMES.min(self.output.max_spp);
        let Some(image) = snap.linear.clone().filter(|_| settled) else { return };
        let frames = snap.linear_frames;
        self.lessons.ab = None;
        let b: Vec<String> = ab.b.iter().map(|s| s.to_string()).collect();
        match crate::scene::load::apply_overrides(&self.edit.scene, &b) {
            Ok(scene) => {
                self.compare.reference_label = Some(format!("A: {} ({frames} spp)", ab.a_label));
                self.link.worker.set_reference(Some(image));
                self.compare.mode = CompareMode::Split;
                self.edit.scene = scene;
                self.notice = Some(Notice::info(format!(
                    "Split screen: A {} on the left, B {} on the right",
                    ab.a_label, ab.b_label
                )));
            }
            Err(e) => self.notice = Some(Notice::error(format!("split screen: {e}"))),
        }
    }

    /// The welcome window, and what its choice does.
    fn welcome_window(&mut self, ctx: &egui::Context) {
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
                self.lessons.shown = true;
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

    /// Takes the worker's events and latest snapshot.
    fn receive(&mut self, ctx: &egui::Context) {
        for e in self.link.worker.events() {
            match e {
                WorkerEvent::FellBack { reason, gpu_gone } => {
                    self.output.backend = Backend::Cpu;
                    self.link.fell_back_to_cpu();
                    if gpu_gone {
                        self.output.gpu_unavailable = Some(format!("is gone: {reason}"));
                    }
                    self.notice =
                        Some(Notice::error(format!("GPU backend unavailable, rendering on the CPU: {reason}")));
                }
                WorkerEvent::ReadBack { image } => {
                    if std::mem::take(&mut self.pending_screenshot) {
                        self.write_screenshot(image);
                    }
                }
            }
        }
        let snap = self.link.worker.snapshot();
        if snap.serial != self.shown.serial {
            self.shown.serial = snap.serial;
            if let Some(ShownImage::Cpu { size, rgba }) = &snap.image {
                let image = egui::ColorImage::from_rgba_unmultiplied(*size, rgba);
                match &mut self.shown.texture {
                    Some(t) => t.set(image, TextureOptions::NEAREST),
                    None => {
                        self.shown.texture = Some(ctx.load_texture("volscope-render", image, TextureOptions::NEAREST))
                    }
                }
            }
            if let Some(c) = self.link.changed_at
                && c.generation == snap.generation
            {
                self.shown.last_latency_ms = Some(c.at.elapsed().as_secs_f64() * 1e3);
                self.link.changed_at = None;
            }
            if let Some(m) = &mut self.measure {
                m.image_shown(snap.generation);
            }
        }
        // Recompute the probe when the pixel or the rendered scene changed.
        if let (Some(px), Some(scene)) = (self.probe.pixel, snap.scene.as_ref())
            && self.probe.computed_for != Some((snap.generation, px))
            && !snap.preview
        {
            self.probe.probe = probe_pixel(scene, px.0, px.1, self.output.width, self.output.height);
            self.probe.computed_for = Some((snap.generation, px));
        }
        self.shown.snapshot = snap;
    }

    /// Saves a screenshot once the worker has read the current image back.
    fn screenshot(&mut self) {
        self.pending_screenshot = true;
        self.link.worker.request_readback();
    }

    fn write_screenshot(&mut self, image: Option<Arc<RgbImage>>) {
        let Some(img) = image else {
            self.notice = Some(Notice::error("Nothing rendered yet to save"));
            return;
        };
        let now = SystemTime::now().duration_since(UNIX_EPOCH).map(|d| d.as_secs()).unwrap_or(0);
        let settings = DisplaySettings::of(&self.edit.scene.display);
        self.notice = Some(
            match save_screenshot(
                &self.output.screenshot_dir(),
                &img,
                &self.edit.scene,
                &self.edit.assets(),
                &settings,
                now,
            ) {
                Ok(s) => match self.save_lesson_probe_plot(&s.png) {
                    Ok(None) => Notice::info(format!("Saved {}, .exr and .toml", s.png.display())),
                    Ok(Some(plot)) => Notice::info(format!(
                        "Saved {}, .exr, .toml and the probe plot {}",
                        s.png.display(),
                        plot.display()
                    )),
                    Err(e) => {
                        Notice::error(format!("Saved {}, .exr and .toml; not the probe plot: {e}", s.png.display()))
                    }
                },
                Err(e) => Notice::error(format!("Screenshot not saved: {e}")),
            },
        );
    }

    /// In a lesson with a pinned probe, saves the probe plot beside the
    /// screenshot `png` as `<name>_probe.png` (never over an existing file);
    /// returns its path, or `None` outside a lesson or without a probe.
    fn save_lesson_probe_plot(&self, png: &std::path::Path) -> Result<Option<PathBuf>, String> {
        let (Some(_), Some(probe)) = (self.lessons.current, self.probe.probe.as_ref()) else { return Ok(None) };
        let stem = png.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        let path = png.with_file_name(format!("{stem}_probe.png"));
        let bytes = lessons::figures::plot_png(&lessons::probe_plot(probe))?;
        crate::output::write_atomically(&path, &bytes, false).map_err(|e| e.to_string())?;
        Ok(Some(path))
    }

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

    fn controls_ui(&mut self, ui: &mut Ui) {
        egui::CollapsingHeader::new("Scene").default_open(true).show(ui, |ui| {
            let outcome = scene_file_ui(ui, &mut self.edit);
            if outcome.loaded {
                // A new scene: the pinned ray, the open lesson and a lesson's
                // split screen belong to the old one.
                self.forget_scene_state();
            }
            if let Some(n) = outcome.notice {
                self.notice = Some(n);
            }
        });
        // An open lesson folds away the sections that hold none of its controls.
        let lesson = self.lessons.current.and_then(|i| lessons::all().get(i));
        let folding = lesson.filter(|_| !self.lessons.show_all);
        if let Some(l) = lesson {
            ui.horizontal(|ui| {
                ui.label(format!("Lesson {}: its controls are framed", l.number));
                ui.checkbox(&mut self.lessons.show_all, "show all controls")
                    .on_hover_text("Show every section of the panel, not only those the lesson uses");
            });
        }
        let shows = |section: Section| folding.is_none_or(|l| l.controls.iter().any(|k| Section::of(k) == section));
        let e = &mut self.edit;
        if shows(Section::Medium) {
            egui::CollapsingHeader::new("Medium")
                .default_open(true)
                .show(ui, |ui| medium_ui(ui, &mut e.scene, &mut e.rgb_a, &mut e.rgb_s, &e.vdb_grids));
        }
        if shows(Section::Integrator) {
            egui::CollapsingHeader::new("Integrator").default_open(true).show(ui, |ui| integrator_ui(ui, &mut e.scene));
        }
        if shows(Section::Light) {
            egui::CollapsingHeader::new("Light and display")
                .default_open(true)
                .show(ui, |ui| light_ui(ui, &mut e.scene));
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

    fn measure_step(&mut self, ctx: &egui::Context) {
        let Some(m) = &mut self.measure else { return };
        let s = &self.shown.snapshot;
        let render = format!("{:.1} ms/frame at {}x{}", s.frame_ms, self.output.width, self.output.height);
        match m.next(s.frames, &render) {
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
                    m.pending = Some(PendingChange { generation: self.link.generation(), at: Instant::now(), preview });
                }
            }
        }
        ctx.request_repaint();
    }

    fn sync(&mut self, pointer_down: bool) {
        let request = Request {
            scene: &self.edit.scene,
            assets: &self.edit.assets(),
            size: self.output.size(),
            max_spp: self.output.max_spp,
            backend: self.output.backend,
            display: display_of(&self.edit.scene, &self.compare),
        };
        self.link.sync(&request, pointer_down);
    }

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

impl eframe::App for ViewerApp {
    fn ui(&mut self, ui: &mut Ui, _frame: &mut eframe::Frame) {
        let start = Instant::now();
        let ctx = ui.ctx().clone();
        self.receive(&ctx);
        // Read outside `input`: the context's locks are not re-entrant.
        let typing = ctx.egui_wants_keyboard_input();
        let (reset, shot, unpin) = ui.input(|i| {
            (
                !typing && i.key_pressed(Key::R),
                i.modifiers.command && i.key_pressed(Key::S),
                !typing && i.key_pressed(Key::Escape),
            )
        });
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
        let keys = self.lessons.current.and_then(|i| lessons::all().get(i)).map_or(&[][..], |l| l.controls);
        super::highlight::set_highlights(&ctx, keys);

        // The Lessons toggle floats at the window's top right, over the image or
        // the probe panel: a bar of its own would take height from the panels.
        egui::Area::new(egui::Id::unique("lessons toggle")).anchor(egui::Align2::RIGHT_TOP, [-8.0, 6.0]).show(
            &ctx,
            |ui| {
                if ui
                    .selectable_label(self.lessons.shown, "Lessons")
                    .on_hover_text("Guided lessons: each loads a scene and checks its point on the live render")
                    .clicked()
                {
                    self.lessons.shown = !self.lessons.shown;
                }
            },
        );
        let mut shown = self.lessons.shown;
        let lesson = self.lessons.current.and_then(|i| lessons::all().get(i));
        // The lesson's figures, computed only while the window shows them.
        let plots = match (lesson, self.shown.snapshot.scene.as_ref()) {
            (Some(l), Some(scene)) if shown => (l.plots)(scene),
            _ => Vec::new(),
        };
        let split = match (&self.lessons.ab, self.compare.mode) {
            (Some(_), _) => SplitState::RenderingA,
            (None, CompareMode::Split) => SplitState::On,
            _ => SplitState::Off,
        };
        let checking = self.lessons.pending.is_some();
        // First placed low over the controls panel: the framed controls sit at
        // its top (the sections without them are folded away), and the image
        // and the probe stay in view.
        let action = egui::Window::new("Lessons")
            .open(&mut shown)
            .default_pos([8.0, 470.0])
            .default_width(480.0)
            .show(&ctx, |ui| {
                let shown = LessonShown { result: self.lessons.result.as_ref(), checking, plots: &plots, split };
                lessons_ui(ui, lessons::all(), self.lessons.current, &shown)
            })
            .and_then(|r| r.inner)
            .unwrap_or_default();
        self.lessons.shown = shown;
        if let Some(i) = action.open {
            self.open_lesson(i);
        } else if action.compare {
            self.start_ab();
        } else if action.split_off {
            self.lessons.ab = None;
            self.clear_compare();
        }
        self.advance_ab();

        if self.welcome {
            self.welcome_window(&ctx);
        }

        egui::Panel::bottom("status").show(ui, |ui| {
            let status = Status {
                snapshot: &self.shown.snapshot,
                output: &self.output,
                ui_ms: self.ui_ms,
                last_latency_ms: self.shown.last_latency_ms,
                source_label: &self.edit.source.label(),
                warnings: self.edit.scene.warnings(),
                notice: self.notice.as_ref(),
            };
            status_ui(ui, &status)
        });
        egui::Panel::left("controls").resizable(true).default_size(340.0).show(ui, |ui| {
            egui::ScrollArea::vertical().show(ui, |ui| self.controls_ui(ui));
        });
        self.highlighted = super::highlight::drawn_highlights(&ctx);
        if let Some(p) = self.probe.probe.clone() {
            egui::Panel::right("probe").resizable(true).default_size(380.0).show(ui, |ui| {
                ui.horizontal(|ui| {
                    ui.heading("Ray probe");
                    if ui.button("Unpin (Esc)").clicked() {
                        self.probe.unpin();
                    }
                });
                egui::ScrollArea::vertical().show(ui, |ui| probe_ui(ui, &p));
            });
        }
        let texture = self.texture_id();
        let placeholder = self.shown.snapshot.error.clone().unwrap_or_else(|| "Rendering...".into());
        egui::CentralPanel::default()
            .show(ui, |ui| image_ui(ui, texture, &placeholder, &self.output, &mut self.edit.scene, &mut self.probe));

        let measuring_drag = self.measure.as_ref().is_some_and(Measure::holds_pointer);
        let pointer_down = ui.input(|i| i.pointer.any_down()) || measuring_drag;
        self.sync(pointer_down);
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
