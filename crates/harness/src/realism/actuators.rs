//! What the drives do to the commanded torque: a delay of whole control periods, a first-order
//! lag (the current loop's bandwidth) averaged exactly over the period, torque ripple on the
//! transmission side, and the torque they report back (the motor current, with its
//! torque-constant error and noise).

use controllers::standard_normal;
use dynamics::Model;
use rand::Rng;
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
    /// Time constant `T` of the drive's first-order torque lag (s), `1 / (2π · bandwidth)` of
    /// the current loop; 0 is none. The plant holds one torque over a period, so the drive
    /// gives it the lag's exact mean over the period, `u + (τ₀ − u) · (T/dt)(1 − exp(−dt/T))`
    /// for a command `u` reaching a lag at `τ₀`: the same impulse as the continuous lag.
    pub time_constant: f64,
    /// Amplitude of each joint's periodic transmission ripple (N·m or N), `A sin(n q + φ)` in
    /// the joint position `q`, with `n` [`ActuatorSpec::ripple_cycles`] and the phase `φ` drawn
    /// per run; one value for every joint or one per joint. It acts on the plant, not on the
    /// report: the drive measures the motor current, on the other side of the gear.
    pub ripple: JointValues,
    /// Ripple cycles per revolution of the joint (per joint or one value), positive where
    /// [`ActuatorSpec::ripple`] is: a strain-wave gear's dominant component comes twice per
    /// turn of its wave generator, `2 N` a joint revolution at gear ratio `N`.
    pub ripple_cycles: JointValues,
    /// Standard deviation of the white torque ripple added to the applied torque (N·m or N),
    /// one value for every joint or one per joint; on the transmission side, as
    /// [`ActuatorSpec::ripple`].
    pub torque_noise: JointValues,
    /// Relative standard deviation of each joint's torque-constant error, drawn per run: the
    /// drive reports `(1 + ε) ·` the motor torque, `ε ~ N(0, σ²)`.
    pub torque_constant_error: f64,
    /// Standard deviation of the white noise on the torque the drive reports (N·m or N), which
    /// is what an online learner trains on.
    pub report_noise: JointValues,
}

impl Default for ActuatorSpec {
    fn default() -> ActuatorSpec {
        ActuatorSpec {
            delay_steps: 0,
            time_constant: 0.0,
            ripple: JointValues::All(0.0),
            ripple_cycles: JointValues::All(0.0),
            torque_noise: JointValues::All(0.0),
            torque_constant_error: 0.0,
            report_noise: JointValues::All(0.0),
        }
    }
}

/// An [`ActuatorSpec`]'s per-joint lists, expanded to the arm.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct ActuatorJoints {
    pub ripple: Vec<f64>,
    pub ripple_cycles: Vec<f64>,
    pub torque_noise: Vec<f64>,
    pub report_noise: Vec<f64>,
}

impl ActuatorSpec {
    /// Whether the plant gets the command and the drive reports the applied torque, bit for bit.
    pub fn is_exact(&self) -> bool {
        self.delay_steps == 0
            && self.time_constant == 0.0
            && !self.ripple.any_positive()
            && !self.torque_noise.any_positive()
            && self.torque_constant_error == 0.0
            && !self.report_noise.any_positive()
    }

    /// The per-joint lists for `robot`'s `nq` joints (`profile` names the profile); a ripple
    /// without its cycles is refused.
    pub(crate) fn per_joint(
        &self,
        robot: &str,
        profile: &str,
        nq: usize,
    ) -> Result<ActuatorJoints, HarnessError> {
        let expand = |values: &JointValues, field: &str| expand(values, nq, robot, profile, field);
        let joints = ActuatorJoints {
            ripple: expand(&self.ripple, "actuators.ripple")?,
            ripple_cycles: expand(&self.ripple_cycles, "actuators.ripple_cycles")?,
            torque_noise: expand(&self.torque_noise, "actuators.torque_noise")?,
            report_noise: expand(&self.report_noise, "actuators.report_noise")?,
        };
        if let Some(j) = (0..nq).find(|&j| joints.ripple[j] > 0.0 && joints.ripple_cycles[j] <= 0.0)
        {
            return Err(HarnessError::RealismFile {
                origin: profile.to_owned(),
                message: format!(
                    "actuators.ripple_cycles: joint {} has a ripple and no cycles (> 0 needed)",
                    j + 1
                ),
            });
        }
        Ok(joints)
    }

