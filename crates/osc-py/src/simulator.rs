//! `osc.Simulator` (the osc-sim simulator of any model: RK4 or semi-implicit Euler on the
//! articulated body algorithm, actuation, zero-order-hold servo loop) and the scenario
//! functions of `osc.scenarios` (the notes' scenarios of `osc_sim::scenarios`).
//!
//! `Simulator.run` runs the whole loop in Rust. With one of the built-in controller classes the
//! GIL is released: the Rust controller is copied into the loop (no call back into Python per
//! step) and written back at the end so that its diagnostics show the last step. Any other
//! Python callable `f(readings) -> tau` is called at every servo tick with the GIL held (the
//! zero-order hold, servo rate, recording and progress bar stay in Rust). The recorded series
//! are returned as numpy arrays.

use std::path::PathBuf;

use numpy::{PyArray1, PyArray2};
use osc_core::control::computed_torque::JointReference;
use osc_core::operational::reference::PoseReference;
use osc_core::{FrameId, Model};
use osc_sim::actuation::Actuation;
use osc_sim::progress::ProgressMode;
use osc_sim::scenarios::{self, ScenarioReport, ScenarioRun};
use osc_sim::sensors::SensorReadings;
use osc_sim::servo::{ServoSchedule, ZeroTorque};
use osc_sim::{Integrator, Plant, Recorder, SimError, Simulator, SimulatorConfig};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::args;
use crate::arrays;
use crate::controllers::goal_position::PyGoalPositionController;
use crate::controllers::joint_space::PyComputedTorque;
use crate::errors::osc_error;
use crate::model::{PyModel, resolve_frame};

/// Registers `Simulator` and the scenario functions (`osc._native.scenario_<name>`, re-exported
/// as `osc.scenarios.<name>`).
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PySimulator>()?;
    m.add_function(wrap_pyfunction!(scenario_dynamic_consistency, m)?)?;
    m.add_function(wrap_pyfunction!(scenario_goal_position, m)?)?;
    m.add_function(wrap_pyfunction!(scenario_trajectory_tracking, m)?)?;
    m.add_function(wrap_pyfunction!(scenario_force_control, m)?)?;
    m.add_function(wrap_pyfunction!(scenario_passive_vs_decoupling, m)?)?;
    m.add_function(wrap_pyfunction!(scenario_robustness, m)?)?;
    Ok(())
}

/// An osc-sim error as `osc.OscError` (its `Display` text).
pub(crate) fn sim_error(error: SimError) -> PyErr {
    osc_error(error.to_string())
}

/// `Result<T, SimError>` → `PyResult<T>`.
pub(crate) trait IntoSimResult<T> {
    fn sim(self) -> PyResult<T>;
}

impl<T> IntoSimResult<T> for osc_sim::Result<T> {
    fn sim(self) -> PyResult<T> {
        self.map_err(sim_error)
    }
}

/// One servo tick of a Python controller: `tau = callback(readings)` (n finite torques).
fn python_servo_tick(
    py: Python<'_>,
    callback: &Py<PyAny>,
    readings: &SensorReadings,
    tau: &mut [f64],
) -> PyResult<()> {
    py.check_signals()?;
    let arg = crate::simulator_environment::readings_dict(py, readings)?;
    let out = callback.call1(py, (arg,))?;
    let torque = arrays::vector(out.bind(py), "the controller's torque", Some(tau.len()))?;
    arrays::check_finite("the controller's torque", &torque)?;
    tau.copy_from_slice(&torque);
    Ok(())
}

/// The integrator named `name` ("rk4", "semi_implicit_euler" (alias "euler") or
/// "symplectic_euler").
fn integrator_arg(obj: &Bound<'_, PyAny>) -> PyResult<Integrator> {
    let name = args::text(obj, "integrator")?;
    let name = if name == "euler" {
        "semi_implicit_euler"
    } else {
        name.as_ref()
    };
    Integrator::from_name(name).ok_or_else(|| {
        osc_error(format!(
            "`integrator` must be \"rk4\", \"semi_implicit_euler\" or \"symplectic_euler\", \
             got {name:?}"
        ))
    })
}

