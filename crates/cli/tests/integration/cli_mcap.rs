//! `idlearn run --mcap`: the log read back with the `mcap` crate's reader has the documented
//! channels and schemas, one message per step on every per-step channel, strictly increasing
//! simulated-time stamps, and contents equal to the same run made through the library.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::cli_support;

use std::collections::BTreeMap;
use std::process::Output;

use cli_support::{McapLog, read_mcap, run_ok, scratch_dir};
use harness::{Assets, CaseSpec, ControllerKind, RobotSpec, RunOptions, RunRecord, Testbed};
use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion};
use serde_json::Value;
use sha2::{Digest, Sha256};

const PER_STEP: [&str; 7] = [
    "/joint_states",
    "/joint_targets",
    "/tool/position",
    "/controller/saturation",
    "/controller/offset",
    "/controller/prediction",
    "/tf",
];

/// The same run through the library, with its per-step signals.
fn library_run(case_number: u64, kind: ControllerKind, seed: u64, trajectory: u64) -> RunRecord {
    let assets = Assets::locate(None).unwrap();
    let robot = assets.robot(&RobotSpec::default()).unwrap();
    let case = assets
        .case_on(&CaseSpec::Number(case_number), &robot)
        .unwrap();
    let setup = Testbed::new(assets, robot, RunOptions::default(), &[kind], None).unwrap();
    setup
        .closed_loop()
        .run_trajectory(&case, kind, seed, trajectory, true)
        .unwrap()
}

/// `idlearn run --case <case> --controller <controller> [extra...] --mcap <file>` in a fresh
/// folder `dir_name`: checks it succeeded and renamed its `.part` file once finished, and returns
/// its output and the log read back.
fn cli_run_logged(
    dir_name: &str,
    case: &str,
    controller: &str,
    extra: &[&str],
) -> (Output, McapLog) {
    let dir = scratch_dir(dir_name);
    let path = dir.join("run.mcap");
    let mut args = vec!["run", "--case", case, "--controller", controller];
    args.extend_from_slice(extra);
    args.extend(["--mcap", path.to_str().unwrap()]);
    let output = run_ok(&args);
    assert!(
        !dir.join("run.mcap.part").exists(),
        "the .part file is renamed once finished"
    );
    (output, read_mcap(&path))
}

