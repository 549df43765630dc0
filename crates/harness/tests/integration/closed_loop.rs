//! The closed loop on the Rapier plant: tracking bounds, logs, determinism and data collection.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use crate::common;

use harness::mcap_log::RunStatus;
use harness::{
    Case, ClosedLoop, CollectFeedback, CollectOptions, ControllerKind, Dataset, Episode,
    HarnessError, JointValues, LogTo, NamedCase, PayloadEvent, PayloadSpec, RunOptions,
    TrackingAccumulator,
};

fn harness() -> ClosedLoop {
    common::shipped(RunOptions::default())
}

#[test]
fn backstepping_with_the_exact_model_tracks_case_1() {
    // Measured over trajectories 0..3 of seed 1: RMS tool error 2.2e-5 to 8.8e-5 m, final
    // error below 2e-5 m; the bounds leave a factor of about 2.
    let h = harness();
    let case = common::case(1);
    for i in 0..3 {
        let r = h
            .run_trajectory(&case, ControllerKind::Backstepping, 1, i, false)
            .unwrap();
        assert!(
            r.metrics.rms_tool_error < 2e-4,
            "trajectory {i}: {:e}",
            r.metrics.rms_tool_error
        );
        assert!(
            r.metrics.final_tool_error < 5e-5,
            "trajectory {i}: {:e}",
            r.metrics.final_tool_error
        );
        assert_eq!(r.saturated_steps, 0);
    }
}

#[test]
fn an_unknown_payload_degrades_backstepping() {
    // the same trajectory with 2 kg instead of the 0.2 kg the controller assumes
    let h = harness();
    let case_1_on_case_2s_trajectory = NamedCase {
        id: 2,
        ..common::case(1)
    };
    let known = h
        .run_trajectory(
            &case_1_on_case_2s_trajectory,
            ControllerKind::Backstepping,
            1,
            0,
            false,
        )
        .unwrap();
    let unknown = h
        .run_trajectory(&common::case(2), ControllerKind::Backstepping, 1, 0, false)
        .unwrap();
    assert_eq!(known.start, unknown.start);
    assert!(unknown.metrics.rms_tool_error > 100.0 * known.metrics.rms_tool_error);
}

#[test]
fn the_saturated_step_count_is_the_steps_commanding_beyond_an_effort_limit() {
    // learning from scratch on case 2 (seed 1, trajectory 0) pushes some joints to their limits
    let h = harness();
    let r = h
        .run_trajectory(&common::case(2), ControllerKind::Scratch, 1, 0, true)
        .unwrap();
    let log = r.log.as_ref().unwrap();
    let limits: Vec<f64> = h.model().bodies().iter().map(|b| b.limits.effort).collect();
    let beyond = log
        .tau_command
        .chunks(log.nq)
        .filter(|tau| tau.iter().zip(&limits).any(|(t, l)| t.abs() > *l))
        .count();
    assert!(beyond > 0, "no step saturates: the check would be empty");
    assert_eq!(r.saturated_steps, beyond);
}

#[test]
fn a_non_finite_torque_on_the_plant_is_a_divergence_and_a_wrong_length_is_not() {
    // a controller whose torque turns NaN has lost the arm (a benchmark result); a torque of
    // the wrong length, or a NaN the model rejects before the plant, is a bug of the caller
    let mut plant = sim::Plant::new(&common::ur5().model, sim::PlantConfig::default()).unwrap();
    let nan = HarnessError::from(
        plant
            .step(&[0.0, f64::NAN, 0.0, 0.0, 0.0, 0.0])
            .unwrap_err(),
    );
    assert!(nan.is_divergence(), "{nan}");
    let in_run = HarnessError::InRun {
        run: "a run".to_owned(),
        source: Box::new(nan),
    };
    assert!(in_run.is_divergence(), "{in_run}");
    let short = HarnessError::from(plant.step(&[0.0; 5]).unwrap_err());
    assert!(!short.is_divergence(), "{short}");
    let model = sim::SimError::from(
        common::ur5()
            .model
            .set_gravity(nalgebra::Vector3::new(0.0, 0.0, f64::NAN))
            .unwrap_err(),
    );
    assert!(!HarnessError::from(model).is_divergence());
}

