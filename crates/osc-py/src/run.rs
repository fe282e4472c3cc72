//! `run(duration, controller, reference)` of `osc.Simulator` and `osc.RapierSimulator`: the
//! servo loop of osc-sim ([`osc_sim::servo::run`]) on either plant, with
//!
//! * any built-in controller class ([`crate::controllers::LoopController`]): a copy of its
//!   osc-core controller runs in Rust with the GIL released and is written back after the run
//!   (so that its diagnostics show the last step);
//! * a reference that is fixed (a dict of the class's reference entries), sampled per servo
//!   tick (the same dict with one more leading dimension, at least one sample per tick) or a
//!   Python callable `t -> dict` (the GIL is taken for that call only);
//! * or a Python callable controller `f(readings) -> tau`, called at every servo tick with the
//!   GIL held and the dict of `measure()`;
//! * or no controller (zero torque).
//!
//! The recorded series come back as numpy arrays ([`recorder_dict`]).

use osc_core::controller::{ControlInput, Controller, ZeroTorque};
use osc_core::{Data, FrameId, Model, OscError};
use osc_sim::progress::ProgressMode;
use osc_sim::servo::{ReferenceSource, ServoSchedule, steps_in};
use osc_sim::{ControlLoop, Plant, Recorder, SimError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::args::resolve_frame;
use crate::arrays;
use crate::controllers::reference::{ReferenceKind, from_dict, sample_of};
use crate::controllers::{LoopController, LoopVisitor, visit_controller};
use crate::errors::{IntoSimResult, osc_error};
use crate::reports::{readings_dict, recorder_dict};

/// Plant steps between two checks for Ctrl-C in a long GIL-free `step(tau, steps)` (about
/// 10–50 ms of computation for the bundled arms).
pub(crate) const STEPS_PER_SIGNAL_CHECK: u64 = 10_000;

/// Runs `advance(n)` for `steps` steps in total: at once with the GIL held for up to 1000
/// steps, else in GIL-free chunks of [`STEPS_PER_SIGNAL_CHECK`] with Ctrl-C checked between
/// them (the state is that of the last completed chunk when `KeyboardInterrupt` is raised).
/// The `step(…, steps)` of every simulator class.
pub(crate) fn step_in_chunks(
    py: Python<'_>,
    steps: u64,
    mut advance: impl FnMut(u64) -> osc_sim::Result<()> + Send,
) -> PyResult<()> {
    if steps <= 1000 {
        return advance(steps).sim();
    }
    let mut left = steps;
    while left > 0 {
        let chunk = left.min(STEPS_PER_SIGNAL_CHECK);
        py.detach(|| advance(chunk)).sim()?;
        left -= chunk;
        py.check_signals()?;
    }
    Ok(())
}

/// Servo ticks between two checks for Ctrl-C in a GIL-free `run` (the GIL is taken for the
/// check only; a few milliseconds of simulation for the bundled arms).
pub(crate) const TICKS_PER_SIGNAL_CHECK: u64 = 256;

/// Counts the servo ticks of a run and checks for Ctrl-C every [`TICKS_PER_SIGNAL_CHECK`].
#[derive(Debug, Default)]
struct SignalCheck {
    ticks: u64,
}

impl SignalCheck {
    /// One tick: `KeyboardInterrupt` (or the exception of another signal handler) when due.
    fn tick(&mut self) -> PyResult<()> {
        self.ticks += 1;
        if self.ticks.is_multiple_of(TICKS_PER_SIGNAL_CHECK) {
            Python::attach(|py| py.check_signals())
        } else {
            Ok(())
        }
    }
}

/// The error that stops the servo loop when a signal handler raised (the exception itself is
/// kept and re-raised after the run).
fn interrupted() -> SimError {
    SimError::InvalidParameter {
        name: "run",
        reason: "interrupted by a signal".into(),
    }
}

/// The reference source of a run without a reference (zero torque): only the Ctrl-C checks.
#[derive(Debug, Default)]
struct Interruptible {
    signals: SignalCheck,
    error: Option<PyErr>,
}

impl ReferenceSource<()> for Interruptible {
    fn update(&mut self, _: f64, _: &mut ()) -> osc_sim::Result<()> {
        self.signals.tick().map_err(|e| {
            self.error = Some(e);
            interrupted()
        })
    }
}

/// What a run hands back: the recorded series (or the error that ended the run) and the loop,
/// whose controller the Python object takes back.
type Executed<'py, C, S> = (PyResult<Bound<'py, PyDict>>, ControlLoop<C, S>);

