//! Scenario 1, dynamic consistency on the planar 3R arm (§5.1.4, Fig. 5.1 and 5.2).
//!
//! The end-effector position is held by operational forces, F = Λ F* + μ + p with
//! F* = −k_p (x − x₀) − k_v ẋ (eq. 4.21, 4.28), while the gradient of an attractive joint
//! potential V0 = ½ k₀ |q − q_p|², weighted by the kinetic energy matrix and without any
//! dissipation, Γ0 = −A ∇V0 (§5.1.4), drives an oscillation of the redundant joint. Γ0 is
//! projected twice:
//!
//! * with the pseudo-inverse J⁺ = Jᵀ(JJᵀ)⁻¹: Γ = JᵀF + (I − Jᵀ J⁺ᵀ) Γ0 (Fig. 5.1), which is not
//!   dynamically consistent: J A⁻¹ (I − Jᵀ J⁺ᵀ) ≠ 0, so Γ0 accelerates the end effector and the
//!   position servo has to fight "large coupling forces";
//! * with the dynamically consistent inverse J̄ = A⁻¹JᵀΛ (eq. 5.6): Γ = JᵀF + (I − Jᵀ J̄ᵀ) Γ0
//!   (eq. 5.11, Fig. 5.2), for which J A⁻¹ Nᵀ = 0: the end effector, started at rest at x₀,
//!   stays there, whatever the null-space motion.
//!
//! The metric is the maximum end-effector drift max_t |x(t) − x₀| of each run, from the true
//! recorded plant state. With J̄ the drift is only the discretisation error of the
//! zero-order-held torque (the projector is evaluated at the tick, the arm moves during the
//! step), hence the small default step.

use nalgebra::{DMatrix, Vector3, Vector6};
use osc_core::controller::{ControlInput, Controller};
use osc_core::kinematics::generalized_inverse::{
    GeneralizedInverseWorkspace, right_pseudo_inverse,
};
use osc_core::operational::controllers::{DynamicDecoupling, ServoGains};
use osc_core::operational::{Task, TaskSelection};
use osc_core::redundancy::{PosturePotential, null_space_torque};
use osc_core::{Data, Model};
use osc_sim::{ControlLoop, Recorder, Result};

use crate::{PlantActuation, ScenarioReport, ScenarioRun, ScenarioSetup, recorded_positions};

/// The generalized inverse that builds the null-space projector of Γ0.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Projection {
    /// I − Jᵀ J⁺ᵀ with the Moore–Penrose inverse J⁺ = Jᵀ(JJᵀ)⁻¹ (Fig. 5.1).
    PseudoInverse,
    /// I − Jᵀ J̄ᵀ with the dynamically consistent inverse J̄ = A⁻¹JᵀΛ (eq. 5.11, Fig. 5.2).
    DynamicallyConsistent,
}

impl Projection {
    /// The run label (`"pseudo_inverse"`, `"dynamically_consistent"`).
    pub fn label(self) -> &'static str {
        match self {
            Projection::PseudoInverse => "pseudo_inverse",
            Projection::DynamicallyConsistent => "dynamically_consistent",
        }
    }
}

/// Parameters of the dynamic-consistency scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct DynamicConsistencyConfig {
    /// Robot, frame and run. Default: the notes' planar 3R arm (`planar_3r`), its tip `ee`,
    /// 3 s per run (about 2.5 periods of the null-space oscillation) at a 0.1 ms step and servo
    /// (the J̄ drift is the O(h) error of the zero-order hold: 0.2 ms doubles it), RK4, the
    /// idealised arm (no friction, saturation or stops: the ±π placeholder limits of the file
    /// are not the point here), every 10th step recorded (1 ms).
    pub setup: ScenarioSetup,
    /// Initial configuration (at rest); the end effector is held at its position there.
    /// Default (0.2, 1.2, −1.0) rad (far from the singularities q2, q3 ∈ {0, π}).
    pub initial_q: [f64; 3],
    /// The minimum q_p of V0. Default initial_q + (0.3, −0.3, 0.3) rad (a null-space
    /// oscillation of about 1.3 rad amplitude).
    pub posture: [f64; 3],
    /// k₀ of V0 = ½ k₀ |q − q_p|² (s⁻², Γ0 = −A k₀ (q − q_p)). Default 10 s⁻².
    pub posture_stiffness: f64,
    /// (k_p, k_v) of the end-effector position servo (s⁻², s⁻¹). Default critically damped
    /// at 30 rad/s: (900, 60).
    pub gains: ServoGains,
}

