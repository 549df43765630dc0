//! The closed loop and its parts, each per whole 1540-step trajectory (criterion's throughput
//! is the trajectory's steps, so `scripts/bench-floor.sh` reads a time per step):
//! - `closed_loop_concurrent`: backstepping and the learned controller on case 1, one run
//!   alone and two runs at once on two threads (as the main job runs them on two cores);
//! - `plant_alone`: each case's episode (plant, reference, metrics) replaying the torques of a
//!   backstepping run, with no controller: the plant's part of every run of that case;
//! - `closed_loop_case1`: the learned controller with its nets on two threads
//!   (`--net-threads 2`), and on the realistic UR5 (`--realism ur5`) both controllers with
//!   the ideal arm's parameters, whose ratio to the ideal runs is the cost of the realism
//!   itself, and the learned one with the profile's own parameters; and both controllers under
//!   the default supervisor (`--supervisor`), whose ratio to `closed_loop_concurrent`'s one run
//!   alone is the supervisor's cost on a run that never trips.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use criterion::{BenchmarkGroup, Criterion, Throughput, criterion_group, criterion_main};
use harness::{
    Assets, CaseSpec, ClosedLoop, ControllerKind, NamedCase, ParamSet, Robot, RobotSpec,
    RunOptions, SupervisorSettings, Testbed,
};
use std::hint::black_box;

const SEED: u64 = 11;

fn ur5() -> (Assets, Robot) {
    let assets = Assets::locate(None).unwrap();
    let robot = assets.robot(&RobotSpec::default()).unwrap();
    (assets, robot)
}

fn setup(assets: &Assets, robot: &Robot, options: RunOptions) -> Testbed {
    Testbed::new(
        assets.clone(),
        robot.clone(),
        options,
        &[ControllerKind::Learned],
        None,
    )
    .unwrap()
}

fn case(assets: &Assets, robot: &Robot, number: u64) -> NamedCase {
    assets.case_on(&CaseSpec::Number(number), robot).unwrap()
}

/// A group whose throughput is the steps of one trajectory of `case`.
fn per_step<'c>(
    c: &'c mut Criterion,
    name: &str,
    harness: &ClosedLoop,
    case: &NamedCase,
) -> BenchmarkGroup<'c, criterion::measurement::WallTime> {
    let steps = harness.trajectory(case.id, SEED, 0).unwrap().steps();
    let mut group = c.benchmark_group(name);
    group.sample_size(10);
    group.throughput(Throughput::Elements(steps as u64));
    group
}

fn concurrent(c: &mut Criterion) {
    let (assets, robot) = ur5();
    let case1 = case(&assets, &robot, 1);
    let one = setup(&assets, &robot, RunOptions::default());
    let harness = one.closed_loop();
    let mut group = per_step(c, "closed_loop_concurrent", harness, &case1);
    for kind in [ControllerKind::Backstepping, ControllerKind::Learned] {
        for runs in [1u64, 2] {
            group.bench_function(format!("{}_{runs}_runs", kind.name()), |b| {
                b.iter(|| {
                    // trajectory i on thread i; this thread runs the first
                    std::thread::scope(|scope| {
                        let others: Vec<_> = (1..runs)
                            .map(|i| {
                                let case1 = &case1;
                                scope.spawn(move || {
                                    harness.run_trajectory(case1, kind, SEED, i, false).unwrap()
                                })
                            })
                            .collect();
                        black_box(
                            harness
                                .run_trajectory(&case1, kind, SEED, 0, false)
                                .unwrap(),
                        );
                        for other in others {
                            black_box(other.join().unwrap());
                        }
                    });
                });
            });
        }
    }
    group.finish();
}

fn plant_alone(c: &mut Criterion) {
    let (assets, robot) = ur5();
    let one = setup(&assets, &robot, RunOptions::default());
    let harness = one.closed_loop();
    let case1 = case(&assets, &robot, 1);
    let mut group = per_step(c, "plant_alone", harness, &case1);
    for number in 1..=5 {
        let case = case(&assets, &robot, number);
        let run = harness
            .run_trajectory(&case, ControllerKind::Backstepping, SEED, 0, true)
            .unwrap();
        let log = run.log.unwrap();
        group.bench_function(format!("case{number}"), |b| {
            b.iter(|| {
                let mut episode = harness.episode(&case, SEED, 0).unwrap();
                for tau in log.tau_command.chunks_exact(log.nq) {
                    episode.step(black_box(tau)).unwrap();
                }
                black_box(episode.metrics())
            });
        });
    }
    group.finish();
}

fn variants(c: &mut Criterion) {
    let (assets, robot) = ur5();
    let case1 = case(&assets, &robot, 1);
    let run = |group: &mut BenchmarkGroup<'_, _>, name: &str, setup: &Testbed, kind| {
        group.bench_function(name, |b| {
            b.iter(|| {
                black_box(
                    setup
                        .closed_loop()
                        .run_trajectory(&case1, kind, SEED, 0, false)
                        .unwrap(),
                )
            })
        });
    };
    let two = setup(
        &assets,
        &robot,
        RunOptions {
            net_threads: 2,
            ..RunOptions::default()
        },
    );
    let mut group = per_step(c, "closed_loop_case1", two.closed_loop(), &case1);
    run(
        &mut group,
        "learned_net_threads2",
        &two,
        ControllerKind::Learned,
    );
    let profile = assets.realism("ur5").unwrap();
    let realistic = |params: ParamSet| {
        setup(
            &assets,
            &robot,
            RunOptions {
                realism: profile.clone(),
                controller_params: params.own().clone(),
                ..RunOptions::with_params(params.shared().clone())
            },
        )
    };
    let same_params = realistic(ParamSet::new(robot.params().clone()));
    for kind in [ControllerKind::Backstepping, ControllerKind::Learned] {
        let name = format!("{}_realistic_ur5", kind.name());
        run(&mut group, &name, &same_params, kind);
    }
    let tuned = realistic(
        profile
            .params_over(&ParamSet::new(robot.params().clone()))
            .unwrap(),
    );
    run(
        &mut group,
        "learned_realistic_ur5_tuned",
        &tuned,
        ControllerKind::Learned,
    );
    let supervised = setup(
        &assets,
        &robot,
        RunOptions {
            supervisor: Some(SupervisorSettings::default()),
            ..RunOptions::default()
        },
    );
    for kind in [ControllerKind::Backstepping, ControllerKind::Learned] {
        let name = format!("{}_supervised", kind.name());
        run(&mut group, &name, &supervised, kind);
    }
    group.finish();
}

criterion_group!(benches, concurrent, plant_alone, variants);
criterion_main!(benches);
