//! Realism profiles in the closed loop: an all-zero profile is the ideal arm byte for byte, a
//! realistic benchmark is the same on any thread count, the perturbed plant is the seed's and
//! the trajectory's, the drives' delay and the encoders' counts reach the episode exactly, the
//! step log keeps what the controller read beside the true state, and the controllers that
//! learn or observe are given the measured acceleration and the reported torque, never the
//! plant's.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use crate::common;

use std::sync::{Arc, Mutex};

use controllers::{Backstepping, Controller, ControllerError, JointBox, Reference, Telemetry};
use harness::bench::{BenchPlan, Execution};
use harness::realism::{ActuatorSpec, Effect, SensorSpec, VelocitySource};
use harness::{
    CaseSpec, ClosedLoop, ControllerFactory, ControllerKind, CustomController, Episode, NamedCase,
    Realism, RunOptions,
};

/// Every field of a profile written out, each effect zero (the Stribeck velocity must be
/// positive, and is inert without a Stribeck excess).
const ZERO_PROFILE: &str = r#"
name = "zeros"
description = "every effect written out and zero"

[plant]
mass = 0.0
com = 0.0
inertia = 0.0
armature = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
armature_spread = 0.0
coulomb = 0.0
viscous = 0.0
stribeck_static = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
stribeck_velocity = 0.02
friction_drift = 0.0

[sensors]
counts_per_revolution = 0
position_noise = 0.0
velocity = "plant"
velocity_noise = 0.0
acceleration_cutoff = 0.0

[actuators]
delay_steps = 0
time_constant = 0.0
ripple = 0.0
ripple_cycles = 202.0
torque_noise = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
torque_constant_error = 0.0
report_noise = 0.0
"#;

const KINDS: [ControllerKind; 3] = [
    ControllerKind::Backstepping,
    ControllerKind::Learned,
    ControllerKind::Observer,
];

fn on(realism: Realism) -> RunOptions {
    RunOptions {
        realism,
        ..RunOptions::default()
    }
}

fn bench_csv(cases: &[CaseSpec], plan: &BenchPlan, options: RunOptions, threads: usize) -> String {
    common::ur5_bench_on(cases, plan.clone(), options)
        .run(&Execution {
            threads,
            ..Execution::default()
        })
        .unwrap()
        .runs_csv()
}

#[test]
fn a_profile_of_zeros_gives_the_ideal_runs_csv_byte_for_byte() {
    let zeros = Realism::from_toml_str(ZERO_PROFILE, "test").unwrap();
    assert!(zeros.is_ideal());
    assert_ne!(
        zeros,
        Realism::ideal(),
        "the profile is parsed, not the default"
    );
    let plan = BenchPlan {
        controllers: KINDS.to_vec(),
        trajectories: 2,
        seed: 0,
    };
    let cases = [CaseSpec::Number(1), CaseSpec::Number(4)];
    let ideal = bench_csv(&cases, &plan, RunOptions::default(), 2);
    assert_eq!(ideal.lines().count(), 1 + 2 * 2 * 3, "{ideal}");
    assert_eq!(bench_csv(&cases, &plan, on(zeros), 2), ideal);
}

#[test]
fn a_ur5_realism_bench_is_the_same_on_one_and_two_threads() {
    let ur5 = common::assets().realism("ur5").unwrap();
    let plan = BenchPlan {
        controllers: KINDS.to_vec(),
        trajectories: 2,
        seed: 3,
    };
    let cases = [CaseSpec::Number(2)];
    let one = bench_csv(&cases, &plan, on(ur5.clone()), 1);
    assert_eq!(one, bench_csv(&cases, &plan, on(ur5), 2));
    assert_ne!(
        one,
        bench_csv(&cases, &plan, RunOptions::default(), 2),
        "the profile changes the runs"
    );
}

