//! Shared fixtures of the plant's integration tests: the UR5 model, seeded random states, and
//! single-joint models built in code.
#![allow(dead_code, clippy::unwrap_used, clippy::expect_used)]

use std::path::PathBuf;

use dynamics::{Body, Data, Frame, JointKind, JointLimits, Model, RigidInertia};
use nalgebra::{DVector, Isometry3, Matrix3, Unit, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The repository's UR5 URDF.
pub fn ur5_xml() -> String {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../assets/ur5/ur5.urdf");
    std::fs::read_to_string(path).expect("UR5 URDF reads")
}

/// The UR5 built from the repository's URDF, tool frame `tool0`.
pub fn ur5() -> Model {
    Model::from_urdf_str(&ur5_xml(), "tool0").expect("UR5 URDF loads")
}

pub fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

/// Uniform in `[-limit, limit]` per joint.
pub fn uniform(rng: &mut ChaCha8Rng, nq: usize, limit: f64) -> Vec<f64> {
    (0..nq).map(|_| rng.random_range(-limit..=limit)).collect()
}

/// `|a - b| / |b|` with Euclidean norms.
pub fn relative_error(a: &[f64], b: &[f64]) -> f64 {
    let diff: f64 = a
        .iter()
        .zip(b)
        .map(|(x, y)| (x - y).powi(2))
        .sum::<f64>()
        .sqrt();
    let norm: f64 = b.iter().map(|y| y * y).sum::<f64>().sqrt();
    diff / norm
}

pub fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Exact state after holding `tau` for `dt` from `(q, qd)`: classical RK4 on
/// `qdd = forward_dynamics(q, qd, tau)` with `n` steps (an independent integrator).
pub fn rk4(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
    dt: f64,
    n: usize,
) -> (DVector<f64>, DVector<f64>) {
    let mut fd = |q: &DVector<f64>, qd: &DVector<f64>| {
        dynamics::forward_dynamics(model, data, q.as_slice(), qd.as_slice(), tau)
            .unwrap()
            .clone()
    };
    let h = dt / n as f64;
    let mut q = DVector::from_column_slice(q);
    let mut v = DVector::from_column_slice(qd);
    for _ in 0..n {
        let k1q = v.clone();
        let k1v = fd(&q, &v);
        let k2q = &v + &k1v * (h / 2.0);
        let k2v = fd(&(&q + &k1q * (h / 2.0)), &k2q);
        let k3q = &v + &k2v * (h / 2.0);
        let k3v = fd(&(&q + &k2q * (h / 2.0)), &k3q);
        let k4q = &v + &k3v * h;
        let k4v = fd(&(&q + &k3q * h), &k4q);
        q += (k1q + &k2q * 2.0 + &k3q * 2.0 + k4q) * (h / 6.0);
        v += (k1v + k2v * 2.0 + k3v * 2.0 + k4v) * (h / 6.0);
    }
    (q, v)
}

/// A single body on one joint at the world origin, moving along (or about) `axis`, with its
/// centre of mass at `com` and a diagonal inertia `diag` about it.
pub fn one_joint(
    kind: JointKind,
    axis: Vector3<f64>,
    mass: f64,
    com: Vector3<f64>,
    diag: Vector3<f64>,
    friction: f64,
    damping: f64,
) -> Model {
    let body = Body {
        joint_name: "joint".into(),
        link_name: "link".into(),
        kind,
        parent: None,
        parent_from_joint: Isometry3::identity(),
        axis: Unit::new_normalize(axis),
        limits: JointLimits {
            lower: f64::NEG_INFINITY,
            upper: f64::INFINITY,
            effort: 100.0,
            velocity: 10.0,
        },
        friction,
        damping,
        inertia: RigidInertia {
            mass,
            com,
            inertia_about_com: Matrix3::from_diagonal(&diag),
        },
    };
    let tool = Frame {
        name: "link".into(),
        body: 0,
        body_from_frame: Isometry3::identity(),
    };
    Model::new("one_joint", vec![body], tool).unwrap()
}
