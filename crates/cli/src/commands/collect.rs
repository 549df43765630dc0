//! `idlearn collect`: the paper's data collection (§IV-B), the dataset `python -m
//! idlearn.training` trains on.

use std::path::PathBuf;

use anyhow::{Context, bail};
use clap::Args;
use harness::{CaseSpec, CollectRequest, ControllerKind, RunRequest, output};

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

impl CollectArgs {
    /// The run request of these options over `common`'s: the case, the held joints and the
    /// collecting backstepping's gains.
    pub(super) fn request(&self, common: &super::Common) -> RunRequest {
        let gains = [("kp", self.kp), ("kd", self.kd)];
        RunRequest {
            cases: Some(vec![CaseSpec::parse(&self.case)]),
            hold_joints: self.paths.joints(),
            trajectory_family: self.paths.trajectory_family,
            params: gains
                .into_iter()
                .filter_map(|(name, value)| Some((name.to_owned(), toml::Value::Float(value?))))
                .collect(),
            ..common.request()
        }
    }
}

pub fn collect(
    request: RunRequest,
    args: &CollectArgs,
    interrupt: &Interrupt,
) -> anyhow::Result<()> {
    let testbed = request.resolve(&[ControllerKind::Backstepping])?;
    let case = &testbed.cases()[0];
    let options = testbed.collect_options(&CollectRequest {
        seed: args.seed,
        trajectories: args
            .trajectories
            .map(usize::try_from)
            .transpose()
            .context("--trajectories is too large")?,
        dither: args.dither,
        stride: args.stride,
        window: args.window,
        feedback: args.feedback.as_deref().map(str::parse).transpose()?,
        threads: args.threads,
        ..CollectRequest::default()
    })?;
    output::prepare_file(&args.out)?;
    eprintln!(
        "collect: {} trajectories of the {} under {} ...",
        options.trajectories,
        testbed.robot().name(),
        case.case.name
    );
    let dataset = testbed.collect(&options).with_context(|| {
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
