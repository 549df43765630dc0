//! Unwritable output paths fail before the work and leave no file.

use super::*;

#[test]
fn unwritable_output_paths_fail_before_the_work_and_leave_no_file() {
    let dir = scratch_dir("bad_input_outputs");
    // a regular file where a folder is needed: unwritable even for root
    let blocker = dir.join("not-a-folder");
    std::fs::write(&blocker, b"x").unwrap();
    let existing = dir.join("a-folder");
    std::fs::create_dir(&existing).unwrap();
    let under = |name: &str| text(&blocker.join(name));
    let bench = |extra: &[&str]| {
        let mut a = quick_bench(&["--controllers", "backstepping"]);
        a.extend(args(extra));
        a
    };
    let results = text(&dir.join("results"));
    let run_to = |mcap: &str| {
        args(&[
            "run",
            "--case",
            "1",
            "--controller",
            "backstepping",
            "--mcap",
            mcap,
        ])
    };
    let collect_to = |out: &str| args(&["collect", "--trajectories", "1", "--out", out]);
    let calls = vec![
        BadCall {
            name: "bench --out under a file",
            args: bench(&["--out", &under("results")]),
            names: vec![under("results")],
            clean: Some(dir.clone()),
        },
        BadCall {
            name: "bench --out is a file",
            args: bench(&["--out", &text(&blocker)]),
            names: vec![text(&blocker)],
            clean: Some(dir.clone()),
        },
        BadCall {
            name: "bench --mcap under a file",
            args: bench(&["--out", &results, "--mcap", &under("logs")]),
            names: vec![under("logs")],
            clean: Some(dir.clone()),
        },
        BadCall {
            name: "run --mcap under a file",
            args: run_to(&under("run.mcap")),
            names: vec![text(&blocker)],
            clean: Some(dir.clone()),
        },
        BadCall {
            name: "run --mcap is a folder",
            args: run_to(&text(&existing)),
            names: vec![text(&existing)],
            clean: Some(dir.clone()),
        },
        BadCall {
            name: "collect --out under a file",
            args: collect_to(&under("data.safetensors")),
            names: vec![text(&blocker)],
            clean: Some(dir.clone()),
        },
        BadCall {
            name: "collect --out is a folder",
            args: collect_to(&text(&existing)),
            names: vec![text(&existing)],
            clean: Some(dir.clone()),
        },
    ];
    expect_cli_rejections(&calls);
}
