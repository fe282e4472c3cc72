//! `RapierRig.run` and `RigSimulator.run(duration, controller, reference)`: the servo loop of a
//! multi-arm rig — on rapier or on osc-sim's own closed-chain integrator, through the one
//! [`RigPlant`] interface — with an `osc.MultiArmTracking` controller, run in Rust with the GIL
//! released, the grasp wrenches recorded at every step.
//!
//! The reference is a dict of the entries of `MultiArmTracking.torque` (position, velocity,
//! acceleration, orientation, angular_velocity, angular_acceleration, internal_forces): fixed,
//! or with one more leading dimension, one sample per step — parsed (and validated) before the
//! loop, which then allocates only inside rapier's step — or a callable `t -> dict`, called at
//! every step with the GIL taken for that call only (as `Simulator.run`). Ctrl-C stops a run
//! within 256 steps (KeyboardInterrupt; the state is that of the last completed step).

use osc_core::controller::{ControlInput, Controller};
use osc_core::multi_arm::MultiArmReference;
use osc_core::operational::TaskSelection;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::arrays;
use crate::controllers::reference::{PoseReferenceKind, from_arguments};
use crate::errors::osc_error;
use crate::multi_arm_controller::PyMultiArmTracking;
use crate::rapier_rig::PyRapierRig;
use crate::rig_simulator::PyRigSimulator;
use crate::run::TICKS_PER_SIGNAL_CHECK;

/// What the rig loop needs of a closed-chain plant.
pub(crate) trait RigPlant {
    fn rig(&self) -> &osc_core::multi_arm::MultiArmRig;
    fn time(&self) -> f64;
    fn dt(&self) -> f64;
    fn q(&self) -> &[f64];
    fn qd(&self) -> &[f64];
    fn object_pose(&self) -> osc_sim::Result<osc_core::spatial::Transform>;
    /// The grasp wrenches h_i of the plant's convention (see the `run` docstrings).
    fn grasp_wrenches(&self) -> &[nalgebra::Vector6<f64>];
    /// Largest loop-closure error (m, rad).
    fn loop_closure(&self) -> osc_sim::Result<(f64, f64)>;
    /// Holds the stacked torques `tau` from now (before the state is recorded: a plant that
    /// reports the constraint wrenches of the current state does so with these torques).
    fn hold(&mut self, tau: &[f64]) -> osc_sim::Result<()>;
    /// One step with the held torques `tau`.
    fn advance(&mut self, tau: &[f64]) -> osc_sim::Result<()>;
}

impl RigPlant for osc_sim::rapier_backend::RapierRig {
    fn rig(&self) -> &osc_core::multi_arm::MultiArmRig {
        osc_sim::rapier_backend::RapierRig::rig(self)
    }
    fn time(&self) -> f64 {
        osc_sim::rapier_backend::RapierRig::time(self)
    }
    fn dt(&self) -> f64 {
        osc_sim::rapier_backend::RapierRig::dt(self)
    }
    fn q(&self) -> &[f64] {
        osc_sim::rapier_backend::RapierRig::q(self)
    }
    fn qd(&self) -> &[f64] {
        osc_sim::rapier_backend::RapierRig::qd(self)
    }
    fn object_pose(&self) -> osc_sim::Result<osc_core::spatial::Transform> {
        osc_sim::rapier_backend::RapierRig::object_pose(self)
    }
    fn grasp_wrenches(&self) -> &[nalgebra::Vector6<f64>] {
        osc_sim::rapier_backend::RapierRig::grasp_wrenches(self)
    }
    fn loop_closure(&self) -> osc_sim::Result<(f64, f64)> {
        let e = self.max_loop_closure_error()?;
        Ok((e.position, e.orientation))
    }
    fn hold(&mut self, _: &[f64]) -> osc_sim::Result<()> {
        Ok(()) // rapier reads the torques at its step
    }
    fn advance(&mut self, tau: &[f64]) -> osc_sim::Result<()> {
        self.step(tau, None)
    }
}

