//! What the drives do to the commanded torque: a delay of whole control periods, a first-order
//! lag (the current loop's bandwidth), torque ripple, and the torque they report back.

use controllers::standard_normal;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::error::HarnessError;
use crate::realism::expand;
use crate::recipe::joint_values::JointValues;

/// A profile's `[actuators]`: how the torque the plant gets differs from the command, and what
/// the drive reports. Every value zero is an exact drive.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ActuatorSpec {
    /// Whole control periods between a command and its application: the command of step `k`
    /// acts over step `k + delay_steps`. Before the first command has come through, the drive
    /// holds the first command (the arm was held where the run starts).
    pub delay_steps: usize,
    /// Time constant of the drive's first-order torque lag (s), `1 / (2π · bandwidth)` of the
    /// current loop; 0 is none. Updated once a period, `τ ← τ + (1 − exp(−dt / T)) (u − τ)`
    /// (the lag's pole mapped by `z = exp(s dt)`), and held over the period.
    pub time_constant: f64,
    /// Standard deviation of the white torque ripple added to the applied torque (N·m or N),
    /// one value for every joint or one per joint.
    pub torque_noise: JointValues,
    /// Standard deviation of the white noise on the torque the drive reports (N·m or N), which
    /// is what an online learner trains on; the plant's applied torque otherwise.
    pub report_noise: JointValues,
}

impl Default for ActuatorSpec {
    fn default() -> ActuatorSpec {
        ActuatorSpec {
            delay_steps: 0,
            time_constant: 0.0,
            torque_noise: JointValues::All(0.0),
            report_noise: JointValues::All(0.0),
        }
    }
}

impl ActuatorSpec {
    /// Whether the plant gets the command and the drive reports the applied torque, bit for bit.
    pub fn is_exact(&self) -> bool {
        self.delay_steps == 0
            && self.time_constant == 0.0
            && !self.torque_noise.any_positive()
            && !self.report_noise.any_positive()
    }

    /// The torque and report noise of `robot`'s `nq` joints (`profile` names the profile).
    pub(crate) fn per_joint(
        &self,
        robot: &str,
        profile: &str,
        nq: usize,
    ) -> Result<(Vec<f64>, Vec<f64>), HarnessError> {
        Ok((
            expand(
                &self.torque_noise,
                nq,
                robot,
                profile,
                "actuators.torque_noise",
            )?,
            expand(
                &self.report_noise,
                nq,
                robot,
                profile,
                "actuators.report_noise",
            )?,
        ))
    }

    pub(super) fn check_values(
        &self,
        bad: &dyn Fn(&str, &str) -> HarnessError,
    ) -> Result<(), HarnessError> {
        if !(self.time_constant.is_finite() && self.time_constant >= 0.0) {
            return Err(bad(
                "actuators.time_constant",
                "must be a finite number >= 0",
            ));
        }
        for (field, values) in [
            ("actuators.torque_noise", &self.torque_noise),
            ("actuators.report_noise", &self.report_noise),
        ] {
            if values
                .as_slice()
                .iter()
                .any(|v| !(v.is_finite() && *v >= 0.0))
            {
                return Err(bad(field, "every value must be a finite number >= 0"));
            }
        }
        Ok(())
    }
}

/// The drives of one run.
#[derive(Debug, Clone)]
pub(crate) struct Actuators {
    delay_steps: usize,
    /// `1 − exp(−dt / T)`, or 1 without lag.
    lag_gain: f64,
    torque_noise: Vec<f64>,
    report_noise: Vec<f64>,
    rng: ChaCha8Rng,
    /// The last `delay_steps` commands, oldest at `head`.
    pending: Vec<f64>,
    head: usize,
    started: bool,
    /// The lag's output.
    lagged: Vec<f64>,
    /// The torque the plant gets this step.
    pub output: Vec<f64>,
    /// The torque the drive reported for the last step.
    pub reported: Vec<f64>,
}

impl Actuators {
    /// The drives of `spec` for `nq` joints (`torque_noise` and `report_noise` given per joint)
    /// at control period `dt`, drawing from `rng`.
    pub fn new(
        spec: &ActuatorSpec,
        torque_noise: Vec<f64>,
        report_noise: Vec<f64>,
        dt: f64,
        rng: ChaCha8Rng,
    ) -> Actuators {
        let nq = torque_noise.len();
        let lag_gain = if spec.time_constant > 0.0 {
            1.0 - (-dt / spec.time_constant).exp()
        } else {
            1.0
        };
        Actuators {
            delay_steps: spec.delay_steps,
            lag_gain,
            torque_noise,
            report_noise,
            rng,
            pending: vec![0.0; spec.delay_steps * nq],
            head: 0,
            started: false,
            lagged: vec![0.0; nq],
            output: vec![0.0; nq],
            reported: vec![0.0; nq],
        }
    }

