//! The learned controller with the shipped Table I model (`assets/weights/`): the model's
//! recorded validation loss on fresh data, tracking on case 1, the benefit of online learning,
//! and determinism.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

mod common;

use controllers::{Case, Summary};
use harness::{CollectOptions, ControllerKind, Harness, RunOptions};

fn shipped() -> Harness {
    let h = common::shipped(RunOptions::default());
    assert!(
        h.bank().is_some(),
        "assets/weights/ur5_table1.safetensors is missing"
    );
    h
}

/// Mean over the nets of the mean squared standardised torque error, per trajectory, as the
/// trainer defines its validation loss (`idlearn.training.train`: per-net MSE of
/// `(tau − output_mean) / output_std`, averaged over nets), on `trajectories` collected as
/// `collection` was but from `seed`.
fn loss_per_trajectory(
    collection: &TrainingCollection,
    seed: u64,
    trajectories: usize,
) -> Vec<f64> {
    let h = common::shipped(collection.options.clone());
    let bank = h.bank().unwrap();
    let data = h
        .collect(&CollectOptions {
            seed,
            trajectories,
            dither: collection.dither,
            case: collection.case.clone(),
            ..CollectOptions::paper(&common::assets(), seed).unwrap()
        })
        .unwrap();
    let steps = h.options().steps;
    let mut work = nn::BankData::new(bank, 1);
    let (mut x, mut f) = (vec![0.0; bank.n_inputs()], vec![0.0; bank.n_nets()]);
    let std = bank.normalizer().output_std();
    (0..trajectories)
        .map(|t| {
            let mut sum = 0.0;
            for i in t * steps..(t + 1) * steps {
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
            sum / (steps * bank.n_nets()) as f64
        })
        .collect()
}

/// How the shipped model's training data was collected, and its last recorded validation loss,
/// from its manifest.
struct TrainingCollection {
    seed: u64,
    dither: f64,
    case: Case,
    options: RunOptions,
    recorded_loss: f64,
}

fn training_collection() -> TrainingCollection {
    let manifest: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(harness::repository_assets_dir().join("weights/ur5_table1.json"))
            .unwrap(),
    )
    .unwrap();
    let recorded_loss = manifest["val_loss"]
        .as_array()
        .unwrap()
        .last()
        .unwrap()
        .as_f64()
        .unwrap();
    let metadata = &manifest["dataset"]["metadata"];
    let field = |key: &str| metadata[key].as_str();
    // Datasets made before `kp`, `kd` and `hold_joints` were recorded on their own name the
    // gains only in the controller's description and held no joint.
    let described = field("controller").unwrap();
    let described_gain = |name: &str| -> f64 {
        let after = &described[described.find(&format!("{name} = ")).unwrap() + name.len() + 3..];
        after.split(',').next().unwrap().trim().parse().unwrap()
    };
    let mut options = RunOptions::default();
    options.params.kp = field("kp").map_or_else(|| described_gain("kp"), |v| v.parse().unwrap());
    options.params.kd = field("kd").map_or_else(|| described_gain("kd"), |v| v.parse().unwrap());
    options.hold_joints = field("hold_joints").map_or_else(Vec::new, |v| {
        v.split(',')
            .filter(|j| !j.is_empty())
            .map(|j| j.parse().unwrap())
            .collect()
    });
    TrainingCollection {
        seed: field("seed").unwrap().parse().unwrap(),
        dither: field("dither").unwrap_or("0").parse().unwrap(),
        case: Case::from_toml_str(field("case_toml").unwrap(), "the manifest").unwrap(),
        options,
        recorded_loss,
    }
}

#[test]
fn shipped_weights_reach_their_recorded_validation_loss() {
    // The trainer's validation split is 10 % of the rows of the training trajectories. Here the
    // same trajectories are generated afresh (collection trajectory i depends only on the seed
    // and i, so the first 16 of the 65 are regenerated exactly) and the loss is evaluated in Rust
    // on all their rows, 90 % of which the model trained on. Tolerance: a factor 2, the spread
    // of the trainer's own epoch-to-epoch losses over its last 10 epochs (Adam at a constant
    // 1e-3 keeps moving: validation 3.3e-4 to 5.2e-4, training 2.4e-4 to 4.0e-4).
    let collection = training_collection();
    let recorded = collection.recorded_loss;
    let s = Summary::of(&loss_per_trajectory(&collection, collection.seed, 16)).unwrap();
    println!(
        "regenerated training trajectories: loss {:.3e} (recorded validation {recorded:.3e})",
        s.mean
    );
    assert!(
        s.mean < 2.0 * recorded && s.mean > 0.5 * recorded,
        "loss {:e} vs {recorded:e}",
        s.mean
    );
}

#[test]
fn shipped_weights_predict_trajectories_they_never_saw() {
    // The offline model's job is to carry the dynamics on new motions, so the loss that matters
    // is on trajectories of another collection seed. Measured with the shipped model: 0.10 ±
    // 0.02 (standardised MSE, 4 trajectories); a model trained without the acceleration dither
    // scored 0.23, and the zero predictor (the output mean) scores about 1. The bound keeps a
    // factor 2 over the measurement.
    let collection = training_collection();
    let fresh = Summary::of(&loss_per_trajectory(&collection, collection.seed + 1000, 4)).unwrap();
    println!(
        "fresh trajectories: loss {:.3e} ± {:.1e}",
        fresh.mean, fresh.std
    );
    assert!(
        fresh.mean < 0.2,
        "loss on unseen trajectories {:e}",
        fresh.mean
    );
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