    pub(super) fn check_values(
        &self,
        bad: &dyn Fn(&str, &str) -> HarnessError,
    ) -> Result<(), HarnessError> {
        for (field, value) in [
            ("actuators.time_constant", self.time_constant),
            (
                "actuators.torque_constant_error",
                self.torque_constant_error,
            ),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(bad(field, "must be a finite number >= 0"));
            }
        }
        for (field, values) in [
            ("actuators.ripple", &self.ripple),
            ("actuators.ripple_cycles", &self.ripple_cycles),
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
    /// `exp(−dt / T)`: what is left of a lag's distance to its command after a period; 0
    /// without lag.
    lag_decay: f64,
    /// `(T / dt)(1 − exp(−dt / T))`: the mean over a period of what is left; 0 without lag.
    lag_mean: f64,
    joints: ActuatorJoints,
    /// Each joint's ripple phase `φ` (rad), drawn per run.
    ripple_phase: Vec<f64>,
    /// Each joint's reported torque per motor torque, `1 + ε`, drawn per run.
    report_gain: Vec<f64>,
    /// Each joint's effort limit, which bounds the reported motor torque as the plant bounds
    /// what it applies.
    effort: Vec<f64>,
    rng: ChaCha8Rng,
    /// The last `delay_steps` commands, oldest at `head`.
    pending: Vec<f64>,
    head: usize,
    started: bool,
    /// The lag's state: the motor torque at the end of the last period.
    lagged: Vec<f64>,
    /// The motor torque this step: the lag's mean over the period.
    motor: Vec<f64>,
    /// The torque the plant gets this step: the motor's and the transmission's ripple.
    pub output: Vec<f64>,
    /// The torque the drive reported for the last step.
    pub reported: Vec<f64>,
}

impl Actuators {
    /// The drives of `spec` on `model`'s joints (its lists expanded in `joints`) at control
    /// period `dt`, drawing the run's ripple phases, then its torque-constant errors, then
    /// every step's noise from `rng`.
    pub fn new(
        spec: &ActuatorSpec,
        joints: ActuatorJoints,
        model: &Model,
        dt: f64,
        mut rng: ChaCha8Rng,
    ) -> Actuators {
        let nq = joints.ripple.len();
        let (lag_decay, lag_mean) = if spec.time_constant > 0.0 {
            let decay = (-dt / spec.time_constant).exp();
            (decay, spec.time_constant / dt * (1.0 - decay))
        } else {
            (0.0, 0.0)
        };
        let ripple_phase = joints
            .ripple
            .iter()
            .map(|&a| {
                if a > 0.0 {
                    rng.random_range(0.0..std::f64::consts::TAU)
                } else {
                    0.0
                }
            })
            .collect();
        let sigma = spec.torque_constant_error;
        let report_gain = (0..nq)
            .map(|_| {
                if sigma > 0.0 {
                    1.0 + sigma * standard_normal(&mut rng)
                } else {
                    1.0
                }
            })
            .collect();
        Actuators {
            delay_steps: spec.delay_steps,
            lag_decay,
            lag_mean,
            joints,
            ripple_phase,
            report_gain,
            effort: model.bodies().iter().map(|b| b.limits.effort).collect(),
            rng,
            pending: vec![0.0; spec.delay_steps * nq],
            head: 0,
            started: false,
            lagged: vec![0.0; nq],
            motor: vec![0.0; nq],
            output: vec![0.0; nq],
            reported: vec![0.0; nq],
        }
    }

