//! How joint friction acts: the friction bound of a joint given its configured value and the
//! torque applied to it. The plant enforces the bound; case files name the model.

/// How joint friction acts.
///
/// Both are Rapier's joint-friction constraint: a joint sticks while the torque it would need
/// to move stays below the bound `F_i`, and otherwise slides with `F_i` against the motion. The
/// models differ in `F_i`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FrictionModel {
    /// Constant Coulomb friction: `F_i` is the configured value.
    #[default]
    Coulomb,
    /// The paper's rule (§IV-D, citing PyBullet's friction by velocity motors): "the maximum
    /// value between a threshold value and 1/3 of the applied torque". PyBullet realises it
    /// with a velocity motor of target speed 0 on each joint, whose maximum force is that
    /// value; here it is the friction bound itself, set every step from the torque applied
    /// in that step: `F_i = max(threshold_i, |tau_i| / 3)`, the configured value being the
    /// threshold. (A velocity motor creeps at about 1e-5 rad/s when it should stick, where the
    /// simulator's friction constraint holds the joint.)
    Paper,
}

impl FrictionModel {
    /// Every model.
    pub const ALL: [FrictionModel; 2] = [FrictionModel::Coulomb, FrictionModel::Paper];

    /// `coulomb` or `paper`, as case files write it.
    pub fn name(self) -> &'static str {
        match self {
            FrictionModel::Coulomb => "coulomb",
            FrictionModel::Paper => "paper",
        }
    }

    /// The model called `name` (see [`FrictionModel::name`]).
    pub fn from_name(name: &str) -> Option<FrictionModel> {
        FrictionModel::ALL.into_iter().find(|m| m.name() == name)
    }

    /// The friction bound for configured value `value` and applied torque `tau`.
    pub fn bound(self, value: f64, tau: f64) -> f64 {
        match self {
            FrictionModel::Coulomb => value,
            FrictionModel::Paper => value.max(tau.abs() / 3.0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_papers_bound_is_the_larger_of_the_threshold_and_a_third_of_the_torque() {
        assert_eq!(FrictionModel::Paper.bound(2.0, 3.0), 2.0);
        assert_eq!(FrictionModel::Paper.bound(2.0, -9.0), 3.0);
        assert_eq!(FrictionModel::Coulomb.bound(2.0, -9.0), 2.0);
        for model in FrictionModel::ALL {
            assert_eq!(FrictionModel::from_name(model.name()), Some(model));
        }
        assert_eq!(FrictionModel::from_name("viscous"), None);
    }
}
