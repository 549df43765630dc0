//! `idlearn.Model`: the rigid-body model and its algorithms (one `dynamics::Data` workspace per
//! Python object, so repeated calls do not allocate on the Rust side).

use nalgebra::{Matrix3, Vector3};
use numpy::{PyArray1, PyArray2, PyArray3};
use pyo3::prelude::*;

use crate::convert::{self, read_exact};
use crate::error::{self, guard};

/// Rigid-body model of a serial arm built from a URDF, with Pinocchio-style algorithms.
/// Spatial quantities are `[angular; linear]`; poses are 4x4 homogeneous matrices in the world
/// (root link) frame.
#[pyclass(module = "idlearn", name = "Model")]
pub struct PyModel {
    pub(crate) model: dynamics::Model,
    data: dynamics::Data,
    q: Vec<f64>,
    qd: Vec<f64>,
    x: Vec<f64>,
}

/// `lock=` as the builder takes it (sorted by name: the order does not matter to it).
fn lock_list(lock: Option<std::collections::BTreeMap<String, f64>>) -> Vec<(String, f64)> {
    lock.unwrap_or_default().into_iter().collect()
}

impl PyModel {
    /// The model, after a `UserWarning` for each lock that changes what the URDF meant.
    fn warned(py: Python<'_>, model: dynamics::Model) -> PyResult<Self> {
        for warning in model.locked_joints().iter().filter_map(|l| l.warning()) {
            let text = std::ffi::CString::new(warning)
                .map_err(|e| error::Error::new_err(e.to_string()))?;
            PyErr::warn(
                py,
                &py.get_type::<pyo3::exceptions::PyUserWarning>(),
                &text,
                1,
            )?;
        }
        Ok(Self::wrap(model))
    }

    pub(crate) fn wrap(model: dynamics::Model) -> Self {
        let nq = model.nq();
        let data = dynamics::Data::new(&model);
        Self {
            model,
            data,
            q: vec![0.0; nq],
            qd: vec![0.0; nq],
            x: vec![0.0; nq],
        }
    }

    /// Every algorithm binding: reads `q` and the optional named joint-space arguments `qd` and
    /// `x` (`qdd` or `tau`) into the scratch buffers, then runs `algorithm` on the model, its
    /// workspace and those buffers (an unused one is passed unread), mapping its error.
    /// `algorithm` converts its result to Python while the workspace it borrows is alive.
    fn eval<R>(
        &mut self,
        q: &Bound<'_, PyAny>,
        qd: Option<(&Bound<'_, PyAny>, &str)>,
        x: Option<(&Bound<'_, PyAny>, &str)>,
        algorithm: impl FnOnce(
            &dynamics::Model,
            &mut dynamics::Data,
            &[f64],
            &[f64],
            &[f64],
        ) -> Result<R, dynamics::DynamicsError>,
    ) -> PyResult<R> {
        let nq = self.model.nq();
        read_exact(q, "q", &[nq], &mut self.q)?;
        if let Some((qd, name)) = qd {
            read_exact(qd, name, &[nq], &mut self.qd)?;
        }
        if let Some((x, name)) = x {
            read_exact(x, name, &[nq], &mut self.x)?;
        }
        guard(|| {
            algorithm(&self.model, &mut self.data, &self.q, &self.qd, &self.x)
                .map_err(error::dynamics)
        })
    }
}

/// The `#[pymethods]` of `Model`: the methods written out under `methods`, and one method per
/// rigid-body algorithm under `algorithms`, each reading `q` and the joint-space vectors it
/// names, `(nq,)` each, into the model's scratch buffers ([`PyModel::eval`]: checked, no
/// allocation on the Rust side) and returning the algorithm's result as an array. The closure
/// gets the interpreter, the model, its workspace and the three buffers (`q`, `qd`, and the
/// third vector, `qdd` or `tau`).
macro_rules! model_methods {
    (
        methods { $($methods:tt)* }
        algorithms {
            $(
                $(#[doc = $doc:literal])+
                fn $name:ident(q $(, $qd:ident $(, $x:ident)?)?) -> $array:ty = $algorithm:expr;
            )+
        }
    ) => {
        #[pymethods]
        impl PyModel {
            $($methods)*
            $(
                $(#[doc = $doc])+
                fn $name<'py>(
                    &mut self,
                    py: Python<'py>,
                    q: &Bound<'py, PyAny>,
                    $($qd: &Bound<'py, PyAny>, $($x: &Bound<'py, PyAny>,)?)?
                ) -> PyResult<Bound<'py, $array>> {
                    let qd = model_methods!(@argument $($qd)?);
                    let x = model_methods!(@argument $($($x)?)?);
                    self.eval(q, qd, x, |m, d, q, qd, x| typed(py, m, d, q, qd, x, $algorithm))
                }
            )+
        }
    };
    (@argument $name:ident) => {
        Some(($name, stringify!($name)))
    };
    (@argument) => {
        None
    };
}

/// Calls `algorithm` with the arguments [`model_methods!`] gives it: the closure's parameter
/// types are this signature's.
fn typed<'py, R>(
    py: Python<'py>,
    model: &dynamics::Model,
    data: &mut dynamics::Data,
    q: &[f64],
    qd: &[f64],
    x: &[f64],
    algorithm: impl FnOnce(
        Python<'py>,
        &dynamics::Model,
        &mut dynamics::Data,
        &[f64],
        &[f64],
        &[f64],
    ) -> Result<R, dynamics::DynamicsError>,
) -> Result<R, dynamics::DynamicsError> {
    algorithm(py, model, data, q, qd, x)
}

