//! Reporting a study: the markdown tables, the CSV and the Pareto front of time
//! per frame against error.
//!
//! How it works: the main table and the Pareto front hold the rows compared with
//! the converged ray marcher (the marcher's and volpath's single-scattering
//! rows); [`volpath_markdown`] adds what volpath's paths cost; the bounce sweep,
//! compared with volpath at 64 bounces, has its own table
//! ([`bounces_markdown`]) with the mean radiance of each row relative to that
//! image. The CSV holds every row, with the reference it was compared with.

use super::configs::{BOUNCE_REFERENCE, Group, ReferenceKind};
use super::measure::{Reference, Row, StudyOptions};

/// The rows compared with the ray marcher's reference.
fn against_marcher(rows: &[Row]) -> impl Iterator<Item = (usize, &Row)> {
    rows.iter().enumerate().filter(|(_, r)| r.config.group.reference() == ReferenceKind::Marcher)
}

/// Markdown table of the rows compared with the ray marcher's reference.
pub fn markdown(rows: &[Row], reference: &Reference, o: &StudyOptions) -> String {
    let mut s = format!(
        "Reference: {:.1} s; mean radiance {:.4}; noise (RMS standard error) {:.2e}. Errors below twice that are marked `≤ noise`.\n\n",
        reference.secs, reference.mean, reference.noise_rms
    );
    s += &format!(
        "| configuration | ms/frame | M samples/s | RMSE @{f} frames | bias @{f} | rel. error @{f} | max error @{f} | NaN/Inf | frames in {b} s | RMSE @{b} s |\n",
        f = o.frames,
        b = o.budget_secs
    );
    s += "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
    let floor = 2.0 * reference.noise_rms;
    let e = |v: f64| if v <= floor { format!("≤ noise ({v:.1e})") } else { format!("{v:.2e}") };
    for (_, r) in against_marcher(rows) {
        s += &format!(
            "| {} | {:.2} | {:.2} | {} | {:+.2e} | {:.2}% | {:.2e} | {} | {} | {} |\n",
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
        );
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

/// CSV of the rows: every row, with the reference it was compared with
/// (`marcher`, or `volpath_64` for the bounce sweep) and, for volpath rows, what
/// its paths did.
pub fn csv(rows: &[Row]) -> String {
    let mut s = String::from(
        "configuration,group,ms_per_frame,samples_per_sec,rmse_frames,bias_frames,max_frames,nonfinite_frames,budget_frames,rmse_time,bias_time,max_time,nonfinite_time,reference,reference_mean,mean_std_error,bounces_per_path,lookups_per_sample,shadow_lookups_per_sample\n",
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
        s += &format!(
            "\"{}\",{},{:.4},{:.1},{:.6e},{:.6e},{:.6e},{},{},{:.6e},{:.6e},{:.6e},{},{reference},{:.6e},{:.6e},{counts}\n",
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
