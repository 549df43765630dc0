//! `idlearn run`: one trajectory, a one-line summary, optionally its full MCAP log.

use std::path::PathBuf;

use anyhow::Context;
use clap::Args;
use idlearn_cli::harness::{ControllerKind, Harness, RunRecord};
use idlearn_cli::mcap_log::{self, RunMetadata, RunStatus};

use super::tuning::TuningArgs;
use super::{Assets, Interrupt, NamedCase, parse_controller};

/// Run one trajectory of one case under one controller and print its metrics on one line.
///
/// `--seed S --trajectory I` selects the same trajectory (and learner stream) as run I of
/// `idlearn bench --seed S`, so any benchmark run can be replayed with a full log. The MCAP log
/// (`--mcap`) holds per step the joint states, desired vs actual tool position and error, the
/// offset w and network prediction (learned variants), torque saturation, payload events and
/// the link poses (`foxglove.FrameTransforms` on `/tf`, the URDF on `/robot_description`), so
/// Foxglove's 3D panel draws the arm. It is written to `<file>.part` and renamed once finished;
/// an interrupted run still leaves a finished, readable file whose `idlearn.run_end` metadata
/// says `interrupted`.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// Case: a number (`2` is `<assets>/cases/case2.toml`), a name of a file in
    /// `<assets>/cases/`, or a path to a case `.toml` file.
    #[arg(long, value_name = "CASE")]
    case: String,
    /// Controller: backstepping, learned, frozen, scratch or offset-only.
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
    /// Weights of the learned controllers (default: `<assets>/weights/ur5_table1.safetensors`).
    #[arg(long, value_name = "FILE")]
    weights: Option<PathBuf>,
    /// Threads the learned controller's nets run on, this one included. The nets are
    /// independent, so the numbers do not change; each extra thread keeps a core busy.
    #[arg(long, default_value_t = 1, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..), value_name = "N")]
    net_threads: usize,
    #[command(flatten)]
    tuning: TuningArgs,
}

pub fn run(assets: &Assets, args: &RunArgs, interrupt: &Interrupt) -> anyhow::Result<()> {
    let case = assets.case(&args.case)?;
    let (model, urdf) = assets.model()?;
    let mut options = args.tuning.run_options();
    options.learned.net_threads = args.net_threads;
    let (harness, weights_sha256) =
        assets.harness(model, &[args.controller], args.weights.as_deref(), options)?;
    if let Some(path) = &args.mcap {
        super::output::prepare_file(path)?;
    }
    let name = &case.case.name;
    let record = harness
        .run_trajectory(
            &case.case,
            case.id,
            args.controller,
            args.seed,
            args.trajectory,
            args.mcap.is_some(),
        )
        .with_context(|| {
            format!(
                "case `{name}` ({}), controller {}, trajectory {}",
                case.path.display(),
                args.controller,
                args.trajectory
            )
        })?;
    let m = &record.metrics;
    let mut line = format!(
        "{name} {} seed {} trajectory {}: RMS tool error {:.3e} m, final {:.3e} m, max {:.3e} m, joint RMS {:.3e} rad, saturated steps {}",
        args.controller,
        args.seed,
        args.trajectory,
        m.rms_tool_error,
        m.final_tool_error,
        m.max_tool_error,
        m.rms_joint_error,
        record.saturated_steps
    );
    if let Some(path) = &args.mcap {
        let meta = run_metadata(&case, &record, &harness, weights_sha256.as_deref());
        let model = harness.model();
        let names: Vec<&str> = model.joint_names().collect();
        let limits: Vec<f64> = model.bodies().iter().map(|b| b.limits.effort).collect();
        let robot = mcap_log::Robot {
            urdf: &urdf,
            joint_names: &names,
            effort_limits: &limits,
        };
        let status =
            mcap_log::write_run_log(path, &meta, robot, &record, case.case.payload.mass, &|| {
                interrupt.is_raised()
            })
            .with_context(|| format!("writing MCAP log {}", path.display()))?;
        line.push_str(&format!(
            "; log {}{}",
            path.display(),
            if status == RunStatus::Complete {
                ""
            } else {
                " (interrupted)"
            }
        ));
    }
    println!("{line}");
    Ok(())
}

/// The `idlearn.run` metadata record of a run.
pub(super) fn run_metadata(
    case: &NamedCase,
    record: &RunRecord,
    harness: &Harness,
    weights_sha256: Option<&str>,
) -> RunMetadata {
    let options = harness.options();
    let learned = &options.learned;
    let extra = [
        ("case_description", case.case.description.clone()),
        ("case_file", case.path.display().to_string()),
        ("case_id", record.case_id.to_string()),
        ("trajectory", record.trajectory.to_string()),
        ("steps", options.steps.to_string()),
        ("duration_s", options.duration.to_string()),
        (
            "dt_s",
            (options.duration / options.steps as f64).to_string(),
        ),
        (
            "rms_tool_error_m",
            record.metrics.rms_tool_error.to_string(),
        ),
        ("kp", options.gains.kp.to_string()),
        ("kd", options.gains.kd.to_string()),
        ("offset_rate", learned.offset_rate.to_string()),
        ("learning_rate", learned.learning_rate.to_string()),
        ("window", learned.window.to_string()),
        ("draws", learned.draws.to_string()),
        ("sgd_steps", learned.sgd_steps.to_string()),
        ("net_input", learned.net_input.name().to_owned()),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_owned(), v))
    .collect();
    RunMetadata {
        case: record.case.clone(),
        controller: record.controller.name().to_owned(),
        seed: record.seed,
        weights_sha256: weights_sha256.map(str::to_owned),
        extra,
    }
}
