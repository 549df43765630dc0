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

mod cli_support;

use std::collections::{BTreeMap, HashMap};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};

use controllers::{Backstepping, BacksteppingGains, Case, ControllerError, Quintic, Reference};
use dynamics::{Data, DynamicsError, Model, Payload};
use idlearn_cli::harness::{self, ControllerKind, Harness, HarnessError, RunOptions};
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

fn text(path: &Path) -> String {
    path.to_str().unwrap().to_owned()
}

fn ur5_urdf() -> String {
    std::fs::read_to_string(harness::default_urdf_path()).unwrap()
}

fn ur5() -> Model {
    harness::load_model(harness::default_urdf_path()).unwrap()
}

/// `text` with its first `from` replaced by `to`; the edit must apply.
fn edit(text: &str, from: &str, to: &str) -> String {
    assert!(text.contains(from), "edit `{from}` does not apply");
    text.replacen(from, to, 1)
}

// ---------------------------------------------------------------------------------------------
// URDFs

/// Each row's input turns the UR5 URDF into the bad one.
type UrdfRow = Bad<fn(&str) -> String, DynamicsError>;

const WRIST_3_INERTIAL: &str = r#"<inertial>
      <origin xyz="0 0 0.081141" rpy="0 0 0"/>
      <mass value="0.1879"/>
      <inertia ixx="9.434145833333333e-05" ixy="0" ixz="0" iyy="9.434145833333333e-05" iyz="0" izz="0.00015032"/>
    </inertial>"#;

const WRIST_2_INERTIAL: &str = r#"<inertial>
      <origin xyz="0 0.01634 0.09285" rpy="0 0 0"/>
      <mass value="1.219"/>
      <inertia ixx="0.0019504" ixy="0" ixz="0" iyy="0.0009752000000000001" iyz="0" izz="0.0019504"/>
    </inertial>"#;

const MESH_ONLY: &str = r#"<visual><geometry><mesh filename="package://ur5/wrist2.dae"/></geometry></visual>
    <collision><geometry><mesh filename="package://ur5/wrist2.stl"/></geometry></collision>"#;

