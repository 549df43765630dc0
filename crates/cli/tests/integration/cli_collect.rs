//! `idlearn collect`: the dataset file equals the library's collection for the same options,
//! whatever the thread count, and reads back with the trainer's layout. (Tensors and metadata are
//! compared, not bytes: the safetensors crate writes the metadata map in hash order.)

#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::cli_support;

use cli_support::{run_ok, scratch_dir};
use harness::{Assets, CollectOptions, Dataset, RobotSpec, RunOptions, Testbed};

#[test]
fn collect_writes_the_library_dataset_whatever_the_threads() {
    let dir = scratch_dir("cli_collect");
    let (one, two) = (dir.join("one.safetensors"), dir.join("sub/two.safetensors"));
    for (path, threads) in [(&one, "1"), (&two, "2")] {
        let o = run_ok(&[
            "collect",
            "--trajectories",
            "3",
            "--seed",
            "5",
            "--threads",
            threads,
            "--out",
            path.to_str().unwrap(),
        ]);
        // the UR5 file's recipe: every 3rd step of a 60-step window of each trajectory
        assert!(String::from_utf8_lossy(&o.stdout).contains("60 samples"));
    }
    assert_eq!(
        Dataset::read(&one).unwrap(),
        Dataset::read(&two).unwrap(),
        "thread count changed the dataset"
    );

    let assets = Assets::locate(None).unwrap();
    let robot = assets.robot(&RobotSpec::default()).unwrap();
    let recipe = robot.file.collect.clone();
    assert_eq!(
        (recipe.stride, recipe.dither, recipe.window),
        (3, 2.0, Some(60))
    );
    let paper = CollectOptions::paper(&assets, &robot, 5).unwrap();
    let setup = Testbed::new(assets.clone(), robot, RunOptions::default(), &[], None).unwrap();
    let expected = setup
        .collect(&CollectOptions {
            trajectories: 3,
            stride: recipe.stride,
            dither: recipe.dither,
            window: recipe.window,
            feedback: recipe.feedback,
            ..paper
        })
        .unwrap();
    let got = Dataset::read(&one).unwrap();
    assert_eq!(got.len(), 3 * 20);
    assert_eq!(got, expected);
    assert_eq!(got.metadata["seed"], "5");
    assert_eq!(got.metadata["robot"], "ur5");
    assert_eq!(got.metadata["net_joints"], "0,1,2,3,4");
    assert!(!dir.join("one.safetensors.tmp").exists());
}
