//! `osc.RapierSimulator`: the rapier3d-f64 plant of osc-sim
//! ([`osc_sim::rapier_backend::RapierPlant`]) with the API of `osc.Simulator`: `set_state(q,
//! qd, t)`, `step`, `run` (the same loop, [`crate::run::run_plant`]), `set_plane_contact` /
//! `remove_contact` / `contact` (the plane as a half-space and a tool ball, rapier's rigid
//! contact), the F/T sensor, `measure`, and rapier's own M(q).
//!
//! [`RapierPlant`] is `Send + Sync` (checked at compile time below), so the class needs no
//! `unsendable` and `run` with a built-in controller releases the GIL, exactly like
//! `Simulator.run`.

use nalgebra::{Matrix3, Vector3};
use numpy::PyArray1;
use osc_core::FrameId;
use osc_core::spatial::Transform;
use osc_sim::progress::ProgressMode;
use osc_sim::rapier_backend::{RapierOptions, RapierPlant, TorqueRefresh};
use osc_sim::servo::ServoSchedule;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict};
use rapier3d_f64::prelude::ColliderHandle;

use crate::args::resolve_frame;
use crate::args::{
    self, actuation_arg, force_torque_sensor_arg, positive, progress_arg, real, type_name,
};
use crate::arrays;
use crate::errors::{IntoSimResult, osc_error, sim_error};
use crate::model::PyModel;
use crate::reports::{contact_dict, readings_dict};
use crate::run::{RunArgs, RunPlant, run_plant};

/// Registers `RapierSimulator`.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyRapierSimulator>()
}

/// The class owns the plant and `run` moves `&mut RapierPlant` into a GIL-released closure:
/// both need `RapierPlant: Send + Sync` (rapier's `PhysicsWorld` is).
const _: fn() = || {
    fn send_sync<T: Send + Sync>() {}
    send_sync::<RapierPlant>();
};

/// The torque-refresh mode named `name` ("per_step", default, or "per_substep").
fn torque_refresh_arg(obj: Option<&Bound<'_, PyAny>>) -> PyResult<TorqueRefresh> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(TorqueRefresh::PerStep);
    };
    match args::text(obj, "torque_refresh")?.as_ref() {
        "per_step" => Ok(TorqueRefresh::PerStep),
        "per_substep" => Ok(TorqueRefresh::PerSubstep),
        other => Err(osc_error(format!(
            "`torque_refresh` must be \"per_step\" or \"per_substep\", got {other:?}"
        ))),
    }
}

