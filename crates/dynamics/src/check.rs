//! The argument checks every crate of the workspace runs on the slices it is given: one error
//! type, [`ArgumentError`], that each crate's error wraps, and the three checks that raise it.
//!
//! A check allocates nothing unless it fails, so it may run inside a control step.

use std::borrow::Cow;

/// A slice argument of the wrong length, or holding NaN or infinity.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum ArgumentError {
    /// A slice has the wrong length.
    #[error("{what} has length {got}, expected {expected}")]
    SizeMismatch {
        /// The argument (`"q"`, `"qd"`, `"tau"`, `"friction"`, ...).
        what: Cow<'static, str>,
        /// The length required (usually the model's `nq`).
        expected: usize,
        /// The length passed.
        got: usize,
    },
    /// A number is NaN or infinite.
    #[error("{what}[{index}] is not finite")]
    NonFinite {
        /// The quantity (`"q"`, `"payload mass"`, ``"joint `elbow_joint` axis"``, ...).
        what: Cow<'static, str>,
        /// The element index in that quantity.
        index: usize,
    },
}

/// [`ArgumentError::SizeMismatch`] unless `len == expected`.
pub fn check_len(
    what: impl Into<Cow<'static, str>>,
    len: usize,
    expected: usize,
) -> Result<(), ArgumentError> {
    if len == expected {
        Ok(())
    } else {
        Err(ArgumentError::SizeMismatch {
            what: what.into(),
            expected,
            got: len,
        })
    }
}

/// [`ArgumentError::NonFinite`] at the first entry of `v` that is NaN or infinite.
pub fn check_finite(what: impl Into<Cow<'static, str>>, v: &[f64]) -> Result<(), ArgumentError> {
    match v.iter().position(|x| !x.is_finite()) {
        None => Ok(()),
        Some(index) => Err(ArgumentError::NonFinite {
            what: what.into(),
            index,
        }),
    }
}

/// [`check_len`] of `v` against `expected`, then [`check_finite`].
pub fn check_vector(
    what: impl Into<Cow<'static, str>>,
    v: &[f64],
    expected: usize,
) -> Result<(), ArgumentError> {
    if v.len() != expected {
        return Err(ArgumentError::SizeMismatch {
            what: what.into(),
            expected,
            got: v.len(),
        });
    }
    check_finite(what, v)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn a_length_check_names_the_argument_and_both_lengths() {
        assert_eq!(check_len("q", 6, 6), Ok(()));
        let err = check_len("q", 5, 6).unwrap_err();
        assert_eq!(
            err,
            ArgumentError::SizeMismatch {
                what: "q".into(),
                expected: 6,
                got: 5
            }
        );
        assert_eq!(err.to_string(), "q has length 5, expected 6");
    }

    #[test]
    fn a_finiteness_check_names_the_first_bad_entry() {
        assert_eq!(check_finite("qd", &[0.0, -1e308, 1e-308]), Ok(()));
        assert_eq!(check_finite("qd", &[]), Ok(()));
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let err = check_finite(format!("joint `{bad}`"), &[0.0, 1.0, bad, bad]).unwrap_err();
            assert_eq!(err.to_string(), format!("joint `{bad}`[2] is not finite"));
        }
    }

    #[test]
    fn a_vector_check_tests_the_length_before_the_values() {
        assert_eq!(check_vector("tau", &[1.0, 2.0], 2), Ok(()));
        assert_eq!(
            check_vector("tau", &[f64::NAN], 2).unwrap_err().to_string(),
            "tau has length 1, expected 2"
        );
        assert_eq!(
            check_vector("tau", &[1.0, f64::NAN], 2).unwrap_err(),
            ArgumentError::NonFinite {
                what: "tau".into(),
                index: 1
            }
        );
    }
}
