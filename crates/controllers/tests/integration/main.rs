//! The crate's integration tests, one test binary: each binary links the whole dependency
//! graph, so one builds in a fraction of the time of one per file. `tests/no_allocation.rs`
//! stays a binary of its own: its global allocator counts every allocation of the process.

mod any_arm_sampler;
mod baselines;
mod checks;
mod learned_bank;
mod paper_equations;
mod robots;
mod tool_points;
mod trajectories;
