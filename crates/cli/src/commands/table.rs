//! Table III: statistics of the per-trajectory metrics per case and controller, the paper's
//! figures beside them, and the result files (`runs.csv`, `runs.json`, `summary.json`,
//! `table3.md`).
//!
//! Files depend only on the runs' results and the benchmark's settings, never on timing or the
//! thread count, and numbers are written in Rust's shortest round-trip form (`runs.*`,
//! `summary.json`) or a fixed `{:.3e}` (tables), so the same benchmark gives byte-identical files.

use std::fmt::Write as _;

use controllers::{Summary, improvement_percent};
use idlearn_cli::harness::{ControllerKind, RunRecord};

use super::tuning::TuningArgs;
use serde::Serialize;

/// One row of `runs.csv` / `runs.json`: one trajectory under one controller.
#[derive(Debug, Clone, Serialize)]
pub struct RunRow {
    /// Case name.
    pub case: String,
    /// Case id the seeds derive from.
    pub case_id: u64,
    /// Controller name.
    pub controller: &'static str,
    /// Trajectory index within the case.
    pub trajectory: u64,
    /// Master seed.
    pub seed: u64,
    /// `ok`, or `diverged` when the plant's state blew up (or the controller's torque became
    /// non-finite) before the end; the metrics of a diverged run are NaN (`null` in JSON) and
    /// it is left out of the statistics, which count it separately.
    pub status: &'static str,
    /// What happened, for a diverged run.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    /// RMS over time of the tool position error (m): the Table III quantity.
    pub rms_tool_error: f64,
    /// Tool position error at the last step (m).
    pub final_tool_error: f64,
    /// Largest tool position error (m).
    pub max_tool_error: f64,
    /// RMS over time of the joint position error norm (rad).
    pub rms_joint_error: f64,
    /// Steps with at least one joint at its effort limit.
    pub saturated_steps: usize,
    /// Start configuration (rad); JSON only.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub start: Vec<f64>,
    /// Target configuration (rad); JSON only.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub target: Vec<f64>,
}

impl RunRow {
    /// The row of a finished run.
    pub fn of(record: &RunRecord) -> RunRow {
        RunRow {
            case: record.case.clone(),
            case_id: record.case_id,
            controller: record.controller.name(),
            trajectory: record.trajectory,
            seed: record.seed,
            status: "ok",
            error: None,
            rms_tool_error: record.metrics.rms_tool_error,
            final_tool_error: record.metrics.final_tool_error,
            max_tool_error: record.metrics.max_tool_error,
            rms_joint_error: record.metrics.rms_joint_error,
            saturated_steps: record.saturated_steps,
            start: record.start.clone(),
            target: record.target.clone(),
        }
    }

    /// The row of a run that diverged: `message` says where.
    pub fn diverged(
        case: &str,
        case_id: u64,
        kind: ControllerKind,
        trajectory: u64,
        seed: u64,
        message: String,
    ) -> RunRow {
        RunRow {
            case: case.to_owned(),
            case_id,
            controller: kind.name(),
            trajectory,
            seed,
            status: "diverged",
            error: Some(message),
            rms_tool_error: f64::NAN,
            final_tool_error: f64::NAN,
            max_tool_error: f64::NAN,
            rms_joint_error: f64::NAN,
            saturated_steps: 0,
            start: Vec::new(),
            target: Vec::new(),
        }
    }

    fn ok(&self) -> bool {
        self.status == "ok"
    }
}

/// `runs.csv`: one line per run, in benchmark order.
pub fn runs_csv(rows: &[RunRow]) -> String {
    let mut out = String::from(
        "case,case_id,controller,trajectory,seed,status,rms_tool_error_m,final_tool_error_m,max_tool_error_m,rms_joint_error_rad,saturated_steps\n",
    );
    for r in rows {
        // writing to a String cannot fail
        let _ = writeln!(
            out,
            "{},{},{},{},{},{},{},{},{},{},{}",
            r.case,
            r.case_id,
            r.controller,
            r.trajectory,
            r.seed,
            r.status,
            r.rms_tool_error,
            r.final_tool_error,
            r.max_tool_error,
            r.rms_joint_error,
            r.saturated_steps
        );
    }
    out
}

/// The paper's Table III row of a case: mean and the "±" figure of the RMS error (the paper
/// calls it the variance), and the improvement it states in §IV-E.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct PaperRow {
    /// Backstepping mean (m).
    pub backstepping_mean: f64,
    /// Backstepping "±" figure.
    pub backstepping_spread: f64,
    /// Learned mean (m).
    pub learned_mean: f64,
    /// Learned "±" figure.
    pub learned_spread: f64,
    /// The improvement the paper's text states (%).
    pub improvement_percent: f64,
}

