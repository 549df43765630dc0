//! One trajectory of a case on the plant, stepped by whoever holds the controller: the
//! harness's own loop ([`crate::Harness::run_trajectory`]) and the Gymnasium environment alike,
//! so both apply the case's payload schedule, sample the desired motion and score the tool
//! error the same way.

use controllers::{Case, Quintic, Reference, TrackingAccumulator, TrackingMetrics};
use dynamics::{Data, Model};
use sim::{Plant, PlantConfig};

use crate::HarnessError;

/// A plant under a case's conditions, started at rest on a trajectory's start.
///
/// Step `k` (0-based) applies the payload event that takes effect at `k`, integrates the torque
/// over one control period and then samples the desired motion at the new time `(k+1)·dt`, so
/// that [`Episode::state`] and [`Episode::reference`] always describe the same instant.
#[derive(Debug)]
pub struct Episode {
    model: Model,
    fk: Data,
    plant: Plant,
    case: Case,
    trajectory: Quintic,
    steps_taken: usize,
    q_d: Vec<f64>,
    qd_d: Vec<f64>,
    qdd_d: Vec<f64>,
    p_desired: [f64; 3],
    metrics: TrackingAccumulator,
}

impl Episode {
    /// The plant for `case` on `model`, with `substeps` per control period of `trajectory`.
    pub fn new(
        model: &Model,
        case: &Case,
        trajectory: Quintic,
        substeps: usize,
    ) -> Result<Episode, HarnessError> {
        let nq = model.nq();
        let mut plant = Plant::new(
            model,
            PlantConfig {
                dt: trajectory.dt(),
                substeps,
                friction: Some(case.friction_of(nq)?),
                friction_model: case.friction_model,
                damping: Some(case.damping_of(nq)?),
                ..PlantConfig::default()
            },
        )?;
        plant.set_payload(&case.payload_at(0).to_payload())?;
        plant.reset(trajectory.start(), &vec![0.0; nq])?;
        let mut episode = Episode {
            fk: Data::new(model),
            model: model.clone(),
            plant,
            case: case.clone(),
            trajectory,
            steps_taken: 0,
            q_d: vec![0.0; nq],
            qd_d: vec![0.0; nq],
            qdd_d: vec![0.0; nq],
            p_desired: [0.0; 3],
            metrics: TrackingAccumulator::new(nq),
        };
        episode.sample_reference(0.0)?;
        Ok(episode)
    }

    /// The plant's state now.
    pub fn state(&self) -> &sim::State {
        self.plant.state()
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

    /// Control steps taken.
    pub fn steps_taken(&self) -> usize {
        self.steps_taken
    }

    /// Whether the trajectory's last step has been taken.
    pub fn is_finished(&self) -> bool {
        self.steps_taken >= self.trajectory.steps()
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

    /// One control step with torque `tau` (N·m, clamped to the effort limits by the plant).
    pub fn step(&mut self, tau: &[f64]) -> Result<(), HarnessError> {
        let k = self.steps_taken;
        if self.is_finished() {
            return Err(HarnessError::EpisodeFinished {
                steps: self.trajectory.steps(),
            });
        }
        if k > 0
            && let Some(event) = self.case.event_at(k)
        {
            self.plant.set_payload(&event.payload.to_payload())?;
        }
        self.plant.step(tau)?;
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
