//! The tracking metrics of the paper's Table III for one trajectory ([`TrackingAccumulator`]):
//! the RMS over time of the tool position error `‖p_desired(t) − p_actual(t)‖` (m), with
//! `p_desired = FK(q_d(t))` on the same kinematic model; the error at the final step (m); and
//! the joint-space RMS, `sqrt(mean_t ‖q_d(t) − q(t)‖²)` (rad), overall and per joint. The
//! samples are the states after each control step, `k = 1 ..= steps` (the run starts on the
//! trajectory, so step 0 adds nothing). Their statistics over the trajectories of a case are
//! [`crate::bench::summary`]'s.

use serde::{Deserialize, Serialize};

/// Streaming accumulator of one trajectory's errors (no storage per step).
#[derive(Debug, Clone, Default)]
pub struct TrackingAccumulator {
    sum_sq_tool: f64,
    sum_sq_joint: f64,
    /// Per joint.
    sum_sq_joints: Vec<f64>,
    max_tool: f64,
    last_tool: f64,
    samples: usize,
}

/// The per-trajectory metrics.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrackingMetrics {
    /// RMS over time of the tool position error (m), the Table III quantity.
    pub rms_tool_error: f64,
    /// Tool position error at the last step (m).
    pub final_tool_error: f64,
    /// Largest tool position error (m).
    pub max_tool_error: f64,
    /// RMS over time of the joint position error norm (rad).
    pub rms_joint_error: f64,
    /// RMS over time of each joint's position error (rad).
    pub rms_joint_errors: Vec<f64>,
    /// Number of time samples.
    pub samples: usize,
}

impl TrackingAccumulator {
    /// An empty accumulator for `nq` joints.
    pub fn new(nq: usize) -> TrackingAccumulator {
        TrackingAccumulator {
            sum_sq_joints: vec![0.0; nq],
            ..TrackingAccumulator::default()
        }
    }

    /// Adds one time sample: desired and actual tool positions (m), desired and actual joints.
    pub fn push(
        &mut self,
        p_desired: &[f64; 3],
        p_actual: &[f64; 3],
        q_desired: &[f64],
        q: &[f64],
    ) {
        let tool_sq: f64 = p_desired
            .iter()
            .zip(p_actual)
            .map(|(a, b)| (a - b) * (a - b))
            .sum();
        let mut joint_sq = 0.0;
        for ((sum, a), b) in self.sum_sq_joints.iter_mut().zip(q_desired).zip(q) {
            let e = (a - b) * (a - b);
            *sum += e;
            joint_sq += e;
        }
        let tool = tool_sq.sqrt();
        self.sum_sq_tool += tool_sq;
        self.sum_sq_joint += joint_sq;
        self.max_tool = self.max_tool.max(tool);
        self.last_tool = tool;
        self.samples += 1;
    }

    /// The metrics of the samples so far (all zero for none).
    pub fn finish(&self) -> TrackingMetrics {
        let n = self.samples.max(1) as f64;
        TrackingMetrics {
            rms_tool_error: (self.sum_sq_tool / n).sqrt(),
            final_tool_error: self.last_tool,
            max_tool_error: self.max_tool,
            rms_joint_error: (self.sum_sq_joint / n).sqrt(),
            rms_joint_errors: self.sum_sq_joints.iter().map(|s| (s / n).sqrt()).collect(),
            samples: self.samples,
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;

    #[test]
    fn rms_of_a_constant_offset_is_the_offset() {
        let mut acc = TrackingAccumulator::new(2);
        for k in 0..10 {
            let p = [k as f64, 0.0, 1.0];
            acc.push(
                &[p[0] + 0.003, p[1] - 0.004, p[2]],
                &p,
                &[1.0, 2.0],
                &[1.0, 2.0],
            );
        }
        let m = acc.finish();
        assert!((m.rms_tool_error - 0.005).abs() < 1e-15);
        assert!((m.final_tool_error - 0.005).abs() < 1e-15);
        assert_eq!(m.rms_joint_error, 0.0);
        assert_eq!(m.samples, 10);
    }

    #[test]
    fn rms_differs_from_mean_for_varying_errors() {
        // errors 0 and 2: mean 1, RMS sqrt(2)
        let mut acc = TrackingAccumulator::new(1);
        acc.push(&[0.0; 3], &[0.0; 3], &[0.0], &[0.0]);
        acc.push(&[2.0, 0.0, 0.0], &[0.0; 3], &[3.0], &[0.0]);
        let m = acc.finish();
        assert!((m.rms_tool_error - 2f64.sqrt()).abs() < 1e-15);
        assert!((m.rms_joint_error - (4.5f64).sqrt()).abs() < 1e-15);
        assert_eq!(m.max_tool_error, 2.0);
    }

    #[test]
    fn joint_rms_is_the_norm_of_the_joint_error() {
        // q_d − q = (0.3, −0.4) at every step: ‖e‖ = 0.5, whatever the joints' values
        let mut acc = TrackingAccumulator::new(2);
        for k in 0..4 {
            let q = [1.0 + k as f64, -2.0];
            acc.push(&[0.0; 3], &[0.0; 3], &[q[0] + 0.3, q[1] - 0.4], &q);
        }
        let m = acc.finish();
        assert!((m.rms_joint_error - 0.5).abs() < 1e-15);
        assert!((m.rms_joint_errors[0] - 0.3).abs() < 1e-15);
        assert!((m.rms_joint_errors[1] - 0.4).abs() < 1e-15);
    }
}
