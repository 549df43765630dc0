//! A report survives serde's binary round trip (how the Python `Report` pickles) with every
//! value bit for bit, a diverged run's NaN metrics and its optional fields included.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::common;

use harness::bench::{BenchPlan, Execution, Report, RunRow};
use harness::{CaseSpec, ControllerKind};

#[test]
fn a_report_with_a_diverged_run_round_trips_through_cbor() {
    let plan = BenchPlan {
        controllers: vec![ControllerKind::Backstepping, ControllerKind::Adaptive],
        trajectories: 2,
        seed: 3,
    };
    let bench = common::ur5_bench(&[CaseSpec::Number(2)], plan);
    let mut report = bench.run(&Execution::default()).unwrap();
    report.runs.push(RunRow::diverged(
        "case2",
        2,
        ControllerKind::Learned.into(),
        7,
        3,
        "diverged at step 9".into(),
    ));
    assert!(report.runs.iter().any(|r| r.payload_estimate.is_some()));
    let mut bytes = Vec::new();
    ciborium::into_writer(&report, &mut bytes).unwrap();
    let back: Report = ciborium::from_reader(bytes.as_slice()).unwrap();
    assert_eq!(back.to_json().unwrap(), report.to_json().unwrap());
    assert_eq!(back.text(), report.text());
    assert_eq!(back.runs_csv(), report.runs_csv());
    let last = back.runs.last().unwrap();
    assert!(last.rms_tool_error.is_nan() && last.error.as_deref() == Some("diverged at step 9"));
    // every other field compares exactly (the NaN row aside, PartialEq holds)
    assert_eq!(
        back.runs[..back.runs.len() - 1],
        report.runs[..report.runs.len() - 1]
    );
    assert_eq!(back.summary, report.summary);
}
