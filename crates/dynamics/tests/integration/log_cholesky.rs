//! The log-Cholesky parameters (Rucker & Wensing 2022) and the perturbation built on them:
//! inertia → parameters → inertia is the identity, a zero spread changes nothing bit for bit,
//! every perturbation is a physical body (pseudo-inertia positive definite, triangle
//! inequality), a unit draw moves its one parameter by exactly its spread, each parameter
//! moves with the requested σ, the same draw gives the same body, and
//! `Model::set_body_inertia` takes the result as `Model::new` would.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::common;

use common::*;
use dynamics::{ArgumentError, Data, DynamicsError, InertiaSpread, Model, Payload, RigidInertia};
use nalgebra::{Matrix3, Matrix4, SymmetricEigen, Vector3};
use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// A standard-normal draw by Box–Muller (the tests own their RNG; the library takes draws).
fn normal(rng: &mut ChaCha8Rng) -> f64 {
    let u: f64 = 1.0 - rng.random::<f64>();
    let v: f64 = rng.random();
    (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
}

fn normals(rng: &mut ChaCha8Rng) -> [f64; 10] {
    std::array::from_fn(|_| normal(rng))
}

/// The pseudo-inertia `J = [[Σ, m c], [m cᵀ, m]]`, `Σ = ½ tr(I_c) 1 − I_c + m c cᵀ`.
fn pseudo_inertia(r: &RigidInertia) -> Matrix4<f64> {
    let (m, c, i_c) = (r.mass, r.com, r.inertia_about_com);
    let sigma = Matrix3::identity() * (0.5 * i_c.trace()) - i_c + c * c.transpose() * m;
    let mut j = Matrix4::zeros();
    j.fixed_view_mut::<3, 3>(0, 0).copy_from(&sigma);
    j.fixed_view_mut::<3, 1>(0, 3).copy_from(&(c * m));
    j.fixed_view_mut::<1, 3>(3, 0)
        .copy_from(&(c * m).transpose());
    j[(3, 3)] = m;
    j
}

/// Physical, strictly: `J` positive definite, `I_c` symmetric with strict triangle
/// inequalities on its principal moments.
fn assert_physical(r: &RigidInertia) {
    let j = pseudo_inertia(r);
    let e = SymmetricEigen::new(j).eigenvalues;
    assert!(e.iter().all(|&x| x > 0.0), "J eigenvalues {e:?} of {r:?}");
    let i_c = r.inertia_about_com;
    assert!((i_c - i_c.transpose()).amax() <= 1e-15 * i_c.amax());
    let p = SymmetricEigen::new(i_c).eigenvalues;
    let sum = p.sum();
    assert!(p.iter().all(|&x| x > 0.0 && x < sum - x), "principal {p:?}");
}

/// The UR5's link inertias and random boxes.
fn inertias() -> Vec<RigidInertia> {
    let mut rng = rng(800);
    let mut all: Vec<RigidInertia> = ur5().bodies().iter().map(|b| b.inertia).collect();
    all.extend((0..20).map(|_| random_inertia(&mut rng)));
    all
}

#[test]
fn inertia_to_parameters_and_back_is_the_identity() {
    for r in inertias() {
        let back = r.to_log_cholesky().unwrap().to_inertia();
        let scale = r.inertia_about_com.amax();
        assert!(
            (back.mass - r.mass).abs() <= 1e-14 * r.mass,
            "{back:?} {r:?}"
        );
        assert_eq!(back.com, r.com);
        assert!(
            (back.inertia_about_com - r.inertia_about_com).amax() <= 1e-14 * scale,
            "{back:?} {r:?}"
        );
    }
}

#[test]
fn a_zero_spread_returns_the_inertia_bit_for_bit() {
    let zero = InertiaSpread {
        mass: 0.0,
        com: 0.0,
        inertia: 0.0,
    };
    let mut rng = rng(801);
    for r in inertias() {
        assert_eq!(r.perturbed(&zero, &normals(&mut rng)).unwrap(), r);
    }
}

#[test]
fn every_perturbation_is_physical_and_the_log_mass_has_the_requested_spread() {
    let spread = InertiaSpread {
        mass: 0.3,
        com: 0.3,
        inertia: 0.3,
    };
    let mut rng = rng(802);
    const N: usize = 1000;
    for r in ur5().bodies().iter().map(|b| b.inertia) {
        let log_ratio: Vec<f64> = (0..N)
            .map(|_| {
                let p = r.perturbed(&spread, &normals(&mut rng)).unwrap();
                assert_physical(&p);
                (p.mass / r.mass).ln()
            })
            .collect();
        let mean = log_ratio.iter().sum::<f64>() / N as f64;
        let var = log_ratio.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (N - 1) as f64;
        // 4σ intervals: the mean's standard error is σ/√N, the standard deviation's about
        // σ/√(2N) for a normal sample
        let n = N as f64;
        assert!(mean.abs() < 4.0 * 0.3 / n.sqrt(), "mean {mean}");
        assert!(
            (var.sqrt() - 0.3).abs() < 4.0 * 0.3 / (2.0 * n).sqrt(),
            "std {}",
            var.sqrt()
        );
    }
}

/// The ten parameters in the order of the draws that move them: `ln m`, `c`, `ln L_ii`,
/// `[L_yx, L_zy, L_zx]`.
fn parameters(r: &RigidInertia) -> [f64; 10] {
    let p = r.to_log_cholesky().unwrap();
    let [d0, d1, d2] = p.log_diagonal;
    let [o0, o1, o2] = p.off_diagonal;
    [
        p.log_mass, p.com.x, p.com.y, p.com.z, d0, d1, d2, o0, o1, o2,
    ]
}

/// Three different spreads, so that a draw moving the wrong parameter shows.
const SPREAD: InertiaSpread = InertiaSpread {
    mass: 0.1,
    com: 0.02,
    inertia: 0.3,
};

/// The σ by which draw `k` moves parameter `k` of `before` (the module's formulas).
fn parameter_sigma(before: &[f64; 10], k: usize) -> f64 {
    let l = |i: usize| before[4 + i].exp();
    match k {
        0 => SPREAD.mass,
        1..=3 => SPREAD.com,
        4..=6 => SPREAD.inertia,
        // [L_yx, L_zy, L_zx] couple the diagonal entries (1, 0), (2, 1), (2, 0)
        7 => SPREAD.inertia * (l(1) * l(0)).sqrt(),
        8 => SPREAD.inertia * (l(2) * l(1)).sqrt(),
        _ => SPREAD.inertia * (l(2) * l(0)).sqrt(),
    }
}

#[test]
fn a_unit_draw_moves_its_one_parameter_by_exactly_its_spread() {
    for r in inertias() {
        let before = parameters(&r);
        for k in 0..10 {
            let mut unit = [0.0; 10];
            unit[k] = 1.0;
            let moved = r.perturbed(&SPREAD, &unit).unwrap();
            let after = parameters(&moved);
            for (i, (a, b)) in after.iter().zip(&before).enumerate() {
                let expected = if i == k {
                    parameter_sigma(&before, k)
                } else {
                    0.0
                };
                // the round trip through the inertia costs a few ulp of each parameter
                let tolerance = 1e-13 * (1.0 + b.abs());
                assert!(
                    (a - b - expected).abs() <= tolerance,
                    "draw e{k}, parameter {i}: moved by {} instead of {expected}",
                    a - b
                );
            }
            // e1: the centre of mass's x by exactly the spread, the mass unchanged
            if k == 1 {
                assert_eq!(moved.com.x, r.com.x + SPREAD.com);
                assert_eq!((moved.com.y, moved.com.z), (r.com.y, r.com.z));
            }
            if k != 0 {
                assert!((moved.mass - r.mass).abs() <= 4.0 * f64::EPSILON * r.mass);
            }
        }
    }
}

#[test]
fn each_parameter_moves_with_its_requested_standard_deviation() {
    const N: usize = 1000;
    let mut rng = rng(805);
    // the forearm: a long link, its Cholesky factor's diagonal entries far apart
    let r = ur5().bodies()[2].inertia;
    let before = parameters(&r);
    let moves: Vec<[f64; 10]> = (0..N)
        .map(|_| {
            let after = parameters(&r.perturbed(&SPREAD, &normals(&mut rng)).unwrap());
            std::array::from_fn(|k| after[k] - before[k])
        })
        .collect();
    let n = N as f64;
    for k in 0..10 {
        let sigma = parameter_sigma(&before, k);
        let mean = moves.iter().map(|m| m[k]).sum::<f64>() / n;
        let var = moves.iter().map(|m| (m[k] - mean).powi(2)).sum::<f64>() / (n - 1.0);
        // 4σ intervals, as above
        assert!(
            mean.abs() < 4.0 * sigma / n.sqrt(),
            "parameter {k}: mean {mean}"
        );
        assert!(
            (var.sqrt() - sigma).abs() < 4.0 * sigma / (2.0 * n).sqrt(),
            "parameter {k}: std {} vs {sigma}",
            var.sqrt()
        );
    }
}

#[test]
fn the_same_draw_gives_the_same_body() {
    let spread = InertiaSpread {
        mass: 0.1,
        com: 0.01,
        inertia: 0.2,
    };
    let mut rng = rng(803);
    for r in inertias() {
        let n = normals(&mut rng);
        let a = r.perturbed(&spread, &n).unwrap();
        assert_eq!(a, r.perturbed(&spread, &n).unwrap());
        assert_ne!(a, r);
    }
}

#[test]
fn perturbation_refuses_bad_spreads_draws_and_bodies() {
    let r = ur5().bodies()[0].inertia;
    let spread = |mass| InertiaSpread {
        mass,
        com: 0.0,
        inertia: 0.0,
    };
    for bad in [-0.1, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            r.perturbed(&spread(bad), &[0.0; 10]),
            Err(DynamicsError::InvalidSpread { what: "mass", .. })
        ));
    }
    let mut draws = [0.0; 10];
    draws[4] = f64::NAN;
    assert!(matches!(
        r.perturbed(&spread(0.1), &draws),
        Err(DynamicsError::Argument(ArgumentError::NonFinite {
            index: 4,
            ..
        }))
    ));
    // a rod's inertia (triangle inequality with equality) has no log-Cholesky parameters
    let rod = RigidInertia {
        mass: 1.0,
        com: Vector3::zeros(),
        inertia_about_com: Matrix3::from_diagonal(&Vector3::new(0.0, 1.0, 1.0)),
    };
    assert!(rod.to_log_cholesky().is_err());
    assert!(rod.perturbed(&spread(0.1), &[0.0; 10]).is_err());
}