    /// Takes this step's command, with the plant's joint positions `q` at the step's start, and
    /// sets [`Actuators::output`], the torque the plant gets over the step.
    pub fn drive(&mut self, command: &[f64], q: &[f64]) {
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
            self.motor.copy_from_slice(slot);
            slot.copy_from_slice(command);
            self.head = (self.head + 1) % self.delay_steps;
        } else {
            self.motor.copy_from_slice(command);
        }
        // the lag's exact mean over the period, and its state at the period's end
        if self.lag_mean > 0.0 {
            for (lagged, u) in self.lagged.iter_mut().zip(self.motor.iter_mut()) {
                let distance = *lagged - *u;
                *lagged = *u + distance * self.lag_decay;
                *u += distance * self.lag_mean;
            }
        }
        // the transmission's ripple, which the motor current does not see
        self.output.copy_from_slice(&self.motor);
        for (j, (u, &q)) in self.output.iter_mut().zip(q).enumerate() {
            let amplitude = self.joints.ripple[j];
            if amplitude > 0.0 {
                *u += amplitude * (self.joints.ripple_cycles[j] * q + self.ripple_phase[j]).sin();
            }
            let sigma = self.joints.torque_noise[j];
            if sigma > 0.0 {
                *u += sigma * standard_normal(&mut self.rng);
            }
        }
    }

