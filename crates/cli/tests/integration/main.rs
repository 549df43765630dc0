//! The crate's integration tests, one test binary: each binary links the whole dependency
//! graph, so one builds in a fraction of the time of one per file.

mod bad_input;
mod cli_bench;
mod cli_calibrate;
mod cli_collect;
mod cli_errors;
mod cli_interrupt;
mod cli_mcap;
mod cli_robots;
mod cli_support;
