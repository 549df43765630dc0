//! The bank's forward pass, backward pass and fused updates against an independent f64
//! reference written here (naive loops) and its central finite differences.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use idlearn_nn::{
    Adam, AdamConfig, Bank, BankConfig, BankData, Feature, Gradients, Normalizer, SampleWindow,
    Sgd, SgdConfig, Signal, StepSize,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A small bank: 4 inputs, hidden 6 and 5, two nets.
pub(crate) fn small_bank(seed: u64) -> Bank {
    bank_with_hidden(seed, vec![6, 5])
}

/// The small bank's inputs and nets with hidden layers of 11 and 13: the second hidden layer's
/// 13 rows go through the backward pass's block of eight, its block of four and a single row
/// (13 = 8 + 4 + 1), and its 11 inputs through a SIMD vector and a tail, which the small
/// bank's six and five never reach (the first layer is not back-propagated through).
pub(crate) fn block_bank(seed: u64) -> Bank {
    bank_with_hidden(seed, vec![11, 13])
}

fn bank_with_hidden(seed: u64, hidden: Vec<usize>) -> Bank {
    let inputs = vec![
        Feature {
            signal: Signal::Q,
            joint: 0,
        },
        Feature {
            signal: Signal::Q,
            joint: 1,
        },
        Feature {
            signal: Signal::Qd,
            joint: 0,
        },
        Feature {
            signal: Signal::Qdd,
            joint: 1,
        },
    ];
    let config = BankConfig {
        inputs,
        output_joints: vec![0, 1],
        hidden,
    };
    let normalizer = Normalizer::new(
        vec![0.1, -0.2, 0.0, 0.5],
        vec![0.5, 2.0, 1.0, 3.0],
        vec![1.0, -2.0],
        vec![4.0, 0.5],
    )
    .unwrap();
    Bank::new_random(&config, normalizer, seed).unwrap()
}

pub(crate) fn window(bank: &Bank, len: usize, seed: u64) -> SampleWindow {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut w = SampleWindow::new(bank.n_inputs(), bank.n_nets(), len);
    for _ in 0..len {
        let x: Vec<f64> = (0..bank.n_inputs())
            .map(|_| rng.random_range(-2.0..2.0))
            .collect();
        let t: Vec<f64> = (0..bank.n_nets())
            .map(|_| rng.random_range(-3.0..3.0))
            .collect();
        w.push(&x, &t).unwrap();
    }
    w
}

/// The bank's parameters in flat order (net, layer, weight then bias), as f64.
pub(crate) fn flat_params(bank: &Bank) -> Vec<f64> {
    let mut p = Vec::new();
    for net in bank.nets() {
        for layer in net.layers() {
            p.extend(layer.weight().iter().map(|&v| f64::from(v)));
            p.extend(layer.bias().iter().map(|&v| f64::from(v)));
        }
    }
    p
}

/// Reference forward of net `k` in f64 with the parameters `p` (flat order), standardised.
pub(crate) fn reference_net(bank: &Bank, p: &[f64], k: usize, x_norm: &[f64]) -> f64 {
    let mut offset: usize = bank.nets()[..k].iter().map(|n| n.n_params()).sum();
    let layers = bank.nets()[k].layers();
    let mut x = x_norm.to_vec();
    for (l, layer) in layers.iter().enumerate() {
        let (n_in, n_out) = (layer.in_features(), layer.out_features());
        let w = &p[offset..offset + n_in * n_out];
        let b = &p[offset + n_in * n_out..offset + n_in * n_out + n_out];
        offset += n_in * n_out + n_out;
        let mut y: Vec<f64> = (0..n_out)
            .map(|i| b[i] + (0..n_in).map(|j| w[i * n_in + j] * x[j]).sum::<f64>())
            .collect();
        if l + 1 < layers.len() {
            y.iter_mut().for_each(|v| *v = v.tanh());
        }
        x = y;
    }
    x[0]
}

/// Σ_k (1/B) Σ_b (f_k(x̃_b) − τ̃_bk)², the loss the bank's step descends.
fn reference_loss(bank: &Bank, p: &[f64], window: &SampleWindow) -> f64 {
    reference_losses(bank, p, window).iter().sum()
}

