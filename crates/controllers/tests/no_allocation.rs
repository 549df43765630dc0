//! A control step allocates nothing once the controller is built: backstepping, the learned
//! controller (prediction, offset update, online SGD) and the model-based baselines (PID,
//! momentum observer, Slotine–Li with its regressor and projection), each checked by a global allocator that
//! counts every allocation made inside `assert_no_alloc`.

#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use assert_no_alloc::{AllocDisabler, assert_no_alloc, reset_violation_count, violation_count};
use idlearn_controllers::{
    AccelerationSignal, AdaptationGains, Backstepping, BacksteppingGains, ComputedTorquePid,
    Controller, LearnedConfig, LearnedController, MomentumObserver, OnlineBatch, OnlineMode,
    OnlineOptimizer, Reference, SlotineLi,
};
use nn::{Bank, BankConfig, Normalizer};

#[global_allocator]
static ALLOCATOR: AllocDisabler = AllocDisabler;

fn model() -> dynamics::Model {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/ur5/ur5.urdf");
    dynamics::Model::from_urdf_file(path, "tool0").unwrap()
}

/// Allocations counted while `steps` control steps of `controller` run, after two warm-up steps
/// (the first step may size nothing, but the deferred SGD step starts on the second).
fn allocations_in_steps(controller: &mut dyn Controller, steps: usize) -> u32 {
    let mut tau = [0.0; 6];
    let mut step = |k: usize, tau: &mut [f64; 6]| {
        let s = k as f64 * 1e-3;
        let q = [s, -1.2 + s, 1.4, -0.7, 1.1 - s, 0.3];
        let qd = [0.1, -0.2, 0.3, 0.1, -0.1, 0.2];
        let reference = Reference {
            q: &[s + 1e-3, -1.2 + s, 1.4, -0.7, 1.1 - s, 0.3],
            qd: &qd,
            qdd: &[0.5, -0.3, 0.2, 0.1, 0.0, -0.1],
        };
        controller.torque(&q, &qd, &reference, tau).unwrap();
        controller
            .observe(&[0.4, -0.3, 0.2, 0.1, 0.0, -0.1], tau)
            .unwrap();
    };
    for k in 0..2 {
        step(k, &mut tau);
    }
    reset_violation_count();
    assert_no_alloc(|| {
        for k in 2..2 + steps {
            step(k, &mut tau);
        }
    });
    violation_count()
}

fn learned(
    mode: OnlineMode,
    net_input: AccelerationSignal,
    draws: usize,
    net_threads: usize,
    learning_rate: f64,
) -> LearnedController {
    let bank = Bank::new_random(&BankConfig::table_i(), Normalizer::identity(17, 5), 3).unwrap();
    let config = LearnedConfig {
        net_input,
        draws,
        window: 8,
        net_threads,
        learning_rate,
        ..LearnedConfig::default()
    };
    LearnedController::new(Some(bank), &model(), mode, config).unwrap()
}

#[test]
fn the_counter_sees_an_allocation_in_the_checked_region() {
    reset_violation_count();
    assert_no_alloc(|| drop(std::hint::black_box(vec![0u8; 16])));
    assert!(violation_count() >= 1);
}

#[test]
fn backstepping_steps_do_not_allocate() {
    let mut c = Backstepping::new(model(), BacksteppingGains::default()).unwrap();
    assert_eq!(allocations_in_steps(&mut c, 50), 0);
}

#[test]
fn learned_steps_do_not_allocate() {
    // past the window's length, so the window drops samples while it is checked; with two
    // threads this checks the caller's side (hand-over, its own nets, gathering), the counter
    // being per thread, while the worker runs the same bank code as one thread does; at a
    // learning rate of 10 the Polyak cap binds on every step
    let lr = LearnedConfig::default().learning_rate;
    for (mode, input, draws, threads, lr) in [
        (OnlineMode::Online, AccelerationSignal::Reference, 0, 1, lr),
        (OnlineMode::Online, AccelerationSignal::Desired, 2, 1, lr),
        (OnlineMode::Frozen, AccelerationSignal::Reference, 0, 1, lr),
        (OnlineMode::Online, AccelerationSignal::Reference, 2, 2, lr),
        (
            OnlineMode::Online,
            AccelerationSignal::Reference,
            0,
            1,
            10.0,
        ),
    ] {
        let mut c = learned(mode, input, draws, threads, lr);
        assert_eq!(
            allocations_in_steps(&mut c, 20),
            0,
            "{mode:?}, net at {input:?}, {draws} draws, {threads} threads, rate {lr}"
        );
    }
}

#[test]
fn the_online_readings_steps_do_not_allocate() {
    // Adam's steps and the whole window as the minibatch, past the window's length
    let bank = Bank::new_random(&BankConfig::table_i(), Normalizer::identity(17, 5), 3).unwrap();
    for (online_optimizer, online_batch, polyak_c) in [
        (OnlineOptimizer::Adam, OnlineBatch::Draws, 0.0),
        (OnlineOptimizer::Sgd, OnlineBatch::Window, 0.25),
        (OnlineOptimizer::Adam, OnlineBatch::Window, 0.0),
    ] {
        let config = LearnedConfig {
            online_optimizer,
            online_batch,
            polyak_c,
            draws: 2,
            window: 8,
            ..LearnedConfig::default()
        };
        let mut c =
            LearnedController::new(Some(bank.clone()), &model(), OnlineMode::Online, config)
                .unwrap();
        assert_eq!(
            allocations_in_steps(&mut c, 20),
            0,
            "{online_optimizer} {online_batch}"
        );
    }
}

#[test]
fn model_based_baseline_steps_do_not_allocate() {
    let gains = BacksteppingGains::default();
    let dt = 5.0 / 1540.0;
    let adaptation = AdaptationGains {
        payload: 5.0,
        friction: 1.0,
    };
    let mut controllers: [(&str, Box<dyn Controller>); 3] = [
        (
            "pid",
            Box::new(ComputedTorquePid::new(model(), gains, 100.0, dt).unwrap()),
        ),
        (
            "observer",
            Box::new(MomentumObserver::new(model(), gains, 50.0, dt).unwrap()),
        ),
        (
            "adaptive",
            Box::new(SlotineLi::new(model(), gains, adaptation, dt).unwrap()),
        ),
    ];
    for (name, c) in &mut controllers {
        assert_eq!(allocations_in_steps(c.as_mut(), 20), 0, "{name}");
    }
}
