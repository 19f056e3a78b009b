//! The Medium panel: coefficients, asymmetry and the phase plot, the density and
//! its parameters, emission. Only the controls the scene's density uses are shown
//! (no noise controls without a noise density). Ranges come from
//! [`crate::limits::panel`], inside what the renderer accepts.

use super::highlight::mark;
use super::state::TEMPERATURE;
use crate::limits::panel;
use crate::medium::phase::henyey_greenstein;
use crate::scene::{BlackbodyDesc, DensityDesc, EmissionDesc, Rgb, Scene, VdbDesc};
use crate::vdb::{GridInfo, ValueKind};
use egui::{DragValue, Slider, Ui};

fn coefficient_ui(ui: &mut Ui, label: &str, v: &mut Rgb, rgb: &mut bool, tip: &str) -> egui::Response {
    ui.horizontal(|ui| {
        if *rgb {
            ui.label(label).on_hover_text(tip);
            for (c, name) in v.0.iter_mut().zip(["r", "g", "b"]) {
                ui.add(DragValue::new(c).speed(0.01).range(panel::CHANNEL).prefix(format!("{name} ")))
                    .on_hover_text(tip);
            }
        } else {
            let mut grey = v.0[0];
            if ui
                .add(Slider::new(&mut grey, panel::COEFFICIENT).logarithmic(true).text(label))
                .on_hover_text(tip)
                .changed()
            {
                *v = Rgb::grey(grey);
            }
        }
        if ui.checkbox(rgb, "RGB").on_hover_text("Edit the three channels separately").changed() && !*rgb {
            *v = Rgb::grey(v.0[0]);
        }
    })
    .response
}

