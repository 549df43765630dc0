//! Table III as text: the terminal table, `table3.md` and `runs.csv`.
//!
//! They depend only on the runs' results and the benchmark's settings, never on timing or the
//! thread count, and numbers are written in Rust's shortest round-trip form (`runs.*`,
//! `summary.json`) or a fixed precision (tables), so the same benchmark gives byte-identical
//! files. The tables give errors in millimetres; the JSON and CSV files in metres.

use std::fmt::Write as _;

use crate::bench::report::{BenchStatus, CaseReport, ControllerReport, Report};
use crate::bench::summary::Summary;
use crate::recipe::controller_id::{ControllerId, ControllerKind};

/// Metres to the tables' millimetres.
const MM: f64 = 1e3;

fn mm(x: f64) -> String {
    format!("{:.3}", x * MM)
}

fn mean_std(c: &ControllerReport) -> String {
    let mut cell = c.rms_tool_error.map_or_else(
        || "-".to_owned(),
        |s| format!("{} ± {}", mm(s.mean), mm(s.std)),
    );
    if c.diverged > 0 {
        let _ = write!(cell, " ({} diverged)", c.diverged);
    }
    if c.failed > 0 {
        let _ = write!(cell, " ({} failed)", c.failed);
    }
    if c.protective_stops > 0 {
        let _ = write!(cell, " ({} protective stops)", c.protective_stops);
    }
    cell
}

/// The supervisor's interventions: runs tripped of all and the share of steps in fallback.
fn interventions(c: &ControllerReport) -> String {
    c.supervision.map_or_else(
        || "-".to_owned(),
        |s| {
            let share = if s.steps > 0 {
                100.0 * s.fallback_steps as f64 / s.steps as f64
            } else {
                0.0
            };
            format!(
                "{}/{} tripped, {share:.1} % fallback",
                s.runs_tripped, c.runs
            )
        },
    )
}

fn summary_cell(s: Option<Summary>, cell: impl Fn(&Summary) -> String) -> String {
    s.as_ref().map_or_else(|| "-".to_owned(), cell)
}

fn percent(p: Option<f64>) -> String {
    p.map_or_else(|| "-".to_owned(), |p| format!("{p:.1} %"))
}

fn wins(c: &ControllerReport) -> String {
    c.against_backstepping
        .map_or_else(|| "-".to_owned(), |p| format!("{}/{}", p.wins, p.n))
}

fn p_value(c: &ControllerReport) -> String {
    c.against_backstepping
        .and_then(|p| p.wilcoxon)
        .map_or_else(|| "-".to_owned(), |w| format!("{:.2e}", w.p_value))
}

fn paper_cells(case: &CaseReport) -> [String; 2] {
    match case.paper {
        Some(p) => [
            format!("{} / {}", p.backstepping_mean * MM, p.learned_mean * MM),
            format!("{} %", p.improvement_percent),
        ],
        None => ["-".to_owned(), "-".to_owned()],
    }
}

impl Report {
    /// `runs.csv`: one line per run, in benchmark order.
    pub fn runs_csv(&self) -> String {
        let mut out = String::from(
            "case,case_id,controller,trajectory,seed,status,rms_tool_error_m,final_tool_error_m,max_tool_error_m,rms_joint_error_rad",
        );
        for name in &self.summary.joint_names {
            let _ = write!(out, ",rms_joint_error_rad_{name}");
        }
        out.push_str(",saturated_steps");
        let supervised = self.summary.supervisor.is_some();
        if supervised {
            out.push_str(
                ",supervisor_trips,supervisor_first_trip_step,supervisor_fallback_steps,supervisor_bounds",
            );
        }
        out.push('\n');
        let nq = self.summary.joint_names.len();
        for r in &self.runs {
            // writing to a String cannot fail
            let _ = write!(
                out,
                "{},{},{},{},{},{},{},{},{},{}",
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
            );
            for j in 0..nq {
                let _ = write!(
                    out,
                    ",{}",
                    r.rms_joint_errors.get(j).copied().unwrap_or(f64::NAN)
                );
            }
            let _ = write!(out, ",{}", r.saturated_steps);
            if supervised {
                match &r.supervision {
                    Some(s) => {
                        let first = s
                            .first_trip_step
                            .map_or_else(String::new, |k| k.to_string());
                        let bounds = s.bounds.joined();
                        let _ = write!(out, ",{},{first},{},{bounds}", s.trips, s.fallback_steps);
                    }
                    None => out.push_str(",,,,"),
                }
            }
            out.push('\n');
        }
        out
    }

    /// The controllers of the table, in plan order.
    fn kinds(&self) -> Vec<ControllerId> {
        self.summary
            .cases
            .first()
            .map(|c| c.controllers.iter().map(|c| c.controller.clone()).collect())
            .unwrap_or_default()
    }