/// Paper Table III and §IV-E, cases 1 to 5.
const PAPER_TABLE_III: [PaperRow; 5] = [
    PaperRow {
        backstepping_mean: 0.002,
        backstepping_spread: 0.001,
        learned_mean: 0.0004,
        learned_spread: 0.0003,
        improvement_percent: 60.0,
    },
    PaperRow {
        backstepping_mean: 0.03,
        backstepping_spread: 0.035,
        learned_mean: 0.0005,
        learned_spread: 0.0005,
        improvement_percent: 98.0,
    },
    PaperRow {
        backstepping_mean: 0.006,
        backstepping_spread: 0.002,
        learned_mean: 0.0005,
        learned_spread: 0.0004,
        improvement_percent: 91.6,
    },
    PaperRow {
        backstepping_mean: 0.08,
        backstepping_spread: 0.04,
        learned_mean: 0.0007,
        learned_spread: 0.0004,
        improvement_percent: 99.12,
    },
    PaperRow {
        backstepping_mean: 0.12,
        backstepping_spread: 0.03,
        learned_mean: 0.0007,
        learned_spread: 0.0002,
        improvement_percent: 99.41,
    },
];

/// The paper's row for a case named `case1` .. `case5`.
pub fn paper_row(case_name: &str) -> Option<PaperRow> {
    let n: usize = case_name.strip_prefix("case")?.parse().ok()?;
    PAPER_TABLE_III.get(n.checked_sub(1)?).copied()
}

/// Statistics of one controller on one case.
#[derive(Debug, Clone, Serialize)]
pub struct ControllerReport {
    /// Controller name.
    pub controller: &'static str,
    /// Runs completed, diverged ones included.
    pub runs: usize,
    /// Runs that diverged (left out of the statistics).
    pub diverged: usize,
    /// The Table III statistic: RMS tool position error (m) over the trajectories.
    pub rms_tool_error: Option<Summary>,
    /// Final tool position error (m).
    pub final_tool_error: Option<Summary>,
    /// Joint-space RMS error (rad).
    pub rms_joint_error: Option<Summary>,
    /// Runs with at least one saturated step.
    pub runs_with_saturation: usize,
    /// `(1 − this/backstepping)·100` on the mean RMS tool error, when backstepping ran too.
    pub improvement_percent: Option<f64>,
}

/// One case of the table.
#[derive(Debug, Clone, Serialize)]
pub struct CaseReport {
    /// Case name.
    pub case: String,
    /// Its one-line description.
    pub description: String,
    /// One entry per controller, in `--controllers` order.
    pub controllers: Vec<ControllerReport>,
    /// The paper's figures, for cases 1 to 5.
    pub paper: Option<PaperRow>,
}

/// `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    /// `complete`, or `interrupted` when a signal stopped the benchmark early (the statistics
    /// then cover the runs that finished).
    pub status: &'static str,
    /// Runs the benchmark set out to do.
    pub runs_planned: usize,
    /// Runs that finished.
    pub runs_completed: usize,
    /// Master seed.
    pub seed: u64,
    /// Trajectories per case.
    pub trajectories: u64,
    /// idlearn version.
    pub idlearn_version: &'static str,
    /// SHA-256 of the weights the learned controllers started from.
    pub weights_sha256: Option<String>,
    /// The controller parameters of the runs.
    pub parameters: TuningArgs,
    /// What the statistics are.
    pub statistic: &'static str,
    /// One entry per case, in `--cases` order.
    pub cases: Vec<CaseReport>,
}

/// Summaries of `rows` (any order) for each `(case, controller)`.
pub fn case_report(
    case: &str,
    description: &str,
    kinds: &[ControllerKind],
    rows: &[RunRow],
) -> CaseReport {
    let stats = |kind: ControllerKind| {
        let all: Vec<&RunRow> = rows
            .iter()
            .filter(|r| r.case == case && r.controller == kind.name())
            .collect();
        let mine: Vec<&RunRow> = all.iter().copied().filter(|r| r.ok()).collect();
        let of =
            |f: fn(&RunRow) -> f64| Summary::of(&mine.iter().map(|r| f(r)).collect::<Vec<_>>());
        ControllerReport {
            controller: kind.name(),
            runs: all.len(),
            diverged: all.len() - mine.len(),
            rms_tool_error: of(|r| r.rms_tool_error),
            final_tool_error: of(|r| r.final_tool_error),
            rms_joint_error: of(|r| r.rms_joint_error),
            runs_with_saturation: mine.iter().filter(|r| r.saturated_steps > 0).count(),
            improvement_percent: None,
        }
    };
    let mut controllers: Vec<ControllerReport> = kinds.iter().map(|k| stats(*k)).collect();
    let baseline = controllers
        .iter()
        .find(|c| c.controller == ControllerKind::Backstepping.name())
        .and_then(|c| c.rms_tool_error)
        .map(|s| s.mean);
    if let Some(b) = baseline {
        for c in controllers
            .iter_mut()
            .filter(|c| c.controller != ControllerKind::Backstepping.name())
        {
            c.improvement_percent = c.rms_tool_error.map(|s| improvement_percent(b, s.mean));
        }
    }
    CaseReport {
        case: case.to_owned(),
        description: description.to_owned(),
        controllers,
        paper: paper_row(case),
    }
}

