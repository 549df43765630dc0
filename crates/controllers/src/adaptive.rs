//! Slotine–Li adaptive control (Slotine & Li, "On the adaptive control of robot
//! manipulators", IJRR 6(3), 1987; *Applied Nonlinear Control*, 1991, §9.2), estimating the
//! payload's ten inertial parameters and each joint's viscous and Coulomb friction:
//!
//! `q̃ = q − q_d`, `s = q̃̇ + Λ·q̃`, `qd_r = qd_d − Λ·q̃`, `qdd_r = qdd_d − Λ·q̃̇`,
//!
//! `tau = Y(q, qd, qd_r, qdd_r)·π̂ + b̂ ⊙ qd_r + f̂ ⊙ tanh(qd_r/ε) − K_D(q)·s`,
//!
//! `π̂̇_payload = −Γ·Y_toolᵀ·s`, `b̂̇ = −γ_f·qd_r ⊙ s`, `f̂̇ = −γ_f·tanh(qd_r/ε) ⊙ s`,
//!
//! `Y` the Slotine–Li regressor ([`dynamics::slotine_li_regressor`], Christoffel-consistent
//! `C`), `π̂` the bare arm's parameters with the estimated payload's added to the tool body's
//! ten, `Y_tool` those ten columns. With `V = ½ sᵀM s + ½ π̃ᵀΓ⁻¹π̃ + …`, `V̇ ≤ −sᵀK_D s`, so
//! `s → 0` (Slotine & Li 1987, Theorem 1); parameter convergence needs persistent
//! excitation, which one quintic need not give. The friction columns read the reference
//! velocity `qd_r`, as Slotine & Li's viscous term does: the plant's `b·qd + f·sign(qd)`
//! differs from `b·qd_r + f·sign(qd_r)` by `b·s` plus a term of the sign of `s` (sign is
//! monotone), both dissipative, so the proof holds; reading the measured `qd` instead would
//! put `f̂/ε` of explicit velocity feedback on each joint, which on wrist 3 (1.5e-4 kg·m²)
//! is unstable at the paper's 3.2 ms period.
//!
//! Gains: `Λ = Kp` and `K_D(q) = Kd·M̂(q)` (the nominal mass matrix, positive definite, so the
//! proof holds), which make the error dynamics of an exact model `(d/dt + Kd)(d/dt + Kp) q̃ = 0`,
//! backstepping's poles (paper eq. 14, the same gains) up to its `+1·e` term.
//!
//! Physical consistency: a payload is physical (a non-negative mass density can realise it)
//! exactly when its pseudo-inertia `J(π) = [[½ tr(Ī)·1 − Ī, h], [hᵀ, m]]` is positive
//! semi-definite (Wensing, Kim & Slotine, "Linear matrix inequalities for physically
//! consistent inertial parameter identification", RA-L 3(1), 2018), which implies `m ≥ 0` and
//! an inertia about the centre of mass that is positive semi-definite and obeys the triangle
//! inequality. The set is convex and holds the true payload, so projecting onto it cannot move
//! the estimate away from the truth *in the metric of `Γ⁻¹`*; the Lyapunov argument survives
//! the projection only in that metric. So `Γ` is chosen to make the projection simple:
//! `π̃ᵀΓ⁻¹π̃ = ‖J_ℓ(π̃)‖²_F / γ` with `J_ℓ = D J D`, `D = diag(1/ℓ, 1/ℓ, 1/ℓ, 1)`,
//! `ℓ` = [`PARAMETER_LENGTH`] (so mass, first moments and inertias adapt on comparable time
//! scales), and the projection is then the eigenvalue clamp of `J_ℓ`, the Frobenius-nearest
//! positive semi-definite matrix. (Clamping the eigenvalues of the inertia about the centre of
//! mass instead, a projection in another metric, made the Lyapunov function rise by 15 % in
//! the closed-loop test.) The update is explicit Euler over the control period, followed by
//! that projection and by clamping the friction estimates at zero.

use dynamics::{Data, InertialParameters, Model, RigidInertia};
use nalgebra::{DVector, Isometry3, Matrix3, Matrix4, Point3, SMatrix, SVector};

use crate::backstepping::BacksteppingGains;
use crate::controller::{Controller, Reference, Telemetry, check_period, check_torque_args};
use crate::error::ControllerError;

/// The length (m) that scales the adaptation gains of first moments (`ℓ²`) and inertias
/// (`ℓ⁴`) to the mass's: about the size of a payload held at the flange.
pub const PARAMETER_LENGTH: f64 = 0.1;

