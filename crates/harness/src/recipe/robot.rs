//! A robot is data: `assets/robots/<name>.toml` names the URDF and its tool frame, the joints
//! held by a lock, which joints the trajectories hold still and which get a net, how a case's
//! one-value friction and damping spread over the joints, where trajectories are drawn and
//! which test they pass, the shipped weights and the collection recipe that made them.
//!
//! ```toml
//! name = "ur10"
//! description = "Universal Robots UR10"
//! urdf = "ur10/ur10.urdf"            # relative to this file
//! tool_frame = "tool0"
//! weights = "../weights/ur10.safetensors"
//! hold_joints = [5]                  # 0-based
//! net_joints = [0, 1, 2, 3, 4]       # nets read q, qd of every joint and qdd of these
//! joint_scale = [6.0, 6.0, 4.0, 2.0, 2.0, 2.0]   # a case's `friction = 0.173` → 0.173 × these
//! # lock = { finger_joint = 0.0 }    # joints held as fixed (mimic joints follow their master)
//!
//! [trajectories]                     # lower / upper: the joint box (default: the URDF limits)
//! check = { limits = { min_singular_value = 0.05 } }   # or { ur5_workspace = {} }
//!
//! [collect]                          # the recipe of the shipped weights (idlearn collect)
//! trajectories = 650
//! stride = 10
//! dither = 2.0
//! # window = 154                    # steps of each trajectory simulated (default: all)
//! ```

use std::borrow::Cow;
use std::collections::BTreeMap;
use std::fmt;
use std::path::{Path, PathBuf};

use controllers::{JointBox, ToolPointSettings};
use dynamics::Model;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use crate::error::HarnessError;
use crate::recipe::case_spec::NamedCase;
use crate::recipe::joint_values::JointValues;
use crate::recipe::params::ControllerParams;
use crate::recipe::path_check::PathTest;
use crate::recipe::run_options::RunOptions;

/// The robot every command runs unless told otherwise.
pub const DEFAULT_ROBOT: &str = "ur5";

/// A robot as a user names it, resolved by [`crate::recipe::assets::Assets::robot`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum RobotSpec {
    /// A name: the file `robots/<name>.toml` of the assets folder.
    Name(String),
    /// A robot file anywhere.
    Path(PathBuf),
}

impl RobotSpec {
    /// A robot named on the command line: a text ending in `.toml` is a path, anything else a
    /// name.
    pub fn parse(text: &str) -> RobotSpec {
        if text.ends_with(".toml") {
            RobotSpec::Path(PathBuf::from(text))
        } else {
            RobotSpec::Name(text.to_owned())
        }
    }
}

impl Default for RobotSpec {
    /// The UR5 of the paper.
    fn default() -> RobotSpec {
        RobotSpec::Name(DEFAULT_ROBOT.to_owned())
    }
}

impl fmt::Display for RobotSpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RobotSpec::Name(name) => f.write_str(name),
            RobotSpec::Path(path) => write!(f, "{}", path.display()),
        }
    }
}

/// A robot file's contents (see the module docs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotFile {
    /// Short name, for tables and messages.
    pub name: String,
    /// One line.
    pub description: String,
    /// The URDF, relative to the robot file.
    pub urdf: PathBuf,
    /// The frame every tool metric refers to.
    pub tool_frame: String,
    /// Joints held as fixed joints at the given position (rad or m); a `<mimic>` joint is held
    /// where its master puts it.
    #[serde(default)]
    pub lock: BTreeMap<String, f64>,
    /// The shipped offline model, relative to the robot file.
    #[serde(default)]
    pub weights: Option<PathBuf>,
    /// Joints (0-based) the trajectories hold at their start angle.
    #[serde(default)]
    pub hold_joints: Vec<usize>,
    /// Joints (0-based) with a net; the nets read `q` and `qd` of every joint and `qdd` of
    /// these (Table I on the UR5: joints 1–5, 17 inputs).
    pub net_joints: Vec<usize>,
    /// A pose away from singularities where the nominal mass-matrix diagonal that scales the
    /// learned controller's offset rate is evaluated (paper eq. 12, `η = c · M̂_ii`), rad;
    /// default: the middle of the trajectories' joint box.
    #[serde(default)]
    pub reference_q: Option<Vec<f64>>,
    /// The arm's following-error limit (rad): with the protective stops on
    /// ([`RunOptions::protective_stops`]), a run whose joint leaves its desired position by
    /// more stops there, as a real arm's safety system stops it; none by default (the rated
    /// speed, the URDF's velocity limit, still stops it).
    #[serde(default)]
    pub following_error_limit: Option<f64>,
    /// What a case's one value of friction or damping is multiplied by per joint (1 for every
    /// joint by default).
    #[serde(default = "unit_scale")]
    pub joint_scale: JointValues,
    /// Controller parameters of this arm (`name = value`, as a parameter file), over
    /// [`ControllerParams::default`]'s; a parameter file and flags replace them in turn.
    #[serde(default)]
    pub params: toml::Table,
    /// Where trajectories are drawn and what they must pass.
    pub trajectories: TrajectorySettings,
    /// The collection recipe of the shipped weights.
    #[serde(default)]
    pub collect: CollectSettings,
}

