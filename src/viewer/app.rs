//! `ViewerApp`: the eframe application. Each UI frame it lays out the panel, the
//! image and the status bar, compares the edited scene with the one last sent to
//! the worker and, if anything changed, submits a new job at once (a preview job
//! while the pointer is held down on a control, the full job when it is released).
//! Finished frames are picked up from the worker without waiting: CPU frames are
//! uploaded to one egui texture; GPU frames are already in a wgpu texture that
//! the worker registered with egui's renderer, and only its id crosses over.

use super::convergence_ui::{compare_ui, convergence_plots_ui};
use super::orbit::orbit;
use super::panel::{camera_ui, integrator_ui, light_ui, medium_ui};
use super::probe_ui::probe_ui;
use super::screenshot::save_screenshot;
pub use super::worker::Backend;
use super::worker::{CompareMode, ConvergencePoint, Display, GpuTarget, Job, RenderWorker};
use crate::probe::{Probe, probe_pixel};
use crate::render_scene::AssetSource;
use crate::scene::Scene;
use egui::{Key, Sense, TextureHandle, TextureOptions, Ui};
use std::path::PathBuf;
use std::time::{Instant, SystemTime, UNIX_EPOCH};

/// How the viewer starts.
#[derive(Clone, Debug)]
pub struct ViewerOptions {
    /// The scene.
    pub scene: Scene,
    /// Where its grid paths resolve.
    pub assets: AssetSource,
    /// A name for the status bar (file path or preset).
    pub source_label: String,
    /// Render resolution.
    pub width: u32,
    /// Render resolution.
    pub height: u32,
    /// Folder for screenshots.
    pub screenshot_dir: PathBuf,
    /// Run the built-in timing measurement with this many changes, print it, exit.
    pub measure_changes: Option<u32>,
    /// The backend to start on; [`Backend::Gpu`] (the default) falls back to the
    /// CPU when the window has no wgpu device.
    pub backend: Backend,
}

impl ViewerOptions {
    /// Options for an embedded preset at 512x512, screenshots in the current folder.
    pub fn preset(name: &str) -> Result<Self, crate::LoadError> {
        let text = crate::presets::preset_text(name)?;
        let scene = crate::scene::load::parse_scene(text, name)?;
        Ok(Self {
            scene,
            assets: AssetSource::Embedded,
            source_label: format!("preset {name}"),
            width: 512,
            height: 512,
            screenshot_dir: PathBuf::from("."),
            measure_changes: None,
            backend: Backend::Gpu,
        })
    }
}

/// A message under the status bar.
struct Notice {
    text: String,
    error: bool,
    at: Instant,
}

/// Built-in measurement of UI frame time and change-to-image latency.
struct Measure {
    changes_left: u32,
    pending: Option<(u64, Instant, bool)>,
    latencies_full_ms: Vec<f64>,
    latencies_preview_ms: Vec<f64>,
    ui_ms: Vec<f64>,
    next_change_at: Instant,
}

/// The viewer application.
pub struct ViewerApp {
    scene: Scene,
    initial_scene: Scene,
    assets: AssetSource,
    source_label: String,
    width: u32,
    height: u32,
    fit: bool,
    max_spp: u32,
    backend: Backend,
    /// Why the GPU backend cannot be chosen, when it cannot.
    gpu_unavailable: Option<String>,
    shown_backend: Backend,
    gpu_texture: Option<(egui::TextureId, [usize; 2])>,
    /// A screenshot waiting for the GPU image: the readback count when asked.
    pending_screenshot: Option<u64>,
    rgb_a: bool,
    rgb_s: bool,
    worker: RenderWorker,
    generation: u64,
    sent: Option<(Scene, u32, u32, u32, Backend)>,
    sent_preview: bool,
    sent_display: Display,
    texture: Option<TextureHandle>,
    shown_generation: u64,
    shown_preview: bool,
    frames: u32,
    frame_ms: f64,
    samples_per_sec: f64,
    build_ms: f64,
    error: Option<String>,
    grid_resolution: Option<[u32; 3]>,
    probe_pixel: Option<(u32, u32)>,
    probe: Option<Probe>,
    probe_key: Option<(u64, (u32, u32))>,
    screenshot_dir: String,
    scene_path: String,
    notice: Option<Notice>,
    ui_ms: f64,
    changed_at: Option<(u64, Instant)>,
    last_latency_ms: Option<f64>,
    measure: Option<Measure>,
    compare: CompareMode,
    difference_gain: f32,
    reference_label: Option<String>,
    history: Vec<ConvergencePoint>,
}

