//! Scenario 3, trajectory tracking on the Panda (§4.3.4, §4.4.5): a circle with a fixed
//! orientation, a posture task in the null space.
//!
//! The tool centre point `hand_tcp` of the 7-dof Panda tracks a horizontal circle of radius r
//! at a constant angular rate (after a smooth start from rest, [`crate::smooth_start_phase`])
//! with its orientation held at the initial one, by dynamic decoupling (eq. 4.21) with the
//! tracking input (eq. 4.34 and its rotational analogue of §4.4.5)
//!
//! 𝓕* = ẍ_d − k_p (x − x_d) − k_v (ẋ − ẋ_d),  𝓜* = ω̇_d − k_p,r δΦ − k_v,r (ω − ω_d).
//!
//! The one redundant degree of freedom is controlled in the dynamically consistent null space
//! (eq. 5.11) by the posture acceleration q̈0 = −k_p,q (q − q_posture) − k_v,q q̇, q_posture the
//! initial configuration (Γ0 = Â q̈0, the A-weighted posture torque and dissipation of §5.1.3).
//!
//! The scenario runs twice: with the single-rate controller ([`TrajectoryTracking`], all
//! coefficients at every servo tick), and with the two-rate implementation of §4.4.5
//! ([`TwoRateController`]): Λ̂, J̄, p̂ and the coefficients of μ̂ = M_μ[q̇q̇] refreshed at the low
//! rate `refresh_period`, the servo at the servo rate with the fresh J and q̇.
//!
//! The metrics of each run are the RMS and maximum of |x − x_d| and of |δΦ| (the exact rotation
//! vector) over the run.

use nalgebra::Vector3;
use osc_core::controller::Controller;
use osc_core::operational::controllers::{
    DynamicDecoupling, ServoGains, TrajectoryTracking, TwoRateController,
};
use osc_core::operational::reference::PoseReference;
use osc_core::operational::{Task, TaskSelection};
use osc_core::redundancy::PostureTask;
use osc_core::{FrameId, Model};
use osc_sim::{ControlLoop, Recorder, Result};

use crate::{
    POSE_ERROR_COLUMNS, PlantActuation, PoseErrorProbe, ScenarioReport, ScenarioRun, ScenarioSetup,
    pose_at, recorded_pose_errors, rms, smooth_start_phase,
};

/// The Panda's "default" pose of the ERD SRDF, (0, −π/4, 0, −3π/4, 0, π/2, π/4) (the SRDF
/// rounds it to (0, −0.785398, 0, −2.35619, 0, 1.5707, 0.785398)).
pub const PANDA_READY: [f64; 7] = [
    0.0,
    -std::f64::consts::FRAC_PI_4,
    0.0,
    -3.0 * std::f64::consts::FRAC_PI_4,
    0.0,
    std::f64::consts::FRAC_PI_2,
    std::f64::consts::FRAC_PI_4,
];

/// Parameters of the trajectory-tracking scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct TrajectoryTrackingConfig {
    /// Robot, frame and run. Default: the Panda with its hand (`panda`), the tool point
    /// `hand_tcp`, 4 s (two turns at the default period) at 1 ms steps and servo, RK4, the
    /// model's actuation.
    pub setup: ScenarioSetup,
    /// The second run: the two-rate implementation (§4.4.5) with the dynamic coefficients
    /// refreshed at this period (a multiple of the servo period); `None`: no second run.
    /// Default 10 ms.
    pub refresh_period: Option<f64>,
    /// Initial configuration (at rest), also the null-space posture. Default [`PANDA_READY`].
    pub initial_q: [f64; 7],
    /// Radius of the circle (m). Default 0.1 m.
    pub radius: f64,
    /// Period of one turn at full speed (s). Default 2 s (0.31 m/s).
    pub period: f64,
    /// Time constant τ of the smooth start (s). Default 0.2 s.
    pub start_time_constant: f64,
    /// (k_p, k_v) of the translation (s⁻², s⁻¹). Default (400, 40).
    pub gains: ServoGains,
    /// (k_p,r, k_v,r) of the rotation. Default (400, 40).
    pub rotation_gains: ServoGains,
    /// (k_p,q, k_v,q) of the null-space posture (s⁻², s⁻¹). Default (25, 10).
    pub posture_gains: ServoGains,
}

