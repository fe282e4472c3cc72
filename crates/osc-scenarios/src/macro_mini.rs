//! Dextrous dynamic coordination of a macro/mini manipulator (§7.3): a PUMA 560 (the mini, 6
//! joints) on a heavy 2-axis gantry (the macro, 323 kg along x, 123 kg along y, 1000 N and
//! 600 N), bundled as `puma560_gantry`. The end effector (the flange, a 3-D position task)
//! makes fast motions — a step and a 2 Hz circle in the horizontal plane — under three
//! strategies:
//!
//! * [`Strategy::MacroAlone`]: only the macro moves the end effector. Computed torque in joint
//!   space: the gantry tracks the end-effector reference (x_d, y_d minus the flange's offset
//!   from the carriage at the mini's mid-range posture), with the task's gains; the mini is held
//!   at that posture by a stiff PD (ω = 20 rad/s). The gantry is the only arm that can move the
//!   end effector horizontally, so this is the rig used as a conventional (heavy) robot; z is
//!   held by the mini's posture.
//! * [`Strategy::WholeSystem`]: operational-space control of the whole 8-dof arm (eq. 5.7) with
//!   the joint dissipation of §5.1.3 and the gravity of the internal motions, but no mid-range
//!   potential (k_d = 0, no limit avoidance): [`DextrousCoordination`] with k_d = 0. The
//!   kinetic-energy-minimising inverse J̄ gives the motion to the light mini, which drifts to
//!   the edge of its range and stays there.
//! * [`Strategy::Dextrous`]: the same plus the mid-range attraction of eq. 7.19–7.21 and
//!   joint-limit avoidance in the null space ([`DextrousCoordination`]).
//!
//! **The mid-range.** The mid-range of the PUMA's own joint limits, (0, −π/2, π/2, 0.52, 0, 0),
//! is the arm stretched straight up: elbow lock, and the wrist centre 0.15 m from axis 1, so the
//! mini cannot move the end effector vertically there and the rig's 3-D task is singular. The
//! scenario therefore uses eq. 7.19 with the bounds of a working range inside the limits
//! ([`MacroMiniConfig::working_lower`], [`MacroMiniConfig::working_upper`]): ±π/2 on j1,
//! ±0.6 rad about the L-shaped pose j2 = j3 = 0 (elbow at 90°; the hard limits are at +0.785 and
//! −0.785 rad), and the limits themselves for the wrist joints 4–6, which do not move the
//! flange. The mid-range is then (0, 0, 0, 0.52, 0, 0), a dexterous posture.
//!
//! **The form of Γ0.** The scenario uses the unweighted gradient of eq. 7.20
//! ([`NullSpaceGradient::Unweighted`], k_d = 160 N·m/rad², with the dissipation −k_vq A q̇,
//! k_vq = 4 s⁻¹): projected by Nᵀ, the mini's mid-range torque pushes the gantry with the
//! static equivalent of that torque, so the internal motion "gantry follows, mini returns"
//! has a stiffness ≈ 2k_d/l² on the gantry's 323 kg (l ≈ 0.6 m, ω ≈ 1.3 rad/s) and the damping
//! rate k_vq. The A-weighted form of eq. 5.18 divides that push by about the gantry/mini mass
//! ratio (see [`osc_core::macro_mini`]): with it (k_d = 8 s⁻²) the mini is still at 0.53 of its
//! working range after 5 s, against 0.00 with the unweighted form.
//!
//! Metrics per strategy ([`StrategyMetrics`]): the step's 10–90 % rise time along its direction,
//! its final error, the circle's peak and RMS error after the start-up, and the mini's joint
//! excursion: max_t max_i |q_i − q_mid,i| / h_i with h_i the half-width of the working range
//! (≥ 1 means outside the working range), its value at the end of the step run, and the
//! smallest distance of a mini joint to its hard limit over both runs.

use nalgebra::Vector3;
use osc_core::control::{ComputedTorque, JointReference};
use osc_core::controller::{ControlInput, Controller};
use osc_core::macro_mini::{DextrousCoordination, NullSpaceGradient};
use osc_core::operational::controllers::{DynamicDecoupling, ServoGains};
use osc_core::operational::reference::PoseReference;
use osc_core::operational::{Task, TaskSelection};
use osc_core::redundancy::JointLimitPotential;
use osc_core::{Data, Model};
use osc_sim::{ControlLoop, Recorder, Result, SimError};

