//! One whole 1540-step case-1 trajectory per controller, plant included; the learned one also
//! with its nets on two threads (`--net-threads 2`).
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use criterion::{Criterion, criterion_group, criterion_main};
use idlearn_cli::harness::{ControllerKind, Harness, RunOptions};
use std::hint::black_box;

fn whole_case(c: &mut Criterion) {
    let harness = Harness::from_assets(RunOptions::default()).unwrap();
    let case = controllers::Case::paper(1).unwrap();
    let mut group = c.benchmark_group("closed_loop_case1");
    group.sample_size(10);
    for kind in [ControllerKind::Backstepping, ControllerKind::Learned] {
        if kind.needs_bank() && harness.bank().is_none() {
            continue;
        }
        group.bench_function(kind.name(), |b| {
            b.iter(|| {
                black_box(
                    harness
                        .run_trajectory(&case, 1, kind, 11, 0, false)
                        .unwrap(),
                )
            })
        });
    }
    let two_threads = RunOptions {
        learned: controllers::LearnedConfig {
            net_threads: 2,
            ..RunOptions::default().learned
        },
        ..RunOptions::default()
    };
    let harness = Harness::from_assets(two_threads).unwrap();
    if harness.bank().is_some() {
        group.bench_function("learned_net_threads2", |b| {
            b.iter(|| {
                black_box(
                    harness
                        .run_trajectory(&case, 1, ControllerKind::Learned, 11, 0, false)
                        .unwrap(),
                )
            })
        });
    }
    group.finish();
}

criterion_group!(benches, whole_case);
criterion_main!(benches);
