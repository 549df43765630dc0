//! Table III as text: the terminal table, `table3.md` and `runs.csv`.
//!
//! They depend only on the runs' results and the benchmark's settings, never on timing or the
//! thread count, and numbers are written in Rust's shortest round-trip form (`runs.*`,
//! `summary.json`) or a fixed `{:.3e}` (tables), so the same benchmark gives byte-identical
//! files.

use std::fmt::Write as _;

use controllers::Summary;

use super::report::{BenchStatus, ControllerReport, Report};
use crate::ControllerKind;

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

impl Report {
    /// `runs.csv`: one line per run, in benchmark order.
    pub fn runs_csv(&self) -> String {
        let mut out = String::from(
            "case,case_id,controller,trajectory,seed,status,rms_tool_error_m,final_tool_error_m,max_tool_error_m,rms_joint_error_rad,saturated_steps\n",
        );
        for r in &self.runs {
            // writing to a String cannot fail
            let _ = writeln!(
                out,
                "{},{},{},{},{},{},{},{},{},{},{}",
                r.case,
                r.case_id,
                r.controller,
                r.trajectory,
                r.seed,
                r.status.name(),
                r.rms_tool_error,
                r.final_tool_error,
                r.max_tool_error,
                r.rms_joint_error,
                r.saturated_steps
            );
        }
        out
    }

    /// The table's header and rows as cells (shared by the terminal and Markdown renderings).
    fn cells(&self) -> (Vec<String>, Vec<Vec<String>>) {
        let kinds: Vec<ControllerKind> = self
            .summary
            .cases
            .first()
            .map(|c| c.controllers.iter().map(|c| c.controller).collect())
            .unwrap_or_default();
        let mut header = vec!["case".to_owned()];
        for k in &kinds {
            header.push(format!("{k} mean ± std (m)"));
            header.push(format!("{k} variance (m²)"));
        }
        for k in kinds.iter().filter(|k| **k != ControllerKind::Backstepping) {
            header.push(format!("{k} improvement"));
        }
        header.extend([
            "paper backstepping".to_owned(),
            "paper learned".to_owned(),
            "paper improvement".to_owned(),
        ]);
        let rows = self
            .summary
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
                    .filter(|c| c.controller != ControllerKind::Backstepping)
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

    fn title(&self) -> String {
        let s = &self.summary;
        let mut t = format!(
            "Table III: RMS tool-position error over {} trajectories per case (seed {}; sample std and variance, n - 1)",
            s.trajectories, s.seed
        );
        if s.status != BenchStatus::Complete {
            let _ = write!(
                t,
                " [INTERRUPTED: {} of {} runs]",
                s.runs_completed, s.runs_planned
            );
        }
        t
    }

    /// The table for a terminal: aligned columns.
    pub fn text(&self) -> String {
        let (header, rows) = self.cells();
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
        let mut out = self.title();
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
    pub fn markdown(&self) -> String {
        let (header, rows) = self.cells();
        let mut out = format!("# {}\n\n", self.title());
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
        if let Some(sha) = &self.summary.weights_sha256 {
            let _ = writeln!(
                out,
                "\nWeights: sha256 `{sha}`; idlearn {}.",
                self.summary.idlearn_version
            );
        }
        out
    }
}
