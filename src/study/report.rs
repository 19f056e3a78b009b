//! Reporting a study: the markdown table, the CSV and the Pareto front of time
//! per frame against error.

use super::measure::{Reference, Row, StudyOptions};

/// Markdown table of the rows.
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
    for r in rows {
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

/// CSV of the rows.
pub fn csv(rows: &[Row]) -> String {
    let mut s = String::from(
        "configuration,group,ms_per_frame,samples_per_sec,rmse_frames,bias_frames,max_frames,nonfinite_frames,budget_frames,rmse_time,bias_time,max_time,nonfinite_time\n",
    );
    for r in rows {
        let (a, b) = (&r.fixed_frames, &r.fixed_time);
        s += &format!(
            "\"{}\",{},{:.4},{:.1},{:.6e},{:.6e},{:.6e},{},{},{:.6e},{:.6e},{:.6e},{}\n",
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
            b.non_finite
        );
    }
    s
}

/// Indices of the rows on the Pareto front of (time per frame, error after the
/// fixed frames): no other row is both faster and more accurate.
pub fn pareto_front(rows: &[Row]) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..rows.len()).filter(|&i| rows[i].fixed_frames.non_finite == 0).collect();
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
