//! The controllers (and ablations) a run can use, by the names of the command line, the Python
//! bindings and the result files.

use std::fmt;
use std::str::FromStr;
use std::sync::Arc;

use serde::{Deserialize, Serialize};

use crate::error::HarnessError;

/// Which controller (or ablation) drives a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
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

/// A controller of a benchmark: a built-in [`ControllerKind`] or one the user brings, by the
/// name it has in the result files (`runs.csv`, `summary.json`, the MCAP file names).
///
/// A custom name is non-empty, of lowercase ASCII letters, digits, `_` and `-`, and not a
/// built-in's name, so every name in a report is one controller.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum ControllerId {
    /// One of the controllers idlearn ships.
    BuiltIn(ControllerKind),
    /// A controller made by a factory the user registered ([`crate::bench::Bench::with_controller`]).
    Custom(Arc<str>),
}

impl ControllerId {
    /// The id of a custom controller named `name`, checked.
    pub fn custom(name: &str) -> Result<ControllerId, HarnessError> {
        let invalid = |reason: &'static str| HarnessError::InvalidControllerName {
            name: name.to_owned(),
            reason,
        };
        if name.is_empty() {
            return Err(invalid("it is empty"));
        }
        if !name
            .bytes()
            .all(|b| b.is_ascii_lowercase() || b.is_ascii_digit() || b == b'_' || b == b'-')
        {
            return Err(invalid("only a-z, 0-9, `_` and `-` may appear in it"));
        }
        if ControllerKind::ALL.iter().any(|k| k.name() == name) {
            return Err(invalid("a built-in controller has it"));
        }
        Ok(ControllerId::Custom(name.into()))
    }

    /// The name used on the command line and in result files.
    pub fn name(&self) -> &str {
        match self {
            ControllerId::BuiltIn(kind) => kind.name(),
            ControllerId::Custom(name) => name,
        }
    }

    /// The built-in kind, if it is one.
    pub fn kind(&self) -> Option<ControllerKind> {
        match self {
            ControllerId::BuiltIn(kind) => Some(*kind),
            ControllerId::Custom(_) => None,
        }
    }

    /// Whether it is a built-in that needs the shipped network bank.
    pub fn needs_bank(&self) -> bool {
        self.kind().is_some_and(ControllerKind::needs_bank)
    }

    /// Whether it is a built-in with the offset `w` of paper eq. 12.
    pub fn has_offset(&self) -> bool {
        self.kind().is_some_and(ControllerKind::has_offset)
    }

    /// Whether it is a built-in that estimates the payload.
    pub fn estimates_payload(&self) -> bool {
        self.kind().is_some_and(ControllerKind::estimates_payload)
    }
}

impl From<ControllerKind> for ControllerId {
    fn from(kind: ControllerKind) -> ControllerId {
        ControllerId::BuiltIn(kind)
    }
}

impl PartialEq<ControllerKind> for ControllerId {
    fn eq(&self, other: &ControllerKind) -> bool {
        self.kind() == Some(*other)
    }
}

impl fmt::Display for ControllerId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for ControllerId {
    type Err = HarnessError;

    /// A built-in's name is the built-in; any other valid name a custom controller.
    fn from_str(s: &str) -> Result<ControllerId, HarnessError> {
        match s.parse::<ControllerKind>() {
            Ok(kind) => Ok(ControllerId::BuiltIn(kind)),
            Err(_) => ControllerId::custom(s),
        }
    }
}

impl Serialize for ControllerId {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(self.name())
    }
}

impl<'de> Deserialize<'de> for ControllerId {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<ControllerId, D::Error> {
        let name = String::deserialize(deserializer)?;
        name.parse().map_err(serde::de::Error::custom)
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;

    #[test]
    fn custom_names_are_checked() {
        assert_eq!(ControllerId::custom("my_ctl-2").unwrap().name(), "my_ctl-2");
        for bad in ["", "Mine", "a b", "learned", "offset-only", "é"] {
            assert!(ControllerId::custom(bad).is_err(), "{bad:?}");
        }
    }

    #[test]
    fn ids_serialise_as_their_names() {
        for id in [
            ControllerId::from(ControllerKind::OffsetOnly),
            ControllerId::custom("mine").unwrap(),
        ] {
            let json = serde_json::to_string(&id).unwrap();
            assert_eq!(json, format!("\"{}\"", id.name()));
            assert_eq!(serde_json::from_str::<ControllerId>(&json).unwrap(), id);
        }
    }
}
