//! The ray probe panel: its heading and unpin button, and plots of the pinned
//! ray along t from t0 to t1: density, transmittance T(t), where the file has a velocity grid the
//! speed along the ray, light transmittance at each sample, and each sample's
//! contribution with the running sum. The
//! fine curves show what the samples estimate; the markers show where the
//! current settings put the samples. The render worker computes the probe; while
//! the one on hand belongs to the scene loaded before, the panel greys it and
//! says the new one is being probed.
//!
//! For volpath there are no marched samples: the density and transmittance
//! curves stay, and the light and contribution plots give way to the camera
//! ray's tentative collisions under its majorant (`probe_volpath_ui.rs`).

use super::probe_volpath_ui::volpath_probe_ui;
use crate::probe::Probe;
use egui::Ui;
use egui_plot::{Legend, Line, Plot, PlotPoints, Points};

fn plot(ui: &mut Ui, id: &str, title: &str, build: impl FnOnce(&mut egui_plot::PlotUi) + 'static) {
    ui.label(title);
    Plot::new(id).height(120.0).legend(Legend::default()).allow_scroll(false).show(ui, build);
}

/// The panel: heading, unpin button and the plots of `p`, greyed when `stale`.
/// Returns true when the unpin button was clicked.
pub fn probe_ui(ui: &mut Ui, p: &Probe, stale: bool) -> bool {
    let unpin = ui
        .horizontal(|ui| {
            ui.heading("Ray probe");
            ui.button("Unpin (Esc)").clicked()
        })
        .inner;
    if stale {
        ui.horizontal(|ui| {
            ui.spinner();
            ui.label("of the scene before: probing the new one");
        });
    }
    egui::ScrollArea::vertical().show(ui, |ui| ui.add_enabled_ui(!stale, |ui| probe_plots_ui(ui, p)));
    unpin
}

/// All probe plots (green channel, the middle of RGB, where coefficients are coloured).
fn probe_plots_ui(ui: &mut Ui, p: &Probe) {
    let estimate = match &p.volpath {
        Some(v) => format!("volpath, mean of {} frames", v.frames),
        None => format!("{} samples", p.samples.len()),
    };
    ui.label(format!(
        "pixel ({}, {}): t0 = {:.3}, t1 = {:.3}, {estimate}, value {:.4} {:.4} {:.4}, cos theta {:.3}",
        p.pixel.0, p.pixel.1, p.t0, p.t1, p.radiance.x, p.radiance.y, p.radiance.z, p.cos_theta
    ));
    let curve_d: Vec<[f64; 2]> = p.curve.iter().map(|c| [c.t as f64, c.density as f64]).collect();
    let samp_d: Vec<[f64; 2]> = p.samples.iter().map(|s| [s.t as f64, s.density as f64]).collect();
    plot(ui, "probe_density", "density d(t)", move |pu| {
        pu.line(Line::new("d(t)", PlotPoints::from(curve_d)));
        if !samp_d.is_empty() {
            pu.points(Points::new("samples", PlotPoints::from(samp_d)).radius(3.0));
        }
    });
    let curve_t: Vec<[f64; 2]> = p.curve.iter().map(|c| [c.t as f64, c.transmittance.y as f64]).collect();
    let samp_t: Vec<[f64; 2]> = p.samples.iter().map(|s| [s.t as f64, s.transmittance.y as f64]).collect();
    plot(ui, "probe_transmittance", "transmittance T(t) from t0", move |pu| {
        pu.line(Line::new("T(t)", PlotPoints::from(curve_t)));
        if !samp_t.is_empty() {
            pu.points(Points::new("T before sample", PlotPoints::from(samp_t)).radius(3.0));
        }
    });
    let speed: Vec<[f64; 2]> =
        p.curve.iter().filter_map(|c| c.speed_along_ray.map(|v| [c.t as f64, v as f64])).collect();
    if !speed.is_empty() {
        plot(ui, "probe_speed", "speed along the ray v . dir (units/s, from the velocity grid)", move |pu| {
            pu.line(Line::new("v . dir", PlotPoints::from(speed)));
        });
    }
    if let Some(v) = &p.volpath {
        volpath_probe_ui(ui, p, v);
        return;
    }
    let light: Vec<[f64; 2]> = p.samples.iter().map(|s| [s.t as f64, s.light_transmittance.y as f64]).collect();
    plot(ui, "probe_light", "light transmittance at each sample", move |pu| {
        pu.points(Points::new("T_light", PlotPoints::from(light.clone())).radius(3.0));
        pu.line(Line::new("", PlotPoints::from(light)));
    });
    let contrib: Vec<[f64; 2]> = p.samples.iter().map(|s| [s.t as f64, s.contribution.y as f64]).collect();
    let sum: Vec<[f64; 2]> = p.samples.iter().map(|s| [s.t as f64, s.running_sum.y as f64]).collect();
    plot(ui, "probe_contribution", "contribution per sample and running sum", move |pu| {
        pu.points(Points::new("contribution", PlotPoints::from(contrib)).radius(3.0));
        pu.line(Line::new("running sum", PlotPoints::from(sum)));
    });
}
