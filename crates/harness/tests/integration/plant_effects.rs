//! Each plant effect of a realism profile alone, against the dynamics it adds: the armature
//! makes the first step's acceleration `forward_dynamics` with that armature, viscous friction
//! changes it by `M⁻¹(−b·qd)`, the Stribeck rise holds at rest a torque between the Coulomb
//! bound `F` and `F + F_s`, which Coulomb friction alone lets slide, and each of the inertia
//! spreads alone moves the plant off the model.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use dynamics::{Data, Model};
use harness::JointValues;
use harness::realism::PlantError;
use harness::{ClosedLoop, ControllerKind, NamedCase, Realism, RunOptions};
use nalgebra::DVector;

use crate::common;

/// The UR5 profile's armature (kg·m²), viscous friction (N·m·s/rad) and Stribeck excess (N·m).
const ARMATURE: [f64; 6] = [0.653, 0.653, 0.653, 0.122, 0.122, 0.122];
const VISCOUS: [f64; 6] = [4.75, 10.73, 3.82, 2.95, 1.14, 1.88];
const STRIBECK: [f64; 6] = [1.5, 1.5, 1.2, 0.45, 0.45, 0.45];

/// A torque that moves every joint from trajectory 0's start (N·m), within the effort limits.
const TAU: [f64; 6] = [5.0, -20.0, 10.0, 2.0, -1.0, 0.5];

/// A profile whose only effect is `plant`.
fn plant_only(plant: PlantError) -> Realism {
    Realism {
        name: "effect".to_owned(),
        plant,
        ..Realism::ideal()
    }
}

/// The UR5 on `realism` with `substeps` plant substeps a control step.
fn harness(realism: Realism, substeps: usize) -> ClosedLoop {
    let options = RunOptions {
        realism,
        substeps,
        ..RunOptions::default()
    };
    common::ur5_setup(options, &[ControllerKind::Backstepping])
        .closed_loop()
        .clone()
}

/// The plant's model without any effect: the URDF model carrying the case's payload.
fn loaded(h: &ClosedLoop, case: &NamedCase) -> Model {
    let mut model = h.model().clone();
    model
        .set_payload(case.case.payload_at(0).to_payload())
        .unwrap();
    model
}

/// Trajectory 0's start, and the state after `steps` steps of `tau` from it.
fn after_steps(
    h: &ClosedLoop,
    case: &NamedCase,
    tau: &[f64],
    steps: usize,
) -> (Vec<f64>, sim::State) {
    let mut episode = h.episode(case, 0, 0).unwrap();
    let start = episode.state().q.as_slice().to_vec();
    for _ in 0..steps {
        episode.step(tau).unwrap();
    }
    (start, episode.state().clone())
}

fn relative_error(a: &[f64], b: &[f64]) -> f64 {
    let diff: f64 = a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum();
    let norm: f64 = b.iter().map(|y| y * y).sum();
    (diff / norm).sqrt()
}

/// With one substep from rest, the step's acceleration is `(M + diag(a))⁻¹ (tau − g)`.
#[test]
fn armature_alone_gives_forward_dynamics_with_that_armature() {
    let h = harness(
        plant_only(PlantError {
            armature: JointValues::PerJoint(ARMATURE.to_vec()),
            ..PlantError::default()
        }),
        1,
    );
    let case = common::case(1);
    let (start, after) = after_steps(&h, &case, &TAU, 1);
    let mut model = loaded(&h, &case);
    let bare = dynamics::forward_dynamics(&model, &mut Data::new(&model), &start, &[0.0; 6], &TAU)
        .unwrap()
        .as_slice()
        .to_vec();
    model.set_armature(&ARMATURE).unwrap();
    let expected =
        dynamics::forward_dynamics(&model, &mut Data::new(&model), &start, &[0.0; 6], &TAU)
            .unwrap()
            .as_slice()
            .to_vec();
    let error = relative_error(after.qdd.as_slice(), &expected);
    assert!(error < 1e-9, "relative error {error:e}");
    let effect = relative_error(&bare, &expected);
    assert!(
        effect > 0.1,
        "the armature changes the acceleration: {effect}"
    );
}