/// Each net's term of [`reference_loss`], (1/B) Σ_b (f_k(x̃_b) − τ̃_bk)².
pub(crate) fn reference_losses(bank: &Bank, p: &[f64], window: &SampleWindow) -> Vec<f64> {
    let n = bank.normalizer();
    let batch = window.len() as f64;
    let mut losses = vec![0.0; bank.n_nets()];
    for (x, t) in window.iter() {
        let x_norm: Vec<f64> = x
            .iter()
            .enumerate()
            .map(|(i, v)| (v - n.input_mean()[i]) / n.input_std()[i])
            .collect();
        for (k, &tk) in t.iter().enumerate() {
            let target = (tk - n.output_mean()[k]) / n.output_std()[k];
            let e = reference_net(bank, p, k, &x_norm) - target;
            losses[k] += e * e / batch;
        }
    }
    losses
}

#[test]
fn predict_matches_the_f64_reference() {
    let bank = small_bank(3);
    let mut data = BankData::new(&bank, 1);
    let p = flat_params(&bank);
    let n = bank.normalizer();
    let w = window(&bank, 5, 4);
    for (x, _) in w.iter() {
        let mut tau = [0.0; 2];
        bank.predict(&mut data, x, &mut tau).unwrap();
        let x_norm: Vec<f64> = x
            .iter()
            .enumerate()
            .map(|(i, v)| (v - n.input_mean()[i]) / n.input_std()[i])
            .collect();
        for (k, &tau_k) in tau.iter().enumerate() {
            let reference =
                reference_net(&bank, &p, k, &x_norm) * n.output_std()[k] + n.output_mean()[k];
            assert!(
                (tau_k - reference).abs() <= 1e-5 * reference.abs().max(1.0),
                "net {k}: {} vs {reference}",
                tau_k
            );
        }
    }
}

#[test]
fn backward_matches_central_finite_differences_of_the_f64_reference() {
    for (window_len, mut bank) in [(1, small_bank(5)), (3, small_bank(5)), (2, block_bank(5))] {
        let w = window(&bank, window_len, 6);
        let mut data = BankData::new(&bank, window_len);
        let mut grads = Gradients::new(bank.n_params());
        let before = bank.clone();
        bank.step(&mut data, &w, &mut grads).unwrap();
        assert_eq!(
            bank, before,
            "recording gradients must not change the parameters"
        );
        let p = flat_params(&bank);
        let h = 1e-6;
        // The central difference of the f64 reference is off by its truncation, h²·|∂³L|/6 ~
        // 1e-12, and its rounding, ε_f64·|L|/h ~ 1e-10, both far below the f32 rounding of the
        // bank's backward pass, a few tens of f32 ulps over the chain of products of this small
        // bank; so the relative error (floored at 1e-2) must stay within that.
        let bound = 64.0 * f64::from(f32::EPSILON);
        for (i, &g) in grads.as_slice().iter().enumerate() {
            let (mut plus, mut minus) = (p.clone(), p.clone());
            plus[i] += h;
            minus[i] -= h;
            let fd =
                (reference_loss(&bank, &plus, &w) - reference_loss(&bank, &minus, &w)) / (2.0 * h);
            let err = (f64::from(g) - fd).abs() / fd.abs().max(1e-2);
            assert!(
                err < bound,
                "window {window_len}, parameter {i}: backward {g}, finite difference {fd}, \
                 relative error {err:e} past the f32 bound {bound:e}"
            );
        }
        // the losses reported are the reference loss split by net
        let total: f64 = data.losses().iter().map(|&l| f64::from(l)).sum();
        assert!((total - reference_loss(&bank, &p, &w)).abs() < 1e-5);
    }
}

#[test]
fn fused_sgd_and_adam_steps_equal_the_update_rules_applied_to_the_recorded_gradient() {
    // one sample takes the fused rank-one paths, four the minibatch paths
    for window_len in [1, 4] {
        fused_steps_equal_update_rules(window_len);
    }
}

