//! `osc.RigSimulator`: osc-sim's closed-chain simulator of a multi-arm rig (chapter 8) — N arms
//! rigidly holding one free object, the loop closures solved as a Schur complement on the 6N
//! grasp rows with the arms' LᵀDL factors, Baumgarte stabilisation and projection onto the
//! constraints — and `osc.bundled_rig(name)`, the bundled rig files.

use nalgebra::Vector6;
use osc_sim::Integrator;
use osc_sim::rig::{RigSimulator, RigSimulatorConfig};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::args;
use crate::arrays;
use crate::dh::transform_arg;
use crate::errors::{IntoSimResult, osc_error};
use crate::multi_arm::{PyMultiArmRig, homogeneous};

/// Registers `RigSimulator` and `bundled_rig`.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyRigSimulator>()?;
    m.add_function(wrap_pyfunction!(bundled_rig, m)?)?;
    Ok(())
}

/// A bundled multi-arm rig (`osc_models::RIGS`: "two_puma560_box", "three_puma560_plate",
/// "two_panda_box"): `(rig, nominal_q, nominal_object_pose)`, the configuration at which its
/// loops close (to 1e-12 after `RigSimulator.assemble`).
///
/// Raises:
///     OscError: an unknown name (the message lists the bundled ones).
#[pyfunction]
pub(crate) fn bundled_rig<'py>(
    py: Python<'py>,
    name: &str,
) -> PyResult<(PyMultiArmRig, Bound<'py, PyAny>, Bound<'py, PyAny>)> {
    let file = osc_sim::models::rig(name).sim()?;
    let q = arrays::output_vector(py, "nominal_q", file.nominal_q.as_slice(), None)?;
    let pose = homogeneous(py, "nominal_object_pose", &file.nominal_object_pose)?;
    Ok((PyMultiArmRig::wrap(file.rig), q, pose))
}

/// The closed-chain simulator of a `MultiArmRig` (chapter 8).
///
/// `RigSimulator(rig, dt=1e-3, integrator="rk4", *, projection=True)`: each step solves the
/// constrained dynamics [A Φ_qᵀ; Φ_q 0] as a Schur complement K = Φ_q M⁻¹ Φ_qᵀ on the 6N grasp
/// rows (never a dense (n + 6 + 6N)² system), with Baumgarte stabilisation (ω = 20/s, ζ = 1) and,
/// with `projection`, a projection of q, the object pose and the velocities back onto the loop
/// closures in the metric of M. Integrators "rk4" (default) and "semi_implicit_euler".
///
/// State: stacked q, q̇ of the arms (rig order) and the object's pose world_T_O and velocity
/// ν = [v_O; ω] (world axes). Call `assemble` first. `grasp_wrenches` are h_i, what arm i exerts
/// on the object ([f; n], moment about its grasp point, world axes: a wrist F/T sensor measures
/// −h_i).
///
/// Raises:
///     OscError: dt ≤ 0, an unknown or unsupported integrator (symplectic Euler is not available
///         for closed chains), a rank-deficient constraint matrix during a step (two arms
///         singular in compatible directions, a degenerate grasp).
#[pyclass(name = "RigSimulator", module = "osc")]
pub(crate) struct PyRigSimulator {
    sim: RigSimulator,
    tau: Vec<f64>,
}

impl PyRigSimulator {
    /// The simulator, for the rig loop (`rig_run.rs`).
    pub(crate) fn simulator_mut(&mut self) -> &mut RigSimulator {
        &mut self.sim
    }
}

#[pymethods]
impl PyRigSimulator {
    #[new]
    #[pyo3(signature = (rig, dt = 1e-3, integrator = None, *, projection = true))]
    fn new(
        rig: PyRef<'_, PyMultiArmRig>,
        dt: f64,
        integrator: Option<&Bound<'_, PyAny>>,
        projection: bool,
    ) -> PyResult<Self> {
        let integrator = match integrator {
            Some(i) => args::integrator_arg(i)?,
            None => Integrator::Rk4,
        };
        let defaults = RigSimulatorConfig::default();
        let config = RigSimulatorConfig {
            step: args::positive("dt", dt)?,
            integrator,
            projection: if projection {
                defaults.projection
            } else {
                None
            },
            ..defaults
        };
        let sim = RigSimulator::new(rig.rig.clone(), config).sim()?;
        Ok(Self {
            tau: vec![0.0; sim.rig().dof()],
            sim,
        })
    }

