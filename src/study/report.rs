//! Reporting a study: the markdown tables, the CSV and the Pareto front of time
//! per frame against error.
//!
//! How it works: the main table and the Pareto front hold the rows compared with
//! the converged ray marcher (the marcher's and volpath's single-scattering
//! rows); [`volpath_markdown`] adds what volpath's paths cost; the bounce sweep,
//! compared with volpath at 64 bounces, has its own table
//! ([`bounces_markdown`]) with the mean radiance of each row relative to that
//! image. The CSV holds every row, with the reference it was compared with.
//!
//! Time to error: each row's convergence curve ([`Row::curve`], relative RMSE
//! at 1, 2, 4, ... frames of the fixed-time run) gives the time to each of
//! [`TIME_TO_TARGETS`] through [`crate::convergence::Curve::time_to`], written
//! with how it was found ([`time_to_cell`]: measured, interpolated in log-log
//! between two checkpoints, extrapolated along the tail slope, or "not
//! reached" where the tail no longer converges, a bias floor), and the fitted
//! log-log slope of error against frames ([`slope_cell`]).

use super::configs::{BOUNCE_REFERENCE, Group, ReferenceKind};
use super::measure::{MIN_CURVE_FRAMES, Reference, Row, StudyOptions, TIME_TO_TARGETS};
use crate::convergence::{Method, TimeTo};

/// The rows compared with the ray marcher's reference.
fn against_marcher(rows: &[Row]) -> impl Iterator<Item = (usize, &Row)> {
    rows.iter().enumerate().filter(|(_, r)| r.config.group.reference() == ReferenceKind::Marcher)
}

/// How a time to error was found, as the report and the CSV write it.
pub fn method_name(m: Method) -> &'static str {
    match m {
        Method::Measured => "measured",
        Method::Interpolated => "interpolated",
        Method::Extrapolated => "extrapolated",
    }
}

/// Seconds for a table cell, in milliseconds below a second.
fn seconds(secs: f64) -> String {
    if !secs.is_finite() {
        format!("{secs} s")
    } else if secs >= 100.0 {
        format!("{secs:.0} s")
    } else if secs >= 1.0 {
        format!("{secs:.3} s")
    } else if secs >= 0.01 {
        format!("{:.1} ms", secs * 1e3)
    } else {
        format!("{:.3} ms", secs * 1e3)
    }
}

/// A time to error as a table cell: "12.3 ms (6 frames, interpolated)", or
/// "not reached" for `None` (the curve's tail no longer converges: a bias
/// floor, or the reference's noise).
pub fn time_to_cell(t: Option<TimeTo>) -> String {
    let Some(t) = t else { return "not reached".into() };
    let frames = match t.frames {
        f if f >= 1e6 => format!("{f:.2e} frames"),
        f if format!("{f:.0}") == "1" => "1 frame".into(),
        f => format!("{f:.0} frames"),
    };
    format!("{} ({frames}, {})", seconds(t.secs), method_name(t.method))
}

/// The fitted log-log slope of a row's curve, or "-" where it has none.
pub fn slope_cell(r: &Row) -> String {
    let k = r.curve.slope();
    if k.is_finite() { format!("{k:+.2}") } else { "-".into() }
}

/// A target as a percentage: "1 %", "0.1 %".
fn percent(target: f64) -> String {
    format!("{} %", 100.0 * target)
}

