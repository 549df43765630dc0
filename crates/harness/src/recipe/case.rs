//! The operating conditions of the paper's Table II as editable data (`assets/cases/*.toml`).
//!
//! A case gives the payload the plant carries (and its changes at given steps), whether the
//! backstepping controller knows it, and the Coulomb friction and viscous damping of every
//! joint. The five paper cases are `assets/cases/case{1..5}.toml`, both the defaults and the
//! templates a user copies (the harness crate resolves case names to files).
//!
//! ```toml
//! name = "my case"
//! description = "2 kg held 5 cm in front of the flange"  # optional: tables and logs
//! controller_knows_payload = false
//! friction = [3.0, 3.0, 2.0, 1.0, 1.0, 1.0]      # Coulomb, N·m, per joint
//! friction_model = "coulomb"                      # optional: or "paper", max(friction, |tau|/3)
//! damping = 0.5                                   # viscous, N·m·s/rad: one value, which the
//!                                                 # robot file's joint_scale multiplies
//!
//! [payload]
//! mass = 2.0
//! com_in_tool = [0.0, 0.0, 0.05]                  # optional, m (default: the tool origin)
//! inertia_diagonal = [1e-3, 1e-3, 1e-3]           # optional, kg·m² about the com (default 0)
//!
//! [[events]]                                      # optional: a new payload from this step on
//! step = 200
//! payload = { mass = 2.2 }
//! ```

use std::path::Path;

use controllers::ControllerError;
use dynamics::{FrictionModel, Payload};
use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

use crate::error::CaseError;
use crate::recipe::joint_values::JointValues;

/// The payload the controllers assume when the case's payload is unknown to them, and the one
/// the training data were collected with (paper §IV-D: "by default takes the mass to be 0.2 Kg").
pub const NOMINAL_PAYLOAD_MASS: f64 = 0.2;

/// A payload as a case file writes it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PayloadSpec {
    /// Mass (kg), non-negative.
    pub mass: f64,
    /// Centre of mass in the `tool0` frame (m); the tool origin by default.
    #[serde(default)]
    pub com_in_tool: [f64; 3],
    /// Principal moments about the centre of mass in `tool0` axes (kg·m²); a point mass by default.
    #[serde(default)]
    pub inertia_diagonal: [f64; 3],
}

impl PayloadSpec {
    /// A point mass at the tool origin.
    pub fn point_mass(mass: f64) -> PayloadSpec {
        PayloadSpec {
            mass,
            com_in_tool: [0.0; 3],
            inertia_diagonal: [0.0; 3],
        }
    }

    /// The payload in the dynamics crate's terms.
    pub fn to_payload(&self) -> Payload {
        Payload {
            mass: self.mass,
            com_in_tool: Vector3::from(self.com_in_tool),
            inertia_about_com: Matrix3::from_diagonal(&Vector3::from(self.inertia_diagonal)),
        }
    }

    fn validate(&self, case: &str) -> Result<(), CaseError> {
        let invalid = |reason: String| CaseError::Invalid {
            name: case.to_owned(),
            reason,
        };
        if !(self.mass.is_finite() && self.mass >= 0.0) {
            return Err(invalid(format!(
                "payload mass {} must be finite and >= 0",
                self.mass
            )));
        }
        if self.com_in_tool.iter().any(|x| !x.is_finite()) {
            return Err(invalid("payload com_in_tool must be finite".into()));
        }
        let [a, b, c] = self.inertia_diagonal;
        if [a, b, c].iter().any(|x| !(x.is_finite() && *x >= 0.0)) {
            return Err(invalid(
                "payload inertia_diagonal must be finite and >= 0".into(),
            ));
        }
        if a > b + c || b > a + c || c > a + b {
            return Err(invalid(format!(
                "payload inertia_diagonal {:?} breaks the triangle inequality",
                self.inertia_diagonal
            )));
        }
        Ok(())
    }
}

/// From control step `step` on, the plant carries `payload` instead (a pick or a release).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PayloadEvent {
    /// The first control step (0-based) that runs with the new payload, counted in the paper's
    /// periods (5/1540 s); on an arm of another control period, the first step at or after
    /// that time ([`Case::on_steps`]).
    pub step: usize,
    /// The payload carried from then on.
    pub payload: PayloadSpec,
}

