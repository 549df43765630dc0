//! The paper's control laws, each against an independent evaluation of the formula as printed:
//! eq. 14 (backstepping) from the mass matrix (`crba`), the Coriolis matrix and gravity, which
//! the controller never calls (it evaluates the law as one RNEA pass); eqs. 12–13 (the learned
//! controller's offset and torque) by hand-driven steps against their update rules.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use dynamics::{Data, Model, Payload};

use crate::robots::ur5;
use idlearn_controllers::{
    AccelerationSignal, Backstepping, BacksteppingGains, Controller, ControllerError,
    LearnedConfig, LearnedController, OffsetScale, OnlineMode, Reference,
};
use nalgebra::{DVector, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn ur5_with(payload_mass: f64) -> Model {
    let mut model = ur5();
    model
        .set_payload(Payload::point_mass(
            payload_mass,
            Vector3::new(0.0, 0.0, 0.05),
        ))
        .unwrap();
    model
}

fn random(rng: &mut ChaCha8Rng, scale: f64) -> Vec<f64> {
    (0..6).map(|_| rng.random_range(-scale..scale)).collect()
}

/// A seeded state `(q, qd)` and desired motion `[q_d, qd_d, qdd_d]`.
type Sample = (Vec<f64>, Vec<f64>, [Vec<f64>; 3]);

fn random_sample(rng: &mut ChaCha8Rng) -> Sample {
    let (q, qd) = (random(rng, 2.0), random(rng, 1.0));
    let desired = [random(rng, 2.0), random(rng, 1.0), random(rng, 2.0)];
    (q, qd, desired)
}

/// `controller.torque` at `sample`.
fn command(controller: &mut dyn Controller, (q, qd, [q_d, qd_d, qdd_d]): &Sample) -> [f64; 6] {
    let mut tau = [0.0; 6];
    let reference = Reference {
        q: q_d,
        qd: qd_d,
        qdd: qdd_d,
    };
    controller.torque(q, qd, &reference, &mut tau).unwrap();
    tau
}

/// Paper eq. 14 as printed, with `e = q_d − q`, `ė = qd_d − qd` and the virtual velocity
/// `θ̇_u = qd`: `tau = M(θ̈_d + Kp·ė + Kd·(qd_d + Kp·e − qd) + e) + C(q, qd)·qd + g(q)`.
fn eq14(
    model: &Model,
    gains: BacksteppingGains,
    q: &[f64],
    qd: &[f64],
    r: &Reference<'_>,
) -> DVector<f64> {
    let mut data = Data::new(model);
    let (kp, kd) = (gains.kp, gains.kd);
    let bracket = DVector::from_iterator(
        6,
        (0..6).map(|j| {
            let e = r.q[j] - q[j];
            let e_dot = r.qd[j] - qd[j];
            r.qdd[j] + kp * e_dot + kd * (r.qd[j] + kp * e - qd[j]) + e
        }),
    );
    let m = dynamics::crba(model, &mut data, q).unwrap().clone();
    let c = dynamics::coriolis_matrix(model, &mut data, q, qd)
        .unwrap()
        .clone();
    let g = dynamics::gravity(model, &mut data, q).unwrap().clone();
    m * bracket + c * DVector::from_column_slice(qd) + g
}

#[test]
fn backstepping_is_eq14_as_printed() {
    let mut rng = ChaCha8Rng::seed_from_u64(14);
    let model = ur5_with(0.2);
    for gains in [
        BacksteppingGains { kp: 10.0, kd: 10.0 },
        BacksteppingGains { kp: 3.0, kd: 17.0 },
    ] {
        let mut controller = Backstepping::new(model.clone(), gains).unwrap();
        assert_eq!(controller.gains(), gains);
        for _ in 0..20 {
            let (q, qd) = (random(&mut rng, 2.5), random(&mut rng, 1.5));
            let (q_d, qd_d, qdd_d) = (
                random(&mut rng, 2.5),
                random(&mut rng, 1.5),
                random(&mut rng, 3.0),
            );
            let r = Reference {
                q: &q_d,
                qd: &qd_d,
                qdd: &qdd_d,
            };
            let mut tau = [0.0; 6];
            controller.torque(&q, &qd, &r, &mut tau).unwrap();
            let expected = eq14(&model, gains, &q, &qd, &r);
            let scale = expected.amax().max(1.0);
            for j in 0..6 {
                assert!(
                    (tau[j] - expected[j]).abs() <= 1e-11 * scale,
                    "joint {j}: {} vs {}",
                    tau[j],
                    expected[j]
                );
            }
        }
    }
}

#[test]
fn gains_must_be_finite_and_non_negative() {
    let model = ur5_with(0.2);
    for (kp, kd, bad) in [
        (-1.0, 10.0, "kp"),
        (f64::NAN, 10.0, "kp"),
        (10.0, -0.5, "kd"),
        (10.0, f64::INFINITY, "kd"),
    ] {
        let gains = BacksteppingGains { kp, kd };
        for result in [
            gains.validate(),
            Backstepping::new(model.clone(), gains).map(drop),
        ] {
            assert!(
                matches!(result, Err(ControllerError::InvalidParameter { what, .. }) if what == bad),
                "{kp} {kd}: {result:?}"
            );
        }
    }
    assert!(BacksteppingGains { kp: 0.0, kd: 0.0 }.validate().is_ok());
}

#[test]
fn the_offset_follows_eq12_and_the_torque_eq13() {
    let nominal = ur5_with(0.2);
    for offset_rate in [0.15, 0.6] {
        let config = LearnedConfig {
            offset_rate,
            ..LearnedConfig::default()
        };
        // η_i = c · M̂_ii at the reference pose (the rate's inertia units, paper eq. 12)
        let mut data = Data::new(&nominal);
        let m = dynamics::crba(&nominal, &mut data, &config.offset_reference_q).unwrap();
        let eta: Vec<f64> = (0..6).map(|i| offset_rate * m[(i, i)]).collect();
        let (kp, kd) = (config.gains.kp, config.gains.kd);
        let mut controller =
            LearnedController::new(None, &nominal, OnlineMode::Frozen, config).unwrap();
        assert_eq!(controller.eta(), eta.as_slice());
        let mut rng = ChaCha8Rng::seed_from_u64(12);
        let mut w_before = vec![0.0; 6];
        for _ in 0..6 {
            let sample = random_sample(&mut rng);
            let (qdd_a, tau_applied) = (random(&mut rng, 2.0), random(&mut rng, 20.0));
            let tau = command(&mut controller, &sample);
            // eq. 12's target, the bracket of eq. 14 from the state and the reference:
            // qdd_ref = qdd_d + (Kp + Kd)·(qd_d − qd) + (Kd·Kp + 1)·(q_d − q)
            let (q, qd, [q_d, qd_d, qdd_d]) = &sample;
            let qdd_ref: Vec<f64> = (0..6)
                .map(|j| {
                    qdd_d[j] + (kp + kd) * (qd_d[j] - qd[j]) + (kd * kp + 1.0) * (q_d[j] - q[j])
                })
                .collect();
            // eq. 13 with f = 0: the command is the offset before this step's update
            assert_eq!(tau.as_slice(), w_before.as_slice());
            controller.observe(&qdd_a, &tau_applied).unwrap();
            for j in 0..6 {
                let expected = w_before[j] + eta[j] * (qdd_ref[j] - qdd_a[j]);
                let got = controller.offset()[j];
                assert!(
                    (got - expected).abs() <= 1e-12 * (1.0 + expected.abs()),
                    "joint {j}: w {got} vs eq. 12 {expected}"
                );
            }
            w_before = controller.offset().to_vec();
        }
    }
}

#[test]
fn a_scalar_offset_rate_is_the_same_eta_for_every_joint() {
    // the paper's one scalar η (eq. 12): no inertia scaling, and no bound of c < 2, which is
    // the inertia-scaled rate's
    let nominal = ur5_with(0.2);
    for offset_rate in [0.05, 3.0] {
        let config = LearnedConfig {
            offset_rate,
            offset_scale: OffsetScale::Scalar,
            ..LearnedConfig::default()
        };
        let controller =
            LearnedController::new(None, &nominal, OnlineMode::Frozen, config).unwrap();
        assert_eq!(controller.eta(), [offset_rate; 6].as_slice());
    }
    let scaled = LearnedConfig {
        offset_rate: 3.0,
        ..LearnedConfig::default()
    };
    assert!(matches!(
        scaled.validate(6),
        Err(ControllerError::InvalidParameter {
            what: "offset_rate",
            ..
        })
    ));
    for bad in [-0.1, f64::NAN, f64::INFINITY] {
        let config = LearnedConfig {
            offset_rate: bad,
            offset_scale: OffsetScale::Scalar,
            ..LearnedConfig::default()
        };
        assert!(config.validate(6).is_err(), "{bad}");
    }
    for scale in [OffsetScale::Inertia, OffsetScale::Scalar] {
        assert_eq!(scale.name().parse::<OffsetScale>(), Ok(scale));
    }
    assert!(
        "unit"
            .parse::<OffsetScale>()
            .unwrap_err()
            .contains("neither `inertia` nor `scalar`")
    );
}

#[test]
fn the_prediction_is_a_plain_forward_pass_with_the_weights_of_the_last_update() {
    // The paper's order (§III-C): the prediction at step k uses the weights after step k-1's
    // SGD step. Here each prediction is checked against the serial `Bank::predict` on a copy
    // of the weights taken after the previous step, for both net inputs.
    let nominal = ur5_with(0.2);
    let initial = nn::Bank::new_random(
        &nn::BankConfig::table_i(),
        nn::Normalizer::identity(17, 5),
        9,
    )
    .unwrap();
    for net_input in [AccelerationSignal::Reference, AccelerationSignal::Desired] {
        let config = LearnedConfig {
            net_input,
            draws: 2,
            sgd_steps: 2,
            learning_rate: 1e-3,
            ..LearnedConfig::default()
        };
        // the replay of eq. 8's steps: the controller's window, its draws (LearnedConfig::seed)
        // and its step size
        let mut window = nn::SampleWindow::new(17, 5, config.window);
        let mut draws = ChaCha8Rng::seed_from_u64(config.seed);
        let step = nn::StepSize {
            lr: config.learning_rate,
            polyak_c: config.polyak_c,
        };
        let (n_draws, sgd_steps) = (config.draws, config.sgd_steps);
        let mut controller =
            LearnedController::new(Some(initial.clone()), &nominal, OnlineMode::Online, config)
                .unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(8);
        let mut weights = initial.clone();
        for k in 0..5 {
            let sample = random_sample(&mut rng);
            let tau = command(&mut controller, &sample);
            let (q, qd, [_, _, qdd_d]) = &sample;
            let telemetry = controller.telemetry();
            let qdd = match net_input {
                AccelerationSignal::Reference => telemetry.qdd_reference.to_vec(),
                AccelerationSignal::Desired => qdd_d.clone(),
            };
            let mut x = vec![0.0; 17];
            weights
                .config()
                .assemble_input(q, qd, &qdd, &mut x)
                .unwrap();
            let mut f = vec![0.0; 5];
            weights
                .predict(&mut nn::BankData::new(&weights, 1), &x, &mut f)
                .unwrap();
            let prediction = telemetry.prediction.unwrap();
            assert_eq!(&prediction[..5], f.as_slice(), "{net_input} step {k}");
            assert_eq!(prediction[5], 0.0, "joint 6 has no net");
            // eq. 13: tau = f + w, w before this step's update
            let w = controller.offset().to_vec();
            for j in 0..6 {
                assert_eq!(tau[j], prediction[j] + w[j]);
            }
            let (qdd_measured, tau_applied) = (random(&mut rng, 2.0), random(&mut rng, 20.0));
            controller.observe(&qdd_measured, &tau_applied).unwrap();
            // eq. 8 replayed on a copy: the newest sample (the state the command was computed
            // at, the measured acceleration, the applied torque) and `draws` samples drawn
            // from the window holding it, then `sgd_steps` capped SGD steps on that minibatch
            let (mut x, mut t) = (vec![0.0; 17], vec![0.0; 5]);
            let bank_config = weights.config().clone();
            bank_config
                .assemble_input(q, qd, &qdd_measured, &mut x)
                .unwrap();
            bank_config.assemble_target(&tau_applied, &mut t).unwrap();
            window.push(&x, &t).unwrap();
            let mut batch = nn::SampleWindow::new(17, 5, 1 + n_draws);
            batch.push(&x, &t).unwrap();
            for _ in 0..n_draws {
                let i = draws.random_range(0..window.len());
                let (xi, ti) = window.iter().nth(i).unwrap();
                batch.push(xi, ti).unwrap();
            }
            let mut replay = weights.clone();
            let mut data = nn::BankData::new(&replay, batch.len());
            for _ in 0..sgd_steps {
                replay.sgd_step(&mut data, &batch, step).unwrap();
            }
            let updated = controller.bank().unwrap().unwrap();
            assert_ne!(updated, weights, "step {k} learns");
            assert_eq!(
                updated, replay,
                "{net_input} step {k}: eq. 8's {sgd_steps} steps on the drawn minibatch"
            );
            weights = updated;
        }
    }
}

#[test]
fn the_online_step_is_held_to_each_nets_polyak_cap() {
    // At a learning rate of 1, far past every net's cap, the controller's online step must be
    // the bank's capped step on the sample it observed (and not the plain one).
    let nominal = ur5_with(0.2);
    let initial = nn::Bank::new_random(
        &nn::BankConfig::table_i(),
        nn::Normalizer::identity(17, 5),
        10,
    )
    .unwrap();
    let step = nn::StepSize {
        lr: 1.0,
        polyak_c: 0.5,
    };
    let config = LearnedConfig {
        learning_rate: step.lr,
        polyak_c: step.polyak_c,
        ..LearnedConfig::default()
    };
    let mut controller =
        LearnedController::new(Some(initial.clone()), &nominal, OnlineMode::Online, config)
            .unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let sample = random_sample(&mut rng);
    command(&mut controller, &sample);
    let (qdd_measured, tau_applied) = (random(&mut rng, 2.0), random(&mut rng, 20.0));
    controller.observe(&qdd_measured, &tau_applied).unwrap();

    let bank_config = initial.config().clone();
    let (mut x, mut t) = (vec![0.0; 17], vec![0.0; 5]);
    let (q, qd, _) = &sample;
    bank_config
        .assemble_input(q, qd, &qdd_measured, &mut x)
        .unwrap();
    bank_config.assemble_target(&tau_applied, &mut t).unwrap();
    let mut window = nn::SampleWindow::new(17, 5, 1);
    window.push(&x, &t).unwrap();
    let mut data = nn::BankData::new(&initial, 1);
    let (mut capped, mut plain) = (initial.clone(), initial);
    capped.sgd_step(&mut data, &window, step).unwrap();
    plain.sgd_step(&mut data, &window, step.lr).unwrap();
    let learned = controller.bank().unwrap().unwrap();
    assert_eq!(learned, capped);
    assert_ne!(learned, plain);
}
