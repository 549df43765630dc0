//! One control step of each controller, without the plant: backstepping (eq. 14), the
//! learned controller (predict + offset + online update, eqs. 8, 12, 13) with a Table I bank,
//! its nets on the bench's thread alone and on two threads, and the model-based baselines
//! (PID, momentum observer, Slotine–Li) at their default gains.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use idlearn_controllers::{
    AdaptationGains, Backstepping, BacksteppingGains, ComputedTorquePid, Controller, LearnedConfig,
    LearnedController, MomentumObserver, OnlineMode, Reference, SlotineLi,
};
use nn::{Bank, BankConfig, Normalizer};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn model() -> dynamics::Model {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/ur5/ur5.urdf");
    let mut model = dynamics::Model::from_urdf_file(path, "tool0").unwrap();
    model
        .set_payload(dynamics::Payload::point_mass(
            0.2,
            nalgebra::Vector3::zeros(),
        ))
        .unwrap();
    model
}

/// Seeded states, references, measured accelerations and applied torques, cycled through by
/// the benches. The applied torque is drawn, not the command fed back: with the command as
/// target, online learning on these unrelated states chases its own offset and diverges.
fn inputs() -> Vec<[[f64; 6]; 7]> {
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    (0..64)
        .map(|_| {
            let mut s = [[0.0; 6]; 7];
            for row in s.iter_mut() {
                for v in row.iter_mut() {
                    *v = rng.random_range(-1.0..1.0);
                }
            }
            s
        })
        .collect()
}

fn step(c: &mut dyn Controller, s: &[[f64; 6]; 7], tau: &mut [f64; 6]) {
    let reference = Reference {
        q: &s[2],
        qd: &s[3],
        qdd: &s[4],
    };
    c.torque(&s[0], &s[1], &reference, tau).unwrap();
    c.observe(&s[5], &s[6]).unwrap();
}

fn control_step(c: &mut Criterion) {
    let model = model();
    let states = inputs();
    let mut tau = [0.0; 6];

    let mut backstepping = Backstepping::new(model.clone(), BacksteppingGains::default()).unwrap();
    let mut i = 0;
    c.bench_function("backstepping_step", |b| {
        b.iter(|| {
            i = (i + 1) % states.len();
            step(&mut backstepping, black_box(&states[i]), &mut tau);
        })
    });

    let gains = BacksteppingGains::default();
    let dt = 5.0 / 1540.0;
    let adaptation = AdaptationGains {
        payload: 100.0,
        friction: 30.0,
    };
    let baselines: [(&str, Box<dyn Controller>); 3] = [
        (
            "pid_step",
            Box::new(ComputedTorquePid::new(model.clone(), gains, 2000.0, dt).unwrap()),
        ),
        (
            "observer_step",
            Box::new(MomentumObserver::new(model.clone(), gains, 300.0, dt).unwrap()),
        ),
        (
            "adaptive_step",
            Box::new(SlotineLi::new(model.clone(), gains, adaptation, dt).unwrap()),
        ),
    ];
    for (name, mut controller) in baselines {
        c.bench_function(name, |b| {
            b.iter(|| {
                i = (i + 1) % states.len();
                step(controller.as_mut(), black_box(&states[i]), &mut tau);
            })
        });
    }

    // weights do not change the cost; the default online update does
    let bank = Bank::new_random(&BankConfig::table_i(), Normalizer::identity(17, 5), 3).unwrap();
    let two_threads = LearnedConfig {
        net_threads: 2,
        ..LearnedConfig::default()
    };
    for (name, mode, config) in [
        ("learned_step", OnlineMode::Online, LearnedConfig::default()),
        ("learned_step_net_threads2", OnlineMode::Online, two_threads),
        (
            "learned_step_frozen",
            OnlineMode::Frozen,
            LearnedConfig::default(),
        ),
    ] {
        let mut learned = LearnedController::new(Some(bank.clone()), &model, mode, config).unwrap();
        c.bench_function(name, |b| {
            b.iter(|| {
                i = (i + 1) % states.len();
                step(&mut learned, black_box(&states[i]), &mut tau);
            })
        });
    }
}

criterion_group!(benches, control_step);
criterion_main!(benches);