/// The arguments of a `run` call, as given by Python.
pub(crate) struct RunArgs<'a, 'py> {
    pub(crate) duration: f64,
    pub(crate) controller: Option<&'a Bound<'py, PyAny>>,
    pub(crate) reference: Option<&'a Bound<'py, PyAny>>,
    pub(crate) frame: Option<&'a Bound<'py, PyAny>>,
    pub(crate) record_every: usize,
}

/// The plant side of a run: the plant, its model, servo schedule and progress mode, and
/// whether its contact force is recorded.
pub(crate) struct RunPlant<'a, P> {
    pub(crate) plant: &'a mut P,
    pub(crate) model: &'a Model,
    pub(crate) schedule: ServoSchedule,
    pub(crate) progress: ProgressMode,
    pub(crate) record_contact: bool,
}

/// The body of `Simulator.run` and `RapierSimulator.run` (module docs).
pub(crate) fn run_plant<'py, P: Plant + Send>(
    py: Python<'py>,
    plant: RunPlant<'_, P>,
    args: RunArgs<'_, 'py>,
) -> PyResult<Bound<'py, PyDict>> {
    let RunArgs {
        duration,
        controller,
        reference,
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
    let frame = frame.map(|f| resolve_frame(plant.model, f)).transpose()?;
    let reference = reference.filter(|r| !r.is_none());
    let run = Run {
        py,
        plant,
        duration,
        reference,
        frame,
        record_every,
    };
    match controller.filter(|c| !c.is_none()) {
        None => {
            run.no_reference("a run without a controller")?;
            let model = run.plant.model.clone();
            let control = ControlLoop::new(ZeroTorque, model, (), Interruptible::default());
            let (dict, control) = run.execute(control, None, true)?;
            dict_or_raised(dict, control.into_parts().1.error)
        }
        Some(c) => {
            let run = match visit_controller(c, run) {
                Ok(result) => return result,
                Err(run) => run,
            };
            if c.is_callable() {
                run.no_reference("a Python controller f(readings) -> tau")?;
                let controller = PythonController {
                    callback: c.clone().unbind(),
                    error: None,
                };
                let model = run.plant.model.clone();
                let (dict, control) =
                    run.execute(ControlLoop::fixed(controller, model, ()), None, false)?;
                return dict_or_raised(dict, control.into_controller().error);
            }
            Err(osc_error(format!(
                "`controller` must be None, an osc controller (PassiveController, \
                 DynamicDecoupling, GoalPositionController, TrajectoryTracking, \
                 UnifiedMotionForce, TwoRateController, TaskHierarchy, \
                 SingularityAwareController, ComputedTorque, JointPid) or a callable f(readings) -> tau, got {}",
                c.get_type().name()?
            )))
        }
    }
}

/// One run being set up.
struct Run<'a, 'b, 'py, P> {
    py: Python<'py>,
    plant: RunPlant<'a, P>,
    duration: f64,
    reference: Option<&'b Bound<'py, PyAny>>,
    frame: Option<FrameId>,
    record_every: usize,
}

impl<'a, 'b, 'py, P: Plant + Send> Run<'a, 'b, 'py, P> {
    /// A controller without a reference: `reference` must not be given.
    fn no_reference(&self, what: &str) -> PyResult<()> {
        match self.reference {
            Some(_) => Err(osc_error(format!("`reference` is not used by {what}"))),
            None => Ok(()),
        }
    }

    /// The number of servo ticks of the run.
    fn ticks(&self) -> PyResult<usize> {
        let steps = steps_in(self.duration, self.plant.plant.step_size()).sim()?;
        Ok(steps.div_ceil(self.plant.schedule.servo_steps() as u64) as usize)
    }

