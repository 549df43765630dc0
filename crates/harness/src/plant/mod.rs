//! The plant door: the closed loop steps a [`TorquePlant`], whatever simulates it. The Rapier
//! plant ([`sim::Plant`]) is the default; another engine comes through a [`CustomPlant`]: a
//! factory that builds, for each run, an engine ([`sim::Engine`]) from the run's
//! [`PlantContext`], which [`sim::EnginePlant`] wraps in the Rapier plant's checks. Either way
//! the plant is built for the run from the same inputs: the case's friction,
//! damping and friction model, and a realism profile's plant effects ([`plant_error`]: the
//! inertia draws, armature, Coulomb and viscous friction and Stribeck rise), so every engine meets the
//! same arm. The payload events, the effort clamp and saturation count, the sensors and drives
//! of a profile and the logs sit outside the door and work unchanged.

pub mod plant_error;

use std::fmt;
use std::sync::Arc;

use dynamics::{FrictionModel, Model, Payload};
use rand_chacha::ChaCha8Rng;
use sim::{EnginePlant, Plant, PlantConfig, SimError, State, Stribeck};

use crate::error::HarnessError;
use crate::realism::Realism;
use crate::recipe::case_spec::NamedCase;

pub use plant_error::PlantError;

/// What the closed loop needs of a plant: reset it, give it a payload, step it with a torque
/// command (clamped to the effort limits by the plant), and read its state.
pub trait TorquePlant: Send + Sync + fmt::Debug {
    /// Puts the arm at `(q, qd)`, time and steps at zero.
    fn reset(&mut self, q: &[f64], qd: &[f64]) -> Result<(), SimError>;
    /// The payload at the tool frame from the next step on.
    fn set_payload(&mut self, payload: &Payload) -> Result<(), SimError>;
    /// One control step with the command `tau`.
    fn step(&mut self, tau: &[f64]) -> Result<(), SimError>;
    /// The state after the latest step or reset.
    fn state(&self) -> &State;
    /// The payload carried now.
    fn payload(&self) -> &Payload;
}

impl TorquePlant for Plant {
    fn reset(&mut self, q: &[f64], qd: &[f64]) -> Result<(), SimError> {
        Plant::reset(self, q, qd).map(drop)
    }

    fn set_payload(&mut self, payload: &Payload) -> Result<(), SimError> {
        Plant::set_payload(self, payload)
    }

    fn step(&mut self, tau: &[f64]) -> Result<(), SimError> {
        Plant::step(self, tau).map(drop)
    }

    fn state(&self) -> &State {
        Plant::state(self)
    }

    fn payload(&self) -> &Payload {
        Plant::payload(self)
    }
}

impl TorquePlant for EnginePlant {
    fn reset(&mut self, q: &[f64], qd: &[f64]) -> Result<(), SimError> {
        EnginePlant::reset(self, q, qd).map(drop)
    }

    fn set_payload(&mut self, payload: &Payload) -> Result<(), SimError> {
        EnginePlant::set_payload(self, payload)
    }

    fn step(&mut self, tau: &[f64]) -> Result<(), SimError> {
        EnginePlant::step(self, tau).map(drop)
    }

    fn state(&self) -> &State {
        EnginePlant::state(self)
    }

    fn payload(&self) -> &Payload {
        EnginePlant::payload(self)
    }
}

/// Which plant the runs meet.
#[derive(Clone, Default)]
pub enum PlantChoice {
    /// The Rapier plant, [`sim::Plant`].
    #[default]
    Rapier,
    /// An engine you bring.
    Custom(CustomPlant),
}

impl PlantChoice {
    /// `rapier`, or the custom plant's name.
    pub fn name(&self) -> &str {
        match self {
            PlantChoice::Rapier => "rapier",
            PlantChoice::Custom(custom) => &custom.name,
        }
    }

    /// Whether it is the Rapier plant.
    pub fn is_rapier(&self) -> bool {
        matches!(self, PlantChoice::Rapier)
    }
}

impl fmt::Debug for PlantChoice {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "PlantChoice({})", self.name())
    }
}

impl PartialEq for PlantChoice {
    /// Plants are the same when their names are.
    fn eq(&self, other: &PlantChoice) -> bool {
        self.name() == other.name()
    }
}

