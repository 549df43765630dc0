//! Standard normal draws from a seeded stream: the collection's dither and the realism
//! profiles' noise.

use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// One standard normal draw by the Box–Muller transform (Box & Muller, "A note on the
/// generation of random normal deviates", Ann. Math. Statist. 1958).
pub fn standard_normal(rng: &mut ChaCha8Rng) -> f64 {
    // 1 − u lies in (0, 1], so the logarithm is finite
    let u1 = 1.0 - rng.random::<f64>();
    let u2 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}
