//! Convergence curves: an image's error against a reference as frames
//! accumulate, the fitted slope of that curve, and the time it takes to reach a
//! target error. The figure users of a progressive renderer care about is not
//! the time per frame but the time until the image is right; the benchmark
//! (`volscope bench --time-to-error`), the study and the viewer's convergence
//! plot all read it from here.
//!
//! How it works: a [`Curve`] holds (frames, seconds, error) points in the order
//! they were measured, at frame counts that grow geometrically (1, 2, 4, ...:
//! [`is_checkpoint`]) so that a log-log fit weighs every octave of frames alike.
//! [`Curve::slope`] is the least-squares slope of ln(error) against ln(frames):
//! -0.5 for independent Monte Carlo noise, steeper for stratified samplers, 0
//! where a bias floor dominates. [`Curve::time_to`] finds the first point at or
//! below the target: the time is interpolated between it and the point before
//! (linearly in log(time) against log(error), the shape of a power law), or is
//! that point's own when the first point is already below. A target never
//! reached within the measured frames is extrapolated along the slope of the
//! curve's last half, if that half still converges (slope below
//! [`CONVERGING_SLOPE`]) and the target lies within [`MAX_EXTRAPOLATION`] times
//! the measured frames; otherwise it is out of reach (a bias floor, or noise in
//! the reference). An extrapolation cannot see a floor the curve has not met
//! yet: it is a lower bound, and the tables say which figures are extrapolated.

/// One measurement of a curve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CurvePoint {
    /// Frames (samples per pixel) accumulated.
    pub frames: u32,
    /// Seconds of rendering for those frames (the frames' own times).
    pub secs: f64,
    /// The error against the reference (relative RMSE where the caller says so).
    pub error: f64,
}

/// An error curve, in measuring order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Curve {
    /// The measurements, frames increasing.
    pub points: Vec<CurvePoint>,
}

/// How a [`TimeTo`] was obtained.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// A measured point at or below the target (the first one).
    Measured,
    /// Between the last measured point above the target and the first below.
    Interpolated,
    /// Beyond the measured frames, along the fitted slope of the curve's tail.
    Extrapolated,
}

/// The time (and frames) to reach a target error.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TimeTo {
    /// Seconds of rendering.
    pub secs: f64,
    /// Frames (fractional where interpolated or extrapolated).
    pub frames: f64,
    /// How it was found.
    pub method: Method,
}

/// A tail slope above this (flatter) counts as not converging: extrapolating
/// along it would promise a time the renderer never reaches.
pub const CONVERGING_SLOPE: f64 = -0.1;

/// Extrapolation reaches at most this many times the measured frames; further
/// out, a bias floor the curve has not met yet would make the figure
/// meaningless (the study's first runs printed times of 10^10 s), so the target
/// counts as not reached.
pub const MAX_EXTRAPOLATION: f64 = 1000.0;

/// Whether a curve records a point after `frames` frames: 1, 2, 4, 8, ...
pub fn is_checkpoint(frames: u32) -> bool {
    frames.is_power_of_two()
}

/// Least-squares slope of ln(y) against ln(x) over the points with x, y > 0
/// (NaN for fewer than two).
fn log_log_slope(points: impl Iterator<Item = (f64, f64)>) -> f64 {
    let p: Vec<(f64, f64)> = points.filter(|(x, y)| *x > 0.0 && *y > 0.0).map(|(x, y)| (x.ln(), y.ln())).collect();
    if p.len() < 2 {
        return f64::NAN;
    }
    let n = p.len() as f64;
    let (mx, my) = (p.iter().map(|a| a.0).sum::<f64>() / n, p.iter().map(|a| a.1).sum::<f64>() / n);
    let num: f64 = p.iter().map(|(x, y)| (x - mx) * (y - my)).sum();
    let den: f64 = p.iter().map(|(x, _)| (x - mx).powi(2)).sum();
    if den > 0.0 { num / den } else { f64::NAN }
}

impl Curve {
    /// Adds a point.
    pub fn push(&mut self, frames: u32, secs: f64, error: f64) {
        self.points.push(CurvePoint { frames, secs, error });
    }

    /// Fitted slope of ln(error) against ln(frames) over every point.
    pub fn slope(&self) -> f64 {
        log_log_slope(self.points.iter().map(|p| (p.frames as f64, p.error)))
    }

    /// Fitted slope over the last half of the points (at least two).
    pub fn tail_slope(&self) -> f64 {
        let n = self.points.len();
        let from = (n / 2).min(n.saturating_sub(2));
        log_log_slope(self.points[from..].iter().map(|p| (p.frames as f64, p.error)))
    }