/// The actuation model named by `actuation` for `model`: None or "model" (effort-limit
/// saturation, the model's friction and limit stops), "no_friction" or "ideal".
pub(crate) fn actuation_arg(
    model: &Model,
    actuation: Option<&Bound<'_, PyAny>>,
) -> PyResult<Actuation> {
    match actuation
        .map(|a| args::text(a, "actuation"))
        .transpose()?
        .as_deref()
    {
        None | Some("model") => Ok(Actuation::from_model(model)),
        Some("no_friction") => Ok(Actuation::from_model(model).without_friction()),
        Some("ideal") => Ok(Actuation::ideal(model)),
        Some(other) => Err(osc_error(format!(
            "`actuation` must be \"model\", \"no_friction\" or \"ideal\", got {other:?}"
        ))),
    }
}

/// The progress mode named `name` ("auto", "off", "always"; True = "always", False = "off").
pub(crate) fn progress_arg(obj: &Bound<'_, PyAny>) -> PyResult<ProgressMode> {
    if let Ok(b) = obj.extract::<bool>() {
        return Ok(if b {
            ProgressMode::Always
        } else {
            ProgressMode::Off
        });
    }
    let name = args::text(obj, "progress")?;
    match name.as_ref() {
        "auto" => Ok(ProgressMode::Auto),
        "off" | "never" => Ok(ProgressMode::Off),
        "always" | "on" => Ok(ProgressMode::Always),
        other => Err(osc_error(format!(
            "`progress` must be \"auto\", \"off\" or \"always\", got {other:?}"
        ))),
    }
}

/// A finite positive number or an `osc.OscError` naming it.
pub(crate) fn positive(name: &str, value: f64) -> PyResult<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(osc_error(format!(
            "`{name}` must be finite and positive, got {value}"
        )))
    }
}

/// The series of a recorder as a dict of numpy arrays: `t` (N,), `q`, `qd`, `tau` (N, n), `x`
/// (N, 3) when a frame is recorded, `contact_force` (N, 3) when recorded, and every other
/// column (task errors) as a 1-D array under its own name.
pub(crate) fn recorder_dict<'py>(py: Python<'py>, rec: &Recorder) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let columns = rec.columns();
    let rows = rec.len();
    let column = |name: &str| rec.column(name).unwrap_or_default();
    let group = |names: &[String]| -> Vec<Vec<f64>> {
        (0..rows)
            .map(|i| {
                let row = rec.row(i).unwrap_or(&[]);
                names
                    .iter()
                    .map(|n| {
                        rec.column_index(n)
                            .and_then(|c| row.get(c).copied())
                            .unwrap_or(f64::NAN)
                    })
                    .collect()
            })
            .collect()
    };
    let numbered = |prefix: &str| -> Vec<String> {
        columns
            .iter()
            .filter(|c| {
                c.strip_prefix(prefix).is_some_and(|rest| {
                    !rest.is_empty() && rest.bytes().all(|b| b.is_ascii_digit())
                })
            })
            .cloned()
            .collect()
    };
    let matrix = |names: &[String]| -> PyResult<Bound<'py, PyAny>> {
        let rows = group(names);
        if rows.is_empty() {
            return Ok(PyArray2::<f64>::zeros(py, [0, names.len()], false).into_any());
        }
        Ok(PyArray2::from_vec2(py, &rows)
            .map_err(|e| osc_error(e.to_string()))?
            .into_any())
    };
    d.set_item("t", PyArray1::from_vec(py, column("t")))?;
    let mut used: Vec<String> = vec!["t".into()];
    for prefix in ["q", "qd", "tau"] {
        let names = numbered(prefix);
        d.set_item(prefix, matrix(&names)?)?;
        used.extend(names);
    }
    let triples = [
        ("x", ["x", "y", "z"]),
        ("contact_force", ["fc_x", "fc_y", "fc_z"]),
    ];
    for (key, names) in triples {
        if names.iter().all(|n| columns.iter().any(|c| c == n)) {
            let names: Vec<String> = names.iter().map(|s| s.to_string()).collect();
            d.set_item(key, matrix(&names)?)?;
            used.extend(names);
        }
    }
    for c in columns {
        if !used.contains(c) {
            d.set_item(c.as_str(), PyArray1::from_vec(py, column(c)))?;
        }
    }
    Ok(d)
}

