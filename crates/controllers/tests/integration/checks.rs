//! The checks the controllers crate makes of its inputs and its trajectories, each pinned by a
//! case that passes just inside a limit and one that fails just outside it (the survivors of
//! `cargo mutants` on this crate, where a number a user sees depends on them).
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use crate::robots::ur5;
use dynamics::ArgumentError;
use idlearn_controllers::{
    AccelerationSignal, Backstepping, BacksteppingGains, Controller, ControllerError,
    LearnedConfig, LearnedController, OnlineMode, Quintic, Reference, WorkspaceCheck,
    WorkspaceMargins,
};

/// A configuration well inside every workspace margin (upper arm up, forearm horizontal).
const SAFE: [f64; 6] = [0.3, -1.3, 1.6, -1.9, 1.3, 0.2];

#[test]
fn a_path_is_refused_past_the_speed_and_acceleration_limits_and_accepted_inside() {
    let model = ur5();
    let margins = WorkspaceMargins {
        path_checks: 17,
        ..WorkspaceMargins::default()
    };
    let mut check = WorkspaceCheck::new(&model, margins.clone()).unwrap();
    assert_eq!(check.margins(), &margins);
    assert!(check.configuration_ok(&SAFE).unwrap());
    // joint 1 moves by `delta` in 5 s: the quintic's peak speed is 1.875·|Δ|/T and its peak
    // acceleration 5.7735·|Δ|/T²
    let with_delta = |delta: f64, duration: f64| {
        let mut target = SAFE;
        target[0] += delta;
        Quintic::new(&SAFE, &target, duration, 200).unwrap()
    };
    let v_limit = margins.max_speed_fraction * model.bodies()[0].limits.velocity;
    // the speed limit binds over a long path, the acceleration limit over a short one
    let by_speed = v_limit * 20.0 / 1.875;
    assert!(check.path_ok(&with_delta(0.99 * by_speed, 20.0)).unwrap());
    assert!(!check.path_ok(&with_delta(1.01 * by_speed, 20.0)).unwrap());
    let by_acceleration = margins.max_acceleration * 1.0 / 5.773_502_691_896_258;
    assert!(
        check
            .path_ok(&with_delta(0.99 * by_acceleration, 1.0))
            .unwrap()
    );
    assert!(
        !check
            .path_ok(&with_delta(1.01 * by_acceleration, 1.0))
            .unwrap()
    );
    assert!(
        !check
            .path_ok(&with_delta(-1.01 * by_acceleration, 1.0))
            .unwrap()
    );
}

#[test]
fn the_path_check_reaches_the_target() {
    // wrist 2 ends just inside the wrist singularity margin (|sin q5| = 0.199996 < 0.2) but is
    // outside it at every earlier check point: only the check at the target refuses the path
    let model = ur5();
    let margins = WorkspaceMargins::default();
    let mut check = WorkspaceCheck::new(&model, margins.clone()).unwrap();
    let mut target = SAFE;
    target[4] = (0.999_98 * margins.min_abs_sin_wrist).asin();
    let mut start = SAFE;
    start[4] = 0.6;
    let path = Quintic::new(&start, &target, 5.0, 200).unwrap();
    let n = margins.path_checks;
    let mut q = [0.0; 6];
    path.position(5.0 * (n - 2) as f64 / (n - 1) as f64, &mut q)
        .unwrap();
    assert!(
        check.configuration_ok(&q).unwrap(),
        "the next-to-last point is fine: {q:?} {:?}",
        check.measure(&q).unwrap()
    );
    assert!(!check.configuration_ok(&target).unwrap());
    assert!(!check.path_ok(&path).unwrap());
}

