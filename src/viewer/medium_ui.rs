//! The Medium panel: coefficients, asymmetry and the phase plot, the density and
//! its parameters, emission. Only the controls the scene's density uses are shown
//! (no noise controls without a noise density). Ranges come from
//! [`crate::limits::panel`], inside what the renderer accepts.
//!
//! How it works: every quantity that spans decades (the coefficients, grey or
//! per channel, the density and its scale, the noise frequency, emission and
//! the blackbody's intensity and kelvin scale) is a [`log_slider_ui`] whose
//! rail is fitted around the value of the scene as loaded (`loaded`), not the
//! value being edited, so it stays put while dragged; a coefficient loaded as 0
//! is fitted around the medium's other one. g, the noise's octaves, ratios,
//! offset and falloff radii stay linear (each says why).

use super::extinction_ui::extinction_ui;
use super::highlight::mark;
use super::log_slider::{NO_REFERENCE, log_slider_ui};
use super::state::CoefficientEdit;
use super::widgets::colour_strength_ui;
use crate::limits::panel;
use crate::medium::phase::henyey_greenstein;
use crate::scene::{BlackbodyDesc, DensityDesc, EmissionDesc, Rgb, Scene, VdbDesc};
use crate::vdb::GridInfo;
use egui::{DragValue, Slider, Ui};

/// A positive reference for a rail: `v` when it is one, else `fallback` (a
/// coefficient loaded as 0 takes the medium's other one, which sets the
/// magnitudes worth trying).
fn or_else(v: f64, fallback: f64) -> f64 {
    if v > 0.0 { v } else { fallback }
}

/// A coefficient on logarithmic sliders, grey or one per channel, their rails
/// fitted around `loaded` (the loaded scene's value of it), or around `scale`
/// where that is 0.
fn coefficient_ui(
    ui: &mut Ui,
    label: &str,
    v: &mut Rgb,
    loaded: &Rgb,
    scale: f64,
    rgb: &mut bool,
    tip: &str,
) -> egui::Response {
    let grey_ref = or_else(loaded.max_channel(), scale);
    let mut row = ui.horizontal(|ui| {
        let mut grey = v.0[0];
        let head =
            if *rgb { ui.label(label) } else { log_slider_ui(ui, &mut grey, label, &panel::VALUE, grey_ref, tip) };
        if !*rgb && head.changed() {
            *v = Rgb::grey(grey);
        }
        let toggle = ui.checkbox(rgb, "RGB").on_hover_text("Edit the three channels separately");
        if toggle.changed() && !*rgb {
            *v = Rgb::grey(v.0[0]);
        }
        head | toggle
    });
    if *rgb {
        for ((c, l), name) in v.0.iter_mut().zip(loaded.0).zip(["r", "g", "b"]) {
            row.inner |= log_slider_ui(ui, c, &format!("{label} {name}"), &panel::VALUE, or_else(l, grey_ref), tip);
        }
    }
    row.inner
}

/// Medium: coefficients, asymmetry, density and its parameters, emission.
/// `loaded` is the scene as loaded, around whose values the logarithmic rails
/// are fitted (so they stay put while a value is dragged); `vdb_grids` lists
/// the grids of a vdb density's file (for the grid chooser).
pub fn medium_ui(ui: &mut Ui, scene: &mut Scene, loaded: &Scene, edit: &mut CoefficientEdit, vdb_grids: &[GridInfo]) {
    let m = &mut scene.medium;
    let l = &loaded.medium;
    ui.horizontal(|ui| {
        ui.selectable_value(&mut edit.as_extinction, false, "sigma_a, sigma_s")
            .on_hover_text("Give the medium by its absorption and scattering coefficients");
        ui.selectable_value(&mut edit.as_extinction, true, "extinction, albedo")
            .on_hover_text("Give the medium by its extinction sigma_t and albedo sigma_s / sigma_t");
    });
    if edit.as_extinction {
        extinction_ui(ui, m, l, &mut edit.rgb_albedo);
    } else {
        absorption_scattering_ui(ui, m, l, &mut edit.rgb_a, &mut edit.rgb_s);
    }
    if rest_ui(ui, m, l, vdb_grids) {
        // A changed simulation starts again from rest, at the first frame.
        scene.animation.frame = Some(scene.animation.first.unwrap_or(1));
    }
}