/// The velocity (rad/s) of the smooth sign `tanh(qd/ε)` in the Coulomb friction estimate.
pub const SMOOTH_SIGN_VELOCITY: f64 = 0.05;

const PAYLOAD_PARAMETERS: usize = dynamics::PARAMETERS_PER_BODY;

/// The adaptation gains of [`SlotineLi`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdaptationGains {
    /// `γ` of the payload's parameters (kg·s²/m²).
    pub payload: f64,
    /// `γ_f` of the friction estimates.
    pub friction: f64,
}

/// Slotine–Li adaptive control of the payload and the joint friction (see the module docs).
#[derive(Debug, Clone)]
pub struct SlotineLi {
    /// The nominal model without payload: the regressor's kinematics and the arm's parameters.
    bare: Model,
    /// The nominal model with its payload, for `K_D(q) = Kd·M̂(q)`.
    nominal: Model,
    data: Data,
    gains: BacksteppingGains,
    /// `Γ = γ·P⁻¹`, `P` the matrix of `π ↦ ‖J_ℓ(π)‖²_F`.
    gamma: SMatrix<f64, PAYLOAD_PARAMETERS, PAYLOAD_PARAMETERS>,
    friction_gain: f64,
    dt: f64,
    tool_body: usize,
    body_from_tool: Isometry3<f64>,
    /// The bare arm's parameters, `(10 nq)`.
    arm_parameters: DVector<f64>,
    /// The payload's estimated parameters in the tool body's frame.
    payload: [f64; PAYLOAD_PARAMETERS],
    /// The nominal payload's parameters, for the joints that do not adapt.
    nominal_payload: [f64; PAYLOAD_PARAMETERS],
    /// Whether each joint's torque uses the estimates and its `s` drives the adaptation.
    adapted: Vec<bool>,
    viscous: Vec<f64>,
    coulomb: Vec<f64>,
    qd_r: Vec<f64>,
    qdd_r: Vec<f64>,
    /// The sliding variable `s = q̃̇ + Λ·q̃`.
    s: DVector<f64>,
    damping: DVector<f64>,
    tau_model: DVector<f64>,
    /// `[mass, c_x, c_y, c_z]` of the estimate, centre of mass in the tool frame.
    estimate: [f64; 4],
}

impl SlotineLi {
    /// A controller on the nominal `model` (its payload the initial estimate, zero friction)
    /// with `Λ = gains.kp`, `K_D = gains.kd·M̂(q)`, adaptation gains `adaptation` and control
    /// period `dt` (s).
    ///
    /// # Errors
    /// [`ControllerError::InvalidParameter`] for invalid, negative or non-finite gains or a
    /// non-positive `dt`.
    pub fn new(
        model: Model,
        gains: BacksteppingGains,
        adaptation: AdaptationGains,
        dt: f64,
    ) -> Result<SlotineLi, ControllerError> {
        SlotineLi::check_parameters(gains, adaptation, dt)?;
        let mut bare = model.clone();
        bare.set_payload(dynamics::Payload::none())?;
        let arm_parameters = dynamics::dynamic_parameters(&bare);
        let tool_body = model.tool().body;
        let block = PAYLOAD_PARAMETERS * tool_body;
        let with_payload = dynamics::dynamic_parameters(&model);
        let payload = std::array::from_fn(|c| with_payload[block + c] - arm_parameters[block + c]);
        let nq = model.nq();
        let mut controller = SlotineLi {
            data: Data::new(&model),
            body_from_tool: model.tool().body_from_frame,
            bare,
            nominal: model,
            gains,
            gamma: pseudo_inertia_metric_inverse() * adaptation.payload,
            friction_gain: adaptation.friction,
            dt,
            tool_body,
            arm_parameters,
            payload,
            nominal_payload: payload,
            adapted: vec![true; nq],
            viscous: vec![0.0; nq],
            coulomb: vec![0.0; nq],
            qd_r: vec![0.0; nq],
            qdd_r: vec![0.0; nq],
            s: DVector::zeros(nq),
            damping: DVector::zeros(nq),
            tau_model: DVector::zeros(nq),
            estimate: [0.0; 4],
        };
        controller.update_estimate();
        Ok(controller)
    }

