//! One trajectory of a case on the plant, stepped by whoever holds the controller: the
//! harness's own loop ([`crate::closed_loop::ClosedLoop::run_trajectory`]) and the Gymnasium environment alike,
//! so both apply the case's payload schedule, sample the desired motion and score the tool
//! error the same way.

use controllers::{Quintic, Reference};
use dynamics::{Data, Model};

use crate::closed_loop::metrics::{TrackingAccumulator, TrackingMetrics};
use crate::error::HarnessError;
use crate::plant::{self, PlantChoice, PlantInputs, TorquePlant};
use crate::realism::{Actuators, Realism, RealismSeeds, Sensors};
use crate::recipe::case::Case;
use crate::recipe::case_spec::NamedCase;
use crate::seed::Stream;

/// What the controllers read after a step: the sensors' readings and the torque the drives
/// report, each of length `nq`. With exact sensors and drives, the plant's state itself.
#[derive(Debug, Clone, Copy)]
pub struct Measured<'a> {
    /// Measured joint positions (rad or m).
    pub q: &'a [f64],
    /// Measured joint velocities (rad/s or m/s).
    pub qd: &'a [f64],
    /// The acceleration estimated from the measured velocities over the last step (rad/s² or
    /// m/s²); zero before the first step.
    pub qdd: &'a [f64],
    /// The torque the drives report for the last step (N·m or N); zero before the first step.
    pub tau_applied: &'a [f64],
}

/// The arm an episode's plant is built as: the realism profile, the plant's engine and the
/// robot's URDF (which another engine loads).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Arm<'a> {
    pub realism: &'a Realism,
    pub plant: &'a PlantChoice,
    pub urdf: Option<&'a str>,
}

/// A plant under a case's conditions, started at rest on a trajectory's start, or on the
/// desired state of a later step ([`Episode::over`]).
///
/// Step `k` (0-based) applies the payload event that takes effect at `k`, integrates the torque
/// over one control period and then samples the desired motion at the new time `(k+1)·dt`, so
/// that [`Episode::state`] and [`Episode::reference`] always describe the same instant.
#[derive(Debug)]
pub struct Episode {
    model: Model,
    fk: Data,
    plant: Box<dyn TorquePlant>,
    case: Case,
    trajectory: Quintic,
    /// The steps this episode runs: `first..end` of the trajectory's.
    first_step: usize,
    end_step: usize,
    steps_taken: usize,
    q_d: Vec<f64>,
    qd_d: Vec<f64>,
    qdd_d: Vec<f64>,
    p_desired: [f64; 3],
    metrics: TrackingAccumulator,
    /// The sensors, unless they are exact.
    sensors: Option<Sensors>,
    /// The drives, unless they are exact.
    actuators: Option<Actuators>,
}

impl Episode {
    /// The plant for `case` on `model`, with `substeps` per control period of `trajectory`,
    /// over all of its steps.
    pub fn new(
        model: &Model,
        case: &Case,
        trajectory: Quintic,
        substeps: usize,
    ) -> Result<Episode, HarnessError> {
        let steps = 0..trajectory.steps();
        Episode::over(model, case, trajectory, substeps, steps)
    }

    /// As [`Episode::new`], but over `steps` of the trajectory only: the plant starts on the
    /// desired state `(q_d, qd_d)` at step `steps.start` (at rest on the start for step 0), with
    /// the payload the case gives that step, and the episode finishes after step
    /// `steps.end − 1`. A window of a long quintic visits the states the whole quintic does
    /// there in a fraction of the simulated steps, which is what a data collection needs.
    /// A payload event of the case at or past the trajectory's last step is refused
    /// ([`HarnessError::EventAfterRun`]): it would never take effect.
    pub fn over(
        model: &Model,
        case: &Case,
        trajectory: Quintic,
        substeps: usize,
        steps: std::ops::Range<usize>,
    ) -> Result<Episode, HarnessError> {
        let named = NamedCase::new(case.clone(), "inline".to_owned());
        let arm = Arm {
            realism: &Realism::ideal(),
            plant: &PlantChoice::Rapier,
            urdf: None,
        };
        Episode::on_arm(
            model,
            &named,
            trajectory,
            substeps,
            steps,
            arm,
            RealismSeeds::default(),
        )
    }