/// Markdown table of the rows compared with the ray marcher's reference, with
/// each row's time to [`TIME_TO_TARGETS`] and the slope of its curve.
pub fn markdown(rows: &[Row], reference: &Reference, o: &StudyOptions) -> String {
    let relative_noise = reference.noise_rms / reference.mean.max(1e-300);
    let mut s = format!(
        "Reference: {:.1} s; mean radiance {:.4}; noise (RMS standard error) {:.2e} ({:.3}% of the mean). Errors below twice that are marked `≤ noise`.\n\n",
        reference.secs,
        reference.mean,
        reference.noise_rms,
        100.0 * relative_noise
    );
    s += &format!(
        "Time to error: relative RMSE (RMSE over the reference's mean) is measured, untimed, after 1, 2, 4, ... \
         frames of the fixed-time run ({b} s, and at least {MIN_CURVE_FRAMES} frames); the time to a target is the \
         frames' own render time at the first checkpoint below it, *measured* if that is the first checkpoint, \
         *interpolated* (log-log) from the checkpoint before otherwise, *extrapolated* along the slope of the \
         curve's last half when no checkpoint gets there, and *not reached* when that tail no longer converges \
         (slope above {conv}: a bias floor). The slope is the least-squares slope of log(error) against \
         log(frames) over the checkpoints (-0.5 for independent noise, 0 at a bias floor).\n\n",
        b = o.budget_secs,
        conv = crate::convergence::CONVERGING_SLOPE,
    );
    let [t1, t2] = TIME_TO_TARGETS;
    s += &format!(
        "| configuration | ms/frame | M samples/s | RMSE @{f} frames | bias @{f} | rel. error @{f} | max error @{f} | NaN/Inf | frames in {b} s | RMSE @{b} s | time to {p1} | time to {p2} | slope |\n",
        f = o.frames,
        b = o.budget_secs,
        p1 = percent(t1),
        p2 = percent(t2),
    );
    s += "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
    let floor = 2.0 * reference.noise_rms;
    let e = |v: f64| if v <= floor { format!("≤ noise ({v:.1e})") } else { format!("{v:.2e}") };
    // A target within twice the reference's own noise: the measured error
    // cannot fall much below that noise, so such a time is an upper bound.
    let noisy_target = |t: f64| t <= 2.0 * relative_noise;
    let cell = |r: &Row, t: f64| {
        let c = time_to_cell(r.curve.time_to(t));
        if noisy_target(t) { format!("{c} †") } else { c }
    };
    for (_, r) in against_marcher(rows) {
        s += &format!(
            "| {} | {:.2} | {:.2} | {} | {:+.2e} | {:.2}% | {:.2e} | {} | {} | {} | {} | {} | {} |\n",
            r.config.label,
            r.ms_per_frame,
            r.samples_per_sec / 1e6,
            e(r.fixed_frames.rmse),
            r.fixed_frames.mean_bias,
            100.0 * r.fixed_frames.rmse / reference.mean.max(1e-12),
            r.fixed_frames.max_abs,
            r.fixed_frames.non_finite,
            r.budget_frames,
            e(r.fixed_time.rmse),
            cell(r, t1),
            cell(r, t2),
            slope_cell(r),
        );
    }
    if TIME_TO_TARGETS.iter().any(|t| noisy_target(*t)) {
        s += "\n† The target is within twice the reference's own relative noise: the measured error levels off \
              near that noise, so the time is an upper bound, and \"not reached\" may be the reference's floor \
              rather than the row's.\n";
    }
    s
}

/// What volpath's single-scattering rows cost: bounces, lookups and their
/// rates. Empty without such rows.
pub fn volpath_markdown(rows: &[Row]) -> String {
    let counted: Vec<&Row> = against_marcher(rows).map(|(_, r)| r).filter(|r| r.counts.is_some()).collect();
    if counted.is_empty() {
        return String::new();
    }
    let mut s = format!(
        "What volpath's paths do (a sample is one path; lookups are tentative collisions, one density lookup \
         each; counted over at most {} pixels of frame 0 on one thread, apart from the timing):\n\n",
        super::measure::COUNT_PATHS
    );
    s += "| configuration | ms/frame | M samples/s | bounces/path | lookups/sample | shadow lookups/sample | M lookups/s |\n";
    s += "|---|---:|---:|---:|---:|---:|---:|\n";
    for r in counted {
        let Some(c) = r.counts else { continue };
        s += &format!(
            "| {} | {:.2} | {:.3} | {:.3} | {:.2} | {:.2} | {:.2} |\n",
            r.config.label,
            r.ms_per_frame,
            r.samples_per_sec / 1e6,
            c.bounces_per_path(),
            c.lookups_per_path(),
            c.shadow_lookups_per_path(),
            r.samples_per_sec * c.lookups_per_path() / 1e6
        );
    }
    s
}

/// The bounce sweep: how much light each scattering order adds, as the mean
/// radiance of each row relative to volpath at [`BOUNCE_REFERENCE`] bounces.
/// Empty without bounce rows.
pub fn bounces_markdown(rows: &[Row], reference: &Reference, o: &StudyOptions) -> String {
    let sweep: Vec<&Row> = rows.iter().filter(|r| r.config.group == Group::Bounces).collect();
    if sweep.is_empty() {
        return String::new();
    }
    let m = reference.mean.max(1e-300);
    let mut s = format!(
        "Bounces, against volpath at {BOUNCE_REFERENCE} bounces ({} frames, {:.1} s; mean radiance {:.4}; noise \
         {:.2e}): light that scattered more than once is not in the ray marcher's image, so these rows are not \
         compared with it. \"relative mean\" is the row's image mean after {} frames over the reference's (± two \
         standard errors, the row's and the reference's); \"adds\" is what the row adds to the one before (the \
         rows share their random numbers, so this difference is far less noisy than the ±).\n\n",
        reference.frames, reference.secs, reference.mean, reference.noise_rms, o.frames
    );
    s += &format!(
        "| configuration | ms/frame | M samples/s | bounces/path | lookups/sample | relative mean @{f} | adds | RMSE @{f} | RMSE @{b} s |\n",
        f = o.frames,
        b = o.budget_secs
    );
    s += "|---|---:|---:|---:|---:|---:|---:|---:|---:|\n";
    let mut previous: Option<f64> = None;
    for r in sweep {
        let rel = (r.fixed_frames.reference_mean + r.fixed_frames.mean_bias) / m;
        let adds = previous.map_or("-".to_string(), |p| format!("{:+.2}%", 100.0 * (rel - p)));
        previous = Some(rel);
        let (bounces, lookups) = r.counts.map_or(("-".into(), "-".into()), |c| {
            (format!("{:.3}", c.bounces_per_path()), format!("{:.2}", c.lookups_per_path()))
        });
        s += &format!(
            "| {} | {:.2} | {:.3} | {bounces} | {lookups} | {:.2}% ± {:.2}% | {adds} | {:.2e} | {:.2e} |\n",
            r.config.label,
            r.ms_per_frame,
            r.samples_per_sec / 1e6,
            100.0 * rel,
            200.0 * relative_mean_error(r, reference),
            r.fixed_frames.rmse,
            r.fixed_time.rmse,
        );
    }
    s
}

