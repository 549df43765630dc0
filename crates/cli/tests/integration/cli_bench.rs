//! `idlearn bench`: results are byte-identical whatever the thread count and from run to run,
//! and the summary's statistics agree with the per-run rows they are computed from.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::cli_support;

use std::path::Path;

use cli_support::{run_ok, scratch_dir};
use serde_json::Value;

const FILES: [&str; 4] = ["runs.csv", "runs.json", "summary.json", "table3.md"];

fn bench(out: &Path, threads: &str) {
    let output = run_ok(&[
        "bench",
        "--cases",
        "1,5",
        "--trajectories",
        "3",
        "--seed",
        "11",
        "--controllers",
        "backstepping,learned,offset-only",
        "--threads",
        threads,
        "--out",
        out.to_str().unwrap(),
    ]);
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(stdout.contains("Table III"), "{stdout}");
}

#[test]
fn results_are_byte_identical_with_one_and_two_threads_and_on_a_repeated_run() {
    let dir = scratch_dir("cli_bench_threads");
    let (one, two, again) = (dir.join("one"), dir.join("two"), dir.join("again"));
    bench(&one, "1");
    bench(&two, "2");
    bench(&again, "2");
    for f in FILES {
        let a = std::fs::read(one.join(f)).unwrap();
        let b = std::fs::read(two.join(f)).unwrap();
        let c = std::fs::read(again.join(f)).unwrap();
        assert!(!a.is_empty(), "{f} is empty");
        assert!(a == b, "{f} differs between --threads 1 and --threads 2");
        assert!(b == c, "{f} differs between two runs at --threads 2");
    }
    // no temporary files left behind
    let names: Vec<String> = std::fs::read_dir(&one)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names.len(), FILES.len(), "{names:?}");

    // rows: every (case, controller, trajectory) once, in benchmark order
    let csv = std::fs::read_to_string(one.join("runs.csv")).unwrap();
    let rows: Vec<Vec<&str>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    let mut expected = Vec::new();
    for case in ["case1", "case5"] {
        for controller in ["backstepping", "learned", "offset-only"] {
            for t in 0..3 {
                expected.push((case.to_owned(), controller.to_owned(), t.to_string()));
            }
        }
    }
    let got: Vec<(String, String, String)> = rows
        .iter()
        .map(|r| (r[0].to_owned(), r[2].to_owned(), r[3].to_owned()))
        .collect();
    assert_eq!(got, expected);
    assert!(rows.iter().all(|r| r[5] == "ok"), "no run diverged");

    // summary statistics recomputed from runs.csv (sample std, n - 1) and the improvement
    let summary: Value =
        serde_json::from_slice(&std::fs::read(one.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["status"], "complete");
    assert_eq!(summary["runs_completed"], 18);
    for case in summary["cases"].as_array().unwrap() {
        let name = case["case"].as_str().unwrap();
        let mut means = std::collections::BTreeMap::new();
        for c in case["controllers"].as_array().unwrap() {
            let controller = c["controller"].as_str().unwrap();
            let values: Vec<f64> = rows
                .iter()
                .filter(|r| r[0] == name && r[2] == controller)
                .map(|r| r[6].parse().unwrap())
                .collect();
            let n = values.len() as f64;
            let mean = values.iter().sum::<f64>() / n;
            let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
            let s = &c["rms_tool_error"];
            assert!(
                (s["mean"].as_f64().unwrap() - mean).abs() <= 1e-15 * mean,
                "{name} {controller} mean"
            );
            assert!(
                (s["variance"].as_f64().unwrap() - var).abs() <= 1e-12 * var,
                "{name} {controller} variance"
            );
            assert!(
                (s["std"].as_f64().unwrap() - var.sqrt()).abs() <= 1e-12 * var.sqrt(),
                "{name} {controller} std"
            );
            means.insert(controller.to_owned(), mean);
        }
        let learned = case["controllers"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["controller"] == "learned")
            .unwrap();
        let improvement = (1.0 - means["learned"] / means["backstepping"]) * 100.0;
        assert!((learned["improvement_percent"].as_f64().unwrap() - improvement).abs() < 1e-9);
    }
    // the paper's figures are carried beside ours
    assert_eq!(summary["cases"][1]["paper"]["backstepping_mean"], 0.12);
    let md = std::fs::read_to_string(one.join("table3.md")).unwrap();
    assert!(md.contains("| case5 |"), "{md}");
}