/// Medium: coefficients, asymmetry, density and its parameters, emission.
/// `vdb_grids` lists the grids of a vdb density's file (for the grid chooser).
pub fn medium_ui(ui: &mut Ui, scene: &mut Scene, rgb_a: &mut bool, rgb_s: &mut bool, vdb_grids: &[GridInfo]) {
    let m = &mut scene.medium;
    let sigma_a = coefficient_ui(
        ui,
        "sigma_a",
        &mut m.sigma_a,
        rgb_a,
        "sigma_a: absorption coefficient per unit length at density 1",
    );
    mark(ui, "medium.sigma_a", sigma_a);
    let sigma_s = coefficient_ui(
        ui,
        "sigma_s",
        &mut m.sigma_s,
        rgb_s,
        "sigma_s: scattering coefficient per unit length at density 1",
    );
    mark(ui, "medium.sigma_s", sigma_s);
    let g = ui.add(Slider::new(&mut m.g, -panel::G_ABS_MAX..=panel::G_ABS_MAX).text("g")).on_hover_text(
        "g: Henyey-Greenstein asymmetry, the mean cosine of the scattering angle. 0 is isotropic, \
         > 0 scatters forward (a view toward the light brightens)",
    );
    mark(ui, "medium.g", g);
    match &mut m.density {
        DensityDesc::Constant(d) => {
            let density = ui
                .add(Slider::new(d, panel::COEFFICIENT).logarithmic(true).text("density"))
                .on_hover_text("Constant density d: sigma_a and sigma_s are multiplied by it everywhere");
            mark(ui, "medium.density", density);
        }
        DensityDesc::Noise(n) => {
            ui.label("Noise density (fBm of Perlin noise)");
            let scale = ui
                .add(Slider::new(&mut n.scale, panel::COEFFICIENT).logarithmic(true).text("density scale"))
                .on_hover_text("Multiplies the noise: the density where the fBm is 1");
            mark(ui, "medium.density.scale", scale);
            let frequency = ui
                .add(Slider::new(&mut n.frequency, panel::NOISE_FREQUENCY).logarithmic(true).text("frequency"))
                .on_hover_text("Spatial frequency of the first octave, cycles per scene unit");
            mark(ui, "medium.density.frequency", frequency);
            let octaves = ui
                .add(Slider::new(&mut n.octaves, panel::NOISE_OCTAVES).text("octaves"))
                .on_hover_text("Number of noise octaves summed");
            mark(ui, "medium.density.octaves", octaves);
            ui.add(Slider::new(&mut n.lacunarity, panel::NOISE_LACUNARITY).text("lacunarity"))
                .on_hover_text("Frequency ratio between successive octaves");
            ui.add(Slider::new(&mut n.gain, panel::NOISE_GAIN).text("gain"))
                .on_hover_text("Amplitude ratio between successive octaves");
            ui.add(Slider::new(&mut n.offset, panel::NOISE_OFFSET).text("offset"))
                .on_hover_text("Added to the fBm before clamping at 0: negative values thin the cloud");
            let end = n.falloff_end;
            ui.add(
                Slider::new(&mut n.falloff_start, *panel::NOISE_FALLOFF.start()..=(end - 0.01).max(0.0))
                    .text("falloff start"),
            )
            .on_hover_text("Normalised radius where the density starts fading toward the boundary");
            let start = n.falloff_start;
            ui.add(Slider::new(&mut n.falloff_end, (start + 0.01)..=*panel::NOISE_FALLOFF.end()).text("falloff end"))
                .on_hover_text("Normalised radius where the density reaches 0");
            ui.add(DragValue::new(&mut n.seed).prefix("noise seed ")).on_hover_text("Seed of the Perlin permutation");
        }
        DensityDesc::Grid(g) => {
            ui.label(format!("Grid density: {}", g.path)).on_hover_text("A Mitsuba .vol grid filling the box volume");
            let scale = ui
                .add(Slider::new(&mut g.scale, panel::COEFFICIENT).logarithmic(true).text("density scale"))
                .on_hover_text("Multiplies every voxel value");
            mark(ui, "medium.density.scale", scale);
        }
        DensityDesc::Vdb(v) => {
            let grid = v.grid.as_deref().unwrap_or("density");
            ui.label(format!("OpenVDB density: {} [{grid}]", v.path))
                .on_hover_text("A float grid of an OpenVDB file, placed by the file's own transform");
            vdb_grid_ui(ui, v, vdb_grids);
            let scale = ui
                .add(Slider::new(&mut v.scale, panel::COEFFICIENT).logarithmic(true).text("density scale"))
                .on_hover_text("Multiplies every voxel value");
            mark(ui, "medium.density.scale", scale);
            ui.checkbox(&mut v.fit, "fit into the unit volume").on_hover_text(
                "Scale and centre the grid's active voxels into [-1, 1]^3, in front of the canonical camera, \
                 whatever units the file was made in",
            );
        }
    }
    let offer_blackbody = matches!(m.density, DensityDesc::Vdb(_))
        && vdb_grids.iter().any(|g| g.name == TEMPERATURE && g.kind != ValueKind::Other)
        && !matches!(m.emission, Some(EmissionDesc::Blackbody(_)));
    if offer_blackbody
        && ui
            .button("Emit blackbody from \"temperature\"")
            .on_hover_text("The file has a temperature grid: make it glow (blackbody emission, T = value kelvin)")
            .clicked()
    {
        m.emission = Some(EmissionDesc::Blackbody(BlackbodyDesc {
            grid: TEMPERATURE.into(),
            path: None,
            scale: 1.0,
            offset: 0.0,
            intensity: 1.0,
        }));
    }
    emission_ui(ui, &mut m.emission);
    phase_plot_ui(ui, m.g as f32);
}

/// Kelvin per grid unit offered by the blackbody `scale` slider.
const KELVIN_SCALE: std::ops::RangeInclusive<f64> = 1e-2..=1e4;
/// The blackbody `offset` slider's range (grid units).
const KELVIN_OFFSET: std::ops::RangeInclusive<f64> = -5e3..=5e3;
/// The blackbody `intensity` slider's range (logarithmic).
const BLACKBODY_INTENSITY: std::ops::RangeInclusive<f64> = 1e-4..=1e4;