fn display_of(scene: &Scene, compare: CompareMode, difference_gain: f32) -> Display {
    Display { exposure: scene.render.exposure as f32, tonemap: scene.render.tonemap, compare, difference_gain }
}

impl ViewerApp {
    /// Creates the app and starts its render worker.
    pub fn new(cc: &eframe::CreationContext<'_>, o: ViewerOptions) -> Self {
        let ctx = cc.egui_ctx.clone();
        let gpu = cc.wgpu_render_state.as_ref().map(GpuTarget::from_render_state);
        let gpu_unavailable = gpu.is_none().then(|| "needs the wgpu renderer; this window runs on OpenGL".to_string());
        let backend = if gpu.is_some() { o.backend } else { Backend::Cpu };
        let worker =
            RenderWorker::start(display_of(&o.scene, CompareMode::Off, 10.0), gpu, move || ctx.request_repaint());
        let rgb = |v: &crate::scene::Rgb| !v.is_grey();
        Self {
            rgb_a: rgb(&o.scene.medium.sigma_a),
            rgb_s: rgb(&o.scene.medium.sigma_s),
            initial_scene: o.scene.clone(),
            sent_display: display_of(&o.scene, CompareMode::Off, 10.0),
            compare: CompareMode::Off,
            difference_gain: 10.0,
            reference_label: None,
            history: Vec::new(),
            scene: o.scene,
            assets: o.assets,
            source_label: o.source_label,
            width: o.width,
            height: o.height,
            fit: true,
            max_spp: 4096,
            backend,
            gpu_unavailable,
            shown_backend: Backend::Cpu,
            gpu_texture: None,
            pending_screenshot: None,
            worker,
            generation: 0,
            sent: None,
            sent_preview: false,
            texture: None,
            shown_generation: 0,
            shown_preview: false,
            frames: 0,
            frame_ms: 0.0,
            samples_per_sec: 0.0,
            build_ms: 0.0,
            error: None,
            grid_resolution: None,
            probe_pixel: None,
            probe: None,
            probe_key: None,
            screenshot_dir: o.screenshot_dir.display().to_string(),
            scene_path: String::new(),
            notice: None,
            ui_ms: 0.0,
            changed_at: None,
            last_latency_ms: None,
            measure: o.measure_changes.map(|n| Measure {
                changes_left: n,
                pending: None,
                latencies_full_ms: Vec::new(),
                latencies_preview_ms: Vec::new(),
                ui_ms: Vec::new(),
                next_change_at: Instant::now() + std::time::Duration::from_secs(3),
            }),
        }
    }

    /// The scene being edited.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// Mutable access to the scene (tests and scripts).
    pub fn scene_mut(&mut self) -> &mut Scene {
        &mut self.scene
    }

    /// Generation of the latest job sent to the worker.
    pub fn generation(&self) -> u64 {
        self.generation
    }

    /// Generation and frame count of the image on screen.
    pub fn shown(&self) -> (u64, u32, bool) {
        (self.shown_generation, self.frames, self.shown_preview)
    }

    /// The backend chosen in the panel.
    pub fn backend(&self) -> Backend {
        self.backend
    }

    /// The backend that rendered the image on screen, and whether it is shown
    /// straight from the GPU's texture.
    pub fn shown_backend(&self) -> (Backend, bool) {
        (self.shown_backend, self.gpu_texture.is_some())
    }

    /// The convergence history of the accumulation on screen.
    pub fn history(&self) -> &[ConvergencePoint] {
        &self.history
    }

    /// The pinned probe, if any.
    pub fn probe(&self) -> Option<&Probe> {
        self.probe.as_ref()
    }