    /// Checks the arguments of [`SlotineLi::new`] (see there).
    ///
    /// # Errors
    /// As [`SlotineLi::new`].
    pub fn check_parameters(
        gains: BacksteppingGains,
        adaptation: AdaptationGains,
        dt: f64,
    ) -> Result<(), ControllerError> {
        gains.validate()?;
        for (what, value) in [
            ("adaptation_gain", adaptation.payload),
            ("friction_adaptation_gain", adaptation.friction),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(ControllerError::InvalidParameter {
                    what,
                    value,
                    reason: "adaptation gains must be finite and non-negative",
                });
            }
        }
        check_period(dt)
    }

    /// The same controller adapting only on `joints` (0-based): the other joints' torques use
    /// the nominal payload and no friction estimate, and their `s` does not drive the
    /// adaptation. Default: every joint, the textbook law.
    ///
    /// # Errors
    /// [`ControllerError::InvalidParameter`] for a joint index beyond the arm.
    pub fn adapting_joints(mut self, joints: &[usize]) -> Result<SlotineLi, ControllerError> {
        if let Some(&j) = joints.iter().find(|&&j| j >= self.adapted.len()) {
            return Err(ControllerError::InvalidParameter {
                what: "adapted joints",
                value: j as f64,
                reason: "a joint index of the arm",
            });
        }
        self.adapted.fill(false);
        for &j in joints {
            self.adapted[j] = true;
        }
        Ok(self)
    }

    /// The payload estimate: mass (kg) and centre of mass in the tool frame (m).
    pub fn payload_estimate(&self) -> (f64, [f64; 3]) {
        let [m, x, y, z] = self.estimate;
        (m, [x, y, z])
    }

    /// The payload's estimated ten parameters in the tool body's frame
    /// ([`RigidInertia::to_dynamic_parameters`]).
    pub fn payload_parameters(&self) -> &[f64; PAYLOAD_PARAMETERS] {
        &self.payload
    }

    /// The viscous (N·m·s/rad) and Coulomb (N·m) friction estimates per joint.
    pub fn friction_estimate(&self) -> (&[f64], &[f64]) {
        (&self.viscous, &self.coulomb)
    }

    fn update_estimate(&mut self) {
        let body = RigidInertia::from_dynamic_parameters(&self.payload);
        let com = self
            .body_from_tool
            .inverse_transform_point(&Point3::from(body.com));
        self.estimate = [body.mass, com.x, com.y, com.z];
    }
}

/// The scaled pseudo-inertia `J_ℓ(π) = D·J(π)·D` of the module docs, linear in `π`.
pub fn scaled_pseudo_inertia(pi: &[f64; PAYLOAD_PARAMETERS]) -> Matrix4<f64> {
    let l = PARAMETER_LENGTH;
    let p = InertialParameters::from_vector(pi);
    let about_origin = p.inertia_about_origin;
    let sigma = Matrix3::identity() * (0.5 * about_origin.trace()) - about_origin;
    let h = p.first_moment / l;
    let mut j = Matrix4::zeros();
    j.fixed_view_mut::<3, 3>(0, 0).copy_from(&(sigma / (l * l)));
    j.fixed_view_mut::<3, 1>(0, 3).copy_from(&h);
    j.fixed_view_mut::<1, 3>(3, 0).copy_from(&h.transpose());
    j[(3, 3)] = p.mass;
    j
}

/// The parameters whose scaled pseudo-inertia is `j` (the inverse of
/// [`scaled_pseudo_inertia`] on symmetric matrices: `Ī = tr(Σ)·1 − Σ`).
fn from_scaled_pseudo_inertia(j: &Matrix4<f64>) -> [f64; PAYLOAD_PARAMETERS] {
    let l = PARAMETER_LENGTH;
    let sigma: Matrix3<f64> = j.fixed_view::<3, 3>(0, 0) * (l * l);
    InertialParameters {
        mass: j[(3, 3)],
        first_moment: j.fixed_view::<3, 1>(0, 3) * l,
        inertia_about_origin: Matrix3::identity() * sigma.trace() - sigma,
    }
    .to_vector()
}

