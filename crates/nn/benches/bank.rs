//! Bank of Table I (5 nets, 17 → 200 → 200 → 200 → 1): prediction and online updates.
//!
//! `cargo bench -p idlearn-nn --bench bank -- --warm-up-time 1 --measurement-time 3`

#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use idlearn_nn::{
    Adam, AdamConfig, Bank, BankConfig, BankData, Normalizer, ParallelBank, SampleWindow, StepSize,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn sample(rng: &mut ChaCha8Rng, n: usize) -> Vec<f64> {
    (0..n).map(|_| rng.random_range(-1.0..1.0)).collect()
}

fn setup(window_len: usize) -> (Bank, BankData, SampleWindow, Vec<f64>) {
    let config = BankConfig::table_i();
    let bank = Bank::new_random(&config, Normalizer::identity(17, 5), 1).unwrap();
    let data = BankData::new(&bank, window_len);
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let mut window = SampleWindow::new(17, 5, window_len);
    for _ in 0..window_len {
        window
            .push(&sample(&mut rng, 17), &sample(&mut rng, 5))
            .unwrap();
    }
    (bank, data, window, sample(&mut rng, 17))
}

fn predict(c: &mut Criterion) {
    let (bank, mut data, _, x) = setup(1);
    let mut tau = [0.0; 5];
    c.bench_function("bank_predict", |b| {
        b.iter(|| bank.predict(&mut data, black_box(&x), &mut tau).unwrap());
    });
}

fn predict_and_sgd(c: &mut Criterion) {
    for window_len in [1, 32] {
        let (mut bank, mut data, window, x) = setup(window_len);
        let mut tau = [0.0; 5];
        c.bench_function(&format!("bank_predict_sgd_window{window_len}"), |b| {
            b.iter(|| {
                bank.predict(&mut data, black_box(&x), &mut tau).unwrap();
                bank.sgd_step(&mut data, &window, 1e-3).unwrap();
            });
        });
    }
}

fn sgd_then_predict(c: &mut Criterion) {
    // plain SGD; held to the Polyak cap where the cap is above the rate and where it is below
    // (either way the gradient's norm, then the step at the rate it gives)
    let plain = StepSize::plain(1e-3);
    let polyak = |lr| StepSize { lr, polyak_c: 0.25 };
    for (window_len, step, name) in [
        (1, plain, ""),
        (32, plain, ""),
        (1, polyak(1e-3), "_polyak_unbound"),
        (1, polyak(10.0), "_polyak_bound"),
    ] {
        let (mut bank, mut data, window, x) = setup(window_len);
        let mut tau = [0.0; 5];
        c.bench_function(
            &format!("bank_sgd_step_then_predict_window{window_len}{name}"),
            |b| {
                b.iter(|| {
                    bank.sgd_steps_then_predict(
                        &mut data,
                        &window,
                        step,
                        1,
                        black_box(&x),
                        &mut tau,
                    )
                    .unwrap()
                });
            },
        );
    }
}

/// The minibatch step of the realistic profile's learned controller: `steps` SGD steps on a
/// batch of the newest sample and its draws from the window, then the prediction, the Polyak
/// cap computed and above the rate (as `…_window1_polyak_unbound`). Its floor is
/// `steps × (2 read + 1 update) + 1 read` passes over the weights
/// (`bank_weights_read_pass`, `bank_weights_update_pass`).
fn minibatch_steps_then_predict(c: &mut Criterion) {
    let step = StepSize {
        lr: 1e-3,
        polyak_c: 0.25,
    };
    for (batch, steps) in [(2, 1), (2, 3), (4, 1), (4, 3)] {
        let (mut bank, mut data, window, x) = setup(batch);
        let mut tau = [0.0; 5];
        c.bench_function(
            &format!("bank_sgd_steps{steps}_then_predict_batch{batch}_polyak_unbound"),
            |b| {
                b.iter(|| {
                    bank.sgd_steps_then_predict(
                        &mut data,
                        &window,
                        step,
                        steps,
                        black_box(&x),
                        &mut tau,
                    )
                    .unwrap()
                });
            },
        );
    }
}

