//! The paper's setup, calibrated by a stated procedure (`idlearn calibrate`).
//!
//! The paper gives neither backstepping's gains nor the friction magnitudes. Two of its cases
//! isolate one unknown each, so they fix them; the other cases and the whole learned column are
//! then predictions:
//! 1. **Gains** on case 2 (a 2 kg payload unknown to the controller, no friction):
//!    `Kp = Kd = g`, with `g` such that backstepping's mean RMS tool error is the paper's 30 mm;
//! 2. **friction** on case 3 (0.4 kg unknown, friction), with those gains: the case's one
//!    friction value `s` N·m, which the robot file's `joint_scale` spreads over the joints (the
//!    UR5's `[3, 3, 2, 1, 1, 1]`, the shape of the harsh set, `assets/cases/harsh/`: the
//!    shoulder and elbow joints carry three times the wrists'), with `s` such that the mean
//!    is the paper's 6 mm, for each [`FrictionModel`]. The paper's rule alone,
//!    `max(threshold, |tau|/3)` at zero threshold, may already exceed 6 mm; then no threshold
//!    reaches it and it is reported so.
//!
//! Everything runs on the trajectories of seed 1, never on the benchmark's seed 0. Each
//! search is false position (Illinois variant) on `ln(error / target)` against `ln x`, which
//! the near-power-law errors make almost linear; it stops within 0.5 % of the target, and the
//! value is then rounded to three significant digits and evaluated once more, so that the
//! case files hold round numbers whose errors are recorded.

use dynamics::FrictionModel;

use crate::bench::{Bench, BenchPlan, Execution};
use crate::error::HarnessError;
use crate::recipe::assets::Assets;
use crate::recipe::case_spec::CaseSpec;
use crate::recipe::controller_id::ControllerKind;
use crate::recipe::joint_values::JointValues;
use crate::recipe::params::ControllerParams;
use crate::recipe::robot::Robot;
use crate::recipe::testbed::Testbed;

/// The paper's Table III backstepping means the calibration aims at (m).
pub const CASE_2_TARGET: f64 = 0.030;
/// See [`CASE_2_TARGET`].
pub const CASE_3_TARGET: f64 = 0.006;

/// How close a search gets before rounding (relative error of the mean).
const TOLERANCE: f64 = 0.005;

/// What to calibrate on.
#[derive(Debug, Clone, PartialEq)]
pub struct CalibrationPlan {
    /// Trajectories per evaluation; the benchmark's 50.
    pub trajectories: u64,
    /// Seed of the trajectories; 1, never the benchmark's 0.
    pub seed: u64,
    /// Worker threads (0: one per core).
    pub threads: usize,
}

impl Default for CalibrationPlan {
    fn default() -> CalibrationPlan {
        CalibrationPlan {
            trajectories: 50,
            seed: 1,
            threads: 0,
        }
    }
}

/// One evaluation of the search: backstepping's mean RMS tool error on a case.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    /// What was varied (`gain`, `coulomb friction scale`, ...).
    pub what: String,
    /// Its value.
    pub value: f64,
    /// The mean RMS tool error over the plan's trajectories (m).
    pub mean: f64,
    /// The target (m).
    pub target: f64,
}

/// The result of one friction model's search.
#[derive(Debug, Clone, PartialEq)]
pub struct FrictionFit {
    /// The model.
    pub model: FrictionModel,
    /// The case's one friction value (N·m, times the robot's `joint_scale` per joint) that
    /// reaches the target, if one does.
    pub scale: Option<f64>,
    /// Its mean error (m), or the error at scale 0 when no scale reaches the target.
    pub mean: f64,
}

/// The calibrated setup.
#[derive(Debug, Clone, PartialEq)]
pub struct Calibration {
    /// `Kp = Kd` (1/s).
    pub gain: f64,
    /// Case 2's mean at that gain (m).
    pub case_2_mean: f64,
    /// One fit per friction model.
    pub friction: Vec<FrictionFit>,
    /// Every evaluation, in order.
    pub evaluations: Vec<Evaluation>,
}

impl Calibration {
    /// The friction model the calibrated cases use: the first that reaches case 3's target
    /// (Coulomb, the plant's default, before the paper's rule), with its friction value.
    pub fn chosen_friction(&self) -> Option<(FrictionModel, f64)> {
        self.friction
            .iter()
            .find_map(|fit| fit.scale.map(|s| (fit.model, s)))
    }
}

/// `x` to three significant digits.
pub fn round3(x: f64) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    let digits = 2 - x.abs().log10().floor() as i32;
    let factor = 10f64.powi(digits);
    (x * factor).round() / factor
}

