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
    /// Where along its trajectory a data-collection window starts.
    CollectionWindow = 5,
    /// The perturbed plant of a realistic arm (one trajectory's, the same for every controller).
    PlantError = 6,
    /// A realistic arm's sensor noise.
    Sensing = 7,
    /// A realistic arm's torque noise.
    Actuation = 8,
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
                        Stream::Dither,
                        Stream::CollectionWindow,
                        Stream::PlantError,
                        Stream::Sensing,
                        Stream::Actuation,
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

    #[test]
    fn splitmix64_is_the_published_generator() {
        // SplitMix64 seeded with 0 (the generator of Steele, Lea & Flood; Vigna's reference
        // `splitmix64.c`) outputs 0xe220a8397b1dcdaf, then 0x6e789e6aa1b965f4: its state
        // advances by the golden-ratio increment, which `splitmix64` adds to its input
        assert_eq!(splitmix64(0), 0xe220_a839_7b1d_cdaf);
        assert_eq!(splitmix64(0x9e37_79b9_7f4a_7c15), 0x6e78_9e6a_a1b9_65f4);
    }

    #[test]
    fn the_derivation_chains_the_reference_generator() {
        // derive_seed as its docs define it, on a SplitMix64 written from the reference
        // (state += φ, then the two xor-shift-multiply rounds and a final xor-shift)
        const PHI: u64 = 0x9e37_79b9_7f4a_7c15;
        let mix = |state: u64| {
            let mut z = state.wrapping_add(PHI);
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            z ^ (z >> 31)
        };
        let (seed, a, b) = (0x0123_4567_89ab_cdef, 3, 41);
        let stream = Stream::OnlineLearning as u64;
        let expected = mix(mix(mix(seed ^ mix(stream)) ^ mix(a + PHI)) ^ mix(b + PHI));
        assert_eq!(derive_seed(seed, Stream::OnlineLearning, &[a, b]), expected);
    }

    #[test]
    fn every_input_bit_reaches_about_half_the_output_bits() {
        // the avalanche property the derivation relies on: flipping any one bit of the master
        // seed or of an index flips each output bit with probability 1/2 (so about 32 of 64);
        // a weakened mix (a shift the wrong way, an `or` instead of a `xor`) leaves bits that
        // no flip reaches
        let base = [0x0123_4567_89ab_cdefu64, 42, 7];
        let derive = |v: [u64; 3]| derive_seed(v[0], Stream::Trajectory, &v[1..]);
        for word in 0..3 {
            let mut reached = 0u64;
            for bit in 0..64 {
                let mut flipped = 0u32;
                for trial in 0..32u64 {
                    let mut v = base;
                    v[0] = v[0].wrapping_add(trial.wrapping_mul(0x9e37_79b9));
                    let before = derive(v);
                    v[word] ^= 1 << bit;
                    let diff = before ^ derive(v);
                    reached |= diff;
                    flipped += diff.count_ones();
                }
                let mean = f64::from(flipped) / 32.0;
                assert!(
                    (24.0..40.0).contains(&mean),
                    "input {word} bit {bit}: {mean} bits flip"
                );
            }
            assert_eq!(
                reached,
                u64::MAX,
                "input {word}: some output bit never changes"
            );
        }
    }
}
