//! The ray probe's volpath plot: along the pinned camera ray, sigma_maj of each
//! majorant segment as a step curve over the true sigma_t(t), and the tentative
//! collisions of a few frames' paths, null ones apart from the real ones
//! (scattering, absorption).
//!
//! How it works: the probe ([`crate::probe::VolpathProbe`]) holds the segments
//! the tracker walked and each collision with sigma_t at its point; a collision
//! is drawn at (t, sigma_t), so the gap up to the step curve is the null part
//! (a null collision is likely where sigma_t is far below sigma_maj). The counts
//! under the plot say what the tracking cost: lookups on the camera ray and on
//! every other ray of those paths.

use crate::integrator::tracking::Collision;
use crate::probe::{Probe, VolpathProbe};
use egui::{Color32, Ui};
use egui_plot::{Legend, Line, Plot, PlotPoints, Points};

/// The collisions of `kind`, as (t, sigma_t) points.
fn points_of(v: &VolpathProbe, kind: Collision) -> Vec<[f64; 2]> {
    v.collisions.iter().filter(|c| c.kind == kind).map(|c| [c.t as f64, c.sigma_t as f64]).collect()
}

/// The volpath plot of probe `p`, and what its tracking cost.
pub fn volpath_probe_ui(ui: &mut Ui, p: &Probe, v: &VolpathProbe) {
    let majorant: Vec<[f64; 2]> = v
        .segments
        .iter()
        .flat_map(|s| [[s.t0 as f64, s.sigma_maj as f64], [s.t1 as f64, s.sigma_maj as f64]])
        .collect();
    let scale = v.sigma_t_max as f64;
    let sigma_t: Vec<[f64; 2]> = p.curve.iter().map(|c| [c.t as f64, c.density as f64 * scale]).collect();
    let null = points_of(v, Collision::Null);
    let scatter = points_of(v, Collision::Scatter);
    let absorb = points_of(v, Collision::Absorb);
    ui.label("volpath: tentative collisions on the camera ray and the majorant sigma_maj");
    Plot::new("probe_volpath").height(170.0).legend(Legend::default()).allow_scroll(false).show(ui, move |pu| {
        // A step curve: its vertical jumps must not be aggregated into bands.
        pu.line(Line::new("sigma_maj (per segment)", PlotPoints::from(majorant)).allow_band(false));
        pu.line(Line::new("sigma_t(t)", PlotPoints::from(sigma_t)));
        pu.points(Points::new("null", PlotPoints::from(null)).radius(2.5).color(Color32::GRAY));
        pu.points(Points::new("scatter", PlotPoints::from(scatter)).radius(3.5).color(Color32::LIGHT_BLUE));
        pu.points(Points::new("absorb", PlotPoints::from(absorb)).radius(3.5).color(Color32::LIGHT_RED));
    });
    let walked = v.segments.last().map_or(p.t0, |s| s.t1);
    ui.label(format!(
        "{} frames: {} tentative collisions on the camera ray ({} null, {} scatter, {} absorb), \
         {} majorant segments walked to t = {walked:.3}; {} more lookups on shadow rays and later bounces",
        v.frames,
        v.collisions.len(),
        v.count(Collision::Null),
        v.count(Collision::Scatter),
        v.count(Collision::Absorb),
        v.segments.len(),
        v.other_collisions,
    ))
    .on_hover_text(
        "Each frame's path flies from t0 until a real collision (scatter or absorb) or the exit; null \
         collisions only cost a density lookup. Collisions are plotted at sigma_t of their point: the \
         closer sigma_t is to sigma_maj, the likelier a collision is real. A finer or tighter majorant \
         means fewer null collisions; majorant scale adds them",
    );
}
