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
    let err = Harness::new(ur5(), RunOptions::default())
        .unwrap()
        .run_trajectory(&loaded, ControllerKind::Backstepping, 0, 0, false)
        .unwrap_err();
    assert!(
        matches!(err, HarnessError::Sim(SimError::Diverged { .. })),
        "{err:?}"
    );
    // one run: an error naming the joint and step the library reports, and no log file
    expect_cli_rejections(&[BadCall {
        name: "diverging run",
        args: args(&[
            "run",
            "--case",
            &text(&case),
            "--controller",
            "backstepping",
            "--mcap",
            &text(&dir.join("run.mcap")),
        ]),
        names: vec![err.to_string(), text(&case)],
        clean: Some(dir.clone()),
    }]);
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
}
