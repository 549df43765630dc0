//! What fuzzing the URDF builder (`fuzz/`, target `urdf_model`, see `fuzz/README.md`) and
//! replaying its seeds turned up, pinned under `cargo test`, each test named after the bug it
//! pins; and the target's seeds, replayed through the identity the target checks.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::common;

use dynamics::{Data, DynamicsError, JointKind, Model, crba, nonlinear_effects, rnea};

const FUZZ_SEEDS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../fuzz/seeds/urdf_model");

/// The UR5 with `block` added as the last child of `<robot>`.
fn ur5_with(block: &str) -> String {
    let xml = common::ur5_xml();
    assert!(xml.contains("</robot>"));
    xml.replacen("</robot>", &format!("{block}</robot>"), 1)
}

/// A `<gazebo>` block (urdf-rs ignores it) holding `depth` nested `<x>` elements, so the
/// deepest `<x>` sits at level `depth + 2` of the document.
fn gazebo_nested(depth: usize) -> String {
    format!(
        "<gazebo>{}{}</gazebo>",
        "<x>".repeat(depth),
        "</x>".repeat(depth)
    )
}

#[test]
fn deep_xml_nesting_is_an_error_not_a_stack_overflow() {
    // urdf-rs walks the parsed XML tree with one stack frame per level: 100 000 levels aborted
    // the whole process. A 256 KiB stack makes the abort certain should the guard go.
    let xml = ur5_with(&gazebo_nested(100_000));
    let result = std::thread::Builder::new()
        .stack_size(256 * 1024)
        .spawn(move || Model::from_urdf_str(&xml, "tool0").map(|m| m.nq()))
        .unwrap()
        .join()
        .unwrap();
    assert!(
        matches!(result, Err(DynamicsError::NestingTooDeep { limit: 64, ref element }) if element == "x"),
        "{result:?}"
    );
}

#[test]
fn nesting_up_to_the_limit_builds_the_same_model() {
    // robot (1) > gazebo (2) > 62 x: 64 levels, accepted and ignored by urdf-rs
    let plain = common::ur5();
    let deep = Model::from_urdf_str(&ur5_with(&gazebo_nested(62)), "tool0").unwrap();
    assert_eq!(deep.bodies(), plain.bodies());
    assert_eq!(deep.tool(), plain.tool());
    // one level more is refused, at the first element past the limit
    let over = Model::from_urdf_str(&ur5_with(&gazebo_nested(63)), "tool0");
    assert!(
        matches!(over, Err(DynamicsError::NestingTooDeep { ref element, .. }) if element == "x"),
        "{over:?}"
    );
    // elements inside comments are no levels
    let commented = format!("<!--{}-->", "<x>".repeat(100));
    assert!(Model::from_urdf_str(&ur5_with(&commented), "tool0").is_ok());
}

#[test]
fn bodies_are_numbered_depth_first_in_file_order() {
    // The builder numbered all children of a link at once, the last in the file first:
    // this tree came out jb, ja, jc instead of Pinocchio's depth-first ja, jc, jb.
    let inertial = r#"<inertial><mass value="1"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>"#;
    let joint = |name: &str, parent: &str, child: &str| {
        format!(
            r#"<joint name="{name}" type="revolute"><parent link="{parent}"/>
            <child link="{child}"/><origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/>
            <limit lower="-3" upper="3" effort="10" velocity="2"/></joint>"#
        )
    };
    let xml = format!(
        r#"<robot name="t"><link name="world"/><link name="a">{inertial}</link>
        <link name="b">{inertial}</link><link name="tool0">{inertial}</link>{}{}{}</robot>"#,
        joint("ja", "world", "a"),
        joint("jb", "world", "b"),
        joint("jc", "a", "tool0"),
    );
    let model = Model::from_urdf_str(&xml, "tool0").unwrap();
    let joints: Vec<_> = model.joint_names().collect();
    assert_eq!(joints, ["ja", "jc", "jb"]);
    let parents: Vec<_> = model.bodies().iter().map(|b| b.parent).collect();
    assert_eq!(parents, [None, Some(0), None]);
    assert_eq!(model.tool().body, 1);
}

#[test]
fn tree_seed_builds_and_rnea_equals_m_qdd_plus_nle() {
    let xml = std::fs::read_to_string(format!("{FUZZ_SEEDS}/tree.urdf")).unwrap();
    let model = Model::from_urdf_str(&xml, "tool0").unwrap();
    // depth first from the world, children in file order: j1, then j2 and j3 under `arm`
    let joints: Vec<_> = model.joint_names().collect();
    assert_eq!(joints, ["j1", "j2", "j3"]);
    let kinds: Vec<_> = model.bodies().iter().map(|b| b.kind).collect();
    assert_eq!(
        kinds,
        [
            JointKind::Revolute,
            JointKind::Prismatic,
            JointKind::Revolute
        ]
    );
    assert_eq!(model.bodies()[1].parent, Some(0));
    assert_eq!(model.bodies()[2].parent, Some(0));
    // RBDA (5.6)/(6.4): RNEA and CRBA + nonlinear effects are separate algorithms
    let mut data = Data::new(&model);
    let (q, qd, qdd) = ([0.4, -0.2, 1.1], [0.7, -1.3, 0.5], [-2.0, 0.9, 3.1]);
    let tau = rnea(&model, &mut data, &q, &qd, &qdd).unwrap().clone();
    let nle = nonlinear_effects(&model, &mut data, &q, &qd)
        .unwrap()
        .clone();
    let mass = crba(&model, &mut data, &q).unwrap().clone();
    let expected = &mass * nalgebra::DVector::from_column_slice(&qdd) + nle;
    assert!((tau - expected).amax() < 1e-12);
}
