//! One plant step of the UR5 at the default configuration (4 substeps), and at 1 and 2
//! substeps for the accuracy/cost trade-off (accuracy: `tests/integration/ur5.rs`); and
//! Rapier's part of the 4-substep step alone ([`Plant::bare_step`]), the plant's floor.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use std::hint::black_box;
use std::path::PathBuf;

use criterion::{Criterion, criterion_group, criterion_main};
use dynamics::Model;
use sim::{Plant, PlantConfig};

fn ur5() -> Model {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../assets/ur5/ur5.urdf");
    Model::from_urdf_file(path, "tool0").unwrap()
}

const Q0: [f64; 6] = [0.3, -1.2, 1.5, -0.8, 1.2, 0.4];
const QD0: [f64; 6] = [0.5, -0.4, 0.6, 0.3, -0.5, 0.8];
const EPISODE: usize = 1000;

/// Torques of a computed-torque PD (RNEA on the model) that swings the arm back to `Q0`,
/// recorded once so the timed loop replays them and measures the plant alone.
fn recorded_torques(model: &Model, config: &PlantConfig) -> Vec<[f64; 6]> {
    let mut data = dynamics::Data::new(model);
    let mut plant = Plant::new(model, config.clone()).unwrap();
    plant.reset(&Q0, &QD0).unwrap();
    (0..EPISODE)
        .map(|_| {
            let s = plant.state();
            let qdd: Vec<f64> = (0..6)
                .map(|i| -25.0 * (s.q[i] - Q0[i]) - 10.0 * s.qd[i])
                .collect();
            let tau =
                dynamics::rnea(model, &mut data, s.q.as_slice(), s.qd.as_slice(), &qdd).unwrap();
            let tau: [f64; 6] = std::array::from_fn(|i| tau[i]);
            plant.step(&tau).unwrap();
            tau
        })
        .collect()
}

fn step(c: &mut Criterion) {
    let model = ur5();
    let mut group = c.benchmark_group("plant_step");
    for substeps in [4, 2, 1] {
        let config = PlantConfig {
            substeps,
            ..PlantConfig::default()
        };
        let torques = recorded_torques(&model, &config);
        let mut plant = Plant::new(&model, config).unwrap();
        group.bench_function(format!("ur5_{substeps}_substeps"), |b| {
            replay(b, &mut plant, &torques, |plant, tau| {
                black_box(plant.step(black_box(tau)).unwrap().q[0]);
            });
        });
        if substeps == 4 {
            group.bench_function("ur5_4_substeps_bare_rapier", |b| {
                replay(b, &mut plant, &torques, |plant, tau| {
                    plant.bare_step(black_box(tau));
                });
            });
        }
    }
    group.finish();
}

/// Replays the recorded episode from its start, over and over, one `step` an iteration.
fn replay(
    b: &mut criterion::Bencher<'_>,
    plant: &mut Plant,
    torques: &[[f64; 6]],
    mut step: impl FnMut(&mut Plant, &[f64; 6]),
) {
    let mut k = 0usize;
    b.iter(|| {
        if k.is_multiple_of(EPISODE) {
            plant.reset(&Q0, &QD0).unwrap();
        }
        step(plant, &torques[k % EPISODE]);
        k += 1;
    });
}

criterion_group!(benches, step);
criterion_main!(benches);