    /// The terminal table's header and rows: mean ± std per controller, the improvement of each
    /// other controller over backstepping, and, when the table compares one controller with
    /// backstepping (the paper's), its wins and Wilcoxon p-value; then the paper's figures.
    fn text_cells(&self) -> (Vec<String>, Vec<Vec<String>>) {
        let kinds = self.kinds();
        let has_backstepping = kinds.iter().any(|k| *k == ControllerKind::Backstepping);
        let others: Vec<&ControllerId> = kinds
            .iter()
            .filter(|k| **k != ControllerKind::Backstepping)
            .collect();
        let paired = has_backstepping && others.len() == 1;
        let mut header = vec!["case".to_owned()];
        header.extend(kinds.iter().map(|k| k.to_string()));
        if has_backstepping {
            header.extend(others.iter().map(|k| format!("{k} impr.")));
        }
        if paired {
            header.extend(["wins".to_owned(), "Wilcoxon p".to_owned()]);
        }
        let supervised = self.summary.supervisor.is_some();
        if supervised {
            header.extend(kinds.iter().map(|k| format!("{k} supervisor")));
        }
        header.extend(["paper bs / learned".to_owned(), "paper impr.".to_owned()]);
        let rows = self
            .summary
            .cases
            .iter()
            .map(|case| {
                let mut row = vec![case.case.clone()];
                row.extend(case.controllers.iter().map(mean_std));
                let others = case
                    .controllers
                    .iter()
                    .filter(|c| c.controller != ControllerKind::Backstepping);
                if has_backstepping {
                    row.extend(others.clone().map(|c| percent(c.improvement_percent)));
                }
                if paired && let Some(c) = others.clone().next() {
                    row.extend([wins(c), p_value(c)]);
                }
                if supervised {
                    row.extend(case.controllers.iter().map(interventions));
                }
                row.extend(paper_cells(case));
                row
            })
            .collect();
        (header, rows)
    }

    /// `table3.md`'s header and rows: every statistic of every controller.
    fn markdown_cells(&self) -> (Vec<String>, Vec<Vec<String>>) {
        let kinds = self.kinds();
        let has_backstepping = kinds.iter().any(|k| *k == ControllerKind::Backstepping);
        let mut header = vec!["case".to_owned(), "friction".to_owned()];
        for k in &kinds {
            header.extend([
                format!("{k} mean ± std"),
                format!("{k} variance (mm²)"),
                format!("{k} 95 % CI of the mean"),
                format!("{k} median"),
                format!("{k} final error"),
            ]);
            if *k != ControllerKind::Backstepping && has_backstepping {
                header.extend([
                    format!("{k} improvement"),
                    format!("{k} wins"),
                    format!("{k} Wilcoxon p"),
                ]);
            }
            if self.summary.supervisor.is_some() {
                header.push(format!("{k} supervisor"));
            }
        }
        header.extend([
            "paper bs / learned".to_owned(),
            "paper improvement".to_owned(),
        ]);
        let rows = self
            .summary
            .cases
            .iter()
            .map(|case| {
                let mut row = vec![case.case.clone(), case.friction_model.clone()];
                for c in &case.controllers {
                    row.extend([
                        mean_std(c),
                        summary_cell(c.rms_tool_error, |s| {
                            format!("{:.3e}", s.variance * MM * MM)
                        }),
                        summary_cell(c.rms_tool_error, |s| {
                            format!("[{}, {}]", mm(s.ci95_low), mm(s.ci95_high))
                        }),
                        summary_cell(c.rms_tool_error, |s| mm(s.median)),
                        summary_cell(c.final_tool_error, |s| {
                            format!("{} ± {}", mm(s.mean), mm(s.std))
                        }),
                    ]);
                    if c.controller != ControllerKind::Backstepping && has_backstepping {
                        row.extend([percent(c.improvement_percent), wins(c), p_value(c)]);
                    }
                    if self.summary.supervisor.is_some() {
                        row.push(interventions(c));
                    }
                }
                row.extend(paper_cells(case));
                row
            })
            .collect();
        (header, rows)
    }

    fn title(&self) -> String {
        let s = &self.summary;
        let mut t = format!(
            "Table III: RMS tool-position error (mm) over {} trajectories per case (robot {}, seed {}; mean ± sample std)",
            s.trajectories, s.robot, s.seed
        );
        if let Some(supervisor) = &s.supervisor {
            let _ = write!(t, "; supervised, fallback {}", supervisor.fallback);
        }
        if s.protective_stops {
            t.push_str("; protective stops on");
        }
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
        let (header, rows) = self.text_cells();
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
        if header.iter().any(|h| h == "wins") {
            out.push_str("wins: trajectories where the learned error is the lower; Wilcoxon p: two-sided signed-rank test of the paired errors\n");
        }
        out.push_str("paper: Table III as printed (mm) and the improvement its §IV-E states; every statistic is in table3.md and summary.json\n");
        out
    }

    /// `table3.md`.
    pub fn markdown(&self) -> String {
        let (header, rows) = self.markdown_cells();
        let mut out = format!("# {}\n\n", self.title());
        let _ = writeln!(out, "| {} |", header.join(" | "));
        let _ = writeln!(out, "|{}|", vec!["---"; header.len()].join("|"));
        for r in &rows {
            let _ = writeln!(out, "| {} |", r.join(" | "));
        }
        out.push_str(
            "\nStatistic: per trajectory, the RMS over time of |p_desired(t) - p_actual(t)| at the tool (mm); per case, mean, \
             sample standard deviation and variance (divisor n - 1), the 95 % confidence interval of the mean (Student's t, \
             n - 1 degrees of freedom), the median, and the mean ± std of the error at the last step. Improvement: \
             (1 - controller/backstepping)·100 on the means. Wins: trajectories where the controller's RMS error is below \
             backstepping's; Wilcoxon p: the two-sided signed-rank test of the paired RMS errors (exact for at most 50 pairs \
             without ties, as scipy.stats.wilcoxon). Paper columns: Table III as printed (mm) and the improvement its §IV-E \
             states.\n",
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