/// The controller of a [`run_plant`] (`Simulator.run`, `RapierSimulator.run`), copied out of
/// its Python object.
#[allow(clippy::large_enum_variant)]
enum LoopController {
    None,
    Goal {
        controller: osc_core::operational::controllers::GoalPositionController,
        posture: Option<crate::controllers::Posture>,
        goal: PoseReference,
        model: Model,
        data: osc_core::Data,
    },
    ComputedTorque {
        controller: osc_core::control::ComputedTorque,
        q_des: Vec<f64>,
        zeros: Vec<f64>,
    },
    /// A Python callable `f(readings) -> tau`, called with the GIL held at every servo tick.
    Callback(Py<PyAny>),
}

/// The arguments of a `run` call (`Simulator.run`, `RapierSimulator.run`), as given by Python.
pub(crate) struct RunArgs<'a, 'py> {
    pub(crate) duration: f64,
    pub(crate) controller: Option<&'a Bound<'py, PyAny>>,
    pub(crate) goal: Option<&'a Bound<'py, PyAny>>,
    pub(crate) orientation: Option<&'a Bound<'py, PyAny>>,
    pub(crate) q_des: Option<&'a Bound<'py, PyAny>>,
    pub(crate) frame: Option<&'a Bound<'py, PyAny>>,
    pub(crate) record_every: usize,
}