/// sigma_a and sigma_s on their logarithmic rails.
fn absorption_scattering_ui(
    ui: &mut Ui,
    m: &mut crate::scene::MediumDesc,
    l: &crate::scene::MediumDesc,
    rgb_a: &mut bool,
    rgb_s: &mut bool,
) {
    // The medium's magnitude: a coefficient loaded as 0 is fitted around it.
    let scale = or_else(l.sigma_a.max_channel().max(l.sigma_s.max_channel()), 1.0);
    let sigma_a = coefficient_ui(
        ui,
        "sigma_a",
        &mut m.sigma_a,
        &l.sigma_a,
        scale,
        rgb_a,
        "sigma_a: absorption coefficient per unit length at density 1",
    );
    mark(ui, "medium.sigma_a", sigma_a);
    let sigma_s = coefficient_ui(
        ui,
        "sigma_s",
        &mut m.sigma_s,
        &l.sigma_s,
        scale,
        rgb_s,
        "sigma_s: scattering coefficient per unit length at density 1",
    );
    mark(ui, "medium.sigma_s", sigma_s);
}

/// g, the density and its parameters, emission.
/// Returns true when a smoke control asks for the simulation to restart.
fn rest_ui(
    ui: &mut Ui,
    m: &mut crate::scene::MediumDesc,
    l: &crate::scene::MediumDesc,
    vdb_grids: &[GridInfo],
) -> bool {
    let mut smoke_restart = false;
    // Linear: g is a mean cosine in (-1, 1), and its sign matters as much as its size.
    let g = ui.add(Slider::new(&mut m.g, -panel::G_ABS_MAX..=panel::G_ABS_MAX).text("g")).on_hover_text(
        "g: Henyey-Greenstein asymmetry, the mean cosine of the scattering angle. 0 is isotropic, \
         > 0 scatters forward (a view toward the light brightens)",
    );
    mark(ui, "medium.g", g);
    let loaded_scale = density_scale(&l.density);
    match &mut m.density {
        DensityDesc::Constant(d) => {
            let tip = "Constant density d: sigma_a and sigma_s are multiplied by it everywhere";
            let density = log_slider_ui(ui, d, "density", &panel::VALUE, loaded_scale, tip);
            mark(ui, "medium.density", density);
        }
        DensityDesc::Noise(n) => {
            ui.label("Noise density (fBm of Perlin noise)");
            let tip = "Multiplies the noise: the density where the fBm is 1";
            let scale = log_slider_ui(ui, &mut n.scale, "density scale", &panel::VALUE, loaded_scale, tip);
            mark(ui, "medium.density.scale", scale);
            let tip = "Spatial frequency of the first octave, cycles per scene unit";
            let frequency =
                log_slider_ui(ui, &mut n.frequency, "frequency", &panel::NOISE_FREQUENCY, NO_REFERENCE, tip);
            mark(ui, "medium.density.frequency", frequency);
            // Linear from here: a count of octaves, ratios and offsets over short
            // ranges, and radii that are fractions of the volume's.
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
            let tip = "Multiplies every voxel value";
            let scale = log_slider_ui(ui, &mut g.scale, "density scale", &panel::VALUE, loaded_scale, tip);
            mark(ui, "medium.density.scale", scale);
        }
        DensityDesc::Vdb(v) => {
            let grid = v.grid.as_deref().unwrap_or("density");
            ui.label(format!("OpenVDB density: {} [{grid}]", v.path))
                .on_hover_text("A float grid of an OpenVDB file, placed by the file's own transform");
            vdb_grid_ui(ui, v, &mut m.emission, vdb_grids);
            super::up_axis_ui::up_axis_ui(ui, v);
            let tip = "Multiplies every voxel value";
            let scale = log_slider_ui(ui, &mut v.scale, "density scale", &panel::VALUE, loaded_scale, tip);
            mark(ui, "medium.density.scale", scale);
            ui.checkbox(&mut v.fit, "fit into the unit volume").on_hover_text(
                "Scale and centre the grid's active voxels into [-1, 1]^3, in front of the canonical camera, \
                 whatever units the file was made in",
            );
        }
        DensityDesc::Smoke(s) => smoke_restart = super::smoke_ui::smoke_ui(ui, s),
    }
    emission_ui(ui, &mut m.emission, l.emission.as_ref());
    phase_plot_ui(ui, m.g as f32);
    smoke_restart
}

