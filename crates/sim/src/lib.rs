//! The simulated UR5: a Rapier (`rapier3d-f64`) reduced-coordinate multibody built from the same
//! [`dynamics::Model`] the controllers use, driven by exact joint torques.
//!
//! ```text
//! Plant::new(&model, PlantConfig::default())?   // model from the URDF, tool frame tool0
//! plant.reset(&q0, &qd0)?;
//! loop { let s = plant.step(&tau)?; /* s.q, s.qd, s.qdd, s.world_from_tool, ... */ }
//! ```
//!
//! Notation follows `dynamics`: `q, qd, qdd, tau` are joint positions, velocities,
//! accelerations and torques (length `nq`, URDF chain order), SI units and radians.
//!
//! What the plant models, and how exactly (the tests in `tests/` measure each figure):
//! - rigid-body dynamics: Rapier's multibody dynamics equal Featherstone's articulated-body
//!   algorithm (RBDA ch. 7) to round-off; at `qd = 0` with one substep the measured
//!   acceleration is `dynamics::forward_dynamics` to about 1e-13;
//! - integration: semi-implicit Euler over `substeps` substeps of `dt / substeps`, with joint
//!   damping and the velocity-product terms treated implicitly; first order in `dt`;
//! - joint torques: exact (equal-and-opposite world torques on each joint's two bodies),
//!   clamped to the URDF effort limits, with saturation reported;
//! - joint Coulomb friction (a velocity-level constraint that sticks when `|tau| < f`) and
//!   viscous damping `−b·qd`, per joint, from the URDF `<dynamics>` unless overridden;
//! - a payload at the tool frame, changeable at any step; no contacts, no joint limits.

mod config;
mod convert;
mod error;
mod plant;
mod state;

pub use config::{PAPER_DT, PlantConfig};
pub use error::SimError;
pub use plant::Plant;
pub use state::State;