/// A harness whose trajectories all start within 1e-9 rad of trajectory 0's default start, so
/// that two trajectories meet (almost) the same state and differ only in their arm's draws.
fn pinned(realism: Realism) -> (ClosedLoop, harness::NamedCase) {
    let case = common::case(1);
    let q0 = common::shipped(RunOptions::default())
        .trajectory(case.id, 0, 0)
        .unwrap()
        .start()
        .to_vec();
    let options = RunOptions {
        joint_box: JointBox {
            lower: q0.iter().map(|q| q - 1e-9).collect(),
            upper: q0.iter().map(|q| q + 1e-9).collect(),
        },
        ..on(realism)
    };
    let h = common::ur5_setup(options, &[ControllerKind::Backstepping])
        .closed_loop()
        .clone();
    (h, case)
}

/// The plant's acceleration after one step of a fixed torque from trajectory `index`'s start.
fn qdd_after_a_fixed_torque(
    h: &ClosedLoop,
    case: &harness::NamedCase,
    seed: u64,
    index: u64,
) -> Vec<f64> {
    let mut episode = h.episode(case, seed, index).unwrap();
    episode.step(&[5.0, -20.0, 10.0, 2.0, -1.0, 0.5]).unwrap();
    episode.state().qdd.as_slice().to_vec()
}

