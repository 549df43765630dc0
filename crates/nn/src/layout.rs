//! What a bank's nets read and predict: the input features and the joint of each net.

use std::fmt;
use std::str::FromStr;

use crate::NnError;
use crate::error::check_len;

/// A joint-space signal.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Signal {
    /// Joint position `q` (rad).
    Q,
    /// Joint velocity `qd` (rad/s).
    Qd,
    /// Joint acceleration `qdd` (rad/s²).
    Qdd,
}

/// One input of the nets: a signal of one joint, written `q0`, `qd3`, `qdd4` (0-based joints).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Feature {
    /// Which signal.
    pub signal: Signal,
    /// Which joint, 0-based.
    pub joint: usize,
}

impl fmt::Display for Feature {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let name = match self.signal {
            Signal::Q => "q",
            Signal::Qd => "qd",
            Signal::Qdd => "qdd",
        };
        write!(f, "{name}{}", self.joint)
    }
}

impl FromStr for Feature {
    type Err = NnError;

    fn from_str(s: &str) -> Result<Self, NnError> {
        // longest prefix first: "qdd" before "qd" before "q"
        let (signal, digits) = if let Some(d) = s.strip_prefix("qdd") {
            (Signal::Qdd, d)
        } else if let Some(d) = s.strip_prefix("qd") {
            (Signal::Qd, d)
        } else if let Some(d) = s.strip_prefix('q') {
            (Signal::Q, d)
        } else {
            return Err(NnError::InvalidConfig {
                message: format!("unknown input feature `{s}`"),
            });
        };
        let joint = digits.parse().map_err(|_| NnError::InvalidConfig {
            message: format!("bad joint index in input feature `{s}`"),
        })?;
        Ok(Self { signal, joint })
    }
}

/// The shape of a bank: its inputs, the joint each net predicts, the hidden widths.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BankConfig {
    /// Input features in the order the nets read them.
    pub inputs: Vec<Feature>,
    /// For net `k`, the joint whose torque it predicts (0-based).
    pub output_joints: Vec<usize>,
    /// Hidden layer widths of every net.
    pub hidden: Vec<usize>,
}

impl BankConfig {
    /// The paper's Table I: 5 nets (joints 1–5), input q (6) + qd (6) + qdd of joints 1–5
    /// (5) = 17, hidden widths 200, 200, 200 (four linear layers), one output each.
    pub fn table_i() -> Self {
        Self::joint_space(6, 5, 5, vec![200, 200, 200])
    }

    /// A bank reading `q` and `qd` of `n_joints` joints and `qdd` of the first `n_qdd`,
    /// with one net for each of the first `n_nets` joints.
    pub fn joint_space(n_joints: usize, n_qdd: usize, n_nets: usize, hidden: Vec<usize>) -> Self {
        let signal = |signal, n| (0..n).map(move |joint| Feature { signal, joint });
        let inputs = signal(Signal::Q, n_joints)
            .chain(signal(Signal::Qd, n_joints))
            .chain(signal(Signal::Qdd, n_qdd));
        Self {
            inputs: inputs.collect(),
            output_joints: (0..n_nets).collect(),
            hidden,
        }
    }

    /// Checks that the bank has inputs, nets and nonzero widths.
    pub fn validate(&self) -> Result<(), NnError> {
        if self.inputs.is_empty() {
            return Err(NnError::InvalidConfig {
                message: "a bank needs at least one input".into(),
            });
        }
        if self.output_joints.is_empty() {
            return Err(NnError::InvalidConfig {
                message: "a bank needs at least one net".into(),
            });
        }
        if self.hidden.contains(&0) {
            return Err(NnError::InvalidConfig {
                message: format!("zero hidden width in {:?}", self.hidden),
            });
        }
        Ok(())
    }

    /// The largest joint index any input or output refers to, plus one (saturating: a weights
    /// file may name joint `usize::MAX`, which no joint-state slice can reach).
    pub fn n_joints(&self) -> usize {
        let inputs = self.inputs.iter().map(|f| f.joint);
        inputs
            .chain(self.output_joints.iter().copied())
            .max()
            .map_or(0, |j| j.saturating_add(1))
    }

