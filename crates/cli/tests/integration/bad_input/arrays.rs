//! Joint-space arrays of the wrong size, NaN or infinite, into every library entry point; and torques far past the limits, which are clamped and reported rather than refused.

use super::*;

type ArrayRow = Bad<fn() -> Result<(), HarnessError>, HarnessError>;

pub(crate) const Q: [f64; 6] = [0.1, -1.2, 1.0, -0.5, 1.4, 0.3];
pub(crate) const Z: [f64; 6] = [0.0; 6];

fn with_nan(at: usize) -> [f64; 6] {
    let mut v = Q;
    v[at] = f64::NAN;
    v
}

fn with_inf(at: usize, sign: f64) -> [f64; 6] {
    let mut v = Q;
    v[at] = sign * f64::INFINITY;
    v
}

/// `rnea(q, qd, qdd)` on the UR5.
fn rnea(q: &[f64], qd: &[f64], qdd: &[f64]) -> Result<(), HarnessError> {
    let m = ur5();
    dynamics::rnea(&m, &mut Data::new(&m), q, qd, qdd)?;
    Ok(())
}

/// One step of a fresh UR5 plant (default configuration) from `(q, qd)` under `tau`.
fn step(q: &[f64], qd: &[f64], tau: &[f64]) -> Result<(), HarnessError> {
    let mut plant = Plant::new(&ur5(), PlantConfig::default())?;
    plant.reset(q, qd)?;
    plant.step(tau)?;
    Ok(())
}

fn backstepping() -> Box<dyn controllers::Controller> {
    Box::new(Backstepping::new(ur5(), BacksteppingGains::default()).unwrap())
}

/// The learned controller with the shipped weights, as the benchmark builds it.
fn learned() -> Box<dyn controllers::Controller> {
    let assets = Assets::locate(None).unwrap();
    let case = assets.case(&CaseSpec::Number(1)).unwrap();
    let setup = Testbed::new(
        assets,
        ur5_robot(),
        RunOptions::default(),
        &[ControllerKind::Learned],
        None,
    )
    .unwrap();
    setup
        .closed_loop()
        .controller(&case, ControllerKind::Learned, 0, 0)
        .unwrap()
}

/// `controller.torque(q, qd, (q_d, qd_d, qdd_d))`.
fn torque(
    mut controller: Box<dyn controllers::Controller>,
    q: &[f64],
    qd: &[f64],
    [q_d, qd_d, qdd_d]: [&[f64]; 3],
) -> Result<(), HarnessError> {
    let reference = Reference {
        q: q_d,
        qd: qd_d,
        qdd: qdd_d,
    };
    controller.torque(q, qd, &reference, &mut [0.0; 6])?;
    Ok(())
}

