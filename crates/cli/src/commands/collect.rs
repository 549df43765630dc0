//! `idlearn collect`: the paper's data collection (§IV-B), the dataset `python -m
//! idlearn.training` trains on.

use std::path::PathBuf;

use anyhow::{Context, bail};
use clap::Args;
use harness::{
    Assets, CaseSpec, CollectOptions, ControllerKind, ControllerParams, Robot, Testbed, output,
};

use super::Interrupt;

/// Collect training data as the paper does: backstepping on the nominal analytic model tracks
/// random quintics and every control step records (q, qd, measured qdd) → applied tau.
///
/// The defaults are the robot file's `[collect]` recipe, the one its shipped weights were
/// trained on (the UR5's: 5000 windows of 60 steps, every 3rd step, dither 2: 100,000 samples;
/// the paper's own is `--trajectories 65 --stride 1 --dither 0 --window 1540 --feedback none`,
/// whole trajectories, also "nearly 100,000"). The output
/// is one safetensors file with float64 tensors q, qd, qdd, tau of shape [N, nq] and metadata
/// (seed, robot, its net joints, case, controller, ...); it is deterministic in --seed whatever
/// --threads is, and written atomically.
#[derive(Debug, Args)]
pub struct CollectArgs {
    /// Output file.
    #[arg(long, default_value = "data/dataset.safetensors", value_name = "FILE")]
    out: PathBuf,
    /// Master seed of the trajectories.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Number of trajectories [default: the robot file's].
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..), value_name = "N")]
    trajectories: Option<u64>,
    /// Operating conditions to collect under (a case number, name or `.toml` path); the paper
    /// collects under case 1's (0.2 kg known, no friction or damping).
    #[arg(long, default_value = "1", value_name = "CASE")]
    case: String,
    /// Standard deviation of a seeded acceleration dither added to the commanded torque
    /// (rad/s², scaled by the nominal inertia of each joint); 0 is the paper's collection
    /// [default: the robot file's].
    #[arg(long, value_name = "RAD_PER_S2")]
    dither: Option<f64>,
    /// Backstepping's `Kp` (1/s) while collecting [default: the robot's, 21.1 unless its file
    /// says otherwise].
    #[arg(long, value_name = "GAIN")]
    kp: Option<f64>,
    /// Backstepping's `Kd` (1/s) while collecting [default: the robot's, as `--kp`].
    #[arg(long, value_name = "GAIN")]
    kd: Option<f64>,
    /// Keep every N-th control step of each trajectory (1: every step, the paper's); spends the
    /// same samples on more trajectories [default: the robot file's].
    #[arg(long, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..), value_name = "N")]
    stride: Option<usize>,
    /// Simulate only N consecutive steps of each trajectory, from a seeded random step of its
    /// quintic, the arm started on the desired state there: the same samples from more paths
    /// for fewer simulated steps (N of the trajectory's 1540: whole trajectories, the paper's)
    /// [default: the robot file's].
    #[arg(long, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..), value_name = "N")]
    window: Option<usize>,
    /// The torque that drives the arm along each quintic: `backstepping` (paper eq. 14, its
    /// feedback keeping the arm on the quintic) or `none`, the paper's: the nominal inverse
    /// dynamics at the measured state and the desired acceleration [default: the robot
    /// file's].
    #[arg(long, value_parser = ["backstepping", "none"], value_name = "FEEDBACK")]
    feedback: Option<String>,
    /// Worker threads (0: one per core).
    #[arg(long, default_value_t = 0, value_name = "N")]
    threads: usize,
    #[command(flatten)]
    paths: super::TrajectoryArgs,
}

pub fn collect(
    assets: Assets,
    robot: Robot,
    args: &CollectArgs,
    interrupt: &Interrupt,
) -> anyhow::Result<()> {
    let case = assets.case_on(&CaseSpec::parse(&args.case), &robot)?;
    let recipe = robot.file.collect.clone();
    let base = robot.params();
    let options = args.paths.apply(robot.run_options(ControllerParams {
        kp: args.kp.unwrap_or(base.kp),
        kd: args.kd.unwrap_or(base.kd),
        ..base.clone()
    }));
    let setup = Testbed::new(
        assets,
        robot,
        options,
        &[ControllerKind::Backstepping],
        None,
    )?;
    output::prepare_file(&args.out)?;
    let trajectories = match args.trajectories {
        Some(n) => usize::try_from(n).context("--trajectories is too large")?,
        None => recipe.trajectories,
    };
    let options = CollectOptions {
        seed: args.seed,
        trajectories,
        case: case.case.clone(),
        dither: args.dither.unwrap_or(recipe.dither),
        stride: args.stride.unwrap_or(recipe.stride),
        window: args.window.or(recipe.window),
        feedback: match &args.feedback {
            Some(name) => name.parse()?,
            None => recipe.feedback,
        },
        threads: args.threads,
    };
    eprintln!(
        "collect: {} trajectories of the {} under {} ...",
        trajectories,
        setup.robot().name(),
        case.case.name
    );
    let dataset = setup.collect(&options).with_context(|| {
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
