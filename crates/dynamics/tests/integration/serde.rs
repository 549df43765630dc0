//! A model survives a serde round trip (how the Python `Model` pickles): the stored form holds
//! what defines the model, and the rebuilt one computes the same numbers bit for bit; a stored
//! form edited into an invalid model is refused with the builder's error.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::common;

use dynamics::{Data, Model, Payload};
use nalgebra::{Matrix3, Vector3};

fn round_trip(m: &Model) -> Model {
    serde_json::from_str(&serde_json::to_string(m).unwrap()).unwrap()
}

#[test]
fn a_round_tripped_model_computes_the_same_numbers_bit_for_bit() {
    for mut m in common::test_models() {
        m.set_payload(Payload {
            mass: 1.7,
            com_in_tool: Vector3::new(0.01, -0.02, 0.05),
            inertia_about_com: Matrix3::from_diagonal(&Vector3::new(3e-3, 4e-3, 5e-3)),
        })
        .unwrap();
        m.set_gravity(Vector3::new(0.3, -0.1, -9.7)).unwrap();
        let back = round_trip(&m);
        assert_eq!(back.name(), m.name());
        assert_eq!(back.bodies(), m.bodies());
        assert_eq!(back.tool(), m.tool());
        assert_eq!(back.payload(), m.payload());
        assert_eq!(back.gravity(), m.gravity());
        let (mut d, mut e) = (Data::new(&m), Data::new(&back));
        let mut rng = common::rng(5);
        for _ in 0..5 {
            let q = common::uniform(&mut rng, m.nq(), 2.0);
            let qd = common::uniform(&mut rng, m.nq(), 2.0);
            let qdd = common::uniform(&mut rng, m.nq(), 2.0);
            let tau = dynamics::rnea(&m, &mut d, &q, &qd, &qdd).unwrap().clone();
            assert_eq!(&tau, dynamics::rnea(&back, &mut e, &q, &qd, &qdd).unwrap());
            let crba = dynamics::crba(&m, &mut d, &q).unwrap().clone();
            assert_eq!(&crba, dynamics::crba(&back, &mut e, &q).unwrap());
        }
    }
}

#[test]
fn an_invalid_stored_model_is_refused_with_the_builders_error() {
    let m = common::ur5();
    let text = serde_json::to_string(&m).unwrap();
    let mass = m.bodies()[2].inertia.mass;
    let needle = format!("\"mass\":{mass}");
    assert!(text.contains(&needle), "{needle} not in the stored form");
    let edited = text.replacen(&needle, "\"mass\":-1.0", 1);
    let err = serde_json::from_str::<Model>(&edited)
        .unwrap_err()
        .to_string();
    assert!(err.contains("mass"), "{err}");
    let payload = text.replacen("\"payload\":{\"mass\":0.0", "\"payload\":{\"mass\":-2.0", 1);
    assert_ne!(payload, text);
    let err = serde_json::from_str::<Model>(&payload)
        .unwrap_err()
        .to_string();
    assert!(err.contains("payload"), "{err}");
}
