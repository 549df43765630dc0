//! `sin` and `cos` of one angle at once, several times cheaper than the C library's `sincos`
//! for the moderate angles of joint coordinates, with the same (sub-ulp kernel) accuracy.
//!
//! Method (Sun's fdlibm, `k_sin.c`, `k_cos.c`, `e_rem_pio2.c`): reduce `x = n π/2 + r` with
//! `|r| <= π/4` by Cody–Waite subtraction of π/2 split in three 33-bit parts (each `n · part`
//! is exact while `|n| < 2^20`), evaluate fdlibm's minimax polynomials for `sin r` and `cos r`,
//! and rotate by the quadrant `n mod 4`. Arguments beyond `|x| <= 2^19 π/2` go to the standard
//! library.

use std::f64::consts::FRAC_2_PI;

/// π/2 = PIO2_1 + PIO2_2 + PIO2_3 (+ 8.5e-32), each part with 33 significant bits (fdlibm).
const PIO2_1: f64 = 1.570_796_326_734_125_6;
const PIO2_2: f64 = 6.077_100_506_303_966e-11;
const PIO2_3: f64 = 2.022_266_248_711_166_5e-21;
const ROUNDER: f64 = 6_755_399_441_055_744.0;
/// Largest |x| reduced here: |n| stays below 2^19.
const REDUCE_MAX: f64 = 823_549.6;

/// fdlibm `k_sin.c`: sin(r) = r + r³ (S1 + r² S2 + ... + r¹⁰ S6), |error| < 2^-58 on |r| <= π/4.
const S: [f64; 6] = [
    -1.666_666_666_666_663_2e-1,
    8.333_333_333_322_49e-3,
    -1.984_126_982_985_795e-4,
    2.755_731_370_707_006_8e-6,
    -2.505_076_025_340_686_3e-8,
    1.589_690_995_211_55e-10,
];
/// fdlibm `k_cos.c`: cos(r) = 1 - r²/2 + r⁴ (C1 + r² C2 + ... + r¹⁰ C6), |error| < 2^-58.
const C: [f64; 6] = [
    4.166_666_666_666_66e-2,
    -1.388_888_888_887_411e-3,
    2.480_158_728_947_673e-5,
    -2.755_731_435_139_066_3e-7,
    2.087_572_321_298_175e-9,
    -1.135_964_755_778_819_5e-11,
];

/// `(sin x, cos x)`.
#[inline]
pub(crate) fn sin_cos(x: f64) -> (f64, f64) {
    if x.is_nan() || x.abs() > REDUCE_MAX {
        return x.sin_cos();
    }
    // Adding and subtracting 1.5 · 2^52 rounds to the nearest integer (ties to even) without
    // a call to `round`, which baseline x86-64 lacks as an instruction.
    let n = (x * FRAC_2_PI + ROUNDER) - ROUNDER;
    let r = ((x - n * PIO2_1) - n * PIO2_2) - n * PIO2_3;
    let z = r * r;
    let sin_r = r + r * z * (S[0] + z * (S[1] + z * (S[2] + z * (S[3] + z * (S[4] + z * S[5])))));
    let tail = z * z * (C[0] + z * (C[1] + z * (C[2] + z * (C[3] + z * (C[4] + z * C[5])))));
    // fdlibm's split for |r| >= 0.3: 1 - z/2 = (1 - qx) - (z/2 - qx) with qx ≈ |r|/4 cut to
    // 21 significant bits, so that 1 - qx is exact.
    let cos_r = if z < 0.09 {
        1.0 - (0.5 * z - tail)
    } else {
        let qx = if z > 0.610_351_562_5 {
            0.281_25
        } else {
            f64::from_bits((0.25 * r.abs()).to_bits() & 0xffff_ffff_0000_0000)
        };
        (1.0 - qx) - ((0.5 * z - qx) - tail)
    };
    // `n` is an integer below 2^19 in magnitude, so the cast is exact.
    match (n as i64) & 3 {
        0 => (sin_r, cos_r),
        1 => (cos_r, -sin_r),
        2 => (-sin_r, -cos_r),
        _ => (-cos_r, sin_r),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Distance in units of the last place at the larger magnitude of `a`, `b`, with the ulp of
    /// values below 1 taken as that of 1 (absolute error 2^-52 counts as 1).
    fn ulps(a: f64, b: f64) -> f64 {
        (a - b).abs() / (f64::EPSILON * a.abs().max(b.abs()).max(1.0))
    }

    #[test]
    fn matches_the_standard_library_to_an_ulp() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mut worst: f64 = 0.0;
        for k in 0..200_000 {
            let scale = [1.0, 4.0, 20.0, 1e3, 1e5][k % 5];
            let x: f64 = rng.random_range(-scale..scale);
            let (s, c) = sin_cos(x);
            let (s0, c0) = x.sin_cos();
            worst = worst.max(ulps(s, s0)).max(ulps(c, c0));
        }
        assert!(worst <= 1.0, "worst error {worst} ulp");
    }

    #[test]
    fn exact_at_special_points_and_falls_back_beyond_range() {
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
        for x in [1e7, -3e9, f64::MAX] {
            assert_eq!(sin_cos(x), x.sin_cos());
        }
        let (s, c) = sin_cos(f64::NAN);
        assert!(s.is_nan() && c.is_nan());
        // near multiples of π/2 the reduction must not lose the small remainder
        for k in 1..2000 {
            let x = k as f64 * std::f64::consts::FRAC_PI_2;
            let (s, c) = sin_cos(x);
            let (s0, c0) = x.sin_cos();
            assert!(
                (s - s0).abs() <= 2.0 * f64::EPSILON && (c - c0).abs() <= 2.0 * f64::EPSILON,
                "{x}"
            );
        }
    }
}
