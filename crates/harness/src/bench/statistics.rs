//! The statistics a reviewer asks of Table III: the Student-t confidence interval of a mean and
//! the Wilcoxon signed-rank test of paired samples, with the distributions they need.
//!
//! - Student's t quantile, from its CDF `1 − I_x(ν/2, 1/2)/2` with `x = ν/(ν + t²)`, the
//!   regularized incomplete beta function evaluated by its continued fraction (modified Lentz;
//!   Press et al., *Numerical Recipes*, 3rd ed., §6.4), inverted by bisection;
//! - the Wilcoxon signed-rank test (Wilcoxon 1945) two-sided, zero differences dropped
//!   ("wilcox" convention), as `scipy.stats.wilcoxon` computes it: the exact null
//!   distribution of the rank sum (counted by dynamic programming over subsets of ranks) for
//!   at most 50 pairs without ties, otherwise the normal approximation with the tie-corrected
//!   variance and no continuity correction.

use serde::{Deserialize, Serialize};

/// The result of a two-sided Wilcoxon signed-rank test.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Wilcoxon {
    /// Pairs with a non-zero difference (the others are dropped).
    pub n: usize,
    /// The smaller of the positive and negative rank sums.
    pub statistic: f64,
    /// Two-sided p-value.
    pub p_value: f64,
    /// Whether `p_value` is from the exact null distribution (else the normal approximation).
    pub exact: bool,
}

/// The largest sample for the exact null distribution (`scipy.stats.wilcoxon`'s rule).
const EXACT_MAX: usize = 50;

/// The Wilcoxon signed-rank test of `x` against `y`, pair by pair; `None` when the lengths
/// differ or every difference is zero.
pub fn wilcoxon(x: &[f64], y: &[f64]) -> Option<Wilcoxon> {
    if x.len() != y.len() {
        return None;
    }
    let mut d: Vec<f64> = x
        .iter()
        .zip(y)
        .map(|(a, b)| a - b)
        .filter(|v| *v != 0.0)
        .collect();
    let n = d.len();
    if n == 0 {
        return None;
    }
    d.sort_by(|a, b| a.abs().total_cmp(&b.abs()));
    // average ranks of tied |d|, and the tie term Σ(t³ − t) of the variance
    let mut ranks = vec![0.0; n];
    let mut tie_term = 0.0;
    let mut i = 0;
    while i < n {
        let mut j = i + 1;
        while j < n && d[j].abs() == d[i].abs() {
            j += 1;
        }
        let rank = (i + j + 1) as f64 / 2.0;
        ranks[i..j].fill(rank);
        let t = (j - i) as f64;
        tie_term += t * t * t - t;
        i = j;
    }
    let r_plus: f64 = d
        .iter()
        .zip(&ranks)
        .filter(|(v, _)| **v > 0.0)
        .map(|(_, r)| r)
        .sum();
    let total = (n * (n + 1)) as f64 / 2.0;
    let statistic = r_plus.min(total - r_plus);
    let exact = n <= EXACT_MAX && tie_term == 0.0;
    let p_value = if exact {
        // P(W <= statistic) under H0, W the sum of a uniformly random subset of 1..=n
        let max = n * (n + 1) / 2;
        let mut counts = vec![0.0f64; max + 1];
        counts[0] = 1.0;
        for k in 1..=n {
            for s in (k..=max).rev() {
                counts[s] += counts[s - k];
            }
        }
        let below: f64 = counts[..=statistic as usize].iter().sum();
        (2.0 * below / 2f64.powi(n as i32)).min(1.0)
    } else {
        let nf = n as f64;
        let mean = nf * (nf + 1.0) / 4.0;
        let variance = nf * (nf + 1.0) * (2.0 * nf + 1.0) / 24.0 - tie_term / 48.0;
        let z = (statistic - mean) / variance.sqrt();
        (2.0 * normal_sf(z.abs())).min(1.0)
    };
    Some(Wilcoxon {
        n,
        statistic,
        p_value,
        exact,
    })
}

/// The 95 % confidence interval of the mean of `values` by Student's t, `mean ± t·s/√n`
/// (`t` the 0.975 quantile with `n − 1` degrees of freedom); `None` for fewer than two values.
pub fn mean_ci95(values: &[f64]) -> Option<[f64; 2]> {
    let n = values.len();
    if n < 2 {
        return None;
    }
    let mean = values.iter().sum::<f64>() / n as f64;
    let variance = values.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / (n - 1) as f64;
    let half = student_t_quantile(0.975, (n - 1) as f64) * (variance / n as f64).sqrt();
    Some([mean - half, mean + half])
}

/// The `p` quantile of Student's t with `df` degrees of freedom (`0 < p < 1`, `df > 0`).
pub fn student_t_quantile(p: f64, df: f64) -> f64 {
    if p == 0.5 {
        return 0.0;
    }
    if p < 0.5 {
        return -student_t_quantile(1.0 - p, df);
    }
    // the CDF rises through p between 0 and a bound that doubles until it is passed
    let mut hi = 1.0;
    while student_t_cdf(hi, df) < p {
        hi *= 2.0;
    }
    let mut lo = 0.0;
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if student_t_cdf(mid, df) < p {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo <= 1e-15 * hi {
            break;
        }
    }
    0.5 * (lo + hi)
}