#[test]
fn set_body_inertia_changes_that_body_and_keeps_the_payload() {
    let spread = InertiaSpread {
        mass: 0.2,
        com: 0.02,
        inertia: 0.2,
    };
    let mut rng = rng(804);
    let payload = Payload::point_mass(1.5, Vector3::new(0.0, 0.0, 0.05));
    let mut edited = ur5();
    edited.set_payload(payload).unwrap();
    let tool = edited.tool().body;
    let mut bodies = ur5().bodies().to_vec();
    for (i, body) in bodies.iter_mut().enumerate() {
        body.inertia = body.inertia.perturbed(&spread, &normals(&mut rng)).unwrap();
        edited.set_body_inertia(i, body.inertia).unwrap();
    }
    let mut built = Model::new("ur5", bodies, ur5().tool().clone()).unwrap();
    built.set_payload(payload).unwrap();
    assert_eq!(edited.bodies(), built.bodies());
    assert_eq!(edited.body_inertia(tool), built.body_inertia(tool));
    let (mut d, mut e) = (Data::new(&edited), Data::new(&built));
    let q = uniform(&mut rng, 6, 3.0);
    let qd = uniform(&mut rng, 6, 2.0);
    assert_eq!(
        dynamics::rnea(&edited, &mut d, &q, &qd, &qd).unwrap(),
        dynamics::rnea(&built, &mut e, &q, &qd, &qd).unwrap()
    );
}

#[test]
fn set_body_inertia_refuses_a_bad_index_or_body() {
    let mut m = ur5();
    let good = m.bodies()[0].inertia;
    assert!(matches!(
        m.set_body_inertia(6, good),
        Err(DynamicsError::NoSuchBody {
            body: 6,
            nbodies: 6
        })
    ));
    let heavy_rod = RigidInertia {
        inertia_about_com: Matrix3::from_diagonal(&Vector3::new(3.0, 1.0, 1.0)),
        ..good
    };
    assert!(matches!(
        m.set_body_inertia(0, heavy_rod),
        Err(DynamicsError::TriangleInequality { .. })
    ));
    let massless = RigidInertia { mass: 0.0, ..good };
    assert!(matches!(
        m.set_body_inertia(0, massless),
        Err(DynamicsError::NonPositiveMass { .. })
    ));
    assert_eq!(m.bodies()[0].inertia, good);
}
