//! Scenario 6, robustness of dynamic decoupling to model errors (§4.3.2, eq. 4.22–4.26).
//!
//! The flange of the PUMA 560 tracks a fast vertical circle with a fixed orientation
//! (the reference of [`crate::trajectory_tracking::CircleReference`]) under
//! F = Λ̂F* + μ̂ + p̂ (eq. 4.21) with the tracking input of eq. 4.34. The plant is the nominal
//! model; the estimates Λ̂, μ̂, p̂ come either from the nominal model (exact decoupling) or from a
//! perturbed model whose link masses are scaled by ±10 % ([`osc_core::Model::map_inertias`]:
//! mass, first moment and rotational inertia of each link scaled together, so the centres of
//! mass stay put; rotor inertias unchanged). With estimates the closed loop is
//! ẍ = G F* + η, G = Λ⁻¹Λ̂, η = Λ⁻¹(μ̃ + p̃) (eq. 4.22–4.24), and the tracking error no longer
//! vanishes. Each estimate is run with μ̂ compensated and with μ̂ = 0, the option the notes
//! recommend over a poor μ̂ (end of §4.3.2). The metrics are the RMS and maximum position and
//! orientation errors of the four runs.

use nalgebra::Vector3;
use osc_core::Model;
use osc_core::operational::controllers::{DynamicDecoupling, ServoGains, TrajectoryTracking};
use osc_core::operational::reference::PoseReference;
use osc_core::operational::{Task, TaskSelection};
use osc_core::spatial::SpatialInertia;
use osc_sim::{ControlLoop, Recorder, Result, SimError};

use crate::goal_position::PUMA_QN;
use crate::trajectory_tracking::{CircleReference, TrackingErrors};
use crate::{
    POSE_ERROR_COLUMNS, PoseErrorProbe, ScenarioReport, ScenarioRun, ScenarioSetup, pose_at,
};

/// Parameters of the robustness scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct RobustnessConfig {
    /// Robot, frame and run. Default: Corke's PUMA (`puma560_corke`), the `flange`, 3 s per run
    /// at 1 ms steps and servo, RK4, the model's actuation without friction.
    pub setup: ScenarioSetup,
    /// Initial configuration, at rest. Default [`PUMA_QN`].
    pub initial_q: [f64; 6],
    /// The in-plane axes (u, w) of the circle, orthonormal: it starts at x₀ = c + r u and turns
    /// towards w. Default (y0, z0): a vertical circle across the arm's reach (in the x0–y0 or
    /// x0–z0 planes the default circle drives joint 3 into its stop).
    pub circle_axes: (Vector3<f64>, Vector3<f64>),
    /// Radius of the circle (m). Default 0.15 m.
    pub radius: f64,
    /// Period of one turn at full speed (s). Default 1 s (0.94 m/s).
    pub period: f64,
    /// Time constant of the smooth start (s). Default 0.2 s.
    pub start_time_constant: f64,
    /// (k_p, k_v) of the translation (s⁻², s⁻¹). Default (100, 20).
    pub gains: ServoGains,
    /// (k_p,r, k_v,r) of the rotation. Default (100, 20).
    pub rotation_gains: ServoGains,
    /// The factor applied to the inertia of each link in the estimate model, in body order.
    /// Default alternating +10 % and −10 %: (1.1, 0.9, 1.1, 0.9, 1.1, 0.9).
    pub mass_scale: Vec<f64>,
}

impl Default for RobustnessConfig {
    fn default() -> Self {
        Self {
            setup: ScenarioSetup::new("puma560_corke", "flange", 3.0),
            initial_q: PUMA_QN,
            circle_axes: (Vector3::y(), Vector3::z()),
            radius: 0.15,
            period: 1.0,
            start_time_constant: 0.2,
            gains: ServoGains::new(100.0, 20.0).expect("finite positive gains"),
            rotation_gains: ServoGains::new(100.0, 20.0).expect("finite positive gains"),
            mass_scale: vec![1.1, 0.9, 1.1, 0.9, 1.1, 0.9],
        }
    }
}

/// The estimates of one run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Estimates {
    /// Λ̂, μ̂, p̂ from the plant's own model, μ̂ on.
    Exact,
    /// From the plant's own model, μ̂ = 0.
    ExactWithoutCoriolis,
    /// From the perturbed model, μ̂ on.
    Perturbed,
    /// From the perturbed model, μ̂ = 0.
    PerturbedWithoutCoriolis,
}

impl Estimates {
    /// The four runs, in report order.
    pub const ALL: [Estimates; 4] = [
        Estimates::Exact,
        Estimates::ExactWithoutCoriolis,
        Estimates::Perturbed,
        Estimates::PerturbedWithoutCoriolis,
    ];

    /// The run label.
    pub fn label(self) -> &'static str {
        match self {
            Estimates::Exact => "exact",
            Estimates::ExactWithoutCoriolis => "exact_no_mu",
            Estimates::Perturbed => "perturbed",
            Estimates::PerturbedWithoutCoriolis => "perturbed_no_mu",
        }
    }

    fn perturbed(self) -> bool {
        matches!(
            self,
            Estimates::Perturbed | Estimates::PerturbedWithoutCoriolis
        )
    }

    fn coriolis(self) -> bool {
        matches!(self, Estimates::Exact | Estimates::Perturbed)
    }
}