/// One operating condition of Table II. Every field but `name` may be left out and then takes
/// the ideal arm's value: no payload, the payload known, no friction (Coulomb), no damping, no
/// events (`docs/cases.md` tabulates them).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Case {
    /// Short name (`"case1"`).
    pub name: String,
    /// One line for tables and logs; empty when the file gives none.
    #[serde(default)]
    pub description: String,
    /// The payload at step 0; none (0 kg) by default.
    #[serde(default = "no_payload")]
    pub payload: PayloadSpec,
    /// Whether backstepping models the true initial payload; if not, it assumes
    /// [`NOMINAL_PAYLOAD_MASS`] at the tool origin. It never learns of events. True by
    /// default: the controllers know the arm.
    #[serde(default = "known")]
    pub controller_knows_payload: bool,
    /// Friction (N·m), non-negative, per joint or one value for every joint (which a robot
    /// file's `joint_scale` multiplies): the Coulomb friction torque, or the threshold of the
    /// paper's rule (see [`Case::friction_model`]); 0 by default.
    #[serde(default = "none_per_joint")]
    pub friction: JointValues,
    /// How `friction` acts: `"coulomb"` (constant friction, the default) or `"paper"` (the
    /// paper's §IV-D rule, `max(threshold, |tau|/3)`, [`dynamics::FrictionModel`]).
    #[serde(default, with = "friction_model_name")]
    pub friction_model: FrictionModel,
    /// Viscous damping (N·m·s/rad), non-negative, per joint or one value for every joint (as
    /// [`Case::friction`]); 0 by default.
    #[serde(default = "none_per_joint")]
    pub damping: JointValues,
    /// Payload changes, in increasing step order; none by default.
    #[serde(default)]
    pub events: Vec<PayloadEvent>,
}

fn no_payload() -> PayloadSpec {
    PayloadSpec::point_mass(0.0)
}

fn known() -> bool {
    true
}

fn none_per_joint() -> JointValues {
    JointValues::All(0.0)
}