/// Student's t CDF: `1 − I_x(df/2, 1/2) / 2` for `t >= 0`, `x = df / (df + t²)`.
pub fn student_t_cdf(t: f64, df: f64) -> f64 {
    let tail = 0.5 * regularized_incomplete_beta(df / (df + t * t), df / 2.0, 0.5);
    if t >= 0.0 { 1.0 - tail } else { tail }
}

/// The standard normal survival function `P(Z > z) = erfc(z/√2) / 2`.
pub fn normal_sf(z: f64) -> f64 {
    0.5 * erfc(z / std::f64::consts::SQRT_2)
}

/// `erfc(x)` through the regularized upper incomplete gamma function,
/// `erfc(x) = Q(1/2, x²)` for `x >= 0` (Numerical Recipes §6.2).
fn erfc(x: f64) -> f64 {
    if x < 0.0 {
        return 2.0 - erfc(-x);
    }
    upper_incomplete_gamma_q(0.5, x * x)
}

/// `Q(a, x)`: the series of `P = 1 − Q` below `x < a + 1`, the continued fraction above
/// (Numerical Recipes §6.2).
fn upper_incomplete_gamma_q(a: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 1.0;
    }
    let log_prefactor = a * x.ln() - x - ln_gamma(a);
    if x < a + 1.0 {
        let (mut term, mut sum, mut ap) = (1.0 / a, 1.0 / a, a);
        for _ in 0..1000 {
            ap += 1.0;
            term *= x / ap;
            sum += term;
            if term.abs() < sum.abs() * 1e-16 {
                break;
            }
        }
        1.0 - sum * log_prefactor.exp()
    } else {
        let tiny = 1e-300;
        let mut b = x + 1.0 - a;
        let mut c = 1.0 / tiny;
        let mut d = 1.0 / b;
        let mut h = d;
        for i in 1..1000 {
            let an = -(i as f64) * (i as f64 - a);
            b += 2.0;
            d = an * d + b;
            if d.abs() < tiny {
                d = tiny;
            }
            c = b + an / c;
            if c.abs() < tiny {
                c = tiny;
            }
            d = 1.0 / d;
            let delta = d * c;
            h *= delta;
            if (delta - 1.0).abs() < 1e-16 {
                break;
            }
        }
        log_prefactor.exp() * h
    }
}

/// `I_x(a, b)`, by the continued fraction on the side where it converges fast.
fn regularized_incomplete_beta(x: f64, a: f64, b: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x >= 1.0 {
        return 1.0;
    }
    let log_front = ln_gamma(a + b) - ln_gamma(a) - ln_gamma(b) + a * x.ln() + b * (1.0 - x).ln();
    if x < (a + 1.0) / (a + b + 2.0) {
        log_front.exp() * beta_continued_fraction(x, a, b) / a
    } else {
        1.0 - log_front.exp() * beta_continued_fraction(1.0 - x, b, a) / b
    }
}

/// The continued fraction of the incomplete beta function (modified Lentz).
fn beta_continued_fraction(x: f64, a: f64, b: f64) -> f64 {
    let tiny = 1e-300;
    let (qab, qap, qam) = (a + b, a + 1.0, a - 1.0);
    let mut c = 1.0;
    let mut d = 1.0 - qab * x / qap;
    if d.abs() < tiny {
        d = tiny;
    }
    d = 1.0 / d;
    let mut h = d;
    for m in 1..1000 {
        let m = m as f64;
        let m2 = 2.0 * m;
        for aa in [
            m * (b - m) * x / ((qam + m2) * (a + m2)),
            -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2)),
        ] {
            d = 1.0 + aa * d;
            if d.abs() < tiny {
                d = tiny;
            }
            c = 1.0 + aa / c;
            if c.abs() < tiny {
                c = tiny;
            }
            d = 1.0 / d;
            h *= d * c;
        }
        if (d * c - 1.0).abs() < 1e-16 {
            break;
        }
    }
    h
}