use crate::{
    POSE_ERROR_COLUMNS, PoseErrorProbe, ScenarioReport, ScenarioRun, ScenarioSetup, pose_at,
    smooth_start_phase,
};

/// The three ways of moving the end effector of the rig (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Strategy {
    /// The macro alone, the mini held at its mid-range posture.
    MacroAlone,
    /// Whole-system operational-space control without the mid-range potential.
    WholeSystem,
    /// Whole-system control with the dextrous dynamic coordination of eq. 7.19–7.21.
    Dextrous,
}

impl Strategy {
    /// The three strategies, in the order of the report.
    pub const ALL: [Strategy; 3] = [
        Strategy::MacroAlone,
        Strategy::WholeSystem,
        Strategy::Dextrous,
    ];

    /// Short name (run labels, CSV prefixes, Python keys).
    pub fn name(self) -> &'static str {
        match self {
            Strategy::MacroAlone => "macro_alone",
            Strategy::WholeSystem => "whole_system",
            Strategy::Dextrous => "dextrous",
        }
    }
}

/// Parameters of the macro/mini coordination scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct MacroMiniConfig {
    /// Robot, frame and run. Default: `puma560_gantry`, the flange, 5 s per run, 1 ms, RK4, the
    /// model's effort limits and joint stops without friction.
    pub setup: ScenarioSetup,
    /// Index of the first mini joint. Default 2.
    pub split: usize,
    /// Lower bounds of the mini's working range (eq. 7.19). Default (−π/2, −0.6, −0.6, then the
    /// wrist limits).
    pub working_lower: [f64; 6],
    /// Upper bounds of the mini's working range. Default (π/2, 0.6, 0.6, then the wrist limits).
    pub working_upper: [f64; 6],
    /// The step of the end effector from its start (m, base frame). Default (0.3, 0.2, 0).
    pub step: [f64; 3],
    /// Radius of the circle (m), in the horizontal plane through the start. Default 0.05.
    pub circle_radius: f64,
    /// Frequency of the circle (Hz). Default 2.
    pub circle_frequency: f64,
    /// Time constant of the circle's smooth start (s). Default 0.2.
    pub circle_start: f64,
    /// (k_p, k_v) of the end effector, and of the gantry in [`Strategy::MacroAlone`]. Default
    /// critically damped at 20 rad/s.
    pub gains: ServoGains,
    /// Natural frequency of the PD holding the mini in [`Strategy::MacroAlone`] (rad/s).
    /// Default 20.
    pub mini_hold_frequency: f64,
    /// k_d of eq. 7.19 (N·m/rad² with the unweighted form, s⁻² with the A-weighted one).
    /// Default 160.
    pub mid_range_gain: f64,
    /// k_vq of §5.1.3 (s⁻¹), in both whole-system strategies. Default 4.
    pub dissipation: f64,
    /// Margin (rad, m) and stiffness (N·m/rad or N/m with the unweighted form) of the
    /// joint-limit avoidance of [`Strategy::Dextrous`]. Default 0.15 and 200.
    pub limit_avoidance: (f64, f64),
    /// The form of Γ0. Default [`NullSpaceGradient::Unweighted`] (module docs).
    pub gradient: NullSpaceGradient,
}

impl Default for MacroMiniConfig {
    fn default() -> Self {
        use std::f64::consts::FRAC_PI_2;
        // The PUMA AKB wrist limits (puma560_akb.urdf j4..j6: −110°..170°, ±100°, ±266°).
        let wrist_lower = [
            -110f64.to_radians(),
            -100f64.to_radians(),
            -266f64.to_radians(),
        ];
        let wrist_upper = [
            170f64.to_radians(),
            100f64.to_radians(),
            266f64.to_radians(),
        ];
        Self {
            setup: ScenarioSetup::new("puma560_gantry", "flange", 5.0),
            split: 2,
            working_lower: [
                -FRAC_PI_2,
                -0.6,
                -0.6,
                wrist_lower[0],
                wrist_lower[1],
                wrist_lower[2],
            ],
            working_upper: [
                FRAC_PI_2,
                0.6,
                0.6,
                wrist_upper[0],
                wrist_upper[1],
                wrist_upper[2],
            ],
            step: [0.3, 0.2, 0.0],
            circle_radius: 0.05,
            circle_frequency: 2.0,
            circle_start: 0.2,
            gains: ServoGains::critically_damped(20.0).expect("positive frequency"),
            mini_hold_frequency: 20.0,
            mid_range_gain: 160.0,
            dissipation: 4.0,
            limit_avoidance: (0.15, 200.0),
            gradient: NullSpaceGradient::Unweighted,
        }
    }
}