/// The metrics of the robustness scenario.
#[derive(Debug, Clone)]
pub struct RobustnessReport {
    /// Exact estimates, μ̂ on.
    pub exact: TrackingErrors,
    /// Exact estimates, μ̂ = 0.
    pub exact_without_coriolis: TrackingErrors,
    /// Perturbed estimates, μ̂ on.
    pub perturbed: TrackingErrors,
    /// Perturbed estimates, μ̂ = 0.
    pub perturbed_without_coriolis: TrackingErrors,
    /// The runs, in the order of [`Estimates::ALL`].
    pub runs: Vec<ScenarioRun>,
}

impl ScenarioReport for RobustnessReport {
    fn summary(&self) -> String {
        let f = |e: &TrackingErrors| {
            format!("{:.3e} m / {:.3e} rad", e.rms_position, e.rms_orientation)
        };
        format!(
            "robustness (RMS position / orientation error): exact {}, exact without mu {}, \
             perturbed {}, perturbed without mu {}",
            f(&self.exact),
            f(&self.exact_without_coriolis),
            f(&self.perturbed),
            f(&self.perturbed_without_coriolis)
        )
    }

    fn runs(&self) -> &[ScenarioRun] {
        &self.runs
    }
}

/// `model` with the inertia of link i scaled by `scale[i]` (mass, first moment and rotational
/// inertia together: the same body with its density scaled, centre of mass unchanged).
///
/// Errors: [`SimError::InvalidParameter`] for a scale list of the wrong length or a
/// non-positive or non-finite factor.
pub fn scaled_inertias(model: &Model, scale: &[f64]) -> Result<Model> {
    let bodies = model.dof();
    if scale.len() != bodies || scale.iter().any(|s| !(s.is_finite() && *s > 0.0)) {
        return Err(SimError::InvalidParameter {
            name: "mass_scale",
            reason: format!("need {bodies} finite positive factors, got {scale:?}"),
        });
    }
    Ok(model.map_inertias(|i, inertia| SpatialInertia {
        mass: inertia.mass * scale[i],
        first_moment: inertia.first_moment * scale[i],
        inertia_origin: inertia.inertia_origin * scale[i],
    }))
}

/// Runs the four combinations of estimates.
///
/// Errors: a model that cannot be loaded, invalid parameters, a diverging simulation.
pub fn run(config: &RobustnessConfig) -> Result<RobustnessReport> {
    let (model, _) = config.setup.load()?;
    let perturbed = scaled_inertias(&model, &config.mass_scale)?;
    let mut errors = Vec::with_capacity(4);
    let mut runs = Vec::with_capacity(4);
    for estimates in Estimates::ALL {
        let (e, r) = simulate(&model, &perturbed, config, estimates)?;
        errors.push(e);
        runs.push(r);
    }
    Ok(RobustnessReport {
        exact: errors[0],
        exact_without_coriolis: errors[1],
        perturbed: errors[2],
        perturbed_without_coriolis: errors[3],
        runs,
    })
}

/// One run with the given estimates.
fn simulate(
    model: &Model,
    perturbed: &Model,
    config: &RobustnessConfig,
    estimates: Estimates,
) -> Result<(TrackingErrors, ScenarioRun)> {
    let setup = &config.setup;
    let frame = model.frame_id(&setup.frame)?;
    setup.check_joints(model, "initial_q", &config.initial_q)?;
    let (x0, r0) = pose_at(model, frame, &config.initial_q)?;
    let circle = CircleReference {
        centre: x0 - config.circle_axes.0 * config.radius,
        first_axis: config.circle_axes.0,
        second_axis: config.circle_axes.1,
        radius: config.radius,
        rate: 2.0 * std::f64::consts::PI / config.period,
        start_time_constant: config.start_time_constant,
        orientation: r0,
    };
    let task = Task::new(model, &setup.frame, TaskSelection::Pose)?;
    let mut decoupling =
        DynamicDecoupling::new(model, task)?.with_coriolis_compensation(estimates.coriolis());
    if estimates.perturbed() {
        decoupling = decoupling.with_estimate_model(model, perturbed.clone())?;
    }
    let law = TrajectoryTracking::new(decoupling, config.gains, config.rotation_gains);
    let source = move |t: f64, r: &mut PoseReference| -> Result<()> {
        *r = circle.at(t)?;
        Ok(())
    };
    let mut control = ControlLoop::new(
        PoseErrorProbe::new(law, frame),
        model.clone(),
        circle.at(0.0)?,
        source,
    );
    let mut sim = setup.simulator(model, &config.initial_q, None)?;
    let mut recorder = Recorder::new(model.dof())
        .with_frame(frame)?
        .with_task_errors(&POSE_ERROR_COLUMNS)?
        .with_decimation(setup.record_every)?;
    sim.run(setup.duration, &mut control, Some(&mut recorder))?;
    let errors = TrackingErrors::from_recorder(&recorder, &config.initial_q)?;
    Ok((
        errors,
        ScenarioRun {
            label: estimates.label().into(),
            recorder,
        },
    ))
}
