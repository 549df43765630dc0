//! Every kind of bad input gets its typed error: malformed or inconsistent URDF, invalid
//! bodies given to `Model::new`, and bad joint-space arguments.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::common;

use common::*;
use dynamics::{ArgumentError, Data, DynamicsError, Model, Payload};
use nalgebra::{Matrix3, Vector3};

const INERTIAL: &str = r#"<inertial><origin xyz="0 0 0.1" rpy="0 0 0"/><mass value="1"/>
  <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.01"/></inertial>"#;

/// A valid two-joint arm; each test breaks one thing by editing the text.
fn arm() -> String {
    format!(
        r#"<robot name="arm">
  <link name="world"/>
  <link name="l1">{INERTIAL}</link>
  <link name="l2">{INERTIAL}</link>
  <link name="tool"/>
  <joint name="j1" type="revolute"><parent link="world"/><child link="l1"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="2"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0 0 0.3" rpy="0.5 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="10" velocity="2"/></joint>
  <joint name="j_tool" type="fixed"><parent link="l2"/><child link="tool"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/></joint>
</robot>"#
    )
}

fn build(xml: &str) -> Result<Model, DynamicsError> {
    Model::from_urdf_str(xml, "tool")
}

fn edit(from: &str, to: &str) -> Result<Model, DynamicsError> {
    let xml = arm();
    assert!(xml.contains(from), "test edit `{from}` does not apply");
    build(&xml.replacen(from, to, 1))
}

#[test]
fn the_unedited_arm_is_valid() {
    let m = build(&arm()).unwrap();
    assert_eq!(m.nq(), 2);
    assert_eq!(m.tool().body, 1);
}