    /// Closes the loops from an approximate state: Gauss–Newton in the metric of M from
    /// (q, `object_pose`; default: the pose that closes arm 0's loop), then the velocities
    /// (`qd`, `object_velocity`, default 0) projected onto the constraints. Sets the state at
    /// time `t` and returns {"iterations", "position_error", "velocity_error"}.
    ///
    /// Raises:
    ///     OscError: no closed configuration reached in 100 iterations, bad lengths, NaN.
    #[pyo3(signature = (q, qd = None, object_pose = None, object_velocity = None, t = 0.0))]
    fn assemble<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: Option<&Bound<'py, PyAny>>,
        object_pose: Option<&Bound<'py, PyAny>>,
        object_velocity: Option<&Bound<'py, PyAny>>,
        t: f64,
    ) -> PyResult<Bound<'py, PyDict>> {
        let n = self.sim.rig().dof();
        let q = arrays::vector(q, "q", Some(n))?;
        let qd = match qd {
            Some(v) => arrays::vector(v, "qd", Some(n))?,
            None => vec![0.0; n],
        };
        let pose = object_pose
            .map(|p| transform_arg(p, "object_pose"))
            .transpose()?;
        let nu = match object_velocity {
            Some(v) => arrays::vector6(v, "object_velocity")?,
            None => Vector6::zeros(),
        };
        let a = self.sim.assemble(t, &q, &qd, pose.as_ref(), &nu).sim()?;
        let d = PyDict::new(py);
        d.set_item("iterations", a.iterations)?;
        d.set_item("position_error", a.position_error)?;
        d.set_item("velocity_error", a.velocity_error)?;
        Ok(d)
    }

    /// Advances `steps` steps with the stacked joint torques `tau` (Σ nᵢ; None: the held
    /// ones) and the external wrench `wrench` on the object ([f; n] at O, world axes; None:
    /// the held one), both held over the steps. Long runs release the GIL and check for
    /// Ctrl-C every 10 000 steps.
    ///
    /// Raises:
    ///     OscError: bad lengths or NaN; a step that fails (rank loss, a projection that does
    ///         not converge): the state is that of the last completed step.
    #[pyo3(signature = (tau = None, wrench = None, steps = 1))]
    fn step(
        &mut self,
        py: Python<'_>,
        tau: Option<&Bound<'_, PyAny>>,
        wrench: Option<&Bound<'_, PyAny>>,
        steps: u64,
    ) -> PyResult<()> {
        if let Some(tau) = tau.filter(|t| !t.is_none()) {
            arrays::read_vector(tau, "tau", &mut self.tau)?;
            arrays::check_finite("tau", &self.tau)?;
            self.sim.set_command(&self.tau).sim()?;
        }
        if let Some(w) = wrench.filter(|w| !w.is_none()) {
            let w = arrays::vector6(w, "wrench")?;
            arrays::check_finite("wrench", w.as_slice())?;
            self.sim.set_external_wrench(&w).sim()?;
        }
        let sim = &mut self.sim;
        crate::run::step_in_chunks(py, steps, |n| sim.step_n(n))
    }

    /// Simulated time t (s).
    #[getter]
    fn t(&self) -> f64 {
        self.sim.time()
    }

    /// Stacked joint positions q.
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        arrays::output_vector(py, "q", self.sim.state().q.as_slice(), None)
    }

    /// Stacked joint velocities q̇.
    #[getter]
    fn qd<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        arrays::output_vector(py, "qd", self.sim.state().qd.as_slice(), None)
    }

    /// world_T_O (4 × 4).
    #[getter]
    fn object_pose<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        homogeneous(py, "object_pose", &self.sim.state().object_pose)
    }

    /// ν = [v_O; ω] (6, world axes).
    #[getter]
    fn object_velocity<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v = self.sim.state().object_velocity;
        arrays::output_vector(py, "object_velocity", v.as_slice(), None)
    }

    /// ν̇ = [a_O; α] (6) at the current state with the held inputs.
    #[getter]
    fn object_acceleration<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let a = self.sim.object_acceleration();
        arrays::output_vector(py, "object_acceleration", a.as_slice(), None)
    }

    /// The constrained q̈ (stacked) at the current state with the held inputs.
    #[getter]
    fn joint_accelerations<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        arrays::output_vector(
            py,
            "joint_accelerations",
            self.sim.joint_accelerations(),
            None,
        )
    }

    /// The grasp wrenches h_i, (N, 6): what arm i exerts on the object, [f; n] with the moment
    /// about its grasp point, world axes, at the current state with the held inputs.
    #[getter]
    fn grasp_wrenches<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let h = self.sim.grasp_wrenches();
        arrays::output(py, "grasp_wrenches", &[h.len(), 6], None, |s| {
            for (k, w) in h.iter().enumerate() {
                s[6 * k..6 * k + 6].copy_from_slice(w.as_slice());
            }
        })
    }

    /// world_T_grasp of arm i's grasp frame (4 × 4) at the current state.
    fn grasp_pose<'py>(&self, py: Python<'py>, i: usize) -> PyResult<Bound<'py, PyAny>> {
        if i >= self.sim.rig().arm_count() {
            return Err(osc_error(format!(
                "arm index {i} out of range: the rig has {} arms",
                self.sim.rig().arm_count()
            )));
        }
        homogeneous(py, "grasp_pose", &self.sim.grasp_pose(i))
    }

    /// Largest loop-closure error |Φ| (m, rad) at the current state.
    #[getter]
    fn constraint_error(&self) -> f64 {
        self.sim.constraint_error()
    }

    /// Kinetic + potential energy of arms and object (J).
    fn mechanical_energy(&mut self) -> PyResult<f64> {
        self.sim.mechanical_energy().sim()
    }

    fn __repr__(&self) -> String {
        format!(
            "osc.RigSimulator(arms={}, dof={}, dt={}, t={})",
            self.sim.rig().arm_count(),
            self.sim.rig().dof(),
            self.sim.step_size(),
            self.sim.time()
        )
    }
}
