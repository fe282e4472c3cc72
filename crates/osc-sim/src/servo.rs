//! The controller in the loop: any [`osc_core::Controller`] computes joint torques at its own
//! rate, the plant holds them between servo ticks (zero-order hold), and the optional low-rate
//! [`Controller::refresh`] implements the two-rate structure of §4.4.5 (dynamic coefficients
//! refreshed at a lower rate than the servo).
//!
//! A [`ControlLoop`] is a controller with what it needs in the loop: its own copy of the system
//! it commands (the robot [`osc_core::Model`], never the plant's internals), its workspace, and
//! its reference, updated at every servo tick by a [`ReferenceSource`] (a fixed set-point,
//! [`FixedReference`], or any `FnMut(t, &mut reference)`). The plant's sensor readings
//! ([`SensorReadings::control_input`]: the encoders' q and q̇, the wrist sensor's wrench) are
//! the controller's [`osc_core::ControlInput`].
//!
//! Timing of [`run`], with h the plant step, k = servo period / h and r = refresh period /
//! servo period (both integers, checked by [`ServoSchedule::new`]; the refresh period is the
//! schedule's, or else the controller's own [`Controller::refresh_period`]): at every step index
//! s of the run (s = 0, 1, …, counted from the start of the run),
//!
//! 1. if s is a multiple of k (a servo tick): the sensors are sampled
//!    ([`Plant::measure`]); the reference is updated at the reading's time; if the tick index is
//!    a multiple of r, [`Controller::refresh`] is called; then [`Controller::torque`], and the
//!    result becomes the held command ([`Plant::set_command`]);
//! 2. if the recorder is due (s a multiple of its decimation), one row is recorded: the state at
//!    the start of the step, the torque applied over it and the controller's
//!    [`Controller::task_error`];
//! 3. the plant advances by h.
//!
//! After the last step the final state is recorded (when due). The controller thus sees the
//! sensors at t = s h and its torque acts over [s h, (s + k) h). Nothing in the loop allocates
//! after the first tick, and the loop is generic (no dynamic dispatch).

use osc_core::controller::{ControlledSystem, Controller, WorkspaceOf};

use crate::error::{Result, SimError, check_positive};
use crate::plant::Plant;
use crate::progress::{Progress, ProgressMode};
use crate::recording::Recorder;
use crate::sensors::SensorReadings;

/// Where the reference of a [`ControlLoop`] comes from: updated in place at every servo tick.
pub trait ReferenceSource<R> {
    /// Writes the reference at time `time` (s) into `reference`.
    fn update(&mut self, time: f64, reference: &mut R) -> Result<()>;
}

/// A fixed reference (a set-point): the reference given to the loop is never changed.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct FixedReference;

impl<R> ReferenceSource<R> for FixedReference {
    fn update(&mut self, _time: f64, _reference: &mut R) -> Result<()> {
        Ok(())
    }
}

/// A trajectory: `f(t, &mut reference)` writes the reference at time t.
impl<R, F> ReferenceSource<R> for F
where
    F: FnMut(f64, &mut R) -> Result<()>,
{
    fn update(&mut self, time: f64, reference: &mut R) -> Result<()> {
        self(time, reference)
    }
}

/// A controller in the loop (module docs): the controller, its system and workspace, its
/// reference and the source that updates the reference.
pub struct ControlLoop<C: Controller, S = FixedReference> {
    controller: C,
    system: C::System,
    workspace: WorkspaceOf<C>,
    reference: C::Reference,
    source: S,
}

impl<C: Controller> ControlLoop<C, FixedReference> {
    /// `controller` on `system` (its own copy of the robot model) with the fixed `reference`.
    pub fn fixed(controller: C, system: C::System, reference: C::Reference) -> Self {
        Self::new(controller, system, reference, FixedReference)
    }
}

impl<C: Controller, S: ReferenceSource<C::Reference>> ControlLoop<C, S> {
    /// `controller` on `system` with the reference `reference`, updated at every servo tick by
    /// `source` (the initial value is used only if the source leaves it unchanged).
    pub fn new(controller: C, system: C::System, reference: C::Reference, source: S) -> Self {
        let workspace = system.create_workspace();
        Self {
            controller,
            system,
            workspace,
            reference,
            source,
        }
    }

