//! Locked joints: a `<mimic>` joint is held at its offset with a warning naming it, a joint the
//! caller locks is a fixed joint displaced to its position, and the locked model's dynamics are
//! the full model's at that position with the joint at rest (checked on the Franka Panda, whose
//! hand has a mimic finger; Pinocchio's `buildReducedModel` is compared in
//! `python/tests/test_locked_joints.py`).

#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::common;

use std::path::PathBuf;

use dynamics::{ArgumentError, Data, DynamicsError, LockReason, Model};

const TOOL: &str = "panda_hand_tcp";

fn panda_xml() -> String {
    let path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../assets/robots/panda/panda.urdf");
    std::fs::read_to_string(path).unwrap()
}

fn lock(name: &str, q: f64) -> (String, f64) {
    (name.to_owned(), q)
}

#[test]
fn a_mimic_joint_is_locked_at_its_offset_with_a_warning_naming_it() {
    let model = Model::from_urdf_str(&panda_xml(), TOOL).unwrap();
    assert_eq!(model.nq(), 8);
    assert_eq!(model.joint_names().last(), Some("panda_finger_joint1"));
    let [finger] = model.locked_joints() else {
        panic!("{:?}", model.locked_joints());
    };
    assert_eq!(
        (finger.name.as_str(), finger.position),
        ("panda_finger_joint2", 0.0)
    );
    assert_eq!(
        finger.reason,
        LockReason::Mimic {
            master: "panda_finger_joint1".into(),
            master_locked: false
        }
    );
    let warning = finger.warning().unwrap();
    assert!(warning.contains("panda_finger_joint2") && warning.contains("panda_finger_joint1"));

    // with its master locked the relation holds: both at 0.02, no warning
    let model =
        Model::from_urdf_str_locking(&panda_xml(), TOOL, &[lock("panda_finger_joint1", 0.02)])
            .unwrap();
    assert_eq!(model.nq(), 7);
    let positions: Vec<(&str, f64)> = model
        .locked_joints()
        .iter()
        .map(|l| (l.name.as_str(), l.position))
        .collect();
    assert_eq!(
        positions,
        [("panda_finger_joint1", 0.02), ("panda_finger_joint2", 0.02)]
    );
    assert!(model.locked_joints().iter().all(|l| l.warning().is_none()));
}

/// Locking the fingers at 0.02 m equals rewriting them as fixed joints whose origins are moved
/// 0.02 m along their axes.
#[test]
fn locked_prismatic_fingers_equal_fixed_joints_displaced_along_their_axes() {
    let xml = panda_xml();
    let locked =
        Model::from_urdf_str_locking(&xml, TOOL, &[lock("panda_finger_joint1", 0.02)]).unwrap();
    let rewritten = xml
        .replace(
            "<joint name=\"panda_finger_joint1\" type=\"prismatic\">",
            "<joint name=\"panda_finger_joint1\" type=\"fixed\">",
        )
        .replace(
            "<joint name=\"panda_finger_joint2\" type=\"prismatic\">",
            "<joint name=\"panda_finger_joint2\" type=\"fixed\">",
        )
        .replace("<mimic joint=\"panda_finger_joint1\" />", "");
    let (first, rest) = rewritten.split_once("xyz=\"0 0 0.0584\"").unwrap();
    let rewritten = format!("{first}xyz=\"0 0.02 0.0584\"{rest}").replacen(
        "xyz=\"0 0 0.0584\"",
        "xyz=\"0 -0.02 0.0584\"",
        1,
    );
    let fixed = Model::from_urdf_str(&rewritten, TOOL).unwrap();
    assert_eq!(fixed.nq(), 7);
    assert!(fixed.locked_joints().is_empty());
    let (mut a, mut b) = (Data::new(&locked), Data::new(&fixed));
    let mut rng = common::rng(8);
    for _ in 0..5 {
        let q = common::uniform(&mut rng, 7, 2.0);
        let qd = common::uniform(&mut rng, 7, 2.0);
        let qdd = common::uniform(&mut rng, 7, 2.0);
        let ta = dynamics::rnea(&locked, &mut a, &q, &qd, &qdd)
            .unwrap()
            .clone();
        let tb = dynamics::rnea(&fixed, &mut b, &q, &qd, &qdd)
            .unwrap()
            .clone();
        assert!((ta - tb).amax() < 1e-12);
    }
}

