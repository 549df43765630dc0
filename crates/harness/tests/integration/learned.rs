//! The learned controller with the shipped Table I model (`assets/weights/`): its recorded
//! losses on held-out trajectories and on an independent test set, reproduced in Rust,
//! tracking on case 1, the benefit of online learning, and determinism.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use crate::common;

use controllers::Reference;
use harness::bench::summary::Summary;
use harness::{Case, ClosedLoop, CollectFeedback, CollectOptions, ControllerKind, RunOptions};

fn shipped() -> ClosedLoop {
    let h = common::shipped(RunOptions::default());
    assert!(
        h.bank().is_some(),
        "assets/weights/ur5_table1.safetensors is missing"
    );
    h
}

/// Mean over the nets of the mean squared standardised torque error, per trajectory, as the
/// trainer defines its losses (`idlearn.training.train`: per-net MSE of
/// `(tau − output_mean) / output_std`, averaged over nets), on the first `trajectories` of
/// `collection` (collection trajectory `i` depends only on the seed and `i`).
fn loss_per_trajectory(collection: &Collection, trajectories: usize) -> Vec<f64> {
    let h = common::shipped(collection.options.clone());
    let bank = h.bank().unwrap();
    let data = h
        .collect(&CollectOptions {
            seed: collection.seed,
            trajectories,
            dither: collection.dither,
            stride: collection.stride,
            window: collection.window,
            case: collection.case.clone(),
            feedback: collection.feedback,
            ..CollectOptions::paper(&common::assets(), &common::ur5(), collection.seed).unwrap()
        })
        .unwrap();
    let rows = data.len() / trajectories;
    let mut work = nn::BankData::new(bank, 1);
    let (mut x, mut f) = (vec![0.0; bank.n_inputs()], vec![0.0; bank.n_nets()]);
    let std = bank.normalizer().output_std();
    (0..trajectories)
        .map(|t| {
            let mut sum = 0.0;
            for i in t * rows..(t + 1) * rows {
                let row = |v: &[f64]| v[i * 6..(i + 1) * 6].to_vec();
                bank.config()
                    .assemble_input(&row(&data.q), &row(&data.qd), &row(&data.qdd), &mut x)
                    .unwrap();
                bank.predict(&mut work, &x, &mut f).unwrap();
                for (k, &j) in bank.config().output_joints.iter().enumerate() {
                    let e = (f[k] - data.tau[i * 6 + j]) / std[k];
                    sum += e * e;
                }
            }
            sum / (rows * bank.n_nets()) as f64
        })
        .collect()
}

/// How a dataset of the manifest was collected, from its metadata.
struct Collection {
    seed: u64,
    dither: f64,
    stride: usize,
    /// Steps per trajectory window (absent in datasets of whole trajectories).
    window: Option<usize>,
    trajectories: usize,
    case: Case,
    /// The collection's torque (datasets made before it was recorded: backstepping's).
    feedback: CollectFeedback,
    options: RunOptions,
}

fn collection(metadata: &serde_json::Value) -> Collection {
    let field = |key: &str| metadata[key].as_str().unwrap();
    let mut options = RunOptions::default();
    options.params.kp = field("kp").parse().unwrap();
    options.params.kd = field("kd").parse().unwrap();
    options.hold_joints = field("hold_joints")
        .split(',')
        .filter(|j| !j.is_empty())
        .map(|j| j.parse().unwrap())
        .collect();
    Collection {
        seed: field("seed").parse().unwrap(),
        dither: field("dither").parse().unwrap(),
        stride: field("stride").parse().unwrap(),
        window: metadata
            .get("window")
            .map(|w| w.as_str().unwrap().parse().unwrap()),
        trajectories: field("trajectories").parse().unwrap(),
        case: Case::from_toml_str(field("case_toml"), "the manifest").unwrap(),
        feedback: metadata
            .get("feedback")
            .map_or(CollectFeedback::Backstepping, |f| {
                f.as_str().unwrap().parse().unwrap()
            }),
        options,
    }
}

