//! The sampler for any serial arm (`LimitsCheck`), on the UR10 and the Panda (fingers locked):
//! every sampled path is re-checked at 200 points by other means (the smallest singular value
//! from the eigenvalues of `J Jᵀ`, the feedforward torque as `M(q) qdd + h(q, qd)`, speeds by
//! finite differences), and each kind of rejection is produced on purpose.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use idlearn_controllers as controllers;

use crate::rng as seeded;
use controllers::trajectory::{PAPER_DURATION, PAPER_STEPS};
use controllers::{JointBox, LimitsCheck, PathLimits, Quintic, Rejection, TrajectorySampler};
use dynamics::{Data, Model};

use crate::robots::robot;

fn sampler(model: &Model) -> TrajectorySampler<LimitsCheck> {
    TrajectorySampler::new(
        LimitsCheck::new(model, PathLimits::default()).unwrap(),
        JointBox::of_limits(model),
        PAPER_DURATION,
        PAPER_STEPS,
    )
    .unwrap()
}

/// Re-checks `path` at `points` points against `limits`, independently of `LimitsCheck`.
pub(crate) fn assert_within(model: &Model, path: &Quintic, limits: &PathLimits, points: usize) {
    let nq = model.nq();
    let mut data = Data::new(model);
    let (mut q, mut qd, mut qdd) = (vec![0.0; nq], vec![0.0; nq], vec![0.0; nq]);
    let mut previous: Option<Vec<f64>> = None;
    let dt = path.duration() / (points - 1) as f64;
    for i in 0..points {
        path.sample(i as f64 * dt, &mut q, &mut qd, &mut qdd)
            .unwrap();
        for (j, b) in model.bodies().iter().enumerate() {
            let (lo, hi) = (b.limits.lower, b.limits.upper);
            if (hi - lo).is_finite() {
                let m = limits.joint_margin * (hi - lo);
                assert!(
                    q[j] >= lo + m - 1e-12 && q[j] <= hi - m + 1e-12,
                    "joint {j} at {}",
                    q[j]
                );
            }
            if let Some(p) = &previous {
                let speed = (q[j] - p[j]).abs() / dt;
                assert!(
                    speed <= limits.max_speed_fraction * b.limits.velocity * 1.001,
                    "joint {j} speed {speed}"
                );
            }
        }
        let jac = dynamics::tool_jacobian(model, &mut data, &q)
            .unwrap()
            .clone();
        let gram = &jac * jac.transpose();
        let eigen = gram.symmetric_eigen().eigenvalues;
        let mut values: Vec<f64> = eigen.iter().copied().collect();
        values.sort_by(f64::total_cmp);
        // J Jᵀ is 6 × 6; for nq < 6 its 6 − nq smallest eigenvalues are zero by rank
        let sigma_min = values[6usize.saturating_sub(nq)].max(0.0).sqrt();
        assert!(
            sigma_min >= limits.min_singular_value * (1.0 - 1e-9),
            "sigma {sigma_min}"
        );
        let mass = dynamics::crba(model, &mut data, &q).unwrap().clone();
        let h = dynamics::nonlinear_effects(model, &mut data, &q, &qd)
            .unwrap()
            .clone();
        let tau = mass * nalgebra::DVector::from_column_slice(&qdd) + h;
        for (j, b) in model.bodies().iter().enumerate() {
            assert!(
                tau[j].abs() <= limits.max_effort_fraction * b.limits.effort * (1.0 + 1e-9),
                "joint {j} tau {}",
                tau[j]
            );
        }
        previous = Some(q.clone());
    }
}

#[test]
fn sampled_paths_of_other_arms_keep_every_margin() {
    for name in ["ur10", "panda"] {
        let model = robot(name);
        let mut draws = sampler(&model);
        let mut rng = seeded(7, &[]);
        let mut starts = Vec::new();
        for _ in 0..8 {
            let path = draws.sample(&mut rng).unwrap();
            assert_eq!(path.nq(), model.nq());
            assert_within(&model, &path, &PathLimits::default(), 200);
            starts.push(path.start().to_vec());
        }
        starts.dedup();
        assert_eq!(starts.len(), 8, "{name}: the draws differ");
        // the same seed, the same paths
        let mut again = sampler(&model);
        let first = again.sample(&mut seeded(7, &[])).unwrap();
        assert_eq!(first.start(), starts[0].as_slice());
    }
}

