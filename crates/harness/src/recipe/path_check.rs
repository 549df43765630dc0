//! Which rejection test the trajectory sampler applies: the UR5's workspace (the paper's
//! trajectories) or any serial arm's limits, as a robot file names it.

use controllers::{
    ControllerError, LimitsCheck, PathCheck, PathLimits, Quintic, WorkspaceCheck, WorkspaceMargins,
};
use dynamics::Model;
use serde::{Deserialize, Serialize};

/// The test, as a robot file writes it (`check = { limits = { min_singular_value = 0.05 } }`;
/// omitted margins take their defaults).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum PathTest {
    /// The UR5's workspace: its three singularities, reach and table
    /// ([`controllers::WorkspaceCheck`]); six-joint UR arms only.
    Ur5Workspace(WorkspaceMargins),
    /// Any serial arm: joint limits, the Jacobian's smallest singular value, rated speeds and
    /// efforts ([`controllers::LimitsCheck`]).
    Limits(PathLimits),
}

impl PathTest {
    /// The test of `model`'s paths.
    pub fn check(&self, model: &Model) -> Result<AnyCheck, ControllerError> {
        Ok(match self {
            PathTest::Ur5Workspace(m) => {
                AnyCheck::Ur5Workspace(WorkspaceCheck::new(model, m.clone())?)
            }
            PathTest::Limits(l) => AnyCheck::Limits(LimitsCheck::new(model, l.clone())?),
        })
    }
}

/// A [`PathTest`] built for one model.
#[derive(Debug, Clone)]
pub enum AnyCheck {
    /// See [`PathTest::Ur5Workspace`].
    Ur5Workspace(WorkspaceCheck),
    /// See [`PathTest::Limits`].
    Limits(LimitsCheck),
}

impl PathCheck for AnyCheck {
    fn model(&self) -> &Model {
        match self {
            AnyCheck::Ur5Workspace(c) => c.model(),
            AnyCheck::Limits(c) => PathCheck::model(c),
        }
    }

    fn configuration_ok(&mut self, q: &[f64]) -> Result<bool, ControllerError> {
        match self {
            AnyCheck::Ur5Workspace(c) => c.configuration_ok(q),
            AnyCheck::Limits(c) => c.configuration_ok(q),
        }
    }

    fn path_ok(&mut self, path: &Quintic) -> Result<bool, ControllerError> {
        match self {
            AnyCheck::Ur5Workspace(c) => c.path_ok(path),
            AnyCheck::Limits(c) => c.path_ok(path),
        }
    }
}
