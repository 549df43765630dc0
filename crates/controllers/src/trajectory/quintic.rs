//! The joint-space quintic (paper §IV-B: "polynomial functions ... of 5th degree").

use dynamics::{check_finite, check_len};

use crate::error::ControllerError;

/// A joint-space quintic from `start` to `target` in `duration` seconds with zero velocity and
/// acceleration at both ends, sampled at `steps` control steps of `dt = duration / steps`.
///
/// With `s = t / T` and `Δ = target − start`, each joint follows the unique quintic meeting those
/// six boundary conditions: `q(t) = start + Δ·(10 s³ − 15 s⁴ + 6 s⁵)` (the minimum-jerk profile,
/// e.g. Siciliano et al., *Robotics: Modelling, Planning and Control*, eq. 4.4 with zero boundary
/// rates). Before `t = 0` it holds `start`, after `t = T` it holds `target`.
#[derive(Debug, Clone, PartialEq)]
pub struct Quintic {
    start: Vec<f64>,
    target: Vec<f64>,
    duration: f64,
    steps: usize,
}

/// Peak of `ds/dt · T` for the normalised quintic, reached at `s = 1/2`: `30/16`.
const PEAK_SPEED_FACTOR: f64 = 1.875;
/// Peak of `|d²s/dt²| · T²`, reached at `s = 1/2 ∓ √3/6`: `10/√3`.
const PEAK_ACCELERATION_FACTOR: f64 = 5.773_502_691_896_258;

impl Quintic {
    /// A quintic from `start` to `target`. `duration` must be positive and `steps` at least 1.
    pub fn new(
        start: &[f64],
        target: &[f64],
        duration: f64,
        steps: usize,
    ) -> Result<Quintic, ControllerError> {
        check_len("target", target.len(), start.len())?;
        check_finite("start", start)?;
        check_finite("target", target)?;
        if !(duration.is_finite() && duration > 0.0) {
            return Err(ControllerError::InvalidParameter {
                what: "duration",
                value: duration,
                reason: "must be positive and finite",
            });
        }
        if steps == 0 {
            return Err(ControllerError::InvalidParameter {
                what: "steps",
                value: 0.0,
                reason: "must be at least 1",
            });
        }
        Ok(Quintic {
            start: start.to_vec(),
            target: target.to_vec(),
            duration,
            steps,
        })
    }

    /// The joint configuration at `t = 0`.
    pub fn start(&self) -> &[f64] {
        &self.start
    }

    /// The joint configuration at `t = T`.
    pub fn target(&self) -> &[f64] {
        &self.target
    }

    /// `T` (s).
    pub fn duration(&self) -> f64 {
        self.duration
    }

    /// Number of control steps.
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// Control period `T / steps` (s).
    pub fn dt(&self) -> f64 {
        self.duration / self.steps as f64
    }

    /// Number of joints.
    pub fn nq(&self) -> usize {
        self.start.len()
    }

    /// Time of control step `k` (s): `k · dt`.
    pub fn time_of_step(&self, k: usize) -> f64 {
        k as f64 * self.dt()
    }

    /// Writes the desired position, velocity and acceleration at time `t` (s) into the three
    /// slices, each of length [`Quintic::nq`].
    pub fn sample(
        &self,
        t: f64,
        q: &mut [f64],
        qd: &mut [f64],
        qdd: &mut [f64],
    ) -> Result<(), ControllerError> {
        let n = self.nq();
        check_len("q", q.len(), n)?;
        check_len("qd", qd.len(), n)?;
        check_len("qdd", qdd.len(), n)?;
        let (p, dp, ddp) = self.profile(t);
        for j in 0..n {
            let delta = self.target[j] - self.start[j];
            q[j] = lerp(self.start[j], self.target[j], p);
            qd[j] = delta * dp;
            qdd[j] = delta * ddp;
        }
        Ok(())
    }

    /// Writes the desired position at `t` only (a cheaper [`Quintic::sample`]).
    pub fn position(&self, t: f64, q: &mut [f64]) -> Result<(), ControllerError> {
        check_len("q", q.len(), self.nq())?;
        let (p, _, _) = self.profile(t);
        for (j, qj) in q.iter_mut().enumerate() {
            *qj = lerp(self.start[j], self.target[j], p);
        }
        Ok(())
    }

    /// Largest |qd| of joint `j` over the path (rad/s), at `t = T/2`.
    pub fn peak_speed(&self, j: usize) -> f64 {
        (self.target[j] - self.start[j]).abs() * PEAK_SPEED_FACTOR / self.duration
    }

    /// Largest |qdd| of joint `j` over the path (rad/s²), at `s = 1/2 ∓ √3/6`.
    pub fn peak_acceleration(&self, j: usize) -> f64 {
        (self.target[j] - self.start[j]).abs() * PEAK_ACCELERATION_FACTOR
            / (self.duration * self.duration)
    }

