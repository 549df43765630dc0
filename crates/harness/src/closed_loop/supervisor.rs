//! A supervisor around any controller (built-in, Python or Rust custom): three bounds on what
//! the controller commands, a model-based fallback that takes over when one trips, and the
//! return of control once the arm tracks again. `docs/supervisor.md` gives the thresholds'
//! defaults and why.
//!
//! Every control step the supervisor reads the controller's command `tau` and checks, joint by
//! joint (`tau_max` the joint's URDF effort limit, `dt` the control period):
//!
//! - **slew**: `|tau_k − tau_{k−1}| ≤ slew_limit · tau_max · dt`, the command's rate against a
//!   drive's (from the second step on; `tau_{k−1}` is what the supervisor sent);
//! - **model**: `|tau − RNEA(q, qd, qdd_ref)| ≤ model_bound · tau_max` on the nominal model,
//!   `qdd_ref` the reference acceleration of backstepping's outer loop (paper eq. 14's
//!   bracket, the run's `Kp`, `Kd`): how far the command leaves backstepping's own;
//! - **tracking**: `|q − q_d| ≤ tracking_bound`.
//!
//! A command that is not finite breaks every bound. When one trips, the fallback (a
//! model-based built-in, the momentum observer by default) takes over: the command moves from
//! the last one sent toward the fallback's at the slew limit, so the switch is bumpless, and
//! the wrapped controller is neither asked for a torque nor told the outcome of a step
//! ([`Controller::observe`]) while the fallback holds the arm: its online learning freezes.
//! The fallback is restarted at the trip ([`Controller::resume`]: the observer's momentum
//! integral starts again from the arm's state, since what it integrated under a command that
//! tripped a bound is suspect) and tracks a recovery reference that starts where the arm is:
//! the trajectory plus the offset `o(t) = (a + b t) e^{−t/τ}`, `o(0) = q − q_d` and
//! `ȯ(0) = qd − qd_d` at the trip, `τ` the recovery time, so that it joins the trajectory at
//! a speed the error sets rather than at the gains' (a fallback that closed a large error at
//! once would itself drive a joint past its rated speed).
//!
//! Once the tracking error has been inside the return bound (the tracking bound's hysteresis)
//! for `hold_time`, the wrapped controller is resumed ([`Controller::resume`]) and the command
//! moves back to its own at the slew limit; from then on its commands are checked again (the
//! slew bound once the command is its own).
//!
//! While the wrapped controller commands, the fallback runs in the background on the
//! trajectory, its command computed and the outcome of every step reported to it. A run whose
//! supervisor never trips sends the wrapped controller's commands unchanged and calls it
//! exactly as the loop without a supervisor does, so its numbers are the same, bit for bit.
//! The step allocates nothing once the supervisor is built.

use dynamics::{Data, Model};
use serde::{Deserialize, Serialize};

use controllers::{BacksteppingGains, Controller, ControllerError, Reference, Telemetry};

use crate::error::HarnessError;
use crate::recipe::controller_id::ControllerKind;

/// The supervisor's settings: the fallback and the thresholds, each in the units its doc
/// gives (`docs/supervisor.md` justifies the defaults).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SupervisorSettings {
    /// The model-based built-in that takes over on a trip: backstepping, pid, adaptive or
    /// observer.
    pub fallback: ControllerKind,
    /// The largest rate of the command, in effort limits per second (1/s): joint `j` may
    /// change by `slew_limit · tau_max_j` N·m/s.
    pub slew_limit: f64,
    /// The largest distance of the command from backstepping's on the nominal model, in
    /// effort limits (dimensionless): joint `j` may leave it by `model_bound · tau_max_j` N·m.
    pub model_bound: f64,
    /// The largest joint position error `|q − q_d|` (rad, m for a prismatic joint).
    pub tracking_bound: f64,
    /// How long the tracking error stays inside the return bound before control returns (s).
    pub hold_time: f64,
    /// The tracking error under which control may return (rad): the tracking bound's
    /// hysteresis, at most the tracking bound.
    pub return_bound: f64,
    /// The time constant (s) with which the fallback's reference joins the trajectory from
    /// where the arm is at the trip.
    pub recovery_time: f64,
}

impl Default for SupervisorSettings {
    fn default() -> SupervisorSettings {
        SupervisorSettings {
            fallback: ControllerKind::Observer,
            slew_limit: SupervisorSettings::DEFAULT_SLEW_LIMIT,
            model_bound: SupervisorSettings::DEFAULT_MODEL_BOUND,
            tracking_bound: SupervisorSettings::DEFAULT_TRACKING_BOUND,
            hold_time: SupervisorSettings::DEFAULT_HOLD_TIME,
            return_bound: SupervisorSettings::DEFAULT_RETURN_BOUND,
            recovery_time: SupervisorSettings::DEFAULT_RECOVERY_TIME,
        }
    }
}

impl SupervisorSettings {
    /// The default slew limit (1/s): see `docs/supervisor.md`.
    pub const DEFAULT_SLEW_LIMIT: f64 = 100.0;
    /// The default model bound (effort limits): see `docs/supervisor.md`.
    pub const DEFAULT_MODEL_BOUND: f64 = 0.75;
    /// The default tracking bound (rad): see `docs/supervisor.md`.
    pub const DEFAULT_TRACKING_BOUND: f64 = 0.5;
    /// The default hold time (s): see `docs/supervisor.md`.
    pub const DEFAULT_HOLD_TIME: f64 = 0.25;
    /// The default return bound (rad): see `docs/supervisor.md`.
    pub const DEFAULT_RETURN_BOUND: f64 = 0.05;
    /// The default recovery time constant (s): see `docs/supervisor.md`.
    pub const DEFAULT_RECOVERY_TIME: f64 = 0.2;

    /// The settings of `table` (a preset's `supervisor`, a front end's) over `self`'s; a key
    /// that is no setting, or a value of the wrong type, is refused by its name.
    pub fn over_table(&self, table: &toml::Table) -> Result<SupervisorSettings, HarnessError> {
        let mut merged = match toml::Value::try_from(self) {
            Ok(toml::Value::Table(t)) => t,
            _ => toml::Table::new(),
        };
        for (key, value) in table {
            let Some(slot) = merged.get_mut(key) else {
                return Err(HarnessError::InvalidSupervisor {
                    name: format!("supervisor.{key}"),
                    message: "no such setting (fallback, slew_limit, model_bound, \
                              tracking_bound, return_bound, hold_time, recovery_time)"
                        .to_owned(),
                });
            };
            *slot = value.clone();
            // each key checked as it comes, so that a wrong value is named
            if let Err(e) = toml::Value::Table(merged.clone()).try_into::<SupervisorSettings>() {
                return Err(HarnessError::InvalidSupervisor {
                    name: format!("supervisor.{key}"),
                    message: e.message().to_owned(),
                });
            }
        }
        let settings: SupervisorSettings =
            toml::Value::Table(merged)
                .try_into()
                .map_err(|e: toml::de::Error| HarnessError::InvalidSupervisor {
                    name: "supervisor".to_owned(),
                    message: e.message().to_owned(),
                })?;
        settings.validate()?;
        Ok(settings)
    }