/// `--params FILE` sets what its lines name, and a flag given on the command line overrides the
/// file: the result files equal those of the same values given as flags alone.
#[test]
fn a_parameter_file_under_command_line_flags_equals_the_flags_alone() {
    let dir = scratch_dir("cli_bench_params");
    let file = dir.join("params.toml");
    std::fs::write(
        &file,
        "learning_rate = 0.001\noffset_rate = 0.3\nwindow = 7\n",
    )
    .unwrap();
    let bench_with = |out: &Path, extra: &[&str]| {
        let mut args = vec![
            "bench",
            "--cases",
            "2",
            "--trajectories",
            "2",
            "--controllers",
            "learned",
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        run_ok(&args);
        std::fs::read(out.join("runs.json")).unwrap()
    };
    let from_file = bench_with(
        &dir.join("file"),
        &["--params", file.to_str().unwrap(), "--offset-rate", "0.2"],
    );
    let from_flags = bench_with(
        &dir.join("flags"),
        &[
            "--learning-rate",
            "0.001",
            "--offset-rate",
            "0.2",
            "--window",
            "7",
        ],
    );
    let defaults = bench_with(&dir.join("defaults"), &[]);
    assert!(from_file == from_flags, "the file and the flags disagree");
    assert!(from_file != defaults, "the file changed nothing");
    let summary: Value =
        serde_json::from_slice(&std::fs::read(dir.join("file/summary.json")).unwrap()).unwrap();
    let params = &summary["parameters"];
    assert_eq!(params["learning_rate"], 0.001);
    assert_eq!(params["offset_rate"], 0.2);
    assert_eq!(params["window"], 7);
}

/// `--preset paper` runs the paper's recipe: its cases, weights, held joints and parameters,
/// the same numbers as those options given one by one, and a flag beside it wins.
#[test]
fn a_preset_is_its_options_given_one_by_one() {
    let dir = scratch_dir("cli_bench_preset");
    let bench_with = |out: &Path, extra: &[&str]| {
        let mut args = vec![
            "bench",
            "--trajectories",
            "1",
            "--controllers",
            "backstepping,learned",
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        run_ok(&args);
        std::fs::read(out.join("runs.json")).unwrap()
    };
    let assets = harness::repository_assets_dir();
    let weights = assets.join("weights/ur5_paper.safetensors");
    // the preset's [params] table as a parameter file of its own
    let file: toml::Table =
        toml::from_str(&std::fs::read_to_string(assets.join("presets/paper.toml")).unwrap())
            .unwrap();
    let params = dir.join("params.toml");
    std::fs::write(&params, toml::to_string(&file["params"]).unwrap()).unwrap();
    let preset = bench_with(
        &dir.join("preset"),
        &["--preset", "paper", "--offset-rate", "0.004"],
    );
    let by_hand = bench_with(
        &dir.join("by_hand"),
        &[
            "--cases",
            "1,2,paper/case3,paper/case4,paper/case5",
            "--weights",
            weights.to_str().unwrap(),
            "--hold-joints",
            "none",
            "--params",
            params.to_str().unwrap(),
            "--offset-rate",
            "0.004",
        ],
    );
    assert!(preset == by_hand, "the preset and its options disagree");
    let summary: Value =
        serde_json::from_slice(&std::fs::read(dir.join("preset/summary.json")).unwrap()).unwrap();
    assert_eq!(summary["parameters"]["offset_rate"], 0.004);
    assert_eq!(summary["parameters"]["offset_scale"], "scalar");
    assert_eq!(summary["hold_joints"], serde_json::json!([]));
    assert_eq!(summary["cases"].as_array().unwrap().len(), 5);
}
