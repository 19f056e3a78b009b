//! The side panel: every parameter the current scene uses, each with a tooltip
//! saying what it is physically, clamped to what the renderer accepts. Controls a
//! scene does not use are not shown (no noise controls without a noise density,
//! no light steps for a homogeneous medium, no roulette d without roulette...).

use super::orbit::{angles_of, dir_of};
use crate::phase::henyey_greenstein;
use crate::scene::{DensityDesc, March, Quadrature, Rgb, Scene, Termination, Tonemap};
use egui::{ComboBox, DragValue, Slider, Ui};

/// Largest |g| the slider offers (the renderer accepts any |g| < 1).
const G_LIMIT: f64 = 0.999;

fn coefficient_ui(ui: &mut Ui, label: &str, v: &mut Rgb, rgb: &mut bool, tip: &str) {
    ui.horizontal(|ui| {
        if *rgb {
            ui.label(label).on_hover_text(tip);
            for (c, name) in v.0.iter_mut().zip(["r", "g", "b"]) {
                ui.add(DragValue::new(c).speed(0.01).range(0.0..=1e4).prefix(format!("{name} "))).on_hover_text(tip);
            }
        } else {
            let mut grey = v.0[0];
            if ui.add(Slider::new(&mut grey, 0.0..=100.0).logarithmic(true).text(label)).on_hover_text(tip).changed() {
                *v = Rgb::grey(grey);
            }
        }
        if ui.checkbox(rgb, "RGB").on_hover_text("Edit the three channels separately").changed() && !*rgb {
            *v = Rgb::grey(v.0[0]);
        }
    });
}

/// Medium: coefficients, asymmetry, density and its parameters, emission.
pub fn medium_ui(ui: &mut Ui, scene: &mut Scene, rgb_a: &mut bool, rgb_s: &mut bool) {
    let m = &mut scene.medium;
    coefficient_ui(
        ui,
        "sigma_a",
        &mut m.sigma_a,
        rgb_a,
        "sigma_a: absorption coefficient per unit length at density 1",
    );
    coefficient_ui(
        ui,
        "sigma_s",
        &mut m.sigma_s,
        rgb_s,
        "sigma_s: scattering coefficient per unit length at density 1",
    );
    ui.add(Slider::new(&mut m.g, -G_LIMIT..=G_LIMIT).text("g")).on_hover_text(
        "g: Henyey-Greenstein asymmetry, the mean cosine of the scattering angle. 0 is isotropic, \
         > 0 scatters forward (a view toward the light brightens)",
    );
    match &mut m.density {
        DensityDesc::Constant(d) => {
            ui.add(Slider::new(d, 0.0..=100.0).logarithmic(true).text("density"))
                .on_hover_text("Constant density d: sigma_a and sigma_s are multiplied by it everywhere");
        }
        DensityDesc::Noise(n) => {
            ui.label("Noise density (fBm of Perlin noise)");
            ui.add(Slider::new(&mut n.scale, 0.0..=100.0).logarithmic(true).text("density scale"))
                .on_hover_text("Multiplies the noise: the density where the fBm is 1");
            ui.add(Slider::new(&mut n.frequency, 0.1..=20.0).logarithmic(true).text("frequency"))
                .on_hover_text("Spatial frequency of the first octave, cycles per scene unit");
            ui.add(Slider::new(&mut n.octaves, 1..=10).text("octaves")).on_hover_text("Number of noise octaves summed");
            ui.add(Slider::new(&mut n.lacunarity, 1.0..=4.0).text("lacunarity"))
                .on_hover_text("Frequency ratio between successive octaves");
            ui.add(Slider::new(&mut n.gain, 0.0..=1.0).text("gain"))
                .on_hover_text("Amplitude ratio between successive octaves");
            ui.add(Slider::new(&mut n.offset, -1.0..=1.0).text("offset"))
                .on_hover_text("Added to the fBm before clamping at 0: negative values thin the cloud");
            let end = n.falloff_end;
            ui.add(Slider::new(&mut n.falloff_start, 0.0..=(end - 0.01).max(0.0)).text("falloff start"))
                .on_hover_text("Normalised radius where the density starts fading toward the boundary");
            let start = n.falloff_start;
            ui.add(Slider::new(&mut n.falloff_end, (start + 0.01)..=2.0).text("falloff end"))
                .on_hover_text("Normalised radius where the density reaches 0");
            ui.add(DragValue::new(&mut n.seed).prefix("noise seed ")).on_hover_text("Seed of the Perlin permutation");
        }
        DensityDesc::Grid(g) => {
            ui.label(format!("Grid density: {}", g.path)).on_hover_text("A Mitsuba .vol grid filling the box volume");
            ui.add(Slider::new(&mut g.scale, 0.0..=100.0).logarithmic(true).text("density scale"))
                .on_hover_text("Multiplies every voxel value");
        }
    }
    if let Some(e) = &mut m.emission {
        ui.horizontal(|ui| {
            ui.label("emission Le").on_hover_text("Emitted radiance: adds sigma_a * d * Le per unit length");
            for (c, name) in e.0.iter_mut().zip(["r", "g", "b"]) {
                ui.add(DragValue::new(c).speed(0.02).range(0.0..=1e4).prefix(format!("{name} ")));
            }
        });
    }
    phase_plot_ui(ui, m.g as f32);
}