impl Case {
    /// Parses and validates a case; `origin` names it in errors.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Case, CaseError> {
        let case: Case = toml::from_str(text).map_err(|e| CaseError::Malformed {
            name: origin.to_owned(),
            message: e.to_string(),
        })?;
        case.validate()?;
        Ok(case)
    }

    /// Reads, parses and validates a case file.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Case, CaseError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| CaseError::Io {
            path: path.to_owned(),
            source,
        })?;
        Case::from_toml_str(&text, &path.display().to_string())
    }

    /// Checks values and event order (sizes against the model are checked by [`Case::check_nq`]).
    pub fn validate(&self) -> Result<(), CaseError> {
        let invalid = |reason: String| CaseError::Invalid {
            name: self.name.clone(),
            reason,
        };
        self.payload.validate(&self.name)?;
        for (what, values) in [("friction", &self.friction), ("damping", &self.damping)] {
            if let Some(v) = values
                .as_slice()
                .iter()
                .find(|v| !(v.is_finite() && **v >= 0.0))
            {
                return Err(invalid(format!("{what} {v} must be finite and >= 0")));
            }
        }
        if let (JointValues::PerJoint(f), JointValues::PerJoint(d)) =
            (&self.friction, &self.damping)
            && f.len() != d.len()
        {
            return Err(invalid(format!(
                "friction has {} entries, damping {}",
                f.len(),
                d.len()
            )));
        }
        for pair in self.events.windows(2) {
            if pair[1].step <= pair[0].step {
                return Err(invalid(format!(
                    "events must be in increasing step order ({} then {})",
                    pair[0].step, pair[1].step
                )));
            }
        }
        for event in &self.events {
            event.payload.validate(&self.name)?;
        }
        Ok(())
    }

    /// Checks that friction and damping fit a `nq`-joint model (one value, or one per joint).
    pub fn check_nq(&self, nq: usize) -> Result<(), ControllerError> {
        self.friction_of(nq)?;
        self.damping_of(nq)?;
        Ok(())
    }

    /// The friction of each of `nq` joints (N·m).
    pub fn friction_of(&self, nq: usize) -> Result<Vec<f64>, ControllerError> {
        self.friction.expand(nq, "case friction")
    }

    /// The damping of each of `nq` joints (N·m·s/rad).
    pub fn damping_of(&self, nq: usize) -> Result<Vec<f64>, ControllerError> {
        self.damping.expand(nq, "case damping")
    }

    /// The payload the backstepping controller models.
    pub fn controller_payload(&self) -> Payload {
        if self.controller_knows_payload {
            self.payload.to_payload()
        } else {
            PayloadSpec::point_mass(NOMINAL_PAYLOAD_MASS).to_payload()
        }
    }

    /// This case on trajectories of `steps` control steps. An event's step counts the paper's
    /// periods (a 5 s trajectory of [`controllers::trajectory::PAPER_STEPS`] steps), so on
    /// another control period it falls on the first step at or after the same time,
    /// `⌈step · steps / PAPER_STEPS⌉`; at the paper's step count the case is unchanged. Events
    /// that would fall on one step are refused.
    pub fn on_steps(&self, steps: usize) -> Result<Case, CaseError> {
        let paper = controllers::trajectory::PAPER_STEPS;
        if steps == paper {
            return Ok(self.clone());
        }
        let mut case = self.clone();
        for event in &mut case.events {
            event.step = (event.step * steps).div_ceil(paper);
        }
        case.validate()?;
        Ok(case)
    }

    /// The event that takes effect exactly at control step `step`, if any.
    pub fn event_at(&self, step: usize) -> Option<&PayloadEvent> {
        self.events.iter().find(|e| e.step == step)
    }

    /// The payload the plant carries during control step `step`.
    pub fn payload_at(&self, step: usize) -> &PayloadSpec {
        self.events
            .iter()
            .rev()
            .find(|e| e.step <= step)
            .map_or(&self.payload, |e| &e.payload)
    }
}