impl MacroMiniConfig {
    /// The mid-range posture of the mini (eq. 7.19), with the macro at 0: the start of the runs.
    pub fn initial_q(&self) -> Vec<f64> {
        let mut q = vec![0.0; self.split];
        q.extend(
            self.working_lower
                .iter()
                .zip(&self.working_upper)
                .map(|(lo, hi)| 0.5 * (lo + hi)),
        );
        q
    }
}

/// The metrics of one strategy.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StrategyMetrics {
    /// The strategy.
    pub strategy: Strategy,
    /// 10–90 % rise time of the step along its direction (s); `None` if 90 % is never reached.
    pub rise_time: Option<f64>,
    /// |x(T) − x_goal| at the end of the step run (m).
    pub step_final_error: f64,
    /// max_t |x − x_d| of the circle after its first two periods (m).
    pub circle_peak_error: f64,
    /// RMS |x − x_d| of the circle after its first two periods (m).
    pub circle_rms_error: f64,
    /// max_t max_i |q_i − q_mid,i| / h_i over the mini joints, both runs (1 = the edge of the
    /// working range).
    pub mini_excursion: f64,
    /// The same at the end of the step run.
    pub final_mini_excursion: f64,
    /// min_t min_i of the distance of a mini joint to its hard limit, both runs (rad; ≤ 0 at a
    /// stop).
    pub limit_clearance: f64,
    /// max_t |q_M − q_M(0)| of the gantry in the step run (m): how far the macro followed.
    pub macro_travel: f64,
}

/// The report of the scenario.
#[derive(Debug, Clone)]
pub struct MacroMiniReport {
    /// One entry per strategy, in the order of [`Strategy::ALL`].
    pub strategies: Vec<StrategyMetrics>,
    /// The mid-range posture of the mini (the start).
    pub mid_range: Vec<f64>,
    /// Runs `<strategy>_step` and `<strategy>_circle`, with the pose-error columns
    /// [`POSE_ERROR_COLUMNS`] and the flange position.
    pub runs: Vec<ScenarioRun>,
}

impl MacroMiniReport {
    /// The metrics of `strategy`.
    pub fn metrics(&self, strategy: Strategy) -> &StrategyMetrics {
        self.strategies
            .iter()
            .find(|m| m.strategy == strategy)
            .expect("every strategy is run")
    }
}

impl ScenarioReport for MacroMiniReport {
    fn summary(&self) -> String {
        let mut s = String::from("macro_mini_coordination:");
        for m in &self.strategies {
            s.push_str(&format!(
                "\n  {:<12} rise time {}, step final error {:.2e} m, circle peak error {:.2e} m \
                 (RMS {:.2e}), mini excursion {:.2} of the working range (final {:.2}), limit \
                 clearance {:.3} rad, gantry travel {:.3} m",
                m.strategy.name(),
                m.rise_time
                    .map_or("never".to_string(), |t| format!("{t:.3} s")),
                m.step_final_error,
                m.circle_peak_error,
                m.circle_rms_error,
                m.mini_excursion,
                m.final_mini_excursion,
                m.limit_clearance,
                m.macro_travel,
            ));
        }
        s
    }

    fn runs(&self) -> &[ScenarioRun] {
        &self.runs
    }
}

/// The macro alone: computed torque with the gantry on the end-effector reference and the mini
/// held at its posture (reference: the end effector's [`PoseReference`]).
#[derive(Debug, Clone)]
pub struct MacroAlone {
    controller: ComputedTorque,
    /// Flange position minus the gantry's (q_x, q_y, 0) at the mini posture.
    offset: Vector3<f64>,
    split: usize,
    joint_reference: JointReference,
}

