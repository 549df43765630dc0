//! A benchmark split into parts ([`Part`]) and merged back ([`Report::merge`]) is the whole
//! plan's report, byte for byte, whatever the order the parts come in; an interrupted part
//! merges into an interrupted report of the runs that finished; reports that are not the parts
//! of one split (another plan, another realism profile) are refused with the reason.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::sync::atomic::{AtomicUsize, Ordering};

use harness::bench::{BenchPlan, BenchStatus, Execution, Part, Report};
use harness::{CaseSpec, ControllerKind, HarnessError, RunOptions};

use crate::common;

const CASES: [CaseSpec; 2] = [CaseSpec::Number(1), CaseSpec::Number(3)];

fn plan(seed: u64) -> BenchPlan {
    BenchPlan {
        controllers: vec![ControllerKind::Backstepping, ControllerKind::Observer],
        trajectories: 3,
        seed,
    }
}

fn parts(seed: u64, count: usize) -> Vec<Report> {
    let bench = common::ur5_bench(&CASES, plan(seed));
    (0..count)
        .map(|index| {
            bench
                .run(&Execution {
                    threads: 1,
                    part: Some(Part::new(index, count).unwrap()),
                    ..Execution::default()
                })
                .unwrap()
        })
        .collect()
}

fn mismatch(result: Result<Report, HarnessError>) -> String {
    match result {
        Err(e @ HarnessError::PartsMismatch { .. }) => e.to_string(),
        other => panic!("expected a mismatch, got {other:?}"),
    }
}

#[test]
fn merged_parts_are_the_whole_plan_byte_for_byte() {
    let whole = common::ur5_bench(&CASES, plan(0))
        .run(&Execution::default())
        .unwrap();
    let mut split = parts(0, 5);
    // 12 runs in 5 parts: every part has runs, and none has all of a case or controller
    assert!(split.iter().all(|p| (2..=3).contains(&p.runs.len())));
    assert_eq!(
        split.iter().map(|p| p.summary.runs_planned).sum::<usize>(),
        12
    );
    split.reverse();
    split.swap(1, 3);
    let merged = Report::merge(split).unwrap();
    assert_eq!(merged.runs_csv(), whole.runs_csv());
    assert_eq!(merged.to_json().unwrap(), whole.to_json().unwrap());
    assert_eq!(merged.markdown(), whole.markdown());
}

#[test]
fn reports_that_are_not_one_split_are_refused() {
    let split = parts(0, 2);
    let missing = mismatch(Report::merge(split[..1].to_vec()));
    assert!(missing.contains("parts 0 to 1 of 2"), "{missing}");
    let twice = mismatch(Report::merge(vec![split[0].clone(), split[0].clone()]));
    assert!(twice.contains("part 0 of 2"), "{twice}");
    let other_seed = parts(1, 2);
    let mixed = mismatch(Report::merge(vec![split[0].clone(), other_seed[1].clone()]));
    assert!(mixed.contains("part 1 is of another plan"), "{mixed}");
    let options = RunOptions {
        realism: common::assets().realism("ur5:sensors").unwrap(),
        ..RunOptions::default()
    };
    let realistic = common::ur5_bench_on(&CASES, plan(0), options)
        .run(&Execution {
            part: Some(Part::new(1, 2).unwrap()),
            ..Execution::default()
        })
        .unwrap();
    let other_arm = mismatch(Report::merge(vec![split[0].clone(), realistic]));
    assert!(
        other_arm.contains("part 1 is of another plan or other settings"),
        "{other_arm}"
    );
    let whole = common::ur5_bench(&CASES, plan(0))
        .run(&Execution::default())
        .unwrap();
    let not_a_part = mismatch(Report::merge(vec![whole]));
    assert!(not_a_part.contains("whole plan"), "{not_a_part}");
    assert!(mismatch(Report::merge(Vec::new())).contains("no parts"));
    assert!(matches!(
        Part::new(2, 2),
        Err(HarnessError::InvalidPart { index: 2, count: 2 })
    ));
}

#[test]
fn an_interrupted_part_merges_into_an_interrupted_report_of_the_runs_that_finished() {
    let bench = common::ur5_bench(&CASES, plan(0));
    let whole = bench.run(&Execution::default()).unwrap();
    let part = |index, stop: &(dyn Fn() -> bool + Sync), progress: &(dyn Fn() + Sync)| {
        bench
            .run(&Execution {
                threads: 1,
                stop,
                progress,
                part: Some(Part::new(index, 2).unwrap()),
                ..Execution::default()
            })
            .unwrap()
    };
    // part 0 stopped after its first run (one thread: the stop is polled between runs)
    let finished = AtomicUsize::new(0);
    let stopped = part(0, &|| finished.load(Ordering::SeqCst) >= 1, &|| {
        finished.fetch_add(1, Ordering::SeqCst);
    });
    let split = vec![stopped, part(1, &|| false, &|| {})];
    assert_eq!(split[0].summary.status, BenchStatus::Interrupted);
    assert_eq!(split[0].runs.len(), 1);
    let merged = Report::merge(split).unwrap();
    assert_eq!(merged.summary.status, BenchStatus::Interrupted);
    assert_eq!(
        (merged.summary.runs_planned, merged.summary.runs_completed),
        (12, 7)
    );
    // the runs that finished, in plan order, as the whole plan ran them
    let kept: Vec<_> = whole
        .runs
        .iter()
        .enumerate()
        .filter(|(n, _)| n % 2 == 1 || *n == 0)
        .map(|(_, row)| row.clone())
        .collect();
    assert_eq!(merged.runs, kept);
}
