//! Small statistics helpers shared by tests, the study and the benchmark:
//! chi-square critical values, running mean / variance, and the fitted
//! convergence order of an error series.

/// Upper critical value of the chi-square distribution with `dof` degrees of
/// freedom at significance `alpha`, by the Wilson-Hilferty cube approximation
/// (relative error well under 1% for dof >= 10, which is how tests use it).
pub fn chi_square_critical(dof: usize, alpha: f64) -> f64 {
    let k = dof as f64;
    let z = normal_upper_quantile(alpha);
    let a = 2.0 / (9.0 * k);
    k * (1.0 - a + z * a.sqrt()).powi(3)
}

/// z such that P(Z > z) = alpha for a standard normal Z (Acklam's rational
/// approximation, relative error about 1e-9).
pub fn normal_upper_quantile(alpha: f64) -> f64 {
    // Acklam's rational approximation: tail formula below 0.02425, central above.
    let p = alpha.clamp(1e-300, 0.5);
    if p < 0.02425 {
        let q = (-2.0 * p.ln()).sqrt();
        let c = [
            -7.784_894_002_430_293e-3,
            -3.223_964_580_411_365e-1,
            -2.400_758_277_161_838,
            -2.549_732_539_343_734,
            4.374_664_141_464_968,
            2.938_163_982_698_783,
        ];
        let d = [7.784_695_709_041_462e-3, 3.224_671_290_700_398e-1, 2.445_134_137_142_996, 3.754_408_661_907_416];
        -(((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5])
            / ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0)
    } else {
        // Central region of the same approximation: x is the lower quantile of p.
        let a = [
            -3.969_683_028_665_376e1,
            2.209_460_984_245_205e2,
            -2.759_285_104_469_687e2,
            1.383_577_518_672_69e2,
            -3.066_479_806_614_716e1,
            2.506_628_277_459_239,
        ];
        let b = [
            -5.447_609_879_822_406e1,
            1.615_858_368_580_409e2,
            -1.556_989_798_598_866e2,
            6.680_131_188_771_972e1,
            -1.328_068_155_288_572e1,
        ];
        let q = p - 0.5;
        let r = q * q;
        let x = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q
            / (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1.0);
        -x
    }
}

/// Running mean and variance (Welford), in f64.
#[derive(Clone, Copy, Debug, Default)]
pub struct RunningStats {
    n: u64,
    mean: f64,
    m2: f64,
}

impl RunningStats {
    /// Adds one observation.
    pub fn push(&mut self, x: f64) {
        self.n += 1;
        let d = x - self.mean;
        self.mean += d / self.n as f64;
        self.m2 += d * (x - self.mean);
    }

    /// Number of observations.
    pub fn count(&self) -> u64 {
        self.n
    }

    /// Sample mean.
    pub fn mean(&self) -> f64 {
        self.mean
    }

    /// Unbiased sample variance (0 for fewer than two observations).
    pub fn variance(&self) -> f64 {
        if self.n < 2 { 0.0 } else { self.m2 / (self.n - 1) as f64 }
    }

    /// Standard error of the mean.
    pub fn std_error(&self) -> f64 {
        (self.variance() / self.n.max(1) as f64).sqrt()
    }
}

/// Least-squares slope of log(error) against log(1/steps); zero errors are skipped.
pub fn fitted_order(points: &[(u32, f64)]) -> f64 {
    let p: Vec<(f64, f64)> =
        points.iter().filter(|(_, e)| *e > 0.0).map(|(n, e)| (-(*n as f64).ln(), e.ln())).collect();
    let n = p.len() as f64;
    if p.len() < 2 {
        return f64::NAN;
    }
    let (mx, my) = (p.iter().map(|a| a.0).sum::<f64>() / n, p.iter().map(|a| a.1).sum::<f64>() / n);
    let num: f64 = p.iter().map(|(x, y)| (x - mx) * (y - my)).sum();
    let den: f64 = p.iter().map(|(x, _)| (x - mx).powi(2)).sum();
    num / den
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn critical_values_match_tables() {
        // Tabulated upper chi-square quantiles.
        assert!((chi_square_critical(10, 0.001) - 29.588).abs() < 0.5, "{}", chi_square_critical(10, 0.001));
        assert!((chi_square_critical(50, 0.01) - 76.154).abs() < 0.2, "{}", chi_square_critical(50, 0.01));
        assert!((chi_square_critical(100, 0.05) - 124.34).abs() < 1.5, "{}", chi_square_critical(100, 0.05));
        assert!((normal_upper_quantile(1e-4) - 3.719).abs() < 0.01);
        assert!((normal_upper_quantile(0.001) - 3.090).abs() < 0.01);
        assert!((normal_upper_quantile(0.05) - 1.6449).abs() < 1e-3);
    }

    #[test]
    fn order_fit_recovers_slopes() {
        let p: Vec<(u32, f64)> = [4u32, 8, 16, 32].iter().map(|&n| (n, 3.0 / (n as f64).powi(2))).collect();
        assert!((fitted_order(&p) - 2.0).abs() < 1e-12);
        let q: Vec<(u32, f64)> = [4u32, 8, 16].iter().map(|&n| (n, 0.5 / n as f64)).collect();
        assert!((fitted_order(&q) - 1.0).abs() < 1e-12);
        assert!(fitted_order(&q[..1]).is_nan(), "one point has no slope");
    }

    #[test]
    fn running_stats() {
        let mut s = RunningStats::default();
        for x in [1.0, 2.0, 3.0, 4.0] {
            s.push(x);
        }
        assert_eq!(s.mean(), 2.5);
        assert!((s.variance() - 5.0 / 3.0).abs() < 1e-12);
    }
}
