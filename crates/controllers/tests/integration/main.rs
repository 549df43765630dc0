//! The crate's integration tests, one test binary: each binary links the whole dependency
//! graph, so one builds in a fraction of the time of one per file. `tests/no_allocation.rs`
//! stays a binary of its own: its global allocator counts every allocation of the process.

mod any_arm_sampler;
mod baselines;
mod checks;
mod learned_bank;
mod online_readings;
mod paper_equations;
mod robots;
mod tool_points;
mod trajectories;

/// A seeded stream of the tests' own: seed and indices mixed into ChaCha8's 64-bit seed
/// (the experiment's streams are the harness's `seed` module).
pub(crate) fn rng(seed: u64, indices: &[u64]) -> rand_chacha::ChaCha8Rng {
    use rand::SeedableRng;
    let mixed = indices.iter().fold(seed, |h, &i| {
        (h ^ i.wrapping_add(0x9e37_79b9_7f4a_7c15)).wrapping_mul(0x0100_0000_01b3)
    });
    rand_chacha::ChaCha8Rng::seed_from_u64(mixed)
}