/// The body of `Simulator.run` and `RapierSimulator.run`, generic over the plant: validates
/// the arguments, copies a built-in controller out of its Python object (or takes a Python
/// callable), runs [`osc_sim::servo::run`] on `plant` with `schedule` and `progress` (the GIL
/// released, unless the controller is a Python callable), writes the controller's state back
/// and returns the recorded series ([`recorder_dict`]).
///
/// Per-plant hooks: `model` (the plant's model, for frames, the controller and its workspace),
/// `schedule` and `progress` (the plant's servo rate and progress mode) and `record_contact`
/// (record the `contact_force` columns). For `osc.Simulator` this is exactly
/// `osc_sim::Simulator::run` (which calls `servo::run` with its own schedule and progress).
pub(crate) fn run_plant<'py, P: Plant + Send>(
    py: Python<'py>,
    plant: &mut P,
    model: &Model,
    schedule: &ServoSchedule,
    progress: ProgressMode,
    record_contact: bool,
    args: RunArgs<'_, 'py>,
) -> PyResult<Bound<'py, PyDict>> {
    let RunArgs {
        duration,
        controller,
        goal,
        orientation,
        q_des,
        frame,
        record_every,
    } = args;
    if !(duration.is_finite() && duration >= 0.0) {
        return Err(osc_error(format!(
            "`duration` must be finite and non-negative, got {duration}"
        )));
    }
    if record_every == 0 {
        return Err(osc_error("`record_every` must be at least 1"));
    }
    let n = model.dof();
    let mut frame_id: Option<FrameId> = frame.map(|f| resolve_frame(model, f)).transpose()?;
    let mut lc = LoopController::None;
    if let Some(c) = controller.filter(|c| !c.is_none()) {
        if let Ok(mut g) = c.extract::<PyRefMut<'_, PyGoalPositionController>>() {
            if g.controller.decoupling().dof() != n {
                return Err(osc_error(
                    "the controller was built for a model with another number of joints",
                ));
            }
            let Some(goal) = goal else {
                return Err(osc_error(
                    "`goal` (3, the goal position) is required with a GoalPositionController",
                ));
            };
            let reference = crate::controllers::pose_reference(
                &g.controller.decoupling().task().selection,
                Some(goal),
                None,
                None,
                orientation,
                None,
                None,
            )?;
            frame_id = frame_id.or(Some(g.controller.decoupling().task().frame));
            lc = LoopController::Goal {
                controller: g.controller.clone(),
                posture: g.posture.take(),
                goal: reference,
                data: model.create_data(),
                model: model.clone(),
            };
        } else if let Ok(ct) = c.extract::<PyRef<'_, PyComputedTorque>>() {
            let Some(q_des) = q_des else {
                return Err(osc_error(
                    "`q_des` (n, the joint set-point) is required with a ComputedTorque",
                ));
            };
            let q_des = arrays::vector(q_des, "q_des", Some(n))?;
            arrays::check_finite("q_des", &q_des)?;
            lc = LoopController::ComputedTorque {
                controller: ct.controller.clone(),
                q_des,
                zeros: vec![0.0; n],
            };
        } else if c.is_callable() {
            lc = LoopController::Callback(c.clone().unbind());
        } else {
            return Err(osc_error(format!(
                "`controller` must be None, an osc.GoalPositionController, an \
                 osc.ComputedTorque or a callable f(readings) -> tau, got {}",
                c.get_type().name()?
            )));
        }
    }
    let mut recorder = Recorder::new(n).with_decimation(record_every).sim()?;
    if let Some(f) = frame_id {
        recorder = recorder.with_frame(f).sim()?;
    }
    if record_contact {
        recorder = recorder.with_contact_force().sim()?;
    }
    if let LoopController::Callback(callback) = &lc {
        let mut raised: Option<PyErr> = None;
        let mut servo = |r: &SensorReadings, tau: &mut [f64]| -> osc_sim::Result<()> {
            python_servo_tick(py, callback, r, tau).map_err(|e| {
                raised = Some(e);
                SimError::InvalidParameter {
                    name: "controller",
                    reason: "the Python controller raised".into(),
                }
            })
        };
        let result = osc_sim::servo::run(
            plant,
            schedule,
            progress,
            duration,
            &mut servo,
            Some(&mut recorder),
        );
        if let Some(e) = raised {
            return Err(e);
        }
        result.sim()?;
        return recorder_dict(py, &recorder);
    }
    let result = py.detach(|| -> osc_sim::Result<()> {
        match &mut lc {
            LoopController::None | LoopController::Callback(_) => osc_sim::servo::run(
                plant,
                schedule,
                progress,
                duration,
                &mut ZeroTorque,
                Some(&mut recorder),
            ),
            LoopController::Goal {
                controller,
                posture,
                goal,
                model,
                data,
            } => {
                let mut servo = |r: &SensorReadings, tau: &mut [f64]| -> osc_sim::Result<()> {
                    let (q, qd) = (r.q.as_slice(), r.qd.as_slice());
                    match posture.as_mut() {
                        Some(p) if q.iter().chain(qd).all(|v| v.is_finite()) => {
                            let qdd0 = p.acceleration(q, qd);
                            controller
                                .decoupling_mut()
                                .set_null_space_acceleration(qdd0)?;
                        }
                        _ => controller.decoupling_mut().clear_null_space(),
                    }
                    controller.compute(model, data, q, qd, goal, tau)?;
                    Ok(())
                };
                osc_sim::servo::run(
                    plant,
                    schedule,
                    progress,
                    duration,
                    &mut servo,
                    Some(&mut recorder),
                )
            }
            LoopController::ComputedTorque {
                controller,
                q_des,
                zeros,
            } => {
                let mut servo = |r: &SensorReadings, tau: &mut [f64]| -> osc_sim::Result<()> {
                    let reference = JointReference {
                        q: q_des,
                        qd: zeros,
                        qdd: zeros,
                    };
                    controller.compute(r.q.as_slice(), r.qd.as_slice(), &reference, tau)?;
                    Ok(())
                };
                osc_sim::servo::run(
                    plant,
                    schedule,
                    progress,
                    duration,
                    &mut servo,
                    Some(&mut recorder),
                )
            }
        }
        .map(|_| ())
    });
    // Write the controller's state back (its diagnostics now show the last step).
    if let Some(c) = controller {
        match lc {
            LoopController::Goal {
                controller,
                posture,
                ..
            } => {
                if let Ok(mut g) = c.extract::<PyRefMut<'_, PyGoalPositionController>>() {
                    g.controller = controller;
                    g.posture = posture;
                }
            }
            LoopController::ComputedTorque { controller, .. } => {
                if let Ok(mut ct) = c.extract::<PyRefMut<'_, PyComputedTorque>>() {
                    ct.controller = controller;
                }
            }
            LoopController::None | LoopController::Callback(_) => {}
        }
    }
    result.sim()?;
    recorder_dict(py, &recorder)
}