    /// Checks the fallback (model-based) and each threshold's range: positive (infinite turns
    /// a bound off), and a finite, non-negative hold time.
    pub fn validate(&self) -> Result<(), HarnessError> {
        let invalid = |name: &str, message: String| HarnessError::InvalidSupervisor {
            name: format!("supervisor.{name}"),
            message,
        };
        if self.fallback.needs_bank() || self.fallback.has_offset() {
            return Err(invalid(
                "fallback",
                format!(
                    "the fallback must be model-based (backstepping, pid, adaptive or observer), not `{}`",
                    self.fallback
                ),
            ));
        }
        for (name, value) in [
            ("slew_limit", self.slew_limit),
            ("model_bound", self.model_bound),
            ("tracking_bound", self.tracking_bound),
        ] {
            if value.is_nan() || value <= 0.0 {
                return Err(invalid(
                    name,
                    format!("{value} must be > 0 (inf: no bound)"),
                ));
            }
        }
        if !(self.hold_time.is_finite() && self.hold_time >= 0.0) {
            return Err(invalid(
                "hold_time",
                format!("{} must be finite and >= 0", self.hold_time),
            ));
        }
        if !(self.return_bound > 0.0 && self.return_bound <= self.tracking_bound) {
            return Err(invalid(
                "return_bound",
                format!(
                    "{} must be > 0 and at most the tracking bound {}",
                    self.return_bound, self.tracking_bound
                ),
            ));
        }
        if !(self.recovery_time.is_finite() && self.recovery_time > 0.0) {
            return Err(invalid(
                "recovery_time",
                format!("{} must be finite and > 0", self.recovery_time),
            ));
        }
        Ok(())
    }
}

/// What a front end asks of the supervisor (`--supervisor`, `supervisor=`), over a preset's.
#[derive(Debug, Clone, PartialEq)]
pub enum SupervisorRequest {
    /// No supervisor, whatever the preset says.
    Off,
    /// A supervisor with these settings (`name = value`, [`SupervisorSettings`]' fields) over
    /// the preset's and the defaults; an empty table takes them all.
    On(toml::Table),
}

impl SupervisorRequest {
    /// The request a command line's `--supervisor SPEC` writes: `off`; a fallback's name
    /// (`observer`); `name=value` pairs separated by commas (`fallback=pid,hold_time=0.5`),
    /// each value read as TOML (a number, or a name with or without quotes); or nothing (the
    /// defaults).
    pub fn parse(spec: &str) -> Result<SupervisorRequest, HarnessError> {
        let spec = spec.trim();
        if spec == "off" {
            return Ok(SupervisorRequest::Off);
        }
        let mut table = toml::Table::new();
        if spec.is_empty() {
            return Ok(SupervisorRequest::On(table));
        }
        if !spec.contains('=') {
            table.insert("fallback".to_owned(), toml::Value::String(spec.to_owned()));
            return Ok(SupervisorRequest::On(table));
        }
        for pair in spec.split(',') {
            let Some((name, text)) = pair.split_once('=') else {
                return Err(HarnessError::InvalidSupervisor {
                    name: "supervisor".to_owned(),
                    message: format!("`{pair}` is not `name=value`"),
                });
            };
            let (name, text) = (name.trim(), text.trim());
            let value = format!("v = {text}")
                .parse::<toml::Table>()
                .ok()
                .and_then(|mut t| t.remove("v"))
                .unwrap_or_else(|| toml::Value::String(text.to_owned()));
            table.insert(name.to_owned(), value);
        }
        Ok(SupervisorRequest::On(table))
    }

    /// The settings of this request over `preset`'s table (a preset's `supervisor`), if any:
    /// `None` when neither turns the supervisor on.
    pub fn resolve(
        request: Option<&SupervisorRequest>,
        preset: Option<&toml::Table>,
    ) -> Result<Option<SupervisorSettings>, HarnessError> {
        let mine = match request {
            Some(SupervisorRequest::Off) => return Ok(None),
            Some(SupervisorRequest::On(table)) => Some(table),
            None => None,
        };
        if mine.is_none() && preset.is_none() {
            return Ok(None);
        }
        let mut settings = SupervisorSettings::default();
        for table in [preset, mine].into_iter().flatten() {
            settings = settings.over_table(table)?;
        }
        Ok(Some(settings))
    }
}

/// One of the supervisor's bounds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Bound {
    /// The slew limit.
    Slew,
    /// The distance from the nominal model's command.
    Model,
    /// The tracking error.
    Tracking,
}

impl Bound {
    /// Every bound, in the order they are checked and named.
    pub const ALL: [Bound; 3] = [Bound::Slew, Bound::Model, Bound::Tracking];

    /// `slew`, `model` or `tracking`, as the result files name it.
    pub fn name(self) -> &'static str {
        match self {
            Bound::Slew => "slew",
            Bound::Model => "model",
            Bound::Tracking => "tracking",
        }
    }

    fn bit(self) -> u8 {
        match self {
            Bound::Slew => 1,
            Bound::Model => 2,
            Bound::Tracking => 4,
        }
    }
}

/// A set of bounds (which tripped).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Bounds(u8);

impl Bounds {
    /// Whether `bound` is in the set.
    pub fn contains(self, bound: Bound) -> bool {
        self.0 & bound.bit() != 0
    }

    /// Whether the set is empty.
    pub fn is_empty(self) -> bool {
        self.0 == 0
    }

    fn insert(&mut self, bound: Bound) {
        self.0 |= bound.bit();
    }

    /// The bounds in the set, in [`Bound::ALL`]'s order.
    pub fn iter(self) -> impl Iterator<Item = Bound> {
        Bound::ALL.into_iter().filter(move |b| self.contains(*b))
    }

    /// The names joined by `+` (`slew+tracking`), empty for none: `runs.csv`'s form.
    pub fn joined(self) -> String {
        self.iter().map(Bound::name).collect::<Vec<_>>().join("+")
    }
}

impl Serialize for Bounds {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.collect_seq(self.iter().map(Bound::name))
    }
}