#[test]
fn a_lost_runs_error_says_how_its_log_ended() {
    // case 2 with a payload of 500 kg that backstepping does not know: it loses the arm
    let mut heavy = common::case(2);
    heavy.case.payload.mass = 500.0;
    let setup = common::ur5_setup(RunOptions::default(), &[ControllerKind::Backstepping]);
    let dir = std::env::temp_dir().join(format!("idlearn-lost-run-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for (stop, ended) in [(false, "failed"), (true, "interrupted")] {
        let path = dir.join(format!("{ended}.mcap"));
        let asked = move || stop;
        let log = Some(LogTo {
            path: &path,
            stop: &asked,
        });
        let err = setup
            .run(&heavy, ControllerKind::Backstepping, 0, 0, false, log)
            .unwrap_err();
        assert!(err.is_divergence(), "{err}");
        let HarnessError::Logged {
            log, ended: end, ..
        } = &err
        else {
            panic!("no log named: {err}")
        };
        assert_eq!((log, end.name()), (&path, ended));
        assert!(matches!(end, RunStatus::Failed(_)) != stop);
        assert!(
            err.to_string().ends_with(&format!("marked {ended}")),
            "{err}"
        );
        assert!(path.is_file(), "a finished file, not a `.part`");
    }
}

#[test]
fn the_log_reproduces_the_metrics_and_the_payload_schedule() {
    let h = harness();
    let case = common::case(5);
    let r = h
        .run_trajectory(&case, ControllerKind::Backstepping, 3, 0, true)
        .unwrap();
    let log = r.log.as_ref().unwrap();
    let (nq, steps) = (log.nq, log.steps());
    assert_eq!((nq, steps), (6, 1540));
    assert!((log.time[steps - 1] - 5.0).abs() < 1e-12);
    for column in [
        &log.q,
        &log.qd,
        &log.qdd,
        &log.q_desired,
        &log.tau_command,
        &log.tau_applied,
        &log.offset,
    ] {
        assert_eq!(column.len(), steps * nq);
    }
    // recompute the Table III error from the logged positions
    let mut acc = TrackingAccumulator::new(nq);
    for k in 0..steps {
        let p = |v: &[f64]| [v[3 * k], v[3 * k + 1], v[3 * k + 2]];
        acc.push(
            &p(&log.p_desired),
            &p(&log.p_actual),
            &log.q_desired[k * nq..(k + 1) * nq],
            &log.q[k * nq..(k + 1) * nq],
        );
    }
    assert_eq!(acc.finish(), r.metrics);
    // the desired motion ends at the target, at rest
    assert_eq!(&log.q_desired[(steps - 1) * nq..], r.target.as_slice());
    assert!(log.qd_desired[(steps - 1) * nq..].iter().all(|v| *v == 0.0));
    // the measured acceleration is the finite difference of the logged velocities
    let dt = 5.0 / 1540.0;
    for k in 1..steps {
        for j in 0..nq {
            let fd = (log.qd[k * nq + j] - log.qd[(k - 1) * nq + j]) / dt;
            assert!((fd - log.qdd[k * nq + j]).abs() < 1e-9 * (1.0 + fd.abs()));
        }
    }
    assert_eq!(log.payload_events, vec![(200, 2.2), (1300, 0.2)]);
}

#[test]
fn a_payload_event_at_or_past_the_runs_end_is_refused_naming_the_runs_length() {
    // a run of 1540 steps ends before an event at step 1540; its last step, 1539, takes one
    let h = harness();
    let with_event = |step| {
        let mut case = common::case(5);
        let payload = PayloadSpec::point_mass(5.0);
        case.case.events.push(PayloadEvent { step, payload });
        h.run_trajectory(&case, ControllerKind::Backstepping, 3, 0, true)
    };
    for step in [1540, 2000] {
        let err = with_event(step).unwrap_err().error;
        assert!(
            matches!(err, HarnessError::EventAfterRun { step: s, steps: 1540, .. } if s == step),
            "{err:?}"
        );
        let message = err.to_string();
        for name in [&format!("step {step}"), "1540 steps", "0 to 1539"] {
            assert!(message.contains(name), "`{message}` does not name {name}");
        }
    }
    let last = with_event(1539).unwrap();
    let events = last.log.as_ref().unwrap().payload_events.clone();
    assert_eq!(events, vec![(200, 2.2), (1300, 0.2), (1539, 5.0)]);
}

#[test]
fn same_seed_same_run_other_seed_other_run() {
    let h = harness();
    let case = common::case(4);
    let a = h
        .run_trajectory(&case, ControllerKind::OffsetOnly, 9, 1, true)
        .unwrap();
    let b = h
        .run_trajectory(&case, ControllerKind::OffsetOnly, 9, 1, true)
        .unwrap();
    let c = h
        .run_trajectory(&case, ControllerKind::OffsetOnly, 10, 1, false)
        .unwrap();
    assert_eq!(a, b);
    assert_ne!(a.start, c.start);
    assert_ne!(a.metrics, c.metrics);
}

#[test]
fn collection_is_deterministic_and_consistent_with_inverse_dynamics() {
    let h = harness();
    let options = CollectOptions {
        trajectories: 2,
        ..CollectOptions::paper(&common::assets(), &common::ur5(), 4).unwrap()
    };
    let a = h.collect(&options).unwrap();
    let b = h.collect(&options).unwrap();
    assert_eq!(a, b);
    assert_eq!(a.len(), 2 * 1540);
    let other = h
        .collect(&CollectOptions {
            seed: 5,
            ..options.clone()
        })
        .unwrap();
    assert_ne!(a.q, other.q);

    // round trip through the file format, the same bytes for the same data
    let bytes = a.to_safetensors().unwrap();
    assert_eq!(bytes, b.to_safetensors().unwrap());
    let back = Dataset::from_safetensors(&bytes, std::path::Path::new("mem")).unwrap();
    assert_eq!(back, a);
    assert_eq!(back.metadata["samples"], "3080");

    assert_rows_are_inverse_dynamics(&h, &options.case, &a);
}

/// Each row is one step: the torque applied from (q, qd) produced the measured qdd, so the
/// nominal inverse dynamics (case 1: the plant's own model) reproduce the torque up to the
/// finite-difference error of qdd (first order in dt). Misaligned columns (q after the step,
/// say) would break this by orders of magnitude.
fn assert_rows_are_inverse_dynamics(h: &ClosedLoop, case: &Case, a: &Dataset) {
    let mut model = h.model().clone();
    model.set_payload(case.payload.to_payload()).unwrap();
    let mut data = dynamics::Data::new(&model);
    let (mut worst, mut scale) = (0.0f64, 0.0f64);
    for i in 0..a.len() {
        let row = |v: &[f64]| v[i * 6..(i + 1) * 6].to_vec();
        let tau = dynamics::rnea(&model, &mut data, &row(&a.q), &row(&a.qd), &row(&a.qdd)).unwrap();
        for j in 0..6 {
            worst = worst.max((tau[j] - a.tau[i * 6 + j]).abs());
            scale = scale.max(a.tau[i * 6 + j].abs());
        }
    }
    // measured: 7.2e-3 N·m against torques up to 29 N·m (2.5e-4 relative)
    assert!(
        worst < 1e-3 * scale,
        "worst residual {worst:e} N·m, largest torque {scale:e} N·m"
    );
}

#[test]
fn dithered_collection_varies_the_acceleration_but_tracks_the_same_paths() {
    let h = harness();
    let plain = CollectOptions {
        trajectories: 2,
        feedback: CollectFeedback::Backstepping,
        ..CollectOptions::paper(&common::assets(), &common::ur5(), 6).unwrap()
    };
    let sigma = 2.0;
    let dithered = CollectOptions {
        dither: sigma,
        ..plain.clone()
    };
    let (a, b) = (h.collect(&plain).unwrap(), h.collect(&dithered).unwrap());
    assert_eq!(b, h.collect(&dithered).unwrap(), "the dither is seeded");
    assert_eq!(b.metadata["dither"], "2");
    assert_rows_are_inverse_dynamics(&h, &dithered.case, &b);
    // the acceleration now varies around the plain run's by at least the order of sigma
    // (measured 8.2 rad/s² RMS: M⁻¹·diag(M̂) amplifies the wrists' share) ...
    let rms = |x: &[f64], y: &[f64]| {
        (x.iter().zip(y).map(|(u, v)| (u - v).powi(2)).sum::<f64>() / x.len() as f64).sqrt()
    };
    let qdd_spread = rms(&a.qdd, &b.qdd);
    assert!(qdd_spread > 0.3 * sigma, "qdd spread {qdd_spread:e}");
    // ... while the feedback keeps the arm near the same quintics (measured 3.7e-2 rad at most)
    let worst_q =
        a.q.iter()
            .zip(&b.q)
            .map(|(u, v)| (u - v).abs())
            .fold(0.0, f64::max);
    assert!(worst_q < 0.1, "largest joint deviation {worst_q:e} rad");
}

#[test]
fn a_stride_keeps_every_nth_step_of_the_same_collection() {
    let h = harness();
    let every = CollectOptions {
        trajectories: 2,
        ..CollectOptions::paper(&common::assets(), &common::ur5(), 6).unwrap()
    };
    let all = h.collect(&every).unwrap();
    let strided = h
        .collect(&CollectOptions {
            stride: 7,
            ..every.clone()
        })
        .unwrap();
    assert_eq!(strided.len(), 2 * 220);
    assert_eq!(strided.metadata["stride"], "7");
    for (k, row) in (0..2 * 1540).filter(|i| (i % 1540) % 7 == 0).enumerate() {
        assert_eq!(strided.q[6 * k..6 * k + 6], all.q[6 * row..6 * row + 6]);
        assert_eq!(strided.tau[6 * k..6 * k + 6], all.tau[6 * row..6 * row + 6]);
    }
    assert!(h.collect(&CollectOptions { stride: 0, ..every }).is_err());
}

#[test]
fn a_window_runs_part_of_each_quintic_from_its_desired_state() {
    let h = harness();
    let whole = CollectOptions {
        trajectories: 3,
        feedback: CollectFeedback::Backstepping,
        ..CollectOptions::paper(&common::assets(), &common::ur5(), 6).unwrap()
    };
    let all = h.collect(&whole).unwrap();
    // a window of every step is the whole trajectory, bit for bit
    let every = CollectOptions {
        window: Some(1540),
        ..whole.clone()
    };
    assert_eq!(h.collect(&every).unwrap().tau, all.tau);

    let (window, stride) = (100, 4);
    let options = CollectOptions {
        window: Some(window),
        stride,
        ..whole.clone()
    };
    let windows = h.collect(&options).unwrap();
    assert_eq!(
        windows,
        h.collect(&options).unwrap(),
        "the windows are seeded"
    );
    let rows = window / stride;
    assert_eq!(windows.len(), 3 * rows);
    assert_eq!(windows.metadata["window"], "100");
    assert_eq!(all.metadata["window"], "1540");
    assert_rows_are_inverse_dynamics(&h, &options.case, &windows);

    // Each window is a stretch of its whole trajectory: its first state is the desired state
    // at the window's first step, which the whole run (tracking the same quintic closely) passes
    // within its tracking error, and so is every later row, 4 steps apart.
    let distance = |a: &Dataset, i: usize, b: &Dataset, k: usize| {
        (0..6)
            .map(|j| {
                (a.q[6 * i + j] - b.q[6 * k + j]).abs()
                    + 0.1 * (a.qd[6 * i + j] - b.qd[6 * k + j]).abs()
            })
            .fold(0.0, f64::max)
    };
    let mut firsts = Vec::new();
    for t in 0..3 {
        let first = (0..=1540 - window)
            .min_by(|&k, &l| {
                let (dk, dl) = (
                    distance(&windows, t * rows, &all, t * 1540 + k),
                    distance(&windows, t * rows, &all, t * 1540 + l),
                );
                dk.total_cmp(&dl)
            })
            .unwrap();
        for r in 0..rows {
            let d = distance(&windows, t * rows + r, &all, t * 1540 + first + stride * r);
            assert!(
                d < 1e-3,
                "window {t}, row {r}: {d:e} from the whole run's step"
            );
        }
        firsts.push(first);
    }
    // the windows start at different, not all initial, steps (at rest only at step 0)
    assert!(
        firsts.iter().any(|&k| k > 0) && firsts[0] != firsts[1],
        "{firsts:?}"
    );

    // the last possible start of a long window: every draw must keep it on the trajectory
    let long = CollectOptions {
        window: Some(1500),
        stride: 1500,
        ..whole.clone()
    };
    assert_eq!(h.collect(&long).unwrap().len(), 3);

    for bad in [0, 1541] {
        let err = h
            .collect(&CollectOptions {
                window: Some(bad),
                ..whole.clone()
            })
            .unwrap_err();
        assert!(
            matches!(err, HarnessError::InvalidWindow { end, steps: 1540, .. } if end == bad),
            "{err}"
        );
    }
}

#[test]
fn an_episode_window_is_checked_and_starts_on_the_desired_state() {
    let h = harness();
    let substeps = h.options().substeps;
    let case = common::case(1);
    let trajectory = h.trajectory(case.id, 0, 0).unwrap();
    let over = |case: &NamedCase, steps: std::ops::Range<usize>| {
        let trajectory = h.trajectory(case.id, 0, 0).unwrap();
        Episode::over(h.model(), &case.case, trajectory, substeps, steps)
    };
    for bad in [10..10, 0..1541, 1500..1541] {
        let err = over(&case, bad).unwrap_err();
        assert!(
            matches!(err, HarnessError::InvalidWindow { steps: 1540, .. }),
            "{err}"
        );
    }
    // a window of every step is the whole episode, step for step
    let tau = [0.0; 6];
    let mut whole = Episode::new(h.model(), &case.case, trajectory, substeps).unwrap();
    let mut all = over(&case, 0..1540).unwrap();
    for _ in 0..20 {
        whole.step(&tau).unwrap();
        all.step(&tau).unwrap();
        assert_eq!(whole.state().q, all.state().q);
        assert_eq!(whole.state().qd, all.state().qd);
    }
    // a later window starts on the desired state of its first step, moving, and ends after
    // its last
    let mut window = over(&case, 700..760).unwrap();
    assert_eq!(window.steps_taken(), 700);
    assert_eq!(window.state().q.as_slice(), window.reference().q);
    assert_eq!(window.state().qd.as_slice(), window.reference().qd);
    assert!(window.reference().qd.iter().any(|v| v.abs() > 1e-2));
    for _ in 0..60 {
        assert!(!window.is_finished());
        window.step(&tau).unwrap();
    }
    assert!(window.is_finished());
    assert!(matches!(
        window.step(&tau),
        Err(HarnessError::EpisodeFinished { .. })
    ));
    // case 5 picks its payload up at step 200: a window across the pick carries it afterwards,
    // and one that starts later carries it from its first step
    let case5 = common::case(5);
    let (before, after) = (
        case5.case.payload_at(150).mass,
        case5.case.payload_at(259).mass,
    );
    assert_ne!(before, after);
    let mut across = over(&case5, 150..260).unwrap();
    assert_eq!(across.payload_mass(), before);
    for _ in 150..260 {
        across.step(&tau).unwrap();
    }
    assert_eq!(across.payload_mass(), after);
    assert_eq!(over(&case5, 400..460).unwrap().payload_mass(), after);
}

#[test]
fn an_episode_plant_has_its_cases_friction_and_damping() {
    // From rest, gravity compensated, the base joint (its axis vertical: no gravity torque) is
    // pushed by 0.3 N·m: below case 3's Coulomb friction there (0.173 · 3 N·m) it stays, and with
    // the friction taken out it turns. Case 4's viscous damping slows the same push above the
    // friction against the same case without damping.
    let h = harness();
    let substeps = h.options().substeps;
    let base_speed = |case: &Case, push: f64| {
        let trajectory = h.trajectory(3, 0, 0).unwrap();
        let mut model = h.model().clone();
        model.set_payload(case.payload_at(0).to_payload()).unwrap();
        let mut data = dynamics::Data::new(&model);
        let mut episode = Episode::new(h.model(), case, trajectory, substeps).unwrap();
        for _ in 0..100 {
            let q = episode.state().q.as_slice().to_vec();
            let mut tau = dynamics::rnea(&model, &mut data, &q, &[0.0; 6], &[0.0; 6])
                .unwrap()
                .clone();
            tau[0] += push;
            episode.step(tau.as_slice()).unwrap();
        }
        episode.state().qd[0].abs()
    };
    let case3 = common::case(3).case;
    let frictionless = Case {
        friction: JointValues::All(0.0),
        ..case3.clone()
    };
    let (held, turning) = (base_speed(&case3, 0.3), base_speed(&frictionless, 0.3));
    assert!(
        held < 1e-6 && turning > 1e-2,
        "{held:e} rad/s with friction, {turning:e} without"
    );
    let case4 = common::case(4).case;
    let undamped = Case {
        damping: JointValues::All(0.0),
        ..case4.clone()
    };
    let (damped, free) = (base_speed(&case4, 2.0), base_speed(&undamped, 2.0));
    assert!(
        damped < 0.9 * free,
        "{damped:e} rad/s with damping, {free:e} without"
    );
}