/// `P⁻¹`, `P` the Gram matrix of `π ↦ J_ℓ(π)` in the Frobenius product
/// (`πᵀPπ = ‖J_ℓ(π)‖²_F`).
fn pseudo_inertia_metric_inverse() -> SMatrix<f64, PAYLOAD_PARAMETERS, PAYLOAD_PARAMETERS> {
    let basis: [Matrix4<f64>; PAYLOAD_PARAMETERS] = std::array::from_fn(|c| {
        let mut e = [0.0; PAYLOAD_PARAMETERS];
        e[c] = 1.0;
        scaled_pseudo_inertia(&e)
    });
    let gram = SMatrix::<f64, PAYLOAD_PARAMETERS, PAYLOAD_PARAMETERS>::from_fn(|a, b| {
        basis[a].component_mul(&basis[b]).sum()
    });
    // J_ℓ is injective on the ten parameters, so the Gram matrix is positive definite
    gram.try_inverse().unwrap_or_else(SMatrix::zeros)
}

/// Projects `pi` onto the physically consistent payloads: the eigenvalues of its scaled
/// pseudo-inertia clamped at zero (the nearest consistent payload in the metric of `Γ⁻¹`).
pub fn project_to_physical(pi: &mut [f64; PAYLOAD_PARAMETERS]) {
    let mut eigen = scaled_pseudo_inertia(pi).symmetric_eigen();
    if eigen.eigenvalues.iter().any(|&l| l < 0.0) {
        eigen.eigenvalues.apply(|l| *l = l.max(0.0));
        *pi = from_scaled_pseudo_inertia(&eigen.recompose());
    }
}

impl Controller for SlotineLi {
    fn nq(&self) -> usize {
        self.bare.nq()
    }

    fn torque(
        &mut self,
        q: &[f64],
        qd: &[f64],
        reference: &Reference<'_>,
        tau: &mut [f64],
    ) -> Result<(), ControllerError> {
        check_torque_args(self.nq(), q, qd, reference, tau)?;
        let lambda = self.gains.kp;
        for j in 0..q.len() {
            let (e, e_dot) = (q[j] - reference.q[j], qd[j] - reference.qd[j]);
            self.qd_r[j] = reference.qd[j] - lambda * e;
            self.qdd_r[j] = reference.qdd[j] - lambda * e_dot;
            self.s[j] = e_dot + lambda * e;
        }
        let d = &mut self.data;
        let y = dynamics::slotine_li_regressor(&self.bare, d, q, qd, &self.qd_r, &self.qdd_r)?;
        self.tau_model.gemv(1.0, y, &self.arm_parameters, 0.0);
        let block = PAYLOAD_PARAMETERS * self.tool_body;
        for (j, t) in tau.iter_mut().enumerate() {
            let smooth_sign = (self.qd_r[j] / SMOOTH_SIGN_VELOCITY).tanh();
            let estimate = if self.adapted[j] {
                &self.payload
            } else {
                &self.nominal_payload
            };
            let payload: f64 = (0..PAYLOAD_PARAMETERS)
                .map(|c| y[(j, block + c)] * estimate[c])
                .sum();
            *t = self.tau_model[j]
                + payload
                + self.viscous[j] * self.qd_r[j]
                + self.coulomb[j] * smooth_sign;
        }
        // the adaptation law, explicit Euler over one period, then the projection
        let y_t_s = SVector::<f64, PAYLOAD_PARAMETERS>::from_fn(|c, _| {
            (0..q.len())
                .filter(|&j| self.adapted[j])
                .map(|j| y[(j, block + c)] * self.s[j])
                .sum()
        });
        let step = self.gamma * y_t_s;
        for (p, dp) in self.payload.iter_mut().zip(step.iter()) {
            *p -= self.dt * dp;
        }
        for ((((b, f), s), &v), _) in self
            .viscous
            .iter_mut()
            .zip(self.coulomb.iter_mut())
            .zip(self.s.iter())
            .zip(&self.qd_r)
            .zip(&self.adapted)
            .filter(|(_, adapted)| **adapted)
        {
            let rate = self.dt * self.friction_gain * s;
            *b = (*b - rate * v).max(0.0);
            *f = (*f - rate * (v / SMOOTH_SIGN_VELOCITY).tanh()).max(0.0);
        }
        project_to_physical(&mut self.payload);
        // K_D(q)·s = Kd·M̂(q)·s
        let mass = dynamics::crba(&self.nominal, d, q)?;
        self.damping.gemv(self.gains.kd, mass, &self.s, 0.0);
        for (t, k) in tau.iter_mut().zip(self.damping.iter()) {
            *t -= k;
        }
        self.update_estimate();
        Ok(())
    }

    fn telemetry(&self) -> Telemetry<'_> {
        Telemetry {
            payload_estimate: Some(&self.estimate),
            ..Telemetry::reference_only(&self.qdd_r)
        }
    }
}
