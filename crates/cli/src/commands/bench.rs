//! `idlearn bench`: the Table III benchmark.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use anyhow::Context;
use clap::Args;
use idlearn_cli::harness::{ControllerKind, Harness, HarnessError};
use idlearn_cli::mcap_log::{self, RunStatus};
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use sim::SimError;

use super::table::{self, Report, RunRow};
use super::tuning::TuningArgs;
use super::{Assets, Interrupt, NamedCase, output, parse_controller};

/// Run the Table III benchmark: every case × trajectory × controller, printed as a table beside
/// the paper's figures and written to `--out`.
///
/// Each trajectory of a case is the same for every controller. Runs execute in parallel and
/// the results are bit-identical whatever `--threads` is. Files written to `--out` (each
/// atomically: a crash never leaves a partial file under its final name): `runs.csv` and
/// `runs.json` (one entry per run), `summary.json` (statistics per case and controller) and
/// `table3.md`. On Ctrl-C the runs in flight finish, the results so far are written (marked
/// `interrupted`) and idlearn exits with code 130 (143 for SIGTERM).
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Cases, comma-separated: numbers (`2` is `<assets>/cases/case2.toml`), names of files in
    /// `<assets>/cases/`, or paths to case `.toml` files.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "1,2,3,4,5",
        value_name = "CASES"
    )]
    cases: Vec<String>,
    /// Trajectories per case (the paper: 50).
    #[arg(long, default_value_t = 50, value_parser = clap::value_parser!(u64).range(1..), value_name = "N")]
    trajectories: u64,
    /// Master seed; every trajectory's and every learner's random stream derives from it.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Controllers, comma-separated: backstepping (paper eq. 14), learned (eqs. 7-13), and the
    /// ablations frozen (offline model, no online update), scratch (online learning from
    /// f = 0), offset-only (the offset w alone).
    #[arg(long, value_delimiter = ',', default_value = "backstepping,learned", value_parser = parse_controller, value_name = "CONTROLLERS")]
    controllers: Vec<ControllerKind>,
    /// Worker threads (0: one per core).
    #[arg(long, default_value_t = 0, value_name = "N")]
    threads: usize,
    /// Folder for the result files (created if missing).
    #[arg(long, default_value = "results", value_name = "DIR")]
    out: PathBuf,
    /// Also write a full MCAP log of every run to this folder, as
    /// `<case>-<controller>-<trajectory>.mcap` (500 files of about 1.5 MB for the default benchmark).
    #[arg(long, value_name = "DIR")]
    mcap: Option<PathBuf>,
    /// Weights of the learned controllers (default: `<assets>/weights/ur5_table1.safetensors`).
    #[arg(long, value_name = "FILE")]
    weights: Option<PathBuf>,
    #[command(flatten)]
    tuning: TuningArgs,
}

/// One run to do: indices into the case and controller lists, and the trajectory.
#[derive(Debug, Clone, Copy)]
struct Task {
    case: usize,
    kind: ControllerKind,
    trajectory: u64,
}

pub fn bench(assets: &Assets, args: &BenchArgs, interrupt: &Interrupt) -> anyhow::Result<()> {
    let cases = dedup(
        args.cases
            .iter()
            .map(|spec| assets.case(spec))
            .collect::<anyhow::Result<Vec<NamedCase>>>()?,
        |c| c.case.name.clone(),
    );
    let kinds = dedup(args.controllers.clone(), |k| *k);
    let (model, urdf) = assets.model()?;
    let (harness, weights_sha256) = assets.harness(
        model,
        &kinds,
        args.weights.as_deref(),
        args.tuning.run_options(),
    )?;
    // fail on an unusable output folder before hours of work, not after
    output::prepare_dir(&args.out)?;
    if let Some(dir) = &args.mcap {
        output::prepare_dir(dir)?;
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.threads)
        .build()
        .context("starting the worker threads")?;

    let tasks: Vec<Task> = (0..cases.len())
        .flat_map(|case| {
            kinds.iter().flat_map(move |&kind| {
                (0..args.trajectories).map(move |trajectory| Task {
                    case,
                    kind,
                    trajectory,
                })
            })
        })
        .collect();
    let progress = Progress::new(tasks.len() as u64);
    let logs = args.mcap.as_deref().map(|dir| LogContext {
        dir,
        urdf: &urdf,
        harness: &harness,
        weights_sha256: weights_sha256.as_deref(),
    });
    let failed = AtomicBool::new(false);
    let outcomes: Vec<Option<anyhow::Result<RunRow>>> = pool.install(|| {
        tasks
            .par_iter()
            .map(|task| {
                if interrupt.is_raised() || failed.load(Ordering::Relaxed) {
                    return None;
                }
                let result = run_task(
                    &harness,
                    &cases[task.case],
                    *task,
                    args.seed,
                    logs.as_ref(),
                    interrupt,
                );
                if result.is_err() {
                    failed.store(true, Ordering::Relaxed);
                }
                progress.inc();
                Some(result)
            })
            .collect()
    });
    progress.finish();

    // the first error in benchmark order, so the message does not depend on scheduling
    let mut rows = Vec::with_capacity(outcomes.len());
    for outcome in outcomes.into_iter().flatten() {
        rows.push(outcome?);
    }
    let report = Report {
        status: if rows.len() == tasks.len() {
            "complete"
        } else {
            "interrupted"
        },
        runs_planned: tasks.len(),
        runs_completed: rows.len(),
        seed: args.seed,
        trajectories: args.trajectories,
        idlearn_version: env!("CARGO_PKG_VERSION"),
        weights_sha256,
        parameters: args.tuning.clone(),
        statistic: "per trajectory: RMS over time of |p_desired - p_actual| at the tool (m); per case: mean, sample std and variance (n - 1)",
        cases: cases
            .iter()
            .map(|c| table::case_report(&c.case.name, &c.case.description, &kinds, &rows))
            .collect(),
    };
    for r in rows.iter().filter(|r| r.status != "ok") {
        eprintln!(
            "warning: {} {} trajectory {} diverged: {}",
            r.case,
            r.controller,
            r.trajectory,
            r.error.as_deref().unwrap_or("")
        );
    }
    write_results(&args.out, &rows, &report)?;
    print!("{}", table::render_text(&report));
    println!("results written to {}", args.out.display());
    Ok(())
}