    /// Runs `control` on the plant, recording `frame` (or the run's frame) and the contact
    /// force; `detach`: with the GIL released. Returns the recorded series and the loop.
    fn execute<C, S>(
        self,
        mut control: ControlLoop<C, S>,
        default_frame: Option<FrameId>,
        detach: bool,
    ) -> PyResult<Executed<'py, C, S>>
    where
        C: Controller + Send,
        C::System: Send,
        osc_core::controller::WorkspaceOf<C>: Send,
        C::Reference: Send,
        S: ReferenceSource<C::Reference> + Send,
    {
        let RunPlant {
            plant,
            model,
            schedule,
            progress,
            record_contact,
        } = self.plant;
        let mut recorder = Recorder::new(model.dof())
            .with_decimation(self.record_every)
            .sim()?;
        if let Some(f) = self.frame.or(default_frame) {
            recorder = recorder.with_frame(f).sim()?;
        }
        if record_contact {
            recorder = recorder.with_contact_force().sim()?;
        }
        let duration = self.duration;
        let mut body = || {
            osc_sim::servo::run(
                plant,
                &schedule,
                progress,
                duration,
                &mut control,
                Some(&mut recorder),
            )
        };
        let result = if detach { self.py.detach(body) } else { body() };
        let dict = result.sim().and_then(|_| recorder_dict(self.py, &recorder));
        Ok((dict, control))
    }
}

/// A run's result, or the Python exception raised inside it (which caused the run's error).
fn dict_or_raised<'py>(
    dict: PyResult<Bound<'py, PyDict>>,
    raised: Option<PyErr>,
) -> PyResult<Bound<'py, PyDict>> {
    match raised {
        Some(e) => Err(e),
        None => dict,
    }
}

impl<'a, 'b, 'py, P: Plant + Send> LoopVisitor for Run<'a, 'b, 'py, P> {
    type Output = PyResult<Bound<'py, PyDict>>;

    fn visit<W: LoopController>(self, controller: &mut W) -> Self::Output {
        let mut core = controller.core();
        controller.prepare(&mut core, self.plant.schedule.servo_period())?;
        let system = controller
            .model()
            .cloned()
            .unwrap_or_else(|| self.plant.model.clone());
        if system.dof() != self.plant.model.dof() {
            return Err(osc_error(format!(
                "`controller` is for a model of {} joints, the simulator's has {}",
                system.dof(),
                self.plant.model.dof()
            )));
        }
        let kind = controller.kind();
        let (initial, source) =
            PyReference::new(kind, self.reference, self.ticks()?, self.plant.plant.time())?;
        let control = ControlLoop::new(core, system, initial, source);
        let (dict, control) = self.execute(control, controller.frame(), true)?;
        let (core, source) = control.into_parts();
        controller.restore(core);
        dict_or_raised(dict, source.error)
    }
}

/// Where the reference of a run comes from (module docs).
enum ReferenceOrigin<R> {
    /// A fixed reference: the initial value is kept.
    Fixed,
    /// One sample per servo tick, consumed in order.
    Sampled { samples: Vec<R>, next: usize },
    /// A Python function of time.
    Callable(Py<PyAny>),
}

/// A reference source of a run and the Python exception a callable raised, if any.
struct PyReference<K: ReferenceKind> {
    kind: K,
    origin: ReferenceOrigin<K::Reference>,
    signals: SignalCheck,
    error: Option<PyErr>,
}

impl<K: ReferenceKind> PyReference<K> {
    /// The initial reference and the source, from the `reference` argument of `run` for a run
    /// of `ticks` servo ticks starting at `t0`.
    fn new(
        kind: K,
        reference: Option<&Bound<'_, PyAny>>,
        ticks: usize,
        t0: f64,
    ) -> PyResult<(K::Reference, Self)> {
        let missing = || {
            osc_error(format!(
                "`reference` is required: a dict with the entries {} (fixed, or one sample per \
                 servo tick), or a callable t -> dict",
                kind.keys()
                    .iter()
                    .map(|(k, _)| *k)
                    .collect::<Vec<_>>()
                    .join(", ")
            ))
        };
        let reference = reference.ok_or_else(missing)?;
        if let Ok(dict) = reference.cast::<PyDict>() {
            kind.check_names(dict)?;
            return match kind.sample_count(dict)? {
                None => {
                    let fixed = from_dict(&kind, dict)?;
                    Ok((fixed, Self::with(kind, ReferenceOrigin::Fixed)))
                }
                Some(count) => {
                    if count < ticks {
                        return Err(osc_error(format!(
                            "`reference` has {count} samples, the run has {ticks} servo ticks \
                             (one sample per tick)"
                        )));
                    }
                    let samples = (0..ticks)
                        .map(|k| sample_of(&kind, dict, k))
                        .collect::<PyResult<Vec<_>>>()?;
                    let initial = sample_of(&kind, dict, 0)?;
                    Ok((
                        initial,
                        Self::with(kind, ReferenceOrigin::Sampled { samples, next: 0 }),
                    ))
                }
            };
        }
        if reference.is_callable() {
            // Called once before the run: checks the function and gives the initial value.
            let value = reference.call1((t0,))?;
            let initial = Self::parse_returned(&kind, &value)?;
            return Ok((
                initial,
                Self::with(kind, ReferenceOrigin::Callable(reference.clone().unbind())),
            ));
        }
        Err(missing())
    }