/// The grid chooser of a vdb density: the file's float grids (others are
/// listed disabled with their type), setting [`VdbDesc::grid`].
pub fn vdb_grid_ui(ui: &mut Ui, v: &mut VdbDesc, grids: &[GridInfo]) {
    if grids.is_empty() {
        return;
    }
    let current = v.grid.clone().unwrap_or_else(|| "density".into());
    egui::ComboBox::from_label("density grid")
        .selected_text(current.clone())
        .show_ui(ui, |ui| {
            for g in grids {
                if g.kind == ValueKind::Other {
                    ui.add_enabled(false, egui::Button::selectable(false, format!("{} ({})", g.name, g.type_name)))
                        .on_disabled_hover_text("Not a scalar float grid: it cannot be a density");
                } else if ui
                    .selectable_label(g.name == current, &g.name)
                    .on_hover_text(format!("{} grid ({})", g.kind.name(), g.type_name))
                    .clicked()
                {
                    v.grid = Some(g.name.clone());
                }
            }
        })
        .response
        .on_hover_text("Which grid of the file is the density");
}

/// Emission's controls: RGB drags for constant emission and a grid's colour,
/// sliders for blackbody emission.
pub fn emission_ui(ui: &mut Ui, emission: &mut Option<EmissionDesc>) {
    match emission {
        None => {}
        Some(EmissionDesc::Constant(e)) => {
            rgb_drag_ui(ui, "emission Le", e, "Emitted radiance: adds sigma_a * d * Le per unit length");
        }
        Some(EmissionDesc::GridScale(g)) => {
            ui.label(format!("emission from grid {:?}", g.grid))
                .on_hover_text("Le(x) = color * value(x) of that grid of the density's file");
            rgb_drag_ui(ui, "emission color", &mut g.color, "Le(x) = color * value(x): emitted radiance per grid unit");
        }
        Some(EmissionDesc::Blackbody(b)) => {
            ui.label(format!("blackbody emission from grid {:?}", b.grid)).on_hover_text(
                "Emitted radiance from the temperature T = (value - offset) * scale kelvin through the \
                 blackbody spectrum (none below 100 K)",
            );
            ui.add(Slider::new(&mut b.intensity, BLACKBODY_INTENSITY).logarithmic(true).text("intensity"))
                .on_hover_text(
                    "Multiplies the radiance: luminance = intensity * sigma T^4 / pi * 1e-6 (Blender's \
                     convention; 1 is Blender's blackbody intensity 1)",
                );
            ui.add(Slider::new(&mut b.scale, KELVIN_SCALE).logarithmic(true).text("kelvin scale"))
                .on_hover_text("Kelvin per grid unit: T = (value - offset) * scale");
            ui.add(Slider::new(&mut b.offset, KELVIN_OFFSET).text("kelvin offset"))
                .on_hover_text("Subtracted from the grid value before scaling: T = (value - offset) * scale");
        }
    }
}

fn rgb_drag_ui(ui: &mut Ui, label: &str, v: &mut Rgb, tip: &str) {
    ui.horizontal(|ui| {
        ui.label(label).on_hover_text(tip);
        for (c, name) in v.0.iter_mut().zip(["r", "g", "b"]) {
            ui.add(DragValue::new(c).speed(0.02).range(panel::CHANNEL).prefix(format!("{name} "))).on_hover_text(tip);
        }
    });
}

/// A polar plot of the phase function for the current g: radius p(theta) / p_max
/// with the light to the right (theta = 0 is toward the light, from the camera ray).
pub fn phase_plot_ui(ui: &mut Ui, g: f32) {
    use egui_plot::{Line, Plot, PlotPoints};
    let pmax = henyey_greenstein(g, if g >= 0.0 { 1.0 } else { -1.0 });
    // The lessons' polar curve (one source for it), scaled to a peak of 1.
    let curve = crate::lessons::phase_polar_plot(g).chart.series.swap_remove(0);
    let pts: Vec<[f64; 2]> = curve.points.iter().map(|p| [p[0] / f64::from(pmax), p[1] / f64::from(pmax)]).collect();
    ui.label(format!("phase function, g = {g:.3} (max {pmax:.3} / sr)"))
        .on_hover_text("p(theta) / p_max in polar form; theta = 0 (right) is scattering straight on along the ray");
    Plot::new("phase_plot")
        .height(110.0)
        .data_aspect(1.0)
        .allow_drag(false)
        .allow_zoom(false)
        .allow_scroll(false)
        .show_axes(false)
        .include_x(-1.05)
        .include_x(1.05)
        .include_y(-0.6)
        .include_y(0.6)
        .show(ui, |p| p.line(Line::new("p(theta)", PlotPoints::from(pts))));
}