    /// The controller.
    pub fn controller(&self) -> &C {
        &self.controller
    }

    /// The controller, e.g. to change a gain between runs.
    pub fn controller_mut(&mut self) -> &mut C {
        &mut self.controller
    }

    /// The system the controller commands.
    pub fn system(&self) -> &C::System {
        &self.system
    }

    /// The reference of the last tick.
    pub fn reference(&self) -> &C::Reference {
        &self.reference
    }

    /// The controller's workspace (its kinematics and dynamics of the last tick).
    pub fn workspace(&self) -> &WorkspaceOf<C> {
        &self.workspace
    }

    /// The controller, taken out of the loop.
    pub fn into_controller(self) -> C {
        self.controller
    }

    /// The controller and the reference source, taken out of the loop.
    pub fn into_parts(self) -> (C, S) {
        (self.controller, self.source)
    }

    /// Updates the reference at the readings' time, refreshes the controller if `refresh`,
    /// and writes its torque for the readings to `torque`.
    fn tick(&mut self, readings: &SensorReadings, refresh: bool, torque: &mut [f64]) -> Result<()> {
        self.source.update(readings.time, &mut self.reference)?;
        let input = readings.control_input();
        if refresh {
            self.controller
                .refresh(&self.system, &mut self.workspace, &input)?;
        }
        self.controller.torque(
            &self.system,
            &mut self.workspace,
            &input,
            &self.reference,
            torque,
        )?;
        Ok(())
    }
}

/// Servo and refresh rates as integer multiples of the plant step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ServoSchedule {
    step: f64,
    servo_steps: usize,
    refresh_ticks: Option<usize>,
}

/// The integer n with |ratio − n| ≤ 1e-9 n, n ≥ 1, or an error naming `name`.
fn integer_ratio(name: &'static str, ratio: f64, what: &str) -> Result<usize> {
    let n = ratio.round();
    if !(n >= 1.0) || (ratio - n).abs() > 1e-9 * n || n > u32::MAX as f64 {
        return Err(SimError::InvalidParameter {
            name,
            reason: format!("must be a positive integer multiple of {what} (ratio {ratio})"),
        });
    }
    Ok(n as usize)
}

impl ServoSchedule {
    /// A servo of period `servo_period` on a plant of step `step`, with the optional refresh
    /// period `refresh_period`. The servo period must be a positive integer multiple of the step
    /// and the refresh period a positive integer multiple of the servo period (to a relative
    /// 10⁻⁹, so that 0.005 / 0.001 passes).
    pub fn new(step: f64, servo_period: f64, refresh_period: Option<f64>) -> Result<Self> {
        check_positive("step", step)?;
        check_positive("servo_period", servo_period)?;
        let servo_steps = integer_ratio("servo_period", servo_period / step, "the step")?;
        let refresh_ticks = match refresh_period {
            Some(p) => {
                check_positive("refresh_period", p)?;
                let actual_servo = servo_steps as f64 * step;
                Some(integer_ratio(
                    "refresh_period",
                    p / actual_servo,
                    "the servo period",
                )?)
            }
            None => None,
        };
        Ok(Self {
            step,
            servo_steps,
            refresh_ticks,
        })
    }

    /// The servo at every step, no refresh hook.
    pub fn every_step(step: f64) -> Result<Self> {
        Self::new(step, step, None)
    }

    /// The plant step h.
    pub fn step(&self) -> f64 {
        self.step
    }

    /// Plant steps per servo tick, k.
    pub fn servo_steps(&self) -> usize {
        self.servo_steps
    }

    /// Servo ticks per refresh, r (`None`: the refresh hook is never called).
    pub fn refresh_ticks(&self) -> Option<usize> {
        self.refresh_ticks
    }

    /// The servo period k h.
    pub fn servo_period(&self) -> f64 {
        self.servo_steps as f64 * self.step
    }

    /// The refresh period r k h.
    pub fn refresh_period(&self) -> Option<f64> {
        self.refresh_ticks.map(|r| r as f64 * self.servo_period())
    }
}

/// What a [`run`] did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunSummary {
    /// Plant steps taken.
    pub steps: u64,
    /// Servo ticks ([`Controller::torque`] calls).
    pub servo_ticks: u64,
    /// [`Controller::refresh`] calls.
    pub refreshes: u64,
    /// Plant time at the end.
    pub end_time: f64,
}