    /// The last notice text and whether it is an error.
    pub fn notice(&self) -> Option<(&str, bool)> {
        self.notice.as_ref().map(|n| (n.text.as_str(), n.error))
    }

    /// Sets the screenshot folder.
    pub fn set_screenshot_dir(&mut self, dir: &std::path::Path) {
        self.screenshot_dir = dir.display().to_string();
    }

    fn notify(&mut self, text: impl Into<String>, error: bool) {
        self.notice = Some(Notice { text: text.into(), error, at: Instant::now() });
    }

    /// Sends a job if the scene or resolution changed since the last one.
    fn sync_worker(&mut self, pointer_down: bool) {
        let key = (self.scene.clone(), self.width, self.height, self.max_spp, self.backend);
        let display = display_of(&self.scene, self.compare, self.difference_gain);
        if display != self.sent_display {
            self.worker.set_display(display);
            self.sent_display = display;
        }
        // Exposure and tone map only change the display: compare without them.
        let strip = |s: &Scene| {
            let mut s = s.clone();
            s.render.exposure = 0.0;
            s.render.tonemap = Default::default();
            s
        };
        let changed = match &self.sent {
            None => true,
            Some((s, w, h, m, b)) => strip(s) != strip(&key.0) || (*w, *h, *m, *b) != (key.1, key.2, key.3, key.4),
        };
        let preview = changed && pointer_down && self.sent.is_some();
        let release = !pointer_down && self.sent_preview;
        if changed || release {
            self.generation += 1;
            self.worker.submit(Job {
                backend: self.backend,
                scene: self.scene.clone(),
                assets: self.assets.clone(),
                width: self.width,
                height: self.height,
                preview,
                max_spp: self.max_spp,
                generation: self.generation,
            });
            self.sent = Some(key);
            self.sent_preview = preview;
            self.changed_at = Some((self.generation, Instant::now()));
        }
    }

    /// Takes a new frame from the worker, if there is one.
    fn receive(&mut self, ctx: &egui::Context) {
        let Ok(mut s) = self.worker.shared().lock() else { return };
        self.error = s.error.clone();
        if let Some(why) = s.fallback.take() {
            self.backend = Backend::Cpu;
            self.sent = None;
            drop(s);
            self.notify(format!("GPU backend unavailable, rendering on the CPU: {why}"), true);
            return;
        }
        if let Some(asked) = self.pending_screenshot
            && s.readbacks > asked
        {
            self.pending_screenshot = None;
            drop(s);
            self.write_screenshot();
            return;
        }
        let gpu_frame = std::mem::take(&mut s.gpu_frame_ready);
        let fresh = if let Some((w, h, rgba)) = s.display_rgba.take() {
            let image = egui::ColorImage::from_rgba_unmultiplied([w, h], &rgba);
            match &mut self.texture {
                Some(t) => t.set(image, TextureOptions::NEAREST),
                None => self.texture = Some(ctx.load_texture("volscope-render", image, TextureOptions::NEAREST)),
            }
            self.gpu_texture = None;
            true
        } else if gpu_frame {
            self.gpu_texture = s.gpu_texture;
            true
        } else {
            false
        };
        self.shown_backend = s.backend;
        if fresh {
            if let Some((g, at)) = self.changed_at
                && g == s.generation
            {
                self.last_latency_ms = Some(at.elapsed().as_secs_f64() * 1e3);
                self.changed_at = None;
            }
            if let Some(m) = &mut self.measure
                && let Some((g, at, preview)) = m.pending
                && g == s.generation
            {
                let ms = at.elapsed().as_secs_f64() * 1e3;
                if preview {
                    m.latencies_preview_ms.push(ms)
                } else {
                    m.latencies_full_ms.push(ms)
                }
                m.pending = None;
                m.next_change_at = Instant::now() + std::time::Duration::from_millis(700);
            }
            self.shown_generation = s.generation;
            self.shown_preview = s.preview;
        }
        if self.history.len() != s.history.len() {
            self.history = s.history.clone();
        }
        self.frames = s.frames;
        self.frame_ms = s.frame_ms;
        self.samples_per_sec = s.samples_per_sec;
        self.build_ms = s.build_ms;
        self.grid_resolution = s.scene.as_ref().and_then(|sc| match (&sc.scene.medium.density, &sc.medium.density) {
            (crate::scene::DensityDesc::Grid(_), crate::density::Density::Grid(g)) => Some(g.resolution().to_array()),
            _ => None,
        });
        // Recompute the probe when the pixel or the rendered scene changed.
        if let (Some(px), Some(scene)) = (self.probe_pixel, s.scene.clone())
            && self.probe_key != Some((s.generation, px))
            && !s.preview
        {
            self.probe = probe_pixel(&scene, px.0, px.1, self.width, self.height);
            self.probe_key = Some((s.generation, px));
        }
    }

