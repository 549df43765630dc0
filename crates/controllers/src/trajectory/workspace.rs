//! The singularity and workspace margins a configuration or a whole path must keep (see the
//! module docs of [`crate::trajectory`]).

use dynamics::{Data, Model, check_len};

use super::{PathCheck, Quintic};
use crate::error::ControllerError;

/// Distances kept from the singularities and the workspace boundary; see the module docs.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct WorkspaceMargins {
    /// Smallest allowed `|sin q5|` (wrist singularity).
    pub min_abs_sin_wrist: f64,
    /// Smallest allowed `|sin q3|` (elbow singularity).
    pub min_abs_sin_elbow: f64,
    /// Smallest distance of the wrist centre from the plane of joint axes 1 and 2 (m).
    pub min_shoulder_distance: f64,
    /// Smallest tool distance from the shoulder (m).
    pub min_reach: f64,
    /// Largest tool distance from the shoulder (m): the UR5's 0.85 m reach minus a margin.
    pub max_reach: f64,
    /// Lowest allowed height of the tool origin and wrist centre above `z = 0` (m).
    pub min_height: f64,
    /// Largest peak joint speed as a fraction of the URDF velocity limit.
    pub max_speed_fraction: f64,
    /// Largest peak joint acceleration (rad/s²).
    pub max_acceleration: f64,
    /// Number of evenly spaced points, ends included, at which the path is checked.
    pub path_checks: usize,
}

impl Default for WorkspaceMargins {
    fn default() -> WorkspaceMargins {
        WorkspaceMargins {
            min_abs_sin_wrist: 0.2,
            min_abs_sin_elbow: 0.2,
            min_shoulder_distance: 0.1,
            min_reach: 0.25,
            max_reach: 0.75,
            min_height: 0.1,
            max_speed_fraction: 0.8,
            max_acceleration: 4.0,
            path_checks: 64,
        }
    }
}

/// Body indices of the UR5 chain in the model (topological order, one body per joint).
const SHOULDER_PAN: usize = 0;
const SHOULDER_LIFT: usize = 1;
const ELBOW: usize = 2;
const WRIST_2: usize = 4;
/// Body whose origin is the wrist centre: joint 6 sits on the axis of joint 5.
const WRIST_3: usize = 5;

/// The workspace quantities of one configuration, as [`WorkspaceCheck::measure`] computes them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WorkspaceMeasures {
    /// `|sin q5|`.
    pub abs_sin_wrist: f64,
    /// `|sin q3|`.
    pub abs_sin_elbow: f64,
    /// Wrist-centre distance from the plane of joint axes 1 and 2 (m).
    pub shoulder_distance: f64,
    /// Tool distance from the origin of joint 2 (m).
    pub reach: f64,
    /// Smaller of the tool and wrist-centre heights (m).
    pub height: f64,
}

/// Evaluates the singularity and workspace margins of a configuration or a whole path with a
/// pre-allocated kinematics workspace (the nominal model's forward kinematics).
#[derive(Debug, Clone)]
pub struct WorkspaceCheck {
    model: Model,
    data: Data,
    margins: WorkspaceMargins,
    q: Vec<f64>,
}

impl WorkspaceCheck {
    /// A checker for `model`, which must be the six-joint UR5 chain.
    pub fn new(
        model: &Model,
        margins: WorkspaceMargins,
    ) -> Result<WorkspaceCheck, ControllerError> {
        if model.nq() != 6 {
            return Err(ControllerError::NotASixJointArm { nq: model.nq() });
        }
        if margins.path_checks < 2 {
            return Err(ControllerError::InvalidParameter {
                what: "path_checks",
                value: margins.path_checks as f64,
                reason: "at least 2 (both ends)",
            });
        }
        Ok(WorkspaceCheck {
            data: Data::new(model),
            model: model.clone(),
            margins,
            q: vec![0.0; 6],
        })
    }

    /// The model the check runs forward kinematics on.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The margins in use.
    pub fn margins(&self) -> &WorkspaceMargins {
        &self.margins
    }

    /// Singularity and workspace quantities at `q`.
    pub fn measure(&mut self, q: &[f64]) -> Result<WorkspaceMeasures, ControllerError> {
        dynamics::forward_kinematics(&self.model, &mut self.data, q)?;
        let bodies = self.model.bodies();
        let world_from = &self.data.world_from_body;
        // shoulder: the plane through axis 1 spanned by the directions of axes 1 and 2
        let axis_1 = world_from[SHOULDER_PAN].rotation * bodies[SHOULDER_PAN].axis.into_inner();
        let axis_2 = world_from[SHOULDER_LIFT].rotation * bodies[SHOULDER_LIFT].axis.into_inner();
        let normal = axis_1.cross(&axis_2).normalize();
        let wrist_centre = world_from[WRIST_3].translation.vector;
        let on_axis_1 = world_from[SHOULDER_PAN].translation.vector;
        let shoulder_distance = normal.dot(&(wrist_centre - on_axis_1)).abs();
        // reach and height of the tool
        let tool = self.data.world_from_tool.translation.vector;
        let shoulder = world_from[SHOULDER_LIFT].translation.vector;
        Ok(WorkspaceMeasures {
            abs_sin_wrist: q[WRIST_2].sin().abs(),
            abs_sin_elbow: q[ELBOW].sin().abs(),
            shoulder_distance,
            reach: (tool - shoulder).norm(),
            height: tool.z.min(wrist_centre.z),
        })
    }

    /// Whether `q` respects every position margin.
    pub fn configuration_ok(&mut self, q: &[f64]) -> Result<bool, ControllerError> {
        let m = self.measure(q)?;
        let k = &self.margins;
        Ok(m.abs_sin_wrist >= k.min_abs_sin_wrist
            && m.abs_sin_elbow >= k.min_abs_sin_elbow
            && m.shoulder_distance >= k.min_shoulder_distance
            && m.reach >= k.min_reach
            && m.reach <= k.max_reach
            && m.height >= k.min_height)
    }

    /// Whether the whole path respects the margins: peak speed and acceleration (closed form)
    /// and every position margin at [`WorkspaceMargins::path_checks`] evenly spaced times.
    pub fn path_ok(&mut self, path: &Quintic) -> Result<bool, ControllerError> {
        check_len("trajectory", path.nq(), self.model.nq())?;
        for (j, body) in self.model.bodies().iter().enumerate() {
            if path.peak_speed(j) > self.margins.max_speed_fraction * body.limits.velocity
                || path.peak_acceleration(j) > self.margins.max_acceleration
            {
                return Ok(false);
            }
        }
        let n = self.margins.path_checks;
        let mut q = std::mem::take(&mut self.q);
        let mut ok = true;
        for i in 0..n {
            let t = path.duration() * i as f64 / (n - 1) as f64;
            path.position(t, &mut q)?;
            if !self.configuration_ok(&q)? {
                ok = false;
                break;
            }
        }
        self.q = q;
        Ok(ok)
    }
}

impl PathCheck for WorkspaceCheck {
    fn model(&self) -> &Model {
        WorkspaceCheck::model(self)
    }

    fn configuration_ok(&mut self, q: &[f64]) -> Result<bool, ControllerError> {
        WorkspaceCheck::configuration_ok(self, q)
    }

    fn path_ok(&mut self, path: &Quintic) -> Result<bool, ControllerError> {
        WorkspaceCheck::path_ok(self, path)
    }
}