impl<'de> Deserialize<'de> for Bounds {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Bounds, D::Error> {
        let names = Vec::<String>::deserialize(deserializer)?;
        let mut bounds = Bounds::default();
        for name in names {
            let bound = Bound::ALL
                .into_iter()
                .find(|b| b.name() == name)
                .ok_or_else(|| serde::de::Error::custom(format!("unknown bound `{name}`")))?;
            bounds.insert(bound);
        }
        Ok(bounds)
    }
}

/// What the supervisor did in one run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Supervision {
    /// Control steps supervised.
    pub steps: usize,
    /// Times a bound tripped (the fallback took over).
    pub trips: usize,
    /// The control step (0-based) of the first trip.
    pub first_trip_step: Option<usize>,
    /// Steps whose command was not the wrapped controller's own: the fallback's, or the
    /// transfer between the two.
    pub fallback_steps: usize,
    /// The bounds that tripped, over every trip.
    pub bounds: Bounds,
    /// The largest command rate of the wrapped controller, in effort limits per second (1/s),
    /// over the steps its command was checked against the last one sent.
    pub peak_slew: f64,
    /// The largest distance of its command from the nominal model's, in effort limits.
    pub peak_model: f64,
    /// The largest joint position error while it commanded (rad).
    pub peak_tracking: f64,
}

impl Supervision {
    fn new() -> Supervision {
        Supervision {
            steps: 0,
            trips: 0,
            first_trip_step: None,
            fallback_steps: 0,
            bounds: Bounds::default(),
            peak_slew: 0.0,
            peak_model: 0.0,
            peak_tracking: 0.0,
        }
    }
}

/// Who commands the arm.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Mode {
    /// The wrapped controller, its command sent as it is.
    Primary,
    /// The fallback, the command moving to (or at) its command; the wrapped controller frozen.
    Fallback,
    /// The wrapped controller again, the command moving from the fallback's to its own.
    Returning,
}

/// One step of the supervisor, as `/supervisor` logs it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SupervisorStep {
    /// Who commanded this step.
    pub mode: Mode,
    /// The bounds the wrapped controller's command broke this step (empty when it was not
    /// asked).
    pub tripped: Bounds,
    /// Trips so far, this step's included.
    pub trips: usize,
    /// The wrapped controller's command rate (1/s, effort limits per second), when checked.
    pub slew: Option<f64>,
    /// Its distance from the nominal model's command (effort limits), when it was asked.
    pub model: Option<f64>,
    /// The largest joint position error `|q − q_d|` (rad).
    pub tracking: f64,
}

/// Whether `value` is at most `bound`; a NaN value (a command that is not finite) is not.
pub(crate) fn within(value: f64, bound: f64) -> bool {
    value <= bound
}

/// The supervisor of one run: the wrapped controller, the fallback, the nominal model and the
/// thresholds in N·m and steps.
pub(crate) struct Supervisor<'a> {
    primary: &'a mut dyn Controller,
    fallback: Box<dyn Controller>,
    model: Model,
    data: Data,
    gains: BacksteppingGains,
    /// `slew_limit · tau_max · dt` per joint (N·m per step).
    slew_step: Vec<f64>,
    /// `model_bound · tau_max` per joint (N·m).
    model_bound: Vec<f64>,
    /// `tau_max · dt` per joint (N·m·s), the slew's unit over a step.
    effort_dt: Vec<f64>,
    /// The effort limits (N·m).
    effort: Vec<f64>,
    tracking_bound: f64,
    return_bound: f64,
    hold_steps: usize,
    dt: f64,
    recovery_time: f64,
    /// The recovery offset's `(a, b)` of `(a + b t) e^{−t/τ}` per joint, set at a trip.
    offset_a: Vec<f64>,
    offset_b: Vec<f64>,
    /// Steps since the last trip.
    since_trip: usize,
    /// The fallback's reference: the trajectory plus the recovery offset.
    q_fallback: Vec<f64>,
    qd_fallback: Vec<f64>,
    qdd_fallback: Vec<f64>,
    tau_primary: Vec<f64>,
    tau_fallback: Vec<f64>,
    /// The command sent last step (N·m).
    tau_last: Vec<f64>,
    qdd_ref: Vec<f64>,
    mode: Mode,
    /// Steps in a row the tracking error has been inside its bound, in fallback.
    inside: usize,
    /// Whether the wrapped controller's command went out this step (it is told the outcome).
    primary_commanded: bool,
    step: usize,
    record: Supervision,
    log: Option<Vec<SupervisorStep>>,
}