fn mean_std(c: &ControllerReport) -> String {
    let mut cell = c.rms_tool_error.map_or_else(
        || "-".to_owned(),
        |s| format!("{:.3e} ± {:.2e}", s.mean, s.std),
    );
    if c.diverged > 0 {
        let _ = write!(cell, " ({} diverged)", c.diverged);
    }
    cell
}

fn variance(s: Option<Summary>) -> String {
    s.map_or_else(|| "-".to_owned(), |s| format!("{:.2e}", s.variance))
}

fn percent(p: Option<f64>) -> String {
    p.map_or_else(|| "-".to_owned(), |p| format!("{p:.1} %"))
}

/// The table's header and rows as cells (shared by the terminal and Markdown renderings).
fn cells(report: &Report) -> (Vec<String>, Vec<Vec<String>>) {
    let kinds: Vec<&'static str> = report
        .cases
        .first()
        .map(|c| c.controllers.iter().map(|c| c.controller).collect())
        .unwrap_or_default();
    let mut header = vec!["case".to_owned()];
    for k in &kinds {
        header.push(format!("{k} mean ± std (m)"));
        header.push(format!("{k} variance (m²)"));
    }
    for k in kinds
        .iter()
        .filter(|k| **k != ControllerKind::Backstepping.name())
    {
        header.push(format!("{k} improvement"));
    }
    header.extend([
        "paper backstepping".to_owned(),
        "paper learned".to_owned(),
        "paper improvement".to_owned(),
    ]);
    let rows = report
        .cases
        .iter()
        .map(|case| {
            let mut row = vec![case.case.clone()];
            for c in &case.controllers {
                row.push(mean_std(c));
                row.push(variance(c.rms_tool_error));
            }
            for c in case
                .controllers
                .iter()
                .filter(|c| c.controller != ControllerKind::Backstepping.name())
            {
                row.push(percent(c.improvement_percent));
            }
            match case.paper {
                Some(p) => {
                    row.push(format!(
                        "{} ± {}",
                        p.backstepping_mean, p.backstepping_spread
                    ));
                    row.push(format!("{} ± {}", p.learned_mean, p.learned_spread));
                    row.push(format!("{} %", p.improvement_percent));
                }
                None => row.extend(["-".to_owned(), "-".to_owned(), "-".to_owned()]),
            }
            row
        })
        .collect();
    (header, rows)
}

fn title(report: &Report) -> String {
    let mut t = format!(
        "Table III: RMS tool-position error over {} trajectories per case (seed {}; sample std and variance, n - 1)",
        report.trajectories, report.seed
    );
    if report.status != "complete" {
        let _ = write!(
            t,
            " [INTERRUPTED: {} of {} runs]",
            report.runs_completed, report.runs_planned
        );
    }
    t
}

/// The table for a terminal: aligned columns.
pub fn render_text(report: &Report) -> String {
    let (header, rows) = cells(report);
    let widths: Vec<usize> = (0..header.len())
        .map(|i| {
            std::iter::once(&header[i])
                .chain(rows.iter().map(|r| &r[i]))
                .map(|c| c.chars().count())
                .max()
                .unwrap_or(0)
        })
        .collect();
    let line = |cells: &[String]| {
        cells
            .iter()
            .zip(&widths)
            .map(|(c, w)| format!("{c:<w$}"))
            .collect::<Vec<_>>()
            .join("  ")
            .trim_end()
            .to_owned()
    };
    let mut out = title(report);
    out.push('\n');
    out.push_str(&line(&header));
    out.push('\n');
    for r in &rows {
        out.push_str(&line(r));
        out.push('\n');
    }
    out.push_str("paper: Table III as printed (the ± figure is what the paper calls the variance); improvement as stated in its §IV-E\n");
    out
}

/// `table3.md`.
pub fn render_markdown(report: &Report) -> String {
    let (header, rows) = cells(report);
    let mut out = format!("# {}\n\n", title(report));
    let _ = writeln!(out, "| {} |", header.join(" | "));
    let _ = writeln!(out, "|{}|", vec!["---"; header.len()].join("|"));
    for r in &rows {
        let _ = writeln!(out, "| {} |", r.join(" | "));
    }
    out.push_str(
        "\nStatistic: per trajectory, the RMS over time of |p_desired(t) - p_actual(t)| at the tool (m); per case, mean, \
         sample standard deviation and variance (divisor n - 1) over the trajectories. Improvement: (1 - learned/backstepping)·100 \
         on the means. Paper columns: Table III as printed (its ± figure is what it calls the variance) and the improvement its \
         §IV-E states.\n",
    );
    if let Some(sha) = &report.weights_sha256 {
        let _ = writeln!(
            out,
            "\nWeights: sha256 `{sha}`; idlearn {}.",
            report.idlearn_version
        );
    }
    out
}