/// Builds a custom plant's engine for one run; an error stops the benchmark (it would fail every
/// run alike: an effect the engine cannot apply, an option it does not know).
pub type PlantFactory =
    Arc<dyn Fn(&PlantContext<'_>) -> Result<Box<dyn sim::Engine>, HarnessError> + Send + Sync>;

/// An engine you bring: its name (in tables and logs) and its factory.
#[derive(Clone)]
pub struct CustomPlant {
    /// Its name (`pybullet`).
    pub name: String,
    /// What builds its engine for each run.
    pub factory: PlantFactory,
}

/// What a custom plant's factory is given for one run: the arm the Rapier plant would be built
/// as.
#[derive(Debug, Clone, Copy)]
pub struct PlantContext<'a> {
    /// The plant's model: the robot's bodies as the realism profile draws them (the URDF's on
    /// the ideal arm), its armature, no payload.
    pub model: &'a Model,
    /// The robot's URDF text, where the closed loop was built from a robot file.
    pub urdf: Option<&'a str>,
    /// The control period (s) and the plant's substeps in it.
    pub dt: f64,
    /// Substeps per control period.
    pub substeps: usize,
    /// Friction per joint (N·m or N): Coulomb, or the threshold of the paper's rule; the
    /// profile's Coulomb friction included.
    pub friction: &'a [f64],
    /// How the friction values act.
    pub friction_model: FrictionModel,
    /// Viscous damping per joint (N·m·s/rad or N·s/m), the profile's viscous friction included.
    pub damping: &'a [f64],
    /// The Stribeck rise of each joint's friction bound, if the profile gives one.
    pub stribeck: Option<&'a [Stribeck]>,
    /// The run's case.
    pub case: &'a NamedCase,
    /// The benchmark's master seed.
    pub seed: u64,
    /// The trajectory index within the case.
    pub trajectory: u64,
}

/// Everything a run's plant is built from.
pub(crate) struct PlantInputs<'a> {
    /// The robot's model (no payload), which the profile perturbs.
    pub model: &'a Model,
    /// The robot's URDF, for another engine.
    pub urdf: Option<&'a str>,
    pub case: &'a NamedCase,
    pub dt: f64,
    pub substeps: usize,
    pub realism: &'a Realism,
    /// The trajectory's plant-error stream (the same for every controller).
    pub plant_error_rng: ChaCha8Rng,
    pub seed: u64,
    pub trajectory: u64,
}