impl RigPlant for osc_sim::rig::RigSimulator {
    fn rig(&self) -> &osc_core::multi_arm::MultiArmRig {
        osc_sim::rig::RigSimulator::rig(self)
    }
    fn time(&self) -> f64 {
        osc_sim::rig::RigSimulator::time(self)
    }
    fn dt(&self) -> f64 {
        self.step_size()
    }
    fn q(&self) -> &[f64] {
        self.state().q.as_slice()
    }
    fn qd(&self) -> &[f64] {
        self.state().qd.as_slice()
    }
    fn object_pose(&self) -> osc_sim::Result<osc_core::spatial::Transform> {
        Ok(self.state().object_pose)
    }
    fn grasp_wrenches(&self) -> &[nalgebra::Vector6<f64>] {
        osc_sim::rig::RigSimulator::grasp_wrenches(self)
    }
    fn loop_closure(&self) -> osc_sim::Result<(f64, f64)> {
        Ok((self.constraint_position_error(), self.constraint_error()))
    }
    fn hold(&mut self, tau: &[f64]) -> osc_sim::Result<()> {
        self.set_command(tau)
    }
    fn advance(&mut self, _: &[f64]) -> osc_sim::Result<()> {
        self.step()
    }
}

/// The reference entries of a multi-arm run.
const KEYS: [&str; 9] = [
    "position",
    "velocity",
    "acceleration",
    "orientation",
    "angular_velocity",
    "angular_acceleration",
    "internal_forces",
    "force",
    "sensed_force",
];

/// One reference from the entries `get(name)` (None: absent).
fn reference_from<'py>(
    get: &dyn Fn(&str) -> PyResult<Option<Bound<'py, PyAny>>>,
    internal_dim: usize,
) -> PyResult<MultiArmReference> {
    let entries: Vec<Option<Bound<'py, PyAny>>> =
        KEYS[..6].iter().map(|k| get(k)).collect::<PyResult<_>>()?;
    let pose = from_arguments(
        &PoseReferenceKind {
            selection: TaskSelection::Pose,
        },
        &[
            ("position", entries[0].as_ref()),
            ("velocity", entries[1].as_ref()),
            ("acceleration", entries[2].as_ref()),
            ("orientation", entries[3].as_ref()),
            ("angular_velocity", entries[4].as_ref()),
            ("angular_acceleration", entries[5].as_ref()),
        ],
    )?;
    let mut internal = nalgebra::DVector::zeros(internal_dim);
    if let Some(t) = get("internal_forces")? {
        arrays::read_vector(&t, "internal_forces", internal.as_mut_slice())?;
        arrays::check_finite("internal_forces", internal.as_slice())?;
    }
    let (force, sensed_force) = crate::multi_arm_controller::contact_wrenches(
        get("force")?.as_ref(),
        get("sensed_force")?.as_ref(),
    )?;
    Ok(MultiArmReference {
        pose,
        internal_forces: internal,
        force,
        sensed_force,
    })
}

/// Checks that every key of a reference dict is one of [`KEYS`].
fn check_keys(dict: &Bound<'_, PyDict>) -> PyResult<()> {
    for (k, _) in dict.iter() {
        let name: String = k
            .extract()
            .map_err(|_| osc_error("`reference` keys must be str"))?;
        if !KEYS.contains(&name.as_str()) {
            return Err(osc_error(format!(
                "`reference` has an unknown entry {name:?}; the entries are {}",
                KEYS.join(", ")
            )));
        }
    }
    Ok(())
}

/// Where the reference of each step comes from.
enum RigReference {
    /// Parsed before the run: one fixed reference, or one per step.
    Parsed(Vec<MultiArmReference>),
    /// A Python function of time, with the reference it returned last and the exception it
    /// raised, if any.
    Callable {
        function: Py<PyAny>,
        current: MultiArmReference,
        internal_dim: usize,
        error: Option<PyErr>,
    },
}

impl RigReference {
    /// The source from the `reference` argument of `run`, for a run of `steps` steps from
    /// time `t0` (a callable is called once at `t0` to check it).
    fn new(
        reference: &Bound<'_, PyAny>,
        steps: usize,
        internal_dim: usize,
        t0: f64,
    ) -> PyResult<Self> {
        if let Ok(dict) = reference.cast::<PyDict>() {
            return Ok(Self::Parsed(references(dict, steps, internal_dim)?));
        }
        if reference.is_callable() {
            let current = returned(&reference.call1((t0,))?, internal_dim)?;
            return Ok(Self::Callable {
                function: reference.clone().unbind(),
                current,
                internal_dim,
                error: None,
            });
        }
        Err(osc_error(format!(
            "`reference` must be a dict with the entries {} (fixed, or one sample per step), \
             or a callable t -> dict",
            KEYS.join(", ")
        )))
    }

