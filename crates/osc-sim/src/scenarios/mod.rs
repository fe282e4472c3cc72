//! The scenarios of the CS327A notes, run on the simulator with the osc-core controllers in the
//! loop.
//!
//! | scenario | file | notes | metric |
//! |---|---|---|---|
//! | dynamic consistency | [`dynamic_consistency`] | §5.1.4, Fig. 5.1/5.2 | end-effector drift with J⁺ and with J̄ |
//! | goal position | [`goal_position`] | §4.3.3, eq. 4.29–4.33 | deviation from the line, peak speed vs V_max |
//! | trajectory tracking | [`trajectory_tracking`] | §4.3.4, §4.4.5 | RMS position and orientation error |
//! | force control | [`force_control`] | §4.4.3–4.4.4, eq. 4.48–4.53 | settled force error, tangential error |
//! | passive vs decoupling | [`passive_vs_decoupling`] | §4.3.1 vs §4.3.2 | settling times, path deviations |
//! | robustness | [`robustness`] | §4.3.2, eq. 4.22–4.26 | tracking errors with perturbed estimates, with/without μ̂ |
//!
//! Every scenario is a function `run(&Config) -> Result<Report>`: the configuration (with
//! [`Default`] values that reproduce the documented numbers) names the models directory
//! ([`default_models_dir`]), the duration, the plant step, the servo rate and the gains; the
//! report holds the metrics as numbers and the recorded time series ([`ScenarioRun`], written
//! as one CSV by [`ScenarioReport::write_csv`]). Each scenario wires a [`crate::Servo`] adapter
//! around the osc-core controller and takes its metrics from the recording: the true plant
//! state (frame positions, contact forces, velocities recomputed from the recorded q and q̇)
//! or task errors that the adapter computes with its own forward kinematics from the ideal
//! encoders (which read the true state), never from a controller's internal estimate.
//!
//! The examples `cargo run --release -p osc-sim --example <scenario>` print
//! [`ScenarioReport::summary`] and write the CSV.

pub mod dynamic_consistency;
pub mod force_control;
pub mod goal_position;
pub mod passive_vs_decoupling;
pub mod robustness;
pub mod trajectory_tracking;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use nalgebra::{Matrix3, Vector3};
use osc_core::kinematics::{frame_jacobian, frame_pose};
use osc_core::operational::controllers::{
    DynamicDecoupling, GoalPositionController, OrientationErrorKind, PassiveController,
    TrajectoryTracking, TwoRateController,
};
use osc_core::operational::reference::PoseReference;
use osc_core::{Data, FrameId, Model};

use crate::error::{Result, SimError};
use crate::recording::Recorder;
use crate::sensors::SensorReadings;
use crate::servo::Servo;

/// The repository's `models/` directory (`<crate>/../../models`), the default of every
/// scenario's `models_dir`.
pub fn default_models_dir() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../models"))
}

/// Loads the URDF `file` of the directory `dir`.
pub(crate) fn load_model(dir: &Path, file: &str) -> Result<Model> {
    let path = dir.join(file);
    Ok(Model::from_urdf_file(&path)?)
}

/// One simulated run of a scenario: a label (e.g. `"pseudo_inverse"`) and its time series.
#[derive(Debug, Clone)]
pub struct ScenarioRun {
    /// Short name of the run, used as the column prefix in a multi-run CSV.
    pub label: String,
    /// The recorded time series (t, q, q̇, Γ, frame position, task errors, contact force).
    pub recorder: Recorder,
}

/// What every scenario report provides: the one-line metric and the time series.
pub trait ScenarioReport {
    /// The one-line summary of the metrics (what the example prints).
    fn summary(&self) -> String;

    /// The runs of the scenario, in order.
    fn runs(&self) -> &[ScenarioRun];

    /// The CSV text of all runs ([`runs_to_csv`]).
    fn to_csv_string(&self) -> Result<String> {
        runs_to_csv(self.runs())
    }

    /// Writes [`Self::to_csv_string`] to `path`, creating the parent directories.
    fn write_csv(&self, path: &Path) -> Result<()> {
        let text = self.to_csv_string()?;
        let io = |e: std::io::Error| SimError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        };
        if let Some(parent) = path.parent()
            && !parent.as_os_str().is_empty()
        {
            std::fs::create_dir_all(parent).map_err(io)?;
        }
        std::fs::write(path, text).map_err(io)
    }
}

