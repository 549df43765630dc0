//! The paper's Table III figures, printed beside ours.

use serde::{Deserialize, Serialize};

/// The paper's Table III row of a case: mean and the "±" figure of the RMS error (the paper
/// calls it the variance), and the improvement it states in §IV-E.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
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