    /// Fills `out` (`inputs.len()`) with the features of the joint state `(q, qd, qdd)`.
    pub fn assemble_input(
        &self,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        out: &mut [f64],
    ) -> Result<(), NnError> {
        check_len("input", self.inputs.len(), out.len())?;
        let n = self.n_joints();
        for (what, v) in [("q", q), ("qd", qd), ("qdd", qdd)] {
            if v.len() < n {
                return Err(NnError::SizeMismatch {
                    what,
                    expected: n,
                    found: v.len(),
                });
            }
        }
        for (o, f) in out.iter_mut().zip(&self.inputs) {
            let v = match f.signal {
                Signal::Q => q,
                Signal::Qd => qd,
                Signal::Qdd => qdd,
            };
            *o = v[f.joint];
        }
        Ok(())
    }

    /// Fills `out` (one per net) with the torques of the joints the nets predict.
    pub fn assemble_target(&self, tau: &[f64], out: &mut [f64]) -> Result<(), NnError> {
        check_len("target", self.output_joints.len(), out.len())?;
        let n = self.n_joints();
        if tau.len() < n {
            return Err(NnError::SizeMismatch {
                what: "tau",
                expected: n,
                found: tau.len(),
            });
        }
        for (o, &j) in out.iter_mut().zip(&self.output_joints) {
            *o = tau[j];
        }
        Ok(())
    }

    /// The inputs as written in the weights file's metadata: `q0,q1,…,qdd4`.
    pub(crate) fn inputs_string(&self) -> String {
        self.inputs
            .iter()
            .map(Feature::to_string)
            .collect::<Vec<_>>()
            .join(",")
    }

    /// The outputs as written in the weights file's metadata: `tau0,…,tau4`.
    pub(crate) fn outputs_string(&self) -> String {
        self.output_joints
            .iter()
            .map(|j| format!("tau{j}"))
            .collect::<Vec<_>>()
            .join(",")
    }

    /// Parses the `inputs` metadata value.
    pub(crate) fn parse_inputs(s: &str) -> Result<Vec<Feature>, NnError> {
        s.split(',').map(|f| f.trim().parse()).collect()
    }

    /// Parses the `outputs` metadata value.
    pub(crate) fn parse_outputs(s: &str) -> Result<Vec<usize>, NnError> {
        s.split(',')
            .map(|f| {
                f.trim()
                    .strip_prefix("tau")
                    .and_then(|d| d.parse().ok())
                    .ok_or_else(|| NnError::InvalidConfig {
                        message: format!("unknown output `{f}`"),
                    })
            })
            .collect()
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;

    #[test]
    fn table_i_reads_17_features_and_has_5_nets() {
        let c = BankConfig::table_i();
        assert_eq!(c.inputs.len(), 17);
        assert_eq!(c.output_joints, vec![0, 1, 2, 3, 4]);
        assert_eq!(c.inputs_string().split(',').nth(12), Some("qdd0"));
        assert_eq!(
            BankConfig::parse_inputs(&c.inputs_string()).unwrap(),
            c.inputs
        );
        assert_eq!(
            BankConfig::parse_outputs(&c.outputs_string()).unwrap(),
            c.output_joints
        );
    }

    #[test]
    fn assemble_input_picks_the_features_in_order() {
        let c = BankConfig::table_i();
        let q: Vec<f64> = (0..6).map(f64::from).collect();
        let qd: Vec<f64> = (10..16).map(f64::from).collect();
        let qdd: Vec<f64> = (20..26).map(f64::from).collect();
        let mut x = [0.0; 17];
        c.assemble_input(&q, &qd, &qdd, &mut x).unwrap();
        assert_eq!(x[5], 5.0);
        assert_eq!(x[6], 10.0);
        assert_eq!(x[16], 24.0);
        let mut t = [0.0; 5];
        c.assemble_target(&qdd, &mut t).unwrap();
        assert_eq!(t, [20.0, 21.0, 22.0, 23.0, 24.0]);
        assert!(c.assemble_input(&q[..5], &qd, &qdd, &mut x).is_err());
    }

    #[test]
    fn bad_feature_names_are_errors() {
        assert!("x3".parse::<Feature>().is_err());
        assert!("qdd".parse::<Feature>().is_err());
        assert_eq!(
            "qd3".parse::<Feature>().unwrap(),
            Feature {
                signal: Signal::Qd,
                joint: 3
            }
        );
        assert!(BankConfig::parse_outputs("tau0,torque1").is_err());
    }
}
