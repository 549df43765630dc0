//! The supervisor and the arm's own stops in whole runs: a supervisor that never trips changes
//! no number of a run, a controller that goes wild is caught and its run finishes on the
//! fallback, the `/supervisor` channel logs every step, and the protective stops end a run on
//! the step where a joint first passes its rated speed or its following-error limit.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::sync::Arc;

use controllers::{Backstepping, Controller, ControllerError, Reference, Telemetry};
use harness::bench::{BenchPlan, Execution, RunOutcome};
use harness::mcap_log::topics;
use harness::{
    CaseSpec, ClosedLoop, ControllerContext, ControllerFactory, ControllerKind, CustomController,
    HarnessError, RunOptions, RunRecord, StoppedRun, SupervisorSettings,
};

use crate::common;

fn supervised(settings: SupervisorSettings) -> RunOptions {
    RunOptions {
        supervisor: Some(settings),
        ..RunOptions::default()
    }
}

/// `record` without what only a supervised run has.
fn unsupervised(mut record: RunRecord) -> RunRecord {
    record.supervision = None;
    if let Some(log) = record.log.as_mut() {
        log.supervisor = None;
    }
    record
}

#[test]
fn a_supervisor_that_never_trips_changes_no_number_of_the_run() {
    // the learned controller learns online: every command and every update must be the
    // same, step for step
    let case = common::case(2);
    let plain = common::shipped(RunOptions::default());
    let watched = common::shipped(supervised(SupervisorSettings::default()));
    for kind in [ControllerKind::Learned, ControllerKind::Adaptive] {
        let without = plain.run_trajectory(&case, kind, 0, 1, true).unwrap();
        let with = watched.run_trajectory(&case, kind, 0, 1, true).unwrap();
        let supervision = with.supervision.unwrap();
        assert_eq!(
            supervision.trips, 0,
            "{kind}: the test needs a run without a trip"
        );
        assert_eq!(supervision.steps, 1540);
        assert_eq!(supervision.fallback_steps, 0);
        assert!(supervision.peak_slew > 0.0 && supervision.peak_model > 0.0);
        assert_eq!(
            with.log
                .as_ref()
                .unwrap()
                .supervisor
                .as_ref()
                .unwrap()
                .len(),
            1540
        );
        assert_eq!(unsupervised(with), without, "{kind}");
    }
}

#[test]
fn the_model_bound_is_backstepping_at_the_supervised_controllers_own_gains() {
    // backstepping at gains of its own commands exactly the bound's reference: distance 0
    let mut stiff = harness::ControllerParams::default();
    (stiff.kp, stiff.kd) = (60.0, 90.0);
    let options = RunOptions {
        controller_params: [(ControllerKind::Backstepping, stiff)].into(),
        ..supervised(SupervisorSettings::default())
    };
    let harness = common::shipped(options);
    let record = harness
        .run_trajectory(&common::case(2), ControllerKind::Backstepping, 0, 1, false)
        .unwrap();
    let supervision = record.supervision.unwrap();
    assert_eq!(supervision.trips, 0);
    assert!(
        supervision.peak_model < 1e-12,
        "distance {} from the bound's reference",
        supervision.peak_model
    );
}

/// Backstepping whose command leaves the model (a learner gone wrong) from step `wild_from` on.
struct GoesWild {
    inner: Backstepping,
    step: usize,
    wild_from: usize,
}

impl Controller for GoesWild {
    fn nq(&self) -> usize {
        self.inner.nq()
    }

    fn torque(
        &mut self,
        q: &[f64],
        qd: &[f64],
        reference: &Reference<'_>,
        tau: &mut [f64],
    ) -> Result<(), ControllerError> {
        self.inner.torque(q, qd, reference, tau)?;
        if self.step >= self.wild_from {
            // 25 N·m off the model on wrist 1 (its effort limit is 28 N·m): beyond the
            // model bound, and a jump beyond the slew limit
            tau[3] += 25.0;
        }
        self.step += 1;
        Ok(())
    }

