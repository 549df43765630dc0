//! The crate's integration tests, one test binary: each binary links the whole dependency
//! graph, so one builds in a fraction of the time of one per file.

mod baselines;
mod case_files;
mod closed_loop;
mod common;
mod controller_params;
mod custom_controller;
mod learned;
mod paper_equations;
mod parts;
mod plant_effects;
mod realism;
mod realism_profile;
mod report_serde;
mod request;
mod robots;
mod supervisor;
