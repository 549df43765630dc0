//! The trajectory sampler, re-checked independently: every sampled path is evaluated at every
//! control step with the UR5's standard DH kinematics (written out here from the published
//! table, not from the URDF or the `dynamics` crate), and its Jacobian is checked to stay
//! away from rank loss.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use idlearn_controllers as controllers;

use crate::rng as seeded;
use controllers::trajectory::{PAPER_DURATION, PAPER_STEPS};
use controllers::{Quintic, TrajectorySampler, WorkspaceMargins};
use nalgebra::{Matrix4, Vector3};

use crate::robots::ur5 as model;

/// UR5 standard DH table (Universal Robots): (a, d, alpha).
const DH: [(f64, f64, f64); 6] = [
    (0.0, 0.089159, std::f64::consts::FRAC_PI_2),
    (-0.425, 0.0, 0.0),
    (-0.39225, 0.0, 0.0),
    (0.0, 0.10915, std::f64::consts::FRAC_PI_2),
    (0.0, 0.09465, -std::f64::consts::FRAC_PI_2),
    (0.0, 0.0823, 0.0),
];

/// Base-from-DH-frame-i transforms, i = 0 ..= 6 (frame 0 the base).
pub(crate) fn dh_frames(q: &[f64]) -> Vec<Matrix4<f64>> {
    let mut frames = vec![Matrix4::identity()];
    for (i, &(a, d, alpha)) in DH.iter().enumerate() {
        let (ct, st) = (q[i].cos(), q[i].sin());
        let (ca, sa) = (alpha.cos(), alpha.sin());
        #[rustfmt::skip]
        let t = Matrix4::new(
            ct, -st * ca,  st * sa, a * ct,
            st,  ct * ca, -ct * sa, a * st,
            0.0,      sa,       ca,      d,
            0.0,     0.0,      0.0,    1.0,
        );
        let next = frames[i] * t;
        frames.push(next);
    }
    frames
}

pub(crate) fn origin(t: &Matrix4<f64>) -> Vector3<f64> {
    Vector3::new(t[(0, 3)], t[(1, 3)], t[(2, 3)])
}

fn z_axis(t: &Matrix4<f64>) -> Vector3<f64> {
    Vector3::new(t[(0, 2)], t[(1, 2)], t[(2, 2)])
}

struct Measures {
    sin_wrist: f64,
    sin_elbow: f64,
    shoulder: f64,
    reach: f64,
    height: f64,
}

/// The margins' quantities from DH kinematics: the wrist centre is DH frame 5's origin (on the
/// axes of joints 5 and 6), the shoulder is DH frame 1's origin, the tool is DH frame 6.
fn measure_dh(q: &[f64]) -> Measures {
    let f = dh_frames(q);
    let wrist_centre = origin(&f[5]);
    let tool = origin(&f[6]);
    let normal = z_axis(&f[0]).cross(&z_axis(&f[1])).normalize();
    Measures {
        sin_wrist: q[4].sin().abs(),
        sin_elbow: q[2].sin().abs(),
        shoulder: normal.dot(&wrist_centre).abs(),
        reach: (tool - origin(&f[1])).norm(),
        height: tool.z.min(wrist_centre.z),
    }
}

#[test]
fn dh_kinematics_agree_with_the_model() {
    // guards the independent check itself: the URDF is the DH chain, tool0 is DH frame 6
    let model = model();
    let mut data = dynamics::Data::new(&model);
    let mut rng = seeded(1, &[]);
    for _ in 0..20 {
        let q: Vec<f64> = (0..6)
            .map(|_| rand::Rng::random_range(&mut rng, -3.0..3.0))
            .collect();
        dynamics::forward_kinematics(&model, &mut data, &q).unwrap();
        let dh = origin(&dh_frames(&q)[6]);
        assert!((data.world_from_tool.translation.vector - dh).norm() < 1e-12);
    }
}

/// Re-checks `path` at every control step against `margins` with the DH kinematics and returns
/// the smallest `|det J|` of the tool Jacobian along it.
pub(crate) fn assert_keeps_margins(
    model: &dynamics::Model,
    path: &Quintic,
    margins: &WorkspaceMargins,
    label: &str,
) -> f64 {
    let mut data = dynamics::Data::new(model);
    let mut q = [0.0; 6];
    let (mut qd, mut qdd) = ([0.0f64; 6], [0.0f64; 6]);
    let mut smallest_det = f64::INFINITY;
    for k in 0..=path.steps() {
        path.sample(path.time_of_step(k), &mut q, &mut qd, &mut qdd)
            .unwrap();
        let m = measure_dh(&q);
        assert!(
            m.sin_wrist >= margins.min_abs_sin_wrist,
            "wrist, {label} step {k}"
        );
        assert!(
            m.sin_elbow >= margins.min_abs_sin_elbow,
            "elbow, {label} step {k}"
        );
        assert!(
            m.shoulder >= margins.min_shoulder_distance,
            "shoulder, {label} step {k}"
        );
        assert!(
            m.reach >= margins.min_reach && m.reach <= margins.max_reach,
            "reach {}, {label} step {k}",
            m.reach
        );
        assert!(m.height >= margins.min_height, "height, {label} step {k}");
        for j in 0..6 {
            assert!(qd[j].abs() <= margins.max_speed_fraction * 3.15 + 1e-12);
            assert!(qdd[j].abs() <= margins.max_acceleration + 1e-12);
        }
        let jac = dynamics::tool_jacobian(model, &mut data, &q).unwrap();
        let square = nalgebra::Matrix6::from_iterator(jac.iter().copied());
        smallest_det = smallest_det.min(square.determinant().abs());
    }
    smallest_det
}

