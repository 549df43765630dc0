//! The door for controllers of one's own ([`Bench::with_controller`]): a custom controller that
//! wraps the built-in backstepping gives the built-in's rows byte for byte, and one that fails
//! fails its own runs only, with an error naming it and the step.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::sync::Arc;

use controllers::{Backstepping, Controller, ControllerError, Reference, Telemetry};
use harness::bench::{Bench, BenchPlan, Execution, RunOutcome};
use harness::{CaseSpec, ControllerContext, ControllerFactory, ControllerKind, HarnessError};

use crate::common;

/// The built-in backstepping, built from the context as the harness builds it.
fn backstepping(context: &ControllerContext<'_>) -> Result<Backstepping, HarnessError> {
    Ok(Backstepping::new(
        context.model.clone(),
        context.params.gains(),
    )?)
}

fn plan(controllers: Vec<ControllerKind>) -> BenchPlan {
    BenchPlan {
        controllers,
        trajectories: 2,
        seed: 0,
    }
}

/// The row of `runs.csv` without its controller column.
fn without_controller(line: &str) -> String {
    let mut cells: Vec<&str> = line.split(',').collect();
    cells.remove(2);
    cells.join(",")
}

#[test]
fn a_custom_controller_wrapping_backstepping_gives_the_built_in_rows() {
    let factory: ControllerFactory =
        Arc::new(|context| Ok(Box::new(backstepping(context)?) as Box<dyn Controller>));
    let bench = common::ur5_bench(
        &[CaseSpec::Number(1)],
        plan(vec![ControllerKind::Backstepping]),
    )
    .with_controller("wrapped", factory)
    .unwrap();
    assert_eq!(
        bench
            .controllers()
            .iter()
            .map(|c| c.name())
            .collect::<Vec<_>>(),
        ["backstepping", "wrapped"]
    );
    let report = bench.run(&Execution::default()).unwrap();
    let csv = report.runs_csv();
    let lines: Vec<&str> = csv.lines().skip(1).collect();
    assert_eq!(lines.len(), 4);
    for (built_in, custom) in lines[..2].iter().zip(&lines[2..]) {
        assert!(built_in.contains(",backstepping,") && custom.contains(",wrapped,"));
        assert_eq!(without_controller(built_in), without_controller(custom));
    }
    let case = &report.summary.cases[0];
    let wrapped = &case.controllers[1];
    assert_eq!(wrapped.controller.name(), "wrapped");
    assert_eq!(wrapped.rms_tool_error, case.controllers[0].rms_tool_error);
    let paired = wrapped.against_backstepping.unwrap();
    assert_eq!((paired.n, paired.wins), (2, 0));
    assert!(paired.wilcoxon.is_none(), "every paired difference is zero");
}

/// Backstepping that returns an error at step `fail_at`.
struct FailsAt {
    inner: Backstepping,
    step: usize,
    fail_at: usize,
}

impl Controller for FailsAt {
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
        self.step += 1;
        if self.step - 1 == self.fail_at {
            return Err(ControllerError::External {
                message: "out of ideas".into(),
            });
        }
        self.inner.torque(q, qd, reference, tau)
    }

    fn telemetry(&self) -> Telemetry<'_> {
        self.inner.telemetry()
    }
}

/// Backstepping whose torque turns NaN at step 3.
struct NanAt3(FailsAt);

impl Controller for NanAt3 {
    fn nq(&self) -> usize {
        self.0.nq()
    }

    fn torque(
        &mut self,
        q: &[f64],
        qd: &[f64],
        reference: &Reference<'_>,
        tau: &mut [f64],
    ) -> Result<(), ControllerError> {
        self.0.inner.torque(q, qd, reference, tau)?;
        self.0.step += 1;
        if self.0.step == 4 {
            tau[1] = f64::NAN;
        }
        Ok(())
    }