/// The bank spread over two threads ([`ParallelBank`]): the caller's and one worker.
fn parallel(c: &mut Criterion) {
    let (bank, _, window, x) = setup(1);
    let mut parallel = ParallelBank::new(bank, 1, 2).unwrap();
    let mut tau = [0.0; 5];
    c.bench_function("parallel2_predict", |b| {
        b.iter(|| parallel.predict(black_box(&x), &mut tau).unwrap());
    });
    c.bench_function("parallel2_queue_step_then_predict_window1", |b| {
        b.iter(|| {
            parallel.queue_step(&window, 1e-3, 1).unwrap();
            parallel.predict(black_box(&x), &mut tau).unwrap()
        });
    });
}

fn predict_and_adam(c: &mut Criterion) {
    let (mut bank, mut data, window, x) = setup(1);
    let mut adam = Adam::new(AdamConfig::default(), bank.n_params());
    let mut tau = [0.0; 5];
    c.bench_function("bank_predict_adam_window1", |b| {
        b.iter(|| {
            bank.predict(&mut data, black_box(&x), &mut tau).unwrap();
            bank.step(&mut data, &window, &mut adam).unwrap();
        });
    });
}

/// Adam on one repeated sample drives the moments towards zero (the regime where PyTorch
/// without flush-to-zero slowed down several-fold): time a step after 30 000 of them.
/// The 30 000 steps run inside the bench's closure, so only a run that selects it pays them.
fn adam_after_long_run(c: &mut Criterion) {
    c.bench_function("bank_adam_window1_after_30k_steps", |b| {
        let (mut bank, mut data, window, _) = setup(1);
        let mut adam = Adam::new(AdamConfig::default(), bank.n_params());
        for _ in 0..30_000 {
            bank.step(&mut data, &window, &mut adam).unwrap();
        }
        b.iter(|| bank.step(&mut data, &window, &mut adam).unwrap());
    });
}

/// A read pass over the weights of every layer of every net, as a forward pass streams them:
/// each SIMD vector of weights is loaded once into one of eight independent multiply-add chains.
struct ReadPass<'a>(&'a Bank);

impl pulp::WithSimd for ReadPass<'_> {
    type Output = f32;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, simd: S) -> f32 {
        let x = simd.splat_f32s(0.5);
        let mut acc = [simd.splat_f32s(0.0); 8];
        for layer in self.0.nets().iter().flat_map(|net| net.layers()) {
            let (head, _) = S::as_simd_f32s(layer.weight());
            for block in head.chunks_exact(8) {
                for r in 0..8 {
                    acc[r] = simd.mul_add_e_f32s(block[r], x, acc[r]);
                }
            }
        }
        acc.iter().map(|&a| simd.reduce_sum_f32s(a)).sum()
    }
}

/// A read–write pass over the same weights, as an SGD update streams them: `w += c x`.
struct UpdatePass<'a>(&'a mut Bank);

impl pulp::WithSimd for UpdatePass<'_> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, simd: S) {
        let (c, x) = (simd.splat_f32s(1e-9), simd.splat_f32s(0.5));
        for net in self.0.nets_mut() {
            for layer in net.layers_mut() {
                let (head, _) = S::as_mut_simd_f32s(layer.weight_mut());
                for w in head {
                    *w = simd.mul_add_e_f32s(c, x, *w);
                }
            }
        }
    }
}

/// The memory floor of the online step: it reads every weight three times (the training
/// sample's forward pass, the backward pass, the prediction) and writes it once (the update,
/// fused with the prediction), so it cannot take less than two read passes and one update pass
/// over the bank's weights in their own buffers.
fn weights_stream(c: &mut Criterion) {
    let (mut bank, ..) = setup(1);
    let arch = pulp::Arch::new();
    c.bench_function("bank_weights_read_pass", |b| {
        b.iter(|| arch.dispatch(ReadPass(black_box(&bank))));
    });
    c.bench_function("bank_weights_update_pass", |b| {
        b.iter(|| arch.dispatch(UpdatePass(black_box(&mut bank))));
    });
}

criterion_group!(
    benches,
    predict,
    predict_and_sgd,
    sgd_then_predict,
    minibatch_steps_then_predict,
    parallel,
    predict_and_adam,
    adam_after_long_run,
    weights_stream
);
criterion_main!(benches);
