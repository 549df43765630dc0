//! The bad-input suite: every kind of bad input the project promises to reject, end to end
//! through the public library APIs and the `idlearn` binary (the Python boundary has its twin in
//! `python/tests/test_bad_input.py`).
//!
//! Each table row is one bad input and is checked four ways:
//! 1. it fails with the expected error variant (library) or exit code 1 (binary);
//! 2. the message names the offending link, joint, tensor, key, path or index;
//! 3. nothing panics (library rows run under `catch_unwind`; the binary's stderr must not
//!    mention a panic);
//! 4. where an output file is involved, no file is left behind, under its final name or any other.
//!
//! Torques past the effort limits are not an error by design: they are clamped and flagged in
//! `State::saturated`, which `torques_far_past_the_limits_are_clamped_and_reported` checks.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::cli_support;

use std::collections::{BTreeMap, HashMap};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};

use controllers::{Backstepping, BacksteppingGains, ControllerError, Quintic, Reference};
use dynamics::{ArgumentError, Data, DynamicsError, Model, Payload};
use harness::{
    Assets, Case, CaseError, CaseSpec, ClosedLoop, ControllerKind, HarnessError, Robot, RobotSpec,
    RunOptions, Testbed,
};
use nalgebra::Vector3;
use nn::{Bank, BankConfig, NnError, Normalizer};
use safetensors::tensor::TensorView;
use safetensors::{Dtype, SafeTensors};
use sim::{Plant, PlantConfig, SimError};

use cli_support::{run, scratch_dir};

/// One bad input: its name, the input, the error variant it must give and the words its message
/// must contain.
struct Bad<I, E> {
    name: &'static str,
    input: I,
    variant: fn(&E) -> bool,
    names: &'static [&'static str],
}

/// A row's `variant`: `|e| matches!(e, pattern)`.
macro_rules! variant {
    ($pattern:pat $(if $guard:expr)?) => {
        |e| matches!(e, $pattern $(if $guard)?)
    };
}

/// Runs every row and fails once, listing each row that was accepted, gave another variant, gave
/// a message without the expected names, or panicked.
fn expect_rejections<I, E: std::error::Error>(
    rows: &[Bad<I, E>],
    run: impl Fn(&I) -> Result<(), E>,
) {
    let failures: Vec<String> = rows
        .iter()
        .filter_map(|row| {
            let outcome = catch_unwind(AssertUnwindSafe(|| run(&row.input)));
            let problem = match outcome {
                Err(panic) => format!("panicked: {}", panic_text(panic.as_ref())),
                Ok(Ok(())) => "accepted".to_owned(),
                Ok(Err(e)) if !(row.variant)(&e) => format!("wrong variant: {e:?}"),
                Ok(Err(e)) => missing_names(&e.to_string(), row.names)?,
            };
            Some(format!("{}: {problem}", row.name))
        })
        .collect();
    assert!(failures.is_empty(), "\n{}", failures.join("\n"));
}

/// `None` if `message` contains every name, else what is missing.
fn missing_names(message: &str, names: &[&str]) -> Option<String> {
    let missing: Vec<&str> = names
        .iter()
        .copied()
        .filter(|n| !message.contains(n))
        .collect();
    (!missing.is_empty()).then(|| format!("message `{message}` does not name {missing:?}"))
}

fn panic_text(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| (*s).to_owned())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_default()
}

/// A CLI invocation that must fail as a runtime error (exit code 1) with a message naming the
/// culprit, without a panic and without writing any file.
struct BadCall {
    name: &'static str,
    args: Vec<String>,
    names: Vec<String>,
    /// Where no file may appear (a scratch folder holding only the row's inputs).
    clean: Option<PathBuf>,
}

