//! The subcommands of `idlearn`: argument parsing, progress, signals and output files over the
//! harness library, which does the work.

mod bench;
mod calibrate;
mod collect;
mod interrupt;
mod run;

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};
use harness::{Assets, ControllerKind};

pub use interrupt::Interrupt;

/// Learned inverse dynamics for a UR5: the paper's Table III benchmark, single runs with MCAP
/// logs, and the data collection for offline training.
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
    /// Folder with `ur5/ur5.urdf`, `cases/*.toml` and `weights/` (default: the repository's
    /// `assets/`, found from where idlearn was built, or the copies built into idlearn).
    #[arg(long, global = true, value_name = "DIR")]
    assets: Option<PathBuf>,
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
    match cli.command {
        Command::Bench(args) => bench::bench(assets, &args, interrupt),
        Command::Run(args) => run::run(assets, &args, interrupt),
        Command::Collect(args) => collect::collect(assets, &args, interrupt),
        Command::Calibrate(args) => calibrate::calibrate(assets, &args),
    }
}

/// What the trajectories of `bench`, `run` and `collect` hold still.
#[derive(Debug, Clone, Args)]
struct TrajectoryArgs {
    /// Joints (0-based, comma-separated) the trajectories hold at their start angle, or
    /// `none`; wrist 3 by default, as in the paper.
    #[arg(long, value_name = "JOINTS", default_value = "5", value_parser = parse_joints)]
    hold_joints: HeldJoints,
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
    /// `options` holding these joints.
    fn apply(&self, mut options: harness::RunOptions) -> harness::RunOptions {
        options.hold_joints = self.hold_joints.0.clone();
        options
    }
}

/// clap value parser for controller names.
fn parse_controller(s: &str) -> Result<ControllerKind, String> {
    s.parse::<ControllerKind>().map_err(|e| e.to_string())
}