impl Default for TrajectoryTrackingConfig {
    fn default() -> Self {
        Self {
            setup: ScenarioSetup {
                actuation: PlantActuation::Model,
                ..ScenarioSetup::new("panda", "hand_tcp", 4.0)
            },
            refresh_period: Some(1.0e-2),
            initial_q: PANDA_READY,
            radius: 0.1,
            period: 2.0,
            start_time_constant: 0.2,
            gains: ServoGains::new(400.0, 40.0).expect("finite positive gains"),
            rotation_gains: ServoGains::new(400.0, 40.0).expect("finite positive gains"),
            posture_gains: ServoGains::new(25.0, 10.0).expect("finite positive gains"),
        }
    }
}

/// The tracking errors of one run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackingErrors {
    /// RMS over the run of |x − x_d| (m).
    pub rms_position: f64,
    /// RMS over the run of |δΦ| (rad).
    pub rms_orientation: f64,
    /// max_t |x − x_d| (m).
    pub max_position: f64,
    /// max_t |δΦ| (rad).
    pub max_orientation: f64,
    /// max_t max_i |q_i(t) − q_i(0)| (rad): the joint excursion from the initial
    /// configuration, which is the null-space posture here (the circle itself needs joint
    /// motion; the posture task keeps the rest bounded).
    pub max_joint_excursion: f64,
}

impl TrackingErrors {
    /// The errors of a [`PoseErrorProbe`] run: RMS and maximum of the recorded |x − x_d| and |δΦ|
    /// over all rows, and the joint excursion from `initial_q`.
    ///
    /// Errors: a recorder without the pose-error columns.
    pub fn from_recorder(recorder: &Recorder, initial_q: &[f64]) -> Result<Self> {
        let (position_errors, orientation_errors) = recorded_pose_errors(recorder)?;
        let mut max_joint_excursion: f64 = 0.0;
        for (i, q0) in initial_q.iter().enumerate() {
            let qi = recorder.column(&format!("q{i}")).unwrap_or_default();
            max_joint_excursion = qi
                .iter()
                .map(|q| (q - q0).abs())
                .fold(max_joint_excursion, f64::max);
        }
        let max = |v: &[f64]| v.iter().copied().fold(0.0, f64::max);
        Ok(Self {
            rms_position: rms(position_errors.iter().copied()),
            rms_orientation: rms(orientation_errors.iter().copied()),
            max_position: max(&position_errors),
            max_orientation: max(&orientation_errors),
            max_joint_excursion,
        })
    }

    /// The errors in one line.
    pub fn describe(&self) -> String {
        format!(
            "RMS position error {:.3e} m (max {:.3e}), RMS orientation error {:.3e} rad (max \
             {:.3e})",
            self.rms_position, self.max_position, self.rms_orientation, self.max_orientation
        )
    }
}

/// The metrics of the trajectory-tracking scenario.
#[derive(Debug, Clone)]
pub struct TrajectoryTrackingReport {
    /// The single-rate run.
    pub single_rate: TrackingErrors,
    /// The two-rate run, when configured.
    pub two_rate: Option<TrackingErrors>,
    /// The runs: `single_rate`, then `two_rate` when configured.
    pub runs: Vec<ScenarioRun>,
}

impl ScenarioReport for TrajectoryTrackingReport {
    fn summary(&self) -> String {
        let mut s = format!(
            "trajectory_tracking: single-rate {}",
            self.single_rate.describe()
        );
        if let Some(t) = &self.two_rate {
            s.push_str("; two-rate ");
            s.push_str(&t.describe());
        }
        s
    }

    fn runs(&self) -> &[ScenarioRun] {
        &self.runs
    }
}

/// The circle reference: x_d = c + r (cos φ u + sin φ w), in the plane spanned by the
/// orthonormal axes u, w through the centre c, starting at c + r u and turning from u towards
/// w with the phase φ(t) of [`smooth_start_phase`]; orientation fixed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CircleReference {
    /// Centre c of the circle (m).
    pub centre: Vector3<f64>,
    /// First in-plane axis u (unit; the start point is c + r u).
    pub first_axis: Vector3<f64>,
    /// Second in-plane axis w (unit, orthogonal to u).
    pub second_axis: Vector3<f64>,
    /// Radius (m).
    pub radius: f64,
    /// Full angular rate ω = 2π/period (rad/s).
    pub rate: f64,
    /// Time constant of the smooth start (s).
    pub start_time_constant: f64,
    /// The fixed orientation.
    pub orientation: nalgebra::Matrix3<f64>,
}