impl MacroAlone {
    /// For `model` split at `split`, the mini held at `mini_posture` (n − split) with the PD
    /// frequency `mini_frequency`, the gantry with `gains`; `frame` is the end effector.
    ///
    /// Errors: a model whose first two joints are not the x and y gantry, bad gains.
    pub fn new(
        model: &Model,
        frame: &str,
        split: usize,
        mini_posture: &[f64],
        gains: ServoGains,
        mini_frequency: f64,
    ) -> Result<Self> {
        let n = model.dof();
        if split != 2 || mini_posture.len() != n - split {
            return Err(SimError::InvalidParameter {
                name: "split",
                reason: "the macro-alone strategy needs the x-y gantry as joints 0 and 1".into(),
            });
        }
        let mut kp = vec![mini_frequency * mini_frequency; n];
        let mut kv = vec![2.0 * mini_frequency; n];
        for i in 0..split {
            kp[i] = gains.kp();
            kv[i] = gains.kv();
        }
        let controller = ComputedTorque::new(model, &kp, &kv)?;
        let mut q = vec![0.0; n];
        q[split..].copy_from_slice(mini_posture);
        let (x, _) = pose_at(model, model.frame_id(frame)?, &q)?;
        let joint_reference = JointReference::set_point(&q)?;
        Ok(Self {
            controller,
            offset: x,
            split,
            joint_reference,
        })
    }
}

impl Controller for MacroAlone {
    type System = Model;
    type Reference = PoseReference;

    fn torque(
        &mut self,
        model: &Model,
        data: &mut Data,
        input: &ControlInput<'_>,
        reference: &PoseReference,
        out: &mut [f64],
    ) -> osc_core::Result<()> {
        let r = &mut self.joint_reference;
        for i in 0..self.split {
            r.q[i] = reference.position[i] - self.offset[i];
            r.qd[i] = reference.velocity[i];
            r.qdd[i] = reference.acceleration[i];
        }
        self.controller.torque(model, data, input, r, out)
    }
}

/// The controller of one strategy.
#[derive(Debug, Clone)]
pub enum RigController {
    /// [`Strategy::MacroAlone`].
    Macro(Box<MacroAlone>),
    /// [`Strategy::WholeSystem`] and [`Strategy::Dextrous`].
    Coordination(Box<DextrousCoordination>),
}

impl Controller for RigController {
    type System = Model;
    type Reference = PoseReference;

    fn torque(
        &mut self,
        model: &Model,
        data: &mut Data,
        input: &ControlInput<'_>,
        reference: &PoseReference,
        out: &mut [f64],
    ) -> osc_core::Result<()> {
        match self {
            RigController::Macro(c) => c.torque(model, data, input, reference, out),
            RigController::Coordination(c) => c.torque(model, data, input, reference, out),
        }
    }
}

/// The coordination controller of the config: the whole-system strategy (k_d = 0, no limit
/// avoidance) or the dextrous one.
///
/// Errors: invalid parameters.
pub fn coordination_controller(
    model: &Model,
    config: &MacroMiniConfig,
    dextrous: bool,
) -> Result<DextrousCoordination> {
    let task = Task::new(model, &config.setup.frame, TaskSelection::Position)?;
    let decoupling = DynamicDecoupling::new(model, task)?;
    let c = DextrousCoordination::new(
        model,
        decoupling,
        config.split,
        config.gains,
        ServoGains::zero(),
    )?
    .with_working_range(&config.working_lower, &config.working_upper)?
    .with_dissipation(config.dissipation)?
    .with_gradient(config.gradient);
    if !dextrous {
        return Ok(c);
    }
    let (margin, stiffness) = config.limit_avoidance;
    Ok(c.with_mid_range_gain(config.mid_range_gain)?
        .with_joint_limit_avoidance(JointLimitPotential::new(model, margin, stiffness)?)?)
}

