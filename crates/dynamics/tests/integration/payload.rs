//! A payload set at run time equals the same URDF with the payload written in as a link fixed
//! to `tool0`.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::common;

use common::*;
use dynamics::{Data, Model, Payload};
use nalgebra::{Matrix3, Rotation3, Vector3};

const MASS: f64 = 1.3;
const COM: [f64; 3] = [0.02, -0.01, 0.07];
const RPY: [f64; 3] = [0.4, -0.3, 1.1];
const PRINCIPAL: [f64; 3] = [0.004, 0.003, 0.002];

/// The UR5 URDF with a payload link fixed to tool0 (inertia given in rotated axes).
fn heavier_urdf() -> String {
    let [x, y, z] = COM;
    let [r, p, yaw] = RPY;
    let [ixx, iyy, izz] = PRINCIPAL;
    let link = format!(
        r#"<link name="tool0"/>
  <link name="payload"><inertial><origin xyz="{x} {y} {z}" rpy="{r} {p} {yaw}"/>
    <mass value="{MASS}"/><inertia ixx="{ixx}" ixy="0" ixz="0" iyy="{iyy}" iyz="0" izz="{izz}"/>
  </inertial></link>
  <joint name="payload_joint" type="fixed"><parent link="tool0"/><child link="payload"/></joint>"#
    );
    let xml = ur5_xml();
    assert!(xml.contains(r#"<link name="tool0"/>"#));
    xml.replacen(r#"<link name="tool0"/>"#, &link, 1)
}

fn payload() -> Payload {
    let r = Rotation3::from_euler_angles(RPY[0], RPY[1], RPY[2]);
    let principal = Matrix3::from_diagonal(&Vector3::from(PRINCIPAL));
    Payload {
        mass: MASS,
        com_in_tool: Vector3::from(COM),
        inertia_about_com: r.matrix() * principal * r.matrix().transpose(),
    }
}

#[test]
fn payload_equals_a_heavier_tool_link() {
    let heavy = Model::from_urdf_str(&heavier_urdf(), "tool0").unwrap();
    let plain = ur5();
    let mut loaded = ur5();
    loaded.set_payload(payload()).unwrap();
    let (mut dh, mut dl, mut dp) = (Data::new(&heavy), Data::new(&loaded), Data::new(&plain));
    let mut rng = rng(21);
    for _ in 0..20 {
        let (q, qd, qdd) = (
            uniform(&mut rng, 6, 3.0),
            uniform(&mut rng, 6, 2.0),
            uniform(&mut rng, 6, 5.0),
        );
        let a = dynamics::rnea(&heavy, &mut dh, &q, &qd, &qdd).unwrap();
        let b = dynamics::rnea(&loaded, &mut dl, &q, &qd, &qdd).unwrap();
        let c = dynamics::rnea(&plain, &mut dp, &q, &qd, &qdd).unwrap();
        assert!((a - b).amax() < 1e-12 * (1.0 + a.amax()));
        assert!((a - c).amax() > 1e-3, "the payload must matter");
        let a = dynamics::crba(&heavy, &mut dh, &q).unwrap();
        let b = dynamics::crba(&loaded, &mut dl, &q).unwrap();
        assert!((a - b).amax() < 1e-12);
        let a = dynamics::coriolis_matrix(&heavy, &mut dh, &q, &qd).unwrap();
        let b = dynamics::coriolis_matrix(&loaded, &mut dl, &q, &qd).unwrap();
        assert!((a - b).amax() < 1e-12);
    }
}

#[test]
fn removing_the_payload_restores_the_model() {
    let plain = ur5();
    let mut m = ur5();
    m.set_payload(payload()).unwrap();
    assert_ne!(m.body_inertia(5), plain.body_inertia(5));
    assert_eq!(m.body_inertia(4), plain.body_inertia(4));
    m.set_payload(Payload::none()).unwrap();
    assert_eq!(m.body_inertia(5), plain.body_inertia(5));
    let (mut d1, mut d2) = (Data::new(&m), Data::new(&plain));
    let q = [0.3, -1.0, 1.2, 0.1, -0.4, 2.0];
    assert_eq!(
        dynamics::gravity(&m, &mut d1, &q).unwrap(),
        dynamics::gravity(&plain, &mut d2, &q).unwrap()
    );
}

#[test]
fn a_point_mass_payload_adds_its_weight_at_the_tool() {
    // At rest, a point mass at the tool origin adds J_linearᵀ (−m g) to g(q).
    let plain = ur5();
    let mut loaded = ur5();
    let mass = 0.2;
    loaded
        .set_payload(Payload::point_mass(mass, Vector3::zeros()))
        .unwrap();
    let (mut dp, mut dl) = (Data::new(&plain), Data::new(&loaded));
    let q = [0.5, -0.8, 1.1, -0.2, 0.9, -1.5];
    let extra = dynamics::gravity(&loaded, &mut dl, &q).unwrap()
        - dynamics::gravity(&plain, &mut dp, &q).unwrap();
    let jac = dynamics::tool_jacobian(&plain, &mut dp, &q).unwrap();
    let expected = jac.fixed_rows::<3>(3).transpose() * (-plain.gravity() * mass);
    assert!((extra - expected).amax() < 1e-12);
}