/// `ln Γ(x)` for `x > 0`, by the Lanczos approximation (g = 7, nine coefficients; relative
/// error below 1e-15 for the half-integers and integers used here).
fn ln_gamma(x: f64) -> f64 {
    const G: f64 = 7.0;
    const C: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        // reflection: Γ(x) Γ(1 − x) = π / sin(πx)
        let pi = std::f64::consts::PI;
        return (pi / (pi * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut a = C[0];
    let t = x + G + 0.5;
    for (i, c) in C.iter().enumerate().skip(1) {
        a += c / (x + i as f64);
    }
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + a.ln()
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;

    /// `∫_0^t` of Student's t density by Simpson's rule, plus 1/2: the CDF by quadrature,
    /// independent of the incomplete beta function.
    fn t_cdf_by_quadrature(t: f64, df: f64) -> f64 {
        let norm = (ln_gamma((df + 1.0) / 2.0) - ln_gamma(df / 2.0)).exp()
            / (df * std::f64::consts::PI).sqrt();
        let pdf = |x: f64| norm * (1.0 + x * x / df).powf(-(df + 1.0) / 2.0);
        let n = 20_000;
        let h = t / n as f64;
        let mut sum = pdf(0.0) + pdf(t);
        for i in 1..n {
            sum += if i % 2 == 1 { 4.0 } else { 2.0 } * pdf(i as f64 * h);
        }
        0.5 + sum * h / 3.0
    }

    #[test]
    fn t_quantiles_invert_the_distribution() {
        // df = 1 is the Cauchy distribution: t = tan(π(p − 1/2)) in closed form
        let cauchy = (std::f64::consts::PI * 0.475).tan();
        assert!((student_t_quantile(0.975, 1.0) - cauchy).abs() < 1e-9 * cauchy);
        // the familiar table values, to their printed digits
        for (p, df, t) in [
            (0.975, 9.0, 2.262),
            (0.975, 49.0, 2.010),
            (0.95, 4.0, 2.132),
        ] {
            assert!((student_t_quantile(p, df) - t).abs() < 5e-4, "t({p}, {df})");
        }
        // and to 1e-9 against the density integrated by quadrature
        for (p, df) in [
            (0.975, 9.0),
            (0.975, 49.0),
            (0.95, 4.0),
            (0.995, 30.0),
            (0.6, 2.0),
        ] {
            let t = student_t_quantile(p, df);
            assert!(
                (t_cdf_by_quadrature(t, df) - p).abs() < 1e-9,
                "t({p}, {df}) = {t}"
            );
            assert!((student_t_quantile(1.0 - p, df) + t).abs() < 1e-12 * t);
        }
        assert_eq!(student_t_quantile(0.5, 3.0), 0.0);
    }

    #[test]
    fn the_normal_tail_is_the_tabulated_one() {
        for (z, q) in [
            (0.0, 0.5),
            (1.959_963_984_540_054, 0.025),
            (3.0, 1.349_898_031_630_094_5e-3),
            (-1.0, 0.841_344_746_068_542_9),
        ] {
            assert!((normal_sf(z) - q).abs() < 1e-12 * q.max(1e-3), "{z}");
        }
    }

    #[test]
    fn wilcoxon_counts_the_exact_distribution() {
        // n = 5, all positive: W = 0, P(W <= 0) = 1/32, two-sided 1/16
        let w = wilcoxon(&[1.0, 2.0, 3.0, 4.0, 5.0], &[0.0; 5]).unwrap();
        assert_eq!((w.n, w.statistic, w.exact), (5, 0.0, true));
        assert!((w.p_value - 1.0 / 16.0).abs() < 1e-15);
        // differences 1, −2, 3, −4, 5 (zero pairs dropped): r+ = 9, r− = 6, W = 6;
        // 13 of the 32 subsets of 1..5 sum to at most 6, so p = 2·13/32 = 0.8125
        let w = wilcoxon(
            &[1.0, -2.0, 3.0, -4.0, 5.0, 7.0],
            &[0.0, 0.0, 0.0, 0.0, 0.0, 7.0],
        )
        .unwrap();
        assert_eq!((w.n, w.statistic), (5, 6.0));
        assert!((w.p_value - 0.8125).abs() < 1e-15);
        assert!(wilcoxon(&[1.0], &[1.0]).is_none() && wilcoxon(&[1.0], &[]).is_none());
    }

    #[test]
    fn wilcoxon_approximates_large_or_tied_samples_as_scipy_does() {
        // 57 pairs with a three-way tie at |d| = 3. Fixture from scipy 1.17.1:
        //   d = [(-1)**(i*i//3) * (i + 0.5*(i % 4 == 0)) for i in range(1, 56)] + [3.0, -3.0]
        //   scipy.stats.wilcoxon(d)  ->  statistic 784.0, pvalue 0.7356068555815836
        let mut d: Vec<f64> = (1..=55u32)
            .map(|i| {
                let sign = if (i * i / 3) % 2 == 0 { 1.0 } else { -1.0 };
                sign * (f64::from(i) + if i % 4 == 0 { 0.5 } else { 0.0 })
            })
            .collect();
        d.extend([3.0, -3.0]);
        let w = wilcoxon(&d, &vec![0.0; d.len()]).unwrap();
        assert_eq!((w.n, w.statistic, w.exact), (57, 784.0, false));
        assert!(
            (w.p_value - 0.735_606_855_581_583_6).abs() < 1e-12,
            "{}",
            w.p_value
        );
    }

    #[test]
    fn the_confidence_interval_is_mean_plus_minus_t_s_over_root_n() {
        // 2, 4, 4, 4, 5, 5, 7, 9: mean 5, s² = 32/7, n = 8
        let [lo, hi] = mean_ci95(&[2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0]).unwrap();
        let half = student_t_quantile(0.975, 7.0) * (32.0f64 / 7.0 / 8.0).sqrt();
        assert!((student_t_quantile(0.975, 7.0) - 2.365).abs() < 5e-4);
        assert!((lo - (5.0 - half)).abs() < 1e-12 && (hi - (5.0 + half)).abs() < 1e-12);
        assert!(mean_ci95(&[1.0]).is_none());
    }
}