    /// Saves a screenshot; on the GPU backend it first asks the worker for the
    /// current image and saves when the answer arrives (see `receive`).
    fn screenshot(&mut self) {
        if self.shown_backend == Backend::Gpu {
            let asked = self.worker.shared().lock().map(|s| s.readbacks).unwrap_or(0);
            self.pending_screenshot = Some(asked);
            self.worker.request_readback();
            return;
        }
        self.write_screenshot();
    }

    fn write_screenshot(&mut self) {
        let linear = self.worker.shared().lock().ok().and_then(|s| s.linear.clone());
        let Some(img) = linear else {
            self.notify("Nothing rendered yet to save", true);
            return;
        };
        let now = SystemTime::now().duration_since(UNIX_EPOCH).map(|d| d.as_secs()).unwrap_or(0);
        let d = display_of(&self.scene, CompareMode::Off, 1.0);
        match save_screenshot(
            std::path::Path::new(&self.screenshot_dir),
            &img,
            &self.scene,
            &self.assets,
            d.exposure,
            d.tonemap,
            now,
        ) {
            Ok(s) => self.notify(format!("Saved {}, .exr and .toml", s.png.display()), false),
            Err(e) => self.notify(format!("Screenshot not saved: {e}"), true),
        }
    }

    fn scene_file_ui(&mut self, ui: &mut Ui) {
        ui.horizontal(|ui| {
            let current = self.source_label.clone();
            egui::ComboBox::from_label("preset").selected_text(current).show_ui(ui, |ui| {
                for (name, _) in crate::presets::PRESETS {
                    if ui.selectable_label(false, *name).clicked() {
                        match ViewerOptions::preset(name) {
                            Ok(o) => self.load(o.scene, o.assets, o.source_label),
                            Err(e) => self.notify(e.to_string(), true),
                        }
                    }
                }
            });
        });
        ui.horizontal(|ui| {
            let l = ui.label("file");
            ui.text_edit_singleline(&mut self.scene_path).labelled_by(l.id).on_hover_text("Path of a scene TOML file");
        });
        ui.horizontal(|ui| {
            if ui.button("Open").on_hover_text("Load the scene file named above").clicked() {
                let path = PathBuf::from(&self.scene_path);
                match std::fs::read_to_string(&path).map_err(|e| format!("reading {}: {e}", path.display())).and_then(
                    |t| crate::scene::load::parse_scene(&t, &path.display().to_string()).map_err(|e| e.to_string()),
                ) {
                    Ok(scene) => {
                        let dir = path.parent().map(|p| p.to_path_buf()).unwrap_or_default();
                        self.load(scene, AssetSource::Dir(dir), path.display().to_string());
                    }
                    Err(e) => self.notify(e, true),
                }
            }
            if ui
                .button("Save as")
                .on_hover_text("Write the current parameters to the file named above (never overwrites)")
                .clicked()
            {
                let path = PathBuf::from(&self.scene_path);
                let result = self.scene.to_toml().map_err(|e| e.to_string()).and_then(|t| {
                    crate::output::write_atomically(&path, t.as_bytes(), false).map_err(|e| e.to_string())
                });
                match result {
                    Ok(()) => self.notify(format!("Saved {}", path.display()), false),
                    Err(e) => self.notify(e, true),
                }
            }
        });
    }