    /// The reference of step `k` at time `t` (a callable is called with the GIL); `None` when
    /// the callable raised or returned a bad dict (the exception is kept in `error`).
    fn at(&mut self, k: usize, t: f64) -> Option<&MultiArmReference> {
        match self {
            Self::Parsed(refs) => Some(&refs[k.min(refs.len() - 1)]),
            Self::Callable {
                function,
                current,
                internal_dim,
                error,
            } => {
                let value = Python::attach(|py| {
                    returned(function.bind(py).call1((t,))?.as_any(), *internal_dim)
                });
                match value {
                    Ok(r) => {
                        *current = r;
                        Some(current)
                    }
                    Err(e) => {
                        *error = Some(e);
                        None
                    }
                }
            }
        }
    }

    /// The exception a reference function raised, if any.
    fn take_error(&mut self) -> Option<PyErr> {
        match self {
            Self::Parsed(_) => None,
            Self::Callable { error, .. } => error.take(),
        }
    }
}

/// The reference a reference function returned.
fn returned(value: &Bound<'_, PyAny>, internal_dim: usize) -> PyResult<MultiArmReference> {
    let dict = value.cast::<PyDict>().map_err(|_| {
        osc_error("the `reference` function must return a dict of the reference entries")
    })?;
    check_keys(dict)?;
    if dict.get_item("position")?.is_none() {
        return Err(osc_error("`reference` needs \"position\" (3)"));
    }
    reference_from(
        &|name| Ok(dict.get_item(name)?.filter(|v| !v.is_none())),
        internal_dim,
    )
}

