//! Agreement with Pinocchio 4.1 (an independent implementation) to 1e-10 on the UR5 and on
//! random URDF trees: RNEA, CRBA, forward dynamics (against ABA), the tool Jacobian and
//! forward kinematics of every body and of the tool.
//!
//! The fixture was generated, from the repository root, by
//! `.venv/bin/python python/tools/gen_pinocchio_fixture.py > crates/dynamics/tests/fixtures/pinocchio.json`;
//! it holds the URDF text of every model, so the models here are built from the same bytes.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::collections::HashMap;

use dynamics::{Data, Model};
use nalgebra::{Isometry3, Matrix3, Vector3};
use serde::Deserialize;

const FIXTURE: &str = include_str!("../fixtures/pinocchio.json");
const TOL: f64 = 1e-10;

#[derive(Deserialize)]
struct Fixture {
    models: Vec<Case>,
}

#[derive(Deserialize)]
struct Case {
    name: String,
    urdf: String,
    tool: String,
    states: Vec<State>,
}

type ByJoint = HashMap<String, f64>;

#[derive(Deserialize)]
struct Pose {
    rotation: [[f64; 3]; 3],
    translation: [f64; 3],
}

#[derive(Deserialize)]
struct State {
    q: ByJoint,
    qd: ByJoint,
    qdd: ByJoint,
    tau: ByJoint,
    tau_in: ByJoint,
    aba_qdd: ByJoint,
    mass_matrix: HashMap<String, ByJoint>,
    tool_jacobian: HashMap<String, [f64; 6]>,
    world_from_body: HashMap<String, Pose>,
    world_from_tool: Pose,
}

/// `|got - expected| <= TOL * max(1, |expected|)`, entry by entry.
fn close(what: &str, got: f64, expected: f64) {
    assert!(
        (got - expected).abs() <= TOL * expected.abs().max(1.0),
        "{what}: {got} vs Pinocchio {expected}"
    );
}

fn close_pose(what: &str, got: &Isometry3<f64>, expected: &Pose) {
    let r = got.rotation.to_rotation_matrix();
    let e = Matrix3::from_fn(|i, j| expected.rotation[i][j]);
    assert!(
        (r.matrix() - e).amax() <= TOL,
        "{what} rotation: {r} vs {e}"
    );
    let p = got.translation.vector - Vector3::from(expected.translation);
    assert!(p.amax() <= TOL, "{what} translation off by {p}");
}

#[test]
fn agrees_with_pinocchio() {
    let fixture: Fixture = serde_json::from_str(FIXTURE).unwrap();
    assert_eq!(fixture.models.len(), 4);
    for case in &fixture.models {
        let m = Model::from_urdf_str(&case.urdf, &case.tool).unwrap();
        let names: Vec<String> = m.joint_names().map(str::to_owned).collect();
        let mut d = Data::new(&m);
        assert!(m.nq() >= 6);
        for (k, s) in case.states.iter().enumerate() {
            let ours = |v: &ByJoint| names.iter().map(|n| v[n]).collect::<Vec<_>>();
            let (q, qd, qdd) = (ours(&s.q), ours(&s.qd), ours(&s.qdd));
            let at = |what: &str| format!("{} state {k} {what}", case.name);

            let tau = dynamics::rnea(&m, &mut d, &q, &qd, &qdd).unwrap();
            for (i, n) in names.iter().enumerate() {
                close(&at(&format!("rnea {n}")), tau[i], s.tau[n]);
            }
            let mass = dynamics::crba(&m, &mut d, &q).unwrap();
            for (i, a) in names.iter().enumerate() {
                for (j, b) in names.iter().enumerate() {
                    close(
                        &at(&format!("crba {a},{b}")),
                        mass[(i, j)],
                        s.mass_matrix[a][b],
                    );
                }
            }
            let qdd_fd = dynamics::forward_dynamics(&m, &mut d, &q, &qd, &ours(&s.tau_in)).unwrap();
            for (i, n) in names.iter().enumerate() {
                close(
                    &at(&format!("forward dynamics {n}")),
                    qdd_fd[i],
                    s.aba_qdd[n],
                );
            }
            let jac = dynamics::tool_jacobian(&m, &mut d, &q).unwrap();
            for (i, n) in names.iter().enumerate() {
                for r in 0..6 {
                    close(
                        &at(&format!("jacobian {n} row {r}")),
                        jac[(r, i)],
                        s.tool_jacobian[n][r],
                    );
                }
            }
            dynamics::forward_kinematics(&m, &mut d, &q).unwrap();
            for (i, n) in names.iter().enumerate() {
                close_pose(
                    &at(&format!("body {n}")),
                    &d.world_from_body[i],
                    &s.world_from_body[n],
                );
            }
            close_pose(&at("tool"), &d.world_from_tool, &s.world_from_tool);
        }
    }
}
