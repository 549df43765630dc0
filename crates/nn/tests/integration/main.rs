//! The crate's integration tests, one test binary: each binary links the whole dependency
//! graph, so one builds in a fraction of the time of one per file. `tests/parallel_threads.rs`
//! stays a binary of its own: it counts the threads of the process.

mod fuzz_regressions;
mod gradients;
mod minibatch;
mod parallel;
mod polyak_step;
mod weights;