    fn telemetry(&self) -> Telemetry<'_> {
        self.inner.telemetry()
    }
}

fn goes_wild(wild_from: usize) -> CustomController {
    let factory: ControllerFactory = Arc::new(move |context: &ControllerContext<'_>| {
        Ok(Box::new(GoesWild {
            inner: Backstepping::new(context.model.clone(), context.params.gains())?,
            step: 0,
            wild_from,
        }) as Box<dyn Controller>)
    });
    CustomController::new("wild", factory).unwrap()
}

fn run_wild(harness: &ClosedLoop, wild_from: usize) -> Result<RunRecord, StoppedRun> {
    harness.run_custom(&common::case(1), &goes_wild(wild_from), "ur5", 0, 0, true)
}

#[test]
fn the_arm_stops_on_the_first_step_a_joint_passes_its_rated_speed() {
    let stops = RunOptions {
        protective_stops: true,
        ..RunOptions::default()
    };
    let harness = common::shipped(stops);
    let Err(StoppedRun { error, partial, .. }) = run_wild(&harness, 300) else {
        panic!("the wild controller's run must stop");
    };
    let HarnessError::ProtectiveStop {
        step, ref joint, ..
    } = error
    else {
        panic!("not a protective stop: {error}");
    };
    assert!(error.is_protective_stop() && !error.is_divergence());
    let log = partial.unwrap().log.unwrap();
    // the rated speeds, the URDF's velocity limits (3.15 rad/s on every UR5 joint)
    let rated: Vec<f64> = common::ur5()
        .model
        .bodies()
        .iter()
        .map(|b| b.limits.velocity)
        .collect();
    assert!(rated.iter().all(|v| *v == 3.15));
    let fastest = |k: usize| {
        (0..6)
            .map(|j| log.qd[k * 6 + j].abs() / rated[j])
            .fold(0.0, f64::max)
    };
    assert_eq!(
        log.steps(),
        step + 1,
        "the log ends on the step the arm stopped"
    );
    assert!(fastest(step) > 1.0 && (0..step).all(|k| fastest(k) <= 1.0));
    assert!(step >= 300 && joint.starts_with("wrist"), "{step} {joint}");
    // without the stops the same run goes on to its end
    let plain = common::shipped(RunOptions::default());
    let record = run_wild(&plain, 300).unwrap();
    assert_eq!(record.log.unwrap().q[..6 * step], log.q[..6 * step]);
}

#[test]
fn the_arm_stops_where_the_following_error_passes_the_robot_files_limit() {
    let limit = 0.01;
    let options = RunOptions {
        protective_stops: true,
        following_error_limit: Some(limit),
        ..RunOptions::default()
    };
    let harness = common::shipped(options);
    // backstepping without the payload's model leaves its path by more than 0.01 rad
    let Err(StoppedRun { error, partial, .. }) =
        harness.run_trajectory(&common::case(2), ControllerKind::Backstepping, 0, 0, true)
    else {
        panic!("the run must stop");
    };
    let HarnessError::ProtectiveStop { step, reason, .. } = error else {
        panic!("not a protective stop: {error}");
    };
    assert!(reason.contains("following error"), "{reason}");
    let log = partial.unwrap().log.unwrap();
    let worst = |k: usize| {
        (0..6)
            .map(|j| (log.q[k * 6 + j] - log.q_desired[k * 6 + j]).abs())
            .fold(0.0, f64::max)
    };
    assert!(worst(step) > limit && (0..step).all(|k| worst(k) <= limit));
}