    fn telemetry(&self) -> Telemetry<'_> {
        self.0.telemetry()
    }
}

#[test]
fn a_failing_custom_controller_fails_its_own_runs_only() {
    let raises: ControllerFactory = Arc::new(|context| {
        Ok(Box::new(FailsAt {
            inner: backstepping(context)?,
            step: 0,
            fail_at: 700,
        }))
    });
    let nan: ControllerFactory = Arc::new(|context| {
        Ok(Box::new(NanAt3(FailsAt {
            inner: backstepping(context)?,
            step: 0,
            fail_at: usize::MAX,
        })))
    });
    let unbuilt: ControllerFactory = Arc::new(|_| {
        Err(HarnessError::Calibration {
            reason: "no model".into(),
        })
    });
    let bench: Bench = common::ur5_bench(
        &[CaseSpec::Number(1)],
        plan(vec![ControllerKind::Backstepping]),
    )
    .with_controller("raises", raises)
    .unwrap()
    .with_controller("nan", nan)
    .unwrap()
    .with_controller("unbuilt", unbuilt)
    .unwrap();
    let dir = std::env::temp_dir().join(format!("idlearn-custom-{}", std::process::id()));
    let logs = dir.join("mcap");
    let report = bench
        .run(&Execution {
            mcap_dir: Some(&logs),
            ..Execution::default()
        })
        .unwrap();
    assert_eq!(report.runs.len(), 8);
    for row in &report.runs {
        let error = row.error.as_deref().unwrap_or_default();
        match row.controller.name() {
            "backstepping" => assert_eq!(row.status, RunOutcome::Ok),
            "raises" => {
                assert_eq!(row.status, RunOutcome::Failed);
                assert!(error.contains("controller `raises` failed at step 700: out of ideas"));
            }
            "nan" => {
                assert_eq!(row.status, RunOutcome::Failed);
                assert!(error.contains("controller `nan` failed at step 3: tau[1] = NaN"));
            }
            "unbuilt" => {
                assert_eq!(row.status, RunOutcome::Failed);
                assert!(error.contains("controller `unbuilt` could not be built"));
            }
            other => panic!("unexpected controller {other}"),
        }
    }
    assert_eq!(report.failed().count(), 6);
    assert_eq!(report.diverged().count(), 0);
    let case = &report.summary.cases[0];
    assert_eq!(case.controllers[0].runs, 2);
    assert!(case.controllers[0].rms_tool_error.is_some());
    for c in &case.controllers[1..] {
        assert_eq!((c.runs, c.failed, c.diverged), (2, 2, 0));
        assert!(c.rms_tool_error.is_none());
        assert_eq!(c.against_backstepping.unwrap().n, 0);
    }
    report.write(&dir).unwrap();
    let csv = std::fs::read_to_string(dir.join("runs.csv")).unwrap();
    assert_eq!(csv.matches(",failed,").count(), 6);
    assert!(report.text().contains("(2 failed)"));
    // the failed runs that took a step leave their log; the built-in's are complete
    for name in [
        "case1-backstepping-000.mcap",
        "case1-raises-000.mcap",
        "case1-nan-001.mcap",
    ] {
        assert!(logs.join(name).is_file(), "{name}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn custom_names_are_checked_when_added() {
    let factory: ControllerFactory =
        Arc::new(|context| Ok(Box::new(backstepping(context)?) as Box<dyn Controller>));
    let bench = || {
        common::ur5_bench(
            &[CaseSpec::Number(1)],
            plan(vec![ControllerKind::Backstepping]),
        )
    };
    for bad in ["", "Mine", "learned", "a,b"] {
        assert!(matches!(
            bench().with_controller(bad, factory.clone()),
            Err(HarnessError::InvalidControllerName { .. })
        ));
    }
    let twice = bench()
        .with_controller("mine", factory.clone())
        .unwrap()
        .with_controller("mine", factory);
    assert!(twice.is_err());
}