/// Simulation of the articulated dynamics of a model (osc-sim): a fixed step, RK4 or
/// semi-implicit (symplectic) Euler on the articulated body algorithm, deterministic.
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
        if steps > 1000 {
            py.detach(|| sim.step_n(steps)).sim()
        } else {
            sim.step_n(steps).sim()
        }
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

    /// Runs for `duration` seconds with a controller in the loop (entirely in Rust, the GIL
    /// released, a progress bar on stderr for long runs) and returns the recorded series.
    ///
    /// Args:
    ///     duration: simulated time (s), rounded to whole steps.
    ///     controller: None (zero torque), an `osc.GoalPositionController` (needs `goal`, and
    ///         `orientation` unless its task is "position") or an `osc.ComputedTorque` (needs
    ///         `q_des`), whose loop runs in Rust with the GIL released (the controller's state
    ///         after the run is that of its last step); or any Python callable
    ///         `f(readings) -> tau`, called at every servo tick with the dict of `measure()`
    ///         (t, encoder q and qd, and the wrist wrench when a sensor is mounted) and
    ///         returning the n motor torques, held until the next tick (the loop then holds
    ///         the GIL; an exception raised by `f` stops the run and is re-raised, the state
    ///         staying at the last completed step).
    ///     goal: goal position (3) for a GoalPositionController.
    ///     orientation: goal orientation (3 × 3) for a GoalPositionController.
    ///     q_des: joint set-point (n) for a ComputedTorque.
    ///     frame: frame whose position is recorded as `x` (default: the controller's frame).
    ///     record_every: record one row every this many steps (default 1).
    ///
    /// Returns:
    ///     dict with t (N,), q, qd, tau (N, n; tau is the applied motor torque), x (N, 3)
    ///     when a frame is recorded and contact_force (N, 3) when a contact is set.
    #[pyo3(signature = (duration, controller = None, *, goal = None, orientation = None, q_des = None, frame = None, record_every = 1))]
    #[allow(clippy::too_many_arguments)]
    fn run<'py>(
        &mut self,
        py: Python<'py>,
        duration: f64,
        controller: Option<&Bound<'py, PyAny>>,
        goal: Option<&Bound<'py, PyAny>>,
        orientation: Option<&Bound<'py, PyAny>>,
        q_des: Option<&Bound<'py, PyAny>>,
        frame: Option<&Bound<'py, PyAny>>,
        record_every: usize,
    ) -> PyResult<Bound<'py, PyDict>> {
        let model = self.sim.model().clone();
        let schedule = *self.sim.schedule();
        let progress = self.sim.config().progress;
        let record_contact = self.sim.contact().is_some();
        run_plant(
            py,
            &mut self.sim,
            &model,
            &schedule,
            progress,
            record_contact,
            RunArgs {
                duration,
                controller,
                goal,
                orientation,
                q_des,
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

/// The report of a scenario as a dict: its metrics, `summary` (the one-line metric), `csv`
/// (the CSV text of its runs) and `runs` (label → series dict, see `Simulator.run`).
fn report_dict<'py, R: ScenarioReport>(
    py: Python<'py>,
    report: &R,
    metrics: &[(&str, Bound<'py, PyAny>)],
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (k, v) in metrics {
        d.set_item(*k, v)?;
    }
    d.set_item("summary", report.summary())?;
    d.set_item("csv", report.to_csv_string().sim()?)?;
    let runs = PyDict::new(py);
    for ScenarioRun { label, recorder } in report.runs() {
        runs.set_item(label.as_str(), recorder_dict(py, recorder)?)?;
    }
    d.set_item("runs", runs)?;
    Ok(d)
}

/// The tracking errors as a dict.
fn tracking_dict<'py>(
    py: Python<'py>,
    e: &scenarios::trajectory_tracking::TrackingErrors,
) -> PyResult<Bound<'py, PyAny>> {
    let d = PyDict::new(py);
    d.set_item("rms_position", e.rms_position)?;
    d.set_item("rms_orientation", e.rms_orientation)?;
    d.set_item("max_position", e.max_position)?;
    d.set_item("max_orientation", e.max_orientation)?;
    d.set_item("max_joint_excursion", e.max_joint_excursion)?;
    Ok(d.into_any())
}

/// Applies the common overrides (duration, dt, integrator, models_dir) to a scenario config.
macro_rules! common_overrides {
    ($config:ident, $duration:ident, $dt:ident, $integrator:ident, $models_dir:ident) => {
        if let Some(d) = $duration {
            $config.duration = positive("duration", d)?;
        }
        if let Some(h) = $dt {
            $config.step = positive("dt", h)?;
        }
        if let Some(i) = $integrator {
            $config.integrator = integrator_arg(i)?;
        }
        if let Some(m) = $models_dir {
            $config.models_dir = m;
        }
    };
}

/// Runs `f` with the GIL released and converts its error.
fn detached<T: Send>(py: Python<'_>, f: impl FnOnce() -> osc_sim::Result<T> + Send) -> PyResult<T> {
    py.detach(f).sim()
}

/// Dynamic consistency on the 3R arm (§5.1.4, Fig. 5.1/5.2): the end-effector position held
/// while a null-space torque Γ0 = −A∇V0 drives the arm, once projected with the pseudo-inverse
/// J⁺ and once with the dynamically consistent inverse J̄.
///
/// Returns a dict: pseudo_inverse_drift, dynamically_consistent_drift (max |x(t) − x₀|, m),
/// null_space_amplitude (rad), summary, csv, runs ("pseudo_inverse",
/// "dynamically_consistent").
#[pyfunction]
#[pyo3(signature = (*, duration = None, dt = None, integrator = None, models_dir = None))]
fn scenario_dynamic_consistency<'py>(
    py: Python<'py>,
    duration: Option<f64>,
    dt: Option<f64>,
    integrator: Option<&Bound<'py, PyAny>>,
    models_dir: Option<PathBuf>,
) -> PyResult<Bound<'py, PyDict>> {
    let mut c = scenarios::dynamic_consistency::DynamicConsistencyConfig::default();
    common_overrides!(c, duration, dt, integrator, models_dir);
    let r = detached(py, || scenarios::dynamic_consistency::run(&c))?;
    report_dict(
        py,
        &r,
        &[
            (
                "pseudo_inverse_drift",
                r.pseudo_inverse_drift.into_pyobject(py)?.into_any(),
            ),
            (
                "dynamically_consistent_drift",
                r.dynamically_consistent_drift.into_pyobject(py)?.into_any(),
            ),
            (
                "null_space_amplitude",
                r.null_space_amplitude.into_pyobject(py)?.into_any(),
            ),
        ],
    )
}

