//! Each controller reads the parameters `harness::parameters_read_by` lists and no other: a
//! listed parameter moved changes its run, an unlisted one leaves it bit for bit, and a
//! controller's own table reaches its run as the shared value would. Runs on the realistic UR5
//! (whose model armature `model_armature` switches), one second of case 2; the runs, logs
//! included, compare whole (`assert!` keeps their numbers out of a failure's message).
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use harness::{ControllerKind, ControllerParams, RunOptions, RunRecord, RunRequest};

use crate::common::{case, ur5_setup};

/// The realistic UR5's options, over one second (308 steps at the paper's period).
fn options() -> RunOptions {
    let request = RunRequest {
        realism: Some("ur5".to_owned()),
        ..RunRequest::default()
    };
    let mut options = request
        .resolve(&[])
        .unwrap()
        .closed_loop()
        .options()
        .clone();
    options.duration = 1.0;
    options.steps = 308;
    // every controller at the learned controller's (whose window a draw reads), which each
    // variant below moves
    options.params = options.params_of(ControllerKind::Learned).clone();
    assert!(options.params.draws > 0);
    options.controller_params.clear();
    options
}

fn run(options: RunOptions, kind: ControllerKind) -> RunRecord {
    ur5_setup(options, &[kind])
        .closed_loop()
        .run_trajectory(&case(2), kind, 3, 0, true)
        .unwrap()
}

/// A valid value of `name` other than `value`, far enough to move a run that reads it.
fn moved(name: &str, value: &toml::Value) -> toml::Value {
    match value {
        // the observer's gain is near its bound 1.5/dt: halved, not doubled
        toml::Value::Float(x) if name == "observer_gain" => toml::Value::Float(x / 2.0),
        toml::Value::Float(x) => toml::Value::Float(x * 2.0),
        toml::Value::Integer(n) if *n >= 4 => toml::Value::Integer(n / 2),
        toml::Value::Integer(n) => toml::Value::Integer(n + 1),
        toml::Value::Boolean(b) => toml::Value::Boolean(!b),
        toml::Value::String(s) => {
            let other = [
                ("inertia", "scalar"),
                ("desired", "reference"),
                ("sgd", "adam"),
                ("draws", "window"),
            ]
            .into_iter()
            .find_map(|(a, b)| (s == a).then_some(b).or((s == b).then_some(a)))
            .unwrap_or_else(|| panic!("{name} = {s}: no other value known"));
            toml::Value::String(other.to_owned())
        }
        other => panic!("{name} = {other}: no other value known"),
    }
}

#[test]
fn each_controller_reads_its_listed_parameters_and_no_other() {
    let base = options();
    let defaults = base.params.to_table();
    // one thread a controller: the learned ones' runs take most of the time
    std::thread::scope(|scope| {
        for kind in ControllerKind::ALL {
            let (base, defaults) = (&base, &defaults);
            scope.spawn(move || reads_its_parameters(kind, base, defaults));
        }
    });
}

fn reads_its_parameters(kind: ControllerKind, base: &RunOptions, defaults: &toml::Table) {
    {
        let reference = run(base.clone(), kind);
        for name in ControllerParams::names() {
            let mut params = base.params.clone();
            let value = moved(&name, &defaults[&name]);
            params.set(&name, value.clone()).unwrap();
            if value.as_str() == Some("adam") {
                // Adam takes no Polyak cap; polyak_c is read by the same controllers
                params.polyak_c = 0.0;
            }
            let shared = run(
                RunOptions {
                    params: params.clone(),
                    ..base.clone()
                },
                kind,
            );
            if harness::parameters_read_by(kind).contains(&name.as_str()) {
                assert!(shared != reference, "{kind} does not read {name}");
                if name != harness::parameters_read_by(kind)[0] {
                    continue;
                }
                // its own table reaches its run as the shared value does
                let own = run(
                    RunOptions {
                        controller_params: [(kind, params)].into(),
                        ..base.clone()
                    },
                    kind,
                );
                assert!(own == shared, "{kind}.{name}");
            } else {
                assert!(
                    shared == reference,
                    "{kind} reads {name}, its list leaves it out"
                );
            }
        }
        // another controller's own table changes nothing of this one's run
        let other = if kind == ControllerKind::Observer {
            ControllerKind::Pid
        } else {
            ControllerKind::Observer
        };
        let mut elsewhere = base.params.clone();
        elsewhere.set("kp", toml::Value::Float(50.0)).unwrap();
        let untouched = run(
            RunOptions {
                controller_params: [(other, elsewhere)].into(),
                ..base.clone()
            },
            kind,
        );
        assert!(untouched == reference, "{kind} took {other}'s kp");
    }
}