/// What every run's MCAP log needs.
struct LogContext<'a> {
    dir: &'a Path,
    urdf: &'a str,
    harness: &'a Harness,
    weights_sha256: Option<&'a str>,
}

fn run_task(
    harness: &Harness,
    case: &NamedCase,
    task: Task,
    seed: u64,
    logs: Option<&LogContext<'_>>,
    interrupt: &Interrupt,
) -> anyhow::Result<RunRow> {
    let name = &case.case.name;
    let record = match harness.run_trajectory(
        &case.case,
        case.id,
        task.kind,
        seed,
        task.trajectory,
        logs.is_some(),
    ) {
        Ok(record) => record,
        // a controller that loses the arm is a result of the benchmark, not a failure of it
        Err(e @ HarnessError::Sim(SimError::Diverged { .. } | SimError::NonFinite { .. })) => {
            let message = e.to_string();
            return Ok(RunRow::diverged(
                name,
                case.id,
                task.kind,
                task.trajectory,
                seed,
                message,
            ));
        }
        Err(e) => {
            return Err(anyhow::Error::new(e).context(format!(
                "case `{name}` ({}), controller {}, trajectory {}",
                case.path.display(),
                task.kind,
                task.trajectory
            )));
        }
    };
    if let Some(ctx) = logs {
        let path = ctx
            .dir
            .join(format!("{name}-{}-{:03}.mcap", task.kind, task.trajectory));
        let meta = super::run::run_metadata(case, &record, ctx.harness, ctx.weights_sha256);
        let model = ctx.harness.model();
        let names: Vec<&str> = model.joint_names().collect();
        let limits: Vec<f64> = model.bodies().iter().map(|b| b.limits.effort).collect();
        let robot = mcap_log::Robot {
            urdf: ctx.urdf,
            joint_names: &names,
            effort_limits: &limits,
        };
        let status = mcap_log::write_run_log(
            &path,
            &meta,
            robot,
            &record,
            case.case.payload.mass,
            &|| interrupt.is_raised(),
        )
        .with_context(|| format!("writing MCAP log {}", path.display()))?;
        debug_assert!(status == RunStatus::Complete || interrupt.is_raised());
    }
    Ok(RunRow::of(&record))
}

fn write_results(dir: &Path, rows: &[RunRow], report: &Report) -> anyhow::Result<()> {
    output::write_atomic(&dir.join("runs.csv"), table::runs_csv(rows).as_bytes())?;
    output::write_atomic(&dir.join("runs.json"), &output::pretty_json(&rows)?)?;
    output::write_atomic(&dir.join("summary.json"), &output::pretty_json(report)?)?;
    output::write_atomic(
        &dir.join("table3.md"),
        table::render_markdown(report).as_bytes(),
    )?;
    Ok(())
}

/// Keeps the first of each key, in order.
fn dedup<T, K: PartialEq>(items: Vec<T>, key: impl Fn(&T) -> K) -> Vec<T> {
    let mut out: Vec<T> = Vec::with_capacity(items.len());
    for item in items {
        if !out.iter().any(|o| key(o) == key(&item)) {
            out.push(item);
        }
    }
    out
}

/// A progress bar on a terminal, a plain line every 5 % otherwise.
struct Progress {
    bar: Option<ProgressBar>,
    done: AtomicUsize,
    total: u64,
}

impl Progress {
    fn new(total: u64) -> Progress {
        let bar = std::io::stderr().is_terminal().then(|| {
            let bar = ProgressBar::new(total);
            if let Ok(style) = ProgressStyle::with_template(
                "{elapsed_precise} [{bar:40}] {pos}/{len} runs, eta {eta}",
            ) {
                bar.set_style(style.progress_chars("=> "));
            }
            bar
        });
        Progress {
            bar,
            done: AtomicUsize::new(0),
            total,
        }
    }

    fn inc(&self) {
        let done = self.done.fetch_add(1, Ordering::Relaxed) as u64 + 1;
        match &self.bar {
            Some(bar) => bar.inc(1),
            None => {
                let every = (self.total / 20).max(1);
                if done.is_multiple_of(every) || done == self.total {
                    eprintln!("bench: {done}/{} runs", self.total);
                }
            }
        }
    }

    fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}