#[test]
fn unreadable_file_and_malformed_xml() {
    assert!(matches!(
        Model::from_urdf_file("/nonexistent/robot.urdf", "tool"),
        Err(DynamicsError::Io { .. })
    ));
    assert!(matches!(
        build("<robot name='x'><link name='a'>"),
        Err(DynamicsError::MalformedUrdf { .. })
    ));
    // a type URDF does not define fails the parser, and the error still names the joint
    assert!(matches!(
        edit(r#"type="fixed""#, r#"type="weird""#),
        Err(DynamicsError::UnsupportedJoint { joint, kind }) if joint == "j_tool" && kind == "weird"
    ));
}

#[test]
fn tree_structure_errors() {
    assert!(matches!(
        edit(r#"<parent link="l1"/>"#, r#"<parent link="nope"/>"#),
        Err(DynamicsError::MissingLink { role: "parent", .. })
    ));
    assert!(matches!(
        edit(r#"<child link="tool"/>"#, r#"<child link="ghost"/>"#),
        Err(DynamicsError::MissingLink { role: "child", .. })
    ));
    // l1 becomes the child of j1 and of j_tool
    assert!(matches!(
        edit(r#"<child link="tool"/>"#, r#"<child link="l1"/>"#),
        Err(DynamicsError::MultipleParents { .. })
    ));
    // without j_tool, the tool link is a second root
    let j_tool = r#"<joint name="j_tool" type="fixed"><parent link="l2"/><child link="tool"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/></joint>"#;
    assert!(
        matches!(edit(j_tool, ""), Err(DynamicsError::MultipleRoots { ref roots }) if roots.len() == 2)
    );
    // l1 -> l2 -> l1: both have parents, so they cannot be reached from the root
    let looped = arm().replacen(
        r#"<parent link="world"/><child link="l1"/>"#,
        r#"<parent link="l2"/><child link="l1"/>"#,
        1,
    );
    assert!(matches!(
        build(&looped),
        Err(DynamicsError::KinematicLoop { .. })
    ));
    assert!(matches!(
        edit(r#"<link name="l2">"#, r#"<link name="l1">"#),
        Err(DynamicsError::DuplicateName { what: "link", .. })
    ));
    assert!(matches!(
        edit(r#"name="j2""#, r#"name="j1""#),
        Err(DynamicsError::DuplicateName { what: "joint", .. })
    ));
}

#[test]
fn unsupported_joint_types() {
    for kind in ["floating", "planar", "spherical"] {
        let r = edit(
            r#"name="j2" type="revolute""#,
            &format!(r#"name="j2" type="{kind}""#),
        );
        assert!(
            matches!(r, Err(DynamicsError::UnsupportedJoint { kind: ref k, .. }) if k == kind),
            "{kind}"
        );
    }
    // a mimic joint is not refused but locked (crates/dynamics/tests/locked.rs)
    let m = edit(
        r#"<axis xyz="0 1 0"/>"#,
        r#"<axis xyz="0 1 0"/><mimic joint="j1"/>"#,
    )
    .unwrap();
    let names: Vec<&str> = m.locked_joints().iter().map(|l| l.name.as_str()).collect();
    assert_eq!((m.nq(), names), (1, vec!["j2"]));
}

#[test]
fn inertial_errors() {
    let l2 = format!(r#"<link name="l2">{INERTIAL}</link>"#);
    // a moving link without <inertial> and nothing fixed to it that has mass
    let massless = arm().replacen(&l2, r#"<link name="l2"/>"#, 1);
    assert!(
        matches!(build(&massless), Err(DynamicsError::MasslessBody { ref link }) if link == "l2")
    );
    // ... is fine when a fixed child carries the mass, which is merged into the body
    let carried = massless.replacen(
        r#"<link name="tool"/>"#,
        &format!(r#"<link name="tool">{INERTIAL}</link>"#),
        1,
    );
    let m = build(&carried).unwrap();
    assert_eq!(m.bodies()[1].inertia.mass, 1.0);
    assert!((m.bodies()[1].inertia.com - Vector3::new(0.0, 0.0, 0.3)).amax() < 1e-15);

    assert!(matches!(
        edit(r#"<mass value="1"/>"#, r#"<mass value="-1"/>"#),
        Err(DynamicsError::NonPositiveMass { .. })
    ));
    assert!(matches!(
        edit(r#"ixx="0.02""#, r#"ixx="-0.02""#),
        Err(DynamicsError::InertiaNotPositiveDefinite { .. })
    ));
    assert!(matches!(
        edit(
            r#"ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.01""#,
            r#"ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.03""#
        ),
        Err(DynamicsError::TriangleInequality { .. })
    ));
}

#[test]
fn non_finite_numbers() {
    assert!(matches!(
        edit(r#"xyz="0 0 0.3""#, r#"xyz="0 nan 0.3""#),
        Err(DynamicsError::Argument(ArgumentError::NonFinite {
            index: 1,
            ..
        }))
    ));
    assert!(matches!(
        edit(r#"rpy="0.5 0 0""#, r#"rpy="0.5 0 inf""#),
        Err(DynamicsError::Argument(ArgumentError::NonFinite {
            index: 5,
            ..
        }))
    ));
    assert!(matches!(
        edit(r#"<mass value="1"/>"#, r#"<mass value="NaN"/>"#),
        Err(DynamicsError::Argument(ArgumentError::NonFinite { .. }))
    ));
    assert!(matches!(
        edit(r#"<axis xyz="0 1 0"/>"#, r#"<axis xyz="0 inf 0"/>"#),
        Err(DynamicsError::Argument(ArgumentError::NonFinite { .. }))
    ));
}

#[test]
fn joint_parameter_errors() {
    assert!(matches!(
        edit(r#"<axis xyz="0 1 0"/>"#, r#"<axis xyz="0 0 0"/>"#),
        Err(DynamicsError::BadAxis { .. })
    ));
    let r = edit(
        r#"<axis xyz="0 1 0"/>"#,
        r#"<axis xyz="0 1 0"/><dynamics damping="-1" friction="0"/>"#,
    );
    assert!(matches!(
        r,
        Err(DynamicsError::InvalidJointParameter {
            what: "damping",
            ..
        })
    ));
    let r = edit(
        r#"effort="10" velocity="2"/></joint>
  <joint name="j2""#,
        r#"effort="0" velocity="2"/></joint>
  <joint name="j2""#,
    );
    assert!(matches!(
        r,
        Err(DynamicsError::InvalidJointParameter {
            what: "effort limit",
            ..
        })
    ));
}

#[test]
fn tool_frame_errors() {
    assert!(matches!(
        Model::from_urdf_str(&arm(), "flange"),
        Err(DynamicsError::UnknownToolFrame { .. })
    ));
    assert!(matches!(
        Model::from_urdf_str(&arm(), "world"),
        Err(DynamicsError::ToolOnRoot { .. })
    ));
    let none_moving = r#"<robot name="x"><link name="world"/><link name="a"/>
      <joint name="f" type="fixed"><parent link="world"/><child link="a"/></joint></robot>"#;
    assert!(matches!(
        Model::from_urdf_str(none_moving, "a"),
        Err(DynamicsError::ToolOnRoot { .. })
    ));
}

#[test]
fn model_new_checks_topology_and_tool() {
    let m = random_tree(3, 4, false);
    let mut bodies = m.bodies().to_vec();
    bodies[2].parent = Some(3);
    assert!(matches!(
        Model::new("x", bodies, m.tool().clone()),
        Err(DynamicsError::BadTopology { body: 2, parent: 3 })
    ));
    let mut tool = m.tool().clone();
    tool.body = 4;
    assert!(matches!(
        Model::new("x", m.bodies().to_vec(), tool),
        Err(DynamicsError::BadToolBody { .. })
    ));
    assert!(matches!(
        Model::new("x", vec![], m.tool().clone()),
        Err(DynamicsError::NoMovingJoint)
    ));
    let mut bodies = m.bodies().to_vec();
    bodies[1].inertia.mass = 0.0;
    assert!(matches!(
        Model::new("x", bodies, m.tool().clone()),
        Err(DynamicsError::NonPositiveMass { .. })
    ));
}

#[test]
fn joint_space_arguments_are_checked() {
    let m = ur5();
    let mut d = Data::new(&m);
    let ok = [0.0; 6];
    assert!(matches!(
        dynamics::rnea(&m, &mut d, &ok, &[0.0; 5], &ok),
        Err(DynamicsError::Argument(ArgumentError::SizeMismatch {
            what,
            expected: 6,
            got: 5
        })) if what == "qd"
    ));
    let mut bad = ok;
    bad[3] = f64::NAN;
    assert!(matches!(
        dynamics::forward_dynamics(&m, &mut d, &ok, &ok, &bad),
        Err(DynamicsError::Argument(ArgumentError::NonFinite {
            index: 3,
            ..
        }))
    ));
    let other = random_tree(5, 3, false);
    assert!(matches!(
        dynamics::crba(&other, &mut d, &[0.0; 3]),
        Err(DynamicsError::Argument(ArgumentError::SizeMismatch { .. }))
    ));
}

#[test]
fn payload_and_gravity_are_validated() {
    let mut m = ur5();
    assert!(matches!(
        m.set_payload(Payload::point_mass(-0.1, Vector3::zeros())),
        Err(DynamicsError::NonPositiveMass { .. })
    ));
    let mut p = Payload::point_mass(0.5, Vector3::zeros());
    p.inertia_about_com = Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, 3.0));
    assert!(matches!(
        m.set_payload(p),
        Err(DynamicsError::TriangleInequality { .. })
    ));
    p.com_in_tool.x = f64::INFINITY;
    assert!(matches!(
        m.set_payload(p),
        Err(DynamicsError::Argument(ArgumentError::NonFinite { .. }))
    ));
    assert!(matches!(
        m.set_gravity(Vector3::new(0.0, f64::NAN, 0.0)),
        Err(DynamicsError::Argument(ArgumentError::NonFinite { .. }))
    ));
    assert_eq!(m.payload(), &Payload::none());
}

/// The checks `cargo mutants` found unpinned: each bad value alone, next to a good one.
#[test]
fn every_check_of_a_body_and_a_payload_refuses_its_bad_value() {
    // a URDF whose every link has a parent: no root at all
    let ring = r#"<robot name="ring"><link name="a">INERTIAL</link><link name="b">INERTIAL</link>
  <joint name="ab" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="2"/></joint>
  <joint name="ba" type="revolute"><parent link="b"/><child link="a"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="2"/></joint></robot>"#
        .replace("INERTIAL", INERTIAL);
    assert!(matches!(
        Model::from_urdf_str(&ring, "b"),
        Err(DynamicsError::KinematicLoop { .. })
    ));
    // a massless link must have no inertia either
    assert!(matches!(
        edit(r#"<mass value="1"/>"#, r#"<mass value="0"/>"#),
        Err(DynamicsError::NonPositiveMass { .. })
    ));

    let m = random_tree(3, 4, false);
    let refused = |edit: &dyn Fn(&mut dynamics::Body)| {
        let mut bodies = m.bodies().to_vec();
        edit(&mut bodies[1]);
        Model::new("x", bodies, m.tool().clone()).unwrap_err()
    };
    Model::new("x", m.bodies().to_vec(), m.tool().clone()).unwrap();
    for (what, error) in [
        (
            "lower > upper",
            refused(&|b| (b.limits.lower, b.limits.upper) = (1.0, -1.0)),
        ),
        ("NaN lower", refused(&|b| b.limits.lower = f64::NAN)),
        ("NaN upper", refused(&|b| b.limits.upper = f64::NAN)),
        ("NaN velocity", refused(&|b| b.limits.velocity = f64::NAN)),
        ("zero velocity", refused(&|b| b.limits.velocity = 0.0)),
    ] {
        assert!(
            matches!(error, DynamicsError::InvalidJointParameter { .. }),
            "{what}: {error:?}"
        );
    }
    // a continuous joint (infinite limits) is fine
    let mut bodies = m.bodies().to_vec();
    (bodies[1].limits.lower, bodies[1].limits.upper) = (f64::NEG_INFINITY, f64::INFINITY);
    Model::new("x", bodies, m.tool().clone()).unwrap();
    let long_axis =
        refused(&|b| b.axis = nalgebra::Unit::new_unchecked(Vector3::new(0.0, 2.0, 0.0)));
    assert!(
        matches!(long_axis, DynamicsError::BadAxis { .. }),
        "{long_axis:?}"
    );
    let nan_origin = refused(&|b| b.parent_from_joint.translation.vector.y = f64::NAN);
    assert!(
        matches!(
            nan_origin,
            DynamicsError::Argument(ArgumentError::NonFinite { .. })
        ),
        "{nan_origin:?}"
    );

    // an inertia matrix must be symmetric
    let mut m = ur5();
    let mut p = Payload::point_mass(0.5, Vector3::zeros());
    p.inertia_about_com = Matrix3::new(1e-3, 2e-4, 0.0, 0.0, 1e-3, 0.0, 0.0, 0.0, 1e-3);
    assert!(matches!(
        m.set_payload(p),
        Err(DynamicsError::InertiaNotPositiveDefinite { .. })
    ));
    p.inertia_about_com = Matrix3::from_diagonal(&Vector3::new(1e-3, 1e-3, 1e-3));
    m.set_payload(p).unwrap();
}