    /// Takes this step's command and sets [`Actuators::output`], the torque the plant gets.
    pub fn drive(&mut self, command: &[f64]) {
        let nq = command.len();
        if !self.started {
            for slot in self.pending.chunks_exact_mut(nq) {
                slot.copy_from_slice(command);
            }
            self.lagged.copy_from_slice(command);
            self.started = true;
        }
        // the command that comes through now: the oldest pending one, replaced by this one
        if self.delay_steps > 0 {
            let slot = &mut self.pending[self.head * nq..(self.head + 1) * nq];
            self.output.copy_from_slice(slot);
            slot.copy_from_slice(command);
            self.head = (self.head + 1) % self.delay_steps;
        } else {
            self.output.copy_from_slice(command);
        }
        if self.lag_gain < 1.0 {
            for (lagged, u) in self.lagged.iter_mut().zip(self.output.iter_mut()) {
                *lagged += self.lag_gain * (*u - *lagged);
                *u = *lagged;
            }
        }
        for (u, &sigma) in self.output.iter_mut().zip(&self.torque_noise) {
            if sigma > 0.0 {
                *u += sigma * standard_normal(&mut self.rng);
            }
        }
    }

    /// Sets [`Actuators::reported`] from the torque the plant applied over the step.
    pub fn report(&mut self, applied: &[f64]) {
        self.reported.copy_from_slice(applied);
        for (r, &sigma) in self.reported.iter_mut().zip(&self.report_noise) {
            if sigma > 0.0 {
                *r += sigma * standard_normal(&mut self.rng);
            }
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    fn drives(spec: &ActuatorSpec, nq: usize) -> Actuators {
        let noise = |v: &JointValues| v.expand(nq, "noise").unwrap();
        Actuators::new(
            spec,
            noise(&spec.torque_noise),
            noise(&spec.report_noise),
            0.01,
            ChaCha8Rng::seed_from_u64(3),
        )
    }

    /// The first joint's output for a command of `before` for 5 steps, then `after`.
    fn step_response(spec: &ActuatorSpec, before: f64, after: f64, steps: usize) -> Vec<f64> {
        let mut d = drives(spec, 2);
        (0..steps)
            .map(|k| {
                let u = if k < 5 { before } else { after };
                d.drive(&[u, -u]);
                assert_eq!(d.output[1], -d.output[0]);
                d.output[0]
            })
            .collect()
    }

    #[test]
    fn a_delay_of_k_periods_shifts_a_torque_step_by_exactly_k_steps() {
        let exact = step_response(&ActuatorSpec::default(), 1.0, 7.0, 12);
        assert_eq!(exact[..5], [1.0; 5]);
        assert_eq!(exact[5..], [7.0; 7]);
        for k in 1..4 {
            let spec = ActuatorSpec {
                delay_steps: k,
                ..ActuatorSpec::default()
            };
            let delayed = step_response(&spec, 1.0, 7.0, 12);
            // held at the first command until it comes through, then the command k steps late
            assert_eq!(delayed[..k], vec![1.0; k][..]);
            assert_eq!(delayed[k..], exact[..12 - k]);
        }
    }

    #[test]
    fn the_lag_starts_at_the_first_command_and_follows_a_first_order_step_response() {
        let spec = ActuatorSpec {
            time_constant: 0.02,
            ..ActuatorSpec::default()
        };
        let out = step_response(&spec, 3.0, 1.0, 40);
        // the lag starts at the first command: no rise from zero
        assert_eq!(out[..5], [3.0; 5]);
        for (k, &y) in out.iter().enumerate().skip(5) {
            // after n updates from 3 toward 1: 1 + 2 exp(−n dt / T)
            let n = (k - 4) as f64;
            let expected = 1.0 + 2.0 * (-n * 0.01 / 0.02).exp();
            assert!((y - expected).abs() < 1e-12, "step {k}: {y} vs {expected}");
        }
    }

    /// The sample variance and lag-1 autocorrelation of `x`.
    fn variance_and_lag_one_correlation(x: &[f64]) -> (f64, f64) {
        let n = x.len() as f64;
        let mean = x.iter().sum::<f64>() / n;
        let var = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
        let cov = x
            .windows(2)
            .map(|w| (w[0] - mean) * (w[1] - mean))
            .sum::<f64>()
            / (n - 1.0);
        (var, cov / var)
    }

    #[test]
    fn the_ripple_is_white_and_added_after_the_lag() {
        let (sigma, n) = (0.5, 20_000);
        let lagged = ActuatorSpec {
            delay_steps: 1,
            time_constant: 0.02,
            ..ActuatorSpec::default()
        };
        let rippled = ActuatorSpec {
            torque_noise: JointValues::All(sigma),
            ..lagged.clone()
        };
        let (mut quiet, mut noisy) = (drives(&lagged, 2), drives(&rippled, 2));
        let ripple: Vec<f64> = (0..n)
            .map(|k| {
                let u = 4.0 * (k as f64 * 0.05).sin();
                quiet.drive(&[u, u]);
                noisy.drive(&[u, u]);
                noisy.output[0] - quiet.output[0]
            })
            .collect();
        let (var, rho) = variance_and_lag_one_correlation(&ripple);
        // fed through the lag the ripple would have the variance σ² α / (2 − α) and the
        // correlation 1 − α (α = 1 − exp(−dt / T) ≈ 0.39); after it, σ² and none
        let var_se = sigma * sigma * (2.0 / (n - 1) as f64).sqrt();
        assert!((var - sigma * sigma).abs() < 4.5 * var_se, "variance {var}");
        assert!(
            rho.abs() < 4.5 / (n as f64).sqrt(),
            "lag-1 correlation {rho}"
        );
    }

    #[test]
    fn torque_and_report_noise_have_their_standard_deviations() {
        let spec = ActuatorSpec {
            torque_noise: JointValues::PerJoint(vec![0.5, 0.0]),
            report_noise: JointValues::PerJoint(vec![0.0, 2.0]),
            ..ActuatorSpec::default()
        };
        let mut d = drives(&spec, 2);
        let n = 20_000;
        let (mut torque, mut report) = (Vec::new(), Vec::new());
        for _ in 0..n {
            d.drive(&[3.0, 3.0]);
            assert_eq!(d.output[1], 3.0);
            torque.push(d.output[0] - 3.0);
            d.report(&[1.0, 1.0]);
            assert_eq!(d.reported[0], 1.0);
            report.push(d.reported[1] - 1.0);
        }
        for (samples, sigma) in [(torque, 0.5), (report, 2.0)] {
            let mean = samples.iter().sum::<f64>() / n as f64;
            let var = samples.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
            // 4.5 standard errors: the mean's σ/√n, the variance's σ²·√(2/(n−1))
            assert!(mean.abs() < 4.5 * sigma / (n as f64).sqrt(), "mean {mean}");
            let var_se = sigma * sigma * (2.0 / (n - 1) as f64).sqrt();
            assert!((var - sigma * sigma).abs() < 4.5 * var_se, "variance {var}");
        }
    }

    #[test]
    fn an_exact_drive_is_only_the_default() {
        assert!(ActuatorSpec::default().is_exact());
        let lag = ActuatorSpec {
            time_constant: 1e-3,
            ..ActuatorSpec::default()
        };
        assert!(!lag.is_exact());
        let noise = ActuatorSpec {
            report_noise: JointValues::PerJoint(vec![0.0, 0.1]),
            ..ActuatorSpec::default()
        };
        assert!(!noise.is_exact());
        let bad = ActuatorSpec {
            time_constant: -1.0,
            ..ActuatorSpec::default()
        };
        let err = bad
            .check_values(&|f, r| HarnessError::RealismFile {
                origin: f.to_owned(),
                message: r.to_owned(),
            })
            .unwrap_err();
        assert!(err.to_string().contains("actuators.time_constant"), "{err}");
        for noise in [-0.1, f64::NAN] {
            let bad = ActuatorSpec {
                report_noise: JointValues::PerJoint(vec![0.1, noise]),
                ..ActuatorSpec::default()
            };
            let err = bad
                .check_values(&|f, r| HarnessError::RealismFile {
                    origin: f.to_owned(),
                    message: r.to_owned(),
                })
                .unwrap_err();
            assert!(err.to_string().contains("actuators.report_noise"), "{err}");
        }
    }

    #[test]
    fn a_joint_without_noise_draws_nothing_from_the_drives_stream() {
        let spec = ActuatorSpec {
            torque_noise: JointValues::PerJoint(vec![0.5, 0.0]),
            report_noise: JointValues::PerJoint(vec![0.0, 2.0]),
            ..ActuatorSpec::default()
        };
        let mut d = drives(&spec, 2);
        // the stream `drives` gives, read in order: the ripple of joint 0, then its report
        let mut stream = ChaCha8Rng::seed_from_u64(3);
        for _ in 0..50 {
            d.drive(&[1.0, 1.0]);
            assert_eq!(d.output, [1.0 + 0.5 * standard_normal(&mut stream), 1.0]);
            d.report(&[-1.0, -1.0]);
            assert_eq!(
                d.reported,
                [-1.0, -1.0 + 2.0 * standard_normal(&mut stream)]
            );
        }
    }
}