fn urdf_rows() -> Vec<UrdfRow> {
    vec![
        Bad {
            name: "not XML",
            input: |_| "name: ur5\njoints: [shoulder_pan_joint]\n".to_owned(),
            variant: variant!(DynamicsError::MalformedUrdf { .. }),
            names: &["malformed URDF"],
        },
        Bad {
            name: "bad XML (unclosed tag)",
            input: |u| edit(u, r#"<link name="tool0"/>"#, r#"<link name="tool0">"#),
            variant: variant!(DynamicsError::MalformedUrdf { .. }),
            names: &["malformed URDF"],
        },
        Bad {
            name: "missing inertial",
            input: |u| edit(u, WRIST_3_INERTIAL, ""),
            variant: variant!(DynamicsError::MasslessBody { .. }),
            names: &["`wrist_3_link` has no mass"],
        },
        Bad {
            name: "mesh-only link",
            input: |u| edit(u, WRIST_2_INERTIAL, MESH_ONLY),
            variant: variant!(DynamicsError::MasslessBody { .. }),
            names: &["`wrist_2_link` has no mass"],
        },
        Bad {
            name: "zero mass",
            input: |u| edit(u, r#"<mass value="0.1879"/>"#, r#"<mass value="0"/>"#),
            variant: variant!(DynamicsError::NonPositiveMass { .. }),
            names: &["link `wrist_3_link`: mass 0 must be positive"],
        },
        Bad {
            name: "negative mass",
            input: |u| edit(u, r#"<mass value="8.393"/>"#, r#"<mass value="-8.393"/>"#),
            variant: variant!(DynamicsError::NonPositiveMass { .. }),
            names: &["link `upper_arm_link`: mass -8.393 must be positive"],
        },
        Bad {
            name: "non-positive-definite inertia",
            input: |u| edit(u, r#"ixx="0.0018640000000000002""#, r#"ixx="-0.002""#),
            variant: variant!(DynamicsError::InertiaNotPositiveDefinite { .. }),
            names: &["link `forearm_link`: inertia is not symmetric positive definite"],
        },
        Bad {
            name: "non-finite origin",
            input: |u| edit(u, r#"xyz="-0.425 0 0""#, r#"xyz="-0.425 nan 0""#),
            variant: variant!(DynamicsError::NonFinite { .. }),
            names: &["joint `elbow_joint` origin[1] is not finite"],
        },
        Bad {
            name: "kinematic loop",
            input: |u| {
                edit(
                    u,
                    r#"<parent link="base_link"/>"#,
                    r#"<parent link="wrist_3_link"/>"#,
                )
            },
            variant: variant!(DynamicsError::KinematicLoop { .. }),
            names: &["kinematic loop through link `shoulder_link`"],
        },
        Bad {
            name: "missing parent",
            input: |u| {
                edit(
                    u,
                    r#"<parent link="upper_arm_link"/>"#,
                    r#"<parent link="arm"/>"#,
                )
            },
            variant: variant!(DynamicsError::MissingLink { .. }),
            names: &["joint `elbow_joint` refers to undefined parent link `arm`"],
        },
        Bad {
            name: "unknown joint type",
            input: |u| {
                edit(
                    u,
                    r#"name="wrist_1_joint" type="revolute""#,
                    r#"name="wrist_1_joint" type="hinge""#,
                )
            },
            variant: variant!(DynamicsError::UnsupportedJoint { .. }),
            names: &["joint `wrist_1_joint` has unsupported type `hinge`"],
        },
        Bad {
            name: "unsupported joint type",
            input: |u| {
                edit(
                    u,
                    r#"name="wrist_1_joint" type="revolute""#,
                    r#"name="wrist_1_joint" type="floating""#,
                )
            },
            variant: variant!(DynamicsError::UnsupportedJoint { .. }),
            names: &["joint `wrist_1_joint` has unsupported type `floating`"],
        },
    ]
}

#[test]
fn bad_urdfs_are_typed_model_errors() {
    let urdf = ur5_urdf();
    expect_rejections(&urdf_rows(), |bad| {
        Model::from_urdf_str(&bad(&urdf), harness::TOOL_FRAME).map(|_| ())
    });
    let missing: Bad<PathBuf, DynamicsError> = Bad {
        name: "missing URDF file",
        input: PathBuf::from("/nonexistent/ur5.urdf"),
        variant: variant!(DynamicsError::Io { .. }),
        names: &["/nonexistent/ur5.urdf"],
    };
    expect_rejections(&[missing], |path| {
        Model::from_urdf_file(path, harness::TOOL_FRAME).map(|_| ())
    });
}

/// An assets folder like the repository's, with `urdf` as its URDF.
fn assets_with_urdf(dir: &Path, urdf: &str) -> PathBuf {
    let assets = dir.join("assets");
    std::fs::create_dir_all(assets.join("ur5")).unwrap();
    std::fs::create_dir_all(assets.join("cases")).unwrap();
    std::fs::write(assets.join("ur5/ur5.urdf"), urdf).unwrap();
    for n in 1..=5 {
        let name = format!("cases/case{n}.toml");
        std::fs::copy(harness::assets_dir().join(&name), assets.join(&name)).unwrap();
    }
    assets
}

#[test]
fn bad_urdfs_fail_the_cli_naming_the_file_and_the_culprit() {
    let urdf = ur5_urdf();
    let calls: Vec<BadCall> = urdf_rows()
        .iter()
        .enumerate()
        .map(|(i, row)| {
            let dir = scratch_dir(&format!("bad_input_urdf_{i}"));
            let assets = assets_with_urdf(&dir, &(row.input)(&urdf));
            let out = dir.join("results");
            let mut names: Vec<String> = row.names.iter().map(|s| (*s).to_owned()).collect();
            names.push(text(&assets.join("ur5/ur5.urdf")));
            BadCall {
                name: row.name,
                args: args(&[
                    "bench",
                    "--assets",
                    &text(&assets),
                    "--cases",
                    "1",
                    "--trajectories",
                    "1",
                    "--controllers",
                    "backstepping",
                    "--out",
                    &text(&out),
                ]),
                names,
                clean: Some(dir),
            }
        })
        .collect();
    expect_cli_rejections(&calls);
}

// ---------------------------------------------------------------------------------------------
// joint-space arrays: wrong size, NaN, inf

type ArrayRow = Bad<fn() -> Result<(), HarnessError>, HarnessError>;

const Q: [f64; 6] = [0.1, -1.2, 1.0, -0.5, 1.4, 0.3];
const Z: [f64; 6] = [0.0; 6];

fn with_nan(at: usize) -> [f64; 6] {
    let mut v = Q;
    v[at] = f64::NAN;
    v
}

fn with_inf(at: usize, sign: f64) -> [f64; 6] {
    let mut v = Q;
    v[at] = sign * f64::INFINITY;
    v
}

/// `rnea(q, qd, qdd)` on the UR5.
fn rnea(q: &[f64], qd: &[f64], qdd: &[f64]) -> Result<(), HarnessError> {
    let m = ur5();
    dynamics::rnea(&m, &mut Data::new(&m), q, qd, qdd)?;
    Ok(())
}

/// One step of a fresh UR5 plant (default configuration) from `(q, qd)` under `tau`.
fn step(q: &[f64], qd: &[f64], tau: &[f64]) -> Result<(), HarnessError> {
    let mut plant = Plant::new(&ur5(), PlantConfig::default())?;
    plant.reset(q, qd)?;
    plant.step(tau)?;
    Ok(())
}

fn backstepping() -> Box<dyn controllers::Controller> {
    Box::new(Backstepping::new(ur5(), BacksteppingGains::default()).unwrap())
}

/// The learned controller with the shipped weights, as the benchmark builds it.
fn learned() -> Box<dyn controllers::Controller> {
    let harness = Harness::new(ur5(), RunOptions::default())
        .unwrap()
        .with_bank_file(harness::default_weights_path())
        .unwrap();
    let case = Case::paper(1).unwrap();
    harness
        .controller(&case, ControllerKind::Learned, 1, 0, 0)
        .unwrap()
}

/// `controller.torque(q, qd, (q_d, qd_d, qdd_d))`.
fn torque(
    mut controller: Box<dyn controllers::Controller>,
    q: &[f64],
    qd: &[f64],
    [q_d, qd_d, qdd_d]: [&[f64]; 3],
) -> Result<(), HarnessError> {
    let reference = Reference {
        q: q_d,
        qd: qd_d,
        qdd: qdd_d,
    };
    controller.torque(q, qd, &reference, &mut [0.0; 6])?;
    Ok(())
}

fn array_rows() -> Vec<ArrayRow> {
    vec![
        Bad {
            name: "rnea: q too short",
            input: || rnea(&Q[..5], &Z, &Z),
            variant: variant!(HarnessError::Dynamics(DynamicsError::SizeMismatch { .. })),
            names: &["q has length 5, expected 6"],
        },
        Bad {
            name: "rnea: NaN in qd",
            input: || rnea(&Q, &with_nan(2), &Z),
            variant: variant!(HarnessError::Dynamics(DynamicsError::NonFinite { .. })),
            names: &["qd[2] is not finite"],
        },
        Bad {
            name: "forward dynamics: inf in tau",
            input: || {
                let m = ur5();
                dynamics::forward_dynamics(&m, &mut Data::new(&m), &Q, &Z, &with_inf(4, 1.0))?;
                Ok(())
            },
            variant: variant!(HarnessError::Dynamics(DynamicsError::NonFinite { .. })),
            names: &["tau[4] is not finite"],
        },
        Bad {
            name: "mass matrix: q too long",
            input: || {
                let m = ur5();
                dynamics::crba(&m, &mut Data::new(&m), &[0.0; 7])?;
                Ok(())
            },
            variant: variant!(HarnessError::Dynamics(DynamicsError::SizeMismatch { .. })),
            names: &["q has length 7, expected 6"],
        },
        Bad {
            name: "payload: NaN centre of mass",
            input: || {
                let com = Vector3::new(0.0, f64::NAN, 0.0);
                ur5().set_payload(Payload::point_mass(1.0, com))?;
                Ok(())
            },
            variant: variant!(HarnessError::Dynamics(DynamicsError::NonFinite { .. })),
            names: &["payload", "[1] is not finite"],
        },
        Bad {
            name: "plant: tau too long",
            input: || step(&Q, &Z, &[0.0; 7]),
            variant: variant!(HarnessError::Sim(SimError::SizeMismatch { .. })),
            names: &["tau has length 7, expected 6"],
        },
        Bad {
            name: "plant: NaN torque",
            input: || step(&Q, &Z, &with_nan(1)),
            variant: variant!(HarnessError::Sim(SimError::NonFinite { .. })),
            names: &["tau[1] is not finite"],
        },
        Bad {
            name: "plant: +inf torque",
            input: || step(&Q, &Z, &with_inf(0, 1.0)),
            variant: variant!(HarnessError::Sim(SimError::NonFinite { .. })),
            names: &["tau[0] is not finite"],
        },
        Bad {
            name: "plant: -inf torque",
            input: || step(&Q, &Z, &with_inf(5, -1.0)),
            variant: variant!(HarnessError::Sim(SimError::NonFinite { .. })),
            names: &["tau[5] is not finite"],
        },
        Bad {
            name: "plant: q too short",
            input: || step(&Q[..2], &Z, &Z),
            variant: variant!(HarnessError::Sim(SimError::SizeMismatch { .. })),
            names: &["q has length 2, expected 6"],
        },
        Bad {
            name: "plant: NaN velocity",
            input: || step(&Q, &with_nan(3), &Z),
            variant: variant!(HarnessError::Sim(SimError::NonFinite { .. })),
            names: &["qd[3] is not finite"],
        },
        Bad {
            name: "plant: NaN friction",
            input: || {
                let mut friction = Z;
                friction[4] = f64::NAN;
                Plant::new(&ur5(), PlantConfig::default())?.set_friction(&friction)?;
                Ok(())
            },
            variant: variant!(HarnessError::Sim(SimError::InvalidJointParameter { .. })),
            names: &["joint `wrist_2_joint`: friction = NaN"],
        },
        Bad {
            name: "backstepping: q_d too short",
            input: || torque(backstepping(), &Q, &Z, [&Q[..4], &Z, &Z]),
            variant: variant!(HarnessError::Controller(
                ControllerError::SizeMismatch { .. }
            )),
            names: &["q_d has length 4, expected 6"],
        },
        Bad {
            name: "backstepping: -inf desired acceleration",
            input: || torque(backstepping(), &Q, &Z, [&Q, &Z, &with_inf(0, -1.0)]),
            variant: variant!(HarnessError::Controller(ControllerError::NonFinite { .. })),
            names: &["qdd_d[0] is not finite"],
        },
        Bad {
            name: "learned: NaN velocity",
            input: || torque(learned(), &Q, &with_nan(5), [&Q, &Z, &Z]),
            variant: variant!(HarnessError::Controller(ControllerError::NonFinite { .. })),
            names: &["qd[5] is not finite"],
        },
        Bad {
            name: "learned: NaN measured acceleration",
            input: || Ok(learned().observe(&with_nan(2), &Z)?),
            variant: variant!(HarnessError::Controller(ControllerError::NonFinite { .. })),
            names: &["qdd_measured[2] is not finite"],
        },
        Bad {
            name: "learned: applied torque too short",
            input: || Ok(learned().observe(&Z, &Z[..5])?),
            variant: variant!(HarnessError::Controller(
                ControllerError::SizeMismatch { .. }
            )),
            names: &["tau_applied has length 5, expected 6"],
        },
        Bad {
            name: "quintic: inf target",
            input: || Ok(Quintic::new(&Q, &with_inf(3, 1.0), 5.0, 1540).map(|_| ())?),
            variant: variant!(HarnessError::Controller(ControllerError::NonFinite { .. })),
            names: &["target[3] is not finite"],
        },
        Bad {
            name: "network input: q too short",
            input: || {
                let config = BankConfig::joint_space(6, 5, 5, vec![8]);
                Ok(config.assemble_input(&Q[..3], &Z, &Z, &mut [0.0; 17])?)
            },
            variant: variant!(HarnessError::Nn(NnError::SizeMismatch { .. })),
            names: &["q has length 3, expected 6"],
        },
    ]
}

#[test]
fn bad_arrays_are_typed_errors() {
    expect_rejections(&array_rows(), |f| f());
}

#[test]
fn torques_far_past_the_limits_are_clamped_and_reported() {
    let model = ur5();
    // independent of the model: the effort limits as written in the URDF
    let urdf = ur5_urdf();
    let limits: Vec<f64> = urdf
        .split("effort=\"")
        .skip(1)
        .map(|s| s.split('"').next().unwrap().parse().unwrap())
        .collect();
    assert_eq!(limits, [150.0, 150.0, 150.0, 28.0, 28.0, 28.0]);
    let mut plant = Plant::new(
        &model,
        PlantConfig {
            substeps: 1,
            max_speed: f64::INFINITY,
            ..PlantConfig::default()
        },
    )
    .unwrap();
    plant.reset(&Q, &Z).unwrap();
    let tau = [1e6, -1e6, 1e12, -1e300, f64::MAX, -f64::MAX];
    let state = plant.step(&tau).unwrap();
    let clamped: Vec<f64> = tau
        .iter()
        .zip(&limits)
        .map(|(t, l)| l.copysign(*t))
        .collect();
    assert_eq!(state.tau_applied.as_slice(), clamped.as_slice());
    assert_eq!(state.saturated, vec![true; 6]);
    assert!(state.q.iter().chain(state.qd.iter()).all(|x| x.is_finite()));
    // the arm moved under the clamped torque, not the command
    let mut data = Data::new(&model);
    let qdd = dynamics::forward_dynamics(&model, &mut data, &Q, &Z, &clamped).unwrap();
    let err = (&state.qdd - qdd).amax() / qdd.amax();
    assert!(err < 1e-9, "relative qdd error {err:e}");
}

// ---------------------------------------------------------------------------------------------
// diverging simulation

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
            names: &["diverged at step", "joint `", "qd = "],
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
            max_speed: 1.0,
            ..PlantConfig::default()
        };
        f(&mut Plant::new(&ur5(), config).unwrap())
    });
}

/// Case 2 with a 500 kg payload the controller does not know: the wrist runs away.
fn runaway_case(dir: &Path) -> PathBuf {
    let case2 = std::fs::read_to_string(harness::assets_dir().join("cases/case2.toml")).unwrap();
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
    let loaded = Case::from_file(&case).unwrap();
    let err = Harness::new(ur5(), RunOptions::default())
        .unwrap()
        .run_trajectory(
            &loaded,
            harness::case_id(&loaded.name),
            ControllerKind::Backstepping,
            0,
            0,
            false,
        )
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

// ---------------------------------------------------------------------------------------------
// weights files: missing, truncated, mismatched

type Tensors = BTreeMap<String, (Dtype, Vec<usize>, Vec<u8>)>;

/// The shipped weights re-serialised after `edit` changed their tensors or metadata.
fn rewrite(
    shipped: &[u8],
    edit: impl FnOnce(&mut Tensors, &mut HashMap<String, String>),
) -> Vec<u8> {
    let (_, header) = SafeTensors::read_metadata(shipped).unwrap();
    let mut metadata = header.metadata().clone().unwrap();
    let file = SafeTensors::deserialize(shipped).unwrap();
    let mut tensors: Tensors = file
        .iter()
        .map(|(name, t)| {
            let tensor = (t.dtype(), t.shape().to_vec(), t.data().to_vec());
            (name.to_string(), tensor)
        })
        .collect();
    edit(&mut tensors, &mut metadata);
    let views: Vec<(String, TensorView<'_>)> = tensors
        .iter()
        .map(|(name, (dtype, shape, data))| {
            let view = TensorView::new(*dtype, shape.clone(), data).unwrap();
            (name.clone(), view)
        })
        .collect();
    safetensors::serialize(views, Some(metadata)).unwrap()
}

/// Makes the weights file from the shipped bytes; `None`: no file at all.
type WeightsRow = Bad<fn(&[u8]) -> Option<Vec<u8>>, HarnessError>;

/// The shipped weights with tensor `name` replaced by zeros of `dtype` and `shape`.
fn replace_tensor(shipped: &[u8], name: &str, dtype: Dtype, shape: &[usize]) -> Option<Vec<u8>> {
    let bytes = shape.iter().product::<usize>() * dtype.bitsize() / 8;
    let tensor = (dtype, shape.to_vec(), vec![0; bytes]);
    Some(rewrite(shipped, |t, _| {
        t.insert(name.to_owned(), tensor);
    }))
}

/// The shipped weights with metadata `key` set to `value`.
fn set_metadata(shipped: &[u8], key: &str, value: &str) -> Option<Vec<u8>> {
    Some(rewrite(shipped, |_, m| {
        m.insert(key.to_owned(), value.to_owned());
    }))
}

/// The shipped bank's inputs: q and qd of the six joints, qdd of the first five.
const SHIPPED_INPUTS: &str = "q0,q1,q2,q3,q4,q5,qd0,qd1,qd2,qd3,qd4,qd5,qdd0,qdd1,qdd2,qdd3,qdd4";

fn weights_rows() -> Vec<WeightsRow> {
    vec![
        Bad {
            name: "missing file",
            input: |_| None,
            variant: variant!(HarnessError::Nn(NnError::Io { .. })),
            names: &["weights.safetensors", "No such file"],
        },
        Bad {
            name: "empty file",
            input: |_| Some(Vec::new()),
            variant: variant!(HarnessError::Nn(NnError::Corrupt { .. })),
            names: &["corrupt safetensors data"],
        },
        Bad {
            name: "not a safetensors file",
            input: |_| Some(b"PK\x03\x04 a zip archive, not weights".to_vec()),
            variant: variant!(HarnessError::Nn(NnError::Corrupt { .. })),
            names: &["corrupt safetensors data"],
        },
        Bad {
            name: "truncated inside the header",
            input: |b| Some(b[..100].to_vec()),
            variant: variant!(HarnessError::Nn(NnError::Corrupt { .. })),
            names: &["corrupt safetensors data"],
        },
        Bad {
            name: "truncated inside the data",
            input: |b| Some(b[..b.len() - 1000].to_vec()),
            variant: variant!(HarnessError::Nn(NnError::Truncated { .. })),
            names: &["truncated file: tensor `", "needs bytes up to"],
        },
        Bad {
            name: "wrong tensor shape",
            input: |b| replace_tensor(b, "net2.layers.2.bias", Dtype::F32, &[199]),
            variant: variant!(HarnessError::Nn(NnError::WrongShape { .. })),
            names: &["tensor `net2.layers.2.bias` has shape [199], expected [200]"],
        },
        Bad {
            name: "wrong dtype",
            input: |b| replace_tensor(b, "output_std", Dtype::F32, &[5]),
            variant: variant!(HarnessError::Nn(NnError::WrongDtype { .. })),
            names: &["tensor `output_std` has dtype F32, expected F64"],
        },
        Bad {
            name: "wrong input width",
            input: |b| set_metadata(b, "inputs", SHIPPED_INPUTS.trim_end_matches(",qdd4")),
            variant: variant!(HarnessError::Nn(NnError::WrongShape { .. })),
            names: &["tensor `net0.layers.0.weight` has shape [200, 17], expected [200, 16]"],
        },
        Bad {
            name: "inconsistent layer widths",
            input: |b| replace_tensor(b, "net3.layers.4.weight", Dtype::F32, &[200, 150]),
            variant: variant!(HarnessError::Nn(NnError::InconsistentWidths { .. })),
            names: &["`net3.layers.4.weight` takes 150 inputs but the previous layer has 200"],
        },
        Bad {
            name: "fewer nets than the metadata lists",
            input: |b| set_metadata(b, "outputs", "tau0,tau1,tau2,tau3,tau4,tau5"),
            variant: variant!(HarnessError::Nn(NnError::MissingTensor { .. })),
            names: &["missing tensor `net5.layers.0.weight`"],
        },
        Bad {
            name: "more nets than the metadata lists",
            input: |b| {
                Some(rewrite(b, |t, _| {
                    let net0: Vec<_> = t.range("net0.".to_owned().."net1.".to_owned()).collect();
                    let net5: Tensors = net0
                        .into_iter()
                        .map(|(name, v)| (name.replacen("net0.", "net5.", 1), v.clone()))
                        .collect();
                    t.extend(net5);
                }))
            },
            variant: variant!(HarnessError::Nn(NnError::UnexpectedTensor { .. })),
            names: &["unexpected tensor `net5.layers."],
        },
        Bad {
            name: "NaN weight",
            input: |b| {
                Some(rewrite(b, |t, _| {
                    let (_, _, data) = t.get_mut("net1.layers.0.bias").unwrap();
                    data[12..16].copy_from_slice(&f32::NAN.to_le_bytes());
                }))
            },
            variant: variant!(HarnessError::Nn(NnError::InvalidValue { .. })),
            names: &["tensor `net1.layers.0.bias` holds an invalid value at index 3: NaN"],
        },
        Bad {
            name: "a bank for a 7-joint arm",
            input: |_| {
                let normalizer =
                    Normalizer::new(vec![0.0; 21], vec![1.0; 21], vec![0.0; 7], vec![1.0; 7]);
                let config = BankConfig::joint_space(7, 7, 7, vec![4]);
                let bank = Bank::new_random(&config, normalizer.unwrap(), 0).unwrap();
                Some(bank.to_safetensors().unwrap())
            },
            variant: variant!(HarnessError::Controller(
                ControllerError::BankMismatch { .. }
            )),
            names: &["the bank refers to joint 6 of a 6-joint model"],
        },
    ]
}

/// Writes row `i`'s weights file (or none) into a fresh folder of its own for `test` (the
/// tests run in parallel, and a fresh folder clears any earlier one of the same name); returns
/// the folder and the path.
fn weights_file(test: &str, i: usize, row: &WeightsRow) -> (PathBuf, PathBuf) {
    let dir = scratch_dir(&format!("bad_input_weights_{test}_{i}"));
    let path = dir.join("weights.safetensors");
    let shipped = std::fs::read(harness::default_weights_path()).unwrap();
    if let Some(bytes) = (row.input)(&shipped) {
        std::fs::write(&path, bytes).unwrap();
    }
    (dir, path)
}

#[test]
fn bad_weights_files_are_typed_errors() {
    let rows = weights_rows();
    let paths: Vec<PathBuf> = rows
        .iter()
        .enumerate()
        .map(|(i, row)| weights_file("library", i, row).1)
        .collect();
    let indexed: Vec<Bad<usize, HarnessError>> = rows
        .iter()
        .enumerate()
        .map(|(i, row)| Bad {
            name: row.name,
            input: i,
            variant: row.variant,
            names: row.names,
        })
        .collect();
    expect_rejections(&indexed, |&i| {
        Harness::new(ur5(), RunOptions::default())?.with_bank_file(&paths[i])?;
        Ok(())
    });
}

#[test]
fn bad_weights_files_fail_the_cli_before_any_output() {
    let calls: Vec<BadCall> = weights_rows()
        .iter()
        .enumerate()
        .flat_map(|(i, row)| {
            let (dir, path) = weights_file("cli", i, row);
            let mut names: Vec<String> = row.names.iter().map(|s| (*s).to_owned()).collect();
            names.push(text(&path));
            let out = dir.join("results");
            let mcap = dir.join("run.mcap");
            [
                BadCall {
                    name: row.name,
                    args: args(&[
                        "run",
                        "--case",
                        "1",
                        "--controller",
                        "learned",
                        "--weights",
                        &text(&path),
                        "--mcap",
                        &text(&mcap),
                    ]),
                    names: names.clone(),
                    clean: Some(dir.clone()),
                },
                BadCall {
                    name: row.name,
                    args: args(&[
                        "bench",
                        "--cases",
                        "1",
                        "--trajectories",
                        "1",
                        "--controllers",
                        "backstepping,learned",
                        "--weights",
                        &text(&path),
                        "--out",
                        &text(&out),
                    ]),
                    names,
                    clean: Some(dir),
                },
            ]
        })
        .collect();
    expect_cli_rejections(&calls);
}

// ---------------------------------------------------------------------------------------------
// cases: unknown, unknown keys

type CaseRow = Bad<(&'static str, &'static str), ControllerError>;
type UnknownCaseRow = Bad<fn() -> Result<(), ControllerError>, ControllerError>;

/// Each row edits `assets/cases/case5.toml` (which has a payload and events) once.
fn case_rows() -> Vec<CaseRow> {
    vec![
        Bad {
            name: "unknown top-level key",
            input: ("controller_knows_payload", "controller_know_payload"),
            variant: variant!(ControllerError::MalformedCase { .. }),
            names: &["unknown field `controller_know_payload`", "edited.toml"],
        },
        Bad {
            name: "unknown payload key",
            input: ("[payload]\n", "[payload]\ncolour = \"red\"\n"),
            variant: variant!(ControllerError::MalformedCase { .. }),
            names: &["unknown field `colour`", "edited.toml"],
        },
        Bad {
            name: "unknown event key",
            input: ("[[events]]\n", "[[events]]\nwhen = 3\n"),
            variant: variant!(ControllerError::MalformedCase { .. }),
            names: &["unknown field `when`", "edited.toml"],
        },
        Bad {
            name: "wrong value type",
            input: ("friction = [", "friction = \"lots\"\nold_friction = ["),
            variant: variant!(ControllerError::MalformedCase { .. }),
            names: &["friction", "edited.toml"],
        },
    ]
}

fn edited_case(dir: &Path, (from, to): (&str, &str)) -> PathBuf {
    let case5 = std::fs::read_to_string(harness::assets_dir().join("cases/case5.toml")).unwrap();
    assert!(case5.contains(from), "edit `{from}` does not apply");
    let path = dir.join("edited.toml");
    std::fs::write(&path, case5.replacen(from, to, 1)).unwrap();
    path
}

#[test]
fn unknown_and_malformed_cases_are_typed_errors() {
    let dir = scratch_dir("bad_input_cases");
    expect_rejections(&case_rows(), |&edit| {
        Case::from_file(edited_case(&dir, edit)).map(|_| ())
    });
    let unknown: Vec<UnknownCaseRow> = vec![
        Bad {
            name: "paper case 6",
            input: || Case::paper(6).map(drop),
            variant: variant!(ControllerError::InvalidParameter { .. }),
            names: &["case number = 6 is out of range (the paper has cases 1 to 5)"],
        },
        Bad {
            name: "missing case file",
            input: || Case::from_file("/nonexistent/case9.toml").map(drop),
            variant: variant!(ControllerError::Io { .. }),
            names: &["cannot read case file /nonexistent/case9.toml"],
        },
    ];
    expect_rejections(&unknown, |f| f());
}

#[test]
fn unknown_and_malformed_cases_fail_the_cli_naming_them() {
    let mut calls: Vec<BadCall> = case_rows()
        .iter()
        .enumerate()
        .map(|(i, row)| {
            let dir = scratch_dir(&format!("bad_input_case_{i}"));
            let case = edited_case(&dir, row.input);
            BadCall {
                name: row.name,
                args: args(&[
                    "run",
                    "--case",
                    &text(&case),
                    "--controller",
                    "backstepping",
                    "--mcap",
                    &text(&dir.join("run.mcap")),
                ]),
                names: row.names.iter().map(|s| (*s).to_owned()).collect(),
                clean: Some(dir),
            }
        })
        .collect();
    let dir = scratch_dir("bad_input_unknown_case");
    let out = text(&dir.join("results"));
    for (name, spec, named) in [
        ("case number", "9", "case9.toml"),
        ("case name", "case_nine", "case_nine.toml"),
        (
            "case path",
            "/nonexistent/mine.toml",
            "/nonexistent/mine.toml",
        ),
    ] {
        calls.push(BadCall {
            name,
            args: args(&["bench", "--cases", &format!("1,{spec}"), "--out", &out]),
            names: vec![
                format!("unknown case `{spec}`"),
                named.to_owned(),
                "available: case1, case2, case3, case4, case5".to_owned(),
            ],
            clean: Some(dir.clone()),
        });
    }
    expect_cli_rejections(&calls);
}

// ---------------------------------------------------------------------------------------------
// unwritable output paths

#[test]
fn unwritable_output_paths_fail_before_the_work_and_leave_no_file() {
    let dir = scratch_dir("bad_input_outputs");
    // a regular file where a folder is needed: unwritable even for root
    let blocker = dir.join("not-a-folder");
    std::fs::write(&blocker, b"x").unwrap();
    let existing = dir.join("a-folder");
    std::fs::create_dir(&existing).unwrap();
    let under = |name: &str| text(&blocker.join(name));
    let quick_bench = [
        "bench",
        "--cases",
        "1",
        "--trajectories",
        "1",
        "--controllers",
        "backstepping",
    ];
    let bench = |extra: &[&str]| {
        let mut a = args(&quick_bench);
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

/// The rows break one thing each: the inputs they start from are accepted, by the library and
/// by the binary run on a copied assets folder, so every failure above is the edit's.
#[test]
fn the_unedited_inputs_are_accepted() {
    let urdf = ur5_urdf();
    Model::from_urdf_str(&edit(&urdf, "", ""), harness::TOOL_FRAME).unwrap();
    let dir = scratch_dir("bad_input_control");
    Case::from_file(edited_case(&dir, ("", ""))).unwrap();
    let shipped = std::fs::read(harness::default_weights_path()).unwrap();
    let weights = dir.join("weights.safetensors");
    std::fs::write(&weights, rewrite(&shipped, |_, _| ())).unwrap();
    Harness::new(ur5(), RunOptions::default())
        .unwrap()
        .with_bank_file(&weights)
        .unwrap();
    let assets = assets_with_urdf(&dir, &urdf);
    let out = dir.join("results");
    let o = run(&[
        "bench",
        "--assets",
        &text(&assets),
        "--cases",
        &text(&edited_case(&dir, ("", ""))),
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
