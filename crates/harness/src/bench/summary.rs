//! The statistics of one metric over the trajectories of a case ([`Summary`]): mean, sample
//! standard deviation and variance (divisor `n − 1`), range, median and the 95 % confidence
//! interval of the mean; and the paper's percentage improvement `(1 − learned/backstepping)·100`
//! ([`improvement_percent`]).

use serde::{Deserialize, Serialize};

/// Mean, spread, range, median and 95 % confidence interval of the mean of one metric over the
/// trajectories of a case.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Number of values.
    pub n: usize,
    /// Arithmetic mean.
    pub mean: f64,
    /// Sample standard deviation (divisor `n − 1`; 0 for a single value).
    pub std: f64,
    /// Sample variance, `std²`.
    pub variance: f64,
    /// Smallest value.
    pub min: f64,
    /// Largest value.
    pub max: f64,
    /// Median (the mean of the two middle values for an even count).
    pub median: f64,
    /// Lower end of the 95 % confidence interval of the mean, Student's t with `n − 1`
    /// degrees of freedom ([`crate::bench::statistics::mean_ci95`]); NaN for a single value.
    pub ci95_low: f64,
    /// Upper end of that interval.
    pub ci95_high: f64,
}

impl Summary {
    /// Statistics of `values`; `None` when empty.
    pub fn of(values: &[f64]) -> Option<Summary> {
        if values.is_empty() {
            return None;
        }
        let n = values.len();
        let mean = values.iter().sum::<f64>() / n as f64;
        let variance = if n > 1 {
            values.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / (n - 1) as f64
        } else {
            0.0
        };
        let mut sorted = values.to_vec();
        sorted.sort_by(f64::total_cmp);
        let median = if n % 2 == 1 {
            sorted[n / 2]
        } else {
            0.5 * (sorted[n / 2 - 1] + sorted[n / 2])
        };
        let [ci95_low, ci95_high] =
            crate::bench::statistics::mean_ci95(values).unwrap_or([f64::NAN, f64::NAN]);
        Some(Summary {
            n,
            mean,
            std: variance.sqrt(),
            variance,
            min: sorted[0],
            max: sorted[n - 1],
            median,
            ci95_low,
            ci95_high,
        })
    }
}

/// The paper's percentage improvement of `learned` over `backstepping` (§IV-E):
/// `(1 − learned / backstepping)·100`.
pub fn improvement_percent(backstepping: f64, learned: f64) -> f64 {
    (1.0 - learned / backstepping) * 100.0
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;

    #[test]
    fn summary_matches_textbook_values() {
        // 2, 4, 4, 4, 5, 5, 7, 9: mean 5, sample variance 32/7
        let s = Summary::of(&[2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0]).unwrap();
        assert_eq!(s.mean, 5.0);
        assert!((s.variance - 32.0 / 7.0).abs() < 1e-14);
        assert!((s.std * s.std - s.variance).abs() < 1e-14);
        assert_eq!((s.min, s.max, s.n), (2.0, 9.0, 8));
        assert_eq!(s.median, 4.5);
        // the 95 % interval of the mean, as SciPy gives it:
        //   x = np.array([2, 4, 4, 4, 5, 5, 7, 9.])
        //   scipy.stats.t.interval(0.95, 7, loc=x.mean(), scale=x.std(ddof=1) / np.sqrt(8))
        //   → (3.21251208176379, 6.787487918236209); scipy.stats.t.ppf(0.975, 7) = 2.364624251592784
        let half = 2.364624251592784 * (32.0 / 7.0 / 8.0f64).sqrt();
        for (got, scipy, formula) in [
            (s.ci95_low, 3.21251208176379, 5.0 - half),
            (s.ci95_high, 6.787487918236209, 5.0 + half),
        ] {
            assert!((got - scipy).abs() < 1e-12, "{got} vs SciPy's {scipy}");
            assert!(
                (got - formula).abs() < 1e-12,
                "{got} vs 5 ± t·s/√n = {formula}"
            );
        }
        assert_eq!(Summary::of(&[3.0, 1.0, 2.0]).unwrap().median, 2.0);
        assert!(Summary::of(&[]).is_none());
        let one = Summary::of(&[3.0]).unwrap();
        assert_eq!((one.std, one.median), (0.0, 3.0));
        assert!(one.ci95_low.is_nan());
    }

    #[test]
    fn improvement_reproduces_the_papers_case_2() {
        // Table III case 2: 0.03 vs 0.0005 is reported as 98 %
        assert!((improvement_percent(0.03, 0.0005) - 98.33).abs() < 0.01);
    }
}
