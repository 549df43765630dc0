//! URDF text → `dynamics::Model`, then the algorithms on the model it builds.
//!
//! Oracles: no panic, hang or huge allocation anywhere; every rejection is a `DynamicsError`
//! whose message formats; on a model whose numbers are of physical size (every length, mass
//! and inertia entry at most `MODERATE` in magnitude) the algorithms accept finite states and
//! return finite results that satisfy `rnea(q, qd, qdd) = M(q) qdd + nle(q, qd)`.
#![no_main]

use dynamics::{Data, Model, crba, forward_dynamics, forward_kinematics, nonlinear_effects, rnea};
use dynamics::{gravity, kinetic_energy, potential_energy, tool_jacobian};
use libfuzzer_sys::fuzz_target;

/// Largest magnitude of a model number for which RNEA, CRBA and FK (sums of products, no
/// division) cannot overflow at the bounded states below.
const MODERATE: f64 = 1e6;

/// The tool frame the fuzzer must keep to get a model built; the seeds all have a `tool0`.
const TOOL: &str = "tool0";

fuzz_target!(|bytes: &[u8]| {
    let Ok(xml) = std::str::from_utf8(bytes) else {
        return;
    };
    match Model::from_urdf_str(xml, TOOL) {
        Ok(model) => exercise(&model, bytes),
        Err(e) => assert!(!e.to_string().is_empty()),
    }
});

fn exercise(model: &Model, bytes: &[u8]) {
    let n = model.nq();
    let mut data = Data::new(model);
    let zero = vec![0.0; n];
    let mut rng = SplitMix(fnv1a(bytes));
    let (mut q, mut qd, mut qdd) = (zero.clone(), zero.clone(), zero.clone());
    for (i, b) in model.bodies().iter().enumerate() {
        // within the joint's limits, about a turn (or a metre) wide
        q[i] = rng.uniform(-3.0, 3.0).clamp(b.limits.lower, b.limits.upper);
        qd[i] = rng.uniform(-2.0, 2.0);
        qdd[i] = rng.uniform(-5.0, 5.0);
    }
    let moderate = is_moderate(model);
    for (q, qd, qdd) in [(&zero, &zero, &zero), (&q, &qd, &qdd)] {
        let tau = rnea(model, &mut data, q, qd, qdd)
            .expect("rnea rejected a finite state of the right size")
            .clone();
        let nle = nonlinear_effects(model, &mut data, q, qd)
            .expect("nonlinear_effects rejected a finite state")
            .clone();
        let g = gravity(model, &mut data, q)
            .expect("gravity rejected a finite state")
            .clone();
        let mass = crba(model, &mut data, q)
            .expect("crba rejected a finite state")
            .clone();
        forward_kinematics(model, &mut data, q).expect("forward_kinematics rejected a state");
        let jac = tool_jacobian(model, &mut data, q)
            .expect("tool_jacobian rejected a finite state")
            .clone();
        let kinetic = kinetic_energy(model, &mut data, q, qd).expect("kinetic_energy rejected");
        let potential = potential_energy(model, &mut data, q).expect("potential_energy rejected");
        // forward dynamics divides by the mass matrix' pivots, so only its absence of panics
        // is checked: an ill-conditioned but valid model may overflow there
        let _ = forward_dynamics(model, &mut data, q, qd, tau.as_slice());
        if !moderate {
            continue;
        }
        let finite = |what: &str, v: &[f64]| {
            assert!(v.iter().all(|x| x.is_finite()), "{what} not finite: {v:?}");
        };
        finite("rnea", tau.as_slice());
        finite("nle", nle.as_slice());
        finite("gravity", g.as_slice());
        finite("mass matrix", mass.as_slice());
        finite("tool jacobian", jac.as_slice());
        finite("energies", &[kinetic, potential]);
        finite(
            "world_from_tool",
            data.world_from_tool.translation.vector.as_slice(),
        );
        // RBDA (5.6)/(6.4): tau = M qdd + nle, a relation between two separate algorithms
        let scale = 1.0 + mass.amax() * max_abs(qdd) * n as f64 + nle.amax();
        for i in 0..n {
            let m_qdd: f64 = (0..n).map(|j| mass[(i, j)] * qdd[j]).sum();
            let err = (tau[i] - m_qdd - nle[i]).abs();
            assert!(
                err <= 1e-8 * scale,
                "rnea - (M qdd + nle) = {err} at joint {i}, scale {scale}"
            );
        }
    }
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

fn is_moderate(model: &Model) -> bool {
    let small = |v: &[f64]| v.iter().all(|x| x.abs() <= MODERATE);
    let tool = small(model.tool().body_from_frame.translation.vector.as_slice());
    tool && model.bodies().iter().all(|b| {
        small(b.parent_from_joint.translation.vector.as_slice())
            && small(&[b.inertia.mass])
            && small(b.inertia.com.as_slice())
            && small(b.inertia.inertia_about_com.as_slice())
    })
}

fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// SplitMix64: a seeded stream so that a crash input replays the same state.
struct SplitMix(u64);

impl SplitMix {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        lo + (hi - lo) * ((z >> 11) as f64 / (1u64 << 53) as f64)
    }
}