fn max_difference(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

#[test]
fn the_perturbed_plant_is_the_seeds_and_differs_between_trajectories() {
    let plant = common::assets().realism("ur5:plant").unwrap();
    let (ideal, case) = pinned(Realism::ideal());
    let (real, _) = pinned(plant.clone());
    let (again, _) = pinned(plant);
    let first = qdd_after_a_fixed_torque(&real, &case, 7, 0);
    // the same seed and trajectory: the same arm, from a harness built afresh
    assert_eq!(first, qdd_after_a_fixed_torque(&again, &case, 7, 0));
    // on the ideal arm the two starts give the same acceleration to within their 1e-9 rad
    let ideal_gap = max_difference(
        &qdd_after_a_fixed_torque(&ideal, &case, 7, 0),
        &qdd_after_a_fixed_torque(&ideal, &case, 7, 1),
    );
    assert!(ideal_gap < 1e-5, "{ideal_gap}");
    // another trajectory, or another seed, draws another arm
    for (seed, index) in [(7, 1), (8, 0)] {
        let gap = max_difference(&first, &qdd_after_a_fixed_torque(&real, &case, seed, index));
        assert!(gap > 1e-3, "seed {seed}, trajectory {index}: {gap}");
    }
    let off_model = max_difference(&first, &qdd_after_a_fixed_torque(&ideal, &case, 7, 0));
    assert!(off_model > 1e-3, "the plant is off the model: {off_model}");
}

#[test]
fn a_two_step_delay_applies_a_torque_step_exactly_two_steps_late() {
    let delay = Realism {
        name: "delay".to_owned(),
        actuators: ActuatorSpec {
            delay_steps: 2,
            ..ActuatorSpec::default()
        },
        ..Realism::ideal()
    };
    let h = common::ur5_setup(on(delay), &[ControllerKind::Backstepping])
        .closed_loop()
        .clone();
    let case = common::case(1);
    let mut episode = h.episode(&case, 0, 0).unwrap();
    let (before, after) = (
        [1.0, -2.0, 3.0, 0.05, -0.05, 0.02],
        [4.0, 6.0, -3.0, 0.1, 0.08, -0.03],
    );
    for k in 0..10 {
        episode.step(if k < 3 { &before } else { &after }).unwrap();
        let applied = episode.state().tau_applied.as_slice();
        // the command of step k acts over step k + 2; the first is held until then
        let expected = if k < 5 { &before } else { &after };
        assert_eq!(applied, expected, "step {k}");
        assert_eq!(
            episode.measured().tau_applied,
            expected,
            "step {k}: exact report"
        );
    }
}

#[test]
fn the_ripple_moves_the_plant_and_the_drive_reports_the_motor_torque() {
    let rippled = Realism {
        name: "ripple".to_owned(),
        actuators: ActuatorSpec {
            ripple: harness::JointValues::PerJoint(vec![0.2, 0.2, 0.2, 0.0, 0.0, 0.0]),
            ripple_cycles: harness::JointValues::All(202.0),
            ..ActuatorSpec::default()
        },
        ..Realism::ideal()
    };
    let h = common::ur5_setup(on(rippled), &[ControllerKind::Backstepping])
        .closed_loop()
        .clone();
    let case = common::case(1);
    let mut episode = h.episode(&case, 0, 0).unwrap();
    let command = [30.0, -40.0, 10.0, 0.0, 0.0, 0.0];
    let mut seen = Vec::new();
    for _ in 0..30 {
        let q = episode.state().q.as_slice().to_vec();
        episode.step(&command).unwrap();
        assert_eq!(
            episode.measured().tau_applied,
            command,
            "the report is the motor's"
        );
        let applied = episode.state().tau_applied.as_slice();
        assert_eq!(applied[3..], command[3..]);
        for j in 0..3 {
            let ripple = applied[j] - command[j];
            assert!(ripple.abs() <= 0.2 + 1e-12, "joint {j}: {ripple}");
            seen.push((j, q[j], ripple));
        }
    }
    // a sinusoid in q: the joint that moved sweeps its ripple, sin(202 q + φ)
    let moved: Vec<f64> = seen.iter().filter(|s| s.0 == 1).map(|s| s.2).collect();
    let spread = moved.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
        - moved.iter().cloned().fold(f64::INFINITY, f64::min);
    assert!(spread > 0.3, "the ripple follows the joint: {spread}");
}

#[test]
fn quantised_readings_are_whole_counts_and_the_log_keeps_them_beside_the_true_state() {
    let counts = 4096;
    let encoders = Realism {
        name: "encoders".to_owned(),
        sensors: SensorSpec {
            counts_per_revolution: counts,
            velocity: VelocitySource::Difference,
            ..SensorSpec::default()
        },
        ..Realism::ideal()
    };
    let quantum = std::f64::consts::TAU / counts as f64;
    let whole = |q: &[f64]| {
        q.iter()
            .all(|x| (x / quantum - (x / quantum).round()).abs() < 1e-9)
    };
    let h = common::ur5_setup(on(encoders), &[ControllerKind::Backstepping])
        .closed_loop()
        .clone();
    let case = common::case(1);
    let kind = ControllerKind::Backstepping;
    assert!(whole(h.episode(&case, 2, 0).unwrap().measured().q));
    let run = h.run_trajectory(&case, kind, 2, 0, true).unwrap();
    let log = run.log.as_ref().unwrap();
    let measured = log.measured.as_ref().expect("the readings are logged");

    // the loop replayed by hand: what the controller reads is whole counts, and is the log
    let mut read = Vec::new();
    let episode = replay(&h, &case, kind, 2, 0, |episode| {
        let m = episode.measured();
        assert!(whole(m.q), "step {}: {:?}", episode.steps_taken(), m.q);
        read.extend_from_slice(m.q);
    });
    assert_eq!(read, measured.q);
    assert_eq!(episode.metrics(), run.metrics);
    assert!(whole(&measured.q));

    // the log's `q` is the plant's state: within half a count of the reading, not on the grid
    assert_eq!(log.q.len(), measured.q.len());
    assert!(max_difference(&log.q, &measured.q) <= 0.5 * quantum * (1.0 + 1e-9));
    assert!(!whole(&log.q), "the true state is not quantised");
    assert_ne!(
        log.qd, measured.qd,
        "differenced counts are not the plant's velocity"
    );
}

/// Trajectory `index` of `case` under `kind`, the loop of [`ClosedLoop::run_trajectory`] replayed
/// by hand: the controller reads [`Episode::measured`] before each step and observes its
/// acceleration and reported torque after it; `visit` sees the episode after each step.
fn replay(
    h: &ClosedLoop,
    case: &NamedCase,
    kind: ControllerKind,
    seed: u64,
    index: u64,
    mut visit: impl FnMut(&Episode),
) -> Episode {
    let mut episode = h.episode(case, seed, index).unwrap();
    let mut controller = h.controller(case, kind, seed, index).unwrap();
    let mut tau = vec![0.0; 6];
    while !episode.is_finished() {
        let m = episode.measured();
        let (q, qd) = (m.q.to_vec(), m.qd.to_vec());
        controller
            .torque(&q, &qd, &episode.reference(), &mut tau)
            .unwrap();
        episode.step(&tau).unwrap();
        let m = episode.measured();
        controller.observe(m.qdd, m.tau_applied).unwrap();
        visit(&episode);
    }
    episode
}

#[test]
fn the_learner_and_the_observer_train_on_what_is_measured() {
    let h = common::ur5_setup(
        on(common::assets().realism("ur5").unwrap()),
        &[ControllerKind::Learned, ControllerKind::Observer],
    )
    .closed_loop()
    .clone();
    let case = common::case(2);
    let differ: Vec<&str> = [ControllerKind::Learned, ControllerKind::Observer]
        .into_iter()
        .filter(|&kind| {
            let run = h.run_trajectory(&case, kind, 3, 0, false).unwrap();
            replay(&h, &case, kind, 3, 0, |_| {}).metrics() != run.metrics
        })
        .map(ControllerKind::name)
        .collect();
    assert!(
        differ.is_empty(),
        "the harness's loop differs for {differ:?}"
    );
}

/// Backstepping that keeps every `observe` call's arguments, acceleration then torque.
struct Recording {
    inner: Backstepping,
    observed: Arc<Mutex<Vec<f64>>>,
}

impl Controller for Recording {
    fn nq(&self) -> usize {
        self.inner.nq()
    }

    fn torque(
        &mut self,
        q: &[f64],
        qd: &[f64],
        reference: &Reference<'_>,
        tau: &mut [f64],
    ) -> Result<(), ControllerError> {
        self.inner.torque(q, qd, reference, tau)
    }

    fn observe(&mut self, qdd: &[f64], tau_applied: &[f64]) -> Result<(), ControllerError> {
        let mut observed = self.observed.lock().unwrap();
        observed.extend_from_slice(qdd);
        observed.extend_from_slice(tau_applied);
        Ok(())
    }

    fn telemetry(&self) -> Telemetry<'_> {
        self.inner.telemetry()
    }
}