/// Runs the calibration on the cases of `assets` and `robot`, reporting each evaluation to
/// `report` as it is made.
pub fn calibrate(
    assets: &Assets,
    robot: &Robot,
    plan: &CalibrationPlan,
    report: &mut dyn FnMut(&Evaluation),
) -> Result<Calibration, HarnessError> {
    let mut evaluations = Vec::new();
    let mut record = |e: Evaluation| {
        report(&e);
        evaluations.push(e);
    };
    let case_2 = assets.case(&CaseSpec::Number(2))?.case;
    let case_3 = assets.case(&CaseSpec::Number(3))?.case;

    let gains = |g: f64| ControllerParams {
        kp: g,
        kd: g,
        ..robot.params().clone()
    };
    let gain_error = |g: f64| mean_error(assets, robot, &case_2, gains(g), plan);
    let gain = solve(
        "gain",
        &gain_error,
        (1.0, 100.0),
        CASE_2_TARGET,
        &mut record,
    )?
    .ok_or_else(|| HarnessError::Calibration {
        reason: "no gain in [1, 100] reaches case 2's target".to_owned(),
    })?;
    let case_2_mean = gain_error(gain)?;
    record(Evaluation {
        what: "gain (rounded)".to_owned(),
        value: gain,
        mean: case_2_mean,
        target: CASE_2_TARGET,
    });

    let mut friction = Vec::new();
    for model in FrictionModel::ALL {
        let error = |s: f64| {
            let mut case = case_3.clone();
            case.friction = JointValues::All(s);
            case.friction_model = model;
            mean_error(assets, robot, &case, gains(gain), plan)
        };
        let what = format!("{} friction scale", model.name());
        let floor = error(0.0)?;
        record(Evaluation {
            what: what.clone(),
            value: 0.0,
            mean: floor,
            target: CASE_3_TARGET,
        });
        if floor >= CASE_3_TARGET {
            friction.push(FrictionFit {
                model,
                scale: None,
                mean: floor,
            });
            continue;
        }
        let scale = solve(&what, &error, (1e-3, 10.0), CASE_3_TARGET, &mut record)?;
        let fit = match scale {
            Some(s) => {
                let mean = error(s)?;
                record(Evaluation {
                    what: format!("{what} (rounded)"),
                    value: s,
                    mean,
                    target: CASE_3_TARGET,
                });
                FrictionFit {
                    model,
                    scale: Some(s),
                    mean,
                }
            }
            None => FrictionFit {
                model,
                scale: None,
                mean: floor,
            },
        };
        friction.push(fit);
    }
    Ok(Calibration {
        gain,
        case_2_mean,
        friction,
        evaluations,
    })
}

/// Backstepping's mean RMS tool error on `case` (its own trajectories: the case keeps its
/// name) on `robot` with `params`.
fn mean_error(
    assets: &Assets,
    robot: &Robot,
    case: &crate::recipe::case::Case,
    params: ControllerParams,
    plan: &CalibrationPlan,
) -> Result<f64, HarnessError> {
    let backstepping = [ControllerKind::Backstepping];
    let testbed = Testbed::new(
        assets.clone(),
        robot.clone(),
        robot.run_options(params),
        &backstepping,
        None,
    )?
    .with_cases(&[CaseSpec::Inline(Box::new(case.clone()))])?;
    let bench = Bench::on(
        testbed,
        BenchPlan {
            controllers: backstepping.to_vec(),
            trajectories: plan.trajectories,
            seed: plan.seed,
        },
    )?;
    let report = bench.run(&Execution {
        threads: plan.threads,
        ..Execution::default()
    })?;
    report
        .summary
        .cases
        .first()
        .and_then(|c| c.controllers.first())
        .and_then(|c| c.rms_tool_error)
        .map(|s| s.mean)
        .ok_or_else(|| HarnessError::Calibration {
            reason: format!("every run of {} diverged", case.name),
        })
}

/// The `x` in `bracket` with `f(x)` within [`TOLERANCE`] of `target`, rounded to three
/// significant digits; `None` if `f` does not cross the target in the bracket. False position
/// (Illinois) on `ln(f / target)` against `ln x`.
fn solve(
    what: &str,
    f: &dyn Fn(f64) -> Result<f64, HarnessError>,
    bracket: (f64, f64),
    target: f64,
    record: &mut dyn FnMut(Evaluation),
) -> Result<Option<f64>, HarnessError> {
    let mut eval = |x: f64| -> Result<f64, HarnessError> {
        let mean = f(x)?;
        record(Evaluation {
            what: what.to_owned(),
            value: x,
            mean,
            target,
        });
        Ok((mean / target).ln())
    };
    let (mut a, mut b) = (bracket.0.ln(), bracket.1.ln());
    let (mut fa, mut fb) = (eval(a.exp())?, eval(b.exp())?);
    if fa.signum() == fb.signum() {
        return Ok(None);
    }
    let mut side = 0;
    for _ in 0..40 {
        let c = (a * fb - b * fa) / (fb - fa);
        let fc = eval(c.exp())?;
        if fc.abs() < TOLERANCE.ln_1p() {
            return Ok(Some(round3(c.exp())));
        }
        if fc.signum() == fb.signum() {
            (b, fb) = (c, fc);
            if side == -1 {
                fa /= 2.0;
            }
            side = -1;
        } else {
            (a, fa) = (c, fc);
            if side == 1 {
                fb /= 2.0;
            }
            side = 1;
        }
    }
    Ok(Some(round3((0.5 * (a + b)).exp())))
}

