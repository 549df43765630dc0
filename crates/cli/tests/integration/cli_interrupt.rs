//! SIGINT / SIGTERM during `idlearn bench`: exit code 130 / 143, every MCAP log on disk is a
//! finished file the reader accepts, no `.part` file remains, and the results written cover
//! exactly the runs that finished, marked `interrupted`.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::cli_support;

use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use cli_support::{assert_exit_code, idlearn, read_mcap, scratch_dir};
use serde_json::Value;

fn start_bench(out: &Path, mcap: Option<&Path>) -> Child {
    let mut cmd = idlearn();
    cmd.args([
        "bench",
        "--cases",
        "1,2",
        "--trajectories",
        "200",
        "--controllers",
        "backstepping",
        "--threads",
        "2",
    ]);
    cmd.args(["--out", out.to_str().unwrap()]);
    if let Some(dir) = mcap {
        cmd.args(["--mcap", dir.to_str().unwrap()]);
    }
    cmd.stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

fn finished_logs(dir: &Path) -> usize {
    std::fs::read_dir(dir)
        .map(|d| {
            d.filter(|e| {
                e.as_ref()
                    .unwrap()
                    .path()
                    .extension()
                    .is_some_and(|x| x == "mcap")
            })
            .count()
        })
        .unwrap_or(0)
}

fn signal(child: &Child, name: &str) {
    let status = Command::new("kill")
        .args([format!("-{name}"), child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
}

fn check_results(out: &Path) -> usize {
    let summary: Value =
        serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["status"], "interrupted");
    let completed = summary["runs_completed"].as_u64().unwrap() as usize;
    assert!(completed < 400, "the benchmark stopped early");
    let csv = std::fs::read_to_string(out.join("runs.csv")).unwrap();
    assert_eq!(
        csv.lines().count() - 1,
        completed,
        "runs.csv has the finished runs"
    );
    let rows: Vec<Value> =
        serde_json::from_slice(&std::fs::read(out.join("runs.json")).unwrap()).unwrap();
    assert_eq!(rows.len(), completed);
    assert!(
        std::fs::read_to_string(out.join("table3.md"))
            .unwrap()
            .contains("INTERRUPTED")
    );
    completed
}

#[test]
fn sigint_leaves_finished_logs_and_the_results_so_far() {
    let dir = scratch_dir("cli_interrupt_int");
    let (out, logs) = (dir.join("results"), dir.join("logs"));
    let mut child = start_bench(&out, Some(&logs));
    let t0 = Instant::now();
    while finished_logs(&logs) < 2 {
        assert!(t0.elapsed() < Duration::from_secs(120), "no log appeared");
        assert!(
            child.try_wait().unwrap().is_none(),
            "bench ended before the signal"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    signal(&child, "INT");
    assert_exit_code(&child.wait_with_output().unwrap(), 130);

    let completed = check_results(&out);
    let mut names: Vec<String> = std::fs::read_dir(&logs)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert!(
        names.iter().all(|n| n.ends_with(".mcap")),
        "no .part file left: {names:?}"
    );
    assert!(names.len() >= completed, "a log for every finished run");
    let mut complete_logs = 0;
    for name in &names {
        let log = read_mcap(&logs.join(name));
        let end = &log.metadata["idlearn.run_end"];
        let steps: usize = end["steps_logged"].parse().unwrap();
        assert_eq!(
            log.topics
                .get("/joint_states")
                .map_or(0, |t| t.messages.len()),
            steps,
            "{name}"
        );
        match end["status"].as_str() {
            "complete" => {
                assert_eq!(steps, 1540, "{name}");
                complete_logs += 1;
            }
            "interrupted" => assert!(steps < 1540, "{name}"),
            other => panic!("{name}: status {other}"),
        }
    }
    assert!(complete_logs >= 2);
}

#[test]
fn sigterm_exits_143_with_the_results_so_far() {
    let dir = scratch_dir("cli_interrupt_term");
    let out = dir.join("results");
    let mut child = start_bench(&out, None);
    // let a few runs finish (the plain progress lines go to stderr, but waiting on them would
    // block on the pipe; the runs take tens of milliseconds each)
    std::thread::sleep(Duration::from_millis(1500));
    assert!(
        child.try_wait().unwrap().is_none(),
        "bench ended before the signal"
    );
    signal(&child, "TERM");
    assert_exit_code(&child.wait_with_output().unwrap(), 143);
    check_results(&out);
}
