//! The paper's data collection (§IV-B): the nominal analytic model drives the arm along random
//! quintics and every step's `(q, qd, qdd_a) → tau_applied` is recorded. As the paper
//! collects ([`CollectFeedback::None`]), each step's torque is the nominal inverse dynamics at
//! the measured state and the desired acceleration, `tau = RNEA(q, qd, qdd_d)`, with no
//! feedback; by default backstepping (paper eq. 14) tracks the quintic, its feedback keeping the
//! arm on it under a dither.
//!
//! Optionally (not in the paper) an acceleration dither: tracking the quintics closely, the arm's
//! acceleration never varies independently of its state, so the torque's slope in `qdd` (the
//! inertia) is not identified by the data. A seeded white perturbation `M̂_ii · σ · n_i` of the
//! commanded torque, `n ~ N(0, 1)` per joint and step, makes it vary; the backstepping feedback
//! keeps the arm on the quintic.
//!
//! Optionally (not in the paper either) windows: each trajectory runs only a window of
//! consecutive steps at a seeded random place along its quintic, the plant started on the
//! desired state there. The windows visit the states whole quintics visit, spread over many
//! more paths for the same simulated steps.

use controllers::{Backstepping, Controller, ControllerError, Dithered, Feedforward};
use rand::Rng;
use rayon::prelude::*;

use crate::closed_loop::ClosedLoop;
use crate::error::HarnessError;
use crate::procedures::dataset::Dataset;
use crate::recipe::assets::Assets;
use crate::recipe::case::Case;
use crate::recipe::case_spec::{CaseSpec, NamedCase};
use crate::recipe::robot::Robot;
use crate::recipe::testbed::Testbed;
use crate::seed::{self, Stream};

/// Which torque drives the arm along the quintic while collecting.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CollectFeedback {
    /// Backstepping (paper eq. 14) on the nominal model: the arm stays on the quintic.
    Backstepping,
    /// The paper's: `tau = RNEA(q, qd, qdd_d)` on the nominal model, no feedback (§IV-B).
    None,
}

impl CollectFeedback {
    /// The name on the command line and in a dataset's metadata.
    pub fn name(self) -> &'static str {
        match self {
            CollectFeedback::Backstepping => "backstepping",
            CollectFeedback::None => "none",
        }
    }
}

impl std::str::FromStr for CollectFeedback {
    type Err = HarnessError;

    fn from_str(s: &str) -> Result<CollectFeedback, HarnessError> {
        match s {
            "backstepping" => Ok(CollectFeedback::Backstepping),
            "none" => Ok(CollectFeedback::None),
            _ => Err(HarnessError::InvalidParameter {
                name: "feedback".to_owned(),
                message: format!("`{s}` is neither `backstepping` nor `none`"),
            }),
        }
    }
}

/// What to collect.
#[derive(Debug, Clone)]
pub struct CollectOptions {
    /// Master seed of the trajectories.
    pub seed: u64,
    /// Number of trajectories; the default 65 × 1540 steps gives 100,100 samples (paper: "nearly
    /// 100,000").
    pub trajectories: usize,
    /// Operating conditions; the paper's nominal ones (case 1: 0.2 kg known, no friction or
    /// damping) by default.
    pub case: Case,
    /// Standard deviation `σ` of the acceleration dither (rad/s²); 0, the paper's collection,
    /// by default.
    pub dither: f64,
    /// Keep every `stride`-th control step of each trajectory (1: every step, the paper's).
    /// Steps 3 ms apart on one path are nearly the same sample; a stride spends the same number
    /// of samples on more paths.
    pub stride: usize,
    /// Simulate only this many consecutive steps of each trajectory, from a step drawn
    /// uniformly (seeded) from those that keep the window on the trajectory; `None`, the
    /// paper's, runs every trajectory whole.
    pub window: Option<usize>,
    /// The torque that drives the arm: backstepping's, or the paper's feedforward alone.
    pub feedback: CollectFeedback,
    /// Worker threads; 0 is one per core. The dataset does not depend on it.
    pub threads: usize,
}

impl CollectOptions {
    /// The paper's collection: case 1 of `assets` on `robot`, 65 whole trajectories, every
    /// step, the nominal inverse dynamics at the desired acceleration and no feedback, with
    /// `seed`.
    pub fn paper(
        assets: &Assets,
        robot: &Robot,
        seed: u64,
    ) -> Result<CollectOptions, HarnessError> {
        Ok(CollectOptions {
            seed,
            trajectories: 65,
            case: assets.case_on(&CaseSpec::Number(1), robot)?.case,
            dither: 0.0,
            stride: 1,
            window: None,
            feedback: CollectFeedback::None,
            threads: 0,
        })
    }
}