impl Default for DynamicConsistencyConfig {
    fn default() -> Self {
        let q0 = [0.2, 1.2, -1.0];
        Self {
            setup: ScenarioSetup {
                step: 1.0e-4,
                servo_period: 1.0e-4,
                actuation: PlantActuation::Ideal,
                record_every: 10,
                ..ScenarioSetup::new("planar_3r", "ee", 3.0)
            },
            initial_q: q0,
            posture: [q0[0] + 0.3, q0[1] - 0.3, q0[2] + 0.3],
            posture_stiffness: 10.0,
            gains: ServoGains::new(900.0, 60.0).expect("finite positive gains"),
        }
    }
}

/// The metrics of the dynamic-consistency scenario (and the two runs).
#[derive(Debug, Clone)]
pub struct DynamicConsistencyReport {
    /// max_t |x(t) − x₀| with the pseudo-inverse projection (m).
    pub pseudo_inverse_drift: f64,
    /// max_t |x(t) − x₀| with the dynamically consistent projection (m).
    pub dynamically_consistent_drift: f64,
    /// max_t max_i |q_i(t) − q_i(0)| of the J̄ run (rad): the amplitude of the null-space
    /// motion, which shows that Γ0 did move the arm.
    pub null_space_amplitude: f64,
    /// The runs: `pseudo_inverse`, then `dynamically_consistent`.
    pub runs: Vec<ScenarioRun>,
}

impl ScenarioReport for DynamicConsistencyReport {
    fn summary(&self) -> String {
        format!(
            "dynamic_consistency: max end-effector drift {:.3e} m with J+ (pseudo-inverse), \
             {:.3e} m with J-bar (ratio {:.1e}); null-space joint amplitude {:.3} rad",
            self.pseudo_inverse_drift,
            self.dynamically_consistent_drift,
            self.pseudo_inverse_drift / self.dynamically_consistent_drift.max(f64::MIN_POSITIVE),
            self.null_space_amplitude
        )
    }

    fn runs(&self) -> &[ScenarioRun] {
        &self.runs
    }
}

/// Runs the scenario twice (pseudo-inverse, then J̄) and measures the drifts.
///
/// Errors: a model that cannot be loaded, invalid parameters, a diverging simulation.
pub fn run(config: &DynamicConsistencyConfig) -> Result<DynamicConsistencyReport> {
    let (model, _) = config.setup.load()?;
    let mut runs = Vec::with_capacity(2);
    let mut drifts = [0.0; 2];
    let mut amplitude = 0.0;
    for (k, projection) in [Projection::PseudoInverse, Projection::DynamicallyConsistent]
        .into_iter()
        .enumerate()
    {
        let recorder = simulate(&model, config, projection)?;
        let x = recorded_positions(&recorder)?;
        drifts[k] = x.iter().map(|p| (p - x[0]).norm()).fold(0.0, f64::max);
        if projection == Projection::DynamicallyConsistent {
            for (i, q0) in config.initial_q.iter().enumerate() {
                let qi = recorder.column(&format!("q{i}")).unwrap_or_default();
                amplitude = qi.iter().map(|q| (q - q0).abs()).fold(amplitude, f64::max);
            }
        }
        runs.push(ScenarioRun {
            label: projection.label().into(),
            recorder,
        });
    }
    Ok(DynamicConsistencyReport {
        pseudo_inverse_drift: drifts[0],
        dynamically_consistent_drift: drifts[1],
        null_space_amplitude: amplitude,
        runs,
    })
}

/// One run with the given projection; returns its recording.
fn simulate(
    model: &Model,
    config: &DynamicConsistencyConfig,
    projection: Projection,
) -> Result<Recorder> {
    let setup = &config.setup;
    let mut sim = setup.simulator(model, &config.initial_q, None)?;
    let ee = model.frame_id(&setup.frame)?;
    let x0 = sim.frame_position(ee)?;
    let controller = HoldWithNullSpaceMotion::new(model, config, projection)?;
    let mut control = ControlLoop::fixed(controller, model.clone(), x0);
    let mut recorder = Recorder::new(model.dof())
        .with_frame(ee)?
        .with_task_errors(&["ex", "ey"])?
        .with_decimation(setup.record_every)?;
    sim.run(setup.duration, &mut control, Some(&mut recorder))?;
    Ok(recorder)
}

