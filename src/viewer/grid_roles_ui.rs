//! The grid table of an OpenVDB density: every grid of the file with its value
//! type and a role (density, emission by blackbody, emission by colour,
//! unused), and the one-click "As Blender's Principled Volume".
//!
//! How it works: a grid's role is read from the scene each frame (the
//! density's `grid`; the emission's `grid` when the emission reads the
//! density's file), so the table always shows what will render; choosing a
//! role writes those keys. Each grid has one role: making a grid the density
//! or the emission takes the role away from the grid that had it. The role
//! [`crate::vdb::roles`] guesses from the names is each combo's hover text.
//! A new blackbody keeps the kelvin scale, offset and intensity of the one it
//! replaces; without one it takes [`BlackbodyDesc::blender_flame`] for a grid
//! named like a flame, else [`BlackbodyDesc::blender_attribute`] (the table
//! reads names, not values; the kelvin scale slider below corrects a grid in
//! kelvin). Vector grids are listed without a role.

use crate::scene::{BlackbodyDesc, EmissionDesc, GridScaleDesc, Rgb, VdbDesc};
use crate::vdb::roles::{FLAME_NAMES, GridRole, guess_roles};
use crate::vdb::{GridInfo, ValueKind};
use egui::Ui;

/// The colour a grid's emission by colour starts with: a flame's orange at
/// radiance 1 where the grid is 1 (the colour button below changes it).
const FLAME_COLOR: Rgb = Rgb([1.0, 0.5, 0.2]);

/// The label of the Blender button (the tests click it by this).
pub const BLENDER_BUTTON: &str = "As Blender's Principled Volume";

/// The role `grid` has in the scene: the density's grid (`density` is the grid
/// the scene reads) or the emission's.
fn current_role(grid: &str, density: &str, emission: &Option<EmissionDesc>) -> GridRole {
    match emission {
        Some(EmissionDesc::Blackbody(b)) if b.path.is_none() && b.grid == grid => GridRole::Blackbody,
        Some(EmissionDesc::GridScale(g)) if g.path.is_none() && g.grid == grid => GridRole::EmissionColor,
        _ if grid == density => GridRole::Density,
        _ => GridRole::Unused,
    }
}

/// The grid a vdb density reads: its `grid`, else "density", else the first
/// scalar grid (as [`crate::vdb::VdbFile::choose`] picks).
fn density_grid<'a>(v: &'a VdbDesc, grids: &'a [GridInfo]) -> &'a str {
    if let Some(g) = &v.grid {
        return g;
    }
    grids
        .iter()
        .find(|g| g.name == "density")
        .or_else(|| grids.iter().find(|g| g.kind != ValueKind::Other))
        .map_or("density", |g| g.name.as_str())
}

/// Gives `grid` the `role` (see the module doc).
fn set_role(grid: &str, role: GridRole, v: &mut VdbDesc, emission: &mut Option<EmissionDesc>) {
    let emits_here = emission.as_ref().and_then(EmissionDesc::grid) == Some((grid, None));
    match role {
        GridRole::Density => {
            v.grid = Some(grid.to_owned());
            if emits_here {
                *emission = None;
            }
        }
        GridRole::Blackbody => {
            let b = match emission.take() {
                Some(EmissionDesc::Blackbody(b)) => BlackbodyDesc { grid: grid.to_owned(), path: None, ..b },
                _ if crate::vdb::roles::name_matches(grid, &FLAME_NAMES) => BlackbodyDesc::blender_flame(grid),
                _ => BlackbodyDesc::blender_attribute(grid),
            };
            *emission = Some(EmissionDesc::Blackbody(b));
        }
        GridRole::EmissionColor => {
            let color = match emission.take() {
                Some(EmissionDesc::GridScale(g)) => g.color,
                _ => FLAME_COLOR,
            };
            *emission = Some(EmissionDesc::GridScale(GridScaleDesc { grid: grid.to_owned(), path: None, color }));
        }
        GridRole::Unused => {
            if emits_here {
                *emission = None;
            }
        }
    }
}

/// Sets the density to `density` and the emission as Blender's Principled
/// Volume shows a smoke domain: blackbody from `flame` (what it reads as the
/// temperature) or, without one, from `temperature` at 1000 K per unit, with
/// Quick Smoke's blackbody intensity 1 (see docs/vdb.md).
pub fn as_blender(v: &mut VdbDesc, emission: &mut Option<EmissionDesc>, grids: &[GridInfo]) {
    let has = |n: &str| grids.iter().any(|g| g.name == n && g.kind != ValueKind::Other);
    if has("density") {
        v.grid = Some("density".into());
    }
    if has("flame") {
        *emission = Some(EmissionDesc::Blackbody(BlackbodyDesc::blender_flame("flame")));
    } else if has("temperature") {
        *emission = Some(EmissionDesc::Blackbody(BlackbodyDesc::blender_attribute("temperature")));
    }
}

/// The grid table and the Blender button (nothing for a file without grids).
pub fn grid_roles_ui(ui: &mut Ui, v: &mut VdbDesc, emission: &mut Option<EmissionDesc>, grids: &[GridInfo]) {
    if grids.is_empty() {
        return;
    }
    let guess = guess_roles(grids);
    let density = density_grid(v, grids).to_owned();
    egui::Grid::new("vdb_grid_roles").num_columns(2).striped(true).show(ui, |ui| {
        for (g, guessed) in grids.iter().zip(&guess.grids) {
            if g.kind == ValueKind::Other {
                ui.label(format!("{}: no role", g.name))
                    .on_hover_text("Not a scalar float grid: neither a density nor an emission");
                ui.label(&g.type_name);
                ui.end_row();
                continue;
            }
            let role = current_role(&g.name, &density, emission);
            let tip = format!("Guessed from the name: {} ({})", guessed.role.name(), guessed.reason);
            egui::ComboBox::from_label(&g.name)
                .selected_text(role.name())
                .show_ui(ui, |ui| {
                    for r in GridRole::ALL {
                        // The density needs a grid: its row changes role only by
                        // another row taking the density (each grid has one role).
                        let allowed = role != GridRole::Density || r == GridRole::Density;
                        let item = ui.add_enabled(allowed, egui::Button::selectable(r == role, r.name()));
                        if item.clicked() && r != role {
                            set_role(&g.name, r, v, emission);
                        }
                    }
                })
                .response
                .on_hover_text(tip);
            ui.label(g.kind.name()).on_hover_text(&g.type_name);
            ui.end_row();
        }
    });
    let blender = grids.iter().any(|g| g.name == "flame" || g.name == "temperature");
    let button = ui
        .add_enabled(blender, egui::Button::new(BLENDER_BUTTON))
        .on_hover_text(
            "density = \"density\"; emission = blackbody from \"flame\" (T = flame * 3000 K, what Blender shows for \
             its domain's flame), or without one from \"temperature\" (T = value * 1000 K, the Principled \
             Volume's default Temperature); blackbody intensity 1, as Blender's Quick Smoke sets it",
        )
        .on_disabled_hover_text("The file has neither a \"flame\" nor a \"temperature\" grid");
    if button.clicked() {
        as_blender(v, emission, grids);
    }
}