/// The references of a run of `steps` steps: one fixed, or one per step.
fn references<'py>(
    dict: &Bound<'py, PyDict>,
    steps: usize,
    internal_dim: usize,
) -> PyResult<Vec<MultiArmReference>> {
    check_keys(dict)?;
    let position = dict
        .get_item("position")?
        .ok_or_else(|| osc_error("`reference` needs \"position\" (3, or (steps, 3))"))?;
    let sampled = arrays::float_array(&position, "position")?;
    let sampled = numpy::PyUntypedArrayMethods::ndim(&sampled) == 2;
    if !sampled {
        return Ok(vec![reference_from(
            &|name| Ok(dict.get_item(name)?.filter(|v| !v.is_none())),
            internal_dim,
        )?]);
    }
    let mut out = Vec::with_capacity(steps);
    let np: Vec<(&str, Option<Bound<'py, PyAny>>)> = KEYS
        .iter()
        .map(|k| Ok((*k, dict.get_item(*k)?.filter(|v| !v.is_none()))))
        .collect::<PyResult<_>>()?;
    for (name, value) in &np {
        if let Some(v) = value {
            let len = v.len().map_err(|_| {
                osc_error(format!(
                    "`reference[{name:?}]` must be an array with one sample per step"
                ))
            })?;
            if len < steps {
                return Err(osc_error(format!(
                    "`reference[{name:?}]` has {len} samples, the run has {steps} steps"
                )));
            }
        }
    }
    for k in 0..steps {
        out.push(reference_from(
            &|name| {
                let value = np
                    .iter()
                    .find(|(n, _)| *n == name)
                    .and_then(|(_, v)| v.as_ref());
                value.map(|v| v.get_item(k)).transpose()
            },
            internal_dim,
        )?);
    }
    Ok(out)
}

/// The body of both `run` methods (their docstrings).
fn run_loop<'py, P: RigPlant + Send>(
    py: Python<'py>,
    sim: &mut P,
    duration: f64,
    mut controller: PyRefMut<'py, PyMultiArmTracking>,
    reference: &Bound<'py, PyAny>,
    record_every: usize,
) -> PyResult<Bound<'py, PyDict>> {
    if !(duration.is_finite() && duration >= 0.0) {
        return Err(osc_error(format!(
            "`duration` must be finite and non-negative, got {duration}"
        )));
    }
    if record_every == 0 {
        return Err(osc_error("`record_every` must be at least 1"));
    }
    let steps = (duration / sim.dt() - 1e-9).ceil().max(0.0) as usize;
    let internal_dim = controller.internal_dim();
    let mut refs = RigReference::new(reference, steps.max(1), internal_dim, sim.time())?;
    let (rig, data, ctrl) = controller.loop_parts();
    if rig != sim.rig() {
        return Err(osc_error(
            "`controller` is for another rig than this simulator's",
        ));
    }
    let (dof, arms) = (rig.dof(), rig.arm_count());
    let rows = steps / record_every + 1 + usize::from(!steps.is_multiple_of(record_every));
    let mut rec = Record::new(rows, dof, arms);
    let mut tau = vec![0.0; dof];
    let mut interrupt: Option<PyErr> = None;
    let result = py.detach(|| -> Result<(), String> {
        let mut err3 = [0.0; 3];
        for k in 0..steps {
            if (k as u64 + 1).is_multiple_of(TICKS_PER_SIGNAL_CHECK) {
                if let Err(e) = Python::attach(|py| py.check_signals()) {
                    interrupt = Some(e);
                    return Err(String::new());
                }
            }
            let Some(r) = refs.at(k, sim.time()) else {
                return Err(String::new());
            };
            let input = ControlInput::new(sim.q(), sim.qd()).at_time(sim.time());
            ctrl.torque(rig, data, &input, r, &mut tau)
                .map_err(|e| e.to_string())?;
            err3.copy_from_slice(ctrl.last_command().position_error.as_slice());
            sim.hold(&tau).map_err(|e| e.to_string())?;
            if k.is_multiple_of(record_every) {
                rec.push(&*sim, &tau, &err3).map_err(|e| e.to_string())?;
            }
            sim.advance(&tau).map_err(|e| e.to_string())?;
        }
        tau.fill(0.0);
        sim.hold(&tau).map_err(|e| e.to_string())?;
        rec.push(&*sim, &tau, &[0.0; 3])
            .map_err(|e| e.to_string())?;
        Ok(())
    });
    if steps > 0 && result.is_ok() {
        controller.set_stepped();
    }
    if let Some(e) = interrupt.or_else(|| refs.take_error()) {
        return Err(e);
    }
    result.map_err(osc_error)?;
    rec.into_dict(py)
}

#[pymethods]
impl PyRapierRig {
    /// Runs `controller` (an `osc.MultiArmTracking` for this rig) for `duration` s, one control
    /// step per simulation step (the same as calling `controller.torque` and `step` in a
    /// Python loop), in Rust with the GIL released. Returns the recorded series
    /// (every `record_every` steps, and the state at the start): "t" (K), "q", "qd" (K, Σ nᵢ),
    /// "tau" (K, Σ nᵢ; the torque applied from that instant, the last row zero),
    /// "object_position" (K, 3), "object_rotation" (K, 3, 3), "grasp_wrenches" (K, N, 6, those
    /// of the step that ended at that instant; in the first row those of the step before the
    /// run, zero on a new simulator), "position_error" (K, 3,
    /// x − x_d of the controller at that instant, zero at the end) and
    /// "loop_closure_error" (K, 2: m, rad).
    ///
    /// `reference`: a dict of the entries of `MultiArmTracking.torque` (position, velocity,
    /// acceleration, orientation, angular_velocity, angular_acceleration, internal_forces),
    /// fixed, or with one more leading dimension: one sample per step; or a callable t -> dict
    /// of those entries, called at every step (with the GIL, for that call only).
    ///
    /// Raises:
    ///     OscError: a controller for another rig, a bad reference, a failing control step or
    ///         a diverged simulation step.
    ///     KeyboardInterrupt: Ctrl-C (checked every 256 steps); the exception a reference
    ///         function raised, as it is. The state is that of the last completed step.
    #[pyo3(signature = (duration, controller, reference, *, record_every = 1))]
    fn run<'py>(
        &mut self,
        py: Python<'py>,
        duration: f64,
        controller: PyRefMut<'py, PyMultiArmTracking>,
        reference: &Bound<'py, PyAny>,
        record_every: usize,
    ) -> PyResult<Bound<'py, PyDict>> {
        let out = run_loop(
            py,
            &mut self.sim,
            duration,
            controller,
            reference,
            record_every,
        );
        self.tau.fill(0.0);
        out
    }
}