    /// The time to reach `target`; `None` if the curve never gets there and its
    /// tail no longer converges (or the curve is empty).
    pub fn time_to(&self, target: f64) -> Option<TimeTo> {
        let i = self.points.iter().position(|p| p.error <= target);
        match i {
            Some(0) => {
                let p = self.points[0];
                Some(TimeTo { secs: p.secs, frames: p.frames as f64, method: Method::Measured })
            }
            Some(i) => {
                let (a, b) = (self.points[i - 1], self.points[i]);
                if a.error <= 0.0 || b.error <= 0.0 || a.error == b.error {
                    return Some(TimeTo { secs: b.secs, frames: b.frames as f64, method: Method::Measured });
                }
                // Fraction of the way from a to b in log(error).
                let f = (target.ln() - a.error.ln()) / (b.error.ln() - a.error.ln());
                let lerp_log = |x: f64, y: f64| (x.ln() + f * (y.ln() - x.ln())).exp();
                let secs = if a.secs > 0.0 && b.secs > 0.0 { lerp_log(a.secs, b.secs) } else { b.secs };
                Some(TimeTo { secs, frames: lerp_log(a.frames as f64, b.frames as f64), method: Method::Interpolated })
            }
            None => {
                let last = *self.points.last()?;
                let s = self.tail_slope();
                if s.is_nan() || s >= CONVERGING_SLOPE || last.error <= 0.0 || last.frames == 0 {
                    return None;
                }
                // error ~ frames^s from the last point on.
                let frames = last.frames as f64 * (target / last.error).powf(1.0 / s);
                if frames > MAX_EXTRAPOLATION * last.frames as f64 {
                    return None;
                }
                let secs = last.secs * frames / last.frames as f64;
                Some(TimeTo { secs, frames, method: Method::Extrapolated })
            }
        }
    }
}

impl std::fmt::Display for TimeTo {
    /// "1.230 s (40 frames)", the frames followed by "interpolated" or
    /// "extrapolated" where they are not a measured point.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let secs = if self.secs < 10.0 { format!("{:.3} s", self.secs) } else { format!("{:.1} s", self.secs) };
        match self.method {
            Method::Measured => write!(f, "{secs} ({} frames)", self.frames.round()),
            Method::Interpolated => write!(f, "{secs} ({:.0} frames, interpolated)", self.frames),
            Method::Extrapolated => write!(f, "{secs} ({:.0} frames, extrapolated)", self.frames),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// error = c frames^s, 10 ms a frame, at the checkpoints up to `max`.
    fn power_law(c: f64, s: f64, max: u32) -> Curve {
        let mut curve = Curve::default();
        for f in (1..=max).filter(|f| is_checkpoint(*f)) {
            curve.push(f, 0.01 * f as f64, c * (f as f64).powf(s));
        }
        curve
    }

    #[test]
    fn the_slope_of_a_power_law_is_its_exponent() {
        assert!((power_law(0.2, -0.5, 256).slope() + 0.5).abs() < 1e-12);
        assert!((power_law(0.2, -1.0, 256).tail_slope() + 1.0).abs() < 1e-12);
        assert!(Curve::default().slope().is_nan());
    }

    #[test]
    fn time_to_is_measured_interpolated_or_extrapolated_along_the_law() {
        // 0.16 / sqrt(f) reaches 0.01 at f = 256 exactly: the measured point.
        let c = power_law(0.16, -0.5, 512);
        let t = c.time_to(0.01).unwrap();
        assert!(matches!(t.method, Method::Interpolated | Method::Measured), "{t:?}");
        assert!((t.frames - 256.0).abs() < 1e-6 && (t.secs - 2.56).abs() < 1e-9, "{t:?}");
        // 0.02 is reached at f = 64; between checkpoints 0.015 at f = 113.8.
        let t = c.time_to(0.015).unwrap();
        assert!((t.frames - (0.16f64 / 0.015).powi(2)).abs() < 1e-6, "{t:?}");
        // Beyond the curve: along the slope.
        let t = power_law(0.16, -0.5, 64).time_to(0.001).unwrap();
        assert_eq!(t.method, Method::Extrapolated);
        assert!((t.frames - 25600.0).abs() < 1e-3, "{t:?}");
        // Too far out along a shallow slope: not reached.
        assert_eq!(power_law(0.16, -0.25, 64).time_to(0.001), None);
        // Already below at the first frame.
        assert_eq!(c.time_to(0.5).unwrap().method, Method::Measured);
    }

    #[test]
    fn a_bias_floor_is_out_of_reach() {
        let mut c = Curve::default();
        for f in (0..=12).map(|k| 1u32 << k) {
            c.push(f, f as f64, 0.02 + 0.02 / (f as f64).sqrt());
        }
        // The tail flattens toward 0.02: 0.01 is never reached.
        assert!(c.tail_slope() > CONVERGING_SLOPE, "{}", c.tail_slope());
        assert_eq!(c.time_to(0.01), None);
        assert!(c.time_to(0.03).is_some());
    }
}