/// A data collection as a front end asks for it (`idlearn collect`'s flags): each field left
/// `None` takes the robot file's `[collect]` recipe, the one its shipped weights were trained on
/// ([`Testbed::collect_options`]).
#[derive(Debug, Clone, Default)]
pub struct CollectRequest {
    /// Master seed of the trajectories.
    pub seed: u64,
    /// The case to collect under.
    pub case: Option<Case>,
    /// Number of trajectories.
    pub trajectories: Option<usize>,
    /// Acceleration dither (rad/s²).
    pub dither: Option<f64>,
    /// Keep every `stride`-th control step.
    pub stride: Option<usize>,
    /// Steps of each trajectory's window.
    pub window: Option<usize>,
    /// The torque that drives the arm.
    pub feedback: Option<CollectFeedback>,
    /// Worker threads; 0 is one per core.
    pub threads: usize,
}

impl Testbed {
    /// The collection `request` asks for on this testbed's robot: its values over the robot
    /// file's `[collect]` recipe, under the first of the testbed's cases unless it gives one.
    pub fn collect_options(
        &self,
        request: &CollectRequest,
    ) -> Result<CollectOptions, HarnessError> {
        let recipe = &self.robot().file.collect;
        let case = match &request.case {
            Some(case) => case.clone(),
            None => self
                .cases()
                .first()
                .map(|c| c.case.clone())
                .ok_or(HarnessError::EmptyPlan { what: "case" })?,
        };
        Ok(CollectOptions {
            seed: request.seed,
            trajectories: request.trajectories.unwrap_or(recipe.trajectories),
            case,
            dither: request.dither.unwrap_or(recipe.dither),
            stride: request.stride.unwrap_or(recipe.stride),
            window: request.window.or(recipe.window),
            feedback: request.feedback.unwrap_or(recipe.feedback),
            threads: request.threads,
        })
    }
}

impl ClosedLoop {
    /// Runs the collection: trajectory `i` is drawn from the stream `(seed, Collection, i)` (its
    /// window's first step, if any, from `(seed, CollectionWindow, i)`) and tracked by
    /// backstepping (paper eq. 14) on the model the case lets the controller know; each control
    /// step adds the state it started from, the acceleration measured over it and the torque
    /// the plant applied. Trajectories run in parallel (rayon) and are concatenated in
    /// index order, so the result does not depend on the thread count.
    pub fn collect(&self, options: &CollectOptions) -> Result<Dataset, HarnessError> {
        if options.stride == 0 {
            return Err(HarnessError::Controller(
                ControllerError::InvalidParameter {
                    what: "stride",
                    value: 0.0,
                    reason: "keep every stride-th step, stride >= 1",
                },
            ));
        }
        let nq = self.model().nq();
        let window = self.window(options)?;
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(options.threads)
            .build()?;
        let chunks = pool.install(|| self.collect_chunks(options, window))?;
        let mut dataset =
            Dataset::with_capacity(nq, options.trajectories * window.div_ceil(options.stride));
        for chunk in &chunks {
            dataset.append(chunk);
        }
        self.describe(&mut dataset, options, window);
        Ok(dataset)
    }

    /// The steps each trajectory runs: its window, or all of them.
    fn window(&self, options: &CollectOptions) -> Result<usize, HarnessError> {
        let steps = self.options().steps;
        match options.window {
            None => Ok(steps),
            Some(w) if (1..=steps).contains(&w) => Ok(w),
            Some(w) => Err(HarnessError::InvalidWindow {
                first: 0,
                end: w,
                steps,
            }),
        }
    }

    /// Every trajectory's samples, in index order; each trajectory runs `window` steps.
    fn collect_chunks(
        &self,
        options: &CollectOptions,
        window: usize,
    ) -> Result<Vec<Dataset>, HarnessError> {
        let nq = self.model().nq();
        let steps = self.options().steps;
        let case = NamedCase::new(options.case.clone(), "collection".to_owned());
        (0..options.trajectories as u64)
            .into_par_iter()
            .map(|i| {
                let trajectory =
                    self.sample_trajectory(seed::rng(options.seed, Stream::Collection, &[i]))?;
                let first = seed::rng(options.seed, Stream::CollectionWindow, &[i])
                    .random_range(0..=steps - window);
                let mut episode =
                    self.collection_episode(&case, trajectory, first..first + window, i)?;
                let mut nominal = self.model().clone();
                nominal.set_payload(options.case.controller_payload())?;
                let inertia = inertia_diagonal(&nominal, episode.state().q.as_slice())?;
                let inner: Box<dyn Controller> = match options.feedback {
                    CollectFeedback::Backstepping => {
                        Box::new(Backstepping::new(nominal, self.options().params.gains())?)
                    }
                    CollectFeedback::None => Box::new(Feedforward::new(nominal)),
                };
                let mut controller = Dithered::new(
                    inner,
                    inertia.iter().map(|m| m * options.dither).collect(),
                    seed::rng(options.seed, Stream::Dither, &[i]),
                )?;
                let mut chunk = Dataset::with_capacity(nq, window.div_ceil(options.stride));
                let mut step = 0;
                self.simulate(&mut episode, &mut controller, |v| {
                    step += 1;
                    if (step - 1) % options.stride != 0 {
                        return;
                    }
                    let state = v.episode.state();
                    chunk.push(
                        v.q_before,
                        v.qd_before,
                        state.qdd.as_slice(),
                        state.tau_applied.as_slice(),
                    );
                })?;
                Ok(chunk)
            })
            .collect()
    }

