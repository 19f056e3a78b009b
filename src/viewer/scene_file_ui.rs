//! The Scene panel: pick a preset, open a scene file or a grid file (`.vdb`,
//! `.vol`, shown by a scene of its own),
//! save the current parameters as a new file (never overwriting one).

use super::state::{Notice, SceneEdit};
use crate::SceneSource;
use crate::scene::DensityDesc;
use egui::Ui;
use std::path::{Path, PathBuf};

/// What the Scene panel did this frame.
#[derive(Debug, Default)]
pub struct SceneFileOutcome {
    /// A new scene was loaded (a preset or a file).
    pub loaded: bool,
    /// A message for the status bar.
    pub notice: Option<Notice>,
}

/// Draws the panel.
pub fn scene_file_ui(ui: &mut Ui, edit: &mut SceneEdit) -> SceneFileOutcome {
    let mut notice = None;
    let mut loaded = false;
    ui.horizontal(|ui| {
        let current = edit.source.label();
        egui::ComboBox::from_label("preset").selected_text(current).show_ui(ui, |ui| {
            for (name, _) in crate::presets::PRESETS {
                if ui.selectable_label(false, *name).clicked() {
                    match edit.load(SceneSource::preset(name)) {
                        Ok(()) => loaded = true,
                        Err(e) => notice = Some(Notice::error(e.to_string())),
                    }
                }
            }
        });
    });
    ui.horizontal(|ui| {
        let l = ui.label("file");
        ui.text_edit_singleline(&mut edit.scene_path)
            .labelled_by(l.id)
            .on_hover_text("Path of a scene file (.toml), or of a grid file (OpenVDB .vdb, Mitsuba .vol) to open as a scene of its own");
    });
    ui.horizontal(|ui| {
        if ui
            .button("Open")
            .on_hover_text("Open the scene file (.toml) or grid file (.vdb, .vol) named above")
            .clicked()
        {
            let o = open_path(edit, &PathBuf::from(&edit.scene_path));
            loaded |= o.loaded;
            if o.notice.is_some() {
                notice = o.notice;
            }
        }
        if ui
            .button("Save as")
            .on_hover_text("Write the current parameters to the file named above (never overwrites)")
            .clicked()
        {
            let path = PathBuf::from(&edit.scene_path);
            let result =
                edit.scene.to_toml().map_err(|e| e.to_string()).and_then(|t| {
                    crate::output::write_atomically(&path, t.as_bytes(), false).map_err(|e| e.to_string())
                });
            notice = Some(match result {
                Ok(()) => Notice::info(format!("Saved {}", path.display())),
                Err(e) => Notice::error(e),
            });
        }
    });
    SceneFileOutcome { loaded, notice }
}

/// What the Open button does with `path`: a scene file (`.toml`) replaces
/// the scene, a grid file (`.vdb`, `.vol`) opens as a scene of its own (see
/// [`crate::grid_scene`]); anything else is refused with a message naming what
/// opens. A failure leaves the scene as it was.
pub fn open_path(edit: &mut SceneEdit, path: &Path) -> SceneFileOutcome {
    let failed = |e: crate::LoadError| SceneFileOutcome { loaded: false, notice: Some(Notice::error(e.to_string())) };
    if path.as_os_str().is_empty() {
        let notice = Notice::error("Type the path of a scene (.toml) or grid file (.vdb, .vol) to open");
        return SceneFileOutcome { loaded: false, notice: Some(notice) };
    }
    let source = match SceneSource::from_path(path) {
        Ok(s) => s,
        Err(e) => return failed(e),
    };
    if let Err(e) = edit.load(source) {
        return failed(e);
    }
    let mut text = format!("Opened {}", path.display());
    if let DensityDesc::Vdb(v) = &edit.scene.medium.density
        && matches!(edit.source, SceneSource::GridFile(_))
    {
        text.push_str(&format!(" (grid {:?})", v.grid.as_deref().unwrap_or("density")));
        if let Some(crate::scene::EmissionDesc::Blackbody(b)) = &edit.scene.medium.emission {
            text.push_str(&format!(
                "; blackbody emission from {:?}, guessed from the grid names (the Medium panel's grid table \
                 changes it)",
                b.grid
            ));
        }
    }
    SceneFileOutcome { loaded: true, notice: Some(Notice::info(text)) }
}