/// The CSV text of one or more runs recorded at the same instants.
///
/// One run: the recorder's own CSV ([`Recorder::to_csv_string`]). Several runs: one header line
/// `t,<label>.<column>,…` (the `t` column once, every other column of every run prefixed with
/// the run's label), then one line per instant.
///
/// Errors: [`SimError::InvalidParameter`] if there are no runs, or if the runs do not have the
/// same number of rows and the same times.
pub fn runs_to_csv(runs: &[ScenarioRun]) -> Result<String> {
    let invalid = |reason: String| SimError::InvalidParameter {
        name: "runs",
        reason,
    };
    let first = runs
        .first()
        .ok_or_else(|| invalid("no run to write".into()))?;
    if runs.len() == 1 {
        return Ok(first.recorder.to_csv_string());
    }
    let rows = first.recorder.len();
    let t_first = first.recorder.column("t").unwrap_or_default();
    for run in runs {
        let t = run.recorder.column("t").unwrap_or_default();
        if run.recorder.len() != rows || t != t_first {
            return Err(invalid(format!(
                "run `{}` was not recorded at the instants of run `{}`",
                run.label, first.label
            )));
        }
    }
    let mut s = String::from("t");
    for run in runs {
        for c in run.recorder.columns().iter().skip(1) {
            let _ = write!(s, ",{}.{c}", run.label);
        }
    }
    s.push('\n');
    for (i, t) in t_first.iter().enumerate() {
        let _ = write!(s, "{t}");
        for run in runs {
            let row = run.recorder.row(i).unwrap_or_default();
            for v in row.iter().skip(1) {
                let _ = write!(s, ",{v}");
            }
        }
        s.push('\n');
    }
    Ok(s)
}

/// The recorded frame positions (`x`, `y`, `z` columns) of a recorder.
///
/// Errors: [`SimError::InvalidParameter`] if the recorder has no frame columns.
pub fn recorded_positions(recorder: &Recorder) -> Result<Vec<Vector3<f64>>> {
    let missing = || SimError::InvalidParameter {
        name: "recorder",
        reason: "records no frame position".into(),
    };
    let x = recorder.column("x").ok_or_else(missing)?;
    let y = recorder.column("y").ok_or_else(missing)?;
    let z = recorder.column("z").ok_or_else(missing)?;
    Ok((0..x.len())
        .map(|i| Vector3::new(x[i], y[i], z[i]))
        .collect())
}

/// The linear velocity v = J_v(q) q̇ of the origin of `frame` at every recorded row, computed
/// afresh from the recorded true (q, q̇) (columns `q0…`, `qd0…`), independently of any
/// controller.
///
/// Errors: [`SimError::InvalidParameter`] if the recorder's joint columns do not match the
/// model; the errors of `frame_jacobian`.
pub fn recorded_linear_velocities(
    model: &Model,
    recorder: &Recorder,
    frame: FrameId,
) -> Result<Vec<Vector3<f64>>> {
    let n = model.dof();
    recorder.check_dof(n)?;
    let mut data = model.create_data();
    let mut out = Vec::with_capacity(recorder.len());
    for i in 0..recorder.len() {
        let row = recorder.row(i).unwrap_or_default();
        let (q, qd) = (&row[1..1 + n], &row[1 + n..1 + 2 * n]);
        let j = frame_jacobian(model, &mut data, q, frame)?;
        let mut v = Vector3::zeros();
        for (c, w) in qd.iter().enumerate() {
            v += j.fixed_view::<3, 1>(0, c) * *w;
        }
        out.push(v);
    }
    Ok(out)
}

