//! `LearnedController::bank` hands back the weights online learning reached: moved from the
//! initial bank when learning, the initial bank when frozen, the same on one and two threads.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use idlearn_controllers::{Controller, LearnedConfig, LearnedController, OnlineMode, Reference};
use nn::{Bank, BankConfig, Normalizer};

use crate::robots::ur5;

fn bank_after_steps(bank: &Bank, mode: OnlineMode, net_threads: usize) -> Bank {
    let model = ur5();
    let config = LearnedConfig {
        net_threads,
        ..LearnedConfig::default()
    };
    let mut c = LearnedController::new(Some(bank.clone()), &model, mode, config).unwrap();
    let mut tau = [0.0; 6];
    for k in 0..5 {
        let s = 0.01 * k as f64;
        let q = [s, -1.2, 1.4 + s, -0.7, 1.1, 0.3];
        let qd = [0.1, -0.2, 0.3, 0.1, -0.1, 0.2];
        let reference = Reference {
            q: &q,
            qd: &qd,
            qdd: &[0.5, -0.3, 0.2, 0.1, 0.0, -0.1],
        };
        c.torque(&q, &qd, &reference, &mut tau).unwrap();
        c.observe(
            &[0.4, -0.3, 0.2, 0.1, 0.0, -0.1],
            &[1.0, -2.0, 3.0, 0.5, 0.2, 0.0],
        )
        .unwrap();
    }
    c.bank().unwrap().unwrap()
}

#[test]
fn the_bank_carries_the_online_updates_on_any_thread_count() {
    let initial = Bank::new_random(&BankConfig::table_i(), Normalizer::identity(17, 5), 4).unwrap();
    let learned = bank_after_steps(&initial, OnlineMode::Online, 1);
    assert_ne!(learned, initial);
    assert_eq!(bank_after_steps(&initial, OnlineMode::Online, 2), learned);
    assert_eq!(bank_after_steps(&initial, OnlineMode::Frozen, 2), initial);
}