fn manifest() -> serde_json::Value {
    let path = harness::repository_assets_dir().join("weights/ur5_table1.json");
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// The recorded loss of the kept (best) epoch in history `key`.
fn at_best_epoch(manifest: &serde_json::Value, key: &str) -> f64 {
    let best = manifest["best_epoch"].as_u64().unwrap() as usize;
    manifest[key][best - 1].as_f64().unwrap()
}

#[test]
fn shipped_weights_reach_their_recorded_held_out_trajectory_losses() {
    // The trainer holds out whole trajectories and records each one's loss with the kept
    // weights. The held-out trajectories among the first 60 are regenerated here (same seed,
    // dither, stride, case, gains and held joints) and evaluated in Rust: the same rows and
    // weights, so only float summation order differs (1e-4 relative allowed).
    let manifest = manifest();
    let training = collection(&manifest["dataset"]["metadata"]);
    assert_eq!(manifest["split"]["kind"], "trajectory");
    let first = 60.min(training.trajectories);
    let losses = loss_per_trajectory(&training, first);
    let mut checked = 0;
    for entry in manifest["split"]["validation_loss_per_trajectory"]
        .as_array()
        .unwrap()
    {
        let (t, recorded) = (
            entry[0].as_u64().unwrap() as usize,
            entry[1].as_f64().unwrap(),
        );
        if t < first {
            let got = losses[t];
            assert!(
                (got - recorded).abs() <= 1e-4 * recorded,
                "trajectory {t}: {got:e} vs recorded {recorded:e}"
            );
            checked += 1;
        }
    }
    assert!(
        checked >= 3,
        "only {checked} held-out trajectories among the first {first}"
    );
    // and the held-out loss itself is small: measured 4e-3 for the shipped model, against
    // 0.12 for the paper's collection (65 whole trajectories, assets/weights/README.md)
    let held_out = at_best_epoch(&manifest, "val_loss");
    assert!(held_out < 0.01, "held-out trajectory loss {held_out:e}");
}

#[test]
fn shipped_weights_predict_the_independent_test_set() {
    // The offline model's job is to carry the dynamics on new motions: the manifest's test set
    // is another seed's collection under the benchmark's setup. Regenerated here, its loss
    // equals the recorded one, and is below 0.01 (the paper-faithful model: about 0.1).
    let manifest = manifest();
    let test = collection(&manifest["test"]["metadata"]);
    let losses = loss_per_trajectory(&test, test.trajectories);
    let mean = Summary::of(&losses).unwrap().mean;
    let recorded = at_best_epoch(&manifest, "test_loss");
    println!("test set: loss {mean:.3e} (recorded {recorded:.3e})");
    assert!(
        (mean - recorded).abs() <= 1e-4 * recorded,
        "{mean:e} vs {recorded:e}"
    );
    assert!(mean < 0.01, "loss on unseen trajectories {mean:e}");
}

#[test]
fn learned_controller_tracks_case_1() {
    let h = shipped();
    let case = common::case(1);
    for i in 0..2 {
        let r = h
            .run_trajectory(&case, ControllerKind::Learned, 1, i, false)
            .unwrap();
        // measured 5.4e-5 and 3.2e-5 m RMS, 1.3e-5 and 8.8e-6 m final; the bound is the
        // paper's Table III figure for its learned controller in case 1 (0.0004 m)
        assert!(
            r.metrics.rms_tool_error < 4e-4,
            "trajectory {i}: {:e}",
            r.metrics.rms_tool_error
        );
        assert!(
            r.metrics.final_tool_error < 1e-4,
            "trajectory {i}: {:e}",
            r.metrics.final_tool_error
        );
    }
}

#[test]
fn online_learning_beats_the_frozen_model_on_case_2() {
    // same trajectories, same offset: the only difference is the SGD update of the nets
    // (measured: 5.7e-4 vs 4.9e-3 m and 8.2e-4 vs 7.3e-3 m)
    let h = shipped();
    let case = common::case(2);
    let (mut online, mut frozen) = (Vec::new(), Vec::new());
    for i in 0..2 {
        online.push(
            h.run_trajectory(&case, ControllerKind::Learned, 1, i, false)
                .unwrap()
                .metrics
                .rms_tool_error,
        );
        frozen.push(
            h.run_trajectory(&case, ControllerKind::Frozen, 1, i, false)
                .unwrap()
                .metrics
                .rms_tool_error,
        );
    }
    println!("case 2 online {online:?} frozen {frozen:?}");
    for (o, f) in online.iter().zip(&frozen) {
        assert!(3.0 * o < *f, "online {o:e} vs frozen {f:e}");
    }
}

#[test]
fn learned_runs_are_reproducible() {
    let h = shipped();
    let case = common::case(5);
    let a = h
        .run_trajectory(&case, ControllerKind::Learned, 21, 0, true)
        .unwrap();
    let b = h
        .run_trajectory(&case, ControllerKind::Learned, 21, 0, true)
        .unwrap();
    assert_eq!(a, b);
    // another seed draws another trajectory and other window samples
    let c = h
        .run_trajectory(&case, ControllerKind::Learned, 22, 0, false)
        .unwrap();
    assert_ne!(a.metrics, c.metrics);
}

#[test]
fn each_run_draws_its_window_samples_from_its_own_stream() {
    // learners of other runs fed the same states and outcomes differ only in their draws
    let mut options = RunOptions::default();
    options.params.draws = 3;
    let h = common::shipped(options);
    let case = common::case(2);
    let torques = |seed, trajectory| {
        let mut controller = h
            .controller(&case, ControllerKind::Learned, seed, trajectory)
            .unwrap();
        let nq = controller.nq();
        let (mut tau, mut torques) = (vec![0.0; nq], Vec::new());
        for k in 0..40 {
            let s = 0.01 * k as f64;
            let q: Vec<f64> = (0..nq).map(|j| 0.1 * j as f64 + s).collect();
            let (qd, qdd) = (vec![s; nq], vec![0.5; nq]);
            let reference = Reference {
                q: &q,
                qd: &qd,
                qdd: &qdd,
            };
            controller.torque(&q, &qd, &reference, &mut tau).unwrap();
            torques.extend_from_slice(&tau);
            // an arm that lags its reference: the net's samples carry an error to learn
            let qdd_measured = vec![0.5 - 0.2 * (1.0 + s).sin(); nq];
            controller
                .observe(&qdd_measured, &torques[k * nq..])
                .unwrap();
        }
        torques
    };
    let run = torques(4, 0);
    assert_eq!(run, torques(4, 0));
    assert_ne!(run, torques(4, 1), "another trajectory's draws");
    assert_ne!(run, torques(5, 0), "another seed's draws");
}

#[test]
fn net_threads_change_no_number() {
    // case 5 (payload picked and released) with window draws: every kind of online step
    let options = |net_threads| {
        let mut options = RunOptions {
            net_threads,
            ..RunOptions::default()
        };
        options.params.draws = 3;
        options
    };
    let case = common::case(5);
    let run = |net_threads, kind| {
        common::shipped(options(net_threads))
            .run_trajectory(&case, kind, 23, 1, true)
            .unwrap()
    };
    for (kind, threads) in [(ControllerKind::Learned, 2), (ControllerKind::Scratch, 3)] {
        assert_eq!(
            run(threads, kind),
            run(1, kind),
            "{kind} on {threads} threads"
        );
    }
}