    /// The normalised profile `p(s)` and its time derivatives `dp/dt`, `d²p/dt²` at `t`.
    fn profile(&self, t: f64) -> (f64, f64, f64) {
        let big_t = self.duration;
        if t <= 0.0 {
            return (0.0, 0.0, 0.0);
        }
        if t >= big_t {
            return (1.0, 0.0, 0.0);
        }
        let s = t / big_t;
        let s2 = s * s;
        let s3 = s2 * s;
        let p = s3 * (10.0 - 15.0 * s + 6.0 * s2);
        let dp = 30.0 * s2 * (1.0 - 2.0 * s + s2) / big_t;
        let ddp = 60.0 * s * (1.0 - 3.0 * s + 2.0 * s2) / (big_t * big_t);
        (p, dp, ddp)
    }
}

/// `a·(1 − p) + b·p`, exact at both ends (`p = 0` gives `a`, `p = 1` gives `b`).
fn lerp(a: f64, b: f64, p: f64) -> f64 {
    a * (1.0 - p) + b * p
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;

    fn example() -> Quintic {
        Quintic::new(&[0.1, -1.0, 2.0], &[1.3, 0.5, -0.7], 5.0, 1540).unwrap()
    }

    #[test]
    fn boundary_conditions_hold() {
        let path = example();
        let (mut q, mut qd, mut qdd) = ([0.0; 3], [0.0; 3], [0.0; 3]);
        path.sample(0.0, &mut q, &mut qd, &mut qdd).unwrap();
        for j in 0..3 {
            assert!((q[j] - path.start()[j]).abs() < 1e-15);
            assert!(qd[j].abs() < 1e-15 && qdd[j].abs() < 1e-15);
        }
        // evaluate the polynomial branch just inside both ends: velocity and acceleration
        // vanish like t² and t respectively
        let eps = 1e-7;
        path.sample(eps, &mut q, &mut qd, &mut qdd).unwrap();
        for j in 0..3 {
            assert!(qd[j].abs() < 1e-12 && qdd[j].abs() < 1e-6);
        }
        path.sample(path.duration() - eps, &mut q, &mut qd, &mut qdd)
            .unwrap();
        for j in 0..3 {
            assert!((q[j] - path.target()[j]).abs() < 1e-12);
            assert!(qd[j].abs() < 1e-12 && qdd[j].abs() < 1e-6);
        }
        path.sample(path.duration(), &mut q, &mut qd, &mut qdd)
            .unwrap();
        assert_eq!(q.as_slice(), path.target());
    }

    #[test]
    fn derivatives_match_central_differences() {
        let path = example();
        let h = 1e-5;
        let (mut q, mut qd, mut qdd) = ([0.0; 3], [0.0; 3], [0.0; 3]);
        let (mut qm, mut qdm, mut qddm) = ([0.0; 3], [0.0; 3], [0.0; 3]);
        let (mut qp, mut qdp, mut qddp) = ([0.0; 3], [0.0; 3], [0.0; 3]);
        for i in 1..50 {
            let t = path.duration() * i as f64 / 50.0;
            path.sample(t, &mut q, &mut qd, &mut qdd).unwrap();
            path.sample(t - h, &mut qm, &mut qdm, &mut qddm).unwrap();
            path.sample(t + h, &mut qp, &mut qdp, &mut qddp).unwrap();
            for j in 0..3 {
                let fd_qd = (qp[j] - qm[j]) / (2.0 * h);
                let fd_qdd = (qdp[j] - qdm[j]) / (2.0 * h);
                assert!((fd_qd - qd[j]).abs() < 1e-8, "qd at t = {t}");
                assert!((fd_qdd - qdd[j]).abs() < 1e-8, "qdd at t = {t}");
            }
        }
    }

    #[test]
    fn closed_form_peaks_match_dense_sampling() {
        let path = example();
        let (mut q, mut qd, mut qdd) = ([0.0; 3], [0.0; 3], [0.0; 3]);
        let (mut vmax, mut amax) = ([0.0f64; 3], [0.0f64; 3]);
        for i in 0..=100_000 {
            path.sample(
                path.duration() * i as f64 / 100_000.0,
                &mut q,
                &mut qd,
                &mut qdd,
            )
            .unwrap();
            for j in 0..3 {
                vmax[j] = vmax[j].max(qd[j].abs());
                amax[j] = amax[j].max(qdd[j].abs());
            }
        }
        for j in 0..3 {
            assert!((vmax[j] - path.peak_speed(j)).abs() < 1e-9 * path.peak_speed(j).max(1.0));
            assert!((amax[j] - path.peak_acceleration(j)).abs() < 1e-6);
            assert!(amax[j] <= path.peak_acceleration(j) + 1e-12);
        }
    }

    #[test]
    fn rejects_bad_arguments() {
        assert!(Quintic::new(&[0.0], &[0.0, 1.0], 5.0, 10).is_err());
        assert!(Quintic::new(&[0.0], &[1.0], 0.0, 10).is_err());
        assert!(Quintic::new(&[0.0], &[1.0], 5.0, 0).is_err());
        assert!(Quintic::new(&[f64::NAN], &[1.0], 5.0, 10).is_err());
        let path = example();
        let mut short = [0.0; 2];
        let mut ok = [0.0; 3];
        assert!(
            path.sample(1.0, &mut short, &mut ok.clone(), &mut ok)
                .is_err()
        );
    }
}