/// Viscous damping of cases 4 and 5 (N·m·s/rad, times the robot's `joint_scale`: the UR5's
/// `[1.5, 1.5, 1, 0.5, 0.5, 0.5]`), not calibrated: the paper's case 4 differs from case 2 by
/// friction and damping together, so no case isolates it. At the 1–2 rad/s of a fast quintic
/// these give 1–3 N·m.
const DAMPING: f64 = 0.5;

/// The five case files of the calibrated setup, `(file name, text)`: what `idlearn calibrate
/// --write DIR` writes and `assets/cases/` ships.
pub fn case_files(calibration: &Calibration) -> Result<Vec<(String, String)>, HarnessError> {
    let (model, friction) =
        calibration
            .chosen_friction()
            .ok_or_else(|| HarnessError::Calibration {
                reason: "no friction model reaches case 3's target".to_owned(),
            })?;
    let none = "0.0";
    let header = format!(
        "# Generated by `idlearn calibrate` (seed 1, 50 trajectories; see docs/calibration.md):\n\
         # backstepping's gains Kp = Kd = {g:?} put case 2 at the paper's 30 mm, and the friction\n\
         # {friction:?} N·m puts case 3 at its 6 mm. One value of friction or damping is multiplied\n\
         # per joint by the robot file's joint_scale (the UR5's [3, 3, 2, 1, 1, 1]), so every\n\
         # robot runs these files. Regenerate with `idlearn calibrate --write assets/cases`;\n\
         # copy a file to make a case of your own.\n",
        g = calibration.gain,
    );
    let friction_lines = |with: bool| {
        if with {
            format!(
                "friction = {friction:?}  # N·m, times joint_scale\nfriction_model = \"{}\"\n",
                model.name()
            )
        } else {
            format!("friction = {none}  # N·m\n")
        }
    };
    let file = |n: u32,
                what: &str,
                description: &str,
                knows: bool,
                friction: bool,
                damping: bool,
                payload: &str,
                rest: &str| {
        (
            format!("case{n}.toml"),
            format!(
                "# Paper Table II, case {n}: {what}\n{header}\nname = \"case{n}\"\ndescription = \"{description}\"\n\
                 controller_knows_payload = {knows}\n{}damping = {}  # N·m·s/rad, times joint_scale\n\n[payload]\nmass = {payload}  # kg\n{rest}",
                friction_lines(friction),
                if damping {
                    format!("{DAMPING:?}")
                } else {
                    none.to_owned()
                },
            ),
        )
    };
    Ok(vec![
        file(
            1,
            "the payload the controller assumes (0.2 kg, known).",
            "0.2 kg payload (known), no friction, no damping",
            true,
            false,
            false,
            "0.2",
            "",
        ),
        file(
            2,
            "a 2 kg payload the controller does not know (it assumes 0.2 kg).",
            "2 kg payload (unknown), no friction, no damping",
            false,
            false,
            false,
            "2.0",
            "",
        ),
        file(
            3,
            "a 0.4 kg payload, unknown, and joint friction.",
            "0.4 kg payload (unknown), friction, no damping",
            false,
            true,
            false,
            "0.4",
            "",
        ),
        file(
            4,
            "a 2 kg payload, unknown, joint friction and viscous damping.",
            "2 kg payload (unknown), friction, damping",
            false,
            true,
            true,
            "2.0",
            "",
        ),
        file(
            5,
            "the arm holds 0.2 kg, picks up an unknown 2 kg object at step 200\n# (2.2 kg held) and releases it at step 1300 (0.2 kg again); friction and damping.",
            "0.2 kg, 2 kg picked at step 200 and released at step 1300 (unknown), friction, damping",
            false,
            true,
            true,
            "0.2",
            "\n[[events]]\nstep = 200\npayload = { mass = 2.2 }  # kg: the 0.2 kg held plus the 2 kg picked\n\n\
             [[events]]\nstep = 1300\npayload = { mass = 0.2 }  # kg: the object released\n",
        ),
    ])
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn the_generated_case_files_are_the_shipped_ones() {
        let calibration = Calibration {
            gain: 21.1,
            case_2_mean: 0.03,
            friction: vec![FrictionFit {
                model: FrictionModel::Coulomb,
                scale: Some(0.173),
                mean: 0.006,
            }],
            evaluations: Vec::new(),
        };
        let assets = Assets::locate(None).unwrap();
        let files = case_files(&calibration).unwrap();
        assert_eq!(files.len(), 5);
        for (n, (name, text)) in (1..).zip(&files) {
            assert_eq!(name, &format!("case{n}.toml"));
            let generated = crate::recipe::case::Case::from_toml_str(text, name).unwrap();
            let shipped = assets.case(&CaseSpec::Number(n)).unwrap().case;
            assert_eq!(generated, shipped, "{name}");
        }
    }

    #[test]
    fn rounding_keeps_three_significant_digits() {
        assert_eq!(round3(21.3456), 21.3);
        assert_eq!(round3(0.123456), 0.123);
        assert_eq!(round3(0.00098765), 0.000988);
        assert_eq!(round3(0.0), 0.0);
    }
}