/// The density's scale (a constant density's value), around which its rail is
/// fitted.
fn density_scale(d: &DensityDesc) -> f64 {
    match d {
        DensityDesc::Constant(d) => *d,
        DensityDesc::Noise(n) => n.scale,
        DensityDesc::Grid(g) => g.scale,
        DensityDesc::Vdb(v) => v.scale,
        DensityDesc::Smoke(_) => 1.0,
    }
}

/// The grid chooser of a vdb density: every grid of the file with its type
/// and role, the emission's grid chosen there too (see
/// [`super::grid_roles_ui`]).
pub fn vdb_grid_ui(ui: &mut Ui, v: &mut VdbDesc, emission: &mut Option<EmissionDesc>, grids: &[GridInfo]) {
    super::grid_roles_ui::grid_roles_ui(ui, v, emission, grids);
}

/// Emission's controls: a colour and strength for constant emission and for a
/// grid's colour, sliders for blackbody emission; the rails are fitted around
/// `loaded` (the loaded scene's emission; without one, around Blender's
/// Principled Volume's values, which the grid table's blackbody sets).
pub fn emission_ui(ui: &mut Ui, emission: &mut Option<EmissionDesc>, loaded: Option<&EmissionDesc>) {
    let loaded_strength = match loaded {
        Some(EmissionDesc::Constant(e)) => e.max_channel(),
        Some(EmissionDesc::GridScale(g)) => g.color.max_channel(),
        _ => NO_REFERENCE,
    };
    match emission {
        None => {}
        Some(EmissionDesc::Constant(e)) => {
            let tip = "Emitted radiance Le (its largest channel; the button sets the colour): adds sigma_a * d * Le \
                       per unit length";
            colour_strength_ui(ui, e, "emission Le", &panel::VALUE, loaded_strength, tip);
        }
        Some(EmissionDesc::GridScale(g)) => {
            ui.label(format!("emission from grid {:?}", g.grid))
                .on_hover_text("Le(x) = color * value(x) of that grid of the density's file");
            let tip = "Le(x) = color * value(x): emitted radiance per grid unit (its largest channel; the button \
                       sets the colour)";
            colour_strength_ui(ui, &mut g.color, "emission color", &panel::VALUE, loaded_strength, tip);
        }
        Some(EmissionDesc::Blackbody(b)) => {
            let (intensity, kelvin) = match loaded {
                Some(EmissionDesc::Blackbody(l)) => (l.intensity, l.scale),
                // Blender's values, which the grid table's blackbody starts from.
                _ => (BlackbodyDesc::BLENDER_QUICK_SMOKE_INTENSITY, BlackbodyDesc::BLENDER_TEMPERATURE_K),
            };
            ui.label(format!("blackbody emission from grid {:?}", b.grid)).on_hover_text(
                "Emitted radiance from the temperature T = (value - offset) * scale kelvin through the \
                 blackbody spectrum (none below 100 K)",
            );
            let tip = "Multiplies the radiance: luminance = intensity * sigma T^4 / pi * 1e-6 (Blender's \
                       convention; 1 is Blender's blackbody intensity 1)";
            log_slider_ui(ui, &mut b.intensity, "intensity", &panel::VALUE, intensity, tip);
            let tip = "Kelvin per grid unit: T = (value - offset) * scale";
            log_slider_ui(ui, &mut b.scale, "kelvin scale", &panel::KELVIN_SCALE, kelvin, tip);
            // Linear: an offset in grid units, which may be negative.
            ui.add(Slider::new(&mut b.offset, panel::KELVIN_OFFSET).text("kelvin offset"))
                .on_hover_text("Subtracted from the grid value before scaling: T = (value - offset) * scale");
        }
    }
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
