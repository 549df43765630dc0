//! A per-joint quantity as a case or robot file writes it: one value for every joint, or one
//! value per joint.

use controllers::ControllerError;
use dynamics::check_len;
use serde::{Deserialize, Serialize};

/// `friction = 0.5` (every joint) or `friction = [3.0, 3.0, 2.0, 1.0, 1.0, 1.0]` (one per
/// joint). A robot file's `joint_scale` turns the first into the second
/// ([`JointValues::scaled`]), so one case file serves arms of any joint count.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum JointValues {
    /// The same value for every joint.
    All(f64),
    /// One value per joint, in the model's joint order.
    PerJoint(Vec<f64>),
}

impl JointValues {
    /// The values written: one for [`JointValues::All`].
    pub fn as_slice(&self) -> &[f64] {
        match self {
            JointValues::All(v) => std::slice::from_ref(v),
            JointValues::PerJoint(v) => v,
        }
    }

    /// Whether any value is positive.
    pub fn any_positive(&self) -> bool {
        self.as_slice().iter().any(|v| *v > 0.0)
    }

    /// The values of an `nq`-joint arm; a per-joint list of another length is a
    /// [`dynamics::ArgumentError::SizeMismatch`] naming `what`.
    pub fn expand(&self, nq: usize, what: &'static str) -> Result<Vec<f64>, ControllerError> {
        match self {
            JointValues::All(v) => Ok(vec![*v; nq]),
            JointValues::PerJoint(v) => {
                check_len(what, v.len(), nq)?;
                Ok(v.clone())
            }
        }
    }

    /// One value for every joint becomes `value · scale[j]` per joint; a per-joint list stays
    /// as written (it already says what each joint gets).
    pub fn scaled(&self, scale: &[f64]) -> JointValues {
        match self {
            JointValues::All(v) => JointValues::PerJoint(scale.iter().map(|s| v * s).collect()),
            JointValues::PerJoint(_) => self.clone(),
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use dynamics::ArgumentError;

    use super::*;

    #[test]
    fn one_value_reaches_every_joint_and_a_list_must_fit() {
        assert_eq!(JointValues::All(0.5).expand(3, "x").unwrap(), [0.5; 3]);
        let list = JointValues::PerJoint(vec![1.0, 2.0]);
        assert_eq!(list.expand(2, "x").unwrap(), [1.0, 2.0]);
        assert!(matches!(
            list.expand(3, "case friction"),
            Err(ControllerError::Argument(ArgumentError::SizeMismatch {
                what,
                expected: 3,
                got: 2
            })) if what == "case friction"
        ));
        assert_eq!(
            JointValues::All(0.5).scaled(&[3.0, 1.0]),
            JointValues::PerJoint(vec![1.5, 0.5])
        );
        assert_eq!(list.scaled(&[3.0, 1.0, 7.0]), list);
        assert!(list.any_positive() && !JointValues::All(0.0).any_positive());
        assert!(!JointValues::PerJoint(vec![0.0, -1.0]).any_positive());
    }

    #[test]
    fn files_write_a_number_or_a_list() {
        #[derive(Deserialize)]
        struct F {
            a: JointValues,
            b: JointValues,
        }
        let f: F = toml::from_str("a = 0.25\nb = [1.0, 2.0]").unwrap();
        assert_eq!(f.a, JointValues::All(0.25));
        assert_eq!(f.b, JointValues::PerJoint(vec![1.0, 2.0]));
        assert!(toml::from_str::<F>("a = \"x\"\nb = 1.0").is_err());
    }
}
