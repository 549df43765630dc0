//! The checks of the plant's arguments at its API boundary.

use dynamics::check_len;

use crate::{SimError, Stribeck};

/// Checks friction or damping values: one per joint of `names`, each finite and non-negative.
pub(super) fn check_joint_parameters(
    names: &[String],
    what: &'static str,
    values: &[f64],
) -> Result<(), SimError> {
    check_len(what, values.len(), names.len())?;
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
    check_len("stribeck", stribeck.len(), names.len())?;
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