/// A polar plot of the phase function for the current g: radius p(theta) / p_max
/// with the light to the right (theta = 0 is toward the light, from the camera ray).
pub fn phase_plot_ui(ui: &mut Ui, g: f32) {
    use egui_plot::{Line, Plot, PlotPoints};
    let pmax = henyey_greenstein(g, if g >= 0.0 { 1.0 } else { -1.0 });
    let pts: Vec<[f64; 2]> = (0..=360)
        .map(|i| {
            let th = (i as f64).to_radians();
            let r = (henyey_greenstein(g, th.cos() as f32) / pmax) as f64;
            [r * th.cos(), r * th.sin()]
        })
        .collect();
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

/// Integrator settings.
pub fn integrator_ui(ui: &mut Ui, scene: &mut Scene) {
    let heterogeneous = !matches!(scene.medium.density, DensityDesc::Constant(_));
    let r = &mut scene.render;
    ui.add(Slider::new(&mut r.steps, 1..=4096).logarithmic(true).text("steps"))
        .on_hover_text("Subsegments per camera ray between its entry t0 and exit t1; more is slower and more accurate");
    if heterogeneous {
        ui.add(Slider::new(&mut r.light_steps, 1..=512).logarithmic(true).text("light steps"))
            .on_hover_text("Subsegments per ray toward the light where its transmittance is marched");
    }
    ui.checkbox(&mut r.jitter, "jitter").on_hover_text(
        "Sample a uniformly random point of each subsegment (else its middle): trades banding for noise that averages out",
    );
    ui.checkbox(&mut r.pixel_jitter, "pixel jitter")
        .on_hover_text("Send each frame's ray through a random point of the pixel (anti-aliasing); else its centre");
    ComboBox::from_label("march")
        .selected_text(match r.march {
            March::Forward => "forward",
            March::Backward => "backward",
        })
        .show_ui(ui, |ui| {
            ui.selectable_value(&mut r.march, March::Forward, "forward").on_hover_text("From t0 to t1, carrying T");
            ui.selectable_value(&mut r.march, March::Backward, "backward")
                .on_hover_text("From t1 to t0, compositing over what lies behind");
        });
    ComboBox::from_label("quadrature")
        .selected_text(match r.quadrature {
            Quadrature::Riemann => "Riemann",
            Quadrature::EnergyConserving => "energy-conserving",
        })
        .show_ui(ui, |ui| {
            ui.selectable_value(&mut r.quadrature, Quadrature::Riemann, "Riemann")
                .on_hover_text("The lesson's sum: source * dx * T to the subsegment's far end (first order)");
            ui.selectable_value(&mut r.quadrature, Quadrature::EnergyConserving, "energy-conserving")
                .on_hover_text("source * (1 - exp(-sigma_t dx)) / sigma_t: exact for a constant source (second order)");
        });
    if r.march == March::Backward {
        ui.label("Backward marching cannot terminate early: it starts at the far end.")
            .on_hover_text("Termination settings apply to forward marching only");
    } else {
        ComboBox::from_label("termination")
            .selected_text(match r.termination {
                Termination::None => "none",
                Termination::Cutoff => "cut-off",
                Termination::Roulette => "Russian roulette",
            })
            .show_ui(ui, |ui| {
                ui.selectable_value(&mut r.termination, Termination::None, "none");
                ui.selectable_value(&mut r.termination, Termination::Cutoff, "cut-off")
                    .on_hover_text("Stop below the threshold: fast, biased dark");
                ui.selectable_value(&mut r.termination, Termination::Roulette, "Russian roulette")
                    .on_hover_text("Below the threshold survive with probability 1/d, T *= d: unbiased");
            });
        if r.termination != Termination::None {
            ui.add(Slider::new(&mut r.roulette_threshold, 0.0..=1.0).logarithmic(true).text("threshold"))
                .on_hover_text("Transmittance below which termination acts");
        }
        if r.termination == Termination::Roulette {
            ui.add(Slider::new(&mut r.roulette_d, 1.0..=100.0).logarithmic(true).text("d"))
                .on_hover_text("Survive with probability 1/d and multiply the transmittance by d");
        }
    }
    ui.horizontal(|ui| {
        let l = ui.label("seed");
        ui.add(DragValue::new(&mut r.seed)).labelled_by(l.id).on_hover_text("Seed of all random numbers");
    });
    if matches!(scene.medium.density, DensityDesc::Noise(_)) {
        ui.add(Slider::new(&mut r.bake_density, 0..=512).text("bake density"))
            .on_hover_text("Bake the noise into a grid of this many cells (0: evaluate noise directly, much slower)");
    }
    if heterogeneous {
        ui.add(Slider::new(&mut r.bake_light, 0..=512).text("bake light"))
            .on_hover_text("Bake the optical depth toward the light into a grid (0: march light steps per sample)");
    }
}

/// Light direction (angles and a drag pad), irradiance, background, exposure.
pub fn light_ui(ui: &mut Ui, scene: &mut Scene) {
    let (mut az, mut el) = angles_of(scene.light.dir_to_light);
    let before = (az, el);
    ui.add(Slider::new(&mut az, -180.0..=180.0).text("light azimuth °"))
        .on_hover_text("Direction toward the light: angle about +y, 0 = toward the camera's default side (+z)");
    ui.add(Slider::new(&mut el, -89.9..=89.9).text("light elevation °")).on_hover_text("Angle above the horizon");
    // Drag pad: x is azimuth, y is elevation.
    let (rect, resp) = ui.allocate_exact_size(egui::vec2(120.0, 60.0), egui::Sense::click_and_drag());
    let painter = ui.painter_at(rect);
    painter.rect_stroke(rect, 2.0, ui.visuals().widgets.inactive.fg_stroke, egui::StrokeKind::Inside);
    let to_pos = |az: f64, el: f64| {
        egui::pos2(
            rect.left() + ((az + 180.0) / 360.0) as f32 * rect.width(),
            rect.bottom() - ((el + 90.0) / 180.0) as f32 * rect.height(),
        )
    };
    painter.circle_filled(to_pos(az, el), 4.0, ui.visuals().selection.bg_fill);
    if let Some(p) = resp.interact_pointer_pos().filter(|_| resp.dragged() || resp.clicked()) {
        az = (((p.x - rect.left()) / rect.width()) as f64 * 360.0 - 180.0).clamp(-180.0, 180.0);
        el = (((rect.bottom() - p.y) / rect.height()) as f64 * 180.0 - 90.0).clamp(-89.9, 89.9);
    }
    resp.on_hover_text("Drag to move the light: left-right is azimuth, up-down is elevation");
    if (az, el) != before {
        scene.light.dir_to_light = dir_of(az, el);
    }

    let e = &mut scene.light.irradiance;
    let mut intensity = e.max_channel();
    let mut colour = if intensity > 0.0 { e.0.map(|c| (c / intensity) as f32) } else { [1.0; 3] };
    ui.horizontal(|ui| {
        let changed_c =
            ui.color_edit_button_rgb(&mut colour).on_hover_text("Colour of the light's irradiance").changed();
        let changed_i = ui
            .add(Slider::new(&mut intensity, 0.0..=100.0).logarithmic(true).text("irradiance"))
            .on_hover_text("Irradiance E on a plane perpendicular to the light (largest channel)")
            .changed();
        if changed_c || changed_i {
            *e = Rgb(colour.map(|c| c as f64 * intensity));
        }
    });
    let mut bg = scene.background.0.map(|c| c as f32);
    ui.horizontal(|ui| {
        if ui.color_edit_button_rgb(&mut bg).on_hover_text("Radiance behind the volume, seen through it").changed() {
            scene.background = Rgb(bg.map(|c| c as f64));
        }
        ui.label("background");
    });
    ui.add(Slider::new(&mut scene.render.exposure, -10.0..=10.0).text("exposure (stops)"))
        .on_hover_text("Display only: radiance * 2^exposure before the tone map; does not restart accumulation");
    ComboBox::from_label("tone map")
        .selected_text(match scene.render.tonemap {
            Tonemap::Clamp => "clamp",
            Tonemap::Reinhard => "Reinhard",
        })
        .show_ui(ui, |ui| {
            ui.selectable_value(&mut scene.render.tonemap, Tonemap::Clamp, "clamp");
            ui.selectable_value(&mut scene.render.tonemap, Tonemap::Reinhard, "Reinhard");
        });
}

/// Camera field of view.
pub fn camera_ui(ui: &mut Ui, scene: &mut Scene) -> bool {
    ui.add(Slider::new(&mut scene.camera.fov_y_deg, 5.0..=120.0).text("fov y °"))
        .on_hover_text("Vertical field of view");
    ui.button("Reset camera (R)").on_hover_text("Back to the scene's camera").clicked()
}