/// Number of steps of length h in `duration` (rounded to the nearest integer).
pub fn steps_in(duration: f64, h: f64) -> Result<u64> {
    if !(duration.is_finite() && duration >= 0.0) {
        return Err(SimError::InvalidParameter {
            name: "duration",
            reason: format!("must be finite and ≥ 0, got {duration}"),
        });
    }
    check_positive("step", h)?;
    let n = (duration / h).round();
    if n > 1e15 {
        return Err(SimError::InvalidParameter {
            name: "duration",
            reason: format!("{duration} s is too many steps of {h} s"),
        });
    }
    Ok(n as u64)
}

/// Runs `plant` for `duration` (rounded to a whole number of plant steps) with `control` in
/// the loop on `schedule` (module docs for the timing), recording into `recorder` when given and
/// showing a progress indicator per `progress`.
///
/// Errors: a schedule made for another step size, a controller refresh period that is not a
/// whole number of servo periods, a controller system of another size than the plant, a
/// failing controller or plant step (the run stops there; the plant keeps the state reached).
pub fn run<P, C, S>(
    plant: &mut P,
    schedule: &ServoSchedule,
    progress: ProgressMode,
    duration: f64,
    control: &mut ControlLoop<C, S>,
    mut recorder: Option<&mut Recorder>,
) -> Result<RunSummary>
where
    P: Plant + ?Sized,
    C: Controller,
    S: ReferenceSource<C::Reference>,
{
    let h = plant.step_size();
    if (schedule.step() - h).abs() > 1e-12 * h {
        return Err(SimError::InvalidParameter {
            name: "schedule",
            reason: format!(
                "made for a step of {} s, the plant steps {h} s",
                schedule.step()
            ),
        });
    }
    if control.system.dof() != plant.dof() {
        return Err(SimError::InvalidParameter {
            name: "controller",
            reason: format!(
                "commands {} joints, the plant has {}",
                control.system.dof(),
                plant.dof()
            ),
        });
    }
    let refresh_ticks = match (
        schedule.refresh_ticks(),
        control.controller.refresh_period(),
    ) {
        (Some(r), _) => Some(r),
        (None, Some(period)) => Some(integer_ratio(
            "refresh_period",
            period / schedule.servo_period(),
            "the servo period",
        )?),
        (None, None) => None,
    };
    let steps = steps_in(duration, h)?;
    let mut torque = vec![0.0; plant.dof()];
    if let Some(rec) = recorder.as_deref_mut() {
        rec.check_dof(plant.dof())?;
        rec.reserve_rows(steps / rec.decimation() as u64 + 1);
    }
    let mut meter = Progress::new(progress, duration);
    let k = schedule.servo_steps() as u64;
    let mut summary = RunSummary {
        steps: 0,
        servo_ticks: 0,
        refreshes: 0,
        end_time: plant.time(),
    };
    let t_start = plant.time();
    for s in 0..steps {
        if s.is_multiple_of(k) {
            let refresh_due =
                refresh_ticks.is_some_and(|r| summary.servo_ticks.is_multiple_of(r as u64));
            let readings = plant.measure()?;
            control.tick(readings, refresh_due, &mut torque)?;
            if refresh_due {
                summary.refreshes += 1;
            }
            summary.servo_ticks += 1;
            plant.set_command(&torque)?;
        }
        if let Some(rec) = recorder.as_deref_mut()
            && s.is_multiple_of(rec.decimation() as u64)
        {
            record_row(rec, plant, &control.controller)?;
        }
        plant.step()?;
        summary.steps += 1;
        meter.update(plant.time() - t_start);
    }
    if let Some(rec) = recorder
        && steps.is_multiple_of(rec.decimation() as u64)
    {
        record_row(rec, plant, &control.controller)?;
    }
    meter.finish();
    summary.end_time = plant.time();
    Ok(summary)
}

fn record_row<P, C>(rec: &mut Recorder, plant: &mut P, controller: &C) -> Result<()>
where
    P: Plant + ?Sized,
    C: Controller,
{
    let errors = controller.task_error();
    if !errors.is_empty() && rec.task_error_len() > 0 {
        rec.set_task_error(errors)?;
    }
    rec.record(plant)
}
