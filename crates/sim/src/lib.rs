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
//!   algorithm (RBDA ch. 7): at `qd = 0` with one substep the measured acceleration is
//!   `dynamics::forward_dynamics` to round-off, and the link and tool poses are
//!   `dynamics::forward_kinematics` to round-off;
//! - integration: semi-implicit Euler over `substeps` substeps of `dt / substeps`, with joint
//!   damping and the velocity-product terms treated implicitly, so first order in the substep.
//!   From random moving UR5 states (|qd| <= 1.5 rad/s, |qdd| <= 5 rad/s²) the one-step
//!   acceleration is within 2.9e-2 / 1.4e-2 / 7.2e-3 / 3.6e-3 (median relative) of the exact
//!   step at 1 / 2 / 4 / 8 substeps. Against the articulated-body acceleration at the *start*
//!   of the step it differs by about 2.4e-2 at 4 substeps: most of that is the true change of
//!   `qdd` over the step, which a finite difference measures;
//! - energy: the implicit terms dissipate; over a 5 s unactuated swing the total energy
//!   drifts by about 2e-2 of the peak kinetic energy at 4 substeps, halving per doubling;
//! - joint torques: exact (equal-and-opposite world torques on each joint's two bodies),
//!   clamped to the URDF effort limits, with saturation reported;
//! - joint friction (velocity-level constraints that stick when `|tau| < F`, solved by
//!   Gauss–Seidel sweeps), with `F` constant (Coulomb) or the paper's `max(threshold, |tau|/3)`
//!   ([`FrictionModel`]), and viscous damping `−b·qd`, per joint, from the URDF `<dynamics>`
//!   unless overridden; Rapier's default 0.1 N·m·s/rad joint damping is never used;
//!   optionally a Stribeck rise of the bound near rest ([`Stribeck`]), from the speed at the
//!   start of each step;
//! - joint armature (reflected rotor inertia, [`dynamics::Model::armature`]) as Rapier's
//!   per-DoF armature, which adds it to the diagonal of the joint-space mass matrix;
//! - a payload at the tool frame, changeable at any step; no contacts, no joint limits.
//!
//! Another simulator's engine (PyBullet, MuJoCo, ...) becomes a plant with the same state,
//! checks and errors through [`EnginePlant`]: it integrates, the plant around it clamps,
//! measures and guards as [`Plant`] does.

mod config;
mod convert;
mod engine;
mod error;
mod plant;
mod readout;
mod speed_guard;
mod state;
mod stribeck;

pub use config::{PAPER_DT, PlantConfig};
pub use dynamics::FrictionModel;
pub use engine::{Engine, EnginePlant};
pub use error::SimError;
pub use plant::Plant;
pub use speed_guard::SpeedGuard;
pub use state::State;
pub use stribeck::Stribeck;
