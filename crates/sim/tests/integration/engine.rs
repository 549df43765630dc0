//! A plant around another engine ([`EnginePlant`]): with Rapier itself as the engine it reports
//! the Rapier plant's steps bit for bit (the clamp, the measured acceleration, the tool pose and
//! the guard are the same code); an engine of exact dynamics tracks the Rapier plant to its
//! integration error; an engine's failure or non-finite state is the engine's error, a runaway
//! speed the arm's divergence.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::sync::{Arc, Mutex};

use dynamics::{ArgumentError, Data, Model, Payload};
use nalgebra::Vector3;
use sim::{Engine, EnginePlant, Plant, PlantConfig, SimError, SpeedGuard};

use crate::common::{rk4, uniform, ur5};

/// Rapier as an engine: the Rapier plant stepped with the torque the engine plant applied,
/// which it keeps in `given`.
struct RapierEngine(Plant, Arc<Mutex<Vec<f64>>>);

impl Engine for RapierEngine {
    fn name(&self) -> &str {
        "rapier"
    }

    fn reset(&mut self, q: &[f64], qd: &[f64]) -> Result<(), String> {
        self.0.reset(q, qd).map(drop).map_err(|e| e.to_string())
    }

    fn set_payload(&mut self, payload: &Payload) -> Result<(), String> {
        self.0.set_payload(payload).map_err(|e| e.to_string())
    }

    fn step(&mut self, tau: &[f64], q: &mut [f64], qd: &mut [f64]) -> Result<(), String> {
        if let Ok(mut given) = self.1.lock() {
            given.clear();
            given.extend_from_slice(tau);
        }
        let state = self.0.step(tau).map_err(|e| e.to_string())?;
        q.copy_from_slice(state.q.as_slice());
        qd.copy_from_slice(state.qd.as_slice());
        Ok(())
    }
}

/// The exact dynamics: RK4 on `forward_dynamics` over the period, an integrator independent of
/// Rapier's.
struct ExactEngine {
    model: Model,
    data: Data,
    q: Vec<f64>,
    qd: Vec<f64>,
    dt: f64,
}

impl Engine for ExactEngine {
    fn name(&self) -> &str {
        "rk4"
    }

    fn reset(&mut self, q: &[f64], qd: &[f64]) -> Result<(), String> {
        self.q.copy_from_slice(q);
        self.qd.copy_from_slice(qd);
        Ok(())
    }

    fn set_payload(&mut self, payload: &Payload) -> Result<(), String> {
        self.model.set_payload(*payload).map_err(|e| e.to_string())
    }

    fn step(&mut self, tau: &[f64], q: &mut [f64], qd: &mut [f64]) -> Result<(), String> {
        let (q_next, qd_next) = rk4(
            &self.model,
            &mut self.data,
            &self.q,
            &self.qd,
            tau,
            self.dt,
            8,
        );
        self.q.copy_from_slice(q_next.as_slice());
        self.qd.copy_from_slice(qd_next.as_slice());
        q.copy_from_slice(&self.q);
        qd.copy_from_slice(&self.qd);
        Ok(())
    }
}

/// Returns `value` in `q[joint]` from step `from` on, and fails (with a message) at `fail_at`.
struct FaultyEngine {
    steps: u64,
    nan_from: u64,
    speed_from: u64,
    fail_at: u64,
}

impl Engine for FaultyEngine {
    fn name(&self) -> &str {
        "faulty"
    }

    fn reset(&mut self, _: &[f64], _: &[f64]) -> Result<(), String> {
        self.steps = 0;
        Ok(())
    }

    fn set_payload(&mut self, payload: &Payload) -> Result<(), String> {
        if payload.mass > 10.0 {
            return Err("too heavy".to_owned());
        }
        Ok(())
    }