impl CircleReference {
    /// x_d, ẋ_d, ẍ_d and the fixed orientation at time t.
    ///
    /// Errors: as [`PoseReference::new`] (a non-rotation orientation).
    pub fn at(&self, t: f64) -> Result<PoseReference> {
        let (phi, phid, phidd) = smooth_start_phase(t, self.rate, self.start_time_constant);
        let (s, c) = phi.sin_cos();
        let r = self.radius;
        let (u, w) = (self.first_axis, self.second_axis);
        let radial = u * c + w * s;
        let tangent = w * c - u * s;
        Ok(PoseReference::new(
            self.centre + radial * r,
            tangent * (r * phid),
            tangent * (r * phidd) - radial * (r * phid * phid),
            self.orientation,
            Vector3::zeros(),
            Vector3::zeros(),
        )?)
    }
}

/// Runs the trajectory-tracking scenario (single-rate, then two-rate when configured).
///
/// Errors: a model that cannot be loaded, invalid parameters, a diverging simulation.
pub fn run(config: &TrajectoryTrackingConfig) -> Result<TrajectoryTrackingReport> {
    let (model, _) = config.setup.load()?;
    let (single_rate, single_run) = simulate(&model, config, None)?;
    let mut runs = vec![single_run];
    let two_rate = match config.refresh_period {
        Some(p) => {
            let (errors, run) = simulate(&model, config, Some(p))?;
            runs.push(run);
            Some(errors)
        }
        None => None,
    };
    Ok(TrajectoryTrackingReport {
        single_rate,
        two_rate,
        runs,
    })
}

/// One run, single-rate (`refresh_period` = `None`) or two-rate with the controller's own
/// refresh period.
fn simulate(
    model: &Model,
    config: &TrajectoryTrackingConfig,
    refresh_period: Option<f64>,
) -> Result<(TrackingErrors, ScenarioRun)> {
    let setup = &config.setup;
    let frame = model.frame_id(&setup.frame)?;
    setup.check_joints(model, "initial_q", &config.initial_q)?;
    let (x0, r0) = pose_at(model, frame, &config.initial_q)?;
    let circle = CircleReference {
        centre: x0 - Vector3::x() * config.radius,
        first_axis: Vector3::x(),
        second_axis: Vector3::y(),
        radius: config.radius,
        rate: 2.0 * std::f64::consts::PI / config.period,
        start_time_constant: config.start_time_constant,
        orientation: r0,
    };
    let posture = PostureTask::uniform(
        &config.initial_q,
        config.posture_gains.kp(),
        config.posture_gains.kv(),
    )?;
    let task = Task::new(model, &setup.frame, TaskSelection::Pose)?;
    let decoupling = DynamicDecoupling::new(model, task)?.with_posture(posture)?;
    let recorder = match refresh_period {
        Some(p) => track(
            config,
            model,
            frame,
            TwoRateController::new(model, decoupling, config.gains, config.rotation_gains)?
                .with_refresh_period(p)?,
            circle,
        )?,
        None => track(
            config,
            model,
            frame,
            TrajectoryTracking::new(decoupling, config.gains, config.rotation_gains),
            circle,
        )?,
    };
    let errors = TrackingErrors::from_recorder(&recorder, &config.initial_q)?;
    let label = if refresh_period.is_some() {
        "two_rate"
    } else {
        "single_rate"
    };
    Ok((
        errors,
        ScenarioRun {
            label: label.into(),
            recorder,
        },
    ))
}

/// Simulates `controller` following the circle and records the pose errors of `frame`.
fn track<C>(
    config: &TrajectoryTrackingConfig,
    model: &Model,
    frame: FrameId,
    controller: C,
    circle: CircleReference,
) -> Result<Recorder>
where
    C: Controller<System = Model, Reference = PoseReference>,
{
    let setup = &config.setup;
    let reference = circle.at(0.0)?;
    let source = move |t: f64, r: &mut PoseReference| -> Result<()> {
        *r = circle.at(t)?;
        Ok(())
    };
    let mut control = ControlLoop::new(
        PoseErrorProbe::new(controller, frame),
        model.clone(),
        reference,
        source,
    );
    let mut sim = setup.simulator(model, &config.initial_q, None)?;
    let mut recorder = Recorder::new(model.dof())
        .with_frame(frame)?
        .with_task_errors(&POSE_ERROR_COLUMNS)?
        .with_decimation(setup.record_every)?;
    sim.run(setup.duration, &mut control, Some(&mut recorder))?;
    Ok(recorder)
}
