//! The divergence guard on joint speeds: how fast a joint may turn before a step counts as
//! diverged.
//!
//! It is a guard against a numerical blow-up, not a physical limit: an unpowered UR5 released
//! at `q = 0` whips its wrists past 45 rad/s within half a second, which a fine RK4 reference
//! reproduces. So the default bound scales each joint's own rated speed (the URDF's
//! `<limit velocity>`) by a stated margin, and the error names both.

use dynamics::Model;

use crate::error::SimError;

/// How the plant bounds each joint's speed `|qd_i|`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SpeedGuard {
    /// `margin ×` each joint's URDF velocity limit (rad/s or m/s).
    VelocityLimits {
        /// The factor over the rated speed; default [`SpeedGuard::DEFAULT_MARGIN`].
        margin: f64,
    },
    /// One bound for every joint (rad/s or m/s); `f64::INFINITY` disables the guard
    /// (non-finite states are still errors).
    Uniform(f64),
}

impl Default for SpeedGuard {
    fn default() -> Self {
        SpeedGuard::VelocityLimits {
            margin: Self::DEFAULT_MARGIN,
        }
    }
}

impl SpeedGuard {
    /// Sixteen times the rated speed: 50.4 rad/s for the UR5's 3.15 rad/s joints, where the
    /// guard was a fixed 50 rad/s before it came from the URDF.
    pub const DEFAULT_MARGIN: f64 = 16.0;

    /// Each joint's bound and how to say where it comes from, for `model`'s joints;
    /// [`SimError::InvalidConfig`] for a margin or bound that is NaN or not positive.
    pub(crate) fn bounds(&self, model: &Model) -> Result<Vec<(f64, String)>, SimError> {
        let (what, value) = match *self {
            SpeedGuard::VelocityLimits { margin } => ("speed guard margin", margin),
            SpeedGuard::Uniform(bound) => ("max_speed", bound),
        };
        if value.is_nan() || value <= 0.0 {
            return Err(SimError::InvalidConfig { what, value });
        }
        Ok(model
            .bodies()
            .iter()
            .map(|body| match *self {
                SpeedGuard::VelocityLimits { margin } => {
                    let limit = body.limits.velocity;
                    (
                        margin * limit,
                        format!(
                            "the divergence guard {} ({margin} × its URDF velocity limit {limit})",
                            margin * limit
                        ),
                    )
                }
                SpeedGuard::Uniform(bound) => {
                    (bound, format!("the divergence guard max_speed = {bound}"))
                }
            })
            .collect())
    }
}