#[test]
fn each_kind_of_rejection_is_reported() {
    let ur5 = robot("ur5");
    let mut check = LimitsCheck::new(&ur5, PathLimits::default()).unwrap();
    // wrist 2 at 0 aligns the axes of wrists 1 and 3: a singular configuration
    let singular = [0.3, -1.2, 1.4, -1.0, 0.0, 0.2];
    assert!(matches!(
        check.configuration_rejection(&singular).unwrap(),
        Some(Rejection::NearSingularity { sigma }) if sigma < 1e-9
    ));
    let fine = [0.3, -1.2, 1.4, -1.0, 1.2, 0.2];
    assert_eq!(check.configuration_rejection(&fine).unwrap(), None);
    // the UR5's joints span ±2π: within 5 % of it at 5.9 rad
    let near_limit = [0.3, -1.2, 1.4, -1.0, 1.2, 5.9];
    assert!(matches!(
        check.configuration_rejection(&near_limit).unwrap(),
        Some(Rejection::NearJointLimit { joint: 5, .. })
    ));
    let mut target = fine;
    target[0] += 2.0;
    let fast = Quintic::new(&fine, &target, 0.5, 154).unwrap();
    assert!(matches!(
        check.path_rejection(&fast).unwrap(),
        Some(Rejection::TooFast { joint: 0, .. })
    ));
    let slow = Quintic::new(&fine, &target, 5.0, 1540).unwrap();
    assert_eq!(check.path_rejection(&slow).unwrap(), None);
    // holding the arm out against gravity takes more than 1 % of the shoulder's 150 N·m
    let mut weak = LimitsCheck::new(
        &ur5,
        PathLimits {
            max_effort_fraction: 0.01,
            ..PathLimits::default()
        },
    )
    .unwrap();
    assert!(matches!(
        weak.path_rejection(&slow).unwrap(),
        Some(Rejection::TooMuchEffort { joint: 1, .. })
    ));
    let bad = [
        PathLimits {
            path_checks: 1,
            ..PathLimits::default()
        },
        PathLimits {
            max_speed_fraction: 0.0,
            ..PathLimits::default()
        },
        PathLimits {
            joint_margin: f64::NAN,
            ..PathLimits::default()
        },
    ];
    for limits in bad {
        assert!(
            LimitsCheck::new(&ur5, limits.clone()).is_err(),
            "{limits:?}"
        );
    }
}

/// The margins reach every joint with a finite range, one starting at 0 included (the Panda's
/// finger, here left free), and the path's last point is checked even with two checks.
#[test]
fn a_finger_at_its_zero_limit_and_a_singular_end_point_are_rejected() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets");
    let panda =
        Model::from_urdf_file(format!("{dir}/robots/panda/panda.urdf"), "panda_hand_tcp").unwrap();
    let limits = PathLimits::default();
    let mut check = LimitsCheck::new(&panda, limits.clone()).unwrap();
    let strict = PathLimits {
        path_checks: 7,
        ..PathLimits::default()
    };
    assert_eq!(
        LimitsCheck::new(&panda, strict.clone()).unwrap().limits(),
        &strict
    );
    let mut q = [0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8, 0.02];
    assert_eq!(check.configuration_rejection(&q).unwrap(), None);
    q[7] = 0.0005; // within 5 % of the finger's [0, 0.04] m
    assert!(matches!(
        check.configuration_rejection(&q).unwrap(),
        Some(Rejection::NearJointLimit { joint: 7, .. })
    ));

    let ur5 = robot("ur5");
    let mut ends_only = LimitsCheck::new(
        &ur5,
        PathLimits {
            path_checks: 2,
            ..PathLimits::default()
        },
    )
    .unwrap();
    let fine = [0.3, -1.2, 1.4, -1.0, 1.2, 0.2];
    let singular = [0.3, -1.2, 1.4, -1.0, 0.0, 0.2];
    let into_singularity = Quintic::new(&fine, &singular, 5.0, 1540).unwrap();
    assert!(matches!(
        ends_only.path_rejection(&into_singularity).unwrap(),
        Some(Rejection::NearSingularity { .. })
    ));
}