/// The controller of `strategy`.
///
/// Errors: invalid parameters.
pub fn strategy_controller(
    model: &Model,
    config: &MacroMiniConfig,
    strategy: Strategy,
) -> Result<RigController> {
    Ok(match strategy {
        Strategy::MacroAlone => RigController::Macro(Box::new(MacroAlone::new(
            model,
            &config.setup.frame,
            config.split,
            &config.initial_q()[config.split..],
            config.gains,
            config.mini_hold_frequency,
        )?)),
        Strategy::WholeSystem => {
            RigController::Coordination(Box::new(coordination_controller(model, config, false)?))
        }
        Strategy::Dextrous => {
            RigController::Coordination(Box::new(coordination_controller(model, config, true)?))
        }
    })
}

/// The reference of the circle at time t: centre x0 − (r, 0, 0), start at x0, smooth start.
fn circle_reference(
    x0: &Vector3<f64>,
    rotation: &nalgebra::Matrix3<f64>,
    config: &MacroMiniConfig,
    t: f64,
) -> osc_core::Result<PoseReference> {
    let omega = 2.0 * std::f64::consts::PI * config.circle_frequency;
    let (phi, phid, phidd) = smooth_start_phase(t, omega, config.circle_start);
    let r = config.circle_radius;
    let (s, c) = phi.sin_cos();
    let centre = x0 - Vector3::new(r, 0.0, 0.0);
    PoseReference::new(
        centre + r * Vector3::new(c, s, 0.0),
        r * phid * Vector3::new(-s, c, 0.0),
        r * phidd * Vector3::new(-s, c, 0.0) - r * phid * phid * Vector3::new(c, s, 0.0),
        *rotation,
        Vector3::zeros(),
        Vector3::zeros(),
    )
}

/// Which motion a run makes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Motion {
    Step,
    Circle,
}

/// One run of `strategy` from the mid-range posture.
fn run_one(
    config: &MacroMiniConfig,
    model: &Model,
    strategy: Strategy,
    motion: Motion,
) -> Result<Recorder> {
    let setup = &config.setup;
    let frame = model.frame_id(&setup.frame)?;
    let q0 = config.initial_q();
    let (x0, r0) = pose_at(model, frame, &q0)?;
    let controller = PoseErrorProbe::new(strategy_controller(model, config, strategy)?, frame);
    let mut sim = setup.simulator(model, &q0, None)?;
    let mut recorder = Recorder::new(model.dof())
        .with_frame(frame)?
        .with_task_errors(&POSE_ERROR_COLUMNS)?
        .with_decimation(setup.record_every)?;
    match motion {
        Motion::Step => {
            let goal = PoseReference::stationary(x0 + Vector3::from(config.step), r0)?;
            let mut control = ControlLoop::fixed(controller, model.clone(), goal);
            sim.run(setup.duration, &mut control, Some(&mut recorder))?;
        }
        Motion::Circle => {
            let start = circle_reference(&x0, &r0, config, 0.0)?;
            let c = config.clone();
            let source = move |t: f64, r: &mut PoseReference| -> Result<()> {
                *r = circle_reference(&x0, &r0, &c, t)?;
                Ok(())
            };
            let mut control = ControlLoop::new(controller, model.clone(), start, source);
            sim.run(setup.duration, &mut control, Some(&mut recorder))?;
        }
    }
    Ok(recorder)
}

/// The columns `names` of a recording.
fn columns(recorder: &Recorder, names: &[String]) -> Result<Vec<Vec<f64>>> {
    names
        .iter()
        .map(|n| {
            recorder
                .column(n)
                .ok_or_else(|| SimError::InvalidParameter {
                    name: "recorder",
                    reason: format!("no column `{n}`"),
                })
        })
        .collect()
}

fn names(prefix: &str, range: std::ops::Range<usize>) -> Vec<String> {
    range.map(|i| format!("{prefix}{i}")).collect()
}

