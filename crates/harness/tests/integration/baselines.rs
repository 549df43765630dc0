//! The model-based baselines in the closed loop on the Rapier plant: each answers case 2's
//! unknown payload better than backstepping, runs the same whatever the thread count, and the
//! adaptive controller's payload estimate reaches the per-step record, the run summary and the
//! MCAP log consistently.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use crate::common;

use harness::bench::{BenchPlan, Execution};
use harness::mcap_log::topics;
use harness::{CaseSpec, ControllerKind, LogTo, RunOptions};

const BASELINES: [ControllerKind; 3] = [
    ControllerKind::Pid,
    ControllerKind::Adaptive,
    ControllerKind::Observer,
];

#[test]
fn each_baseline_beats_backstepping_on_the_unknown_payload() {
    // seed 1, trajectory 0 of case 2: each baseline's own mechanism (integral, adaptation,
    // observer) removes most of the 2 kg payload's error that backstepping keeps
    let h = common::shipped(RunOptions::default());
    let case = common::case(2);
    let bs = h
        .run_trajectory(&case, ControllerKind::Backstepping, 1, 0, false)
        .unwrap();
    for kind in BASELINES {
        let run = h.run_trajectory(&case, kind, 1, 0, false).unwrap();
        println!(
            "{kind}: {:.3e} m (backstepping {:.3e} m)",
            run.metrics.rms_tool_error, bs.metrics.rms_tool_error
        );
        assert!(
            run.metrics.rms_tool_error < 0.5 * bs.metrics.rms_tool_error,
            "{kind}: {:e} vs backstepping {:e}",
            run.metrics.rms_tool_error,
            bs.metrics.rms_tool_error
        );
        assert_eq!(run.start, bs.start, "{kind} runs the same trajectory");
    }
}

#[test]
fn the_baselines_bench_is_the_same_on_one_and_two_threads() {
    let plan = BenchPlan {
        controllers: BASELINES.to_vec(),
        trajectories: 2,
        seed: 4,
    };
    let bench = common::ur5_bench(&[CaseSpec::Number(3), CaseSpec::Number(5)], plan);
    let run = |threads| {
        bench
            .run(&Execution {
                threads,
                ..Execution::default()
            })
            .unwrap()
            .to_json()
            .unwrap()
    };
    let one = run(1);
    assert_eq!(one, run(2));
    let report: serde_json::Value = serde_json::from_slice(&one).unwrap();
    for case in report["summary"]["cases"].as_array().unwrap() {
        for c in case["controllers"].as_array().unwrap() {
            assert_eq!(c["diverged"], 0, "{c}");
            let has_estimate = c["controller"] == "adaptive";
            assert_eq!(c.get("payload_estimate").is_some(), has_estimate, "{c}");
        }
    }
}

#[test]
fn the_payload_estimate_is_in_the_record_the_summary_and_the_log() {
    let setup = common::ur5_setup(RunOptions::default(), &[ControllerKind::Adaptive]);
    let case = common::case(2);
    let dir = std::env::temp_dir().join(format!("idlearn-baselines-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("adaptive.mcap");
    let never = || false;
    let run = setup
        .run(
            &case,
            ControllerKind::Adaptive,
            1,
            0,
            true,
            Some(LogTo {
                path: &path,
                stop: &never,
            }),
        )
        .unwrap();
    let log = run.record.log.as_ref().unwrap();
    let steps = log.steps();
    assert_eq!(log.payload_estimate.len(), 4 * steps);
    let masses: Vec<f64> = log.payload_estimate.chunks(4).map(|e| e[0]).collect();
    let tracking = run.record.payload_estimate.unwrap();
    assert_eq!(tracking.final_mass, masses[steps - 1]);
    assert_eq!(tracking.carried_mass, 2.0);
    // "settled after t": every estimate after t matches, the one just before does not
    let within = |m: f64| harness::PayloadTracking::within_tolerance(m, 2.0);
    let settled = tracking
        .settled_after
        .expect("the estimate ends within 5 %");
    let k = log.time.iter().position(|&t| t > settled).unwrap_or(steps);
    assert!(masses[k..].iter().all(|&m| within(m)));
    assert!(k == 0 || !within(masses[k - 1]), "settled at step {k}");
    // the log's channel carries the same estimates, one per step
    let bytes = std::fs::read(&path).unwrap();
    let logged: Vec<f64> = mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(Result::unwrap)
        .filter(|m| m.channel.topic == topics::PAYLOAD_ESTIMATE)
        .map(|m| {
            serde_json::from_slice::<serde_json::Value>(&m.data).unwrap()["mass"]
                .as_f64()
                .unwrap()
        })
        .collect();
    assert_eq!(logged, masses);
    // and backstepping's record has none
    let bs = setup
        .closed_loop()
        .run_trajectory(&case, ControllerKind::Backstepping, 1, 0, true)
        .unwrap();
    assert!(bs.payload_estimate.is_none() && bs.log.unwrap().payload_estimate.is_empty());
    std::fs::remove_dir_all(&dir).unwrap();
}
