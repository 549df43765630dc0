//! The subcommands of `idlearn`: argument parsing, progress, signals and output files over the
//! harness library, which does the work.

mod bench;
mod calibrate;
mod collect;
mod interrupt;
mod params;
mod run;

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};
use harness::{Assets, ControllerKind, RobotSpec};

pub use interrupt::Interrupt;

/// Learned inverse dynamics for a UR5 (or any serial arm from its URDF, `--robot`): the paper's
/// Table III benchmark, single runs with MCAP logs, and the data collection for offline
/// training.
///
/// Start with `idlearn bench` (from the repository: `cargo run --release -p idlearn-cli --
/// bench`): five cases × 50 trajectories × {backstepping, learned}, printed as Table III and
/// written to `results/`.
#[derive(Debug, Parser)]
#[command(name = "idlearn", version, propagate_version = true)]
pub struct Cli {
    #[command(flatten)]
    common: Common,
    #[command(subcommand)]
    command: Command,
}

/// Options every command takes.
#[derive(Debug, Args)]
struct Common {
    /// Folder with `robots/*.toml` (with the URDFs and weights they name) and `cases/*.toml`
    /// (default: the repository's `assets/`, found from where idlearn was built, or the UR5's
    /// copies built into idlearn).
    #[arg(long, global = true, value_name = "DIR")]
    assets: Option<PathBuf>,
    /// The robot: a name (`ur10` is `<assets>/robots/ur10.toml`) or a robot file's path; it
    /// names the URDF, the tool frame, the joints with nets, the trajectories and the shipped
    /// weights.
    #[arg(long, global = true, default_value = harness::DEFAULT_ROBOT, value_name = "NAME|FILE")]
    robot: String,
}

#[derive(Debug, Subcommand)]
enum Command {
    Bench(bench::BenchArgs),
    Run(run::RunArgs),
    Collect(collect::CollectArgs),
    Calibrate(calibrate::CalibrateArgs),
}

/// Runs the chosen command.
pub fn dispatch(cli: Cli, interrupt: &Interrupt) -> anyhow::Result<()> {
    let assets = Assets::locate(cli.common.assets.as_deref())?;
    let robot = assets.robot(&RobotSpec::parse(&cli.common.robot))?;
    match cli.command {
        Command::Bench(args) => {
            let realism = args.realism.resolve(&assets)?;
            let preset = args
                .preset
                .as_deref()
                .map(|p| assets.preset(p))
                .transpose()?;
            let base = match &preset {
                Some(preset) => {
                    preset.check_robot(&robot)?;
                    preset.params_over(robot.params())?
                }
                None => robot.params().clone(),
            };
            let params = args.params.resolve(&realism.params_over(&base)?)?;
            bench::bench(assets, robot, &args, params, realism, preset, interrupt)
        }
        Command::Run(args) => {
            let realism = args.realism.resolve(&assets)?;
            let params = args.params.resolve(&realism.params_over(robot.params())?)?;
            run::run(assets, robot, &args, params, realism, interrupt)
        }
        Command::Collect(args) => collect::collect(assets, robot, &args, interrupt),
        Command::Calibrate(args) => calibrate::calibrate(assets, &robot, &args),
    }
}

/// What the trajectories of `bench`, `run` and `collect` hold still.
#[derive(Debug, Clone, Args)]
struct TrajectoryArgs {
    /// Joints (0-based, comma-separated) the trajectories hold at their start angle, or
    /// `none` [default: the robot file's; the UR5's wrist 3, as in the paper].
    #[arg(long, value_name = "JOINTS", value_parser = parse_joints)]
    hold_joints: Option<HeldJoints>,
}

/// A parsed `--hold-joints` list.
#[derive(Debug, Clone)]
struct HeldJoints(Vec<usize>);

fn parse_joints(s: &str) -> Result<HeldJoints, String> {
    if s == "none" {
        return Ok(HeldJoints(Vec::new()));
    }
    s.split(',')
        .map(|j| {
            j.trim()
                .parse::<usize>()
                .map_err(|_| format!("`{j}` is not a joint index (0, 1, ...)"))
        })
        .collect::<Result<_, _>>()
        .map(HeldJoints)
}

impl TrajectoryArgs {
    /// `options` holding these joints, if given.
    fn apply(&self, mut options: harness::RunOptions) -> harness::RunOptions {
        if let Some(HeldJoints(joints)) = &self.hold_joints {
            options.hold_joints = joints.clone();
        }
        options
    }
}

/// The arm `bench` and `run` meet.
#[derive(Debug, Clone, Args)]
struct RealismArgs {
    /// The arm as it is built and sensed: a realism profile's name (`ur5` is
    /// `<assets>/realism/ur5.toml`: a plant off the controllers' model, encoders, delayed
    /// drives) or a profile's path, either followed by `:plant`, `:sensors` or `:actuators`
    /// for that effect alone; `ideal` is the plant the controllers model, read and driven
    /// exactly. A profile's controller parameters come under --params and the flags
    /// [default: ideal].
    #[arg(long, value_name = "NAME|FILE[:EFFECT]")]
    realism: Option<String>,
}

impl RealismArgs {
    /// The profile named, or the ideal arm.
    fn resolve(&self, assets: &Assets) -> Result<harness::Realism, harness::HarnessError> {
        match &self.realism {
            Some(spec) => assets.realism(spec),
            None => Ok(harness::Realism::ideal()),
        }
    }
}

/// clap value parser for controller names.
fn parse_controller(s: &str) -> Result<ControllerKind, String> {
    s.parse::<ControllerKind>().map_err(|e| e.to_string())
}