    fn with(kind: K, origin: ReferenceOrigin<K::Reference>) -> Self {
        Self {
            kind,
            origin,
            signals: SignalCheck::default(),
            error: None,
        }
    }

    /// The reference returned by a reference function.
    fn parse_returned(kind: &K, value: &Bound<'_, PyAny>) -> PyResult<K::Reference> {
        let dict = value.cast::<PyDict>().map_err(|_| {
            osc_error("the `reference` function must return a dict of the reference entries")
        })?;
        from_dict(kind, dict)
    }
}

impl<K: ReferenceKind> ReferenceSource<K::Reference> for PyReference<K> {
    fn update(&mut self, time: f64, reference: &mut K::Reference) -> osc_sim::Result<()> {
        if let Err(e) = self.signals.tick() {
            self.error = Some(e);
            return Err(interrupted());
        }
        match &mut self.origin {
            ReferenceOrigin::Fixed => Ok(()),
            ReferenceOrigin::Sampled { samples, next } => {
                let sample = samples.get_mut(*next).ok_or(SimError::InvalidParameter {
                    name: "reference",
                    reason: "ran out of samples".into(),
                })?;
                std::mem::swap(reference, sample);
                *next += 1;
                Ok(())
            }
            ReferenceOrigin::Callable(function) => {
                let kind = &self.kind;
                let result = Python::attach(|py| -> PyResult<()> {
                    py.check_signals()?;
                    let value = function.call1(py, (time,))?;
                    let value = value.bind(py);
                    let dict = value.cast::<PyDict>().map_err(|_| {
                        osc_error(
                            "the `reference` function must return a dict of the reference \
                             entries",
                        )
                    })?;
                    kind.check_names(dict)?;
                    kind.parse_into(
                        &|name| Ok(dict.get_item(name)?.filter(|v| !v.is_none())),
                        reference,
                    )
                });
                result.map_err(|e| {
                    self.error = Some(e);
                    SimError::InvalidParameter {
                        name: "reference",
                        reason: "the reference function raised".into(),
                    }
                })
            }
        }
    }
}

/// A Python callable `f(readings) -> tau` as a controller: called at every servo tick with the
/// dict of `measure()` ([`readings_dict`]).
struct PythonController {
    callback: Py<PyAny>,
    /// The exception the callable raised, re-raised after the run.
    error: Option<PyErr>,
}

impl Controller for PythonController {
    type System = Model;
    type Reference = ();

    fn torque(
        &mut self,
        _: &Model,
        _: &mut Data,
        input: &ControlInput<'_>,
        _: &(),
        out: &mut [f64],
    ) -> osc_core::Result<()> {
        let callback = &self.callback;
        let result = Python::attach(|py| -> PyResult<()> {
            py.check_signals()?;
            let arg = readings_dict(py, input)?;
            let value = callback.call1(py, (arg,))?;
            let torque =
                arrays::vector(value.bind(py), "the controller's torque", Some(out.len()))?;
            arrays::check_finite("the controller's torque", &torque)?;
            out.copy_from_slice(&torque);
            Ok(())
        });
        result.map_err(|e| {
            self.error = Some(e);
            OscError::InvalidArgument {
                argument: "controller",
                reason: "the Python controller raised".into(),
            }
        })
    }
}