    fn load(&mut self, scene: Scene, assets: AssetSource, label: String) {
        self.rgb_a = !scene.medium.sigma_a.is_grey();
        self.rgb_s = !scene.medium.sigma_s.is_grey();
        self.initial_scene = scene.clone();
        self.scene = scene;
        self.assets = assets;
        self.source_label = label;
        self.probe_pixel = None;
        self.probe = None;
    }

    fn output_ui(&mut self, ui: &mut Ui) {
        ui.horizontal(|ui| {
            let l = ui.label("resolution");
            ui.add(egui::DragValue::new(&mut self.width).range(16..=4096).suffix(" px")).labelled_by(l.id);
            ui.label("x");
            ui.add(egui::DragValue::new(&mut self.height).range(16..=4096).suffix(" px"));
        })
        .response
        .on_hover_text("Render resolution (independent of the window)");
        ui.checkbox(&mut self.fit, "fit to window")
            .on_hover_text("Scale the image to the panel; off shows one image pixel per screen pixel");
        ui.add(egui::Slider::new(&mut self.max_spp, 1..=65536).logarithmic(true).text("max spp"))
            .on_hover_text("Stop accumulating after this many samples per pixel");
        ui.horizontal(|ui| {
            let name = |b: Backend| match b {
                Backend::Cpu => "CPU (rayon)",
                Backend::Gpu => "GPU (wgpu compute)",
            };
            egui::ComboBox::from_label("backend").selected_text(name(self.backend)).show_ui(ui, |ui| {
                ui.selectable_value(&mut self.backend, Backend::Cpu, name(Backend::Cpu))
                    .on_hover_text("The reference renderer, on all cores");
                let gpu_ok = self.gpu_unavailable.is_none();
                let r =
                    ui.add_enabled(gpu_ok, egui::Button::selectable(self.backend == Backend::Gpu, name(Backend::Gpu)));
                let r = match &self.gpu_unavailable {
                    Some(why) => r.on_disabled_hover_text(format!("The GPU backend {why}")),
                    None => r.on_hover_text("Compute shaders on the window's GPU; the image stays on the GPU"),
                };
                if r.clicked() {
                    self.backend = Backend::Gpu;
                }
            });
        })
        .response
        .on_hover_text("Which renderer accumulates the image; both give the same image");
        ui.separator();
        ui.horizontal(|ui| {
            let l = ui.label("screenshots to");
            ui.text_edit_singleline(&mut self.screenshot_dir).labelled_by(l.id).on_hover_text("Folder for screenshots");
        });
        if ui
            .button("Save screenshot (Ctrl+S)")
            .on_hover_text("PNG of what is shown, EXR of the linear radiance, TOML of the scene")
            .clicked()
        {
            self.screenshot();
        }
    }

    fn convergence_ui(&mut self, ui: &mut Ui) {
        convergence_plots_ui(ui, &self.history);
        ui.separator();
        let mut clear = false;
        let store =
            compare_ui(ui, &mut self.compare, &mut self.difference_gain, self.reference_label.as_deref(), &mut clear);
        if store {
            let linear = self.worker.shared().lock().ok().and_then(|s| if s.preview { None } else { s.linear.clone() });
            match linear {
                Some(img) => {
                    self.reference_label = Some(format!("{} spp of generation {}", self.frames, self.shown_generation));
                    self.worker.set_reference(Some(img));
                }
                None => self.notify("No full-resolution image to store yet", true),
            }
        }
        if clear {
            self.reference_label = None;
            self.compare = CompareMode::Off;
            self.worker.set_reference(None);
        }
    }