fn f64s(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

fn xyz(v: &Value) -> [f64; 3] {
    [
        v["x"].as_f64().unwrap(),
        v["y"].as_f64().unwrap(),
        v["z"].as_f64().unwrap(),
    ]
}

/// Every message has exactly the fields its JSON Schema declares (and requires).
fn assert_matches_schema(topic: &str, schema: &Value, message: &Value) {
    let props = schema["properties"].as_object().unwrap();
    let keys: Vec<&String> = message.as_object().unwrap().keys().collect();
    let mut declared: Vec<&String> = props.keys().collect();
    declared.sort();
    let mut keys_sorted = keys.clone();
    keys_sorted.sort();
    assert_eq!(
        keys_sorted, declared,
        "{topic}: message fields vs schema properties"
    );
    let required: Vec<&str> = schema["required"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r.as_str().unwrap())
        .collect();
    for r in required {
        assert!(
            message.get(r).is_some(),
            "{topic}: required field {r} missing"
        );
    }
}

fn check_common(log: &McapLog, record: &RunRecord, controller: &str) {
    let signals = record.log.as_ref().unwrap();
    let steps = signals.steps();
    assert_eq!(steps, 1540);

    // metadata records
    let run = &log.metadata["idlearn.run"];
    assert_eq!(run["case"], record.case);
    assert_eq!(run["controller"], controller);
    assert_eq!(run["seed"], record.seed.to_string());
    assert_eq!(run["idlearn_version"], env!("CARGO_PKG_VERSION"));
    assert!(run.contains_key("weights_sha256"));
    // what the run was, for a reader of the log alone: the library's run, field by field
    for (key, value) in [
        ("case_id", record.case_id.to_string()),
        ("trajectory", record.trajectory.to_string()),
        ("steps", steps.to_string()),
        ("robot", "ur5".to_owned()),
        (
            "rms_tool_error_m",
            record.metrics.rms_tool_error.to_string(),
        ),
    ] {
        assert_eq!(run[key], value, "idlearn.run metadata `{key}`");
    }
    let duration: f64 = run["duration_s"].parse().unwrap();
    assert_eq!(duration, 5.0, "the paper's 1540 steps in 5 s");
    let dt: f64 = run["dt_s"].parse().unwrap();
    assert!(
        (dt * steps as f64 - duration).abs() < 1e-12,
        "{dt} × {steps} ≠ {duration}"
    );
    let end = &log.metadata["idlearn.run_end"];
    assert_eq!(end["status"], "complete");
    assert_eq!(end["steps_logged"], steps.to_string());

    // schemas and encodings
    let expected_schema = BTreeMap::from([
        ("/robot_description", "std_msgs/String"),
        ("/joint_states", "idlearn.JointState"),
        ("/joint_targets", "idlearn.JointTarget"),
        ("/tool/position", "idlearn.ToolTracking"),
        ("/controller/saturation", "idlearn.TorqueSaturation"),
        ("/controller/offset", "idlearn.JointVector"),
        ("/controller/prediction", "idlearn.JointVector"),
        ("/payload", "idlearn.PayloadEvent"),
        ("/tf", "foxglove.FrameTransforms"),
    ]);
    for (topic, t) in &log.topics {
        assert_eq!(t.schema_name, expected_schema[topic.as_str()], "{topic}");
        assert_eq!(t.schema_encoding, "jsonschema");
        assert_eq!(t.message_encoding, "json");
        assert_eq!(t.schema["title"], t.schema_name, "{topic}: schema title");
        for m in &t.messages {
            assert_matches_schema(topic, &t.schema, m);
        }
    }
    let tf_item = &log.topics["/tf"].schema["properties"]["transforms"]["items"];
    for m in &log.topics["/tf"].messages[..3] {
        for tr in m["transforms"].as_array().unwrap() {
            assert_matches_schema("/tf item", tf_item, tr);
        }
    }

    // the URDF, once
    let desc = &log.topics["/robot_description"];
    assert_eq!(desc.messages.len(), 1);
    let urdf =
        std::fs::read_to_string(harness::repository_assets_dir().join("ur5/ur5.urdf")).unwrap();
    assert_eq!(desc.messages[0]["data"], urdf);

    // one message per step, strictly increasing time equal to the simulated time
    let times_ns: Vec<u64> = signals
        .time
        .iter()
        .map(|t| (t * 1e9).round() as u64)
        .collect();
    for topic in PER_STEP.iter().filter(|t| log.topics.contains_key(**t)) {
        let t = &log.topics[*topic];
        assert_eq!(t.messages.len(), steps, "{topic}: one message per step");
        assert!(
            t.log_times.windows(2).all(|w| w[0] < w[1]),
            "{topic}: log times strictly increase"
        );
        assert_eq!(t.log_times, times_ns, "{topic}: log time = simulated time");
        assert_eq!(
            t.sequences,
            (0..steps as u32).collect::<Vec<_>>(),
            "{topic}: sequence = step"
        );
    }
    let per_step_total: usize = PER_STEP
        .iter()
        .filter_map(|t| log.topics.get(*t))
        .map(|t| t.messages.len())
        .sum();
    let payload_events = log.topics["/payload"].messages.len();
    assert_eq!(
        log.message_count as usize,
        per_step_total + payload_events + 1,
        "summary statistics"
    );

    // contents equal the library run's, value for value
    let nq = signals.nq;
    let js = &log.topics["/joint_states"].messages;
    let tool = &log.topics["/tool/position"].messages;
    let sat = &log.topics["/controller/saturation"].messages;
    for k in 0..steps {
        let row = |v: &[f64]| v[k * nq..(k + 1) * nq].to_vec();
        assert_eq!(js[k]["name"].as_array().unwrap().len(), nq);
        assert_eq!(f64s(&js[k]["position"]), row(&signals.q), "q at step {k}");
        assert_eq!(f64s(&js[k]["velocity"]), row(&signals.qd), "qd at step {k}");
        assert_eq!(
            f64s(&js[k]["acceleration"]),
            row(&signals.qdd),
            "qdd at step {k}"
        );
        assert_eq!(
            f64s(&js[k]["effort"]),
            row(&signals.tau_applied),
            "tau at step {k}"
        );
        assert_eq!(
            xyz(&tool[k]["desired"]).to_vec(),
            signals.p_desired[3 * k..3 * k + 3].to_vec()
        );
        assert_eq!(
            xyz(&tool[k]["actual"]).to_vec(),
            signals.p_actual[3 * k..3 * k + 3].to_vec()
        );
        let sat_flags: Vec<bool> = sat[k]["saturated"]
            .as_array()
            .unwrap()
            .iter()
            .map(|b| b.as_bool().unwrap())
            .collect();
        assert_eq!(
            sat_flags,
            signals.saturated[k * nq..(k + 1) * nq].to_vec(),
            "saturation at step {k}"
        );
    }
    // the Table III metric recomputed from the log equals the run's
    let sum_sq: f64 = tool
        .iter()
        .map(|m| m["error_norm"].as_f64().unwrap().powi(2))
        .sum();
    let rms = (sum_sq / steps as f64).sqrt();
    assert!(
        (rms - record.metrics.rms_tool_error).abs() <= 1e-12 * rms.max(1e-6),
        "{rms} vs {}",
        record.metrics.rms_tool_error
    );

    // /tf composed from the root to tool0 lands on the plant's tool position
    let tf = &log.topics["/tf"].messages;
    for k in [0, steps / 2, steps - 1] {
        let edges: BTreeMap<String, (String, Isometry3<f64>)> = tf[k]["transforms"]
            .as_array()
            .unwrap()
            .iter()
            .map(|tr| {
                let [x, y, z] = xyz(&tr["translation"]);
                let r = &tr["rotation"];
                let q = Quaternion::new(
                    r["w"].as_f64().unwrap(),
                    r["x"].as_f64().unwrap(),
                    r["y"].as_f64().unwrap(),
                    r["z"].as_f64().unwrap(),
                );
                let pose = Isometry3::from_parts(
                    Translation3::new(x, y, z),
                    UnitQuaternion::from_quaternion(q),
                );
                (
                    tr["child_frame_id"].as_str().unwrap().to_owned(),
                    (tr["parent_frame_id"].as_str().unwrap().to_owned(), pose),
                )
            })
            .collect();
        let mut frame = "tool0".to_owned();
        let mut root_from_tool = Isometry3::identity();
        while let Some((parent, pose)) = edges.get(&frame) {
            root_from_tool = pose * root_from_tool;
            frame = parent.clone();
        }
        let p = root_from_tool.translation.vector;
        let actual = &signals.p_actual[3 * k..3 * k + 3];
        for i in 0..3 {
            assert!(
                (p[i] - actual[i]).abs() < 1e-9,
                "step {k}: /tf chain gives {p:?}, plant {actual:?}"
            );
        }
    }
}

#[test]
fn learned_run_log_reads_back_with_every_channel() {
    let (_, log) = cli_run_logged(
        "cli_mcap_learned",
        "5",
        "learned",
        &["--seed", "3", "--trajectory", "1"],
    );
    let record = library_run(5, ControllerKind::Learned, 3, 1);
    check_common(&log, &record, "learned");

    let signals = record.log.as_ref().unwrap();
    let nq = signals.nq;
    let w = &log.topics["/controller/offset"].messages;
    let f = &log.topics["/controller/prediction"].messages;
    for k in 0..signals.steps() {
        assert_eq!(
            f64s(&w[k]["value"]),
            signals.offset[k * nq..(k + 1) * nq].to_vec(),
            "w at step {k}"
        );
        assert_eq!(
            f64s(&f[k]["value"]),
            signals.prediction[k * nq..(k + 1) * nq].to_vec(),
            "f at step {k}"
        );
    }
    // case 5 holds 0.2 kg, picks 2 kg at step 200 and releases it at step 1300 (assets/cases/case5.toml)
    let events: Vec<(u64, String, f64)> = log.topics["/payload"]
        .messages
        .iter()
        .map(|m| {
            (
                m["step"].as_u64().unwrap(),
                m["event"].as_str().unwrap().to_owned(),
                m["mass"].as_f64().unwrap(),
            )
        })
        .collect();
    assert_eq!(
        events,
        vec![
            (0, "initial".into(), 0.2),
            (200, "pick".into(), 2.2),
            (1300, "release".into(), 0.2)
        ]
    );
    // the digest of the file the run loaded: the UR5's shipped weights (assets/robots/ur5.toml)
    let shipped = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../assets/weights/ur5_table1.safetensors");
    let bytes = std::fs::read(&shipped).unwrap();
    let expected: String = Sha256::digest(&bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect();
    assert_eq!(
        log.metadata["idlearn.run"]["weights_sha256"],
        expected,
        "the recorded weights digest is that of {}",
        shipped.display()
    );
}

#[test]
fn backstepping_log_has_no_learner_channels() {
    let (out, log) = cli_run_logged("cli_mcap_backstepping", "2", "backstepping", &[]);
    let line = String::from_utf8_lossy(&out.stdout);
    assert!(line.contains("RMS tool error"), "{line}");
    let record = library_run(2, ControllerKind::Backstepping, 0, 0);
    check_common(&log, &record, "backstepping");
    assert!(!log.topics.contains_key("/controller/offset"));
    assert!(!log.topics.contains_key("/controller/prediction"));
    assert_eq!(log.metadata["idlearn.run"]["weights_sha256"], "none");
    // the summary line's RMS is the run's
    assert!(
        line.contains(&format!("{:.3e}", record.metrics.rms_tool_error)),
        "{line}"
    );
}