fn fused_steps_equal_update_rules(window_len: usize) {
    let w = window(&small_bank(1), window_len, 8);
    let base = small_bank(7);
    let mut data = BankData::new(&base, window_len);
    let mut grads = Gradients::new(base.n_params());
    base.clone().step(&mut data, &w, &mut grads).unwrap();
    let g = grads.as_slice();
    let p0 = flat_params(&base);

    // plain SGD: p − lr g
    let mut sgd_bank = base.clone();
    sgd_bank.sgd_step(&mut data, &w, 0.05).unwrap();
    for (i, (&p1, &p)) in flat_params(&sgd_bank).iter().zip(&p0).enumerate() {
        let expected = p - 0.05 * f64::from(g[i]);
        assert!(
            (p1 - expected).abs() < 1e-6,
            "parameter {i}: {p1} vs {expected}"
        );
    }

    // SGD with momentum and weight decay, first step: b = g + λp, p − lr b
    let mut momentum_bank = base.clone();
    let config = SgdConfig {
        lr: 0.05,
        momentum: 0.9,
        weight_decay: 0.01,
    };
    momentum_bank
        .step(&mut data, &w, &mut Sgd::new(config, base.n_params()))
        .unwrap();
    for (i, (&p1, &p)) in flat_params(&momentum_bank).iter().zip(&p0).enumerate() {
        let expected = p - 0.05 * (f64::from(g[i]) + 0.01 * p);
        assert!(
            (p1 - expected).abs() < 1e-6,
            "parameter {i}: {p1} vs {expected}"
        );
    }

    // Adam, first step: m̂ = g, v̂ = g², p − lr g / (|g| + ε)
    let mut adam_bank = base.clone();
    let mut adam = Adam::new(AdamConfig::default(), base.n_params());
    adam_bank.step(&mut data, &w, &mut adam).unwrap();
    for (i, (&p1, &p)) in flat_params(&adam_bank).iter().zip(&p0).enumerate() {
        let gi = f64::from(g[i]);
        let expected = p - 1e-3 * gi / (gi.abs() + 1e-8);
        assert!(
            (p1 - expected).abs() < 1e-6,
            "parameter {i}: {p1} vs {expected}"
        );
    }
    assert_eq!(adam.steps(), 1);
}

#[test]
fn zero_output_bank_predicts_the_output_mean_and_learns_from_the_last_layer_in() {
    let reference = small_bank(9);
    let mut bank =
        Bank::zero_output(reference.config(), reference.normalizer().clone(), 9).unwrap();
    let mut data = BankData::new(&bank, 2);
    let w = window(&bank, 2, 10);
    let mut tau = [0.0; 2];
    for (x, _) in w.iter() {
        bank.predict(&mut data, x, &mut tau).unwrap();
        assert_eq!(tau.to_vec(), bank.normalizer().output_mean().to_vec());
    }
    let hidden_before = bank.nets()[0].layers()[0].weight().to_vec();
    bank.sgd_step(&mut data, &w, 0.1).unwrap();
    assert_eq!(
        bank.nets()[0].layers()[0].weight(),
        &hidden_before[..],
        "first step moves the last layer only"
    );
    assert!(
        bank.nets()[0].layers()[2]
            .weight()
            .iter()
            .any(|&v| v != 0.0)
    );
    bank.sgd_step(&mut data, &w, 0.1).unwrap();
    assert_ne!(bank.nets()[0].layers()[0].weight(), &hidden_before[..]);
}

#[test]
fn repeated_sgd_steps_reduce_the_window_loss() {
    let mut bank = small_bank(11);
    let w = window(&bank, 8, 12);
    let mut data = BankData::new(&bank, 8);
    let start = reference_loss(&bank, &flat_params(&bank), &w);
    for _ in 0..200 {
        bank.sgd_step(&mut data, &w, 0.05).unwrap();
    }
    let end = reference_loss(&bank, &flat_params(&bank), &w);
    assert!(end < 0.5 * start, "loss {start} → {end}");
}

