//! The subcommands of `idlearn` and what they share: where the assets are, how cases and
//! controllers are named on the command line, and how the harness is built.

mod bench;
mod collect;
mod interrupt;
mod output;
mod run;
mod table;
mod tuning;

use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use clap::{Args, Parser, Subcommand};
use controllers::Case;
use idlearn_cli::harness::{self, ControllerKind, Harness, RunOptions};
use sha2::{Digest, Sha256};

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
    /// `assets/`, found from where idlearn was built).
    #[arg(long, global = true, value_name = "DIR")]
    assets: Option<PathBuf>,
}

#[derive(Debug, Subcommand)]
enum Command {
    Bench(bench::BenchArgs),
    Run(run::RunArgs),
    Collect(collect::CollectArgs),
}

/// Runs the chosen command.
pub fn dispatch(cli: Cli, interrupt: &Interrupt) -> anyhow::Result<()> {
    let assets = Assets::new(cli.common.assets)?;
    match cli.command {
        Command::Bench(args) => bench::bench(&assets, &args, interrupt),
        Command::Run(args) => run::run(&assets, &args, interrupt),
        Command::Collect(args) => collect::collect(&assets, &args, interrupt),
    }
}

/// Paths inside the assets folder.
#[derive(Debug, Clone)]
struct Assets {
    root: PathBuf,
}

impl Assets {
    fn new(root: Option<PathBuf>) -> anyhow::Result<Assets> {
        let root = root.unwrap_or_else(harness::assets_dir);
        if !root.is_dir() {
            bail!(
                "assets folder {} does not exist (pass --assets DIR: the folder with ur5/, cases/ and weights/)",
                root.display()
            );
        }
        // a clean absolute path for messages and log metadata (`.../assets`, not `.../cli/../../assets`)
        let root = root
            .canonicalize()
            .with_context(|| format!("resolving assets folder {}", root.display()))?;
        Ok(Assets { root })
    }

    fn urdf(&self) -> PathBuf {
        self.root.join("ur5/ur5.urdf")
    }

    fn cases_dir(&self) -> PathBuf {
        self.root.join("cases")
    }

    fn default_weights(&self) -> PathBuf {
        self.root.join("weights/ur5_table1.safetensors")
    }

    /// The model (from the URDF) and the URDF text, for the MCAP logs.
    fn model(&self) -> anyhow::Result<(dynamics::Model, String)> {
        let path = self.urdf();
        let text = std::fs::read_to_string(&path)
            .with_context(|| format!("reading URDF {}", path.display()))?;
        let model = dynamics::Model::from_urdf_str(&text, harness::TOOL_FRAME)
            .with_context(|| format!("building the UR5 model from {}", path.display()))?;
        Ok((model, text))
    }

    /// A case named on the command line: a number `N` or a name (the file
    /// `<assets>/cases/<name>.toml`, `N` meaning `caseN`), or a path to a `.toml` file.
    fn case(&self, spec: &str) -> anyhow::Result<NamedCase> {
        let path = if spec.ends_with(".toml") {
            PathBuf::from(spec)
        } else if spec.chars().all(|c| c.is_ascii_digit()) && !spec.is_empty() {
            self.cases_dir().join(format!("case{spec}.toml"))
        } else {
            self.cases_dir().join(format!("{spec}.toml"))
        };
        if !path.is_file() {
            bail!(
                "unknown case `{spec}`: no file {} (available: {})",
                path.display(),
                self.available_cases()
            );
        }
        let case = Case::from_file(&path)
            .with_context(|| format!("loading case `{spec}` from {}", path.display()))?;
        Ok(NamedCase {
            id: harness::case_id(&case.name),
            case,
            path,
        })
    }

    fn available_cases(&self) -> String {
        let mut names: Vec<String> = std::fs::read_dir(self.cases_dir())
            .map(|dir| {
                dir.filter_map(Result::ok)
                    .filter_map(|e| {
                        let p = e.path();
                        if p.extension()? != "toml" {
                            return None;
                        }
                        Some(p.file_stem()?.to_string_lossy().into_owned())
                    })
                    .collect()
            })
            .unwrap_or_default();
        names.sort();
        if names.is_empty() {
            "none".to_owned()
        } else {
            names.join(", ")
        }
    }

    /// The harness on the assets' UR5, with the network bank from `weights` (or the shipped one)
    /// when any of `kinds` needs it; returns it with the weights' SHA-256.
    fn harness(
        &self,
        model: dynamics::Model,
        kinds: &[ControllerKind],
        weights: Option<&Path>,
        options: RunOptions,
    ) -> anyhow::Result<(Harness, Option<String>)> {
        let harness = Harness::new(model, options).context("setting up the closed loop")?;
        if !kinds.iter().any(|k| k.needs_bank()) {
            return Ok((harness, None));
        }
        let path = weights.map_or_else(|| self.default_weights(), Path::to_owned);
        let bytes =
            std::fs::read(&path).with_context(|| format!("reading weights {}", path.display()))?;
        let sha = format!("{:x}", Sha256::digest(&bytes));
        let harness = harness
            .with_bank_file(&path)
            .with_context(|| format!("loading weights {}", path.display()))?;
        Ok((harness, Some(sha)))
    }
}

/// A case with the seed id of its trajectories and the file it came from.
#[derive(Debug, Clone)]
struct NamedCase {
    /// Seeds of the case's trajectories derive from this: `N` for a case named `caseN` (so an
    /// edited copy of `case2.toml` that keeps the name runs the same trajectories), otherwise a
    /// hash of the name.
    id: u64,
    case: Case,
    path: PathBuf,
}

/// clap value parser for controller names.
fn parse_controller(s: &str) -> Result<ControllerKind, String> {
    s.parse::<ControllerKind>().map_err(|e| e.to_string())
}
