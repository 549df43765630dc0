//! The online step's readings beyond the default (paper eq. 8 with an optimiser and a
//! minibatch the paper does not print), each replayed on a copy of the weights with the `nn`
//! crate's own pieces: Adam's steps with moments kept over the run, and the whole sliding
//! window as the minibatch; and the settings each reading refuses.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use idlearn_controllers::{
    Controller, ControllerError, LearnedConfig, LearnedController, OnlineBatch, OnlineMode,
    OnlineOptimizer, Reference,
};
use nn::{Adam, AdamConfig, Bank, BankConfig, BankData, Normalizer, SampleWindow, StepSize};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::robots::ur5;

fn random(rng: &mut ChaCha8Rng, scale: f64) -> [f64; 6] {
    std::array::from_fn(|_| rng.random_range(-scale..scale))
}

/// The replay's optimiser: SGD at the controller's step size, or Adam over the whole run.
enum Replay {
    Sgd(StepSize),
    Adam(Adam),
}

#[test]
fn adam_and_the_whole_window_are_eq8_replayed() {
    let model = ur5();
    let initial = Bank::new_random(&BankConfig::table_i(), Normalizer::identity(17, 5), 3).unwrap();
    for (optimizer, online_batch) in [
        (OnlineOptimizer::Adam, OnlineBatch::Draws),
        (OnlineOptimizer::Sgd, OnlineBatch::Window),
        (OnlineOptimizer::Adam, OnlineBatch::Window),
    ] {
        let config = LearnedConfig {
            online_optimizer: optimizer,
            online_batch,
            polyak_c: if optimizer == OnlineOptimizer::Adam {
                0.0
            } else {
                0.25
            },
            window: 4,
            draws: 2,
            sgd_steps: 2,
            learning_rate: 1e-3,
            ..LearnedConfig::default()
        };
        let mut controller = LearnedController::new(
            Some(initial.clone()),
            &model,
            OnlineMode::Online,
            config.clone(),
        )
        .unwrap();
        let mut replay = match optimizer {
            OnlineOptimizer::Sgd => Replay::Sgd(StepSize {
                lr: config.learning_rate,
                polyak_c: config.polyak_c,
            }),
            OnlineOptimizer::Adam => Replay::Adam(Adam::new(
                AdamConfig {
                    lr: config.learning_rate,
                    ..AdamConfig::default()
                },
                initial.n_params(),
            )),
        };
        let mut window = SampleWindow::new(17, 5, config.window);
        let mut draws = ChaCha8Rng::seed_from_u64(config.seed);
        let mut weights = initial.clone();
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let label = format!("{optimizer} {online_batch}");
        // more steps than the window holds, so that the window slides
        for k in 0..7 {
            let (q, qd) = (random(&mut rng, 2.0), random(&mut rng, 1.0));
            let (q_d, qd_d, qdd_d) = (
                random(&mut rng, 2.0),
                random(&mut rng, 1.0),
                random(&mut rng, 2.0),
            );
            let reference = Reference {
                q: &q_d,
                qd: &qd_d,
                qdd: &qdd_d,
            };
            let mut tau = [0.0; 6];
            controller.torque(&q, &qd, &reference, &mut tau).unwrap();
            let (qdd_measured, tau_applied) = (random(&mut rng, 2.0), random(&mut rng, 20.0));
            controller.observe(&qdd_measured, &tau_applied).unwrap();

            let (mut x, mut t) = (vec![0.0; 17], vec![0.0; 5]);
            let bank_config = weights.config().clone();
            bank_config
                .assemble_input(&q, &qd, &qdd_measured, &mut x)
                .unwrap();
            bank_config.assemble_target(&tau_applied, &mut t).unwrap();
            window.push(&x, &t).unwrap();
            let minibatch = match online_batch {
                OnlineBatch::Window => window.clone(),
                OnlineBatch::Draws => {
                    let mut batch = SampleWindow::new(17, 5, 1 + config.draws);
                    batch.push(&x, &t).unwrap();
                    for _ in 0..config.draws {
                        let i = draws.random_range(0..window.len());
                        let (xi, ti) = window.iter().nth(i).unwrap();
                        batch.push(xi, ti).unwrap();
                    }
                    batch
                }
            };
            if online_batch == OnlineBatch::Window {
                assert_eq!(
                    minibatch.len(),
                    (k + 1).min(config.window),
                    "{label} step {k}"
                );
            }
            let mut data = BankData::new(&weights, minibatch.len());
            for _ in 0..config.sgd_steps {
                match &mut replay {
                    Replay::Sgd(step) => weights.sgd_step(&mut data, &minibatch, *step).unwrap(),
                    Replay::Adam(adam) => weights.step(&mut data, &minibatch, adam).unwrap(),
                }
            }
            let updated = controller.bank().unwrap().unwrap();
            assert_eq!(updated, weights, "{label} step {k}: eq. 8 replayed");
        }
        assert_ne!(weights, initial, "{label} learns");
    }
}

#[test]
fn adam_and_sgd_take_different_steps() {
    // the readings are not the same code path under another name
    let model = ur5();
    let initial = Bank::new_random(&BankConfig::table_i(), Normalizer::identity(17, 5), 3).unwrap();
    let after = |optimizer, polyak_c| {
        let config = LearnedConfig {
            online_optimizer: optimizer,
            polyak_c,
            ..LearnedConfig::default()
        };
        let mut c =
            LearnedController::new(Some(initial.clone()), &model, OnlineMode::Online, config)
                .unwrap();
        let q = [0.1, -1.2, 1.4, -0.7, 1.1, 0.3];
        let zero = [0.0; 6];
        let reference = Reference {
            q: &q,
            qd: &zero,
            qdd: &zero,
        };
        let mut tau = [0.0; 6];
        c.torque(&q, &zero, &reference, &mut tau).unwrap();
        c.observe(
            &[0.4, -0.3, 0.2, 0.1, 0.0, -0.1],
            &[1.0, -2.0, 3.0, 0.5, 0.2, 0.0],
        )
        .unwrap();
        c.bank().unwrap().unwrap()
    };
    assert_ne!(
        after(OnlineOptimizer::Adam, 0.0),
        after(OnlineOptimizer::Sgd, 0.0)
    );
}

#[test]
fn adam_refuses_the_polyak_cap_and_more_threads() {
    let model = ur5();
    let initial = Bank::new_random(&BankConfig::table_i(), Normalizer::identity(17, 5), 3).unwrap();
    for (polyak_c, net_threads, what) in [(0.25, 1, "polyak_c"), (0.0, 2, "net_threads")] {
        let config = LearnedConfig {
            online_optimizer: OnlineOptimizer::Adam,
            polyak_c,
            net_threads,
            ..LearnedConfig::default()
        };
        let err = LearnedController::new(Some(initial.clone()), &model, OnlineMode::Online, config)
            .unwrap_err();
        assert!(
            matches!(err, ControllerError::InvalidParameter { what: w, .. } if w == what),
            "{err}"
        );
    }
    let fine = LearnedConfig {
        online_optimizer: OnlineOptimizer::Adam,
        polyak_c: 0.0,
        ..LearnedConfig::default()
    };
    assert!(LearnedController::new(Some(initial), &model, OnlineMode::Online, fine).is_ok());
}