/// PUMA 560 goal-position motion with velocity saturation (§4.3.3, eq. 4.29-4.33): a straight
/// line at V_max except while accelerating and decelerating.
///
/// Returns a dict: max_line_deviation (m), peak_speed, v_max (m/s), distance, final_error (m),
/// cruise_time (s), summary, csv, runs ("goal_position").
#[pyfunction]
#[pyo3(signature = (*, v_max = None, duration = None, dt = None, integrator = None, models_dir = None))]
fn scenario_goal_position<'py>(
    py: Python<'py>,
    v_max: Option<f64>,
    duration: Option<f64>,
    dt: Option<f64>,
    integrator: Option<&Bound<'py, PyAny>>,
    models_dir: Option<PathBuf>,
) -> PyResult<Bound<'py, PyDict>> {
    let mut c = scenarios::goal_position::GoalPositionConfig::default();
    common_overrides!(c, duration, dt, integrator, models_dir);
    if let Some(v) = v_max {
        c.v_max = positive("v_max", v)?;
    }
    let r = detached(py, || scenarios::goal_position::run(&c))?;
    report_dict(
        py,
        &r,
        &[
            (
                "max_line_deviation",
                r.max_line_deviation.into_pyobject(py)?.into_any(),
            ),
            ("peak_speed", r.peak_speed.into_pyobject(py)?.into_any()),
            ("v_max", r.v_max.into_pyobject(py)?.into_any()),
            ("distance", r.distance.into_pyobject(py)?.into_any()),
            ("final_error", r.final_error.into_pyobject(py)?.into_any()),
            ("cruise_time", r.cruise_time.into_pyobject(py)?.into_any()),
        ],
    )
}

