//! A frictionless, undamped, unactuated UR5 conserves its total energy; the plant's integrator
//! changes it by a bounded amount, measured here.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::common;

use common::ur5;
use dynamics::{Data, Model};
use nalgebra::DVector;
use sim::{Plant, PlantConfig, SpeedGuard};

/// Kinetic energy `½ qdᵀ M(q) qd` (CRBA) plus potential energy `−Σ m_i g·c_i` of the
/// world-frame centres of mass (forward kinematics), both from the dynamics crate.
fn total_energy(model: &Model, data: &mut Data, q: &[f64], qd: &[f64]) -> (f64, f64) {
    let qd = DVector::from_column_slice(qd);
    let m = dynamics::crba(model, data, q).unwrap();
    let kinetic = 0.5 * qd.dot(&(m * &qd));
    dynamics::forward_kinematics(model, data, q).unwrap();
    let potential: f64 = (0..model.nq())
        .map(|i| {
            let inertia = model.body_inertia(i);
            let com = data.world_from_body[i].transform_point(&inertia.com.into());
            -inertia.mass * model.gravity().dot(&com.coords)
        })
        .sum();
    (kinetic, potential)
}

/// Largest `|E(t) − E(0)|` over a 5 s unactuated swing from rest at `q0`, relative to the
/// largest kinetic energy reached (the energy that sloshes between kinetic and potential).
fn swing_energy_error(q0: &[f64; 6], substeps: usize) -> f64 {
    let model = ur5();
    let mut data = Data::new(&model);
    // light wrists whip around fast in a free swing; that is the motion, not a divergence
    let config = PlantConfig {
        substeps,
        speed_guard: SpeedGuard::Uniform(f64::INFINITY),
        ..PlantConfig::frictionless(6)
    };
    let mut plant = Plant::new(&model, config).unwrap();
    plant.reset(q0, &[0.0; 6]).unwrap();
    let (k0, p0) = total_energy(&model, &mut data, q0, &[0.0; 6]);
    let (mut worst, mut max_kinetic): (f64, f64) = (0.0, 0.0);
    let steps = (5.0_f64 / plant.dt()).round() as usize;
    for _ in 0..steps {
        let s = plant.step(&[0.0; 6]).unwrap();
        let (k, p) = total_energy(&model, &mut data, s.q.as_slice(), s.qd.as_slice());
        worst = worst.max((k + p - k0 - p0).abs());
        max_kinetic = max_kinetic.max(k);
    }
    eprintln!(
        "q0 {q0:?}, {substeps} substeps: max |E − E0| = {worst:.3e} J = {:.2e} of the peak kinetic energy {max_kinetic:.3} J",
        worst / max_kinetic
    );
    assert!(max_kinetic > 0.5, "the arm swings ({max_kinetic} J)");
    worst / max_kinetic
}

/// The arm hanging below its base (no contacts, so it may), every joint 0.3 rad off.
const HANGING_SWING: [f64; 6] = [0.3, 1.27, 0.3, -1.64, 1.87, -0.3];

#[test]
fn free_swing_conserves_energy_to_first_order() {
    let at_4 = swing_energy_error(&HANGING_SWING, 4);
    assert!(
        at_4 < 2.5e-2,
        "energy error {at_4:e} of the peak kinetic energy"
    );
    // the implicit velocity terms dissipate at first order in the substep length
    let at_8 = swing_energy_error(&HANGING_SWING, 8);
    assert!(
        (1.5..3.0).contains(&(at_4 / at_8)),
        "not first order: {at_4:e} -> {at_8:e}"
    );
}
