//! Seeds derived from a master seed and a path of indices, so that each trajectory of each case
//! gets its own random stream and results do not depend on the order (or thread) runs execute in.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// What a derived stream is used for; part of the derivation so streams never coincide.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u64)]
pub enum Stream {
    /// Start and target of a trajectory.
    Trajectory = 1,
    /// The learned controller's draws from its sample window.
    OnlineLearning = 2,
    /// Trajectories of the data-collection runs.
    Collection = 3,
    /// The data collection's acceleration dither.
    Dither = 4,
}

/// Mixes `seed` with `stream` and `indices` (e.g. case number, trajectory index) into one seed,
/// by chained SplitMix64 finalisers (Steele, Lea & Flood, "Fast splittable pseudorandom number
/// generators", OOPSLA 2014): a change in any input changes the result everywhere.
pub fn derive_seed(seed: u64, stream: Stream, indices: &[u64]) -> u64 {
    let mut state = splitmix64(seed ^ splitmix64(stream as u64));
    for &index in indices {
        state = splitmix64(state ^ splitmix64(index.wrapping_add(0x9e37_79b9_7f4a_7c15)));
    }
    state
}

/// A ChaCha8 generator seeded with [`derive_seed`].
pub fn rng(seed: u64, stream: Stream, indices: &[u64]) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(derive_seed(seed, stream, indices))
}

fn splitmix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distinct_inputs_give_distinct_seeds() {
        let mut seen = std::collections::HashSet::new();
        for seed in 0..4 {
            for case in 0..6 {
                for index in 0..50 {
                    for stream in [
                        Stream::Trajectory,
                        Stream::OnlineLearning,
                        Stream::Collection,
                    ] {
                        assert!(seen.insert(derive_seed(seed, stream, &[case, index])));
                    }
                }
            }
        }
        // the path is ordered: (1, 2) and (2, 1) differ
        assert_ne!(
            derive_seed(7, Stream::Trajectory, &[1, 2]),
            derive_seed(7, Stream::Trajectory, &[2, 1])
        );
        assert_eq!(
            derive_seed(7, Stream::Trajectory, &[1, 2]),
            derive_seed(7, Stream::Trajectory, &[1, 2])
        );
    }
}
