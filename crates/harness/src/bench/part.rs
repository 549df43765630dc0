//! A benchmark split into parts that run apart (worker processes, other machines) and merge
//! back into the report of the whole: part `index` of `count` runs every `count`-th run of the
//! plan from the `index`-th, so that each part meets every case and controller. A run's numbers
//! depend only on its case, controller, seed and trajectory, never on which part ran it, so the
//! merged report is the whole plan's, byte for byte.

use serde::{Deserialize, Serialize};

use crate::bench::report::{BenchStatus, Report, case_report};
use crate::error::HarnessError;
use crate::recipe::controller_id::ControllerId;

/// Part `index` (from 0) of a plan split into `count` parts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Part {
    /// Which part, `0..count`.
    pub index: usize,
    /// How many parts the plan is split into (at least 1).
    pub count: usize,
}

impl Part {
    /// Part `index` of `count`, refused unless `index < count`.
    pub fn new(index: usize, count: usize) -> Result<Part, HarnessError> {
        if index >= count {
            return Err(HarnessError::InvalidPart { index, count });
        }
        Ok(Part { index, count })
    }

    /// Whether the plan's `n`-th run (in plan order, from 0) is this part's.
    pub fn holds(self, n: usize) -> bool {
        n % self.count == self.index
    }
}

fn mismatch(reason: String) -> HarnessError {
    HarnessError::PartsMismatch { reason }
}

impl Report {
    /// The report of the whole plan from the reports of its parts (any order): every part of
    /// the same split once, of the same plan and settings. The runs are put back in plan order
    /// and the statistics computed over all of them, as one run of the whole plan computes
    /// them; it is interrupted if any part was.
    pub fn merge(mut parts: Vec<Report>) -> Result<Report, HarnessError> {
        let Some(first) = parts.first() else {
            return Err(mismatch("there are no parts".to_owned()));
        };
        let count = match first.summary.part {
            Some(part) => part.count,
            None => {
                return Err(mismatch(
                    "a report of a whole plan is not a part".to_owned(),
                ));
            }
        };
        if parts.len() != count {
            return Err(mismatch(format!(
                "expected parts 0 to {} of {count} once each, got {} reports",
                count - 1,
                parts.len()
            )));
        }
        parts.sort_by_key(|p| p.summary.part.map(|part| part.index));
        let settings = |report: &Report| {
            let mut summary = report.summary.clone();
            summary.status = BenchStatus::Complete;
            summary.runs_planned = 0;
            summary.runs_completed = 0;
            summary.part = None;
            for case in &mut summary.cases {
                case.controllers.clear();
            }
            summary
        };
        let reference = settings(&parts[0]);
        for (i, report) in parts.iter().enumerate() {
            if report.summary.part != Some(Part { index: i, count }) {
                return Err(mismatch(format!(
                    "expected parts 0 to {} of {count} once each, found {}",
                    count - 1,
                    report.summary.part.map_or_else(
                        || "a whole plan".to_owned(),
                        |p| format!("part {} of {}", p.index, p.count)
                    )
                )));
            }
            if settings(report) != reference {
                return Err(mismatch(format!(
                    "part {i} is of another plan or other settings than part 0"
                )));
            }
        }
        let template = parts[0].summary.clone();
        let controllers: Vec<ControllerId> = template
            .cases
            .first()
            .map(|c| c.controllers.iter().map(|r| r.controller.clone()).collect())
            .unwrap_or_default();
        let position = |name: &str| template.cases.iter().position(|c| c.case == name);
        let mut runs = Vec::new();
        let (mut planned, mut completed, mut status) = (0, 0, BenchStatus::Complete);
        for report in parts {
            planned += report.summary.runs_planned;
            completed += report.summary.runs_completed;
            if report.summary.status == BenchStatus::Interrupted {
                status = BenchStatus::Interrupted;
            }
            runs.extend(report.runs);
        }
        let mut keyed = Vec::with_capacity(runs.len());
        for row in runs {
            let case = position(&row.case);
            let controller = controllers.iter().position(|c| *c == row.controller);
            let (Some(case), Some(controller)) = (case, controller) else {
                return Err(mismatch(format!(
                    "a run of `{}` on `{}` is not of the plan",
                    row.controller, row.case
                )));
            };
            keyed.push(((case, controller, row.trajectory), row));
        }
        keyed.sort_by_key(|(key, _)| *key);
        if let Some(pair) = keyed.windows(2).find(|w| w[0].0 == w[1].0) {
            let row = &pair[0].1;
            return Err(mismatch(format!(
                "two parts ran `{}` on `{}`, trajectory {}",
                row.controller, row.case, row.trajectory
            )));
        }
        let runs: Vec<_> = keyed.into_iter().map(|(_, row)| row).collect();
        let nq = template.joint_names.len();
        let mut summary = template;
        summary.cases = summary
            .cases
            .iter()
            .map(|c| {
                case_report(
                    &c.case,
                    &c.description,
                    &c.friction_model,
                    &controllers,
                    &runs,
                    nq,
                )
            })
            .collect();
        summary.status = status;
        summary.runs_planned = planned;
        summary.runs_completed = completed;
        summary.part = None;
        Ok(Report { runs, summary })
    }
}