#[test]
fn a_controller_observes_the_measured_acceleration_and_the_reported_torque() {
    let h = common::ur5_setup(
        on(common::assets().realism("ur5").unwrap()),
        &[ControllerKind::Backstepping],
    )
    .closed_loop()
    .clone();
    let case = common::case(2);
    let observed = Arc::new(Mutex::new(Vec::new()));
    let seen = observed.clone();
    let factory: ControllerFactory = Arc::new(move |context| {
        Ok(Box::new(Recording {
            inner: Backstepping::new(context.model.clone(), context.params.gains())?,
            observed: seen.clone(),
        }) as Box<dyn Controller>)
    });
    let custom = CustomController::new("recording", factory).unwrap();
    h.run_custom(&case, &custom, "ur5", 4, 0, false).unwrap();

    let (mut measured, mut true_state) = (Vec::new(), Vec::new());
    replay(&h, &case, ControllerKind::Backstepping, 4, 0, |episode| {
        let m = episode.measured();
        measured.extend_from_slice(m.qdd);
        measured.extend_from_slice(m.tau_applied);
        let s = episode.state();
        true_state.extend_from_slice(s.qdd.as_slice());
        true_state.extend_from_slice(s.tau_applied.as_slice());
    });
    let observed = observed.lock().unwrap();
    assert_eq!(observed.len(), h.options().steps * 12);
    assert_eq!(*observed, measured);
    // every step's acceleration and torque are off the plant's: counts and report noise
    for (k, (o, t)) in observed.chunks(12).zip(true_state.chunks(12)).enumerate() {
        assert!(
            o[..6] != t[..6] && o[6..] != t[6..],
            "step {k}: {o:?} vs {t:?}"
        );
    }
}

