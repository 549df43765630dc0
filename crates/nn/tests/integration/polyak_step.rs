//! The Polyak-capped SGD step ([`StepSize`]) against the recorded gradient (itself checked
//! against finite differences in `gradients.rs`) and against what the cap promises a single
//! sample: `c = 1/2` removes its error to first order, `c = 1/4` flips its sign.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use idlearn_nn::{Bank, BankData, Gradients, NnError, SampleWindow, StepSize};

use crate::gradients::{flat_params, reference_losses, small_bank, window};

#[test]
fn a_capped_step_is_the_gradient_step_at_each_nets_polyak_rate() {
    // one sample takes the fused rank-one path, three the minibatch path
    for window_len in [1, 3] {
        let base = small_bank(11);
        let w = window(&base, window_len, 12);
        let mut data = BankData::new(&base, window_len);
        let mut grads = Gradients::new(base.n_params());
        base.clone().step(&mut data, &w, &mut grads).unwrap();
        let g: Vec<f64> = grads.as_slice().iter().map(|&v| f64::from(v)).collect();
        let losses = reference_losses(&base, &flat_params(&base), &w);
        let c = 0.5;
        // a rate far above every net's cap, and one far below
        for lr in [1e4, 1e-4] {
            let mut capped = base.clone();
            let step = StepSize { lr, polyak_c: c };
            capped.sgd_step(&mut data, &w, step).unwrap();
            let (p0, p1) = (flat_params(&base), flat_params(&capped));
            let mut offset = 0;
            let mut capped_nets = 0;
            for (k, net) in base.nets().iter().enumerate() {
                let range = offset..offset + net.n_params();
                offset = range.end;
                let norm_sq: f64 = g[range.clone()].iter().map(|v| v * v).sum();
                let rate = lr.min(losses[k] / (c * norm_sq));
                capped_nets += usize::from(rate < lr);
                for i in range {
                    let expected = p0[i] - rate * g[i];
                    // the step itself is taken at the capped rate: f32 rounding of the
                    // parameter and of its step only, whatever `lr` is
                    let rounding = 1e-6 * (p0[i].abs() + rate * g[i].abs()).max(1.0);
                    assert!(
                        (p1[i] - expected).abs() < rounding,
                        "window {window_len}, lr {lr}, net {k}, parameter {i}: {} vs {expected}",
                        p1[i]
                    );
                }
            }
            let expected_capped = if lr > 1.0 { base.n_nets() } else { 0 };
            assert_eq!(capped_nets, expected_capped, "window {window_len}, lr {lr}");
            if lr < 1.0 {
                // below the cap the step is plain SGD's, bit for bit
                let mut plain = base.clone();
                plain.sgd_step(&mut data, &w, lr).unwrap();
                assert_eq!(capped, plain);
            }
        }
    }
}

/// The standardised error f_k(x̃) − τ̃_k of each net on the window's only sample.
fn sample_errors(bank: &Bank, window: &SampleWindow) -> Vec<f64> {
    let mut data = BankData::new(bank, 1);
    let (x, t) = window.iter().next().unwrap();
    let mut tau = vec![0.0; bank.n_nets()];
    bank.predict(&mut data, x, &mut tau).unwrap();
    let n = bank.normalizer();
    (0..bank.n_nets())
        .map(|k| (tau[k] - t[k]) / n.output_std()[k])
        .collect()
}

#[test]
fn at_the_cap_one_sample_loses_its_error_at_c_one_half_and_flips_it_at_one_quarter() {
    let base = small_bank(21);
    // the sample's targets a little off the bank's own prediction, so that first order rules
    let mut probe = window(&base, 1, 22);
    let (x, _) = probe.iter().next().unwrap();
    let x = x.to_vec();
    let mut data = BankData::new(&base, 1);
    let mut tau = vec![0.0; base.n_nets()];
    base.predict(&mut data, &x, &mut tau).unwrap();
    let n = base.normalizer();
    let target: Vec<f64> = (0..base.n_nets())
        .map(|k| tau[k] + [0.01, -0.02][k] * n.output_std()[k])
        .collect();
    probe.clear();
    probe.push(&x, &target).unwrap();
    let before = sample_errors(&base, &probe);
    for (c, ratio) in [(0.5, 0.0), (0.25, -1.0)] {
        let mut bank = base.clone();
        bank.sgd_step(
            &mut data,
            &probe,
            StepSize {
                lr: 1e3,
                polyak_c: c,
            },
        )
        .unwrap();
        let after = sample_errors(&bank, &probe);
        for k in 0..base.n_nets() {
            let expected = ratio * before[k];
            assert!(
                (after[k] - expected).abs() < 0.05 * before[k].abs(),
                "c {c}, net {k}: error {} before, {} after, expected {expected}",
                before[k],
                after[k]
            );
        }
    }
    // plain SGD at the same rate throws the sample far past its target
    let mut plain = base.clone();
    plain.sgd_step(&mut data, &probe, 1e3).unwrap();
    let after = sample_errors(&plain, &probe);
    assert!(
        after
            .iter()
            .zip(&before)
            .all(|(a, b)| a.abs() > 10.0 * b.abs()),
        "{after:?}"
    );
}

#[test]
fn a_negative_or_non_finite_step_size_is_refused_and_changes_nothing() {
    let base = small_bank(31);
    let w = window(&base, 1, 32);
    let mut data = BankData::new(&base, 1);
    for step in [
        StepSize {
            lr: 1e-3,
            polyak_c: -0.25,
        },
        StepSize {
            lr: 1e-3,
            polyak_c: f64::NAN,
        },
        StepSize {
            lr: f64::INFINITY,
            polyak_c: 0.5,
        },
        StepSize::plain(-1e-3),
    ] {
        let mut bank = base.clone();
        let err = bank.sgd_step(&mut data, &w, step).unwrap_err();
        assert!(
            matches!(err, NnError::InvalidConfig { .. }),
            "{step:?}: {err}"
        );
        let mut tau = [0.0; 2];
        let x = w.iter().next().unwrap().0.to_vec();
        let err = bank
            .sgd_steps_then_predict(&mut data, &w, step, 1, &x, &mut tau)
            .unwrap_err();
        assert!(
            matches!(err, NnError::InvalidConfig { .. }),
            "{step:?}: {err}"
        );
        assert_eq!(bank, base, "{step:?}");
    }
}
