//! The Output panel: resolution, fit, the spp cap, the backend and screenshots.

use super::state::OutputSettings;
use crate::backend::Backend;
use crate::limits::panel;
use egui::Ui;

fn backend_name(b: Backend) -> &'static str {
    match b {
        Backend::Cpu => "CPU (rayon)",
        Backend::Gpu => "GPU (wgpu compute)",
    }
}

/// Draws the panel; returns true when "save screenshot" was clicked.
pub fn output_ui(ui: &mut Ui, out: &mut OutputSettings) -> bool {
    ui.horizontal(|ui| {
        let l = ui.label("resolution");
        ui.add(egui::DragValue::new(&mut out.width).range(panel::RESOLUTION_PX).suffix(" px")).labelled_by(l.id);
        ui.label("x");
        ui.add(egui::DragValue::new(&mut out.height).range(panel::RESOLUTION_PX).suffix(" px"));
    })
    .response
    .on_hover_text("Render resolution (independent of the window)");
    ui.checkbox(&mut out.fit, "fit to window")
        .on_hover_text("Scale the image to the panel; off shows one image pixel per screen pixel");
    ui.add(egui::Slider::new(&mut out.max_spp, panel::MAX_SPP).logarithmic(true).text("max spp"))
        .on_hover_text("Stop accumulating after this many samples per pixel");
    let before = out.backend;
    ui.horizontal(|ui| {
        egui::ComboBox::from_label("backend").selected_text(backend_name(out.backend)).show_ui(ui, |ui| {
            ui.selectable_value(&mut out.backend, Backend::Cpu, backend_name(Backend::Cpu))
                .on_hover_text("The reference renderer, on all cores");
            let gpu_ok = out.gpu_unavailable.is_none();
            let r = ui
                .add_enabled(gpu_ok, egui::Button::selectable(out.backend == Backend::Gpu, backend_name(Backend::Gpu)));
            let r = match &out.gpu_unavailable {
                Some(why) => r.on_disabled_hover_text(format!("The GPU backend {why}")),
                None => r.on_hover_text("Compute shaders on the window's GPU; the image stays on the GPU"),
            };
            if r.clicked() {
                out.backend = Backend::Gpu;
            }
        });
    })
    .response
    .on_hover_text("Which renderer accumulates the image; both give the same image");
    if out.backend != before {
        out.backend_why = "chosen in the panel".into();
    }
    ui.separator();
    ui.horizontal(|ui| {
        let l = ui.label("screenshots to");
        ui.text_edit_singleline(&mut out.screenshot_dir).labelled_by(l.id).on_hover_text("Folder for screenshots");
    });
    ui.button("Save screenshot (Ctrl+S)")
        .on_hover_text("PNG of what is shown, EXR of the linear radiance, TOML of the scene")
        .clicked()
}
