//! The controllers (and ablations) a run can use, by the names of the command line, the Python
//! bindings and the result files.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use crate::HarnessError;

/// Which controller (or ablation) drives a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ControllerKind {
    /// Paper eq. 14 on the nominal model.
    Backstepping,
    /// Paper eqs. 7–13: the shipped offline model, updated online, plus the offset `w`.
    Learned,
    /// Ablation: the shipped offline model frozen (no online update), offset `w` still on.
    Frozen,
    /// Ablation: online learning from scratch, `f⁰ = 0` (paper §III), plus the offset.
    Scratch,
    /// Ablation: no network at all, the offset `w` alone (paper eqs. 12–13 with `f = 0`).
    OffsetOnly,
    /// Beyond the paper: computed torque on the nominal model with a PID outer loop.
    Pid,
    /// Beyond the paper: Slotine–Li adaptive control of the payload and the joint friction.
    Adaptive,
    /// Beyond the paper: computed torque with a generalised-momentum disturbance observer.
    Observer,
}

impl ControllerKind {
    /// Every kind, in table order.
    pub const ALL: [ControllerKind; 8] = [
        ControllerKind::Backstepping,
        ControllerKind::Learned,
        ControllerKind::Frozen,
        ControllerKind::Scratch,
        ControllerKind::OffsetOnly,
        ControllerKind::Pid,
        ControllerKind::Adaptive,
        ControllerKind::Observer,
    ];

    /// The name used on the command line and in result files.
    pub fn name(self) -> &'static str {
        match self {
            ControllerKind::Backstepping => "backstepping",
            ControllerKind::Learned => "learned",
            ControllerKind::Frozen => "frozen",
            ControllerKind::Scratch => "scratch",
            ControllerKind::OffsetOnly => "offset-only",
            ControllerKind::Pid => "pid",
            ControllerKind::Adaptive => "adaptive",
            ControllerKind::Observer => "observer",
        }
    }

    /// Whether this kind needs the shipped network bank.
    pub fn needs_bank(self) -> bool {
        matches!(
            self,
            ControllerKind::Learned | ControllerKind::Frozen | ControllerKind::Scratch
        )
    }

    /// Whether this kind has the offset `w` of paper eq. 12.
    pub fn has_offset(self) -> bool {
        matches!(
            self,
            ControllerKind::Learned
                | ControllerKind::Frozen
                | ControllerKind::Scratch
                | ControllerKind::OffsetOnly
        )
    }

    /// Whether this kind estimates the payload (its estimate is logged).
    pub fn estimates_payload(self) -> bool {
        self == ControllerKind::Adaptive
    }

    /// The index its learner's random stream is derived with.
    pub(crate) fn stream_index(self) -> u64 {
        match self {
            ControllerKind::Backstepping => 0,
            ControllerKind::Learned => 1,
            ControllerKind::Frozen => 2,
            ControllerKind::Scratch => 3,
            ControllerKind::OffsetOnly => 4,
            ControllerKind::Pid => 5,
            ControllerKind::Adaptive => 6,
            ControllerKind::Observer => 7,
        }
    }
}

impl fmt::Display for ControllerKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for ControllerKind {
    type Err = HarnessError;

    fn from_str(s: &str) -> Result<ControllerKind, HarnessError> {
        ControllerKind::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| HarnessError::UnknownController {
                name: s.to_owned(),
                expected: ControllerKind::ALL.map(ControllerKind::name).join(", "),
            })
    }
}
