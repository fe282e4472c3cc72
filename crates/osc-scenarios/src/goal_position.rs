//! Scenario 2, goal-position motion of the PUMA 560 with velocity saturation (§4.3.3).
//!
//! The flange moves from rest at x₀ to the goal x_g under dynamic decoupling (eq. 4.21) with the
//! velocity-saturated goal law (eq. 4.29–4.33),
//!
//! F* = −k_v (ẋ − ν ẋ_d),  ẋ_d = (k_p/k_v)(x_g − x),  ν = sat(V_max/|ẋ_d|),
//!
//! and the orientation held at its initial value. With decoupling the closed loop is
//! ẍ = −k_v(ẋ − ν ẋ_d): the flange accelerates along the line towards x_g (time constant
//! 1/k_v), cruises at V_max, and decelerates as the PD law of eq. 4.28 once
//! |x_g − x| < V_max k_v/k_p. The metrics, from the true recorded state, are the maximum
//! distance of the flange from the segment [x₀, x_g] and the peak speed max_t |ẋ|, to be
//! compared with V_max.

use nalgebra::Vector3;
use osc_core::operational::controllers::{DynamicDecoupling, GoalPositionController, ServoGains};
use osc_core::operational::reference::PoseSetPoint;
use osc_core::operational::{Task, TaskSelection};
use osc_sim::{ControlLoop, Recorder, Result};

use crate::{
    POSE_ERROR_COLUMNS, PoseErrorProbe, ScenarioReport, ScenarioRun, ScenarioSetup,
    distance_from_segment, pose_at, recorded_linear_velocities, recorded_positions,
};

/// The PUMA 560 configuration q_n of Corke's toolbox with q3 = −π (inside the joint limits):
/// (0, π/4, −π, 0, π/4, 0), non-singular.
pub const PUMA_QN: [f64; 6] = [
    0.0,
    std::f64::consts::FRAC_PI_4,
    -std::f64::consts::PI,
    0.0,
    std::f64::consts::FRAC_PI_4,
    0.0,
];

/// Parameters of the goal-position scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct GoalPositionConfig {
    /// Robot, frame and run. Default: Corke's PUMA (`puma560_corke`, rotor inertia and friction
    /// data included), the `flange`, 2 s at 1 ms steps and servo, RK4, the model's actuation
    /// without its joint friction (the notes' ideal decoupling; with
    /// [`crate::PlantActuation::Model`] the friction is not compensated by the controller).
    pub setup: ScenarioSetup,
    /// Initial configuration, at rest. Default [`PUMA_QN`].
    pub initial_q: [f64; 6],
    /// x_g − x₀ (m). Default (−0.2, 0.3, −0.2) (0.41 m).
    pub displacement: Vector3<f64>,
    /// (k_p, k_v) of the translation (s⁻², s⁻¹). Default (100, 20) (critically damped,
    /// 10 rad/s).
    pub gains: ServoGains,
    /// V_max (m/s). Default 0.5 m/s.
    pub v_max: f64,
    /// (k_p, k_v) of the orientation hold. Default (100, 20).
    pub rotation_gains: ServoGains,
    /// Ω_max (rad/s). Default 1 rad/s.
    pub omega_max: f64,
}

impl Default for GoalPositionConfig {
    fn default() -> Self {
        Self {
            setup: ScenarioSetup::new("puma560_corke", "flange", 2.0),
            initial_q: PUMA_QN,
            displacement: Vector3::new(-0.2, 0.3, -0.2),
            gains: ServoGains::new(100.0, 20.0).expect("finite positive gains"),
            v_max: 0.5,
            rotation_gains: ServoGains::new(100.0, 20.0).expect("finite positive gains"),
            omega_max: 1.0,
        }
    }
}

/// The metrics of the goal-position scenario.
#[derive(Debug, Clone)]
pub struct GoalPositionReport {
    /// max_t distance of the flange from the segment [x₀, x_g] (m).
    pub max_line_deviation: f64,
    /// max_t |ẋ| (m/s).
    pub peak_speed: f64,
    /// V_max (m/s), for comparison.
    pub v_max: f64,
    /// |x_g − x₀| (m).
    pub distance: f64,
    /// |x(T) − x_g| at the end of the run (m).
    pub final_error: f64,
    /// Time during which |ẋ| ≥ 0.98 V_max (s): the cruise phase.
    pub cruise_time: f64,
    /// The run (`goal_position`).
    pub runs: Vec<ScenarioRun>,
}

impl ScenarioReport for GoalPositionReport {
    fn summary(&self) -> String {
        format!(
            "goal_position: max deviation from the line {:.3e} m over {:.3} m, peak speed \
             {:.4} m/s (V_max {:.3} m/s, {:+.2} %), cruise {:.3} s, final error {:.2e} m",
            self.max_line_deviation,
            self.distance,
            self.peak_speed,
            self.v_max,
            100.0 * (self.peak_speed / self.v_max - 1.0),
            self.cruise_time,
            self.final_error
        )
    }

    fn runs(&self) -> &[ScenarioRun] {
        &self.runs
    }
}

/// Runs the goal-position scenario.
///
/// Errors: a model that cannot be loaded, invalid parameters, a diverging simulation.
pub fn run(config: &GoalPositionConfig) -> Result<GoalPositionReport> {
    let setup = &config.setup;
    let (model, frame) = setup.load()?;
    setup.check_joints(&model, "initial_q", &config.initial_q)?;
    let (x0, r0) = pose_at(&model, frame, &config.initial_q)?;
    let goal_position = x0 + config.displacement;
    let goal = PoseSetPoint::new(goal_position, r0)?;

    let task = Task::new(&model, &setup.frame, TaskSelection::Pose)?;
    let controller = GoalPositionController::new(
        DynamicDecoupling::new(&model, task)?,
        config.gains,
        config.v_max,
        config.rotation_gains,
        config.omega_max,
    )?;
    let mut control =
        ControlLoop::fixed(PoseErrorProbe::new(controller, frame), model.clone(), goal);
    let mut sim = setup.simulator(&model, &config.initial_q, None)?;
    let mut recorder = Recorder::new(model.dof())
        .with_frame(frame)?
        .with_task_errors(&POSE_ERROR_COLUMNS)?
        .with_decimation(setup.record_every)?;
    sim.run(setup.duration, &mut control, Some(&mut recorder))?;

    let x = recorded_positions(&recorder)?;
    let v = recorded_linear_velocities(&model, &recorder, frame)?;
    let t = recorder.column("t").unwrap_or_default();
    let max_line_deviation = x
        .iter()
        .map(|p| distance_from_segment(p, &x0, &goal_position))
        .fold(0.0, f64::max);
    let speeds: Vec<f64> = v.iter().map(|v| v.norm()).collect();
    let peak_speed = speeds.iter().copied().fold(0.0, f64::max);
    let dt = if t.len() > 1 { t[1] - t[0] } else { 0.0 };
    let cruise_time = speeds.iter().filter(|s| **s >= 0.98 * config.v_max).count() as f64 * dt;
    let final_error = x.last().map_or(f64::NAN, |p| (p - goal_position).norm());
    Ok(GoalPositionReport {
        max_line_deviation,
        peak_speed,
        v_max: config.v_max,
        distance: config.displacement.norm(),
        final_error,
        cruise_time,
        runs: vec![ScenarioRun {
            label: "goal_position".into(),
            recorder,
        }],
    })
}
