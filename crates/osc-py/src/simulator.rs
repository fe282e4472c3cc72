//! `osc.Simulator`: the osc-sim simulator of any model (RK4, semi-implicit Euler or symplectic
//! Euler in the momenta on the articulated-body dynamics, actuation, the zero-order-hold servo
//! loop). Its environment and sensors are in `simulator_environment.rs`, the loop of `run` in
//! `run.rs`.

use numpy::PyArray1;
use osc_sim::progress::ProgressMode;
use osc_sim::{Integrator, Simulator, SimulatorConfig};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::args::{actuation_arg, integrator_arg, positive, progress_arg};
use crate::arrays;
use crate::errors::IntoSimResult;
use crate::model::PyModel;
use crate::run::{RunArgs, RunPlant, run_plant};

/// Registers `Simulator`.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PySimulator>()?;
    Ok(())
}

/// Simulation of the articulated dynamics of a model (osc-sim): a fixed step, RK4 or
/// semi-implicit Euler on the articulated body algorithm, or the symplectic Euler method in the
/// momenta p = A q̇ (bounded energy error); deterministic.
///
///     A(q) q̈ + b(q, q̇) + g(q) = Γ            (eq. 3.13)
///
/// with Γ = sat(Γ_cmd) + friction + joint-limit stops (per `actuation`), the command held
/// over each step (zero-order hold).
///
/// Args:
///     model: the robot (copied).
///     dt: fixed step h (s, default 1 ms).
///     integrator: "rk4" (default), "semi_implicit_euler" or "symplectic_euler" (in the
///         momenta; bounded energy error).
///     servo_period: period of the controller in `run` (s, a multiple of dt; default dt).
///     actuation: "model" (effort-limit saturation, the model's friction and limit stops;
///         default), "no_friction" (the same without friction) or "ideal" (none of them).
///     progress: progress bar on stderr for long runs: "auto" (when stderr is a terminal,
///         default), "always" or "off".
#[pyclass(name = "Simulator", module = "osc")]
pub(crate) struct PySimulator {
    /// The osc-sim simulator (also wrapped by `simulator_environment.rs`).
    pub(crate) sim: Simulator,
}

#[pymethods]
impl PySimulator {
    #[new]
    #[pyo3(signature = (model, dt = 1e-3, integrator = None, *, servo_period = None, actuation = None, progress = None), text_signature = "(model, dt=0.001, integrator='rk4', *, servo_period=None, actuation='model', progress='auto')")]
    fn new(
        model: PyRef<'_, PyModel>,
        dt: f64,
        integrator: Option<&Bound<'_, PyAny>>,
        servo_period: Option<f64>,
        actuation: Option<&Bound<'_, PyAny>>,
        progress: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        positive("dt", dt)?;
        if let Some(p) = servo_period {
            positive("servo_period", p)?;
        }
        let config = SimulatorConfig {
            step: dt,
            integrator: integrator
                .map(integrator_arg)
                .transpose()?
                .unwrap_or(Integrator::Rk4),
            servo_period,
            refresh_period: None,
            progress: progress
                .map(progress_arg)
                .transpose()?
                .unwrap_or(ProgressMode::Auto),
        };
        let model = model.model.clone();
        let act = actuation_arg(&model, actuation)?;
        let mut sim = Simulator::new(model, config).sim()?;
        sim.set_actuation(act).sim()?;
        Ok(Self { sim })
    }

    /// Number of joints n.
    #[getter]
    fn dof(&self) -> usize {
        self.sim.model().dof()
    }

    /// The fixed step h (s).
    #[getter]
    fn dt(&self) -> f64 {
        self.sim.step_size()
    }

