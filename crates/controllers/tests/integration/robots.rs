//! The shipped arms' models, loaded from `assets/` once per test that asks.
#![allow(clippy::unwrap_used)]

use dynamics::Model;

const ASSETS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets");

/// The UR5 of `assets/ur5/ur5.urdf`, tool frame `tool0`, without payload.
pub fn ur5() -> Model {
    robot("ur5")
}

/// A shipped arm by its robot file's name (`ur5`, `ur10`, `panda`, the Panda's fingers locked
/// half open as its robot file does).
pub fn robot(name: &str) -> Model {
    match name {
        "ur5" => Model::from_urdf_file(format!("{ASSETS}/ur5/ur5.urdf"), "tool0").unwrap(),
        "ur10" => {
            Model::from_urdf_file(format!("{ASSETS}/robots/ur10/ur10.urdf"), "tool0").unwrap()
        }
        "panda" => Model::from_urdf_file_locking(
            format!("{ASSETS}/robots/panda/panda.urdf"),
            "panda_hand_tcp",
            &[("panda_finger_joint1".to_owned(), 0.02)],
        )
        .unwrap(),
        other => panic!("no shipped robot `{other}`"),
    }
}