fn array_rows() -> Vec<ArrayRow> {
    vec![
        Bad {
            name: "rnea: q too short",
            input: || rnea(&Q[..5], &Z, &Z),
            variant: variant!(HarnessError::Dynamics(DynamicsError::Argument(
                ArgumentError::SizeMismatch { .. }
            ))),
            names: &["q has length 5, expected 6"],
        },
        Bad {
            name: "rnea: NaN in qd",
            input: || rnea(&Q, &with_nan(2), &Z),
            variant: variant!(HarnessError::Dynamics(DynamicsError::Argument(
                ArgumentError::NonFinite { .. }
            ))),
            names: &["qd[2] is not finite"],
        },
        Bad {
            name: "forward dynamics: inf in tau",
            input: || {
                let m = ur5();
                dynamics::forward_dynamics(&m, &mut Data::new(&m), &Q, &Z, &with_inf(4, 1.0))?;
                Ok(())
            },
            variant: variant!(HarnessError::Dynamics(DynamicsError::Argument(
                ArgumentError::NonFinite { .. }
            ))),
            names: &["tau[4] is not finite"],
        },
        Bad {
            name: "mass matrix: q too long",
            input: || {
                let m = ur5();
                dynamics::crba(&m, &mut Data::new(&m), &[0.0; 7])?;
                Ok(())
            },
            variant: variant!(HarnessError::Dynamics(DynamicsError::Argument(
                ArgumentError::SizeMismatch { .. }
            ))),
            names: &["q has length 7, expected 6"],
        },
        Bad {
            name: "payload: NaN centre of mass",
            input: || {
                let com = Vector3::new(0.0, f64::NAN, 0.0);
                ur5().set_payload(Payload::point_mass(1.0, com))?;
                Ok(())
            },
            variant: variant!(HarnessError::Dynamics(DynamicsError::Argument(
                ArgumentError::NonFinite { .. }
            ))),
            names: &["payload", "[1] is not finite"],
        },
        Bad {
            name: "plant: tau too long",
            input: || step(&Q, &Z, &[0.0; 7]),
            variant: variant!(HarnessError::Sim(SimError::Argument(
                ArgumentError::SizeMismatch { .. }
            ))),
            names: &["tau has length 7, expected 6"],
        },
        Bad {
            name: "plant: NaN torque",
            input: || step(&Q, &Z, &with_nan(1)),
            variant: variant!(HarnessError::Sim(SimError::Argument(
                ArgumentError::NonFinite { .. }
            ))),
            names: &["tau[1] is not finite"],
        },
        Bad {
            name: "plant: +inf torque",
            input: || step(&Q, &Z, &with_inf(0, 1.0)),
            variant: variant!(HarnessError::Sim(SimError::Argument(
                ArgumentError::NonFinite { .. }
            ))),
            names: &["tau[0] is not finite"],
        },
        Bad {
            name: "plant: -inf torque",
            input: || step(&Q, &Z, &with_inf(5, -1.0)),
            variant: variant!(HarnessError::Sim(SimError::Argument(
                ArgumentError::NonFinite { .. }
            ))),
            names: &["tau[5] is not finite"],
        },
        Bad {
            name: "plant: q too short",
            input: || step(&Q[..2], &Z, &Z),
            variant: variant!(HarnessError::Sim(SimError::Argument(
                ArgumentError::SizeMismatch { .. }
            ))),
            names: &["q has length 2, expected 6"],
        },
        Bad {
            name: "plant: NaN velocity",
            input: || step(&Q, &with_nan(3), &Z),
            variant: variant!(HarnessError::Sim(SimError::Argument(
                ArgumentError::NonFinite { .. }
            ))),
            names: &["qd[3] is not finite"],
        },
        Bad {
            name: "plant: NaN friction",
            input: || {
                let mut friction = Z;
                friction[4] = f64::NAN;
                Plant::new(&ur5(), PlantConfig::default())?.set_friction(&friction)?;
                Ok(())
            },
            variant: variant!(HarnessError::Sim(SimError::InvalidJointParameter { .. })),
            names: &["joint `wrist_2_joint`: friction = NaN"],
        },
        Bad {
            name: "backstepping: q_d too short",
            input: || torque(backstepping(), &Q, &Z, [&Q[..4], &Z, &Z]),
            variant: variant!(HarnessError::Controller(ControllerError::Argument(
                ArgumentError::SizeMismatch { .. }
            ))),
            names: &["q_d has length 4, expected 6"],
        },
        Bad {
            name: "backstepping: -inf desired acceleration",
            input: || torque(backstepping(), &Q, &Z, [&Q, &Z, &with_inf(0, -1.0)]),
            variant: variant!(HarnessError::Controller(ControllerError::Argument(
                ArgumentError::NonFinite { .. }
            ))),
            names: &["qdd_d[0] is not finite"],
        },
        Bad {
            name: "learned: NaN velocity",
            input: || torque(learned(), &Q, &with_nan(5), [&Q, &Z, &Z]),
            variant: variant!(HarnessError::Controller(ControllerError::Argument(
                ArgumentError::NonFinite { .. }
            ))),
            names: &["qd[5] is not finite"],
        },
        Bad {
            name: "learned: NaN measured acceleration",
            input: || Ok(learned().observe(&with_nan(2), &Z)?),
            variant: variant!(HarnessError::Controller(ControllerError::Argument(
                ArgumentError::NonFinite { .. }
            ))),
            names: &["qdd_measured[2] is not finite"],
        },
        Bad {
            name: "learned: applied torque too short",
            input: || Ok(learned().observe(&Z, &Z[..5])?),
            variant: variant!(HarnessError::Controller(ControllerError::Argument(
                ArgumentError::SizeMismatch { .. }
            ))),
            names: &["tau_applied has length 5, expected 6"],
        },
        Bad {
            name: "quintic: inf target",
            input: || Ok(Quintic::new(&Q, &with_inf(3, 1.0), 5.0, 1540).map(|_| ())?),
            variant: variant!(HarnessError::Controller(ControllerError::Argument(
                ArgumentError::NonFinite { .. }
            ))),
            names: &["target[3] is not finite"],
        },
        Bad {
            name: "network input: q too short",
            input: || {
                let config = BankConfig::joint_space(6, 5, 5, vec![8]);
                Ok(config.assemble_input(&Q[..3], &Z, &Z, &mut [0.0; 17])?)
            },
            variant: variant!(HarnessError::Nn(NnError::SizeMismatch { .. })),
            names: &["q has length 3, expected 6"],
        },
    ]
}

#[test]
fn bad_arrays_are_typed_errors() {
    expect_rejections(&array_rows(), |f| f());
}

#[test]
fn torques_far_past_the_limits_are_clamped_and_reported() {
    let model = ur5();
    // independent of the model: the effort limits as written in the URDF
    let urdf = ur5_urdf();
    let limits: Vec<f64> = urdf
        .split("effort=\"")
        .skip(1)
        .map(|s| s.split('"').next().unwrap().parse().unwrap())
        .collect();
    assert_eq!(limits, [150.0, 150.0, 150.0, 28.0, 28.0, 28.0]);
    let mut plant = Plant::new(
        &model,
        PlantConfig {
            substeps: 1,
            speed_guard: sim::SpeedGuard::Uniform(f64::INFINITY),
            ..PlantConfig::default()
        },
    )
    .unwrap();
    plant.reset(&Q, &Z).unwrap();
    let tau = [1e6, -1e6, 1e12, -1e300, f64::MAX, -f64::MAX];
    let state = plant.step(&tau).unwrap();
    let clamped: Vec<f64> = tau
        .iter()
        .zip(&limits)
        .map(|(t, l)| l.copysign(*t))
        .collect();
    assert_eq!(state.tau_applied.as_slice(), clamped.as_slice());
    assert_eq!(state.saturated, vec![true; 6]);
    assert!(state.q.iter().chain(state.qd.iter()).all(|x| x.is_finite()));
    // the arm moved under the clamped torque, not the command
    let mut data = Data::new(&model);
    let qdd = dynamics::forward_dynamics(&model, &mut data, &Q, &Z, &clamped).unwrap();
    let err = (&state.qdd - qdd).amax() / qdd.amax();
    assert!(err < 1e-9, "relative qdd error {err:e}");
}
