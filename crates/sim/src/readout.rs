//! What every plant does around its integrator, whatever integrates: clamp the command to the
//! effort limits, measure the acceleration by a backward difference of `qd` over the step (as
//! the paper measures it), and guard the new state against divergence. The Rapier plant
//! ([`crate::Plant`]) and a plant around another engine ([`crate::EnginePlant`]) share them,
//! so both report a step alike.

use nalgebra::DVector;

use crate::{SimError, State};

/// Writes `tau` clamped to `±effort` into `state.tau_applied`, and which joints it clamped
/// into `state.saturated`.
pub(crate) fn clamp_command(state: &mut State, tau: &[f64], efforts: impl Iterator<Item = f64>) {
    for (i, (effort, &tau_i)) in efforts.zip(tau).enumerate() {
        state.tau_applied[i] = tau_i.clamp(-effort, effort);
        state.saturated[i] = tau_i.abs() > effort;
    }
}

/// `qdd = (qd − qd_before) / dt`, the backward difference over the step; then the step count
/// and time advance by one step of `dt`.
pub(crate) fn finish_step(state: &mut State, qd_before: &DVector<f64>, dt: f64) {
    let inv_dt = 1.0 / dt;
    for ((qdd, &qd), &qd_before) in state
        .qdd
        .iter_mut()
        .zip(state.qd.iter())
        .zip(qd_before.iter())
    {
        *qdd = (qd - qd_before) * inv_dt;
    }
    state.step += 1;
    state.time = state.step as f64 * dt;
}

/// The divergence of `state`, if any: the first non-finite `q`, then `qd`, then the first
/// joint speed beyond its bound (`speed_bounds[i]`: the bound and where it comes from).
pub(crate) fn divergence(
    state: &State,
    speed_bounds: &[(f64, String)],
    joint_names: &[String],
) -> Option<SimError> {
    let not_finite = |quantity: &'static str, values: &DVector<f64>| {
        values
            .iter()
            .position(|v| !v.is_finite())
            .map(|i| (quantity, i, false))
    };
    let too_fast = || {
        state
            .qd
            .iter()
            .zip(speed_bounds)
            .position(|(v, (bound, _))| v.abs() > *bound)
            .map(|i| ("qd", i, true))
    };
    let (quantity, i, speed) = not_finite("q", &state.q)
        .or_else(|| not_finite("qd", &state.qd))
        .or_else(too_fast)?;
    let value = if quantity == "q" {
        state.q[i]
    } else {
        state.qd[i]
    };
    Some(SimError::Diverged {
        step: state.step,
        joint: joint_names[i].clone(),
        quantity,
        value,
        limit: if speed {
            speed_bounds[i].1.clone()
        } else {
            "a finite value".to_owned()
        },
    })
}