/// A positive int argument (not a bool), as an `osc.OscError` otherwise.
fn count_arg(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<usize> {
    let bad = || {
        osc_error(format!(
            "`{name}` must be a positive int, got {}",
            obj.repr()
                .map(|r| r.to_string())
                .unwrap_or_else(|_| type_name(obj))
        ))
    };
    if obj.is_instance_of::<PyBool>() {
        return Err(bad());
    }
    match obj.extract::<usize>() {
        Ok(n) if n >= 1 => Ok(n),
        _ => Err(bad()),
    }
}

/// Simulation of a model as a rapier3d-f64 reduced-coordinate multibody (fixed base), for
/// contact: the plane of `set_plane_contact` is a rapier half-space touched by a tool ball,
/// with rapier's rigid contact and Coulomb friction, and the contact forces read back from
/// rapier.
///
/// rapier's integrator is first order: each substep of length h = dt / substeps assembles
/// M(q), solves v ← v + h M̃⁻¹ f (M̃ with a linearised, semi-implicit Coriolis/gyroscopic
/// term), then q ← q + h v (semi-implicit Euler). Its error against an exact solution (e.g.
/// `osc.Simulator` with RK4) is O(h): only h matters, and it is slightly dissipative. Joint
/// torques Γ = sat(Γ_cmd) + friction + stops (per `actuation`) are applied as equal and
/// opposite wrenches on each joint's two bodies, the command held over each step (zero-order
/// hold). rapier's default joint damping is removed, the model's rotor inertias become
/// rapier's armature, rapier's joint limits are off (the stops are `actuation`'s). Contact
/// forces (`contact`, the F/T sensor, `run`'s `contact_force`) are read back from rapier's
/// per-step contact impulses on the tool balls: F = Σ impulses / dt, the mean force over the
/// step. Deterministic: the same calls give bit-for-bit the same results.
///
/// Args:
///     model: the robot (copied).
///     dt: step dt (s, > 0; default 1 ms).
///     substeps: rapier substeps per step (int ≥ 1; default 4); h = dt / substeps.
///     torque_refresh: "per_step" (default: one rapier step of dt with `substeps` internal
///         substeps, the joint wrenches computed once per step, collision detection once per
///         step) or "per_substep" (`substeps` rapier steps of h, the wrenches recomputed before
///         each: the joint torques exactly held; costlier).
///     servo_period: period of the controller in `run` (s, a multiple of dt; default dt).
///     actuation: "model" (effort-limit saturation, the model's friction and limit stops;
///         default), "no_friction" (the same without friction) or "ideal" (none of them:
///         Γ = Γ_cmd).
///     progress: progress bar on stderr for long runs: "auto" (when stderr is a terminal,
///         default), "always" or "off".
///
/// Raises:
///     OscError: dt or servo_period not positive and finite, substeps < 1, a servo period
///         that is not a multiple of dt, an unknown string option, a model without joints.
#[pyclass(name = "RapierSimulator", module = "osc")]
pub(crate) struct PyRapierSimulator {
    plant: RapierPlant,
    schedule: ServoSchedule,
    progress: ProgressMode,
    /// The colliders of the plane contact (half-space, tool ball), if one is set.
    contact: Option<(ColliderHandle, ColliderHandle)>,
}

/// A rotation whose z axis is the unit vector `n` (the identity for n = +z; otherwise any
/// completion of the frame).
fn frame_with_z(n: &Vector3<f64>) -> Matrix3<f64> {
    let helper = if n.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let y = n.cross(&helper).normalize();
    let x = y.cross(n);
    Matrix3::from_columns(&[x, y, *n])
}

impl PyRapierSimulator {
    fn frame_id(&self, frame: &Bound<'_, PyAny>) -> PyResult<FrameId> {
        resolve_frame(self.plant.model(), frame)
    }
}

#[pymethods]
impl PyRapierSimulator {
    #[new]
    #[pyo3(
        signature = (model, dt = 1e-3, substeps = None, *, torque_refresh = None, servo_period = None, actuation = None, progress = None),
        text_signature = "(model, dt=0.001, substeps=4, *, torque_refresh='per_step', servo_period=None, actuation='model', progress='auto')"
    )]
    #[allow(clippy::too_many_arguments)]
    fn new(
        model: PyRef<'_, PyModel>,
        dt: f64,
        substeps: Option<&Bound<'_, PyAny>>,
        torque_refresh: Option<&Bound<'_, PyAny>>,
        servo_period: Option<f64>,
        actuation: Option<&Bound<'_, PyAny>>,
        progress: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        positive("dt", dt)?;
        let substeps = match substeps.filter(|s| !s.is_none()) {
            Some(s) => count_arg(s, "substeps")?,
            None => 4,
        };
        if let Some(p) = servo_period {
            positive("servo_period", p)?;
        }
        let schedule = ServoSchedule::new(dt, servo_period.unwrap_or(dt), None).sim()?;
        let progress = progress
            .map(progress_arg)
            .transpose()?
            .unwrap_or(ProgressMode::Auto);
        let mut options = RapierOptions::new(dt, substeps);
        options.torque_refresh = torque_refresh_arg(torque_refresh)?;
        let model = &model.model;
        let act = actuation_arg(model, actuation)?;
        let mut plant = RapierPlant::with_options(model, options).sim()?;
        plant.set_actuation(act).sim()?;
        Ok(Self {
            plant,
            schedule,
            progress,
            contact: None,
        })
    }

    /// Number of joints n.
    #[getter]
    fn dof(&self) -> usize {
        self.plant.model().dof()
    }

    /// The step dt (s).
    #[getter]
    fn dt(&self) -> f64 {
        self.plant.dt()
    }

    /// rapier substeps per step; rapier's integration step is h = dt / substeps.
    #[getter]
    fn substeps(&self) -> usize {
        self.plant.options().substeps
    }

    /// The torque-refresh mode, "per_step" or "per_substep".
    #[getter]
    fn torque_refresh(&self) -> &'static str {
        match self.plant.options().torque_refresh {
            TorqueRefresh::PerStep => "per_step",
            TorqueRefresh::PerSubstep => "per_substep",
        }
    }

    /// Sets the state: joint positions q and velocities q̇ (n each; q̇ default 0) at time t
    /// (default 0). The multibody's joint coordinates, generalized velocities, link poses and
    /// body velocities are all rewritten; the contact state is reset (inactive until the next
    /// step) and a force/torque sensor settles at zero.
    ///
    /// Raises:
    ///     OscError: wrong shape or type, NaN/inf.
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
        if let Some(qd) = qd.filter(|v| !v.is_none()) {
            arrays::read_vector(qd, "qd", &mut qdv)?;
        }
        arrays::check_finite("q", &qv)?;
        arrays::check_finite("qd", &qdv)?;
        arrays::check_finite("t", &[t])?;
        self.plant.set_state(&qv, &qdv).sim()?;
        self.plant.set_time(t).sim()
    }

    /// Advances `steps` steps (default 1) with the joint torque `tau` (n; default: the held
    /// command, initially zero) held over them; each step is `substeps` semi-implicit Euler
    /// substeps of rapier, after which the contact state and the F/T sensor are updated from
    /// the step's contact impulses.
    ///
    /// Raises:
    ///     OscError: wrong shape or type, NaN/inf, a diverged step (the state is then that of
    ///         the start of the failing step).
    #[pyo3(signature = (tau = None, steps = 1))]
    fn step(&mut self, py: Python<'_>, tau: Option<&Bound<'_, PyAny>>, steps: u64) -> PyResult<()> {
        if let Some(tau) = tau.filter(|t| !t.is_none()) {
            let mut t = vec![0.0; self.dof()];
            arrays::read_vector(tau, "tau", &mut t)?;
            arrays::check_finite("tau", &t)?;
            self.plant.set_command(&t).sim()?;
        }
        let plant = &mut self.plant;
        crate::run::step_in_chunks(py, steps, |n| {
            for _ in 0..n {
                plant.step_held()?;
            }
            Ok(())
        })
    }

    /// Current simulated time t (s).
    #[getter]
    fn t(&self) -> f64 {
        self.plant.time()
    }

    /// Current joint positions q (n), read from rapier's joint coordinates.
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.plant.q())
    }

    /// Current joint velocities q̇ (n), rapier's generalized velocities.
    #[getter]
    fn qd<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.plant.qd())
    }

    /// The state as a dict: t (float), q (n), qd (n).
    #[getter]
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("t", self.plant.time())?;
        d.set_item("q", PyArray1::from_slice(py, self.plant.q()))?;
        d.set_item("qd", PyArray1::from_slice(py, self.plant.qd()))?;
        Ok(d)
    }

    /// rapier's joint-space mass matrix M(q) (n × n, rotor inertias included) at the current
    /// q, as rapier assembles it (Σ Jᵢᵀ Mᵢ Jᵢ + armature, without the implicit terms of a
    /// step), in osc's q order; it should equal `Model.mass_matrix(q)`.
    ///
    /// Raises:
    ///     OscError: a singular matrix.
    fn mass_matrix<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let m = self.plant.mass_matrix().sim()?;
        arrays::output_dmatrix(py, "mass_matrix", &m, None)
    }

    /// Position (3,) of the origin of frame `frame` (name or index) in the base frame, from
    /// rapier's body poses.
    ///
    /// Raises:
    ///     OscError: unknown frame.
    fn frame_position<'py>(
        &self,
        py: Python<'py>,
        frame: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let id = self.frame_id(frame)?;
        let p = self.plant.frame_position(id).sim()?;
        Ok(PyArray1::from_slice(py, p.as_slice()))
    }

    /// Puts the origin of frame `frame` (the tool point) in contact with the plane through
    /// `point` with unit normal `normal` (base frame; normalised; pointing out of the surface,
    /// into free space), replacing any previous contact — the same call as
    /// `Simulator.set_plane_contact`. Here the plane is a rapier half-space and the tool a
    /// massless ball of radius `tool_radius` centred at the frame's origin, with the
    /// half-space moved by the radius so that the contact starts when the tool point reaches
    /// the plane; rapier's contact is rigid (a velocity-level constraint with Coulomb
    /// friction), so the compliant model's `stiffness`, `damping` and `slip_velocity` do not
    /// apply.
    ///
    /// Args:
    ///     frame: the tool frame (name or index), on a moving body.
    ///     point: a point p0 of the plane (3; default the origin).
    ///     normal: the plane normal n (3, non-zero; default +z).
    ///     friction: Coulomb friction coefficient μ (≥ 0; default 0.5), of both colliders.
    ///     tool_radius: radius of the tool ball (m, > 0; default 5 mm).
    ///
    /// Raises:
    ///     OscError: unknown frame, a frame fixed to the base, wrong shape or type, NaN/inf, a
    ///         zero normal, a parameter out of range, or a compliant-contact parameter (the
    ///         simulator is then unchanged).
    #[pyo3(
        signature = (frame, point = None, normal = None, *, stiffness = None, damping = None, friction = None, slip_velocity = None, tool_radius = None),
        text_signature = "(self, frame, point=(0.0, 0.0, 0.0), normal=(0.0, 0.0, 1.0), *, stiffness=None, damping=None, friction=0.5, slip_velocity=None, tool_radius=0.005)"
    )]
    #[allow(clippy::too_many_arguments)]
    fn set_plane_contact(
        &mut self,
        frame: &Bound<'_, PyAny>,
        point: Option<&Bound<'_, PyAny>>,
        normal: Option<&Bound<'_, PyAny>>,
        stiffness: Option<&Bound<'_, PyAny>>,
        damping: Option<&Bound<'_, PyAny>>,
        friction: Option<&Bound<'_, PyAny>>,
        slip_velocity: Option<&Bound<'_, PyAny>>,
        tool_radius: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        for (name, value) in [
            ("stiffness", stiffness),
            ("damping", damping),
            ("slip_velocity", slip_velocity),
        ] {
            if value.is_some_and(|v| !v.is_none()) {
                return Err(osc_error(format!(
                    "`{name}` is a parameter of the compliant contact of osc.Simulator; \
                     rapier's contact is rigid"
                )));
            }
        }
        let model = self.plant.model();
        let id = resolve_frame(model, frame)?;
        let f = model.frame(id).map_err(crate::errors::core_error)?;
        let Some(body) = f.body else {
            return Err(osc_error(format!(
                "`frame`: frame {:?} is fixed to the base; the tool must be on a moving body",
                f.name
            )));
        };
        let center = f.placement.translation;
        let p0 = match point.filter(|p| !p.is_none()) {
            Some(p) => arrays::vector3(p, "point")?,
            None => Vector3::zeros(),
        };
        let n = match normal.filter(|n| !n.is_none()) {
            Some(n) => arrays::vector3(n, "normal")?,
            None => Vector3::z(),
        };
        arrays::check_finite("point", p0.as_slice())?;
        arrays::check_finite("normal", n.as_slice())?;
        let norm = n.norm();
        if !(norm > 0.0 && norm.is_finite()) {
            return Err(osc_error("`normal` must be a non-zero vector"));
        }
        let n = n / norm;
        let radius = real(tool_radius, "tool_radius", 5e-3)?;
        let friction = real(friction, "friction", 0.5)?;
        if !(radius > 0.0 && radius.is_finite()) {
            return Err(osc_error(format!(
                "`tool_radius` must be positive and finite, got {radius}"
            )));
        }
        if !(friction >= 0.0 && friction.is_finite()) {
            return Err(osc_error(format!(
                "`friction` must be non-negative and finite, got {friction}"
            )));
        }
        let pose = Transform::new(frame_with_z(&n), p0 - n * radius);
        self.remove_contact();
        let plane = self.plant.add_ground_plane(&pose, friction).sim()?;
        match self.plant.add_tool_ball(body, &center, radius, friction) {
            Ok(ball) => {
                self.contact = Some((plane, ball));
                Ok(())
            }
            Err(e) => {
                self.plant.remove_collider(plane);
                Err(sim_error(e))
            }
        }
    }

    /// Removes the plane contact (no-op without one).
    fn remove_contact(&mut self) {
        if let Some((plane, ball)) = self.contact.take() {
            self.plant.remove_collider(ball);
            self.plant.remove_collider(plane);
        }
    }

    /// The contact of the tool ball during the last step, as a dict (inactive, zeros,
    /// before the first step, after `set_state` and without a tool ball):
    ///
    /// * active (bool): some contact transmitted a normal impulse during the step;
    /// * penetration (float): positive inside (m), the impulse-weighted mean; when inactive,
    ///   minus the smallest gap of the speculative contacts (or 0);
    /// * point (3,): the impulse-weighted contact point, base frame;
    /// * velocity (3,): its velocity as a point of the tool's body, base frame;
    /// * normal_force (float): Σ λ_n / dt ≥ 0 (N);
    /// * force (3,): F_contact of eq. 4.49, the force of the tool ON the environment, base
    ///   frame (N): the environment's impulses on the tool over the step, negated, divided by
    ///   dt (the mean over the step, read back from rapier's per-step impulses). A tool
    ///   pressing on a floor of normal n reads force ≈ −f_n n.
    #[getter]
    fn contact<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        contact_dict(py, self.plant.contact_state())
    }

    /// Mounts a wrist force/torque sensor at frame `frame` (replacing any previous one), fed
    /// after every step with the contact read back from rapier (the step's mean force,
    /// transported to the sensor origin) and read with the first-order lag
    /// τ_s ḟ_s + f_s = W, τ_s = d_s/k_s (§4.4.3). The filter starts in steady state at the
    /// current contact. Read it with `measure()`.
    ///
    /// Args:
    ///     frame: the sensor frame, name (or index); the wrench is taken about its origin.
    ///     stiffness: k_s (N/m, > 0; default 1e5).
    ///     damping: d_s (N·s/m, ≥ 0; default 100, τ_s = 1 ms; 0: no lag).
    ///     force_noise: standard deviation of the Gaussian noise on each force component (N,
    ///         ≥ 0; default 0).
    ///     moment_noise: the same on each moment component (N·m, ≥ 0; default 0).
    ///     seed: seed of the noise source (int ≥ 0; default 0).
    ///
    /// Raises:
    ///     OscError: unknown frame, wrong type, NaN/inf or a parameter out of range.
    #[pyo3(
        signature = (frame, *, stiffness = None, damping = None, force_noise = None, moment_noise = None, seed = None),
        text_signature = "(self, frame, *, stiffness=None, damping=None, force_noise=0.0, moment_noise=0.0, seed=0)"
    )]
    fn set_force_torque_sensor(
        &mut self,
        frame: &Bound<'_, PyAny>,
        stiffness: Option<&Bound<'_, PyAny>>,
        damping: Option<&Bound<'_, PyAny>>,
        force_noise: Option<&Bound<'_, PyAny>>,
        moment_noise: Option<&Bound<'_, PyAny>>,
        seed: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let sensor = force_torque_sensor_arg(
            self.plant.model(),
            frame,
            [stiffness, damping, force_noise, moment_noise],
            seed,
        )?;
        self.plant
            .set_force_torque_sensor(Some(sensor))
            .map_err(sim_error)
    }

    /// Removes the force/torque sensor (no-op without one); `measure()` then has no wrench.
    fn remove_force_torque_sensor(&mut self) -> PyResult<()> {
        self.plant.set_force_torque_sensor(None).map_err(sim_error)
    }

    /// Samples the sensors at the current state (the same dict as `Simulator.measure()`).
    ///
    /// Returns:
    ///     dict with t (float, s), q (n,) and qd (n,) (the encoder readings, ideal) and, when a
    ///     force/torque sensor is mounted: wrench (6,), the sensor output [moment; force]
    ///     about the sensor origin in the sensor axes; wrench_base (6,), the same in the
    ///     base-frame axes; wrench_rate (6,), ḟ_s. In steady state wrench_base =
    ///     [(p_c − p_s) × F_contact; F_contact], F_contact the `contact` force.
    fn measure<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        readings_dict(py, &self.plant.measure().control_input())
    }

    /// Runs for `duration` seconds with a controller in the loop and returns the recorded
    /// series: the same loop and arguments as `Simulator.run` (see there).
    ///
    /// Returns:
    ///     dict with t (N,), q, qd, tau (N, n; tau is the applied motor torque), x (N, 3)
    ///     when a frame is recorded and contact_force (N, 3; F_contact read back from
    ///     rapier's per-step impulses) when a contact is set.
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
        let model = self.plant.model().clone();
        let record_contact = !self.plant.tool_colliders().is_empty();
        run_plant(
            py,
            RunPlant {
                plant: &mut self.plant,
                model: &model,
                schedule: self.schedule,
                progress: self.progress,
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
            "RapierSimulator(dof={}, dt={}, substeps={}, torque_refresh={:?}, t={})",
            self.dof(),
            self.dt(),
            self.substeps(),
            self.torque_refresh(),
            self.t()
        )
    }
}
