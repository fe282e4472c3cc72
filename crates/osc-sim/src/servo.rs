//! The controller in the loop: a [`Servo`] computes joint torques at its own rate, the plant
//! holds them between servo ticks (zero-order hold), and an optional low-rate
//! [`Servo::refresh`] hook implements the two-rate structure of §4.4.5 (dynamic coefficients
//! refreshed at a lower rate than the servo).
//!
//! Timing of [`run`], with h the plant step, k = servo period / h and r = refresh period /
//! servo period (both integers, checked by [`ServoSchedule::new`]): at every step index s of the
//! run (s = 0, 1, …, counted from the start of the run),
//!
//! 1. if s is a multiple of k (a servo tick): the sensors are sampled
//!    ([`Plant::measure`]); if the tick index is a multiple of r, [`Servo::refresh`] is called;
//!    then [`Servo::torque`], and the result becomes the held command ([`Plant::set_command`]);
//! 2. if the recorder is due (s a multiple of its decimation), one row is recorded: the state at
//!    the start of the step and the torque applied over it;
//! 3. the plant advances by h.
//!
//! After the last step the final state is recorded (when due). The servo thus sees the sensors
//! at t = s h and its torque acts over [s h, (s + k) h).

use crate::error::{Result, SimError, check_positive};
use crate::plant::Plant;
use crate::progress::{Progress, ProgressMode};
use crate::recording::Recorder;
use crate::sensors::SensorReadings;

/// A controller: joint torques from the sensor readings (time, measured q and q̇, force/torque).
pub trait Servo {
    /// The joint-torque command for the next servo period, written to `torque` (length = dof).
    fn torque(&mut self, readings: &SensorReadings, torque: &mut [f64]) -> Result<()>;

    /// The low-rate hook of §4.4.5: refresh configuration-dependent coefficients (Λ, J̄, p, the
    /// μ coefficients, …) from the readings. Called just before [`Self::torque`] on every r-th
    /// servo tick (the first tick included) when the schedule has a refresh period; the default
    /// does nothing.
    fn refresh(&mut self, readings: &SensorReadings) -> Result<()> {
        let _ = readings;
        Ok(())
    }

    /// The current task errors, copied into the recorder's task-error columns at every recorded
    /// row when the recorder has such columns (empty by default: the columns keep what
    /// [`Recorder::set_task_error`] last wrote). Its length must match the recorder's columns.
    fn task_error(&self) -> &[f64] {
        &[]
    }
}

/// Any closure `FnMut(&SensorReadings, &mut [f64]) -> Result<()>` is a servo (no refresh hook,
/// no task errors).
impl<F> Servo for F
where
    F: FnMut(&SensorReadings, &mut [f64]) -> Result<()>,
{
    fn torque(&mut self, readings: &SensorReadings, torque: &mut [f64]) -> Result<()> {
        self(readings, torque)
    }
}

/// A servo that commands zero torque.
#[derive(Debug, Clone, Copy, Default)]
pub struct ZeroTorque;

impl Servo for ZeroTorque {
    fn torque(&mut self, _readings: &SensorReadings, torque: &mut [f64]) -> Result<()> {
        torque.fill(0.0);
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
    /// Servo ticks ([`Servo::torque`] calls).
    pub servo_ticks: u64,
    /// [`Servo::refresh`] calls.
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

/// Runs `plant` for `duration` (rounded to a whole number of plant steps) with `servo` in the
/// loop on `schedule` (module docs for the timing), recording into `recorder` when given and
/// showing a progress indicator per `progress`.
///
/// Errors: a schedule made for another step size, a failing servo or plant step (the run stops
/// there; the plant keeps the state reached).
pub fn run<P, S>(
    plant: &mut P,
    schedule: &ServoSchedule,
    progress: ProgressMode,
    duration: f64,
    servo: &mut S,
    mut recorder: Option<&mut Recorder>,
) -> Result<RunSummary>
where
    P: Plant + ?Sized,
    S: Servo + ?Sized,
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
            let refresh_due = schedule
                .refresh_ticks()
                .is_some_and(|r| summary.servo_ticks.is_multiple_of(r as u64));
            let readings = plant.measure()?;
            if refresh_due {
                servo.refresh(readings)?;
                summary.refreshes += 1;
            }
            servo.torque(readings, &mut torque)?;
            summary.servo_ticks += 1;
            plant.set_command(&torque)?;
        }
        if let Some(rec) = recorder.as_deref_mut()
            && s.is_multiple_of(rec.decimation() as u64)
        {
            record_row(rec, plant, servo)?;
        }
        plant.step()?;
        summary.steps += 1;
        meter.update(plant.time() - t_start);
    }
    if let Some(rec) = recorder.as_deref_mut()
        && steps.is_multiple_of(rec.decimation() as u64)
    {
        record_row(rec, plant, servo)?;
    }
    meter.finish();
    summary.end_time = plant.time();
    Ok(summary)
}

fn record_row<P, S>(rec: &mut Recorder, plant: &mut P, servo: &S) -> Result<()>
where
    P: Plant + ?Sized,
    S: Servo + ?Sized,
{
    let errors = servo.task_error();
    if !errors.is_empty() && rec.task_error_len() > 0 {
        rec.set_task_error(errors)?;
    }
    rec.record(plant)
}