    /// The dataset's metadata: how it was made.
    fn describe(&self, dataset: &mut Dataset, options: &CollectOptions, window: usize) {
        let steps = self.options().steps;
        let o = self.options();
        let gains = o.params.gains();
        let case_toml = toml::to_string(&options.case).unwrap_or_default();
        for (key, value) in [
            ("format", "idlearn-dataset/1".to_owned()),
            ("generator", format!("idlearn {}", env!("CARGO_PKG_VERSION"))),
            ("seed", options.seed.to_string()),
            ("dither", options.dither.to_string()),
            ("trajectories", options.trajectories.to_string()),
            ("steps_per_trajectory", steps.to_string()),
            ("window", window.to_string()),
            ("stride", options.stride.to_string()),
            ("samples", dataset.len().to_string()),
            ("dt", format!("{:e}", o.duration / steps as f64)),
            ("duration", o.duration.to_string()),
            ("substeps", o.substeps.to_string()),
            ("controller", match options.feedback {
                CollectFeedback::Backstepping => format!("backstepping (paper eq. 14), kp = {}, kd = {}", gains.kp, gains.kd),
                CollectFeedback::None => "feedforward: RNEA(q, qd, qdd_d) on the nominal model, no feedback (paper section IV-B)".to_owned(),
            }),
            ("feedback", options.feedback.name().to_owned()),
            ("kp", gains.kp.to_string()),
            ("kd", gains.kd.to_string()),
            ("hold_joints", o.hold_joints.iter().map(usize::to_string).collect::<Vec<_>>().join(",")),
            ("case", options.case.name.clone()),
            ("case_toml", case_toml),
            ("joint_names", self.model().joint_names().collect::<Vec<_>>().join(",")),
            ("columns", "q, qd: state at the start of the step; qdd: finite-difference acceleration over the step; tau: applied torque".to_owned()),
        ] {
            dataset.metadata.insert(key.to_owned(), value);
        }
    }
}

/// The nominal mass-matrix diagonal `M̂_ii` at `q` (kg·m²), the dither's torque scale.
fn inertia_diagonal(model: &dynamics::Model, q: &[f64]) -> Result<Vec<f64>, HarnessError> {
    let mut data = dynamics::Data::new(model);
    let m = dynamics::crba(model, &mut data, q)?;
    Ok(m.diagonal().iter().copied().collect())
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::recipe::robot::RobotSpec;

    /// The paper's collection (§IV-B) commands exactly the nominal inverse dynamics at each
    /// row's measured state and its quintic's desired acceleration: no feedback of the
    /// tracking error, which backstepping's rows show.
    #[test]
    fn the_papers_collection_is_feedforward_at_the_desired_acceleration() {
        let assets = Assets::locate(None).unwrap();
        let robot = assets.robot(&RobotSpec::default()).unwrap();
        let options = CollectOptions {
            trajectories: 2,
            ..CollectOptions::paper(&assets, &robot, 3).unwrap()
        };
        let run_options = robot.run_options(robot.params().clone());
        let setup = Testbed::new(assets, robot, run_options, &[], None).unwrap();
        let h = setup.closed_loop();
        let residual = |options: &CollectOptions| {
            let data = h.collect(options).unwrap();
            assert_eq!(data.metadata["feedback"], options.feedback.name());
            let nq = h.model().nq();
            let mut nominal = h.model().clone();
            nominal
                .set_payload(options.case.controller_payload())
                .unwrap();
            let mut work = dynamics::Data::new(&nominal);
            let (mut q_d, mut qd_d, mut qdd_d) = (vec![0.0; nq], vec![0.0; nq], vec![0.0; nq]);
            let (mut worst, mut scale) = (0.0f64, 0.0f64);
            for i in 0..options.trajectories {
                let quintic = h
                    .sample_trajectory(seed::rng(options.seed, Stream::Collection, &[i as u64]))
                    .unwrap();
                for k in 0..quintic.steps() {
                    let row = i * quintic.steps() + k;
                    let at = |v: &[f64]| v[row * nq..(row + 1) * nq].to_vec();
                    quintic
                        .sample(quintic.time_of_step(k), &mut q_d, &mut qd_d, &mut qdd_d)
                        .unwrap();
                    let tau =
                        dynamics::rnea(&nominal, &mut work, &at(&data.q), &at(&data.qd), &qdd_d)
                            .unwrap();
                    for (t, applied) in tau.iter().zip(at(&data.tau)) {
                        worst = worst.max((t - applied).abs());
                        scale = scale.max(applied.abs());
                    }
                }
            }
            worst / scale
        };
        let paper = residual(&options);
        assert!(paper < 1e-12, "relative residual {paper:e}");
        let tracked = residual(&CollectOptions {
            feedback: CollectFeedback::Backstepping,
            ..options.clone()
        });
        assert!(tracked > 1e-6, "backstepping's feedback: {tracked:e}");
        assert!("feedforward".parse::<CollectFeedback>().is_err());
        assert_eq!(
            "none".parse::<CollectFeedback>().unwrap(),
            CollectFeedback::None
        );
    }
}