fn expect_cli_rejections(calls: &[BadCall]) {
    let failures: Vec<String> = calls
        .iter()
        .filter_map(|call| {
            let before = call.clean.as_deref().map(files_under);
            let args: Vec<&str> = call.args.iter().map(String::as_str).collect();
            let o = run(&args);
            let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
            let names: Vec<&str> = call.names.iter().map(String::as_str).collect();
            let problem = if o.status.code() != Some(1) {
                format!("exit code {:?}, stderr `{stderr}`", o.status.code())
            } else if stderr.contains("panicked") {
                format!("panicked: {stderr}")
            } else if !o.stdout.is_empty() {
                format!("printed results: {}", String::from_utf8_lossy(&o.stdout))
            } else if let Some(missing) = missing_names(&stderr, &names) {
                missing
            } else if let Some((dir, before)) = call.clean.as_deref().zip(before) {
                let after = files_under(dir);
                if after == before {
                    return None;
                }
                format!("left files behind: {after:?} (before: {before:?})")
            } else {
                return None;
            };
            Some(format!(
                "{} ({}): {problem}",
                call.name,
                call.args.join(" ")
            ))
        })
        .collect();
    assert!(failures.is_empty(), "\n{}", failures.join("\n"));
}

/// Every regular file under `dir`, recursively.
fn files_under(dir: &Path) -> Vec<PathBuf> {
    let mut files = Vec::new();
    let mut stack = vec![dir.to_owned()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
            } else {
                files.push(path);
            }
        }
    }
    files.sort();
    files
}

fn args(list: &[&str]) -> Vec<String> {
    list.iter().map(|s| (*s).to_owned()).collect()
}

/// `idlearn bench` on one trajectory of case 1, then `extra`.
fn quick_bench(extra: &[&str]) -> Vec<String> {
    let mut a = args(&["bench", "--cases", "1", "--trajectories", "1"]);
    a.extend(args(extra));
    a
}

fn text(path: &Path) -> String {
    path.to_str().unwrap().to_owned()
}

fn assets_dir() -> PathBuf {
    harness::repository_assets_dir()
}

fn ur5_urdf() -> String {
    std::fs::read_to_string(assets_dir().join("ur5/ur5.urdf")).unwrap()
}

fn ur5_robot() -> Robot {
    Assets::locate(None)
        .unwrap()
        .robot(&RobotSpec::default())
        .unwrap()
}

fn ur5() -> Model {
    ur5_robot().model
}

/// The tool frame of the UR5's robot file.
const TOOL_FRAME: &str = "tool0";

fn shipped_weights() -> Vec<u8> {
    std::fs::read(assets_dir().join("weights/ur5_table1.safetensors")).unwrap()
}

/// `text` with its first `from` replaced by `to`; the edit must apply.
fn edit(text: &str, from: &str, to: &str) -> String {
    assert!(text.contains(from), "edit `{from}` does not apply");
    text.replacen(from, to, 1)
}

mod arrays;
mod cases;
mod divergence;
mod outputs;
mod params;
mod urdf;
mod weights;

/// The rows break one thing each: the inputs they start from are accepted, by the library and
/// by the binary run on a copied assets folder, so every failure above is the edit's.
#[test]
fn the_unedited_inputs_are_accepted() {
    let urdf = ur5_urdf();
    Model::from_urdf_str(&edit(&urdf, "", ""), TOOL_FRAME).unwrap();
    let dir = scratch_dir("bad_input_control");
    Case::from_file(cases::edited_case(&dir, ("", ""))).unwrap();
    let weights = dir.join("weights.safetensors");
    std::fs::write(&weights, weights::rewrite(&shipped_weights(), |_, _| ())).unwrap();
    ClosedLoop::new(ur5(), RunOptions::default())
        .unwrap()
        .with_bank(Bank::load(&weights).unwrap())
        .unwrap();
    let assets = urdf::assets_with_urdf(&dir, &urdf);
    let out = dir.join("results");
    let o = run(&[
        "bench",
        "--assets",
        &text(&assets),
        "--cases",
        &text(&cases::edited_case(&dir, ("", ""))),
        "--trajectories",
        "1",
        "--weights",
        &text(&weights),
        "--out",
        &text(&out),
    ]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(out.join("summary.json").is_file());
}