/// The plant of one run under `choice`: the case's friction and damping, with the realism
/// profile's Coulomb and viscous friction added, on the model the profile draws, a Stribeck
/// rise if it gives one; Rapier's plant or the custom engine's.
pub(crate) fn build(
    choice: &PlantChoice,
    mut inputs: PlantInputs<'_>,
) -> Result<Box<dyn TorquePlant>, HarnessError> {
    let (model, realism, case) = (inputs.model, inputs.realism, &inputs.case.case);
    let nq = model.nq();
    let nominal = realism.plant.per_joint(model.name(), &realism.name, nq)?;
    let drawn = realism
        .plant
        .draw(model, &nominal, &mut inputs.plant_error_rng)?;
    let (plant_model, joints) = (drawn.model, drawn.joints);
    let mut damping = case.damping_of(nq)?;
    if joints.viscous.iter().any(|&b| b > 0.0) {
        for (d, b) in damping.iter_mut().zip(&joints.viscous) {
            *d += b;
        }
    }
    let mut friction = case.friction_of(nq)?;
    if joints.coulomb.iter().any(|&f| f > 0.0) {
        for (f, c) in friction.iter_mut().zip(&joints.coulomb) {
            *f += c;
        }
    }
    let stribeck = joints
        .stribeck
        .iter()
        .any(|s| s.static_excess > 0.0)
        .then_some(joints.stribeck);
    Ok(match choice {
        PlantChoice::Rapier => Box::new(Plant::new(
            &plant_model,
            PlantConfig {
                dt: inputs.dt,
                substeps: inputs.substeps,
                friction: Some(friction),
                friction_model: case.friction_model,
                damping: Some(damping),
                stribeck,
                ..PlantConfig::default()
            },
        )?),
        PlantChoice::Custom(custom) => {
            let context = PlantContext {
                model: &plant_model,
                urdf: inputs.urdf,
                dt: inputs.dt,
                substeps: inputs.substeps,
                friction: &friction,
                friction_model: case.friction_model,
                damping: &damping,
                stribeck: stribeck.as_deref(),
                case: inputs.case,
                seed: inputs.seed,
                trajectory: inputs.trajectory,
            };
            let engine = (custom.factory)(&context)?;
            Box::new(EnginePlant::new(
                &plant_model,
                inputs.dt,
                PlantConfig::default().speed_guard,
                engine,
            )?)
        }
    })
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use std::sync::Mutex;

    use super::*;
    use crate::recipe::joint_values::JointValues;
    use crate::seed::{self, Stream};

    /// What a custom engine's factory was given for one run: friction, damping, Stribeck
    /// excess and armature per joint.
    type Seen = (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>);

    /// The arm a plant of `realism` is built as on case 4 (friction and damping) for
    /// trajectory `trajectory`, as the plant door hands it to any engine.
    fn seen(realism: &Realism, trajectory: u64) -> Seen {
        let assets = crate::recipe::assets::Assets::locate(None).unwrap();
        let robot = assets.robot(&crate::RobotSpec::default()).unwrap();
        let case = assets.case_on(&crate::CaseSpec::Number(4), &robot).unwrap();
        let record = Arc::new(Mutex::new(None));
        let sink = Arc::clone(&record);
        let choice = PlantChoice::Custom(CustomPlant {
            name: "probe".to_owned(),
            factory: Arc::new(move |c: &PlantContext<'_>| {
                let excess = c.stribeck.map_or_else(
                    || vec![0.0; 6],
                    |s| s.iter().map(|s| s.static_excess).collect(),
                );
                *sink.lock().unwrap() = Some((
                    c.friction.to_vec(),
                    c.damping.to_vec(),
                    excess,
                    c.model.armature().to_vec(),
                ));
                Err(HarnessError::InvalidParameter {
                    name: "probe".to_owned(),
                    message: "seen".to_owned(),
                })
            }),
        });
        let inputs = PlantInputs {
            model: &robot.model,
            urdf: None,
            case: &case,
            dt: 0.002,
            substeps: 1,
            realism,
            plant_error_rng: seed::rng(0, Stream::PlantError, &[case.id, trajectory]),
            seed: 0,
            trajectory,
        };
        assert!(build(&choice, inputs).is_err());
        record.lock().unwrap().take().unwrap()
    }

    fn profile(armature_spread: f64, friction_drift: f64) -> Realism {
        Realism {
            plant: PlantError {
                armature: JointValues::PerJoint(vec![0.6, 0.6, 0.6, 0.1, 0.1, 0.1]),
                armature_spread,
                coulomb: JointValues::PerJoint(vec![5.0, 5.0, 4.0, 1.5, 1.5, 1.0]),
                viscous: JointValues::PerJoint(vec![4.0, 10.0, 3.0, 3.0, 1.0, 2.0]),
                stribeck_static: JointValues::All(0.5),
                stribeck_velocity: JointValues::All(0.02),
                friction_drift,
                ..PlantError::default()
            },
            ..Realism::ideal()
        }
    }

    #[test]
    fn the_profiles_coulomb_friction_adds_to_the_cases() {
        let ideal = seen(&Realism::ideal(), 0);
        // case 4: 0.173 N·m of Coulomb friction and 0.5 N·m·s/rad of damping, times the
        // UR5's joint scale
        assert!(ideal.0.iter().all(|&f| f > 0.0) && ideal.1.iter().all(|&d| d > 0.0));
        let p = profile(0.0, 0.0);
        let (friction, damping, excess, armature) = seen(&p, 0);
        let nominal = p.plant.per_joint("ur5", "p", 6).unwrap();
        for j in 0..6 {
            assert_eq!(friction[j], ideal.0[j] + nominal.coulomb[j], "joint {j}");
            assert_eq!(damping[j], ideal.1[j] + nominal.viscous[j], "joint {j}");
            assert_eq!(excess[j], 0.5);
            assert_eq!(armature[j], nominal.armature[j]);
        }
    }

    #[test]
    fn friction_drifts_and_armature_spreads_per_run_around_their_nominal_values() {
        let (d, sigma) = (0.35, 0.1);
        let p = profile(sigma, d);
        let nominal = p.plant.per_joint("ur5", "p", 6).unwrap();
        let ideal = seen(&Realism::ideal(), 0);
        let (mut factors, mut log_ratios) = (Vec::new(), Vec::new());
        for trajectory in 0..300 {
            let (friction, damping, excess, armature) = seen(&p, trajectory);
            assert_eq!(
                seen(&p, trajectory).0,
                friction,
                "the same draw for every controller"
            );
            for j in 0..6 {
                // one factor a joint on its Coulomb, viscous and Stribeck friction alike
                let factor = (friction[j] - ideal.0[j]) / nominal.coulomb[j];
                assert!((1.0 - d..=1.0 + d).contains(&factor), "{factor}");
                let viscous = (damping[j] - ideal.1[j]) / nominal.viscous[j];
                assert!(
                    (viscous - factor).abs() < 1e-9 && (excess[j] / 0.5 - factor).abs() < 1e-12
                );
                factors.push(factor);
                log_ratios.push((armature[j] / nominal.armature[j]).ln());
            }
        }
        let n = factors.len() as f64;
        let moments = |x: &[f64]| {
            let mean = x.iter().sum::<f64>() / n;
            (
                mean,
                x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0),
            )
        };
        // uniform on [1 − d, 1 + d]: mean 1, variance d²/3; log-normal armature: σ
        let (mean, var) = moments(&factors);
        let uniform_var = d * d / 3.0;
        assert!(
            (mean - 1.0).abs() < 4.5 * (uniform_var / n).sqrt(),
            "mean {mean}"
        );
        // the variance's standard error, from the uniform's fourth moment d⁴/5
        let uniform_var_se = d * d * ((1.0 / 5.0 - 1.0 / 9.0) / n).sqrt();
        assert!(
            (var - uniform_var).abs() < 4.5 * uniform_var_se,
            "variance {var}"
        );
        let (mean, var) = moments(&log_ratios);
        assert!(mean.abs() < 4.5 * sigma / n.sqrt(), "mean {mean}");
        let var_se = sigma * sigma * (2.0 / (n - 1.0)).sqrt();
        assert!((var - sigma * sigma).abs() < 4.5 * var_se, "variance {var}");
    }
}