/// Rapier's damping is implicit over a substep: with one substep from rest,
/// `M qdd = tau − g − b·qd` with `qd` the velocity the step ends at, so the acceleration is
/// the ideal arm's plus `M⁻¹(−b·qd)`.
#[test]
fn viscous_friction_alone_changes_the_acceleration_by_m_inverse_b_qd() {
    let h = harness(
        plant_only(PlantError {
            viscous: JointValues::PerJoint(VISCOUS.to_vec()),
            ..PlantError::default()
        }),
        1,
    );
    let case = common::case(1);
    let (start, after) = after_steps(&h, &case, &TAU, 1);
    let (ideal_start, ideal) = after_steps(&harness(Realism::ideal(), 1), &case, &TAU, 1);
    assert_eq!(start, ideal_start);
    let model = loaded(&h, &case);
    let mass = dynamics::crba(&model, &mut Data::new(&model), &start)
        .unwrap()
        .clone();
    let force = -DVector::from_column_slice(&VISCOUS).component_mul(&after.qd);
    let change = mass.cholesky().unwrap().solve(&force);
    let expected = &ideal.qdd + &change;
    let error = relative_error(after.qdd.as_slice(), expected.as_slice());
    assert!(error < 1e-9, "relative error {error:e}");
    let effect = change.norm() / ideal.qdd.norm();
    assert!(
        effect > 1e-2,
        "the friction changes the acceleration: {effect}"
    );
}

/// Gravity at trajectory 0's start plus, on joint `j`, `F_j + share·F_s,j` (of sign `±`
/// alternating with `j`).
fn beyond_gravity(
    h: &ClosedLoop,
    case: &NamedCase,
    start: &[f64],
    j: usize,
    share: f64,
) -> Vec<f64> {
    let friction = case.case.friction_of(6).unwrap();
    let model = loaded(h, case);
    let mut tau = dynamics::rnea(&model, &mut Data::new(&model), start, &[0.0; 6], &[0.0; 6])
        .unwrap()
        .as_slice()
        .to_vec();
    let sign = if j.is_multiple_of(2) { 1.0 } else { -1.0 };
    tau[j] += sign * (friction[j] + share * STRIBECK[j]);
    tau
}

#[test]
fn the_stribeck_rise_alone_holds_at_rest_what_coulomb_friction_lets_slide() {
    let substeps = RunOptions::default().substeps;
    let stribeck = harness(
        plant_only(PlantError {
            stribeck_static: JointValues::PerJoint(STRIBECK.to_vec()),
            stribeck_velocity: JointValues::All(0.02),
            ..PlantError::default()
        }),
        substeps,
    );
    let coulomb = harness(Realism::ideal(), substeps);
    // case 3: Coulomb friction on every joint
    let case = common::case(3);
    assert!(case.case.friction_of(6).unwrap().iter().all(|&f| f > 0.0));
    let start = after_steps(&stribeck, &case, &TAU, 0).0;
    // joint j's speed after 2 steps (6.5 ms: a free wrist 3 soon turns fast)
    let speed = |h: &ClosedLoop, tau: &[f64], j: usize| {
        let (_, after) = after_steps(h, &case, tau, 2);
        after.qd[j].abs()
    };
    for j in 0..6 {
        let hold = beyond_gravity(&stribeck, &case, &start, j, 0.5);
        let sliding = speed(&coulomb, &hold, j);
        // Rapier's friction solve, coupled through the mass matrix, leaves a creep of about
        // 1e-8 of the sliding speed
        let held = speed(&stribeck, &hold, j);
        assert!(
            held < 1e-6 * sliding,
            "joint {j}: held at {held:e}, slides at {sliding:e}"
        );
        // above F + F_s it breaks away, from rest against F + F_s: as the Coulomb arm at F_s/2
        let breakaway = speed(
            &stribeck,
            &beyond_gravity(&stribeck, &case, &start, j, 1.5),
            j,
        );
        assert!(
            breakaway > 0.5 * sliding,
            "joint {j}: broke away at {breakaway:e}, not {sliding:e}"
        );
    }
}

#[test]
fn each_inertia_spread_alone_moves_the_plant_off_the_model() {
    let case = common::case(1);
    let ideal = after_steps(&harness(Realism::ideal(), 1), &case, &TAU, 1).1;
    for (what, spread) in [
        (
            "mass",
            PlantError {
                mass: 0.05,
                ..PlantError::default()
            },
        ),
        (
            "com",
            PlantError {
                com: 0.01,
                ..PlantError::default()
            },
        ),
        (
            "inertia",
            PlantError {
                inertia: 0.25,
                ..PlantError::default()
            },
        ),
    ] {
        let after = after_steps(&harness(plant_only(spread), 1), &case, &TAU, 1).1;
        let gap = relative_error(after.qdd.as_slice(), ideal.qdd.as_slice());
        assert!(gap > 1e-4, "the {what} spread alone: {gap:e}");
    }
}
