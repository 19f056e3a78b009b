//! The Scene panel: pick a preset, open a scene file or an OpenVDB density,
//! save the current parameters as a new file (never overwriting one).

use super::state::{Notice, SceneEdit};
use crate::SceneSource;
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
            .on_hover_text("Path of a scene TOML file, or of an OpenVDB .vdb file to use as the density");
    });
    ui.horizontal(|ui| {
        if ui
            .button("Open")
            .on_hover_text("Load the scene file (.toml) or OpenVDB density (.vdb) named above")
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

/// What the Open button does with `path`: a `.vdb` file replaces the density
/// of the scene being edited ([`SceneEdit::open_vdb`]); anything else is read
/// as a scene TOML file and replaces the whole scene.
pub fn open_path(edit: &mut SceneEdit, path: &Path) -> SceneFileOutcome {
    if path.extension().is_some_and(|e| e.eq_ignore_ascii_case("vdb")) {
        return match edit.open_vdb(path) {
            Ok(text) => SceneFileOutcome { loaded: true, notice: Some(Notice::info(text)) },
            Err(e) => SceneFileOutcome { loaded: false, notice: Some(Notice::error(e)) },
        };
    }
    match edit.load(SceneSource::File(path.to_owned())) {
        Ok(()) => SceneFileOutcome { loaded: true, notice: None },
        Err(e) => SceneFileOutcome { loaded: false, notice: Some(Notice::error(e.to_string())) },
    }
}