/// Distance of the point `p` from the segment [`a`, `b`] (from `a` when a = b).
pub fn distance_from_segment(p: &Vector3<f64>, a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    let ab = b - a;
    let len2 = ab.norm_squared();
    let s = if len2 > 0.0 {
        ((p - a).dot(&ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p - (a + ab * s)).norm()
}

/// √(Σ vᵢ² / N) (0 for no values).
pub fn rms(values: impl IntoIterator<Item = f64>) -> f64 {
    let (mut sum, mut count) = (0.0, 0usize);
    for v in values {
        sum += v * v;
        count += 1;
    }
    if count == 0 {
        0.0
    } else {
        (sum / count as f64).sqrt()
    }
}

/// The settling time: the first recorded time `times[i]` from which on every `errors[j]`,
/// j ≥ i, is ≤ `tolerance`. `None` if the last error is above the tolerance.
pub fn settling_time(times: &[f64], errors: &[f64], tolerance: f64) -> Option<f64> {
    let last_out = errors.iter().rposition(|e| e.is_nan() || *e > tolerance);
    match last_out {
        None => times.first().copied(),
        Some(i) if i + 1 < errors.len().min(times.len()) => Some(times[i + 1]),
        Some(_) => None,
    }
}

/// A phase that starts at rest and ends up turning at the constant rate ω: φ(t) = ω(t −
/// τ(1 − e^(−t/τ))), with φ̇ = ω(1 − e^(−t/τ)) and φ̈ = (ω/τ) e^(−t/τ). φ and φ̇ are continuous at
/// t = 0 (both zero), so a reference built from it starts at rest; φ̈ jumps from 0 to ω/τ there,
/// which the feed-forward term of a tracking law absorbs. Returns (φ, φ̇, φ̈); for t ≤ 0 all
/// zero.
pub fn smooth_start_phase(t: f64, omega: f64, tau: f64) -> (f64, f64, f64) {
    if t <= 0.0 {
        return (0.0, 0.0, 0.0);
    }
    let e = (-t / tau).exp();
    (
        omega * (t - tau * (1.0 - e)),
        omega * (1.0 - e),
        omega / tau * e,
    )
}

/// The minimum-jerk blend s(t) from 0 at `t0` to 1 at `t0 + duration`: s = 10u³ − 15u⁴ + 6u⁵,
/// u = (t − t0)/duration clamped to [0, 1]. Returns (s, ṡ, s̈), with ṡ = s̈ = 0 at both ends.
pub fn minimum_jerk(t: f64, t0: f64, duration: f64) -> (f64, f64, f64) {
    let u = ((t - t0) / duration).clamp(0.0, 1.0);
    if u <= 0.0 || u >= 1.0 {
        return (u, 0.0, 0.0);
    }
    let (u2, u3) = (u * u, u * u * u);
    let s = u3 * (10.0 - 15.0 * u + 6.0 * u2);
    let sd = 30.0 * u2 * (1.0 - u) * (1.0 - u) / duration;
    let sdd = 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u) / (duration * duration);
    (s, sd, sdd)
}

/// The names of the six task-error columns of [`PoseServo`]: x − x_d and the exact rotation
/// vector δΦ = log(R R_dᵀ).
pub(crate) const POSE_ERROR_COLUMNS: [&str; 6] = ["ex", "ey", "ez", "ephi_x", "ephi_y", "ephi_z"];

/// An osc-core pose controller as seen by [`PoseServo`]: Γ from (q, q̇) and a pose reference,
/// with an optional low-rate refresh (§4.4.5).
pub(crate) trait PoseLaw {
    /// Γ for (q, q̇) and `reference`, written to `out`.
    fn compute(
        &mut self,
        model: &Model,
        data: &mut Data,
        q: &[f64],
        qd: &[f64],
        reference: &PoseReference,
        out: &mut [f64],
    ) -> osc_core::Result<()>;

    /// The low-rate coefficient refresh at q (nothing for single-rate controllers).
    fn refresh(&mut self, model: &Model, data: &mut Data, q: &[f64]) -> osc_core::Result<()> {
        let _ = (model, data, q);
        Ok(())
    }

    /// The decoupling layer, for a null-space input (none for the passive controller).
    fn decoupling_mut(&mut self) -> Option<&mut DynamicDecoupling> {
        None
    }
}

impl PoseLaw for GoalPositionController {
    fn compute(
        &mut self,
        model: &Model,
        data: &mut Data,
        q: &[f64],
        qd: &[f64],
        reference: &PoseReference,
        out: &mut [f64],
    ) -> osc_core::Result<()> {
        GoalPositionController::compute(self, model, data, q, qd, reference, out)
    }

    fn decoupling_mut(&mut self) -> Option<&mut DynamicDecoupling> {
        Some(GoalPositionController::decoupling_mut(self))
    }
}

impl PoseLaw for PassiveController {
    fn compute(
        &mut self,
        model: &Model,
        data: &mut Data,
        q: &[f64],
        qd: &[f64],
        reference: &PoseReference,
        out: &mut [f64],
    ) -> osc_core::Result<()> {
        PassiveController::compute(self, model, data, q, qd, reference, out)
    }
}

impl PoseLaw for TrajectoryTracking {
    fn compute(
        &mut self,
        model: &Model,
        data: &mut Data,
        q: &[f64],
        qd: &[f64],
        reference: &PoseReference,
        out: &mut [f64],
    ) -> osc_core::Result<()> {
        TrajectoryTracking::compute(self, model, data, q, qd, reference, out)
    }

    fn decoupling_mut(&mut self) -> Option<&mut DynamicDecoupling> {
        Some(TrajectoryTracking::decoupling_mut(self))
    }
}

impl PoseLaw for TwoRateController {
    fn compute(
        &mut self,
        model: &Model,
        data: &mut Data,
        q: &[f64],
        qd: &[f64],
        reference: &PoseReference,
        out: &mut [f64],
    ) -> osc_core::Result<()> {
        self.command(model, data, q, qd, reference, out)
    }

    fn refresh(&mut self, model: &Model, data: &mut Data, q: &[f64]) -> osc_core::Result<()> {
        self.refresh_coefficients(model, data, q).map(|_| ())
    }

    fn decoupling_mut(&mut self) -> Option<&mut DynamicDecoupling> {
        Some(TwoRateController::decoupling_mut(self))
    }
}

/// A joint posture task for the null space of a redundant arm (§5.1.4 with the dissipation
/// of §5.1.3): the null-space acceleration q̈0 = −k_p (q − q_posture) − k_v q̇, applied as
/// Γ0 = Â q̈0 projected by Nᵀ = I − JᵀJ̄ᵀ (eq. 5.11).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct PostureTask {
    pub(crate) posture: Vec<f64>,
    pub(crate) kp: f64,
    pub(crate) kv: f64,
}