/// The standard error of a bounce row's mean relative to the reference's mean:
/// both images' errors, over the reference's mean.
pub(crate) fn relative_mean_error(r: &Row, reference: &Reference) -> f64 {
    r.mean_std_error.hypot(reference.mean_std_error) / reference.mean.max(1e-300)
}

/// The CSV columns of the time to `target`: seconds, frames and method
/// (`measured`, `interpolated`, `extrapolated`, or `not_reached` with the
/// seconds and frames empty).
fn time_to_csv(t: Option<TimeTo>) -> String {
    match t {
        Some(t) => format!("{:.6e},{:.3},{}", t.secs, t.frames, method_name(t.method)),
        None => ",,not_reached".into(),
    }
}

/// CSV of the rows: every row, with the reference it was compared with
/// (`marcher`, or `volpath_64` for the bounce sweep), for volpath rows what its
/// paths did, then the time to 1 % and to 0.1 % relative RMSE (seconds,
/// frames, method), the curve's slope and the curve itself, as
/// `frames:seconds:relative RMSE` points separated by spaces.
pub fn csv(rows: &[Row]) -> String {
    let mut s = String::from(
        "configuration,group,ms_per_frame,samples_per_sec,rmse_frames,bias_frames,max_frames,nonfinite_frames,budget_frames,rmse_time,bias_time,max_time,nonfinite_time,reference,reference_mean,mean_std_error,bounces_per_path,lookups_per_sample,shadow_lookups_per_sample,time_1pct_secs,time_1pct_frames,time_1pct_method,time_0.1pct_secs,time_0.1pct_frames,time_0.1pct_method,slope,curve\n",
    );
    for r in rows {
        let (a, b) = (&r.fixed_frames, &r.fixed_time);
        let reference = match r.config.group.reference() {
            ReferenceKind::Marcher => "marcher".to_string(),
            ReferenceKind::Bounces => format!("volpath_{BOUNCE_REFERENCE}"),
        };
        let counts = r.counts.map_or(",,".to_string(), |c| {
            format!("{:.6},{:.6},{:.6}", c.bounces_per_path(), c.lookups_per_path(), c.shadow_lookups_per_path())
        });
        let times: Vec<String> = TIME_TO_TARGETS.iter().map(|t| time_to_csv(r.curve.time_to(*t))).collect();
        let times = times.join(",");
        let slope = r.curve.slope();
        let slope = if slope.is_finite() { format!("{slope:.4}") } else { String::new() };
        let curve: Vec<String> =
            r.curve.points.iter().map(|p| format!("{}:{:.6e}:{:.6e}", p.frames, p.secs, p.error)).collect();
        let curve = curve.join(" ");
        s += &format!(
            "\"{}\",{},{:.4},{:.1},{:.6e},{:.6e},{:.6e},{},{},{:.6e},{:.6e},{:.6e},{},{reference},{:.6e},{:.6e},{counts},{times},{slope},{curve}\n",
            r.config.label,
            r.config.group.name(),
            r.ms_per_frame,
            r.samples_per_sec,
            a.rmse,
            a.mean_bias,
            a.max_abs,
            a.non_finite,
            r.budget_frames,
            b.rmse,
            b.mean_bias,
            b.max_abs,
            b.non_finite,
            a.reference_mean,
            r.mean_std_error,
        );
    }
    s
}

/// Indices of the rows on the Pareto front of (time per frame, error after the
/// fixed frames): no other row is both faster and more accurate. Only rows
/// compared with the ray marcher's reference take part.
pub fn pareto_front(rows: &[Row]) -> Vec<usize> {
    let mut idx: Vec<usize> =
        against_marcher(rows).filter(|(_, r)| r.fixed_frames.non_finite == 0).map(|(i, _)| i).collect();
    idx.sort_by(|&a, &b| rows[a].ms_per_frame.total_cmp(&rows[b].ms_per_frame));
    let mut best = f64::INFINITY;
    let mut front = Vec::new();
    for i in idx {
        if rows[i].fixed_frames.rmse < best {
            best = rows[i].fixed_frames.rmse;
            front.push(i);
        }
    }
    front
}