#[test]
fn a_profiles_control_period_sets_the_steps_and_the_events_keep_their_time() {
    let dir = std::env::temp_dir().join(format!("idlearn-period-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let profile = |name: &str, period: f64| {
        let path = dir.join(format!("{name}.toml"));
        std::fs::write(
            &path,
            format!(
                "name = \"{name}\"\ncontrol_period = {period}\n[sensors]\nposition_noise = 1e-6\n"
            ),
        )
        .unwrap();
        path.display().to_string()
    };
    let request = |realism: String| harness::RunRequest {
        realism: Some(realism),
        cases: Some(vec![CaseSpec::Number(5)]),
        ..harness::RunRequest::default()
    };
    let testbed = request(profile("fast", 0.002))
        .resolve(&[ControllerKind::Backstepping])
        .unwrap();
    let h = testbed.closed_loop();
    assert_eq!((h.options().steps, h.options().duration), (2500, 5.0));
    let case = &testbed.cases()[0];
    let steps: Vec<usize> = case.case.events.iter().map(|e| e.step).collect();
    // 200 and 1300 periods of 5/1540 s: 0.649 and 4.221 s
    assert_eq!(steps, [325, 2111]);
    let run = h
        .run_trajectory(case, ControllerKind::Backstepping, 0, 0, true)
        .unwrap();
    let log = run.log.unwrap();
    assert_eq!(log.time.len(), 2500);
    assert!((log.time[0] - 0.002).abs() < 1e-15 && (log.time[2499] - 5.0).abs() < 1e-12);
    assert_eq!(log.payload_events, [(325, 2.2), (2111, 0.2)]);
    // a period that does not divide the 5 s is refused, naming the field
    let err = request(profile("odd", 0.003))
        .resolve(&[ControllerKind::Backstepping])
        .unwrap_err()
        .to_string();
    assert!(err.contains("control_period"), "{err}");
    // options built by hand must run at the profile's period
    let fast = common::assets().realism(&profile("fast", 0.002)).unwrap();
    let err = ClosedLoop::new(common::ur5().model.clone(), on(fast.clone())).unwrap_err();
    assert!(err.to_string().contains("control_period"), "{err}");
    let options = RunOptions::default().with_realism(fast).unwrap();
    assert_eq!(options.steps, 2500);
    ClosedLoop::new(common::ur5().model.clone(), options).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Backstepping (paper eq. 14) on the model its context gives, keeping that model's armature.
fn context_backstepping(seen: Arc<Mutex<Vec<f64>>>) -> CustomController {
    let factory: ControllerFactory = Arc::new(move |context| {
        seen.lock()
            .unwrap()
            .clone_from(&context.model.armature().to_vec());
        Ok(Box::new(Backstepping::new(
            context.model.clone(),
            context.params.gains(),
        )?) as Box<dyn Controller>)
    });
    CustomController::new("context-backstepping", factory).unwrap()
}

#[test]
fn the_model_based_controllers_get_the_profiles_armature_and_can_be_denied_it() {
    // the shipped profile, its model given the plant's nominal armature
    let mut profile = common::assets().realism("ur5").unwrap();
    let nominal = profile.plant.armature.clone();
    profile.model.armature = Some(nominal.clone());
    let case = common::case(2);
    let run = |options: RunOptions| {
        let h = common::ur5_setup(options, &[ControllerKind::Backstepping])
            .closed_loop()
            .clone();
        let seen = Arc::new(Mutex::new(Vec::new()));
        let custom = h
            .run_custom(
                &case,
                &context_backstepping(seen.clone()),
                "ur5",
                1,
                0,
                false,
            )
            .unwrap();
        let builtin = h
            .run_trajectory(&case, ControllerKind::Backstepping, 1, 0, false)
            .unwrap();
        let armature = seen.lock().unwrap().clone();
        (custom.metrics, builtin.metrics, armature)
    };
    // with the profile's [model]: the context's model carries the nominal armature, and the
    // built-in backstepping is backstepping on that model, bit for bit
    let (custom, builtin, armature) = run(on(profile.clone()));
    assert_eq!(armature, nominal.expand(6, "armature").unwrap());
    assert_eq!(custom, builtin);
    // denied it: the URDF's model, no armature, and another run
    let mut denied = on(profile.clone());
    denied.params.model_armature = false;
    let (custom_off, builtin_off, armature_off) = run(denied);
    assert_eq!(armature_off, [0.0; 6]);
    assert_eq!(custom_off, builtin_off);
    assert_ne!(builtin_off, builtin);
    // the model knows the rotor only where the plant has it: not on the sensors alone
    let (_, _, sensors) = run(on(profile.only(Effect::Sensors)));
    assert_eq!(sensors, [0.0; 6]);
    let (_, _, plant) = run(on(profile.only(Effect::Plant)));
    assert_eq!(plant, nominal.expand(6, "armature").unwrap());
}