model_methods! {
    methods {
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<crate::pickle::Reduced<'py>> {
        crate::pickle::reduce(py, "Model", &self.model)
    }

    /// The UR5 of the assets folder (`assets/ur5/ur5.urdf`, or the copy built into idlearn when
    /// there is no repository), tool frame `tool0`: the model every run uses by default.
    #[staticmethod]
    #[pyo3(signature = (*, assets = None))]
    fn ur5(assets: Option<std::path::PathBuf>) -> PyResult<Self> {
        Self::robot(None, assets)
    }

    /// The model of a robot file (`robot`: a name in the assets folder's `robots/`, e.g.
    /// `"ur10"`, or a robot file's path; the UR5 by default), with its tool frame and locks:
    /// the model `run_case(robot=...)` and `bench(robot=...)` run.
    #[staticmethod]
    #[pyo3(signature = (robot = None, *, assets = None))]
    fn robot(
        robot: Option<std::path::PathBuf>,
        assets: Option<std::path::PathBuf>,
    ) -> PyResult<Self> {
        let (_, robot) = crate::request::assets_and_robot(assets, robot)?;
        Ok(Self::wrap(robot.model))
    }

    /// Builds a model from a URDF file; `tool` names the link used as the tool frame, `lock`
    /// maps joint names to the positions they are held at (fixed joints to the dynamics, as
    /// Pinocchio's `buildReducedModel`). A `<mimic>` joint is locked too, and a `UserWarning`
    /// names it when its master still moves.
    #[staticmethod]
    #[pyo3(signature = (path, tool = "tool0", lock = None))]
    fn from_urdf(
        py: Python<'_>,
        path: std::path::PathBuf,
        tool: &str,
        lock: Option<std::collections::BTreeMap<String, f64>>,
    ) -> PyResult<Self> {
        let locks = lock_list(lock);
        let model = guard(|| {
            dynamics::Model::from_urdf_file_locking(&path, tool, &locks).map_err(error::dynamics)
        })?;
        Self::warned(py, model)
    }

    /// Builds a model from URDF text; `tool` and `lock` as for `from_urdf`.
    #[staticmethod]
    #[pyo3(signature = (xml, tool = "tool0", lock = None))]
    fn from_urdf_string(
        py: Python<'_>,
        xml: &str,
        tool: &str,
        lock: Option<std::collections::BTreeMap<String, f64>>,
    ) -> PyResult<Self> {
        let locks = lock_list(lock);
        let model = guard(|| {
            dynamics::Model::from_urdf_str_locking(xml, tool, &locks).map_err(error::dynamics)
        })?;
        Self::warned(py, model)
    }

    /// The URDF joints held fixed, in file order: `(name, position, master)`, `master` being
    /// the joint a mimic joint follows (`None` for a joint locked by `lock=`).
    #[getter]
    fn locked_joints(&self) -> Vec<(String, f64, Option<String>)> {
        self.model
            .locked_joints()
            .iter()
            .map(|l| {
                let master = match &l.reason {
                    dynamics::LockReason::Mimic { master, .. } => Some(master.clone()),
                    dynamics::LockReason::Requested => None,
                };
                (l.name.clone(), l.position, master)
            })
            .collect()
    }

    /// Robot name from the URDF.
    #[getter]
    fn name(&self) -> &str {
        self.model.name()
    }

    /// Number of joints (`nq == nv`: every joint is 1-DoF).
    #[getter]
    fn nq(&self) -> usize {
        self.model.nq()
    }

    /// Joint names in chain order.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.model.joint_names().map(str::to_owned).collect()
    }

    /// Name of the tool frame.
    #[getter]
    fn tool(&self) -> &str {
        &self.model.tool().name
    }

    /// `(nq,)` effort limits (N·m).
    #[getter]
    fn effort_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.per_joint(py, |b| b.limits.effort)
    }

    /// `(nq,)` velocity limits (rad/s).
    #[getter]
    fn velocity_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.per_joint(py, |b| b.limits.velocity)
    }

    /// `(nq, 2)` position limits `[lower, upper]` (rad).
    #[getter]
    fn position_limits<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let data = self
            .model
            .bodies()
            .iter()
            .flat_map(|b| [b.limits.lower, b.limits.upper])
            .collect();
        convert::rows(py, self.model.nq(), 2, data)
    }

    /// `(nq,)` Coulomb friction from the URDF `<dynamics>` (N·m).
    #[getter]
    fn friction<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.per_joint(py, |b| b.friction)
    }

    /// `(nq,)` viscous damping from the URDF `<dynamics>` (N·m·s/rad).
    #[getter]
    fn damping<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.per_joint(py, |b| b.damping)
    }

    /// `(nq,)` joint armature, the reflected rotor inertia added to the mass matrix diagonal
    /// (kg·m², kg on a prismatic joint; default zeros), as Pinocchio's `model.armature` and
    /// MuJoCo's `dof_armature`: `crba`, `rnea`, `forward_dynamics` and a `Plant` built from
    /// this model all include it.
    #[getter]
    fn armature<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        convert::vector(py, self.model.armature())
    }

    /// Sets the armature of every joint: `(nq,)`, finite, each `>= 0` (else `InputError`, a
    /// `ValueError`).
    fn set_armature(&mut self, armature: &Bound<'_, PyAny>) -> PyResult<()> {
        let mut a = vec![0.0; self.model.nq()];
        read_exact(armature, "armature", &[a.len()], &mut a)?;
        guard(|| self.model.set_armature(&a).map_err(error::dynamics))
    }

    /// `(3,)` gravity acceleration in the world frame (m/s²).
    #[getter]
    fn get_world_gravity<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        convert::vector3(py, &self.model.gravity())
    }

    #[setter]
    fn set_world_gravity(&mut self, g: &Bound<'_, PyAny>) -> PyResult<()> {
        let g = convert::read_vector3(g, "gravity")?;
        guard(|| self.model.set_gravity(g).map_err(error::dynamics))
    }

    /// The payload at the tool frame: `(mass, com_in_tool (3,), inertia_about_com (3, 3))`.
    #[getter]
    fn payload<'py>(&self, py: Python<'py>) -> convert::PayloadTuple<'py> {
        convert::payload(py, self.model.payload())
    }

    /// Sets the payload held at the tool frame: `mass` (kg, 0 removes it), centre of mass in the
    /// tool frame (m) and rotational inertia about that centre in tool axes (kg·m², default 0:
    /// a point mass).
    #[pyo3(signature = (mass, com = None, inertia = None))]
    fn set_payload(
        &mut self,
        mass: f64,
        com: Option<&Bound<'_, PyAny>>,
        inertia: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let payload = payload_from_args(mass, com, inertia)?;
        guard(|| self.model.set_payload(payload).map_err(error::dynamics))
    }

    /// The ten inertial parameters of every body, payload included, `(10 nq,)`: per body
    /// `[m, m c_x, m c_y, m c_z, I_xx, I_xy, I_yy, I_xz, I_yz, I_zz]`, the centre of mass `c`
    /// and the inertia `I` about the body frame's origin, in the body frame (Pinocchio's
    /// `Inertia.toDynamicParameters()`).
    fn dynamic_parameters<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        convert::dvector(py, &dynamics::dynamic_parameters(&self.model))
    }

    /// Same as `forward_dynamics` (Pinocchio's name).
    fn aba<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.forward_dynamics(py, q, qd, tau)
    }

    fn __repr__(&self) -> String {
        format!(
            "Model(name={:?}, nq={}, tool={:?})",
            self.model.name(),
            self.model.nq(),
            self.model.tool().name
        )
    }
    }
    algorithms {
        /// Inverse dynamics `tau = M(q) qdd + C(q, qd) qd + g(q)` by the recursive Newton-Euler
        /// algorithm (Featherstone, RBDA 5.3). Returns `(nq,)`.
        fn rnea(q, qd, qdd) -> PyArray1<f64> = |py, m, d, q, qd, qdd| {
            dynamics::rnea(m, d, q, qd, qdd).map(|tau| convert::dvector(py, tau))
        };
        /// The joint-torque regressor `Y(q, qd, qdd)`, `(nq, 10 nq)`, linear in the inertial
        /// parameters: `Y @ dynamic_parameters() + armature * qdd == rnea(q, qd, qdd)`
        /// (Pinocchio's `computeJointTorqueRegressor` convention; the armature is no link's
        /// parameter).
        fn joint_torque_regressor(q, qd, qdd) -> PyArray2<f64> = |py, m, d, q, qd, qdd| {
            dynamics::joint_torque_regressor(m, d, q, qd, qdd).map(|y| convert::matrix(py, y))
        };
        /// Joint-space mass matrix `M(q)` by the composite-rigid-body algorithm (RBDA 6.2).
        /// Returns `(nq, nq)`, symmetric.
        fn mass_matrix(q) -> PyArray2<f64> = |py, m, d, q, _, _| {
            dynamics::crba(m, d, q).map(|mass| convert::matrix(py, mass))
        };
        /// Coriolis/centrifugal matrix `C(q, qd)` with `Mdot - 2C` skew-symmetric. Returns
        /// `(nq, nq)`.
        fn coriolis(q, qd) -> PyArray2<f64> = |py, m, d, q, qd, _| {
            dynamics::coriolis_matrix(m, d, q, qd).map(|c| convert::matrix(py, c))
        };
        /// Generalized gravity torque `g(q)`. Returns `(nq,)`.
        fn gravity(q) -> PyArray1<f64> = |py, m, d, q, _, _| {
            dynamics::gravity(m, d, q).map(|g| convert::dvector(py, g))
        };
        /// Nonlinear effects `C(q, qd) qd + g(q)`. Returns `(nq,)`.
        fn nle(q, qd) -> PyArray1<f64> = |py, m, d, q, qd, _| {
            dynamics::nonlinear_effects(m, d, q, qd).map(|h| convert::dvector(py, h))
        };
        /// Forward dynamics `qdd = M(q)⁻¹ (tau − C(q, qd) qd − g(q))`. Returns `(nq,)`.
        fn forward_dynamics(q, qd, tau) -> PyArray1<f64> = |py, m, d, q, qd, tau| {
            dynamics::forward_dynamics(m, d, q, qd, tau).map(|qdd| convert::dvector(py, qdd))
        };
        /// World pose of the tool frame, a 4x4 homogeneous matrix.
        fn fk(q) -> PyArray2<f64> = |py, m, d, q, _, _| {
            dynamics::forward_kinematics(m, d, q).map(|()| convert::pose(py, &d.world_from_tool))
        };
        /// World poses of every moving body frame, `(nq, 4, 4)`.
        fn body_poses(q) -> PyArray3<f64> = |py, m, d, q, _, _| {
            dynamics::forward_kinematics(m, d, q).map(|()| convert::poses(py, &d.world_from_body))
        };
        /// Tool Jacobian in the world frame, `(6, nq)`, rows `[angular; linear]`, the linear
        /// part being the velocity of the tool origin.
        fn jacobian(q) -> PyArray2<f64> = |py, m, d, q, _, _| {
            dynamics::tool_jacobian(m, d, q).map(|j| convert::matrix(py, j))
        };
    }
}

impl PyModel {
    fn per_joint<'py>(
        &self,
        py: Python<'py>,
        f: impl Fn(&dynamics::Body) -> f64,
    ) -> Bound<'py, PyArray1<f64>> {
        let values: Vec<f64> = self.model.bodies().iter().map(f).collect();
        convert::vector(py, &values)
    }
}

/// The payload the Python arguments describe (checked for shape and finiteness here, for
/// physical validity by `dynamics`).
pub(crate) fn payload_from_args(
    mass: f64,
    com: Option<&Bound<'_, PyAny>>,
    inertia: Option<&Bound<'_, PyAny>>,
) -> PyResult<dynamics::Payload> {
    if !mass.is_finite() {
        return Err(error::input_error(format!(
            "payload mass = {mass} is not finite"
        )));
    }
    let com_in_tool = com
        .map(|c| convert::read_vector3(c, "com"))
        .transpose()?
        .unwrap_or_else(Vector3::zeros);
    let inertia_about_com = inertia
        .map(|i| convert::read_matrix3(i, "inertia"))
        .transpose()?
        .unwrap_or_else(Matrix3::zeros);
    Ok(dynamics::Payload {
        mass,
        com_in_tool,
        inertia_about_com,
    })
}
