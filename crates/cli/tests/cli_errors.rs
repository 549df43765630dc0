//! Bad input fails with the documented exit codes (2 usage, 1 runtime) and a message that names
//! the culprit, and an unusable output folder fails before any work, leaving no files.

#![allow(clippy::unwrap_used, clippy::expect_used)]

mod cli_support;

use cli_support::{assert_exit_code, run, scratch_dir, stderr};

#[test]
fn unknown_controller_is_a_usage_error_naming_it() {
    let o = run(&["run", "--case", "1", "--controller", "pid"]);
    assert_exit_code(&o, 2);
    assert!(stderr(&o).contains("pid"), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("backstepping"),
        "lists the valid names: {}",
        stderr(&o)
    );

    let o = run(&["bench", "--controllers", "backstepping,magic"]);
    assert_exit_code(&o, 2);
    assert!(stderr(&o).contains("magic"), "{}", stderr(&o));
}

#[test]
fn unknown_case_is_a_runtime_error_naming_it() {
    let dir = scratch_dir("cli_errors_case");
    let out = dir.join("results");
    let o = run(&[
        "bench",
        "--cases",
        "1,case9",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_exit_code(&o, 1);
    assert!(stderr(&o).contains("case9"), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("case1, case2"),
        "lists the available cases: {}",
        stderr(&o)
    );
    assert!(!out.exists(), "nothing written for a bad case");

    let o = run(&["run", "--case", "7", "--controller", "backstepping"]);
    assert_exit_code(&o, 1);
    assert!(stderr(&o).contains("case7.toml"), "{}", stderr(&o));
}

#[test]
fn malformed_case_file_error_names_the_file() {
    let dir = scratch_dir("cli_errors_malformed");
    let case = dir.join("broken.toml");
    std::fs::write(&case, "name = \"broken\"\nfriction = \"lots\"\n").unwrap();
    let o = run(&[
        "run",
        "--case",
        case.to_str().unwrap(),
        "--controller",
        "backstepping",
    ]);
    assert_exit_code(&o, 1);
    assert!(stderr(&o).contains("broken.toml"), "{}", stderr(&o));
}

#[test]
fn unwritable_out_fails_cleanly_without_partial_files() {
    let dir = scratch_dir("cli_errors_out");
    // a regular file where a folder is needed: unwritable even for root
    let blocker = dir.join("not-a-folder");
    std::fs::write(&blocker, b"x").unwrap();
    let out = blocker.join("results");
    let o = run(&[
        "bench",
        "--cases",
        "1",
        "--trajectories",
        "1",
        "--controllers",
        "backstepping",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_exit_code(&o, 1);
    assert!(stderr(&o).contains("not-a-folder"), "{}", stderr(&o));
    assert!(
        o.stdout.is_empty(),
        "no table printed: {}",
        String::from_utf8_lossy(&o.stdout)
    );
    let left: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(
        left,
        vec![std::ffi::OsString::from("not-a-folder")],
        "no other file created"
    );

    let mcap = blocker.join("run.mcap");
    let o = run(&[
        "run",
        "--case",
        "1",
        "--controller",
        "backstepping",
        "--mcap",
        mcap.to_str().unwrap(),
    ]);
    assert_exit_code(&o, 1);
    let left = std::fs::read_dir(&dir).unwrap().count();
    assert_eq!(left, 1);
}

#[test]
fn every_command_has_help() {
    for cmd in [
        vec!["--help"],
        vec!["bench", "--help"],
        vec!["run", "--help"],
        vec!["collect", "--help"],
    ] {
        let o = run(&cmd);
        assert_eq!(o.status.code(), Some(0), "{cmd:?}");
        let text = String::from_utf8_lossy(&o.stdout);
        assert!(text.contains("Usage: idlearn"), "{cmd:?}: {text}");
    }
    let o = run(&["bench", "--help"]);
    let text = String::from_utf8_lossy(&o.stdout);
    for option in [
        "--cases",
        "--trajectories",
        "--seed",
        "--controllers",
        "--threads",
        "--out",
        "--mcap",
        "--assets",
    ] {
        assert!(text.contains(option), "bench --help documents {option}");
    }
}