/// (max_t excursion, excursion at T, min clearance) of the mini joints in a recording.
fn mini_metrics(
    recorder: &Recorder,
    model: &Model,
    config: &MacroMiniConfig,
) -> Result<(f64, f64, f64)> {
    let n = model.dof();
    let q = columns(recorder, &names("q", config.split..n))?;
    let (mut peak, mut last, mut clearance) = (0.0f64, 0.0f64, f64::INFINITY);
    for (k, qi) in q.iter().enumerate() {
        let (lo, hi) = (config.working_lower[k], config.working_upper[k]);
        let (mid, half) = (0.5 * (lo + hi), 0.5 * (hi - lo));
        let limits = model.joints()[config.split + k].limits;
        for v in qi {
            peak = peak.max((v - mid).abs() / half);
            clearance = clearance.min(v - limits.lower).min(limits.upper - v);
        }
        last = last.max((qi[qi.len() - 1] - mid).abs() / half);
    }
    Ok((peak, last, clearance))
}

/// Runs the scenario: each strategy makes the step and the circle from the mid-range posture.
///
/// Errors: invalid parameters, a diverging simulation.
pub fn run(config: &MacroMiniConfig) -> Result<MacroMiniReport> {
    let (model, frame) = config.setup.load()?;
    if config.split != 2 || model.dof() != 8 {
        return Err(SimError::InvalidParameter {
            name: "setup",
            reason: "the scenario is written for the PUMA on a 2-axis gantry (8 joints, split 2)"
                .into(),
        });
    }
    let q0 = config.initial_q();
    let (x0, _) = pose_at(&model, frame, &q0)?;
    let step = Vector3::from(config.step);
    let distance = step.norm();
    let positive = distance > 0.0 && config.circle_radius > 0.0 && config.circle_frequency > 0.0;
    if !positive {
        return Err(SimError::InvalidParameter {
            name: "step",
            reason: "the step, the circle radius and frequency must be positive".into(),
        });
    }
    let direction = step / distance;
    let settle = 2.0 / config.circle_frequency;
    let mut strategies = Vec::new();
    let mut runs = Vec::new();
    for strategy in Strategy::ALL {
        let step_run = run_one(config, &model, strategy, Motion::Step)?;
        let circle_run = run_one(config, &model, strategy, Motion::Circle)?;
        let c = columns(
            &step_run,
            &["t", "x", "y", "z", "ex", "ey", "ez", "q0", "q1"].map(String::from),
        )?;
        let (mut t10, mut t90) = (None, None);
        let mut macro_travel: f64 = 0.0;
        for k in 0..c[0].len() {
            let p = Vector3::new(c[1][k] - x0.x, c[2][k] - x0.y, c[3][k] - x0.z);
            let s = p.dot(&direction) / distance;
            if t10.is_none() && s >= 0.1 {
                t10 = Some(c[0][k]);
            }
            if t90.is_none() && s >= 0.9 {
                t90 = Some(c[0][k]);
            }
            macro_travel = macro_travel.max(c[7][k].hypot(c[8][k]));
        }
        let last = c[0].len() - 1;
        let step_final_error = Vector3::new(c[4][last], c[5][last], c[6][last]).norm();
        let e = columns(&circle_run, &["t", "ex", "ey", "ez"].map(String::from))?;
        let (mut peak, mut sum, mut count) = (0.0f64, 0.0, 0usize);
        for k in 0..e[0].len() {
            if e[0][k] >= settle {
                let err = Vector3::new(e[1][k], e[2][k], e[3][k]).norm();
                peak = peak.max(err);
                sum += err * err;
                count += 1;
            }
        }
        let (ex1, fin, cl1) = mini_metrics(&step_run, &model, config)?;
        let (ex2, _, cl2) = mini_metrics(&circle_run, &model, config)?;
        strategies.push(StrategyMetrics {
            strategy,
            rise_time: t10.zip(t90).map(|(a, b)| b - a),
            step_final_error,
            circle_peak_error: peak,
            circle_rms_error: (sum / count.max(1) as f64).sqrt(),
            mini_excursion: ex1.max(ex2),
            final_mini_excursion: fin,
            limit_clearance: cl1.min(cl2),
            macro_travel,
        });
        runs.push(ScenarioRun {
            label: format!("{}_step", strategy.name()),
            recorder: step_run,
        });
        runs.push(ScenarioRun {
            label: format!("{}_circle", strategy.name()),
            recorder: circle_run,
        });
    }
    Ok(MacroMiniReport {
        strategies,
        mid_range: q0[config.split..].to_vec(),
        runs,
    })
}
