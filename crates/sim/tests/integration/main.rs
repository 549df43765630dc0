//! The crate's integration tests, one test binary: each binary links the whole dependency
//! graph, so one builds in a fraction of the time of one per file.

mod armature;
mod common;
mod energy;
mod engine;
mod errors_and_determinism;
mod joint_friction_damping;
mod prismatic;
mod stribeck;
mod ur5;
