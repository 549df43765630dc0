//! Joints a URDF declares that the model holds at one position instead of making them degrees
//! of freedom: those the caller asks to lock (a gripper's fingers, for an arm's dynamics) and
//! every `<mimic>` joint (`q = multiplier · q_master + offset`), which a tree of independent
//! 1-DoF joints cannot couple to its master.

use serde::{Deserialize, Serialize};

/// Why a joint is locked.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum LockReason {
    /// The caller asked for it.
    Requested,
    /// A `<mimic>` joint of `master`, locked where the mimic relation puts it: at
    /// `multiplier · q_master + offset` for a locked master, at its `offset` (the master at 0)
    /// for a free one, which then moves without it.
    Mimic {
        /// The joint it mimics.
        master: String,
        /// Whether the master is locked too, so that the relation still holds.
        master_locked: bool,
    },
}

/// A URDF joint held at `position` (rad or m): to the dynamics it is a fixed joint with that
/// displacement folded into its placement.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LockedJoint {
    /// The URDF joint name.
    pub name: String,
    /// Where it is held (rad or m).
    pub position: f64,
    /// Why.
    pub reason: LockReason,
}

impl LockedJoint {
    /// What a user should be told about this lock: a mimic joint whose master still moves no
    /// longer follows it. `None` when the lock changes nothing the URDF meant.
    pub fn warning(&self) -> Option<String> {
        match &self.reason {
            LockReason::Mimic {
                master,
                master_locked: false,
            } => Some(format!(
                "joint `{}` mimics `{master}`, which idlearn does not couple: it is locked at \
                 {} (its offset), and `{master}` moves without it; lock `{master}` too to keep \
                 the relation",
                self.name, self.position
            )),
            _ => None,
        }
    }
}