    fn image_ui(&mut self, ui: &mut Ui) {
        let id = match (self.gpu_texture, &self.texture) {
            (Some((id, _)), _) => id,
            (None, Some(t)) => t.id(),
            (None, None) => {
                ui.centered_and_justified(|ui| ui.label(self.error.clone().unwrap_or_else(|| "Rendering...".into())));
                return;
            }
        };
        let aspect = self.width as f32 / self.height as f32;
        let avail = ui.available_size();
        let size = if self.fit {
            let w = avail.x.min(avail.y * aspect);
            egui::vec2(w, w / aspect)
        } else {
            egui::vec2(self.width as f32, self.height as f32) / ui.ctx().pixels_per_point()
        };
        let resp = egui::ScrollArea::both()
            .show(ui, |ui| ui.add(egui::Image::new((id, size)).sense(Sense::click_and_drag())))
            .inner
            .on_hover_text("Drag to orbit, wheel to zoom, click to probe a ray, R to reset the camera");
        if resp.dragged() {
            let d = resp.drag_delta();
            let c = &mut self.scene.camera;
            c.eye = orbit(c.eye, c.target, -d.x as f64 * 0.4, d.y as f64 * 0.4, 1.0);
        }
        if resp.hovered() {
            let scroll = ui.input(|i| i.smooth_scroll_delta.y);
            if scroll != 0.0 {
                let c = &mut self.scene.camera;
                c.eye = orbit(c.eye, c.target, 0.0, 0.0, (-scroll as f64 * 0.002).exp());
            }
        }
        if resp.clicked()
            && let Some(p) = resp.interact_pointer_pos()
        {
            let rel = (p - resp.rect.min) / resp.rect.size();
            let x = ((rel.x * self.width as f32) as u32).min(self.width - 1);
            let y = ((rel.y * self.height as f32) as u32).min(self.height - 1);
            self.probe_pixel = Some((x, y));
            self.probe_key = None;
        }
        if let Some((x, y)) = self.probe_pixel {
            let r = resp.rect;
            let at = r.min
                + egui::vec2(
                    (x as f32 + 0.5) / self.width as f32 * r.width(),
                    (y as f32 + 0.5) / self.height as f32 * r.height(),
                );
            ui.painter().circle_stroke(at, 5.0, egui::Stroke::new(1.5, egui::Color32::YELLOW));
        }
    }

    fn status_ui(&self, ui: &mut Ui) {
        ui.horizontal_wrapped(|ui| {
            let res = if self.shown_preview {
                format!(
                    "{}x{} preview",
                    (self.width / super::worker::PREVIEW_DIVISOR).max(1),
                    (self.height / super::worker::PREVIEW_DIVISOR).max(1)
                )
            } else {
                format!("{}x{}", self.width, self.height)
            };
            ui.label(format!("{} / {} spp", self.frames, self.max_spp));
            ui.separator();
            ui.label(format!("{:.1} ms/frame", self.frame_ms));
            ui.separator();
            ui.label(format!("{:.2} M samples/s", self.samples_per_sec / 1e6));
            ui.separator();
            ui.label(res);
            ui.separator();
            ui.label(match self.shown_backend {
                Backend::Cpu => "CPU",
                Backend::Gpu => "GPU",
            })
            .on_hover_text("The backend that rendered the image on screen");
            ui.separator();
            ui.label(format!("UI {:.1} ms", self.ui_ms)).on_hover_text("Time spent building this UI frame");
            if let Some(l) = self.last_latency_ms {
                ui.separator();
                ui.label(format!("change to image {l:.0} ms"))
                    .on_hover_text("From the last parameter change to its first image on screen");
            }
            ui.separator();
            ui.label(format!("build {:.0} ms", self.build_ms))
                .on_hover_text("Validating the scene and baking its grids");
            ui.separator();
            ui.label(&self.source_label);
        });
        if let Some(e) = &self.error {
            ui.colored_label(ui.visuals().error_fg_color, e);
        }
        for w in self.scene.warnings() {
            ui.colored_label(ui.visuals().warn_fg_color, w);
        }
        if let Some(n) = &self.notice
            && n.at.elapsed().as_secs() < 10
        {
            let c = if n.error { ui.visuals().error_fg_color } else { ui.visuals().text_color() };
            ui.colored_label(c, &n.text);
        }
    }