impl<'a> Supervisor<'a> {
    /// The supervisor of `primary` with `fallback` (built for the run), on the nominal
    /// `model` (whose effort limits scale the torque bounds), with backstepping's `gains`,
    /// control period `dt` and `settings`; with room for a log of `log_steps` steps if given.
    pub(crate) fn new(
        primary: &'a mut dyn Controller,
        fallback: Box<dyn Controller>,
        model: Model,
        gains: BacksteppingGains,
        dt: f64,
        settings: &SupervisorSettings,
        log_steps: Option<usize>,
    ) -> Supervisor<'a> {
        let nq = model.nq();
        let effort: Vec<f64> = model.bodies().iter().map(|b| b.limits.effort).collect();
        let hold_steps = ((settings.hold_time / dt) - 1e-9).ceil().max(1.0) as usize;
        Supervisor {
            primary,
            fallback,
            data: Data::new(&model),
            model,
            gains,
            slew_step: effort
                .iter()
                .map(|e| settings.slew_limit * e * dt)
                .collect(),
            model_bound: effort.iter().map(|e| settings.model_bound * e).collect(),
            effort_dt: effort.iter().map(|e| e * dt).collect(),
            effort,
            tracking_bound: settings.tracking_bound,
            return_bound: settings.return_bound,
            hold_steps,
            dt,
            recovery_time: settings.recovery_time,
            offset_a: vec![0.0; nq],
            offset_b: vec![0.0; nq],
            since_trip: 0,
            q_fallback: vec![0.0; nq],
            qd_fallback: vec![0.0; nq],
            qdd_fallback: vec![0.0; nq],
            tau_primary: vec![0.0; nq],
            tau_fallback: vec![0.0; nq],
            tau_last: vec![0.0; nq],
            qdd_ref: vec![0.0; nq],
            mode: Mode::Primary,
            inside: 0,
            primary_commanded: false,
            step: 0,
            record: Supervision::new(),
            log: log_steps.map(Vec::with_capacity),
        }
    }

    /// What it did over the steps so far.
    pub(crate) fn supervision(&self) -> Supervision {
        self.record
    }

    /// Its per-step log, if it keeps one.
    pub(crate) fn take_log(&mut self) -> Option<Vec<SupervisorStep>> {
        self.log.take()
    }

    /// The bounds `tau_primary` breaks at `(q, qd)` and `reference` (the slew bound only if
    /// `check_slew`), with the rate and distance it has; the peaks updated.
    fn check(
        &mut self,
        q: &[f64],
        qd: &[f64],
        reference: &Reference<'_>,
        tracking: f64,
        check_slew: bool,
    ) -> Result<(Bounds, Option<f64>, f64), ControllerError> {
        let mut broken = Bounds::default();
        let mut slew = None;
        if check_slew {
            let mut peak: f64 = 0.0;
            for j in 0..self.tau_primary.len() {
                let change = (self.tau_primary[j] - self.tau_last[j]).abs();
                if !within(change, self.slew_step[j]) {
                    broken.insert(Bound::Slew);
                }
                peak = peak.max(change / self.effort_dt[j]);
            }
            slew = Some(peak);
        }
        // backstepping's command on the nominal model, paper eq. 14: RNEA(q, qd, qdd_ref)
        self.gains
            .reference_acceleration(q, qd, reference, &mut self.qdd_ref);
        let nominal = dynamics::rnea(&self.model, &mut self.data, q, qd, &self.qdd_ref)?;
        let mut model: f64 = 0.0;
        for j in 0..self.tau_primary.len() {
            let distance = (self.tau_primary[j] - nominal[j]).abs();
            if !within(distance, self.model_bound[j]) {
                broken.insert(Bound::Model);
            }
            model = model.max(distance / self.effort[j]);
        }
        if !within(tracking, self.tracking_bound) {
            broken.insert(Bound::Tracking);
        }
        let r = &mut self.record;
        r.peak_slew = r.peak_slew.max(slew.unwrap_or(0.0));
        r.peak_model = r.peak_model.max(model);
        r.peak_tracking = r.peak_tracking.max(tracking);
        Ok((broken, slew, model))
    }

    /// Writes into `tau` the last command moved toward `target` by at most the slew step of
    /// each joint; whether it reached `target` on every joint.
    fn slew_toward(tau: &mut [f64], last: &[f64], target: &[f64], step: &[f64]) -> bool {
        let mut reached = true;
        for j in 0..tau.len() {
            let change = target[j] - last[j];
            if change.abs() <= step[j] {
                tau[j] = target[j];
            } else {
                tau[j] = last[j] + step[j].copysign(change);
                reached = false;
            }
        }
        reached
    }

    /// Sets the recovery offset from the arm's state at a trip: position and velocity off the
    /// trajectory by `q − q_d` and `qd − qd_d`.
    fn start_recovery(&mut self, q: &[f64], qd: &[f64], reference: &Reference<'_>) {
        for j in 0..q.len() {
            let a = q[j] - reference.q[j];
            self.offset_a[j] = a;
            self.offset_b[j] = qd[j] - reference.qd[j] + a / self.recovery_time;
        }
        self.since_trip = 0;
    }

    /// The fallback's reference this step: `reference` plus the recovery offset
    /// `o(t) = (a + b t) e^{−t/τ}` and its two derivatives, critically damped so that `o(0)` and
    /// `ȯ(0)` are the arm's errors at the trip and the offset dies out with time constant `τ`
    /// (`recovery_time`).
    fn recovery_reference(&mut self, reference: &Reference<'_>) {
        let tau = self.recovery_time;
        let t = self.since_trip as f64 * self.dt;
        let decay = (-t / tau).exp();
        for j in 0..reference.q.len() {
            let (a, b) = (self.offset_a[j], self.offset_b[j]);
            self.q_fallback[j] = reference.q[j] + (a + b * t) * decay;
            self.qd_fallback[j] = reference.qd[j] + (b - (a + b * t) / tau) * decay;
            self.qdd_fallback[j] =
                reference.qdd[j] + (b * t / tau - 2.0 * b + a / tau) / tau * decay;
        }
    }
}

