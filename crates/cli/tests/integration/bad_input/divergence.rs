//! A diverging simulation: a typed error until reset, a failed `idlearn run`, and a benchmark row.

use super::arrays::{Q, Z};
use super::*;

type PlantRow = Bad<fn(&mut Plant) -> Result<(), SimError>, SimError>;

/// Full effort on every joint: any speed bound is passed within a few hundred steps.
fn push_hard(plant: &mut Plant) -> Result<(), SimError> {
    let full: Vec<f64> = ur5().bodies().iter().map(|b| b.limits.effort).collect();
    plant.reset(&Q, &Z)?;
    for _ in 0..2000 {
        plant.step(&full)?;
    }
    Ok(())
}

#[test]
fn a_diverging_simulation_is_a_typed_error_until_reset() {
    let rows: Vec<PlantRow> = vec![
        Bad {
            name: "speed bound passed",
            input: push_hard,
            variant: variant!(SimError::Diverged { quantity: "qd", value, .. } if value.abs() > 1.0),
            names: &[
                "diverged at step",
                "joint `",
                "qd = ",
                "beyond the divergence guard max_speed = 1",
            ],
        },
        Bad {
            name: "stepping after the divergence",
            input: |plant| {
                let _ = push_hard(plant);
                plant.step(&Z)?;
                Ok(())
            },
            variant: variant!(SimError::ResetRequired { .. }),
            names: &["reset it before stepping"],
        },
    ];
    expect_rejections(&rows, |f| {
        let config = PlantConfig {
            speed_guard: sim::SpeedGuard::Uniform(1.0),
            ..PlantConfig::default()
        };
        f(&mut Plant::new(&ur5(), config).unwrap())
    });
}

/// Case 2 with a 500 kg payload the controller does not know: the wrist runs away.
fn runaway_case(dir: &Path) -> PathBuf {
    let case2 = std::fs::read_to_string(assets_dir().join("cases/case2.toml")).unwrap();
    let heavy = edit(
        &edit(&case2, "mass = 2.0", "mass = 500.0"),
        "\"case2\"",
        "\"heavy\"",
    );
    let path = dir.join("heavy.toml");
    std::fs::write(&path, heavy).unwrap();
    path
}

#[test]
fn a_diverging_run_fails_the_cli_and_is_a_benchmark_result() {
    let dir = scratch_dir("bad_input_divergence");
    let case = runaway_case(&dir);
    let loaded = Assets::locate(None)
        .unwrap()
        .case(&CaseSpec::Path(case.clone()))
        .unwrap();
    let err = ClosedLoop::new(ur5(), RunOptions::default())
        .unwrap()
        .run_trajectory(&loaded, ControllerKind::Backstepping, 0, 0, false)
        .unwrap_err()
        .error;
    assert!(
        matches!(err, HarnessError::Sim(SimError::Diverged { .. })),
        "{err:?}"
    );
    // one run: an error naming the joint and step the library reports, and the log it names
    let log = dir.join("run.mcap");
    expect_cli_rejections(&[BadCall {
        name: "diverging run",
        args: args(&[
            "run",
            "--case",
            &text(&case),
            "--controller",
            "backstepping",
            "--mcap",
            &text(&log),
        ]),
        names: vec![
            err.to_string(),
            text(&case),
            text(&log),
            "marked failed".into(),
        ],
        clean: None,
    }]);
    let &HarnessError::Sim(SimError::Diverged { step, .. }) = &err else {
        unreachable!("matched above")
    };
    let run_log = expect_failed_log(&log, &err.to_string(), step);
    let mut files = files_under(&dir);
    files.sort();
    assert_eq!(files, [case.clone(), log.clone()], "no `.part` file left");
    // the benchmark: a controller that loses the arm is a result, recorded as diverged
    let out = dir.join("results");
    let o = run(&[
        "bench",
        "--cases",
        &text(&case),
        "--trajectories",
        "1",
        "--controllers",
        "backstepping",
        "--out",
        &text(&out),
        "--mcap",
        &text(&out.join("logs")),
    ]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let runs: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("runs.json")).unwrap()).unwrap();
    assert_eq!(runs[0]["status"], "diverged");
    assert_eq!(runs[0]["error"], err.to_string());
    // the benchmark's log of that run: the same steps as `idlearn run`'s
    let bench_log = expect_failed_log(
        &out.join("logs/heavy-backstepping-000.mcap"),
        &err.to_string(),
        step,
    );
    assert_eq!(
        bench_log.topics["/joint_states"].messages,
        run_log.topics["/joint_states"].messages
    );
}

/// Reads the log of a run the plant lost at `step` with the error `message`, and checks that it
/// is a finished file marked failed with that message, holding every step before the divergence
/// and no tracking error of a finished run.
fn expect_failed_log(path: &Path, message: &str, step: u64) -> cli_support::McapLog {
    let log = cli_support::read_mcap(path);
    let end = &log.metadata["idlearn.run_end"];
    assert_eq!(end["status"], "failed", "{}", path.display());
    assert!(end["message"].ends_with(message), "{end:?}");
    // the plant counts steps from one; the step that diverged has no row
    let logged = step as usize - 1;
    assert_eq!(end["steps_logged"], logged.to_string());
    let states = &log.topics["/joint_states"];
    assert_eq!(states.messages.len(), logged);
    let dt = RunOptions::default().dt();
    let last_time = states.messages[logged - 1]["timestamp"]["sec"]
        .as_f64()
        .unwrap()
        + states.messages[logged - 1]["timestamp"]["nsec"]
            .as_f64()
            .unwrap()
            * 1e-9;
    assert!((last_time - logged as f64 * dt).abs() < 1e-6, "{last_time}");
    assert!(!log.metadata["idlearn.run"].contains_key("rms_tool_error_m"));
    log
}