/// A revolute joint locked at 0.3 rad: the other joints' torques are the full model's with that
/// joint at 0.3 and at rest.
#[test]
fn a_locked_revolute_joint_is_the_full_model_with_that_joint_at_rest() {
    let xml = panda_xml();
    let full = Model::from_urdf_str(&xml, TOOL).unwrap();
    let locked = Model::from_urdf_str_locking(&xml, TOOL, &[lock("panda_joint4", 0.3)]).unwrap();
    assert_eq!(locked.nq(), full.nq() - 1);
    let (mut a, mut b) = (Data::new(&locked), Data::new(&full));
    let mut rng = common::rng(9);
    let insert = |v: &[f64], at: f64| -> Vec<f64> {
        let mut out = v.to_vec();
        out.insert(3, at);
        out
    };
    for _ in 0..5 {
        let q = common::uniform(&mut rng, 7, 2.0);
        let qd = common::uniform(&mut rng, 7, 2.0);
        let qdd = common::uniform(&mut rng, 7, 2.0);
        let tau = dynamics::rnea(&locked, &mut a, &q, &qd, &qdd)
            .unwrap()
            .clone();
        let tau_full = dynamics::rnea(
            &full,
            &mut b,
            &insert(&q, 0.3),
            &insert(&qd, 0.0),
            &insert(&qdd, 0.0),
        )
        .unwrap()
        .clone();
        let mut others = tau_full.as_slice().to_vec();
        others.remove(3);
        let scale = 1.0 + tau.amax();
        for (x, y) in tau.iter().zip(&others) {
            assert!((x - y).abs() < 1e-12 * scale, "{x} vs {y}");
        }
    }
}

#[test]
fn a_lock_that_cannot_be_done_is_a_typed_error_naming_the_joint() {
    let xml = panda_xml();
    let build = |locks: &[(String, f64)]| Model::from_urdf_str_locking(&xml, TOOL, locks).map(drop);
    let err = build(&[lock("panda_joint9", 0.0)]).unwrap_err();
    assert!(
        matches!(err, DynamicsError::UnknownJoint { ref name, .. } if name == "panda_joint9"),
        "{err}"
    );
    let err = build(&[lock("panda_joint8", 0.0)]).unwrap_err();
    assert!(
        matches!(err, DynamicsError::CannotLock { .. }) && err.to_string().contains("fixed"),
        "{err}"
    );
    let err = build(&[lock("panda_finger_joint2", 0.01)]).unwrap_err();
    assert!(
        err.to_string().contains("mimics `panda_finger_joint1`"),
        "{err}"
    );
    let err = build(&[lock("panda_joint1", f64::NAN)]).unwrap_err();
    assert!(
        matches!(
            err,
            DynamicsError::Argument(ArgumentError::NonFinite { .. })
        ) && err.to_string().contains("panda_joint1"),
        "{err}"
    );
    let orphan = xml.replace(
        "<mimic joint=\"panda_finger_joint1\" />",
        "<mimic joint=\"nope\" />",
    );
    let err = Model::from_urdf_str(&orphan, TOOL).unwrap_err();
    assert!(
        err.to_string().contains("`nope`") && err.to_string().contains("panda_finger_joint2"),
        "{err}"
    );
}

/// The mimic relation `q = multiplier · q_master + offset`, with the master free (at 0) and
/// locked.
#[test]
fn a_mimic_joint_follows_its_multiplier_and_offset() {
    let xml = panda_xml().replace(
        "<mimic joint=\"panda_finger_joint1\" />",
        "<mimic joint=\"panda_finger_joint1\" multiplier=\"2\" offset=\"0.005\" />",
    );
    let position = |locks: &[(String, f64)]| {
        let model = Model::from_urdf_str_locking(&xml, TOOL, locks).unwrap();
        let finger = model.locked_joints().last().unwrap().clone();
        assert_eq!(finger.name, "panda_finger_joint2");
        finger.position
    };
    assert_eq!(position(&[]), 0.005);
    assert!((position(&[lock("panda_finger_joint1", 0.01)]) - 0.025).abs() < 1e-15);
}