#[test]
fn controller_arguments_are_checked_for_length_and_finiteness() {
    let mut controller = Backstepping::new(ur5(), BacksteppingGains::default()).unwrap();
    let (q, z) = (SAFE, [0.0; 6]);
    let mut tau = [0.0; 6];
    let mut nan = SAFE;
    nan[3] = f64::NAN;
    let reference = |q: &'static [f64]| Reference {
        q,
        qd: &[0.0; 6],
        qdd: &[0.0; 6],
    };
    let ok = Reference {
        q: &SAFE,
        qd: &z,
        qdd: &z,
    };
    assert!(controller.torque(&q, &z, &ok, &mut tau).is_ok());
    assert!(matches!(
        controller.torque(&nan, &z, &ok, &mut tau),
        Err(ControllerError::Argument(ArgumentError::NonFinite {
            what,
            index: 3
        })) if what == "q"
    ));
    assert!(matches!(
        controller.torque(&q, &z[..5], &ok, &mut tau),
        Err(ControllerError::Argument(ArgumentError::SizeMismatch { what, .. })) if what == "qd"
    ));
    assert!(matches!(
        controller.torque(&q, &z, &reference(&[0.0; 5]), &mut tau),
        Err(ControllerError::Argument(ArgumentError::SizeMismatch { what, .. })) if what == "q_d"
    ));
    assert!(matches!(
        controller.torque(&q, &z, &ok, &mut [0.0; 7]),
        Err(ControllerError::Argument(ArgumentError::SizeMismatch { what, .. })) if what == "tau"
    ));
    let mut learned =
        LearnedController::new(None, &ur5(), OnlineMode::Frozen, LearnedConfig::default()).unwrap();
    learned.torque(&q, &z, &ok, &mut tau).unwrap();
    assert!(matches!(
        learned.observe(&[f64::INFINITY; 6], &z),
        Err(ControllerError::Argument(ArgumentError::NonFinite {
            what,
            index: 0
        })) if what == "qdd_measured"
    ));
    assert!(matches!(
        learned.observe(&z, &z[..2]),
        Err(ControllerError::Argument(ArgumentError::SizeMismatch {
            what,
            ..
        })) if what == "tau_applied"
    ));
}

#[test]
fn learned_parameters_are_checked_at_their_bounds() {
    let nq = 6;
    let with = |f: fn(&mut LearnedConfig)| {
        let mut c = LearnedConfig::default();
        f(&mut c);
        c
    };
    for (name, config) in [
        ("offset_rate", with(|c| c.offset_rate = 2.0)),
        ("offset_rate", with(|c| c.offset_rate = -1e-9)),
        ("offset_rate", with(|c| c.offset_rate = f64::NAN)),
        ("learning_rate", with(|c| c.learning_rate = -1e-9)),
        ("learning_rate", with(|c| c.learning_rate = f64::INFINITY)),
        ("polyak_c", with(|c| c.polyak_c = -1e-9)),
        ("polyak_c", with(|c| c.polyak_c = f64::NAN)),
        ("window", with(|c| c.window = 0)),
        ("net_threads", with(|c| c.net_threads = 0)),
        ("kp", with(|c| c.gains.kp = -1.0)),
    ] {
        assert!(
            matches!(config.validate(nq), Err(ControllerError::InvalidParameter { what, .. }) if what == name),
            "{name}"
        );
        assert!(LearnedController::new(None, &ur5(), OnlineMode::Frozen, config).is_err());
    }
    for config in [
        with(|c| c.offset_rate = 1.999),
        with(|c| c.offset_rate = 0.0),
        with(|c| c.learning_rate = 0.0),
        with(|c| c.polyak_c = 0.25),
        with(|c| c.window = 1),
    ] {
        config.validate(nq).unwrap();
        let controller =
            LearnedController::new(None, &ur5(), OnlineMode::Frozen, config.clone()).unwrap();
        assert_eq!(controller.config(), &config);
    }
    assert!(matches!(
        LearnedConfig::default().validate(5),
        Err(ControllerError::Argument(ArgumentError::SizeMismatch {
            what,
            ..
        })) if what == "offset_reference_q"
    ));
}

#[test]
fn net_inputs_have_names_both_ways() {
    for input in [AccelerationSignal::Reference, AccelerationSignal::Desired] {
        assert_eq!(AccelerationSignal::from_name(input.name()), Some(input));
        assert_eq!(input.name().parse::<AccelerationSignal>(), Ok(input));
        assert_eq!(input.to_string(), input.name());
    }
    assert_eq!(
        (
            AccelerationSignal::Reference.name(),
            AccelerationSignal::Desired.name()
        ),
        ("reference", "desired")
    );
    assert_eq!(AccelerationSignal::from_name("acceleration"), None);
    assert!(
        "acceleration"
            .parse::<AccelerationSignal>()
            .unwrap_err()
            .contains("acceleration")
    );
}

#[test]
fn a_bank_must_fit_the_arm() {
    let table_i = nn::Bank::new_random(
        &nn::BankConfig::table_i(),
        nn::Normalizer::identity(17, 5),
        1,
    )
    .unwrap();
    LearnedController::check_bank(&table_i, 6).unwrap();
    // a model with more joints than the bank refers to is fine; one with fewer is not
    LearnedController::check_bank(&table_i, 7).unwrap();
    assert!(matches!(
        LearnedController::check_bank(&table_i, 5),
        Err(ControllerError::BankMismatch { .. })
    ));
}
