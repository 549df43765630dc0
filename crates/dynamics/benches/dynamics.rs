//! Criterion benches of every algorithm on the UR5 at seeded random states.
//!
//! Run one with `cargo bench -p idlearn-dynamics --bench dynamics -- --warm-up-time 1
//! --measurement-time 3 <name>` (names: rnea, crba, nle, gravity, fk, jacobian,
//! forward_dynamics, coriolis_matrix, joint_torque_regressor,
//! slotine_li_regressor, slotine_li_torque).
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use dynamics::{Data, Model};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const STATES: usize = 64;

struct Setup {
    model: Model,
    data: Data,
    states: Vec<[[f64; 6]; 3]>,
}

fn setup() -> Setup {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/ur5/ur5.urdf");
    let model = Model::from_urdf_file(path, "tool0").unwrap();
    let data = Data::new(&model);
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut sample =
        |scale: f64| -> [f64; 6] { std::array::from_fn(|_| rng.random_range(-scale..scale)) };
    let states = (0..STATES)
        .map(|_| [sample(std::f64::consts::PI), sample(3.0), sample(10.0)])
        .collect();
    Setup {
        model,
        data,
        states,
    }
}

/// Benches `f` cycling over the seeded states.
fn bench(c: &mut Criterion, name: &str, mut f: impl FnMut(&Model, &mut Data, &[[f64; 6]; 3])) {
    let Setup {
        model,
        mut data,
        states,
    } = setup();
    let mut k = 0;
    c.bench_function(name, |b| {
        b.iter(|| {
            k = (k + 1) % STATES;
            f(black_box(&model), &mut data, black_box(&states[k]));
            black_box(&data);
        })
    });
}

fn benches(c: &mut Criterion) {
    bench(c, "rnea", |m, d, [q, qd, qdd]| {
        dynamics::rnea(m, d, q, qd, qdd).unwrap();
    });
    bench(c, "crba", |m, d, [q, _, _]| {
        dynamics::crba(m, d, q).unwrap();
    });
    bench(c, "nle", |m, d, [q, qd, _]| {
        dynamics::nonlinear_effects(m, d, q, qd).unwrap();
    });
    bench(c, "gravity", |m, d, [q, _, _]| {
        dynamics::gravity(m, d, q).unwrap();
    });
    bench(c, "fk", |m, d, [q, _, _]| {
        dynamics::forward_kinematics(m, d, q).unwrap();
    });
    bench(c, "jacobian", |m, d, [q, _, _]| {
        dynamics::tool_jacobian(m, d, q).unwrap();
    });
    bench(c, "forward_dynamics", |m, d, [q, qd, tau]| {
        dynamics::forward_dynamics(m, d, q, qd, tau).unwrap();
    });
    bench(c, "joint_torque_regressor", |m, d, [q, qd, qdd]| {
        dynamics::joint_torque_regressor(m, d, q, qd, qdd).unwrap();
    });
    // the reference velocity is any joint vector: the acceleration stands in for it
    bench(c, "slotine_li_regressor", |m, d, [q, qd, qdd]| {
        dynamics::slotine_li_regressor(m, d, q, qd, qdd, qdd).unwrap();
    });
    bench(c, "slotine_li_torque", |m, d, [q, qd, qdd]| {
        dynamics::slotine_li_torque(m, d, q, qd, qdd, qdd).unwrap();
    });
    bench(c, "coriolis_matrix", |m, d, [q, qd, _]| {
        dynamics::coriolis_matrix(m, d, q, qd).unwrap();
    });
}

criterion_group!(dynamics_benches, benches);
criterion_main!(dynamics_benches);
