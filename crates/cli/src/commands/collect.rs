//! `idlearn collect`: the paper's data collection (§IV-B), the dataset `python -m
//! idlearn.training` trains on.

use std::path::PathBuf;

use anyhow::{Context, bail};
use clap::Args;
use harness::{
    Assets, CaseSpec, CollectOptions, ControllerKind, ControllerParams, RunOptions, Setup, output,
};

use super::Interrupt;

/// Collect training data as the paper does: backstepping on the nominal analytic model tracks
/// random quintics and every control step records (q, qd, measured qdd) → applied tau.
///
/// The default, 65 trajectories × 1540 steps, gives 100,100 samples (the paper: "nearly
/// 100,000"). The output is one safetensors file with float64 tensors q, qd, qdd, tau of shape
/// [N, 6] and metadata (seed, case, controller, ...); it is deterministic in --seed whatever
/// --threads is, and written atomically.
#[derive(Debug, Args)]
pub struct CollectArgs {
    /// Output file.
    #[arg(long, default_value = "data/dataset.safetensors", value_name = "FILE")]
    out: PathBuf,
    /// Master seed of the trajectories.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Number of trajectories.
    #[arg(long, default_value_t = 65, value_parser = clap::value_parser!(u64).range(1..), value_name = "N")]
    trajectories: u64,
    /// Operating conditions to collect under (a case number, name or `.toml` path); the paper
    /// collects under case 1's (0.2 kg known, no friction or damping).
    #[arg(long, default_value = "1", value_name = "CASE")]
    case: String,
    /// Standard deviation of a seeded acceleration dither added to the commanded torque
    /// (rad/s², scaled by the nominal inertia of each joint); 0 is the paper's collection.
    #[arg(long, default_value_t = 0.0, value_name = "RAD_PER_S2")]
    dither: f64,
    /// Backstepping's `Kp` (1/s) while collecting.
    #[arg(long, default_value_t = ControllerParams::default().kp, value_name = "GAIN")]
    kp: f64,
    /// Backstepping's `Kd` (1/s) while collecting.
    #[arg(long, default_value_t = ControllerParams::default().kd, value_name = "GAIN")]
    kd: f64,
    /// Keep every N-th control step of each trajectory (1: every step, the paper's); spends the
    /// same samples on more trajectories.
    #[arg(long, default_value_t = 1, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..), value_name = "N")]
    stride: usize,
    /// Worker threads (0: one per core).
    #[arg(long, default_value_t = 0, value_name = "N")]
    threads: usize,
    #[command(flatten)]
    paths: super::TrajectoryArgs,
}

pub fn collect(assets: Assets, args: &CollectArgs, interrupt: &Interrupt) -> anyhow::Result<()> {
    let case = assets.case(&CaseSpec::parse(&args.case))?;
    let mut options = args.paths.apply(RunOptions::default());
    options.params.kp = args.kp;
    options.params.kd = args.kd;
    let setup = Setup::new(assets, options, &[ControllerKind::Backstepping], None)?;
    output::prepare_file(&args.out)?;
    let options = CollectOptions {
        seed: args.seed,
        trajectories: usize::try_from(args.trajectories).context("--trajectories is too large")?,
        case: case.case.clone(),
        dither: args.dither,
        stride: args.stride,
        threads: args.threads,
    };
    eprintln!(
        "collect: {} trajectories under {} ...",
        args.trajectories, case.case.name
    );
    let dataset = setup.harness().collect(&options).with_context(|| {
        format!(
            "collecting under case `{}` ({})",
            case.case.name, case.origin
        )
    })?;
    // a partial dataset would train a different model, so an interrupt writes nothing
    if interrupt.is_raised() {
        bail!("interrupted before the dataset was complete; nothing written");
    }
    output::write_atomic(&args.out, &dataset.to_safetensors()?)?;
    println!(
        "{} samples written to {}",
        dataset.len(),
        args.out.display()
    );
    Ok(())
}
