//! The minibatch step against the per-sample computation: one plain SGD step on the batch's
//! mean loss (paper eq. 8 averaged like `torch.nn.MSELoss()`), whose gradient is the mean of
//! the samples' gradients, each computed alone (a one-sample window, itself checked against
//! finite differences in `gradients.rs`), the step then applied in f64; and against the
//! optimizer's row-by-row update, which it equals bit for bit.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use idlearn_nn::{
    Bank, BankConfig, BankData, Gradients, NnError, Normalizer, Optimizer, SampleWindow, Sgd,
    StepSize,
};

use crate::gradients::{block_bank, flat_params, reference_losses, small_bank, window};

/// Each sample's gradient of its own squared error, alone, in flat parameter order.
fn per_sample_gradients(bank: &Bank, window: &SampleWindow) -> Vec<Vec<f64>> {
    let mut data = BankData::new(bank, 1);
    window
        .iter()
        .map(|(x, t)| {
            let mut one = SampleWindow::new(bank.n_inputs(), bank.n_nets(), 1);
            one.push(x, t).unwrap();
            let mut grads = Gradients::new(bank.n_params());
            bank.clone().step(&mut data, &one, &mut grads).unwrap();
            grads.as_slice().iter().map(|&g| f64::from(g)).collect()
        })
        .collect()
}

/// Checks one minibatch step of `bank` on `window` at `step` against the per-sample
/// reference; returns how many nets took a rate below `step.lr` (the Polyak cap binding).
fn check_step(bank: &Bank, window: &SampleWindow, step: StepSize, what: &str) -> usize {
    let batch = window.len();
    let mut stepped = bank.clone();
    let mut data = BankData::new(bank, batch);
    stepped.sgd_step(&mut data, window, step).unwrap();
    let p0 = flat_params(bank);
    let p1 = flat_params(&stepped);
    let per_sample = per_sample_gradients(bank, window);
    let losses = reference_losses(bank, &p0, window);
    let eps = f64::from(f32::EPSILON);
    let mut capped = 0;
    let mut offset = 0;
    for (k, net) in bank.nets().iter().enumerate() {
        let range = offset..offset + net.n_params();
        offset = range.end;
        let mean: Vec<f64> = range
            .clone()
            .map(|i| per_sample.iter().map(|g| g[i]).sum::<f64>() / batch as f64)
            .collect();
        let norm_sq: f64 = mean.iter().map(|g| g * g).sum();
        let rate = step.rate(losses[k], || norm_sq);
        capped += usize::from(rate < step.lr);
        for (i, &g) in range.zip(&mean) {
            let expected = p0[i] - rate * g;
            let g_abs = per_sample.iter().map(|g| g[i].abs()).sum::<f64>() / batch as f64;
            // The batched step adds each sample's product to the f32 weight by a fused
            // multiply-add: B roundings of the weight, ε/2 of its magnitude each. Each
            // sample's gradient, here and in the step, is within 64ε of the exact one
            // (relative, floored at 1e-2, the bound `gradients.rs` checks), so the two
            // differ by twice that, times the rate. The rate holds 256ε for the f32 dot
            // products of the gradient's norm behind a Polyak cap.
            let tolerance = eps * batch as f64 * (p0[i].abs() + rate * g_abs)
                + 128.0 * eps * rate * g_abs.max(1e-2)
                + 256.0 * eps * rate * g.abs();
            assert!(
                (p1[i] - expected).abs() <= tolerance,
                "{what}, net {k}, parameter {i}: {} vs {expected} (tolerance {tolerance:e})",
                p1[i]
            );
        }
    }
    capped
}

#[test]
fn a_minibatch_step_is_the_step_on_the_mean_of_its_samples_gradients() {
    // the small banks' rows go through the update's four-row blocks and its leftover rows,
    // Table I's through its blocks; 2, 3 and 5 samples: the update takes samples four at a time
    let table_i = Bank::new_random(&BankConfig::table_i(), Normalizer::identity(17, 5), 3).unwrap();
    let banks = [
        ("small", small_bank(41)),
        ("block", block_bank(42)),
        ("table I", table_i),
    ];
    for (name, bank) in &banks {
        for batch in [2, 3, 5] {
            let w = window(bank, batch, 43 + batch as u64);
            let what = format!("{name} bank, {batch} samples");
            // plain SGD, a Polyak cap far above the rate and one far below it (every net capped)
            let plain = check_step(bank, &w, StepSize::plain(0.05), &format!("{what}, plain"));
            let c = 0.5;
            let loose = StepSize {
                lr: 1e-4,
                polyak_c: c,
            };
            let tight = StepSize {
                lr: 1e4,
                polyak_c: c,
            };
            let unbound = check_step(bank, &w, loose, &format!("{what}, cap above"));
            let bound = check_step(bank, &w, tight, &format!("{what}, cap below"));
            assert_eq!((plain, unbound, bound), (0, 0, bank.n_nets()), "{what}");
        }
    }
}

/// Plain SGD through the optimizer's row-by-row path: each weight row's gradient formed in a
/// buffer, then `p += −lr·g` ([`Sgd`]'s update), never the fused kernels.
struct RowByRow(Sgd);

impl Optimizer for RowByRow {
    fn begin_step(&mut self, n_params: usize) -> Result<(), NnError> {
        self.0.begin_step(n_params)
    }

    fn update(&mut self, offset: usize, params: &mut [f32], grads: &[f32]) {
        self.0.update(offset, params, grads);
    }
}

#[test]
fn a_fused_minibatch_step_is_the_row_by_row_update_bit_for_bit() {
    // two to four samples take the fused minibatch kernel, five the row-by-row path itself
    let table_i = Bank::new_random(&BankConfig::table_i(), Normalizer::identity(17, 5), 4).unwrap();
    for (name, bank) in [("small", small_bank(51)), ("table I", table_i)] {
        for batch in 2..=5 {
            let w = window(&bank, batch, 52 + batch as u64);
            let mut data = BankData::new(&bank, batch);
            let (mut fused, mut row_by_row) = (bank.clone(), bank.clone());
            fused.step(&mut data, &w, &mut Sgd::plain(0.05)).unwrap();
            row_by_row
                .step(&mut data, &w, &mut RowByRow(Sgd::plain(0.05)))
                .unwrap();
            assert_eq!(fused, row_by_row, "{name} bank, {batch} samples");
            assert_ne!(
                fused, bank,
                "{name} bank, {batch} samples: the step moved nothing"
            );
        }
    }
}