/// Trajectory tracking on the Panda (§4.3.4, §4.4.5): a circle with fixed orientation and a
/// posture task in the null space, single-rate and (if configured) two-rate.
///
/// Returns a dict: single_rate, two_rate (None or a dict of rms_position (m),
/// rms_orientation (rad), max_position, max_orientation, max_joint_excursion), summary, csv,
/// runs.
#[pyfunction]
#[pyo3(signature = (*, duration = None, dt = None, integrator = None, models_dir = None))]
fn scenario_trajectory_tracking<'py>(
    py: Python<'py>,
    duration: Option<f64>,
    dt: Option<f64>,
    integrator: Option<&Bound<'py, PyAny>>,
    models_dir: Option<PathBuf>,
) -> PyResult<Bound<'py, PyDict>> {
    let mut c = scenarios::trajectory_tracking::TrajectoryTrackingConfig::default();
    common_overrides!(c, duration, dt, integrator, models_dir);
    let r = detached(py, || scenarios::trajectory_tracking::run(&c))?;
    let two_rate = match &r.two_rate {
        Some(e) => tracking_dict(py, e)?,
        None => py.None().into_bound(py),
    };
    report_dict(
        py,
        &r,
        &[
            ("single_rate", tracking_dict(py, &r.single_rate)?),
            ("two_rate", two_rate),
        ],
    )
}

/// Unified motion and force control (§4.4.4) on the plane: the tool presses with the desired
/// normal force while sliding along a line.
///
/// backend: "compliant" (default: the ABA simulator's spring–damper plane contact) or "rapier"
/// (rapier's multibody, a 5 mm tool ball on a half-space, 4 substeps per step; the force is
/// read back from rapier's contact impulses).
///
/// Returns a dict: max_force_error, rms_force_error (N, after settling), max_tangential_error,
/// rms_tangential_error (m), contact_time (s or None), desired_force (N), summary, csv, runs.
#[pyfunction]
#[pyo3(signature = (*, desired_force = None, backend = None, duration = None, dt = None, integrator = None, models_dir = None))]
#[allow(clippy::too_many_arguments)]
fn scenario_force_control<'py>(
    py: Python<'py>,
    desired_force: Option<f64>,
    backend: Option<&Bound<'py, PyAny>>,
    duration: Option<f64>,
    dt: Option<f64>,
    integrator: Option<&Bound<'py, PyAny>>,
    models_dir: Option<PathBuf>,
) -> PyResult<Bound<'py, PyDict>> {
    use scenarios::force_control::ContactBackend;
    let mut c = scenarios::force_control::ForceControlConfig::default();
    common_overrides!(c, duration, dt, integrator, models_dir);
    if let Some(f) = desired_force {
        c.desired_force = positive("desired_force", f)?;
    }
    if let Some(b) = backend {
        c.backend = match args::text(b, "backend")?.as_ref() {
            "compliant" => ContactBackend::Compliant,
            "rapier" => ContactBackend::Rapier {
                substeps: 4,
                ball_radius: 5e-3,
            },
            other => {
                return Err(osc_error(format!(
                    "`backend` must be \"compliant\" or \"rapier\", got {other:?}"
                )));
            }
        };
    }
    let r = detached(py, || scenarios::force_control::run(&c))?;
    report_dict(
        py,
        &r,
        &[
            (
                "max_force_error",
                r.max_force_error.into_pyobject(py)?.into_any(),
            ),
            (
                "rms_force_error",
                r.rms_force_error.into_pyobject(py)?.into_any(),
            ),
            (
                "max_tangential_error",
                r.max_tangential_error.into_pyobject(py)?.into_any(),
            ),
            (
                "rms_tangential_error",
                r.rms_tangential_error.into_pyobject(py)?.into_any(),
            ),
            ("contact_time", r.contact_time.into_pyobject(py)?.into_any()),
            (
                "desired_force",
                r.desired_force.into_pyobject(py)?.into_any(),
            ),
        ],
    )
}