    /// The integrator name ("rk4", "semi_implicit_euler" or "symplectic_euler").
    #[getter]
    fn integrator(&self) -> &'static str {
        self.sim.integrator().name()
    }

    /// Sets the state: joint positions q and velocities q̇ (n each) at time t (default 0).
    #[pyo3(signature = (q, qd = None, t = 0.0))]
    fn set_state(
        &mut self,
        q: &Bound<'_, PyAny>,
        qd: Option<&Bound<'_, PyAny>>,
        t: f64,
    ) -> PyResult<()> {
        let n = self.dof();
        let mut qv = vec![0.0; n];
        let mut qdv = vec![0.0; n];
        arrays::read_vector(q, "q", &mut qv)?;
        if let Some(qd) = qd {
            arrays::read_vector(qd, "qd", &mut qdv)?;
        }
        arrays::check_finite("q", &qv)?;
        arrays::check_finite("qd", &qdv)?;
        self.sim.set_state(t, &qv, &qdv).sim()
    }

    /// Advances `steps` steps (default 1) with the joint torque `tau` (n; default: the held
    /// command) held over them.
    #[pyo3(signature = (tau = None, steps = 1))]
    fn step(&mut self, py: Python<'_>, tau: Option<&Bound<'_, PyAny>>, steps: u64) -> PyResult<()> {
        if let Some(tau) = tau {
            let mut t = vec![0.0; self.dof()];
            arrays::read_vector(tau, "tau", &mut t)?;
            arrays::check_finite("tau", &t)?;
            self.sim.set_command(&t).sim()?;
        }
        let sim = &mut self.sim;
        crate::run::step_in_chunks(py, steps, |n| sim.step_n(n))
    }

    /// The state as a dict: t (float), q (n), qd (n).
    #[getter]
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = self.sim.state();
        let d = PyDict::new(py);
        d.set_item("t", s.t)?;
        d.set_item("q", PyArray1::from_slice(py, s.q.as_slice()))?;
        d.set_item("qd", PyArray1::from_slice(py, s.qd.as_slice()))?;
        Ok(d)
    }

    /// Current simulated time t (s).
    #[getter]
    fn t(&self) -> f64 {
        self.sim.time()
    }

    /// Current joint positions q (n).
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.sim.state().q.as_slice())
    }

    /// Current joint velocities q̇ (n).
    #[getter]
    fn qd<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.sim.state().qd.as_slice())
    }

    /// Mechanical energy T + U (J): T = ½ q̇ᵀ A q̇ (eq. 3.5), U the gravity potential.
    #[getter]
    fn energy(&mut self) -> PyResult<f64> {
        self.sim.mechanical_energy().sim()
    }

    /// Kinetic energy T = ½ q̇ᵀ A q̇ (J, eq. 3.5).
    #[getter]
    fn kinetic_energy(&mut self) -> PyResult<f64> {
        self.sim.kinetic_energy().sim()
    }

    /// Gravity potential energy U(q) (J).
    #[getter]
    fn potential_energy(&mut self) -> PyResult<f64> {
        self.sim.potential_energy().sim()
    }

    /// Runs for `duration` seconds with a controller in the loop and returns the recorded
    /// series. The loop runs in Rust (zero-order hold, servo rate, recording, a progress bar on
    /// stderr for long runs).
    ///
    /// Args:
    ///     duration: simulated time (s), rounded to whole steps.
    ///     controller: None (zero torque); any controller class of osc (PassiveController,
    ///         DynamicDecoupling, GoalPositionController, TrajectoryTracking,
    ///         UnifiedMotionForce, TwoRateController, TaskHierarchy, ComputedTorque, JointPid),
    ///         run in Rust with the GIL released (its state after the run is that of its last
    ///         step; a TwoRateController refreshes at its own refresh_period); or any Python
    ///         callable `f(readings) -> tau`, called at every servo tick with the dict of
    ///         `measure()` and returning the n motor torques (the loop then holds the GIL; an
    ///         exception raised by `f` stops the run and is re-raised, the state staying at the
    ///         last completed step).
    ///     reference: what a controller class follows, with the entries of the reference
    ///         arguments of its `torque` (e.g. {"position": x_g, "orientation": R_g} for a
    ///         GoalPositionController, {"q_des": q} for a ComputedTorque): a dict (fixed); the
    ///         same dict with one more leading dimension, one sample per servo tick (sample k
    ///         at tick k); or a callable `t -> dict`, called at every servo tick (with the GIL).
    ///         The sensed wrench of a UnifiedMotionForce comes from the force/torque sensor.
    ///     frame: frame whose position is recorded as `x` (default: the controller's frame).
    ///     record_every: record one row every this many steps (default 1).
    ///
    /// Returns:
    ///     dict with t (N,), q, qd, tau (N, n; tau is the applied motor torque), x (N, 3)
    ///     when a frame is recorded and contact_force (N, 3) when a contact is set.
    #[pyo3(signature = (duration, controller = None, reference = None, *, frame = None, record_every = 1))]
    fn run<'py>(
        &mut self,
        py: Python<'py>,
        duration: f64,
        controller: Option<&Bound<'py, PyAny>>,
        reference: Option<&Bound<'py, PyAny>>,
        frame: Option<&Bound<'py, PyAny>>,
        record_every: usize,
    ) -> PyResult<Bound<'py, PyDict>> {
        let model = self.sim.model().clone();
        let schedule = *self.sim.schedule();
        let progress = self.sim.config().progress;
        let record_contact = self.sim.contact().is_some();
        run_plant(
            py,
            RunPlant {
                plant: &mut self.sim,
                model: &model,
                schedule,
                progress,
                record_contact,
            },
            RunArgs {
                duration,
                controller,
                reference,
                frame,
                record_every,
            },
        )
    }

    fn __repr__(&self) -> String {
        format!(
            "Simulator(dof={}, dt={}, integrator={:?}, t={})",
            self.dof(),
            self.dt(),
            self.integrator(),
            self.t()
        )
    }
}