    fn step(&mut self, _: &[f64], q: &mut [f64], qd: &mut [f64]) -> Result<(), String> {
        let k = self.steps;
        self.steps += 1;
        if k == self.fail_at {
            return Err("the solver gave up".to_owned());
        }
        if k >= self.nan_from {
            q[2] = f64::NAN;
        }
        if k >= self.speed_from {
            qd[1] = 1e3;
        }
        Ok(())
    }
}

fn config() -> PlantConfig {
    PlantConfig::frictionless(6)
}

#[test]
fn rapier_as_an_engine_gives_the_rapier_plants_steps_bit_for_bit() {
    let model = ur5();
    let mut direct = Plant::new(&model, config()).unwrap();
    let given = Arc::new(Mutex::new(Vec::new()));
    let engine = RapierEngine(Plant::new(&model, config()).unwrap(), given.clone());
    let mut wrapped =
        EnginePlant::new(&model, config().dt, SpeedGuard::default(), Box::new(engine)).unwrap();
    let mut rng = crate::common::rng(11);
    let q0 = uniform(&mut rng, 6, 1.0);
    direct.reset(&q0, &[0.0; 6]).unwrap();
    wrapped.reset(&q0, &[0.0; 6]).unwrap();
    assert_eq!(wrapped.state().q, direct.state().q);
    let payload = Payload::point_mass(1.5, Vector3::new(0.0, 0.0, 0.04));
    let mut data = Data::new(&model);
    let mut saturated_steps = 0;
    for k in 0..60 {
        if k == 20 {
            direct.set_payload(&payload).unwrap();
            wrapped.set_payload(&payload).unwrap();
        }
        // near the hold torque, every 7th step the base past its 150 N·m effort limit
        let hold = dynamics::rnea(
            &model,
            &mut data,
            direct.state().q.as_slice(),
            &[0.0; 6],
            &[0.0; 6],
        )
        .unwrap();
        let noise = uniform(&mut rng, 6, 1.0);
        let scale = [5.0, 5.0, 3.0, 0.5, 0.5, 0.01];
        let mut tau: Vec<f64> = (0..6).map(|i| hold[i] + scale[i] * noise[i]).collect();
        if k % 7 == 0 {
            tau[0] = 400.0;
        }
        let expected = direct.step(&tau).unwrap().clone();
        let got = wrapped.step(&tau).unwrap();
        assert_eq!(got.q, expected.q, "step {k}");
        assert_eq!(got.qd, expected.qd, "step {k}");
        assert_eq!(got.qdd, expected.qdd, "step {k}");
        assert_eq!(got.tau_applied, expected.tau_applied, "step {k}");
        assert_eq!(got.saturated, expected.saturated, "step {k}");
        // the engine is handed the clamped torque, not the command
        assert_eq!(
            given.lock().unwrap().as_slice(),
            expected.tau_applied.as_slice()
        );
        assert_eq!((got.time, got.step), (expected.time, expected.step));
        let gap = (got.world_from_tool.translation.vector
            - expected.world_from_tool.translation.vector)
            .norm();
        assert!(gap < 1e-12, "tool pose by FK vs Rapier's: {gap:e} m");
        saturated_steps += usize::from(got.any_saturated());
    }
    assert!(
        saturated_steps > 0,
        "some commands were past the effort limits"
    );
    assert_eq!(wrapped.payload(), direct.payload());
}

