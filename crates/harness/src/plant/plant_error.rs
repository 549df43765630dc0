//! The plant that is not the controllers' model: each link's inertia perturbed, the joints'
//! armature (reflected rotor inertia), and friction beyond the case's Coulomb value.

use controllers::standard_normal;
use dynamics::{InertiaSpread, Model};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use sim::Stribeck;

use crate::error::HarnessError;
use crate::realism::expand;
use crate::recipe::joint_values::JointValues;

/// A profile's `[plant]`: how the plant's arm differs from the model the controllers hold.
/// Every value zero is the model itself.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlantError {
    /// Relative standard deviation of each link's mass (log-normal).
    pub mass: f64,
    /// Standard deviation of each coordinate of each link's centre of mass (m).
    pub com: f64,
    /// Relative standard deviation of each link's rotational inertia about its centre of mass
    /// (its Cholesky factor's entries, so that every draw is a physical body; see
    /// [`dynamics::RigidInertia::perturbed`]).
    pub inertia: f64,
    /// Each joint's armature, the reflected inertia of its rotor and gearbox (kg·m², or kg on
    /// prismatic joints), added to the mass matrix's diagonal.
    pub armature: JointValues,
    /// Viscous friction (N·m·s/rad or N·s/m), added to the case's damping.
    pub viscous: JointValues,
    /// Static friction above the case's Coulomb value at rest (N·m or N): the Stribeck effect,
    /// whose excess decays as `exp(−(qd / stribeck_velocity)²)`.
    pub stribeck_static: JointValues,
    /// The Stribeck velocity (rad/s or m/s), positive where `stribeck_static` is.
    pub stribeck_velocity: JointValues,
}

impl Default for PlantError {
    fn default() -> PlantError {
        PlantError {
            mass: 0.0,
            com: 0.0,
            inertia: 0.0,
            armature: JointValues::All(0.0),
            viscous: JointValues::All(0.0),
            stribeck_static: JointValues::All(0.0),
            stribeck_velocity: JointValues::All(1.0),
        }
    }
}

/// A [`PlantError`]'s per-joint lists, expanded to the arm.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct PlantJoints {
    pub armature: Vec<f64>,
    pub viscous: Vec<f64>,
    pub stribeck: Vec<Stribeck>,
}

impl PlantError {
    /// Whether the plant is the model, bit for bit.
    pub fn is_exact(&self) -> bool {
        self.mass == 0.0
            && self.com == 0.0
            && self.inertia == 0.0
            && !self.armature.any_positive()
            && !self.viscous.any_positive()
            && !self.stribeck_static.any_positive()
    }

    /// The spread of each link's inertia.
    pub fn spread(&self) -> InertiaSpread {
        InertiaSpread {
            mass: self.mass,
            com: self.com,
            inertia: self.inertia,
        }
    }

    pub(crate) fn check_values(
        &self,
        bad: &dyn Fn(&str, &str) -> HarnessError,
    ) -> Result<(), HarnessError> {
        for (field, value) in [
            ("plant.mass", self.mass),
            ("plant.com", self.com),
            ("plant.inertia", self.inertia),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(bad(field, "must be a finite number >= 0"));
            }
        }
        for (field, values) in [
            ("plant.armature", &self.armature),
            ("plant.viscous", &self.viscous),
            ("plant.stribeck_static", &self.stribeck_static),
        ] {
            if values
                .as_slice()
                .iter()
                .any(|v| !(v.is_finite() && *v >= 0.0))
            {
                return Err(bad(field, "every value must be a finite number >= 0"));
            }
        }
        if self
            .stribeck_velocity
            .as_slice()
            .iter()
            .any(|v| !(v.is_finite() && *v > 0.0))
        {
            return Err(bad(
                "plant.stribeck_velocity",
                "every value must be a finite number > 0",
            ));
        }
        Ok(())
    }

    /// The per-joint lists for an `nq`-joint arm (`robot`, for messages; `profile` names the
    /// profile).
    pub(crate) fn per_joint(
        &self,
        robot: &str,
        profile: &str,
        nq: usize,
    ) -> Result<PlantJoints, HarnessError> {
        let expand = |values: &JointValues, field: &str| expand(values, nq, robot, profile, field);
        let stribeck_static = expand(&self.stribeck_static, "plant.stribeck_static")?;
        let stribeck_velocity = expand(&self.stribeck_velocity, "plant.stribeck_velocity")?;
        Ok(PlantJoints {
            armature: expand(&self.armature, "plant.armature")?,
            viscous: expand(&self.viscous, "plant.viscous")?,
            stribeck: stribeck_static
                .into_iter()
                .zip(stribeck_velocity)
                .map(|(static_excess, velocity)| Stribeck {
                    static_excess,
                    velocity,
                })
                .collect(),
        })
    }

    /// The plant's model: `model` with every link's inertia perturbed by draws from `rng`
    /// (ten standard normals a link, root to leaf) and the armature set. The payload schedule
    /// stays the case's.
    pub(crate) fn plant_model(
        &self,
        model: &Model,
        joints: &PlantJoints,
        rng: &mut ChaCha8Rng,
    ) -> Result<Model, HarnessError> {
        let mut plant = model.clone();
        let spread = self.spread();
        if self.mass > 0.0 || self.com > 0.0 || self.inertia > 0.0 {
            for i in 0..model.nq() {
                let normals: [f64; 10] = std::array::from_fn(|_| standard_normal(rng));
                let inertia = model.bodies()[i].inertia.perturbed(&spread, &normals)?;
                plant.set_body_inertia(i, inertia)?;
            }
        }
        if joints.armature.iter().any(|&a| a > 0.0) {
            plant.set_armature(&joints.armature)?;
        }
        Ok(plant)
    }
}