impl Controller for Supervisor<'_> {
    fn nq(&self) -> usize {
        self.primary.nq()
    }

    fn torque(
        &mut self,
        q: &[f64],
        qd: &[f64],
        reference: &Reference<'_>,
        tau: &mut [f64],
    ) -> Result<(), ControllerError> {
        let tracking = q
            .iter()
            .zip(reference.q)
            .map(|(q, q_d)| (q_d - q).abs())
            .fold(0.0, f64::max);
        let first = self.step == 0;
        let mut tripped = Bounds::default();
        let (mut slew, mut model) = (None, None);
        self.primary_commanded = false;
        if self.mode == Mode::Fallback {
            self.inside = if within(tracking, self.return_bound) {
                self.inside + 1
            } else {
                0
            };
        } else {
            self.primary
                .torque(q, qd, reference, &mut self.tau_primary)?;
            let check_slew = self.mode == Mode::Primary && !first;
            let (broken, s, m) = self.check(q, qd, reference, tracking, check_slew)?;
            (tripped, slew, model) = (broken, s, Some(m));
            if broken.is_empty() {
                self.primary_commanded = true;
            } else {
                self.mode = Mode::Fallback;
                self.inside = 0;
                self.start_recovery(q, qd, reference);
                self.fallback.resume();
                let r = &mut self.record;
                r.trips += 1;
                r.first_trip_step.get_or_insert(self.step);
                for b in broken.iter() {
                    r.bounds.insert(b);
                }
            }
        }
        // the fallback every step, so it is warm when it takes over: on the trajectory while the
        // wrapped controller commands, on the recovery reference from a trip on
        if self.mode == Mode::Primary {
            self.fallback
                .torque(q, qd, reference, &mut self.tau_fallback)?;
        } else {
            self.recovery_reference(reference);
            let recovery = Reference {
                q: &self.q_fallback,
                qd: &self.qd_fallback,
                qdd: &self.qdd_fallback,
            };
            self.fallback
                .torque(q, qd, &recovery, &mut self.tau_fallback)?;
            self.since_trip += 1;
        }
        match self.mode {
            Mode::Primary => tau.copy_from_slice(&self.tau_primary),
            Mode::Returning => {
                if Self::slew_toward(tau, &self.tau_last, &self.tau_primary, &self.slew_step) {
                    self.mode = Mode::Primary;
                }
            }
            Mode::Fallback if first => tau.copy_from_slice(&self.tau_fallback),
            Mode::Fallback => {
                Self::slew_toward(tau, &self.tau_last, &self.tau_fallback, &self.slew_step);
            }
        }
        let sent_by = if self.primary_commanded && self.mode == Mode::Primary {
            Mode::Primary
        } else if self.primary_commanded {
            Mode::Returning
        } else {
            Mode::Fallback
        };
        if sent_by != Mode::Primary {
            self.record.fallback_steps += 1;
        }
        if let Some(log) = self.log.as_mut() {
            log.push(SupervisorStep {
                mode: sent_by,
                tripped,
                trips: self.record.trips,
                slew,
                model,
                tracking,
            });
        }
        // control returns once the error has stayed inside its bound for the hold time
        if self.mode == Mode::Fallback && self.inside >= self.hold_steps {
            self.mode = Mode::Returning;
            self.primary.resume();
        }
        self.tau_last.copy_from_slice(tau);
        self.step += 1;
        self.record.steps = self.step;
        Ok(())
    }

    fn observe(
        &mut self,
        qdd_measured: &[f64],
        tau_applied: &[f64],
    ) -> Result<(), ControllerError> {
        self.fallback.observe(qdd_measured, tau_applied)?;
        if self.primary_commanded {
            self.primary.observe(qdd_measured, tau_applied)?;
        }
        Ok(())
    }

    /// The wrapped controller's (its last values while the fallback commands).
    fn telemetry(&self) -> Telemetry<'_> {
        self.primary.telemetry()
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use controllers::Backstepping;

    use super::*;

    const DT: f64 = 5.0 / 1540.0;

    fn ur5() -> Model {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/ur5/ur5.urdf");
        Model::from_urdf_file(path, "tool0").unwrap()
    }

    fn gains() -> BacksteppingGains {
        BacksteppingGains::default()
    }

    /// A controller whose command step `k` is `command(k, nominal)`, `nominal` being
    /// backstepping's on the UR5; it counts the calls it gets.
    struct Scripted {
        backstepping: Backstepping,
        nominal: Vec<f64>,
        command: fn(usize, &[f64], &mut [f64]),
        torques: usize,
        observes: usize,
        resumes: usize,
    }

    impl Scripted {
        fn new(command: fn(usize, &[f64], &mut [f64])) -> Scripted {
            Scripted {
                backstepping: Backstepping::new(ur5(), gains()).unwrap(),
                nominal: vec![0.0; 6],
                command,
                torques: 0,
                observes: 0,
                resumes: 0,
            }
        }
    }

    impl Controller for Scripted {
        fn nq(&self) -> usize {
            6
        }

        fn torque(
            &mut self,
            q: &[f64],
            qd: &[f64],
            reference: &Reference<'_>,
            tau: &mut [f64],
        ) -> Result<(), ControllerError> {
            self.backstepping
                .torque(q, qd, reference, &mut self.nominal)?;
            (self.command)(self.torques, &self.nominal, tau);
            self.torques += 1;
            Ok(())
        }

        fn observe(&mut self, _: &[f64], _: &[f64]) -> Result<(), ControllerError> {
            self.observes += 1;
            Ok(())
        }

        fn telemetry(&self) -> Telemetry<'_> {
            Telemetry::reference_only(&self.nominal)
        }

        fn resume(&mut self) {
            self.resumes += 1;
        }
    }

    /// A fallback that always commands `tau`.
    struct Constant([f64; 6]);

    impl Controller for Constant {
        fn nq(&self) -> usize {
            6
        }

        fn torque(
            &mut self,
            _: &[f64],
            _: &[f64],
            _: &Reference<'_>,
            tau: &mut [f64],
        ) -> Result<(), ControllerError> {
            tau.copy_from_slice(&self.0);
            Ok(())
        }

        fn telemetry(&self) -> Telemetry<'_> {
            Telemetry::reference_only(&self.0)
        }
    }

    /// The UR5's effort limits (N·m), read from its URDF text: 150 on joints 1–3, 28 on 4–6.
    const EFFORT: [f64; 6] = [150.0, 150.0, 150.0, 28.0, 28.0, 28.0];

    /// A fixed state and reference: the arm at `q` with `error` added on joint 2 of the desired
    /// position.
    struct Point {
        q: [f64; 6],
        qd: [f64; 6],
        q_d: [f64; 6],
        qd_d: [f64; 6],
        qdd_d: [f64; 6],
    }

    fn point(error: f64) -> Point {
        let q = [0.3, -1.2, 1.4, -0.7, 1.1, 0.2];
        let mut q_d = q;
        q_d[1] += error;
        Point {
            q,
            qd: [0.1, -0.2, 0.3, 0.1, -0.1, 0.2],
            q_d,
            qd_d: [0.1, -0.2, 0.3, 0.1, -0.1, 0.2],
            qdd_d: [0.5, -0.3, 0.2, 0.1, 0.0, -0.1],
        }
    }

    /// Steps `supervisor` `steps` times at `p`, each command in the result.
    fn run(supervisor: &mut Supervisor<'_>, p: &Point, steps: usize) -> Vec<[f64; 6]> {
        let reference = Reference {
            q: &p.q_d,
            qd: &p.qd_d,
            qdd: &p.qdd_d,
        };
        (0..steps)
            .map(|_| {
                let mut tau = [0.0; 6];
                supervisor
                    .torque(&p.q, &p.qd, &reference, &mut tau)
                    .unwrap();
                supervisor.observe(&[0.0; 6], &tau).unwrap();
                tau
            })
            .collect()
    }

    fn supervisor<'a>(
        primary: &'a mut Scripted,
        fallback: [f64; 6],
        settings: &SupervisorSettings,
    ) -> Supervisor<'a> {
        Supervisor::new(
            primary,
            Box::new(Constant(fallback)),
            ur5(),
            gains(),
            DT,
            settings,
            Some(2000),
        )
    }

    #[test]
    fn the_effort_limits_are_the_urdfs() {
        let limits: Vec<f64> = ur5().bodies().iter().map(|b| b.limits.effort).collect();
        assert_eq!(limits, EFFORT);
    }

    /// The nominal command, plus a ramp of `rate` effort limits per second on joint 4 from step
    /// 5 on: 0.9 of the default slew limit.
    fn ramp_below(k: usize, nominal: &[f64], tau: &mut [f64]) {
        tau.copy_from_slice(nominal);
        let rate = 0.9 * SupervisorSettings::DEFAULT_SLEW_LIMIT;
        tau[3] += rate * EFFORT[3] * DT * k.saturating_sub(5) as f64;
    }

    /// As [`ramp_below`] at 1.1 of the slew limit.
    fn ramp_above(k: usize, nominal: &[f64], tau: &mut [f64]) {
        tau.copy_from_slice(nominal);
        let rate = 1.1 * SupervisorSettings::DEFAULT_SLEW_LIMIT;
        tau[3] += rate * EFFORT[3] * DT * k.saturating_sub(5) as f64;
    }

    #[test]
    fn a_command_faster_than_the_slew_limit_trips_it_and_one_slower_does_not() {
        let settings = SupervisorSettings {
            model_bound: f64::INFINITY,
            ..SupervisorSettings::default()
        };
        let mut slow = Scripted::new(ramp_below);
        let mut s = supervisor(&mut slow, [0.0; 6], &settings);
        run(&mut s, &point(0.0), 20);
        assert_eq!(s.supervision().trips, 0);
        let mut fast = Scripted::new(ramp_above);
        let mut s = supervisor(&mut fast, [0.0; 6], &settings);
        run(&mut s, &point(0.0), 20);
        let r = s.supervision();
        // the ramp starts at step 5: step 6 is the first that changes by more than the limit
        assert_eq!((r.trips, r.first_trip_step), (1, Some(6)));
        assert_eq!(r.bounds.joined(), "slew");
        // 1.1 × the limit: its rate, measured on the step before the trip
        assert!((r.peak_slew - 1.1 * SupervisorSettings::DEFAULT_SLEW_LIMIT).abs() < 1e-9);
    }

    /// The nominal command off by `0.99 ×` the default model bound on joint 2 from step 3 on.
    fn off_below(k: usize, nominal: &[f64], tau: &mut [f64]) {
        tau.copy_from_slice(nominal);
        if k >= 3 {
            tau[1] -= 0.99 * SupervisorSettings::DEFAULT_MODEL_BOUND * EFFORT[1];
        }
    }

    /// As [`off_below`] by `1.01 ×` the bound.
    fn off_above(k: usize, nominal: &[f64], tau: &mut [f64]) {
        tau.copy_from_slice(nominal);
        if k >= 3 {
            tau[1] -= 1.01 * SupervisorSettings::DEFAULT_MODEL_BOUND * EFFORT[1];
        }
    }

    #[test]
    fn a_command_beyond_the_model_bound_from_backstepping_trips_it() {
        // backstepping (the controllers crate's, paper eq. 14) is the nominal command
        let settings = SupervisorSettings {
            slew_limit: f64::INFINITY,
            ..SupervisorSettings::default()
        };
        let mut inside = Scripted::new(off_below);
        let mut s = supervisor(&mut inside, [0.0; 6], &settings);
        run(&mut s, &point(0.0), 10);
        let r = s.supervision();
        assert_eq!(r.trips, 0);
        assert!((r.peak_model - 0.99 * SupervisorSettings::DEFAULT_MODEL_BOUND).abs() < 1e-9);
        let mut outside = Scripted::new(off_above);
        let mut s = supervisor(&mut outside, [0.0; 6], &settings);
        run(&mut s, &point(0.0), 10);
        let r = s.supervision();
        assert_eq!((r.trips, r.first_trip_step), (1, Some(3)));
        assert_eq!(r.bounds.joined(), "model");
    }

    fn nominal(_: usize, nominal: &[f64], tau: &mut [f64]) {
        tau.copy_from_slice(nominal);
    }

    fn not_finite(k: usize, nominal: &[f64], tau: &mut [f64]) {
        tau.copy_from_slice(nominal);
        if k == 4 {
            tau[2] = f64::NAN;
        }
    }

    #[test]
    fn a_tracking_error_beyond_its_bound_trips_it() {
        let bound = SupervisorSettings::DEFAULT_TRACKING_BOUND;
        let settings = SupervisorSettings {
            slew_limit: f64::INFINITY,
            model_bound: f64::INFINITY,
            ..SupervisorSettings::default()
        };
        for (error, trips) in [(0.99 * bound, 0), (-0.99 * bound, 0), (-1.01 * bound, 1)] {
            let mut primary = Scripted::new(nominal);
            let mut s = supervisor(&mut primary, [0.0; 6], &settings);
            let p = point(error);
            run(&mut s, &p, 3);
            let r = s.supervision();
            assert_eq!(r.trips, trips, "{error}");
            assert_eq!(r.peak_tracking, (p.q_d[1] - p.q[1]).abs());
            if trips > 0 {
                assert_eq!(
                    (r.first_trip_step, r.bounds.joined()),
                    (Some(0), "tracking".into())
                );
            }
        }
    }

    #[test]
    fn a_command_that_is_not_finite_breaks_every_torque_bound() {
        let mut primary = Scripted::new(not_finite);
        let mut s = supervisor(&mut primary, [0.0; 6], &SupervisorSettings::default());
        let sent = run(&mut s, &point(0.0), 6);
        let r = s.supervision();
        assert_eq!((r.trips, r.first_trip_step), (1, Some(4)));
        assert_eq!(r.bounds.joined(), "slew+model");
        assert!(sent.iter().flatten().all(|t| t.is_finite()));
    }

    /// A fallback's command several slew steps from the nominal one at [`point`].
    const FAR: [f64; 6] = [140.0, -140.0, 120.0, 25.0, -25.0, 20.0];

    #[test]
    fn the_switch_moves_the_command_to_the_fallbacks_at_the_slew_limit() {
        let settings = SupervisorSettings::default();
        let step: Vec<f64> = EFFORT
            .iter()
            .map(|e| settings.slew_limit * e * DT)
            .collect();
        let fallback = FAR;
        let mut primary = Scripted::new(off_above);
        let mut s = supervisor(&mut primary, fallback, &settings);
        let sent = run(&mut s, &point(0.0), 200);
        assert_eq!(s.supervision().first_trip_step, Some(3));
        // up to the trip the primary's own command; then no step changes a joint by more than
        // the slew limit allows, and the command reaches the fallback's and stays there
        for k in 1..sent.len() {
            for j in 0..6 {
                let change = (sent[k][j] - sent[k - 1][j]).abs();
                assert!(
                    change <= step[j] * (1.0 + 1e-12),
                    "step {k} joint {j}: {change}"
                );
            }
        }
        let from = sent[2];
        let reached = (0..6)
            .map(|j| ((fallback[j] - from[j]).abs() / step[j]).ceil() as usize)
            .max()
            .unwrap();
        assert!(reached > 1, "the test needs a transfer of several steps");
        assert_eq!(sent[2 + reached], fallback);
        assert_ne!(sent[1 + reached], fallback);
        assert!(sent[2 + reached..].iter().all(|t| *t == fallback));
    }

    /// The nominal command, off by twice the model bound on its 4th command.
    fn off_once(k: usize, nominal: &[f64], tau: &mut [f64]) {
        tau.copy_from_slice(nominal);
        if k == 3 {
            tau[1] -= 2.0 * SupervisorSettings::DEFAULT_MODEL_BOUND * EFFORT[1];
        }
    }

    #[test]
    fn control_returns_after_the_hold_time_frozen_until_then() {
        let settings = SupervisorSettings::default();
        let hold = (settings.hold_time / DT).ceil() as usize;
        let mut primary = Scripted::new(off_once);
        let mut s = supervisor(&mut primary, FAR, &settings);
        let sent = run(&mut s, &point(0.0), hold + 400);
        let r = s.supervision();
        let log = s.take_log().unwrap();
        drop(s);
        assert_eq!((r.trips, r.first_trip_step), (1, Some(3)));
        // the fallback from the trip (step 3) through the hold time, which counts the steps
        // inside the bound in fallback: steps 4 to 3 + hold; the primary again after
        let back = 4 + hold;
        assert!(log[3..back].iter().all(|l| l.mode == Mode::Fallback));
        assert_eq!(log[back].mode, Mode::Returning);
        assert_eq!(primary.resumes, 1);
        // asked for 3 commands, its 4th refused, then asked again from `back` on; told the
        // outcome of the steps it commanded only
        assert_eq!(primary.torques, 4 + (sent.len() - back));
        let returned = log
            .iter()
            .position(|l| l.mode == Mode::Primary && l.trips == 1);
        let returned = returned.expect("control returns whole");
        assert_eq!(primary.observes, 3 + (sent.len() - back));
        assert_eq!(r.fallback_steps, returned - 3);
        assert!(
            returned > back + 1,
            "the test needs a return of several steps"
        );
        // back on its own command, the primary's nominal one (its script is over), moving
        // there no faster than the slew limit
        let last = sent.last().unwrap();
        assert_eq!(last.as_slice(), primary.nominal.as_slice());
        for k in back..=returned {
            for j in 0..6 {
                let change = (sent[k][j] - sent[k - 1][j]).abs();
                let step = settings.slew_limit * EFFORT[j] * DT;
                assert!(
                    change <= step * (1.0 + 1e-12),
                    "step {k} joint {j}: {change}"
                );
            }
        }
    }

    /// What a [`Recording`] fallback saw: every reference it got, and its restarts.
    #[derive(Default)]
    struct Seen {
        references: Vec<[[f64; 6]; 3]>,
        resumes: usize,
    }

    /// A fallback that commands no torque and records what it sees in a shared [`Seen`].
    struct Recording(std::sync::Arc<std::sync::Mutex<Seen>>);

    impl Controller for Recording {
        fn nq(&self) -> usize {
            6
        }

        fn torque(
            &mut self,
            _: &[f64],
            _: &[f64],
            reference: &Reference<'_>,
            tau: &mut [f64],
        ) -> Result<(), ControllerError> {
            let row = |x: &[f64]| <[f64; 6]>::try_from(x).unwrap();
            self.0.lock().unwrap().references.push([
                row(reference.q),
                row(reference.qd),
                row(reference.qdd),
            ]);
            tau.fill(0.0);
            Ok(())
        }

        fn telemetry(&self) -> Telemetry<'_> {
            Telemetry::reference_only(&[])
        }

        fn resume(&mut self) {
            self.0.lock().unwrap().resumes += 1;
        }
    }

    /// Steps a supervisor of `primary` with a [`Recording`] fallback at `p`, `steps` times;
    /// what it did and what the fallback saw.
    fn recorded(
        primary: &mut Scripted,
        p: &Point,
        settings: &SupervisorSettings,
        steps: usize,
    ) -> (Supervision, Seen) {
        let seen = std::sync::Arc::new(std::sync::Mutex::new(Seen::default()));
        let fallback = Box::new(Recording(seen.clone()));
        let mut s = Supervisor::new(primary, fallback, ur5(), gains(), DT, settings, None);
        run(&mut s, p, steps);
        let record = s.supervision();
        drop(s);
        let seen = std::mem::take(&mut *seen.lock().unwrap());
        (record, seen)
    }

    #[test]
    fn the_fallback_starts_from_the_arms_state_and_joins_the_trajectory() {
        // the arm 0.3 rad off on joint 2 and 0.4 rad/s off on joint 5: the tracking bound trips
        // at once
        let mut p = point(0.3);
        p.qd[4] += 0.4;
        let settings = SupervisorSettings {
            tracking_bound: 0.25,
            return_bound: 0.01,
            ..SupervisorSettings::default()
        };
        let mut primary = Scripted::new(nominal);
        let steps = 800;
        let (
            record,
            Seen {
                references,
                resumes,
            },
        ) = recorded(&mut primary, &p, &settings, steps);
        assert_eq!((record.trips, record.first_trip_step), (1, Some(0)));
        assert_eq!(resumes, 1, "the fallback restarts at the trip");
        // at the trip the fallback's reference is the arm's state, position and velocity
        let [q0, qd0, _] = references[0];
        for j in 0..6 {
            assert!((q0[j] - p.q[j]).abs() < 1e-12, "joint {j}");
            assert!((qd0[j] - p.qd[j]).abs() < 1e-12, "joint {j}");
        }
        // the offset's velocity and acceleration are its position's time derivatives: central
        // differences of the recorded positions (the trajectory here holds still)
        let tau = settings.recovery_time;
        for k in 1..references.len() - 1 {
            for j in 0..6 {
                let offset =
                    |k: usize, i: usize| references[k][i][j] - [p.q_d, p.qd_d, p.qdd_d][i][j];
                let velocity = (offset(k + 1, 0) - offset(k - 1, 0)) / (2.0 * DT);
                let acceleration = (offset(k + 1, 1) - offset(k - 1, 1)) / (2.0 * DT);
                let scale = 0.4 / tau;
                assert!((velocity - offset(k, 1)).abs() < 2e-3 * scale, "{k} {j}");
                assert!(
                    (acceleration - offset(k, 2)).abs() < 2e-3 * scale / tau,
                    "{k} {j}"
                );
            }
        }
        // after many time constants the reference is the trajectory's
        let [q_end, qd_end, _] = references[steps - 1];
        let t = (steps - 1) as f64 * DT;
        assert!(t > 12.0 * tau);
        for j in 0..6 {
            assert!((q_end[j] - p.q_d[j]).abs() < 1e-2, "joint {j}");
            assert!((qd_end[j] - p.qd_d[j]).abs() < 1e-2, "joint {j}");
        }
    }

    #[test]
    fn control_returns_only_inside_the_return_bound() {
        // a constant error between the return bound and the tracking bound after one trip of the
        // model bound: the fallback keeps the arm
        let settings = SupervisorSettings::default();
        let between = 0.5 * (settings.return_bound + settings.tracking_bound);
        let mut primary = Scripted::new(off_once);
        let hold = (settings.hold_time / DT).ceil() as usize;
        let (record, _) = recorded(&mut primary, &point(between), &settings, 3 * hold);
        assert_eq!(record.trips, 1);
        assert_eq!(primary.resumes, 0);
        assert_eq!(record.fallback_steps, 3 * hold - 3);
        // inside the return bound it returns after the hold time
        let inside = 0.9 * settings.return_bound;
        let mut primary = Scripted::new(off_once);
        let (record, _) = recorded(&mut primary, &point(inside), &settings, 3 * hold);
        assert_eq!(record.trips, 1);
        assert_eq!(primary.resumes, 1);
    }

    #[test]
    fn settings_out_of_range_are_refused_by_name() {
        type Edit = fn(&mut SupervisorSettings);
        let bad: [(Edit, &str); 7] = [
            (|s| s.return_bound = 0.6, "supervisor.return_bound"),
            (|s| s.recovery_time = 0.0, "supervisor.recovery_time"),
            (|s| s.slew_limit = f64::NAN, "supervisor.slew_limit"),
            (|s| s.hold_time = -1.0, "supervisor.hold_time"),
            (
                |s| s.fallback = ControllerKind::Learned,
                "supervisor.fallback",
            ),
            (
                |s| s.fallback = ControllerKind::OffsetOnly,
                "supervisor.fallback",
            ),
            (|s| s.return_bound = 0.0, "supervisor.return_bound"),
        ];
        for (set, name) in bad {
            let mut settings = SupervisorSettings::default();
            set(&mut settings);
            match settings.validate() {
                Err(HarnessError::InvalidSupervisor { name: got, .. }) => assert_eq!(got, name),
                other => panic!("{name}: {other:?}"),
            }
        }
        assert!(SupervisorSettings::default().validate().is_ok());
    }

    #[test]
    fn a_table_over_the_settings_names_a_wrong_key_and_a_wrong_value() {
        let table = |text: &str| text.parse::<toml::Table>().unwrap();
        let defaults = SupervisorSettings::default();
        let named = |text: &str| match defaults.over_table(&table(text)) {
            Err(HarnessError::InvalidSupervisor { name, .. }) => name,
            other => panic!("{text}: {other:?}"),
        };
        assert_eq!(named("slew = 3.0"), "supervisor.slew");
        assert_eq!(
            named("tracking_bound = 'fast'"),
            "supervisor.tracking_bound"
        );
        assert_eq!(named("fallback = 'nonesuch'"), "supervisor.fallback");
        // a table within range layers over the settings, the rest kept
        let over = defaults
            .over_table(&table("fallback = 'pid'\nhold_time = 0.5"))
            .unwrap();
        assert_eq!(
            over,
            SupervisorSettings {
                fallback: ControllerKind::Pid,
                hold_time: 0.5,
                ..defaults.clone()
            }
        );
        // the command line's form is the same table
        assert_eq!(
            SupervisorRequest::parse("fallback=pid, hold_time=0.5").unwrap(),
            SupervisorRequest::On(table("fallback = 'pid'\nhold_time = 0.5"))
        );
        assert_eq!(
            SupervisorRequest::parse(" off ").unwrap(),
            SupervisorRequest::Off
        );
        assert_eq!(
            SupervisorRequest::parse("pid").unwrap(),
            SupervisorRequest::On(table("fallback = 'pid'"))
        );
        assert!(SupervisorRequest::parse("fallback=pid,hold_time").is_err());
    }

    #[test]
    fn a_trip_on_the_first_step_sends_the_fallbacks_command_at_once() {
        // nothing was sent before: no transfer to slew from
        let settings = SupervisorSettings::default();
        let mut primary = Scripted::new(nominal);
        let mut s = supervisor(&mut primary, FAR, &settings);
        // the supervisor is a controller of the wrapped one's joints
        assert_eq!(s.nq(), 6);
        let sent = run(&mut s, &point(-1.01 * settings.tracking_bound), 2);
        assert_eq!(s.supervision().first_trip_step, Some(0));
        assert_eq!(sent[0], FAR);
    }

    #[test]
    fn the_bounds_read_back_by_name_and_an_unknown_one_is_refused() {
        let mut bounds = Bounds::default();
        bounds.insert(Bound::Slew);
        bounds.insert(Bound::Tracking);
        let text = serde_json::to_string(&bounds).unwrap();
        assert_eq!(text, r#"["slew","tracking"]"#);
        assert_eq!(serde_json::from_str::<Bounds>(&text).unwrap(), bounds);
        assert_eq!(
            serde_json::from_str::<Bounds>("[]").unwrap(),
            Bounds::default()
        );
        let err = serde_json::from_str::<Bounds>(r#"["slew","jerk"]"#).unwrap_err();
        assert!(err.to_string().contains("unknown bound `jerk`"), "{err}");
        // each bound alone is the one it contains
        for bound in Bound::ALL {
            let mut one = Bounds::default();
            one.insert(bound);
            let others: Vec<Bound> = Bound::ALL.into_iter().filter(|b| *b != bound).collect();
            assert!(one.contains(bound) && others.iter().all(|b| !one.contains(*b)));
        }
    }

    #[test]
    fn a_request_layers_over_a_presets_settings_and_off_wins() {
        let table = |text: &str| text.parse::<toml::Table>().unwrap();
        let preset = table("fallback = 'pid'");
        let resolve = SupervisorRequest::resolve;
        assert_eq!(resolve(None, None).unwrap(), None);
        assert_eq!(
            resolve(Some(&SupervisorRequest::On(toml::Table::new())), None).unwrap(),
            Some(SupervisorSettings::default())
        );
        let pid = SupervisorSettings {
            fallback: ControllerKind::Pid,
            ..SupervisorSettings::default()
        };
        assert_eq!(resolve(None, Some(&preset)).unwrap(), Some(pid.clone()));
        let mine = SupervisorRequest::On(table("hold_time = 0.5"));
        assert_eq!(
            resolve(Some(&mine), Some(&preset)).unwrap(),
            Some(SupervisorSettings {
                hold_time: 0.5,
                ..pid
            })
        );
        assert_eq!(
            resolve(Some(&SupervisorRequest::Off), Some(&preset)).unwrap(),
            None
        );
    }
}