    fn measure_step(&mut self, ctx: &egui::Context) {
        let Some(m) = &mut self.measure else { return };
        if m.pending.is_none() && Instant::now() >= m.next_change_at && self.frames > 0 {
            if m.changes_left == 0 {
                let stats = |v: &mut Vec<f64>| {
                    v.sort_by(f64::total_cmp);
                    let q = |f: f64| v.get(((v.len() as f64 - 1.0) * f).round() as usize).copied().unwrap_or(f64::NAN);
                    format!("median {:.1} ms, p95 {:.1} ms, max {:.1} ms over {}", q(0.5), q(0.95), q(1.0), v.len())
                };
                println!("ui frame time while rendering: {}", stats(&mut m.ui_ms));
                println!("change to first full-resolution image: {}", stats(&mut m.latencies_full_ms));
                println!("change to first preview image: {}", stats(&mut m.latencies_preview_ms));
                println!("render: {:.1} ms/frame at {}x{}", self.frame_ms, self.width, self.height);
                ctx.send_viewport_cmd(egui::ViewportCommand::Close);
                self.measure = None;
                return;
            }
            m.changes_left -= 1;
            let preview = m.changes_left % 2 == 1;
            let s = &mut self.scene.medium.sigma_s;
            *s = crate::scene::Rgb(s.0.map(|v| if m.changes_left % 4 < 2 { v * 1.05 } else { v / 1.05 }));
            // Send now, as a drag (preview) or a release (full) would.
            self.sync_worker(preview);
            if let Some(m) = &mut self.measure {
                m.pending = Some((self.generation, Instant::now(), preview));
            }
        }
        ctx.request_repaint();
    }
}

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
            self.scene.camera = self.initial_scene.camera.clone();
        }
        if shot {
            self.screenshot();
        }
        if unpin {
            self.probe_pixel = None;
            self.probe = None;
        }

        egui::Panel::bottom("status").show(ui, |ui| self.status_ui(ui));
        egui::Panel::left("controls").resizable(true).default_size(340.0).show(ui, |ui| {
            egui::ScrollArea::vertical().show(ui, |ui| {
                egui::CollapsingHeader::new("Scene").default_open(true).show(ui, |ui| self.scene_file_ui(ui));
                egui::CollapsingHeader::new("Medium")
                    .default_open(true)
                    .show(ui, |ui| medium_ui(ui, &mut self.scene, &mut self.rgb_a, &mut self.rgb_s));
                egui::CollapsingHeader::new("Integrator")
                    .default_open(true)
                    .show(ui, |ui| integrator_ui(ui, &mut self.scene));
                egui::CollapsingHeader::new("Light and display")
                    .default_open(true)
                    .show(ui, |ui| light_ui(ui, &mut self.scene));
                egui::CollapsingHeader::new("Camera").default_open(false).show(ui, |ui| {
                    if camera_ui(ui, &mut self.scene) {
                        self.scene.camera = self.initial_scene.camera.clone();
                    }
                });
                egui::CollapsingHeader::new("Output").default_open(true).show(ui, |ui| self.output_ui(ui));
                egui::CollapsingHeader::new("Convergence").default_open(false).show(ui, |ui| self.convergence_ui(ui));
            });
        });
        if let Some(p) = self.probe.clone() {
            egui::Panel::right("probe").resizable(true).default_size(380.0).show(ui, |ui| {
                ui.horizontal(|ui| {
                    ui.heading("Ray probe");
                    if ui.button("Unpin (Esc)").clicked() {
                        self.probe_pixel = None;
                        self.probe = None;
                    }
                });
                egui::ScrollArea::vertical().show(ui, |ui| probe_ui(ui, &p));
            });
        }
        egui::CentralPanel::default().show(ui, |ui| self.image_ui(ui));

        // A measured "drag" holds the pointer down until its preview arrives.
        let measuring_drag = self.measure.as_ref().is_some_and(|m| m.pending.is_some_and(|p| p.2));
        let pointer_down = ui.input(|i| i.pointer.any_down()) || measuring_drag;
        self.sync_worker(pointer_down);
        self.measure_step(&ctx);
        let ms = start.elapsed().as_secs_f64() * 1e3;
        self.ui_ms = ms;
        if let Some(m) = &mut self.measure {
            m.ui_ms.push(ms);
        }
    }
}