    /// Sets [`Actuators::reported`]: the step's motor torque within the effort limit (which
    /// the plant clamps its torque to, and flags as saturation), through the torque constant's
    /// error, plus the report noise.
    pub fn report(&mut self) {
        for j in 0..self.reported.len() {
            let motor = self.motor[j].clamp(-self.effort[j], self.effort[j]);
            let mut r = self.report_gain[j] * motor;
            let sigma = self.joints.report_noise[j];
            if sigma > 0.0 {
                r += sigma * standard_normal(&mut self.rng);
            }
            self.reported[j] = r;
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    const DT: f64 = 0.01;

    fn ur5() -> Model {
        let assets = crate::recipe::assets::Assets::locate(None).unwrap();
        assets
            .robot(&crate::recipe::robot::RobotSpec::default())
            .unwrap()
            .model
    }

    fn drives_at(spec: &ActuatorSpec, dt: f64, seed: u64) -> Actuators {
        let joints = spec.per_joint("ur5", "test", 6).unwrap();
        Actuators::new(spec, joints, &ur5(), dt, ChaCha8Rng::seed_from_u64(seed))
    }

    /// [`drives_at`] `DT` on `seed`, and the random stream they draw from, to replay their
    /// draws.
    fn drives_and_stream(spec: &ActuatorSpec, seed: u64) -> (Actuators, ChaCha8Rng) {
        (drives_at(spec, DT, seed), ChaCha8Rng::seed_from_u64(seed))
    }

    /// The first joint's output for a command of `before` for 5 steps, then `after`.
    fn step_response(
        spec: &ActuatorSpec,
        dt: f64,
        before: f64,
        after: f64,
        steps: usize,
    ) -> Vec<f64> {
        let mut d = drives_at(spec, dt, 3);
        (0..steps)
            .map(|k| {
                let u = if k < 5 { before } else { after };
                d.drive(&[u, -u, 0.0, 0.0, 0.0, 0.0], &[0.0; 6]);
                assert_eq!(d.output[1], -d.output[0]);
                d.output[0]
            })
            .collect()
    }

    #[test]
    fn a_delay_of_k_periods_shifts_a_torque_step_by_exactly_k_steps() {
        let exact = step_response(&ActuatorSpec::default(), DT, 1.0, 7.0, 12);
        assert_eq!(exact[..5], [1.0; 5]);
        assert_eq!(exact[5..], [7.0; 7]);
        for k in 1..4 {
            let spec = ActuatorSpec {
                delay_steps: k,
                ..ActuatorSpec::default()
            };
            let delayed = step_response(&spec, DT, 1.0, 7.0, 12);
            // held at the first command until it comes through, then the command k steps late
            assert_eq!(delayed[..k], vec![1.0; k][..]);
            assert_eq!(delayed[k..], exact[..12 - k]);
        }
    }

    /// The mean over `[a, b]` of the continuous lag's response to a step from `from` to `to`
    /// at `t = 0`, `to + (from − to) exp(−t/T)`, by composite Simpson quadrature.
    fn continuous_mean(from: f64, to: f64, time_constant: f64, a: f64, b: f64) -> f64 {
        let n = 2000;
        let h = (b - a) / n as f64;
        let f = |t: f64| to + (from - to) * (-t / time_constant).exp();
        let inner: f64 = (1..n)
            .map(|i| f(a + i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 })
            .sum();
        (f(a) + inner + f(b)) * h / 3.0 / (b - a)
    }

    #[test]
    fn the_lag_gives_the_plant_its_exact_mean_over_each_period() {
        // the paper's period and a 1 ms current loop: a torque step of 3 → 1 N·m
        let (dt, time_constant) = (5.0 / 1540.0, 1e-3);
        let spec = ActuatorSpec {
            time_constant,
            ..ActuatorSpec::default()
        };
        let out = step_response(&spec, dt, 3.0, 1.0, 12);
        assert_eq!(out[..5], [3.0; 5]);
        for (k, &y) in out.iter().enumerate().skip(5) {
            let t = (k - 5) as f64 * dt;
            let expected = continuous_mean(3.0, 1.0, time_constant, t, t + dt);
            assert!((y - expected).abs() < 1e-9, "step {k}: {y} vs {expected}");
        }
        // about 70 % of the step arrives over its first period, not the 96 % of its end value
        let first = (3.0 - out[5]) / 2.0;
        assert!((first - 0.704).abs() < 1e-3, "{first}");
    }

    #[test]
    fn the_ripple_is_its_amplitude_times_the_sine_at_the_runs_drawn_phase() {
        let spec = ActuatorSpec {
            ripple: JointValues::PerJoint(vec![0.4, 0.0, 0.0, 0.1, 0.0, 0.0]),
            ripple_cycles: JointValues::PerJoint(vec![202.0, 1.0, 1.0, 3.0, 1.0, 1.0]),
            ..ActuatorSpec::default()
        };
        let (mut d, mut stream) = drives_and_stream(&spec, 5);
        // the run's phases, first from the drive's stream, for the joints with a ripple
        let phase: [f64; 2] =
            std::array::from_fn(|_| stream.random_range(0.0..std::f64::consts::TAU));
        let command = [2.0, -1.0, 0.5, 0.25, 0.0, 1.5];
        for q in [0.0, 0.3, -1.2, 2.9] {
            d.drive(&command, &[q, 0.0, 0.0, -q, 0.0, 0.0]);
            let expected = [
                0.4 * (202.0 * q + phase[0]).sin(),
                0.1 * (-3.0 * q + phase[1]).sin(),
            ];
            let got = [d.output[0] - command[0], d.output[3] - command[3]];
            for (g, e) in got.iter().zip(expected) {
                assert!((g - e).abs() < 1e-12, "q {q}: {got:?} against {expected:?}");
            }
        }
    }

    #[test]
    fn the_ripple_reaches_the_plant_periodic_in_q_and_not_the_report() {
        let spec = ActuatorSpec {
            ripple: JointValues::PerJoint(vec![0.4, 0.0, 0.0, 0.1, 0.0, 0.0]),
            ripple_cycles: JointValues::All(202.0),
            torque_noise: JointValues::PerJoint(vec![0.0, 0.0, 0.0, 0.0, 0.0, 0.2]),
            ..ActuatorSpec::default()
        };
        let mut d = drives_at(&spec, DT, 5);
        let command = [2.0, -1.0, 0.5, 0.25, 0.0, 1.5];
        let period = std::f64::consts::TAU / 202.0;
        let (mut lowest, mut highest) = (f64::INFINITY, f64::NEG_INFINITY);
        for k in 0..400 {
            let x = k as f64 * period / 97.0;
            let ripple_at = |d: &mut Actuators, x: f64| {
                d.drive(&command, &[x, 0.0, 0.0, x, 0.0, 0.0]);
                d.report();
                assert_eq!(d.reported, command, "the report is the motor's torque");
                [d.output[0] - command[0], d.output[3] - command[3]]
            };
            let here = ripple_at(&mut d, x);
            // one ripple period on, the same ripple
            let there = ripple_at(&mut d, x + 3.0 * period);
            assert!((here[0] - there[0]).abs() < 1e-9 && (here[1] - there[1]).abs() < 1e-9);
            // both joints' ripples are sinusoids of their own amplitudes
            assert!(here[0].abs() <= 0.4 + 1e-12 && here[1].abs() <= 0.1 + 1e-12);
            lowest = lowest.min(here[0]);
            highest = highest.max(here[0]);
            assert_eq!(d.output[1..3], command[1..3]);
            assert_ne!(
                d.output[5], command[5],
                "the white ripple is on the plant's side too"
            );
        }
        assert!(lowest < -0.39 && highest > 0.39, "{lowest} {highest}");
    }

    #[test]
    fn the_report_carries_a_torque_constant_error_drawn_per_run() {
        let sigma = 0.05;
        let spec = ActuatorSpec {
            torque_constant_error: sigma,
            ..ActuatorSpec::default()
        };
        let command = [10.0, -4.0, 3.0, 1.0, -2.0, 0.5];
        let runs = 500;
        let mut errors = Vec::new();
        for seed in 0..runs {
            let mut d = drives_at(&spec, DT, seed);
            let mut gains: Option<Vec<f64>> = None;
            for k in 0..5 {
                let u: Vec<f64> = command.iter().map(|c| c * (1.0 + k as f64)).collect();
                d.drive(&u, &[0.0; 6]);
                assert_eq!(d.output, u, "the plant gets the command");
                d.report();
                let g: Vec<f64> = d.reported.iter().zip(&u).map(|(r, u)| r / u).collect();
                // one gain a joint for the whole run
                if let Some(first) = &gains {
                    for (a, b) in g.iter().zip(first) {
                        assert!((a - b).abs() < 1e-12);
                    }
                }
                gains.get_or_insert(g);
            }
            errors.extend(gains.unwrap().into_iter().map(|g| g - 1.0));
        }
        let n = errors.len() as f64;
        let mean = errors.iter().sum::<f64>() / n;
        let var = errors.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
        assert!(mean.abs() < 4.5 * sigma / n.sqrt(), "mean {mean}");
        let var_se = sigma * sigma * (2.0 / (n - 1.0)).sqrt();
        assert!((var - sigma * sigma).abs() < 4.5 * var_se, "variance {var}");
        // the report is bounded as the plant bounds its torque (150 N·m on joint 1)
        let mut d = drives_at(&spec, DT, 1);
        d.drive(&[400.0, 0.0, 0.0, 0.0, 0.0, 0.0], &[0.0; 6]);
        d.report();
        assert_eq!(d.output[0], 400.0);
        assert!((d.reported[0] / 150.0 - d.report_gain[0]).abs() < 1e-12);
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
        let (mut quiet, mut noisy) = (drives_at(&lagged, DT, 3), drives_at(&rippled, DT, 3));
        let ripple: Vec<f64> = (0..n)
            .map(|k| {
                let u = 4.0 * (k as f64 * 0.05).sin();
                quiet.drive(&[u; 6], &[0.0; 6]);
                noisy.drive(&[u; 6], &[0.0; 6]);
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
            torque_noise: JointValues::PerJoint(vec![0.5, 0.0, 0.0, 0.0, 0.0, 0.0]),
            report_noise: JointValues::PerJoint(vec![0.0, 2.0, 0.0, 0.0, 0.0, 0.0]),
            ..ActuatorSpec::default()
        };
        let mut d = drives_at(&spec, DT, 3);
        let n = 20_000;
        let (mut torque, mut report) = (Vec::new(), Vec::new());
        for _ in 0..n {
            d.drive(&[3.0; 6], &[0.0; 6]);
            assert_eq!(d.output[1], 3.0);
            torque.push(d.output[0] - 3.0);
            d.report();
            assert_eq!(d.reported[0], 3.0, "the report does not see the ripple");
            report.push(d.reported[1] - 3.0);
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
    fn an_exact_drive_is_only_the_default_and_bad_values_are_named() {
        assert!(ActuatorSpec::default().is_exact());
        for spec in [
            ActuatorSpec {
                time_constant: 1e-3,
                ..ActuatorSpec::default()
            },
            ActuatorSpec {
                report_noise: JointValues::PerJoint(vec![0.0, 0.1]),
                ..ActuatorSpec::default()
            },
            ActuatorSpec {
                ripple: JointValues::All(0.1),
                ..ActuatorSpec::default()
            },
            ActuatorSpec {
                torque_constant_error: 0.02,
                ..ActuatorSpec::default()
            },
        ] {
            assert!(!spec.is_exact(), "{spec:?}");
        }
        let named = |spec: ActuatorSpec| {
            spec.check_values(&|f, r| HarnessError::RealismFile {
                origin: f.to_owned(),
                message: r.to_owned(),
            })
            .unwrap_err()
            .to_string()
        };
        let err = named(ActuatorSpec {
            time_constant: -1.0,
            ..ActuatorSpec::default()
        });
        assert!(err.contains("actuators.time_constant"), "{err}");
        let err = named(ActuatorSpec {
            torque_constant_error: f64::NAN,
            ..ActuatorSpec::default()
        });
        assert!(err.contains("actuators.torque_constant_error"), "{err}");
        for noise in [-0.1, f64::NAN] {
            let err = named(ActuatorSpec {
                report_noise: JointValues::PerJoint(vec![0.1, noise]),
                ..ActuatorSpec::default()
            });
            assert!(err.contains("actuators.report_noise"), "{err}");
        }
        let no_cycles = ActuatorSpec {
            ripple: JointValues::PerJoint(vec![0.0, 0.3]),
            ripple_cycles: JointValues::PerJoint(vec![202.0, 0.0]),
            ..ActuatorSpec::default()
        };
        let err = no_cycles.per_joint("arm", "p", 2).unwrap_err().to_string();
        assert!(
            err.contains("ripple_cycles") && err.contains("joint 2"),
            "{err}"
        );
    }

    #[test]
    fn a_joint_without_noise_draws_nothing_from_the_drives_stream() {
        let spec = ActuatorSpec {
            torque_noise: JointValues::PerJoint(vec![0.5, 0.0, 0.0, 0.0, 0.0, 0.0]),
            report_noise: JointValues::PerJoint(vec![0.0, 2.0, 0.0, 0.0, 0.0, 0.0]),
            ..ActuatorSpec::default()
        };
        // the drives' stream, read in order: the white ripple of joint 0, then the report
        // noise of joint 1 (no ripple phase, no torque-constant error drawn)
        let (mut d, mut stream) = drives_and_stream(&spec, 3);
        let mut expected = [1.0; 6];
        for _ in 0..50 {
            d.drive(&[1.0; 6], &[0.0; 6]);
            expected[0] = 1.0 + 0.5 * standard_normal(&mut stream);
            assert_eq!(d.output, expected);
            d.report();
            let mut report = [1.0; 6];
            report[1] = 1.0 + 2.0 * standard_normal(&mut stream);
            assert_eq!(d.reported, report);
        }
    }
}
