//! `idlearn bench`: the Table III benchmark.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};

use clap::Args;
use harness::bench::{Bench, BenchPlan, Execution};
use harness::{CaseSpec, ControllerKind, RunRequest, output};
use indicatif::{ProgressBar, ProgressStyle};

use super::{Interrupt, parse_controller};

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
    /// `<assets>/cases/`, or paths to case `.toml` files [default: the preset's, or 1,2,3,4,5,
    /// Table II].
    #[arg(long, value_delimiter = ',', value_name = "CASES")]
    cases: Option<Vec<String>>,
    /// Trajectories per case (the paper: 50).
    #[arg(long, default_value_t = BenchPlan::default().trajectories, value_parser = clap::value_parser!(u64).range(1..), value_name = "N")]
    trajectories: u64,
    /// Master seed; every trajectory's and every learner's random stream derives from it.
    #[arg(long, default_value_t = BenchPlan::default().seed)]
    seed: u64,
    /// Controllers, comma-separated: backstepping (paper eq. 14), learned (eqs. 7-13), and the
    /// ablations frozen (offline model, no online update), scratch (online learning from
    /// f = 0), offset-only (the offset w alone), and the model-based baselines pid (computed
    /// torque + PID), adaptive (Slotine-Li) and observer (momentum observer)
    /// [default: backstepping,learned].
    #[arg(long, value_delimiter = ',', value_parser = parse_controller, value_name = "CONTROLLERS")]
    controllers: Option<Vec<ControllerKind>>,
    /// Worker threads (0: one per core).
    #[arg(long, default_value_t = 0, value_name = "N")]
    threads: usize,
    /// Folder for the result files (created if missing).
    #[arg(long, default_value = "results", value_name = "DIR")]
    out: PathBuf,
    /// Also write a full MCAP log of every run to this folder, as
    /// `<case>-<controller>-<trajectory>.mcap` (500 files of about 1.5 MB for the default
    /// benchmark); a diverged run's log holds the steps before the divergence, marked `failed`.
    #[arg(long, value_name = "DIR")]
    mcap: Option<PathBuf>,
    #[command(flatten)]
    request: super::RequestArgs,
}

impl BenchArgs {
    /// The run request of these options over `common`'s.
    pub(super) fn request(&self, common: &super::Common) -> RunRequest {
        RunRequest {
            cases: self
                .cases
                .as_ref()
                .map(|specs| specs.iter().map(|s| CaseSpec::parse(s)).collect()),
            ..self.request.request(common)
        }
    }
}

pub fn bench(request: RunRequest, args: &BenchArgs, interrupt: &Interrupt) -> anyhow::Result<()> {
    let plan = BenchPlan {
        controllers: args
            .controllers
            .clone()
            .unwrap_or(BenchPlan::default().controllers),
        trajectories: args.trajectories,
        seed: args.seed,
    };
    let bench = Bench::new(&request, plan)?;
    // fail on an unusable output folder before hours of work, not after
    output::prepare_dir(&args.out)?;
    let progress = Progress::new(bench.runs() as u64);
    let report = bench.run(&Execution {
        threads: args.threads,
        mcap_dir: args.mcap.as_deref(),
        stop: &|| interrupt.is_raised(),
        progress: &|| progress.inc(),
        part: None,
    });
    progress.finish();
    let report = report?;
    for (r, what) in report.diverged().map(|r| (r, "diverged")).chain(
        report
            .protective_stops()
            .map(|r| (r, "ended in a protective stop")),
    ) {
        eprintln!(
            "warning: {} {} trajectory {} {what}: {}",
            r.case,
            r.controller,
            r.trajectory,
            r.error.as_deref().unwrap_or("")
        );
    }
    report.write(&args.out)?;
    print!("{}", report.text());
    println!("results written to {}", args.out.display());
    Ok(())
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