#[test]
fn the_supervisor_catches_a_controller_gone_wild_and_the_run_finishes() {
    let options = RunOptions {
        protective_stops: true,
        ..supervised(SupervisorSettings::default())
    };
    let harness = common::shipped(options);
    let record = run_wild(&harness, 300).unwrap();
    let supervision = record.supervision.unwrap();
    // the jump of the wrists' command trips the slew limit and the model bound on step 300
    assert_eq!(supervision.first_trip_step, Some(300));
    assert_eq!(supervision.bounds.joined(), "slew+model");
    // it returns, goes wild again at once, and the fallback takes over each time
    assert!(supervision.trips > 1);
    assert!(supervision.fallback_steps > 1000);
    // the fallback tracks: the observer's error on case 1 is below 0.1 mm
    assert!(record.metrics.rms_tool_error < 1e-3);
    let log = record.log.unwrap();
    let steps = log.supervisor.as_ref().unwrap();
    assert_eq!(steps.len(), log.steps());
    assert_eq!(
        steps.iter().filter(|s| !s.tripped.is_empty()).count(),
        supervision.trips
    );
    assert_eq!(steps.last().unwrap().trips, supervision.trips);
}

#[test]
fn a_benchmark_counts_protective_stops_and_writes_the_supervisors_columns() {
    let plan = BenchPlan {
        controllers: vec![ControllerKind::Learned],
        trajectories: 1,
        seed: 0,
    };
    for supervisor in [None, Some(SupervisorSettings::default())] {
        let options = RunOptions {
            protective_stops: true,
            supervisor: supervisor.clone(),
            ..RunOptions::default()
        };
        let bench = common::ur5_bench_on(&[CaseSpec::Number(1)], plan.clone(), options)
            .with_controller("wild", goes_wild(300).factory)
            .unwrap();
        let dir = std::env::temp_dir().join(format!(
            "idlearn-supervised-{}-{}",
            std::process::id(),
            supervisor.is_some()
        ));
        let logs = dir.join("mcap");
        let report = bench
            .run(&Execution {
                mcap_dir: Some(&logs),
                ..Execution::default()
            })
            .unwrap();
        let csv = report.runs_csv();
        let header = csv.lines().next().unwrap();
        let wild = &report.summary.cases[0].controllers[1];
        let text = report.markdown();
        if supervisor.is_none() {
            assert_eq!(report.runs[1].status, RunOutcome::ProtectiveStop);
            assert_eq!((wild.protective_stops, wild.diverged), (1, 0));
            assert!(wild.rms_tool_error.is_none() && wild.supervision.is_none());
            assert!(!header.contains("supervisor"));
            assert!(text.contains("- (1 protective stops)"), "{text}");
            assert_eq!(report.protective_stops().count(), 1);
        } else {
            assert_eq!(report.runs[1].status, RunOutcome::Ok);
            assert!(header.ends_with(
                ",saturated_steps,supervisor_trips,supervisor_first_trip_step,supervisor_fallback_steps,supervisor_bounds"
            ));
            let row = csv.lines().nth(2).unwrap();
            let trips = report.runs[1].supervision.unwrap();
            assert!(row.ends_with(&format!(
                ",{},300,{},slew+model",
                trips.trips, trips.fallback_steps
            )));
            let summary = wild.supervision.unwrap();
            assert_eq!(
                (summary.runs_tripped, summary.slew, summary.model),
                (1, 1, 1)
            );
            assert_eq!(summary.steps, 1540);
            assert!(text.contains("wild supervisor"), "{text}");
            // the log's `/supervisor` channel: one message a step, the trips as the run's
            let bytes = std::fs::read(logs.join("case1-wild-000.mcap")).unwrap();
            let messages: Vec<serde_json::Value> = mcap::MessageStream::new(&bytes)
                .unwrap()
                .map(Result::unwrap)
                .filter(|m| m.channel.topic == topics::SUPERVISOR)
                .map(|m| serde_json::from_slice(&m.data).unwrap())
                .collect();
            assert_eq!(messages.len(), 1540);
            assert_eq!(messages[299]["mode"], "primary");
            assert_eq!(messages[300]["mode"], "fallback");
            assert_eq!(
                messages[300]["tripped"],
                serde_json::json!(["slew", "model"])
            );
            assert_eq!(messages[1539]["trips"], trips.trips);
            let tripped = messages
                .iter()
                .filter(|m| m["tripped"] != serde_json::json!([]))
                .count();
            assert_eq!(tripped, trips.trips);
        }
        std::fs::remove_dir_all(&dir).ok();
    }
}