fn unit_scale() -> JointValues {
    JointValues::All(1.0)
}

/// A robot file's `[trajectories]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrajectorySettings {
    /// Lower corner of the box start and target points are drawn from (rad); default: each
    /// joint's URDF lower limit, `−π` where it is unbounded.
    #[serde(default)]
    pub lower: Option<Vec<f64>>,
    /// Upper corner, as `lower`.
    #[serde(default)]
    pub upper: Option<Vec<f64>>,
    /// The test every path passes.
    pub check: PathTest,
    /// Which points the quintics join: random joint-space points of the box (`joint_box`, the
    /// default) or tool points solved by inverse kinematics (`tool_points`).
    #[serde(default)]
    pub family: TrajectoryFamily,
    /// The tool-point family's home posture, shell and solver (the UR5's by default).
    #[serde(default)]
    pub tool_points: ToolPointSettings,
}

/// Which points a run's quintic joins (both families pass the same path check).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TrajectoryFamily {
    /// Start and target drawn uniformly in the joint box
    /// ([`controllers::TrajectorySampler`]).
    #[default]
    JointBox,
    /// Tool points drawn in a workspace shell, each solved by position-only damped
    /// least-squares inverse kinematics from a home posture, the held joints at home
    /// ([`controllers::ToolPointSampler`]): the paper's "from one random point in the workspace
    /// to another" (§IV-B).
    ToolPoints,
}

impl TrajectoryFamily {
    /// `joint_box` or `tool_points`, as robot files, presets, flags and keywords name it.
    pub fn name(self) -> &'static str {
        match self {
            TrajectoryFamily::JointBox => "joint_box",
            TrajectoryFamily::ToolPoints => "tool_points",
        }
    }
}

impl std::str::FromStr for TrajectoryFamily {
    type Err = HarnessError;

    fn from_str(name: &str) -> Result<TrajectoryFamily, HarnessError> {
        [TrajectoryFamily::JointBox, TrajectoryFamily::ToolPoints]
            .into_iter()
            .find(|f| f.name() == name)
            .ok_or_else(|| HarnessError::InvalidParameter {
                name: "trajectory_family".to_owned(),
                message: format!("`{name}` is neither `joint_box` nor `tool_points`"),
            })
    }
}

/// A robot file's `[collect]`: what `idlearn collect` does unless told otherwise.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CollectSettings {
    /// Trajectories.
    pub trajectories: usize,
    /// Keep every `stride`-th control step.
    pub stride: usize,
    /// Acceleration dither (rad/s²), see [`crate::procedures::collect::CollectOptions::dither`].
    pub dither: f64,
    /// Steps of each trajectory's window, see [`crate::procedures::collect::CollectOptions::window`]; absent: whole
    /// trajectories.
    pub window: Option<usize>,
    /// The torque that drives the arm, see [`crate::procedures::collect::CollectOptions::feedback`].
    pub feedback: crate::procedures::collect::CollectFeedback,
}