#[pymethods]
impl PyRigSimulator {
    /// As `RapierRig.run`, on osc-sim's closed-chain integrator: `controller` (an
    /// `osc.MultiArmTracking` for this rig) for `duration` s, one control step per simulation
    /// step, GIL released. The recorded "grasp_wrenches" are the constraint wrenches at that
    /// instant with the torque applied from it (the last row: with zero torque);
    /// "loop_closure_error" is (position m, largest |Φ| component). Call `assemble` first.
    ///
    /// Raises:
    ///     OscError: a controller for another rig, a bad reference, a failing control step or
    ///         simulation step (the state is that of the last completed step).
    #[pyo3(signature = (duration, controller, reference, *, record_every = 1))]
    fn run<'py>(
        &mut self,
        py: Python<'py>,
        duration: f64,
        controller: PyRefMut<'py, PyMultiArmTracking>,
        reference: &Bound<'py, PyAny>,
        record_every: usize,
    ) -> PyResult<Bound<'py, PyDict>> {
        run_loop(
            py,
            self.simulator_mut(),
            duration,
            controller,
            reference,
            record_every,
        )
    }
}

/// The recorded series of a run.
struct Record {
    dof: usize,
    arms: usize,
    rows: usize,
    t: Vec<f64>,
    q: Vec<f64>,
    qd: Vec<f64>,
    tau: Vec<f64>,
    position: Vec<f64>,
    rotation: Vec<f64>,
    wrenches: Vec<f64>,
    error: Vec<f64>,
    closure: Vec<f64>,
}

impl Record {
    fn new(rows: usize, dof: usize, arms: usize) -> Self {
        Self {
            dof,
            arms,
            rows: 0,
            t: Vec::with_capacity(rows),
            q: Vec::with_capacity(rows * dof),
            qd: Vec::with_capacity(rows * dof),
            tau: Vec::with_capacity(rows * dof),
            position: Vec::with_capacity(rows * 3),
            rotation: Vec::with_capacity(rows * 9),
            wrenches: Vec::with_capacity(rows * arms * 6),
            error: Vec::with_capacity(rows * 3),
            closure: Vec::with_capacity(rows * 2),
        }
    }

    fn push<P: RigPlant>(&mut self, sim: &P, tau: &[f64], error: &[f64; 3]) -> osc_sim::Result<()> {
        let pose = sim.object_pose()?;
        let closure = sim.loop_closure()?;
        self.t.push(sim.time());
        self.q.extend_from_slice(sim.q());
        self.qd.extend_from_slice(sim.qd());
        self.tau.extend_from_slice(tau);
        self.position.extend_from_slice(pose.translation.as_slice());
        for r in 0..3 {
            for c in 0..3 {
                self.rotation.push(pose.rotation[(r, c)]);
            }
        }
        for h in sim.grasp_wrenches() {
            self.wrenches.extend_from_slice(h.as_slice());
        }
        self.error.extend_from_slice(error);
        self.closure.extend_from_slice(&[closure.0, closure.1]);
        self.rows += 1;
        Ok(())
    }

    fn into_dict(self, py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
        let d = PyDict::new(py);
        let k = self.rows;
        let put = |name: &str, shape: &[usize], values: &[f64]| -> PyResult<()> {
            let a = arrays::output(py, name, shape, None, |s| s.copy_from_slice(values))?;
            d.set_item(name, a)
        };
        put("t", &[k], &self.t)?;
        put("q", &[k, self.dof], &self.q)?;
        put("qd", &[k, self.dof], &self.qd)?;
        put("tau", &[k, self.dof], &self.tau)?;
        put("object_position", &[k, 3], &self.position)?;
        put("object_rotation", &[k, 3, 3], &self.rotation)?;
        put("grasp_wrenches", &[k, self.arms, 6], &self.wrenches)?;
        put("position_error", &[k, 3], &self.error)?;
        put("loop_closure_error", &[k, 2], &self.closure)?;
        Ok(d)
    }
}
