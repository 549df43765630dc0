//! `idlearn run`: one trajectory, a one-line summary, optionally its full MCAP log.

use std::path::PathBuf;

use clap::Args;
use harness::mcap_log::RunStatus;
use harness::{CaseSpec, ControllerKind, LogTo, RunRequest};

use super::{Interrupt, parse_controller};

/// Run one trajectory of one case under one controller and print its metrics on one line.
///
/// `--seed S --trajectory I` selects the same trajectory (and learner stream) as run I of
/// `idlearn bench --seed S`, so any benchmark run can be replayed with a full log. The MCAP log
/// (`--mcap`) holds per step the joint states, desired vs actual tool position and error, the
/// offset w and network prediction (learned variants), torque saturation, payload events and
/// the link poses (`foxglove.FrameTransforms` on `/tf`, the URDF on `/robot_description`), so
/// Foxglove's 3D panel draws the arm. It is written to `<file>.part` and renamed once finished;
/// an interrupted run still leaves a finished, readable file whose `idlearn.run_end` metadata
/// says `interrupted`, and a run the plant loses leaves the steps before the divergence, marked
/// `failed` with the error.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// Case: a number (`2` is `<assets>/cases/case2.toml`), a name of a file in
    /// `<assets>/cases/`, or a path to a case `.toml` file.
    #[arg(long, value_name = "CASE")]
    case: String,
    /// Controller: backstepping, learned, frozen, scratch, offset-only, pid, adaptive or
    /// observer.
    #[arg(long, value_parser = parse_controller, value_name = "CONTROLLER")]
    controller: ControllerKind,
    /// Master seed, as in `idlearn bench --seed`.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Trajectory index within the case, as in the benchmark.
    #[arg(long, default_value_t = 0, value_name = "I")]
    trajectory: u64,
    /// Write the full MCAP log of the run to this file.
    #[arg(long, value_name = "FILE")]
    mcap: Option<PathBuf>,
    /// Threads the learned controller's nets run on, this one included. The nets are
    /// independent, so the numbers do not change; each extra thread keeps a core busy.
    #[arg(long, default_value_t = 1, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..), value_name = "N")]
    net_threads: usize,
    #[command(flatten)]
    request: super::RequestArgs,
}

impl RunArgs {
    /// The run request of these options over `common`'s.
    pub(super) fn request(&self, common: &super::Common) -> RunRequest {
        RunRequest {
            cases: Some(vec![CaseSpec::parse(&self.case)]),
            net_threads: Some(self.net_threads),
            ..self.request.request(common)
        }
    }
}

pub fn run(request: RunRequest, args: &RunArgs, interrupt: &Interrupt) -> anyhow::Result<()> {
    let testbed = request.resolve(&[args.controller])?;
    let case = &testbed.cases()[0];
    let stop = || interrupt.is_raised();
    let log = args.mcap.as_deref().map(|path| LogTo { path, stop: &stop });
    let run = testbed.run(
        case,
        args.controller,
        args.seed,
        args.trajectory,
        false,
        log,
    )?;
    let m = &run.record.metrics;
    let mut line = format!(
        "{} {} seed {} trajectory {}: RMS tool error {:.3e} m, final {:.3e} m, max {:.3e} m, joint RMS {:.3e} rad, saturated steps {}",
        case.case.name,
        args.controller,
        args.seed,
        args.trajectory,
        m.rms_tool_error,
        m.final_tool_error,
        m.max_tool_error,
        m.rms_joint_error,
        run.record.saturated_steps
    );
    if let (Some(path), Some(status)) = (&args.mcap, &run.log_status) {
        line.push_str(&format!("; log {}", path.display()));
        if *status != RunStatus::Complete {
            line.push_str(&format!(" ({})", status.name()));
        }
    }
    println!("{line}");
    Ok(())
}