impl Default for CollectSettings {
    /// The paper's collection: 65 whole trajectories, no dither, no feedback.
    fn default() -> CollectSettings {
        CollectSettings {
            trajectories: 65,
            stride: 1,
            dither: 0.0,
            window: None,
            feedback: crate::procedures::collect::CollectFeedback::None,
        }
    }
}

/// A weights file's bytes and where they came from.
#[derive(Debug, Clone)]
pub struct WeightsFile {
    /// The safetensors bytes.
    pub bytes: Cow<'static, [u8]>,
    /// The file, or `embedded ...`.
    pub origin: String,
}

impl WeightsFile {
    /// SHA-256 of the bytes, in lower-case hex.
    pub fn sha256(&self) -> String {
        format!("{:x}", Sha256::digest(&self.bytes))
    }

    /// The file at `path`; an unreadable one is a [`HarnessError::Weights`] naming it.
    pub fn read(path: &Path) -> Result<WeightsFile, HarnessError> {
        let bytes = std::fs::read(path).map_err(|source| HarnessError::Weights {
            origin: path.display().to_string(),
            source: Box::new(HarnessError::Io {
                path: path.to_owned(),
                source,
            }),
        })?;
        Ok(WeightsFile {
            bytes: Cow::Owned(bytes),
            origin: path.display().to_string(),
        })
    }
}

/// A loaded robot: its file, its model (tool frame and locks applied, no payload) and the URDF
/// text it came from.
#[derive(Debug, Clone)]
pub struct Robot {
    /// The robot file.
    pub file: RobotFile,
    /// Where the robot file came from, for messages.
    pub file_origin: String,
    /// The rigid-body model.
    pub model: Model,
    /// The URDF text (logged on `/robot_description`).
    pub urdf: String,
    /// Where the URDF came from, for messages.
    pub origin: String,
    /// The per-joint [`RobotFile::joint_scale`].
    joint_scale: Vec<f64>,
    /// [`RobotFile::params`] over the defaults.
    params: ControllerParams,
    /// The shipped weights: a file, or the embedded copy.
    weights: Option<ShippedWeights>,
}

/// Where a robot's shipped weights are.
#[derive(Debug, Clone)]
pub(crate) enum ShippedWeights {
    File(PathBuf),
    Embedded(&'static [u8], &'static str),
}

impl Robot {
    /// The robot of `file` (read from `file_origin`) with the URDF text `urdf` (from `origin`);
    /// checks every per-joint field against the model.
    pub(crate) fn new(
        file: RobotFile,
        file_origin: String,
        urdf: String,
        origin: String,
        weights: Option<ShippedWeights>,
    ) -> Result<Robot, HarnessError> {
        let lock: Vec<(String, f64)> = file.lock.iter().map(|(n, q)| (n.clone(), *q)).collect();
        let model =
            Model::from_urdf_str_locking(&urdf, &file.tool_frame, &lock).map_err(|source| {
                HarnessError::Robot {
                    origin: origin.clone(),
                    source,
                }
            })?;
        let nq = model.nq();
        let joint_scale = file.joint_scale.expand(nq, "joint_scale").map_err(|_| {
            joint_count(&file, "joint_scale", nq, file.joint_scale.as_slice().len())
        })?;
        let invalid = |reason: String| HarnessError::InvalidRobot {
            robot: file.name.clone(),
            origin: file_origin.clone(),
            reason,
        };
        if let Some(s) = joint_scale.iter().find(|s| !(s.is_finite() && **s >= 0.0)) {
            return Err(invalid(format!("joint_scale {s} must be finite and >= 0")));
        }
        for (field, joints) in [
            ("hold_joints", &file.hold_joints),
            ("net_joints", &file.net_joints),
        ] {
            if let Some(j) = joints.iter().find(|&&j| j >= nq) {
                return Err(invalid(format!(
                    "{field} names joint {j}, but the arm has joints 0 to {}",
                    nq - 1
                )));
            }
        }
        let params = ControllerParams::default()
            .over_table(&file.params)
            .map_err(|e| invalid(format!("[params]: {e}")))?;
        if let Some(limit) = file.following_error_limit
            && !(limit.is_finite() && limit > 0.0)
        {
            return Err(invalid(format!(
                "following_error_limit {limit} must be finite and > 0"
            )));
        }
        if file.net_joints.is_empty() {
            return Err(invalid("net_joints names no joint".to_owned()));
        }
        for (field, values) in [
            ("trajectories.lower", &file.trajectories.lower),
            ("trajectories.upper", &file.trajectories.upper),
            ("reference_q", &file.reference_q),
        ] {
            if let Some(v) = values
                && v.len() != nq
            {
                return Err(joint_count(&file, field, nq, v.len()));
            }
        }
        Ok(Robot {
            file,
            file_origin,
            model,
            urdf,
            origin,
            joint_scale,
            params,
            weights,
        })
    }