/// The metrics of one goal motion as a dict.
fn goal_metrics_dict<'py>(
    py: Python<'py>,
    m: &scenarios::passive_vs_decoupling::GoalMotionMetrics,
) -> PyResult<Bound<'py, PyAny>> {
    let d = PyDict::new(py);
    d.set_item("settling_time", m.settling_time)?;
    d.set_item("max_path_deviation", m.max_path_deviation)?;
    d.set_item("final_error", m.final_error)?;
    Ok(d.into_any())
}

/// Passive control (§4.3.1) against dynamic decoupling (§4.3.2) on the same PUMA goal.
///
/// Returns a dict: passive, decoupling (dicts of settling_time (s or None),
/// max_path_deviation, final_error (m)), settling_tolerance, summary, csv, runs.
#[pyfunction]
#[pyo3(signature = (*, duration = None, dt = None, integrator = None, models_dir = None))]
fn scenario_passive_vs_decoupling<'py>(
    py: Python<'py>,
    duration: Option<f64>,
    dt: Option<f64>,
    integrator: Option<&Bound<'py, PyAny>>,
    models_dir: Option<PathBuf>,
) -> PyResult<Bound<'py, PyDict>> {
    let mut c = scenarios::passive_vs_decoupling::PassiveVsDecouplingConfig::default();
    common_overrides!(c, duration, dt, integrator, models_dir);
    let r = detached(py, || scenarios::passive_vs_decoupling::run(&c))?;
    report_dict(
        py,
        &r,
        &[
            ("passive", goal_metrics_dict(py, &r.passive)?),
            ("decoupling", goal_metrics_dict(py, &r.decoupling)?),
            (
                "settling_tolerance",
                r.settling_tolerance.into_pyobject(py)?.into_any(),
            ),
        ],
    )
}

/// Robustness of dynamic decoupling (§4.3.2): tracking with exact and with perturbed model
/// estimates, each with and without μ̂.
///
/// Returns a dict: exact, exact_without_coriolis, perturbed, perturbed_without_coriolis (dicts
/// of tracking errors, see `trajectory_tracking`), summary, csv, runs.
#[pyfunction]
#[pyo3(signature = (*, duration = None, dt = None, integrator = None, models_dir = None))]
fn scenario_robustness<'py>(
    py: Python<'py>,
    duration: Option<f64>,
    dt: Option<f64>,
    integrator: Option<&Bound<'py, PyAny>>,
    models_dir: Option<PathBuf>,
) -> PyResult<Bound<'py, PyDict>> {
    let mut c = scenarios::robustness::RobustnessConfig::default();
    common_overrides!(c, duration, dt, integrator, models_dir);
    let r = detached(py, || scenarios::robustness::run(&c))?;
    report_dict(
        py,
        &r,
        &[
            ("exact", tracking_dict(py, &r.exact)?),
            (
                "exact_without_coriolis",
                tracking_dict(py, &r.exact_without_coriolis)?,
            ),
            ("perturbed", tracking_dict(py, &r.perturbed)?),
            (
                "perturbed_without_coriolis",
                tracking_dict(py, &r.perturbed_without_coriolis)?,
            ),
        ],
    )
}