/// The controller of the scenario: position hold by dynamic decoupling plus the projected Γ0;
/// its reference is the position x₀ to hold.
struct HoldWithNullSpaceMotion {
    decoupling: DynamicDecoupling,
    projection: Projection,
    potential: PosturePotential,
    gains: ServoGains,
    gamma0: Vec<f64>,
    pseudo_inverse: DMatrix<f64>,
    workspace: GeneralizedInverseWorkspace,
    error: [f64; 2],
}

impl HoldWithNullSpaceMotion {
    fn new(
        model: &Model,
        config: &DynamicConsistencyConfig,
        projection: Projection,
    ) -> Result<Self> {
        // The task: the x and y coordinates of the tip (the arm moves in the x–y plane).
        let selection = TaskSelection::directions(&[
            Vector6::new(1.0, 0.0, 0.0, 0.0, 0.0, 0.0),
            Vector6::new(0.0, 1.0, 0.0, 0.0, 0.0, 0.0),
        ])?;
        let task = Task::new(model, &config.setup.frame, selection)?;
        let n = model.dof();
        Ok(Self {
            decoupling: DynamicDecoupling::new(model, task)?,
            projection,
            potential: PosturePotential::uniform(&config.posture, config.posture_stiffness)?,
            gains: config.gains,
            gamma0: vec![0.0; n],
            pseudo_inverse: DMatrix::zeros(n, 2),
            workspace: GeneralizedInverseWorkspace::new(2, n),
            error: [0.0; 2],
        })
    }
}

impl Controller for HoldWithNullSpaceMotion {
    type System = Model;
    type Reference = Vector3<f64>;

    fn torque(
        &mut self,
        model: &Model,
        data: &mut Data,
        input: &ControlInput<'_>,
        goal: &Vector3<f64>,
        torque: &mut [f64],
    ) -> osc_core::Result<()> {
        let (q, qd) = (input.q, input.qd);
        // Λ, μ, p, J̄ at (q, q̇); `data` then holds A(q) for Γ0.
        self.decoupling.update(model, data, q, qd)?;
        let s = *self.decoupling.state();
        let e = s.position - goal;
        self.error = [e.x, e.y];
        let (kp, kv) = (self.gains.kp(), self.gains.kv());
        let f_star = [
            -kp * e.x - kv * s.linear_velocity.x,
            -kp * e.y - kv * s.linear_velocity.y,
        ];
        // Γ0 = −A ∇V0, no dissipation (k_vq = 0), §5.1.4.
        null_space_torque(model, data, &self.potential, 0.0, q, qd, &mut self.gamma0)?;
        match self.projection {
            Projection::DynamicallyConsistent => {
                self.decoupling.set_null_space_torque(&self.gamma0)?;
                self.decoupling.decoupled_torque(&f_star, None, torque)?;
            }
            Projection::PseudoInverse => {
                self.decoupling.clear_null_space();
                self.decoupling.decoupled_torque(&f_star, None, torque)?;
                // Γ += (I − Jᵀ J⁺ᵀ) Γ0 = Γ0 − Jᵀ (J⁺ᵀ Γ0).
                let j = self.decoupling.task_dynamics().jacobian();
                right_pseudo_inverse(j, &mut self.pseudo_inverse, &mut self.workspace)?;
                let n = self.gamma0.len();
                let mut projected = [0.0; 2];
                for (r, p) in projected.iter_mut().enumerate() {
                    *p = (0..n)
                        .map(|k| self.pseudo_inverse[(k, r)] * self.gamma0[k])
                        .sum();
                }
                for (c, t) in torque.iter_mut().enumerate() {
                    *t += self.gamma0[c] - j[(0, c)] * projected[0] - j[(1, c)] * projected[1];
                }
            }
        }
        Ok(())
    }

    fn task_error(&self) -> &[f64] {
        &self.error
    }
}
