//! Shared helpers of the integration tests: the UR5, random kinematic trees built in code, and
//! finite differences.
#![allow(dead_code, clippy::unwrap_used, clippy::expect_used)]

use dynamics::{Body, Data, Frame, JointKind, JointLimits, Model, RigidInertia};
use nalgebra::{DMatrix, Isometry3, Matrix3, Translation3, Unit, UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

pub const UR5_PATH: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/ur5/ur5.urdf");

pub fn ur5() -> Model {
    Model::from_urdf_file(UR5_PATH, "tool0").unwrap()
}

pub fn ur5_xml() -> String {
    std::fs::read_to_string(UR5_PATH).unwrap()
}

pub fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

pub fn uniform(rng: &mut ChaCha8Rng, n: usize, scale: f64) -> Vec<f64> {
    (0..n).map(|_| rng.random_range(-scale..scale)).collect()
}

pub fn random_rotation(rng: &mut ChaCha8Rng) -> UnitQuaternion<f64> {
    let axis = random_unit(rng);
    UnitQuaternion::from_axis_angle(&axis, rng.random_range(-3.1..3.1))
}

pub fn random_unit(rng: &mut ChaCha8Rng) -> Unit<Vector3<f64>> {
    loop {
        let v = Vector3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        );
        if v.norm() > 0.1 {
            return Unit::new_normalize(v);
        }
    }
}

/// A physically valid inertia: a uniform box of random size, rotated at random.
pub fn random_inertia(rng: &mut ChaCha8Rng) -> RigidInertia {
    let mass = rng.random_range(0.5..5.0);
    let [a, b, c]: [f64; 3] = std::array::from_fn(|_| rng.random_range(0.02..0.4));
    let principal = Matrix3::from_diagonal(&Vector3::new(
        mass * (b * b + c * c) / 12.0,
        mass * (a * a + c * c) / 12.0,
        mass * (a * a + b * b) / 12.0,
    ));
    let r = random_rotation(rng).to_rotation_matrix();
    RigidInertia {
        mass,
        com: Vector3::from_vec(uniform(rng, 3, 0.3)),
        inertia_about_com: r.matrix() * principal * r.matrix().transpose(),
    }
}

/// A random tree of `n` bodies (a chain when `branching` is false): random placements, unit
/// axes (some exactly x, y, z or negative), some prismatic joints, valid inertias.
pub fn random_tree(seed: u64, n: usize, branching: bool) -> Model {
    let mut rng = rng(seed);
    let bodies = (0..n)
        .map(|i| {
            let parent = match i {
                0 => None,
                _ if branching && rng.random_bool(0.4) => Some(rng.random_range(0..i)),
                _ => Some(i - 1),
            };
            let axis = match rng.random_range(0..5) {
                0 => Vector3::x_axis(),
                1 => Vector3::y_axis(),
                2 => Vector3::z_axis(),
                3 => -Vector3::z_axis(),
                _ => random_unit(&mut rng),
            };
            let kind = if rng.random_bool(0.3) {
                JointKind::Prismatic
            } else {
                JointKind::Revolute
            };
            Body {
                joint_name: format!("joint_{i}"),
                link_name: format!("link_{i}"),
                kind,
                parent,
                parent_from_joint: Isometry3::from_parts(
                    Translation3::from(Vector3::from_vec(uniform(&mut rng, 3, 0.5))),
                    random_rotation(&mut rng),
                ),
                axis,
                limits: JointLimits {
                    lower: -3.0,
                    upper: 3.0,
                    effort: 100.0,
                    velocity: 3.0,
                },
                friction: 0.0,
                damping: 0.0,
                inertia: random_inertia(&mut rng),
            }
        })
        .collect();
    let tool = Frame {
        name: "tool".into(),
        body: n - 1,
        body_from_frame: Isometry3::from_parts(
            Translation3::new(0.05, -0.02, 0.1),
            UnitQuaternion::from_euler_angles(0.3, 0.2, -0.4),
        ),
    };
    Model::new(format!("random_{seed}"), bodies, tool).unwrap()
}

/// The models every identity is checked on: the UR5, a random chain and a random tree.
pub fn test_models() -> Vec<Model> {
    vec![ur5(), random_tree(11, 8, false), random_tree(12, 9, true)]
}

pub fn mass_matrix(m: &Model, q: &[f64]) -> DMatrix<f64> {
    let mut d = Data::new(m);
    dynamics::crba(m, &mut d, q).unwrap().clone()
}

pub fn axpy(x: &[f64], h: f64, y: &[f64]) -> Vec<f64> {
    x.iter().zip(y).map(|(a, b)| a + h * b).collect()
}

/// Largest absolute entry of a difference.
pub fn max_abs(x: impl IntoIterator<Item = f64>) -> f64 {
    x.into_iter().fold(0.0, |acc: f64, v| acc.max(v.abs()))
}