    /// The robot's name.
    pub fn name(&self) -> &str {
        &self.file.name
    }

    /// The controller parameters of this arm: the defaults under its file's `[params]`.
    pub fn params(&self) -> &ControllerParams {
        &self.params
    }

    /// The joint box trajectories are drawn from.
    pub fn joint_box(&self) -> JointBox {
        let limits = JointBox::of_limits(&self.model);
        let t = &self.file.trajectories;
        JointBox {
            lower: t.lower.clone().unwrap_or(limits.lower),
            upper: t.upper.clone().unwrap_or(limits.upper),
        }
    }

    /// The run options of this robot (its joint box, path test, held joints and reference
    /// pose) with `params` (usually [`Robot::params`] under the user's); the UR5's are
    /// [`RunOptions::default`]'s.
    pub fn run_options(&self, params: ControllerParams) -> RunOptions {
        let joint_box = self.joint_box();
        let middle = || {
            (joint_box.lower.iter().zip(&joint_box.upper))
                .map(|(lo, hi)| 0.5 * (lo + hi))
                .collect()
        };
        RunOptions {
            offset_reference_q: self.file.reference_q.clone().unwrap_or_else(middle),
            path_test: self.file.trajectories.check.clone(),
            trajectory_family: self.file.trajectories.family,
            tool_points: self.file.trajectories.tool_points.clone(),
            hold_joints: self.file.hold_joints.clone(),
            following_error_limit: self.file.following_error_limit,
            joint_box,
            ..RunOptions::with_params(params)
        }
    }

    /// `case` on this robot: a one-value friction or damping spread over the joints by
    /// [`RobotFile::joint_scale`], and a per-joint list checked against the joint count
    /// ([`HarnessError::JointCount`] naming the robot, the case and the field).
    pub fn fit_case(&self, mut case: NamedCase) -> Result<NamedCase, HarnessError> {
        let nq = self.model.nq();
        let c = &mut case.case;
        for (field, values) in [("friction", &mut c.friction), ("damping", &mut c.damping)] {
            *values = values.scaled(&self.joint_scale);
            let got = values.as_slice().len();
            if got != nq {
                return Err(HarnessError::JointCount {
                    robot: self.file.name.clone(),
                    field: format!("case `{}` ({}) {field}", c.name, case.origin),
                    expected: nq,
                    got,
                });
            }
        }
        Ok(case)
    }

    /// The weights at `path`, or the robot's shipped ones when `None`.
    pub fn weights(&self, path: Option<&Path>) -> Result<WeightsFile, HarnessError> {
        match (path, &self.weights) {
            (Some(p), _) => WeightsFile::read(p),
            (None, Some(ShippedWeights::File(p))) => WeightsFile::read(p),
            (None, Some(ShippedWeights::Embedded(bytes, name))) => Ok(WeightsFile {
                bytes: Cow::Borrowed(bytes),
                origin: format!("embedded {name}"),
            }),
            (None, None) => Err(HarnessError::NoWeights {
                robot: self.file.name.clone(),
                origin: self.file_origin.clone(),
            }),
        }
    }
}

/// A per-joint field of `file` with `got` entries for an `expected`-joint arm.
fn joint_count(file: &RobotFile, field: &str, expected: usize, got: usize) -> HarnessError {
    HarnessError::JointCount {
        robot: file.name.clone(),
        field: format!("robot file {field}"),
        expected,
        got,
    }
}
