//! Settings shared by every run of an experiment.

use std::collections::BTreeMap;

use controllers::{JointBox, ToolPointSettings, WorkspaceMargins};
use sim::PlantConfig;

use crate::closed_loop::supervisor::SupervisorSettings;
use crate::error::HarnessError;
use crate::plant::PlantChoice;
use crate::realism::Realism;
use crate::recipe::controller_id::{ControllerId, ControllerKind};
use crate::recipe::params::ControllerParams;
use crate::recipe::path_check::PathTest;
use crate::recipe::robot::TrajectoryFamily;

/// The UR5's wrist 3, which the paper's trajectories leave still.
const WRIST_3: usize = 5;

/// Settings shared by every run of a benchmark.
#[derive(Debug, Clone, PartialEq)]
pub struct RunOptions {
    /// Trajectory duration (s); the paper's 5 s by default.
    pub duration: f64,
    /// Control steps per trajectory; the paper's 1540 by default, or those of a realism
    /// profile's control period ([`RunOptions::with_realism`]).
    pub steps: usize,
    /// Plant substeps per control step (see [`sim::PlantConfig::substeps`]).
    pub substeps: usize,
    /// The controllers' parameters: those of every controller without its own below.
    pub params: ControllerParams,
    /// The parameters of each controller with its own (a profile's `[params.observer]`),
    /// [`RunOptions::params_of`].
    pub controller_params: BTreeMap<ControllerKind, ControllerParams>,
    /// Threads a learned controller's network bank runs on, the control loop's own included
    /// ([`controllers::LearnedConfig::net_threads`]); changes no number.
    pub net_threads: usize,
    /// Joint box start and target points are drawn from.
    pub joint_box: JointBox,
    /// The test every trajectory passes (the UR5's workspace by default).
    pub path_test: PathTest,
    /// Which points the trajectories join: joint-space points (the default) or tool points.
    pub trajectory_family: TrajectoryFamily,
    /// The tool-point family's settings.
    pub tool_points: ToolPointSettings,
    /// Joints the trajectories hold at their start angle (0-based); default `[5]`, wrist 3, as
    /// in the paper, whose training data left it still and whose Table I gives it no net.
    pub hold_joints: Vec<usize>,
    /// The pose of the nominal mass-matrix diagonal that scales the offset's rate
    /// ([`controllers::LearnedConfig::offset_reference_q`]); the UR5's by default.
    pub offset_reference_q: Vec<f64>,
    /// The arm the runs meet: its plant, sensors and drives; [`Realism::ideal`] by default.
    pub realism: Realism,
    /// The engine that simulates the plant: Rapier's by default.
    pub plant: PlantChoice,
    /// The supervisor around every controller of the runs
    /// ([`crate::closed_loop::supervisor`]); none by default.
    pub supervisor: Option<SupervisorSettings>,
    /// Whether a run ends where the arm would make a protective stop: a joint beyond its rated
    /// speed (the URDF's velocity limit) or, with a following-error limit, a joint that far
    /// from its desired position; off by default.
    pub protective_stops: bool,
    /// The largest joint position error `|q − q_d|` the arm follows with (rad), the robot
    /// file's; none by default.
    pub following_error_limit: Option<f64>,
}

impl Default for RunOptions {
    fn default() -> RunOptions {
        RunOptions {
            duration: controllers::trajectory::PAPER_DURATION,
            steps: controllers::trajectory::PAPER_STEPS,
            substeps: PlantConfig::default().substeps,
            params: ControllerParams::default(),
            controller_params: BTreeMap::new(),
            net_threads: 1,
            joint_box: JointBox::default(),
            path_test: PathTest::Ur5Workspace(WorkspaceMargins::default()),
            trajectory_family: TrajectoryFamily::JointBox,
            tool_points: ToolPointSettings::default(),
            hold_joints: vec![WRIST_3],
            offset_reference_q: controllers::LearnedConfig::default().offset_reference_q,
            realism: Realism::ideal(),
            plant: PlantChoice::Rapier,
            supervisor: None,
            protective_stops: false,
            following_error_limit: None,
        }
    }
}

impl RunOptions {
    /// The default options with `params`.
    pub fn with_params(params: ControllerParams) -> RunOptions {
        RunOptions {
            params,
            ..RunOptions::default()
        }
    }

    /// The parameters controller `kind` runs with: its own, or the shared ones.
    pub fn params_of(&self, kind: ControllerKind) -> &ControllerParams {
        self.controller_params.get(&kind).unwrap_or(&self.params)
    }

    /// The parameters the run of `id` has: a built-in's [`RunOptions::params_of`], a custom
    /// controller's the shared ones (its context's).
    pub fn params_for(&self, id: &ControllerId) -> &ControllerParams {
        match id {
            ControllerId::BuiltIn(kind) => self.params_of(*kind),
            ControllerId::Custom(_) => &self.params,
        }
    }

    /// Control period `duration / steps` (s).
    pub fn dt(&self) -> f64 {
        self.duration / self.steps as f64
    }

    /// These options on the arm `realism` describes, at its control period where it gives one:
    /// the trajectories keep their duration and take the steps of that period, refused unless
    /// whole.
    pub fn with_realism(mut self, realism: Realism) -> Result<RunOptions, HarnessError> {
        if let Some(period) = realism.control_period {
            let steps = (self.duration / period).round();
            if !(steps >= 1.0 && (steps * period - self.duration).abs() <= 1e-9 * self.duration) {
                return Err(HarnessError::RealismFile {
                    origin: realism.name.clone(),
                    message: format!(
                        "control_period: {period} s does not divide the trajectories' {} s into \
                         whole steps",
                        self.duration
                    ),
                });
            }
            self.steps = steps as usize;
        }
        self.realism = realism;
        Ok(self)
    }

    /// Refused unless the options run at the control period of their realism profile (where it
    /// gives one).
    pub(crate) fn check_period(&self) -> Result<(), HarnessError> {
        match self.realism.control_period {
            Some(period) if (self.dt() - period).abs() > 1e-9 * period => {
                Err(HarnessError::RealismFile {
                    origin: self.realism.name.clone(),
                    message: format!(
                        "control_period: the arm runs every {period} s, these options every {} s \
                         (RunOptions::with_realism sets their steps)",
                        self.dt()
                    ),
                })
            }
            _ => Ok(()),
        }
    }
}