#[test]
fn step_checks_window_and_workspace_sizes() {
    let mut bank = small_bank(1);
    let mut data = BankData::new(&bank, 2);
    let empty = SampleWindow::new(4, 2, 3);
    assert!(matches!(
        bank.sgd_step(&mut data, &empty, 0.1),
        Err(idlearn_nn::NnError::EmptyWindow)
    ));
    let too_long = window(&bank, 3, 1);
    assert!(bank.sgd_step(&mut data, &too_long, 0.1).is_err());
    let wrong_width = SampleWindow::new(5, 2, 1);
    let mut wrong = wrong_width.clone();
    wrong.push(&[0.0; 5], &[0.0; 2]).unwrap();
    assert!(bank.sgd_step(&mut data, &wrong, 0.1).is_err());
    let mut adam = Adam::new(AdamConfig::default(), 10);
    assert!(
        bank.step(&mut data, &window(&bank, 1, 2), &mut adam)
            .is_err()
    );
    let other = Bank::new_random(&BankConfig::table_i(), Normalizer::identity(17, 5), 0).unwrap();
    let mut tau = [0.0; 2];
    assert!(
        bank.predict(&mut BankData::new(&other, 1), &[0.0; 4], &mut tau)
            .is_err()
    );
    assert!(bank.predict(&mut data, &[0.0; 3], &mut tau).is_err());
    // a NaN or infinite input is named, by predict and by the fused step-then-predict alike
    let before = bank.clone();
    let nan = [0.0, f64::NAN, 0.0, 0.0];
    let e = bank.predict(&mut data, &nan, &mut tau).unwrap_err();
    assert!(e.to_string().contains("input[1] is not finite"), "{e}");
    let e = bank
        .sgd_steps_then_predict(
            &mut data,
            &window(&bank, 1, 2),
            0.1,
            1,
            &[0.0, 0.0, 0.0, f64::INFINITY],
            &mut tau,
        )
        .unwrap_err();
    assert!(e.to_string().contains("input[3] is not finite"), "{e}");
    assert_eq!(
        bank, before,
        "a refused step leaves the weights as they were"
    );
}

#[test]
fn sgd_steps_then_predict_equals_the_steps_followed_by_predict() {
    // the small bank's rows go through the kernels' leftover paths, Table I's through their
    // blocks; plain SGD, and a Polyak cap that binds on every step
    let table_i = Bank::new_random(&BankConfig::table_i(), Normalizer::identity(17, 5), 3).unwrap();
    let capped = StepSize {
        lr: 50.0,
        polyak_c: 0.5,
    };
    let plans = [(1, 1), (4, 1), (3, 2), (2, 0)];
    for (bank, plans) in [(small_bank(21), &plans[..]), (table_i, &plans[..2])] {
        for (&(window_len, steps), step) in plans
            .iter()
            .flat_map(|plan| [(plan, StepSize::plain(0.01)), (plan, capped)])
        {
            let what = format!("{window_len} samples, {steps} steps, {step:?}");
            let w = window(&bank, window_len, 20);
            let x: Vec<f64> = (0..bank.n_inputs()).map(|i| 0.3 * i as f64 - 1.2).collect();
            let mut separate = bank.clone();
            let mut fused = separate.clone();
            let mut data = BankData::new(&separate, window_len);
            let mut tau_separate = vec![0.0; bank.n_nets()];
            let mut tau_fused = tau_separate.clone();
            for _ in 0..3 {
                for _ in 0..steps {
                    separate.sgd_step(&mut data, &w, step).unwrap();
                }
                let losses = data.losses().to_vec();
                separate.predict(&mut data, &x, &mut tau_separate).unwrap();
                fused
                    .sgd_steps_then_predict(&mut data, &w, step, steps, &x, &mut tau_fused)
                    .unwrap();
                assert_eq!(tau_fused, tau_separate, "{what}");
                assert_eq!(fused, separate, "{what}");
                if steps > 0 {
                    assert_eq!(data.losses(), losses.as_slice(), "the last step's losses");
                }
            }
            // the prediction reads the updated weights, not the ones before the steps
            if steps > 0 {
                let mut before = vec![0.0; bank.n_nets()];
                bank.predict(&mut data, &x, &mut before).unwrap();
                let mut once = bank.clone();
                let mut after = before.clone();
                once.sgd_steps_then_predict(&mut data, &w, 0.5, steps, &x, &mut after)
                    .unwrap();
                assert!(after.iter().zip(&before).all(|(a, b)| a != b), "{what}");
            }
        }
    }
}