/// The servo adapter of the pose scenarios: reads (q, q̇), evaluates the reference at the
/// reading's time, sets the null-space posture input, calls the controller, and keeps the task
/// errors (x − x_d, δΦ) for the recorder.
pub(crate) struct PoseServo<L, R> {
    model: Model,
    data: Data,
    frame: FrameId,
    law: L,
    reference: R,
    posture: Option<PostureTask>,
    qdd0: Vec<f64>,
    error: [f64; 6],
}

impl<L, R> PoseServo<L, R>
where
    L: PoseLaw,
    R: FnMut(f64) -> Result<PoseReference>,
{
    /// The adapter of `law` on `model` (the controller's model), measuring the errors of
    /// `frame` against `reference(t)`.
    pub(crate) fn new(
        model: &Model,
        frame: FrameId,
        law: L,
        reference: R,
        posture: Option<PostureTask>,
    ) -> Self {
        Self {
            model: model.clone(),
            data: model.create_data(),
            frame,
            law,
            reference,
            posture,
            qdd0: vec![0.0; model.dof()],
            error: [0.0; 6],
        }
    }
}

impl<L, R> Servo for PoseServo<L, R>
where
    L: PoseLaw,
    R: FnMut(f64) -> Result<PoseReference>,
{
    fn torque(&mut self, readings: &SensorReadings, torque: &mut [f64]) -> Result<()> {
        let (q, qd) = (readings.q.as_slice(), readings.qd.as_slice());
        let reference = (self.reference)(readings.time)?;
        if let (Some(p), Some(decoupling)) = (&self.posture, self.law.decoupling_mut()) {
            for i in 0..self.qdd0.len() {
                self.qdd0[i] = -p.kp * (q[i] - p.posture[i]) - p.kv * qd[i];
            }
            decoupling.set_null_space_acceleration(&self.qdd0)?;
        }
        self.law
            .compute(&self.model, &mut self.data, q, qd, &reference, torque)?;
        let pose = frame_pose(&self.model, &mut self.data, q, self.frame)?;
        let e = pose.translation - reference.position;
        let phi = OrientationErrorKind::Exact.delta_phi(&pose.rotation, &reference.orientation)?;
        self.error = [e.x, e.y, e.z, phi.x, phi.y, phi.z];
        Ok(())
    }

    fn refresh(&mut self, readings: &SensorReadings) -> Result<()> {
        Ok(self
            .law
            .refresh(&self.model, &mut self.data, readings.q.as_slice())?)
    }

    fn task_error(&self) -> &[f64] {
        &self.error
    }
}

