//! `idlearn calibrate` reproduces the shipped setup: the case files it writes are
//! `assets/cases/`'s, byte for byte, and the gains it finds are the controllers' defaults.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::cli_support;

use cli_support::{run_ok, scratch_dir};

#[test]
fn calibration_reproduces_the_shipped_cases_and_gains() {
    let dir = scratch_dir("cli_calibrate");
    let o = run_ok(&["calibrate", "--write", dir.to_str().unwrap()]);
    let out = String::from_utf8_lossy(&o.stdout);
    let defaults = harness::ControllerParams::default();
    assert!(
        out.contains(&format!("gains: Kp = Kd = {:?}", defaults.kp)) && defaults.kp == defaults.kd,
        "{out}"
    );
    assert!(!out.contains("not the calibrated ones"), "{out}");
    let shipped = harness::repository_assets_dir().join("cases");
    for n in 1..=5 {
        let name = format!("case{n}.toml");
        assert_eq!(
            std::fs::read_to_string(dir.join(&name)).unwrap(),
            std::fs::read_to_string(shipped.join(&name)).unwrap(),
            "{name}"
        );
    }
    // the paper's friction rule cannot reach case 3's 6 mm, and says so
    assert!(out.contains("friction paper: not reachable"), "{out}");
}