/// A [`FrictionModel`] as a case file writes it: its name.
mod friction_model_name {
    use dynamics::FrictionModel;
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(model: &FrictionModel, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(model.name())
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<FrictionModel, D::Error> {
        let name = String::deserialize(d)?;
        FrictionModel::from_name(&name).ok_or_else(|| {
            serde::de::Error::custom(format!(
                "unknown friction model `{name}` (expected `coulomb` or `paper`)"
            ))
        })
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;

    fn paper_cases() -> Vec<Case> {
        (1..=5)
            .map(|n| {
                let path = format!(
                    "{}/../../assets/cases/case{n}.toml",
                    env!("CARGO_MANIFEST_DIR")
                );
                Case::from_file(path).unwrap()
            })
            .collect()
    }

    #[test]
    fn an_event_keeps_its_time_on_another_control_period() {
        let case5 = &paper_cases()[4];
        let paper_dt = 5.0 / 1540.0;
        assert_eq!(case5.on_steps(1540).unwrap(), *case5);
        for steps in [2500, 3080, 1541] {
            let dt = 5.0 / steps as f64;
            let moved = case5.on_steps(steps).unwrap();
            for (before, after) in case5.events.iter().zip(&moved.events) {
                // the first step at or after the paper's time of the event
                let t = before.step as f64 * paper_dt;
                assert!(after.step as f64 * dt >= t - 1e-12, "{steps}: {after:?}");
                assert!((after.step as f64 - 1.0) * dt < t, "{steps}: {after:?}");
                assert_eq!(after.payload, before.payload);
            }
        }
        // 5 s at 500 Hz: 200 and 1300 paper steps are 0.649 s and 4.221 s
        let steps: Vec<usize> = case5
            .on_steps(2500)
            .unwrap()
            .events
            .iter()
            .map(|e| e.step)
            .collect();
        assert_eq!(steps, [325, 2111]);
        let err = case5.on_steps(1).unwrap_err().to_string();
        assert!(err.contains("increasing step order"), "{err}");
    }

    #[test]
    fn paper_cases_follow_table_ii() {
        let cases = paper_cases();
        let masses: Vec<f64> = cases.iter().map(|c| c.payload.mass).collect();
        assert_eq!(masses, [0.2, 2.0, 0.4, 2.0, 0.2]);
        let known: Vec<bool> = cases.iter().map(|c| c.controller_knows_payload).collect();
        assert_eq!(known, [true, false, false, false, false]);
        let has_friction: Vec<bool> = cases.iter().map(|c| c.friction.any_positive()).collect();
        assert_eq!(has_friction, [false, false, true, true, true]);
        let has_damping: Vec<bool> = cases.iter().map(|c| c.damping.any_positive()).collect();
        assert_eq!(has_damping, [false, false, false, true, true]);
        for c in &cases {
            c.check_nq(6).unwrap();
        }
        // case 5: pick 2 kg at step 200 (0.2 kg held before), release at step 1300
        let c5 = &cases[4];
        assert_eq!(c5.payload_at(199).mass, 0.2);
        assert!((c5.payload_at(200).mass - 2.2).abs() < 1e-12);
        assert!((c5.payload_at(1299).mass - 2.2).abs() < 1e-12);
        assert_eq!(c5.payload_at(1300).mass, 0.2);
        assert!(c5.event_at(200).is_some() && c5.event_at(201).is_none());
        assert_eq!(cases[1].controller_payload().mass, NOMINAL_PAYLOAD_MASS);
        assert_eq!(cases[0].controller_payload().mass, 0.2);
    }

    #[test]
    fn a_case_without_a_description_has_an_empty_one() {
        let good = include_str!("../../../../assets/cases/case1.toml");
        let line = good.lines().find(|l| l.starts_with("description")).unwrap();
        let without = good.replace(line, "");
        let case = Case::from_toml_str(&without, "no description").unwrap();
        assert_eq!(case.description, "");
        assert_eq!(case.name, "case1");
        let typo = without.replace("controller_knows_payload", "controller_know_payload");
        assert!(matches!(
            Case::from_toml_str(&typo, "typo"),
            Err(CaseError::Malformed { .. })
        ));
    }

    #[test]
    fn a_case_of_a_name_alone_is_the_ideal_arm() {
        let case = Case::from_toml_str("name = \"x\"", "name only").unwrap();
        assert_eq!(case.name, "x");
        assert_eq!(case.payload.to_payload(), Payload::none());
        assert!(case.controller_knows_payload);
        assert_eq!(case.controller_payload(), Payload::none());
        assert_eq!(case.friction_of(6).unwrap(), [0.0; 6]);
        assert_eq!(case.damping_of(6).unwrap(), [0.0; 6]);
        assert_eq!(case.friction_model, FrictionModel::Coulomb);
        assert!(case.events.is_empty() && case.description.is_empty());
        // the paper's case 1 is the ideal arm but its known 0.2 kg
        let case_1 = paper_cases().remove(0);
        assert_eq!(
            Case {
                name: case_1.name.clone(),
                description: case_1.description.clone(),
                payload: case_1.payload.clone(),
                ..case
            },
            case_1
        );
        assert!(matches!(
            Case::from_toml_str("friction = 1.0", "no name"),
            Err(CaseError::Malformed { .. })
        ));
    }

    #[test]
    fn unknown_fields_and_bad_values_are_rejected() {
        let good = include_str!("../../../../assets/cases/case1.toml");
        assert!(Case::from_toml_str(good, "ok").is_ok());
        let typo = good.replace("controller_knows_payload", "controller_know_payload");
        assert!(matches!(
            Case::from_toml_str(&typo, "typo"),
            Err(CaseError::Malformed { .. })
        ));
        let negative = good.replace("mass = 0.2", "mass = -0.2");
        assert!(matches!(
            Case::from_toml_str(&negative, "neg"),
            Err(CaseError::Invalid { .. })
        ));
        let c5 = include_str!("../../../../assets/cases/case5.toml")
            .replace("step = 1300", "step = 100");
        assert!(matches!(
            Case::from_toml_str(&c5, "order"),
            Err(CaseError::Invalid { .. })
        ));
    }
}
