//! The checks of the plant's arguments at its API boundary.

use crate::{SimError, Stribeck};

/// Checks that `v` has `nq` entries.
pub(crate) fn check_size(what: &'static str, v: &[f64], nq: usize) -> Result<(), SimError> {
    if v.len() == nq {
        Ok(())
    } else {
        Err(SimError::SizeMismatch {
            what,
            expected: nq,
            got: v.len(),
        })
    }
}

/// Checks that `v` has `nq` entries, all finite.
pub(crate) fn check_vector(what: &'static str, v: &[f64], nq: usize) -> Result<(), SimError> {
    check_size(what, v, nq)?;
    match v.iter().position(|x| !x.is_finite()) {
        None => Ok(()),
        Some(index) => Err(SimError::NonFinite { what, index }),
    }
}

/// Checks friction or damping values: one per joint of `names`, each finite and non-negative.
pub(super) fn check_joint_parameters(
    names: &[String],
    what: &'static str,
    values: &[f64],
) -> Result<(), SimError> {
    check_size(what, values, names.len())?;
    match values.iter().position(|v| !(v.is_finite() && *v >= 0.0)) {
        None => Ok(()),
        Some(i) => Err(SimError::InvalidJointParameter {
            joint: names[i].clone(),
            what,
            value: values[i],
        }),
    }
}

/// Checks Stribeck entries: one per joint of `names`, `static_excess` finite and `>= 0`,
/// `velocity` finite and `> 0`.
pub(super) fn check_stribeck(names: &[String], stribeck: &[Stribeck]) -> Result<(), SimError> {
    if stribeck.len() != names.len() {
        return Err(SimError::SizeMismatch {
            what: "stribeck",
            expected: names.len(),
            got: stribeck.len(),
        });
    }
    for (name, s) in names.iter().zip(stribeck) {
        let bad = |what, value| SimError::InvalidJointParameter {
            joint: name.clone(),
            what,
            value,
        };
        if !(s.static_excess.is_finite() && s.static_excess >= 0.0) {
            return Err(bad("stribeck static_excess", s.static_excess));
        }
        if !(s.velocity.is_finite() && s.velocity > 0.0) {
            return Err(bad("stribeck velocity", s.velocity));
        }
    }
    Ok(())
}