    /// As [`Episode::over`], on the arm `realism` describes: the plant built from a perturbed
    /// copy of `model`, the readings through its sensors, the commands through its drives, each
    /// drawn from `draws` (the trajectory's streams, the same for every controller).
    pub(crate) fn on_arm(
        model: &Model,
        named: &NamedCase,
        trajectory: Quintic,
        substeps: usize,
        steps: std::ops::Range<usize>,
        arm: Arm<'_>,
        draws: RealismSeeds,
    ) -> Result<Episode, HarnessError> {
        let (case, realism) = (&named.case, arm.realism);
        if steps.is_empty() || steps.end > trajectory.steps() {
            return Err(HarnessError::InvalidWindow {
                first: steps.start,
                end: steps.end,
                steps: trajectory.steps(),
            });
        }
        if let Some(event) = case.events.iter().find(|e| e.step >= trajectory.steps()) {
            return Err(HarnessError::EventAfterRun {
                step: event.step,
                steps: trajectory.steps(),
            });
        }
        let nq = model.nq();
        let dt = trajectory.dt();
        let mut plant = plant::build(
            arm.plant,
            PlantInputs {
                model,
                urdf: arm.urdf,
                case: named,
                dt,
                substeps,
                realism,
                plant_error_rng: draws.rng(Stream::PlantError),
                seed: draws.seed,
                trajectory: draws.trajectory,
            },
        )?;
        let sensors = (!realism.sensors.is_exact())
            .then(|| Sensors::new(&realism.sensors, model, dt, draws.rng(Stream::Sensing)));
        let actuators = if realism.actuators.is_exact() {
            None
        } else {
            let joints = realism
                .actuators
                .per_joint(model.name(), &realism.name, nq)?;
            Some(Actuators::new(
                &realism.actuators,
                joints,
                model,
                dt,
                draws.rng(Stream::Actuation),
            ))
        };
        plant.set_payload(&case.payload_at(steps.start).to_payload())?;
        let mut episode = Episode {
            fk: Data::new(model),
            model: model.clone(),
            plant,
            case: case.clone(),
            trajectory,
            first_step: steps.start,
            end_step: steps.end,
            steps_taken: steps.start,
            q_d: vec![0.0; nq],
            qd_d: vec![0.0; nq],
            qdd_d: vec![0.0; nq],
            p_desired: [0.0; 3],
            metrics: TrackingAccumulator::new(nq),
            sensors,
            actuators,
        };
        episode.sample_reference(episode.trajectory.time_of_step(steps.start))?;
        // at step 0 the quintic's velocity is ±0.0 (its distance times 0); the plant starts at
        // +0.0, a true rest, since the sign of a zero reaches the Coulomb friction's sign
        if steps.start == 0 {
            episode
                .plant
                .reset(episode.trajectory.start(), &vec![0.0; nq])?;
        } else {
            episode.plant.reset(&episode.q_d, &episode.qd_d)?;
        }
        if let Some(sensors) = episode.sensors.as_mut() {
            sensors.start(episode.plant.state());
        }
        Ok(episode)
    }

    /// The plant's state now.
    pub fn state(&self) -> &sim::State {
        self.plant.state()
    }

    /// What the controllers read now: the sensors' readings and the drives' reported torque
    /// (the plant's true state where they are exact).
    pub fn measured(&self) -> Measured<'_> {
        let state = self.plant.state();
        let (q, qd, qdd) = match &self.sensors {
            Some(s) => (s.q.as_slice(), s.qd.as_slice(), s.qdd.as_slice()),
            None => (
                state.q.as_slice(),
                state.qd.as_slice(),
                state.qdd.as_slice(),
            ),
        };
        let tau_applied = match &self.actuators {
            Some(a) => a.reported.as_slice(),
            None => state.tau_applied.as_slice(),
        };
        Measured {
            q,
            qd,
            qdd,
            tau_applied,
        }
    }

    /// The desired motion at the time of [`Episode::state`].
    pub fn reference(&self) -> Reference<'_> {
        Reference {
            q: &self.q_d,
            qd: &self.qd_d,
            qdd: &self.qdd_d,
        }
    }

    /// `FK(q_d)`: the desired tool position in the world (m).
    pub fn p_desired(&self) -> &[f64; 3] {
        &self.p_desired
    }

    /// The plant's tool position in the world (m).
    pub fn p_actual(&self) -> [f64; 3] {
        self.plant.state().world_from_tool.translation.vector.into()
    }

    /// The payload mass the plant carries now (kg).
    pub fn payload_mass(&self) -> f64 {
        self.plant.payload().mass
    }

    /// The index of the next control step: the steps taken, counted from the trajectory's
    /// first (an episode [`over`](Episode::over) a later window starts there).
    pub fn steps_taken(&self) -> usize {
        self.steps_taken
    }

    /// Whether the episode's last step has been taken.
    pub fn is_finished(&self) -> bool {
        self.steps_taken >= self.end_step
    }

    /// The trajectory.
    pub fn trajectory(&self) -> &Quintic {
        &self.trajectory
    }

    /// The case.
    pub fn case(&self) -> &Case {
        &self.case
    }

    /// The Table III metrics over the steps taken.
    pub fn metrics(&self) -> TrackingMetrics {
        self.metrics.finish()
    }

    /// One control step with torque command `tau` (N·m): through the drives (delayed, lagged,
    /// perturbed, where they are not exact), clamped to the effort limits by the plant, and read
    /// back by the sensors.
    pub fn step(&mut self, tau: &[f64]) -> Result<(), HarnessError> {
        let k = self.steps_taken;
        if self.is_finished() {
            return Err(HarnessError::EpisodeFinished {
                steps: self.end_step,
            });
        }
        if k > self.first_step
            && let Some(event) = self.case.event_at(k)
        {
            self.plant.set_payload(&event.payload.to_payload())?;
        }
        match self.actuators.as_mut() {
            Some(drives) => {
                drives.drive(tau, self.plant.state().q.as_slice());
                self.plant.step(&drives.output)?;
                drives.report();
            }
            None => {
                self.plant.step(tau)?;
            }
        }
        if let Some(sensors) = self.sensors.as_mut() {
            sensors.measure(self.plant.state());
        }
        self.steps_taken = k + 1;
        self.sample_reference(self.trajectory.time_of_step(k + 1))?;
        let p_actual = self.p_actual();
        self.metrics.push(
            &self.p_desired,
            &p_actual,
            &self.q_d,
            self.plant.state().q.as_slice(),
        );
        Ok(())
    }

    fn sample_reference(&mut self, t: f64) -> Result<(), HarnessError> {
        self.trajectory
            .sample(t, &mut self.q_d, &mut self.qd_d, &mut self.qdd_d)?;
        dynamics::forward_kinematics(&self.model, &mut self.fk, &self.q_d)?;
        self.p_desired = self.fk.world_from_tool.translation.vector.into();
        Ok(())
    }
}