/// The smallest `|det J|` the margins allow: the UR5's `|det J| = |a2·a3·sin q3·sin q5| ·
/// (shoulder distance)` (see `jacobian_determinant_factors_into_the_three_singularities`), so
/// the margins bound it from below by 0.425 · 0.39225 · 0.2 · 0.2 · 0.1 at the defaults.
pub(crate) fn smallest_determinant(margins: &WorkspaceMargins) -> f64 {
    0.425
        * 0.39225
        * margins.min_abs_sin_elbow
        * margins.min_abs_sin_wrist
        * margins.min_shoulder_distance
}

#[test]
fn sampled_paths_respect_every_margin_at_every_step() {
    let model = model();
    let margins = WorkspaceMargins::default();
    let mut sampler = TrajectorySampler::paper(&model).unwrap();
    let mut smallest_det = f64::INFINITY;
    for index in 0..12 {
        let mut rng = seeded(42, &[0, index]);
        let path = sampler.sample(&mut rng).unwrap();
        assert_eq!(
            (path.duration(), path.steps()),
            (PAPER_DURATION, PAPER_STEPS)
        );
        let label = format!("path {index}");
        smallest_det = smallest_det.min(assert_keeps_margins(&model, &path, &margins, &label));
    }
    let bound = smallest_determinant(&margins);
    assert!(
        smallest_det >= bound * (1.0 - 1e-9),
        "min |det J| {smallest_det:e} < {bound:e}"
    );
}

#[test]
fn jacobian_determinant_factors_into_the_three_singularities() {
    // The product of the three margin quantities is the UR5's Jacobian determinant, so the
    // margins are the right ones: each factor vanishing is exactly one singularity.
    let model = model();
    let mut data = dynamics::Data::new(&model);
    let mut rng = seeded(3, &[]);
    for _ in 0..50 {
        let q: Vec<f64> = (0..6)
            .map(|_| rand::Rng::random_range(&mut rng, -3.0..3.0))
            .collect();
        let jac = dynamics::tool_jacobian(&model, &mut data, &q).unwrap();
        let det = nalgebra::Matrix6::from_iterator(jac.iter().copied())
            .determinant()
            .abs();
        let m = measure_dh(&q);
        let factored = 0.425 * 0.39225 * m.sin_elbow * m.sin_wrist * m.shoulder;
        assert!(
            (det - factored).abs() < 1e-12,
            "det {det:e} vs {factored:e}"
        );
    }
}

#[test]
fn same_seed_same_path_other_seed_other_path() {
    let model = model();
    let mut sampler = TrajectorySampler::paper(&model).unwrap();
    let a = sampler.sample(&mut seeded(5, &[1, 0])).unwrap();
    let b = sampler.sample(&mut seeded(5, &[1, 0])).unwrap();
    let c = sampler.sample(&mut seeded(6, &[1, 0])).unwrap();
    let d = sampler.sample(&mut seeded(5, &[1, 1])).unwrap();
    assert_eq!(a, b);
    assert_ne!(a, c);
    assert_ne!(a, d);
}

#[test]
fn held_joints_keep_their_start_angle_and_the_others_still_move() {
    let model = model();
    let mut held = TrajectorySampler::paper(&model)
        .unwrap()
        .holding(&[1, 5])
        .unwrap();
    let mut moved = [0.0f64; 6];
    for k in 0..8 {
        let rng = || seeded(3, &[1, k]);
        let path = held.sample(&mut rng()).unwrap();
        for ((m, target), start) in moved.iter_mut().zip(path.target()).zip(path.start()) {
            *m = m.max((target - start).abs());
        }
        assert_eq!(path.target()[1], path.start()[1]);
        assert_eq!(path.target()[5], path.start()[5]);
    }
    for j in [0, 2, 3, 4] {
        assert!(moved[j] > 0.1, "joint {j} never moved: {moved:?}");
    }
    assert!(matches!(
        TrajectorySampler::paper(&model).unwrap().holding(&[6]),
        Err(controllers::ControllerError::InvalidParameter {
            what: "hold_joints",
            ..
        })
    ));
}