#[test]
fn an_engine_of_exact_dynamics_tracks_rapier_to_its_integration_error() {
    let model = ur5();
    let dt = config().dt;
    let engine = ExactEngine {
        data: Data::new(&model),
        model: model.clone(),
        q: vec![0.0; 6],
        qd: vec![0.0; 6],
        dt,
    };
    let mut exact = EnginePlant::new(&model, dt, SpeedGuard::default(), Box::new(engine)).unwrap();
    let mut rapier = Plant::new(&model, config()).unwrap();
    let mut rng = crate::common::rng(5);
    let q0 = uniform(&mut rng, 6, 1.0);
    exact.reset(&q0, &[0.0; 6]).unwrap();
    rapier.reset(&q0, &[0.0; 6]).unwrap();
    let mut data = Data::new(&model);
    let hold = dynamics::rnea(&model, &mut data, &q0, &[0.0; 6], &[0.0; 6])
        .unwrap()
        .as_slice()
        .to_vec();
    for _ in 0..100 {
        // a push a few times each joint's hold-torque scale, wrist 3's least
        let push = [2.0, 2.0, 1.0, 0.1, 0.1, 0.002];
        let tau: Vec<f64> = hold.iter().zip(push).map(|(t, p)| t + p).collect();
        exact.step(&tau).unwrap();
        rapier.step(&tau).unwrap();
    }
    let (a, b) = (exact.state(), rapier.state());
    let drift = (&a.q - &b.q).norm();
    let moved = (&b.q - nalgebra::DVector::from_vec(q0)).norm();
    // Rapier's semi-implicit Euler at 4 substeps is first order: well under 1 % of the motion
    assert!(moved > 0.05, "the arm moved {moved} rad");
    assert!(drift < 1e-2 * moved, "drift {drift:e} of {moved:e} rad");
    assert!(drift > 0.0, "two integrators agree only to their error");
}

#[test]
fn an_engines_failure_is_its_own_and_a_runaway_speed_is_a_divergence() {
    let model = ur5();
    let dt = config().dt;
    let faulty = |nan_from, speed_from, fail_at| {
        let engine = FaultyEngine {
            steps: 0,
            nan_from,
            speed_from,
            fail_at,
        };
        let mut plant =
            EnginePlant::new(&model, dt, SpeedGuard::default(), Box::new(engine)).unwrap();
        plant.reset(&[0.0; 6], &[0.0; 6]).unwrap();
        plant
    };
    let step_until_error = |plant: &mut EnginePlant| {
        (0..10)
            .find_map(|_| plant.step(&[0.0; 6]).err())
            .expect("an error")
    };
    let mut nan = faulty(3, u64::MAX, u64::MAX);
    let err = step_until_error(&mut nan);
    assert!(
        matches!(&err, SimError::EngineFailed { engine, step: Some(3), reason }
            if engine == "faulty" && reason.contains("q[2] = NaN")),
        "{err}"
    );
    assert_eq!(
        err.to_string(),
        "engine `faulty` failed at step 3: it returned q[2] = NaN"
    );
    let mut failing = faulty(u64::MAX, u64::MAX, 2);
    let err = step_until_error(&mut failing);
    assert_eq!(
        err.to_string(),
        "engine `faulty` failed at step 2: the solver gave up"
    );
    let mut runaway = faulty(u64::MAX, 4, u64::MAX);
    let err = step_until_error(&mut runaway);
    assert!(
        matches!(
            &err,
            SimError::Diverged {
                step: 5,
                quantity: "qd",
                ..
            }
        ),
        "{err}"
    );
    assert!(matches!(
        runaway.step(&[0.0; 6]),
        Err(SimError::ResetRequired { step: 5 })
    ));
    runaway.reset(&[0.0; 6], &[0.0; 6]).unwrap();
    let heavy = Payload::point_mass(11.0, Vector3::zeros());
    assert_eq!(
        runaway.set_payload(&heavy).unwrap_err().to_string(),
        "engine `faulty` failed: too heavy"
    );
    assert!(matches!(
        runaway.step(&[0.0; 5]),
        Err(SimError::Argument(ArgumentError::SizeMismatch { what, .. })) if what == "tau"
    ));
    assert!(matches!(
        runaway.reset(&[f64::NAN; 6], &[0.0; 6]),
        Err(SimError::Argument(ArgumentError::NonFinite { what, .. })) if what == "q"
    ));
    assert!(matches!(
        EnginePlant::new(
            &model,
            0.0,
            SpeedGuard::default(),
            Box::new(RapierEngine(
                Plant::new(&model, config()).unwrap(),
                Arc::default()
            ))
        ),
        Err(SimError::InvalidConfig { what: "dt", .. })
    ));
}
