//! One plant step of the UR5 at the default configuration (4 substeps), and at 1 and 2
//! substeps for the accuracy/cost trade-off (accuracy: `tests/ur5.rs`).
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

fn step(c: &mut Criterion) {
    let model = ur5();
    let q0 = [0.3, -1.2, 1.5, -0.8, 1.2, 0.4];
    let qd0 = [0.5, -0.4, 0.6, 0.3, -0.5, 0.8];
    // a torque that keeps the arm moving without running away: gravity-sized, oscillating
    let tau = |k: usize| {
        let s = (k as f64 * 0.01).sin();
        [
            5.0 * s,
            -40.0 + 10.0 * s,
            -10.0 * s,
            1.0 * s,
            -0.5 * s,
            0.1 * s,
        ]
    };
    let mut group = c.benchmark_group("plant_step");
    for substeps in [4, 2, 1] {
        let config = PlantConfig {
            substeps,
            ..PlantConfig::default()
        };
        let mut plant = Plant::new(&model, config).unwrap();
        plant.reset(&q0, &qd0).unwrap();
        let mut k = 0usize;
        group.bench_function(format!("ur5_{substeps}_substeps"), |b| {
            b.iter(|| {
                k += 1;
                // restart the episode now and then so the state stays in the workspace
                if k.is_multiple_of(1000) {
                    plant.reset(&q0, &qd0).unwrap();
                }
                black_box(plant.step(black_box(&tau(k))).unwrap().q[0])
            })
        });
    }
    group.finish();
}

criterion_group!(benches, step);
criterion_main!(benches);
