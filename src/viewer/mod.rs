//! The interactive viewer: an eframe window with a parameter panel, the
//! progressive image, a status bar and the ray probe. The renderer knows nothing
//! of it; it drives the library through [`worker::RenderWorker`], which renders
//! through [`crate::backend`].
//!
//! The pieces: [`app`] composes the sub-states of [`state`] and draws the panels,
//! one file each (`*_ui.rs`); [`link`] decides when to send a job; [`worker`]
//! renders and publishes snapshots; [`measure`] is the `--measure` harness.

mod app;
pub mod backend_choice;
mod convergence_ui;
mod denoise_ui;
mod extinction_ui;
mod gpu_display;
mod grid_roles_ui;
mod highlight;
mod image_ui;
mod integrator_ui;
mod lessons_ui;
mod light_ui;
pub mod link;
mod log_slider;
pub mod measure;
mod medium_ui;
pub mod messages;
mod options;
pub mod orbit;
mod output_ui;
mod probe_ui;
mod probe_volpath_ui;
mod ray_march_ui;
mod sampler_ui;
mod scene_file_ui;
pub mod screenshot;
mod smoke_ui;
mod split_overlay_ui;
pub mod state;
mod status_ui;
pub mod timeline_ui;
mod up_axis_ui;
mod volpath_ui;
mod welcome_ui;
mod widgets;
pub mod worker;

pub use crate::backend::Backend;
pub use app::{ViewerApp, ViewerOptions};
pub use backend_choice::BackendChoice;

/// Opens the window and runs until it is closed. Tries the wgpu renderer first
/// and falls back to OpenGL (glow) if no wgpu adapter or surface is available.
pub fn open_window(options: ViewerOptions) -> Result<(), eframe::Error> {
    let native = |renderer| {
        let mut wgpu_options = eframe::egui_wgpu::WgpuConfiguration::default();
        if let eframe::egui_wgpu::WgpuSetup::CreateNew(setup) = &mut wgpu_options.wgpu_setup {
            // The GPU backend renders on the window's device: ask for its limits.
            setup.device_descriptor = std::sync::Arc::new(crate::gpu::device_descriptor);
        }
        eframe::NativeOptions {
            viewport: egui::ViewportBuilder::default().with_inner_size([1280.0, 820.0]).with_title("volscope"),
            renderer,
            wgpu_options,
            ..Default::default()
        }
    };
    let o = options.clone();
    let first = eframe::run_native(
        "volscope",
        native(eframe::Renderer::Wgpu),
        Box::new(move |cc| Ok(Box::new(ViewerApp::new(cc, o)))),
    );
    match first {
        Err(e) if !matches!(e, eframe::Error::AppCreation(_)) => {
            eprintln!("volscope: wgpu renderer unavailable ({e}); trying OpenGL");
            eframe::run_native(
                "volscope",
                native(eframe::Renderer::Glow),
                Box::new(move |cc| Ok(Box::new(ViewerApp::new(cc, options)))),
            )
        }
        other => other,
    }
}