/// The recorded task errors of a [`PoseServo`] run: per row, |x − x_d| and |δΦ|.
pub(crate) fn recorded_pose_errors(recorder: &Recorder) -> Result<(Vec<f64>, Vec<f64>)> {
    let column = |name: &str| {
        recorder
            .column(name)
            .ok_or_else(|| SimError::InvalidParameter {
                name: "recorder",
                reason: format!("records no `{name}` column"),
            })
    };
    let c: Vec<Vec<f64>> = POSE_ERROR_COLUMNS
        .iter()
        .map(|n| column(n))
        .collect::<Result<_>>()?;
    let norm = |a: &[f64], b: &[f64], d: &[f64], i: usize| {
        (a[i] * a[i] + b[i] * b[i] + d[i] * d[i]).sqrt()
    };
    let rows = recorder.len();
    Ok((
        (0..rows).map(|i| norm(&c[0], &c[1], &c[2], i)).collect(),
        (0..rows).map(|i| norm(&c[3], &c[4], &c[5], i)).collect(),
    ))
}

/// The pose of `frame` at q (position, rotation).
pub(crate) fn pose_at(
    model: &Model,
    frame: FrameId,
    q: &[f64],
) -> Result<(Vector3<f64>, Matrix3<f64>)> {
    let mut data = model.create_data();
    let pose = frame_pose(model, &mut data, q, frame)?;
    Ok((pose.translation, pose.rotation))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segment_distance_and_settling() {
        let (a, b) = (Vector3::zeros(), Vector3::new(1.0, 0.0, 0.0));
        assert_eq!(
            distance_from_segment(&Vector3::new(0.5, 0.3, 0.4), &a, &b),
            0.5
        );
        assert_eq!(
            distance_from_segment(&Vector3::new(2.0, 0.0, 0.0), &a, &b),
            1.0
        );
        let t = [0.0, 1.0, 2.0, 3.0];
        assert_eq!(settling_time(&t, &[5.0, 0.5, 2.0, 0.1], 1.0), Some(3.0));
        assert_eq!(settling_time(&t, &[0.5, 0.5, 0.2, 0.1], 1.0), Some(0.0));
        assert_eq!(settling_time(&t, &[0.5, 0.5, 0.2, 3.0], 1.0), None);
        assert!((rms([3.0, 4.0]) - (12.5f64).sqrt()).abs() < 1e-15);
    }

    #[test]
    fn reference_profiles_are_consistent_derivatives() {
        // Central differences of φ and s reproduce the returned derivatives.
        let h = 1e-6;
        for &t in &[0.05, 0.3, 0.9] {
            let f = |t| smooth_start_phase(t, 2.0, 0.2);
            let (_, d, dd) = f(t);
            assert!(((f(t + h).0 - f(t - h).0) / (2.0 * h) - d).abs() < 1e-8);
            assert!(((f(t + h).1 - f(t - h).1) / (2.0 * h) - dd).abs() < 1e-7);
            let g = |t| minimum_jerk(t, 0.1, 0.7);
            let (_, d, dd) = g(t);
            assert!(((g(t + h).0 - g(t - h).0) / (2.0 * h) - d).abs() < 1e-8);
            assert!(((g(t + h).1 - g(t - h).1) / (2.0 * h) - dd).abs() < 1e-6);
        }
        assert_eq!(minimum_jerk(1.0, 0.1, 0.7), (1.0, 0.0, 0.0));
    }
}
