//! Scenario 4, unified motion and force control (§4.4.3–4.4.4, eq. 4.48–4.53) on the Panda:
//! the tool presses on a plane with a desired normal force while sliding along a line.
//!
//! The plant has the compliant plane contact of [`crate::contact`] (normal spring–damper,
//! Coulomb friction) at the tool point `hand_tcp`, a horizontal plane a few millimetres below
//! the tool's start position, and the wrist force/torque sensor of [`crate::sensors`] at the
//! `flange` (§4.4.3: a stiff element between the last link and the tool, read with a lag).
//!
//! The controller is [`UnifiedMotionForce`] on the full pose of `hand_tcp`: the task frame
//! R_F = R0 with free translation along x0, y0 and force control along z0 (σ_F = (1, 1, 0),
//! eq. 4.35), all rotations motion-controlled (the orientation is held),
//!
//! F0 = Λ̂0 Ω F*_motion + μ̂0 + p̂0 + Λ̂0 Ω̄ F*_force + F_sensor   (eq. 4.50–4.52),
//!
//! with F*_motion the tracking law of eq. 4.34 (a minimum-jerk slide along the line) and the
//! force loop F*_force = −k_f (F_s − F_d) − k_vf ϑ (velocity damping, [`ForceDamping::Velocity`]).
//! The sensed wrench, read at the flange, is transported to the operational point before it is
//! fed back. Along the normal, with the contact stiffness k_n, the closed loop is
//! δ̈ + (k_vf + k_f d_n) δ̇ + k_f k_n δ = k_f f_d in the penetration δ; the default gains
//! (k_f = ω_f²/k_n, k_vf = 2ω_f, ω_f = 20 rad/s) make it critically damped. Before contact the
//! same law moves the tool towards the plane at k_f f_d / k_vf.
//!
//! **Plants.** [`ContactBackend::Compliant`] (default) is the ABA simulator with the compliant
//! contact above. [`ContactBackend::Rapier`] runs the same controller on the rapier multibody
//! ([`crate::rapier_backend`]): a ball of radius r centred at the tool point touches a
//! half-space 2 mm + r below it, rapier's solver produces the (stiff, soft-constraint) contact
//! and the Coulomb friction (coefficient μ on both colliders), and the force/torque sensor and
//! the metrics read the contact force back from rapier's impulses. The gains are the same; the
//! force loop then closes on rapier's contact stiffness instead of k_n.
//!
//! The redundant degree of freedom is held by the null-space posture task of the other
//! scenarios (eq. 5.11). The metrics, over the settled window t ≥ `settle_time` (which
//! includes the whole slide), are the normal-force error |f_n − f_d| of the true contact force
//! and the tangential tracking error |P_t (x − x_d)| of the true tool position, P_t the
//! projector onto the plane.

use std::path::PathBuf;

use nalgebra::{Matrix3, Vector3, Vector6};
use osc_core::kinematics::frame_pose;
use osc_core::operational::controllers::{
    DynamicDecoupling, ForceDamping, ForceGains, MotionForceReference, ServoGains,
    UnifiedMotionForce,
};
use osc_core::operational::reference::PoseReference;
use osc_core::operational::selection::{TaskFrameAttachment, TaskFrameSelection};
use osc_core::operational::{Task, TaskSelection};
use osc_core::{Data, FrameId, Model};

use super::trajectory_tracking::PANDA_READY;
use super::{
    PostureTask, ScenarioReport, ScenarioRun, default_models_dir, load_model, minimum_jerk,
    pose_at, recorded_positions, rms,
};
use crate::actuation::Actuation;
use crate::contact::{ContactParameters, Plane, PlaneContact};
use crate::error::{Result, SimError};
use crate::integrator::Integrator;
use crate::plant::Plant;
use crate::progress::ProgressMode;
#[cfg(feature = "rapier")]
use crate::rapier_backend::{RapierOptions, RapierPlant};
use crate::recording::Recorder;
use crate::sensors::{ForceTorqueParameters, ForceTorqueSensor, SensorReadings};
use crate::servo::{Servo, ServoSchedule};
use crate::simulator::{Simulator, SimulatorConfig};
#[cfg(feature = "rapier")]
use osc_core::spatial::Transform;

/// The plant of the force-control scenario (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ContactBackend {
    /// The ABA simulator with the compliant plane contact of [`crate::contact`].
    Compliant,
    /// The rapier multibody with a tool ball on a half-space; contact forces read back from
    /// rapier's impulses.
    #[cfg(feature = "rapier")]
    Rapier {
        /// rapier substeps per plant step (≥ 1).
        substeps: usize,
        /// Radius r of the tool ball (m), > 0.
        ball_radius: f64,
    },
}

/// Parameters of the force-control scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct ForceControlConfig {
    /// Directory of the model.
    pub models_dir: PathBuf,
    /// The URDF file. Default `panda.urdf`.
    pub model_file: String,
    /// The tool point (contact point and operational point). Default `hand_tcp`.
    pub tool_frame: String,
    /// The frame of the wrist force/torque sensor. Default `flange`.
    pub sensor_frame: String,
    /// Simulated time (s). Default 3 s.
    pub duration: f64,
    /// Plant step h (s). Default 1 ms.
    pub step: f64,
    /// Servo period (s). Default 1 ms.
    pub servo_period: f64,
    /// Integrator of the compliant backend. Default RK4.
    pub integrator: Integrator,
    /// The plant. Default [`ContactBackend::Compliant`].
    pub backend: ContactBackend,
    /// Initial configuration (at rest), also the null-space posture. Default
    /// [`PANDA_READY`].
    pub initial_q: [f64; 7],
    /// Height of the tool point above the plane at the start (m). Default 2 mm.
    pub gap: f64,
    /// Contact stiffness, damping and friction. Default [`ContactParameters::default`]
    /// (k_n = 10⁴ N/m, d_n = 100 N·s/m, μ = 0.5). The rapier backend uses μ only.
    pub contact: ContactParameters,
    /// The force/torque sensor. Default [`ForceTorqueParameters::default`] (k_s = 10⁵ N/m,
    /// τ_s = 1 ms, no noise).
    pub sensor: ForceTorqueParameters,
    /// The desired normal force f_d pressed on the plane (N). Default 10 N.
    pub desired_force: f64,
    /// The slide: displacement along the plane (m; its normal component is ignored).
    /// Default (0, 0.1, 0).
    pub slide: Vector3<f64>,
    /// Start of the slide (s). Default 0.8 s.
    pub slide_start: f64,
    /// Duration of the slide (minimum-jerk profile, s). Default 1.5 s.
    pub slide_duration: f64,
    /// Start of the window over which the metrics are taken (s). Default 0.8 s (the start of
    /// the slide, 0.55 s after the first contact).
    pub settle_time: f64,
    /// (k_p, k_v) of the motion-controlled translations. Default (400, 40).
    pub gains: ServoGains,
    /// (k_p,r, k_v,r) of the rotations. Default (400, 40).
    pub rotation_gains: ServoGains,
    /// (k_f, k_vf) of the force loop (velocity damping). Default (ω_f²/k_n, 2ω_f) with
    /// ω_f = 20 rad/s and the default k_n: (0.04 m/(s²·N), 40 s⁻¹).
    pub force_gains: ForceGains,
    /// (k_p,q, k_v,q) of the null-space posture. Default (25, 10).
    pub posture_gains: ServoGains,
}

impl Default for ForceControlConfig {
    fn default() -> Self {
        let contact = ContactParameters::default();
        let omega_f: f64 = 20.0;
        Self {
            models_dir: default_models_dir(),
            model_file: "panda.urdf".into(),
            tool_frame: "hand_tcp".into(),
            sensor_frame: "flange".into(),
            duration: 3.0,
            step: 1.0e-3,
            servo_period: 1.0e-3,
            integrator: Integrator::Rk4,
            backend: ContactBackend::Compliant,
            initial_q: PANDA_READY,
            gap: 2.0e-3,
            contact,
            sensor: ForceTorqueParameters::default(),
            desired_force: 10.0,
            slide: Vector3::new(0.0, 0.1, 0.0),
            slide_start: 0.8,
            slide_duration: 1.5,
            settle_time: 0.8,
            gains: ServoGains::new(400.0, 40.0).expect("finite positive gains"),
            rotation_gains: ServoGains::new(400.0, 40.0).expect("finite positive gains"),
            force_gains: ForceGains::new(omega_f * omega_f / contact.stiffness, 2.0 * omega_f)
                .expect("finite positive gains"),
            posture_gains: ServoGains::new(25.0, 10.0).expect("finite positive gains"),
        }
    }
}

/// The metrics of the force-control scenario.
#[derive(Debug, Clone)]
pub struct ForceControlReport {
    /// max |f_n − f_d| over the settled window (N), f_n the true normal contact force.
    pub max_force_error: f64,
    /// RMS of f_n − f_d over the settled window (N).
    pub rms_force_error: f64,
    /// max |P_t (x − x_d)| over the settled window (m), x the true tool position.
    pub max_tangential_error: f64,
    /// RMS of |P_t (x − x_d)| over the settled window (m).
    pub rms_tangential_error: f64,
    /// The first time the tool touched the plane (s), if it did.
    pub contact_time: Option<f64>,
    /// The desired normal force (N).
    pub desired_force: f64,
    /// The run (`force_control`).
    pub runs: Vec<ScenarioRun>,
}

impl ScenarioReport for ForceControlReport {
    fn summary(&self) -> String {
        format!(
            "force_control: settled normal-force error max {:.3e} N (RMS {:.3e}) of f_d = {} N, \
             tangential error max {:.3e} m (RMS {:.3e}), contact at {}",
            self.max_force_error,
            self.rms_force_error,
            self.desired_force,
            self.max_tangential_error,
            self.rms_tangential_error,
            self.contact_time
                .map_or("never".to_string(), |t| format!("{t:.3} s"))
        )
    }

    fn runs(&self) -> &[ScenarioRun] {
        &self.runs
    }
}

/// The slide reference: from `start` along `slide` with a minimum-jerk profile, the
/// orientation fixed.
#[derive(Debug, Clone, Copy, PartialEq)]
struct SlideReference {
    start: Vector3<f64>,
    slide: Vector3<f64>,
    t0: f64,
    duration: f64,
    orientation: Matrix3<f64>,
}

impl SlideReference {
    fn at(&self, t: f64) -> Result<PoseReference> {
        let (s, sd, sdd) = minimum_jerk(t, self.t0, self.duration);
        Ok(PoseReference::new(
            self.start + self.slide * s,
            self.slide * sd,
            self.slide * sdd,
            self.orientation,
            Vector3::zeros(),
            Vector3::zeros(),
        )?)
    }
}

/// Runs the force-control scenario.
///
/// Errors: a model that cannot be loaded, invalid parameters, a diverging simulation.
pub fn run(config: &ForceControlConfig) -> Result<ForceControlReport> {
    let model = load_model(&config.models_dir, &config.model_file)?;
    let tool = model.frame_id(&config.tool_frame)?;
    let sensor_frame = model.frame_id(&config.sensor_frame)?;
    let n = model.dof();
    if config.initial_q.len() != n {
        return Err(SimError::InvalidParameter {
            name: "initial_q",
            reason: format!("{} joints for a model of {n}", config.initial_q.len()),
        });
    }
    let (x0, r0) = pose_at(&model, tool, &config.initial_q)?;
    let normal = Vector3::z();
    let plane = Plane::horizontal(x0.z - config.gap)?;
    let tangent_projector = Matrix3::identity() - normal * normal.transpose();
    let reference = SlideReference {
        start: Vector3::new(x0.x, x0.y, x0.z - config.gap),
        slide: tangent_projector * config.slide,
        t0: config.slide_start,
        duration: config.slide_duration,
        orientation: r0,
    };

    let schedule = ServoSchedule::new(config.step, config.servo_period, None)?;
    let sensor = ForceTorqueSensor::new(&model, &config.sensor_frame, config.sensor)?;
    let mut plant: Box<dyn Plant> = match config.backend {
        ContactBackend::Compliant => {
            let mut sim = Simulator::new(
                model.clone(),
                SimulatorConfig {
                    step: config.step,
                    integrator: config.integrator,
                    servo_period: Some(config.servo_period),
                    refresh_period: None,
                    progress: ProgressMode::Auto,
                },
            )?;
            sim.set_actuation(Actuation::from_model(&model))?;
            sim.set_contact(Some(PlaneContact::new(
                &model,
                &config.tool_frame,
                plane,
                config.contact,
            )?))?;
            sim.set_force_torque_sensor(Some(sensor))?;
            sim.set_state(0.0, &config.initial_q, &vec![0.0; n])?;
            Box::new(sim)
        }
        #[cfg(feature = "rapier")]
        ContactBackend::Rapier {
            substeps,
            ball_radius,
        } => {
            let mut rapier =
                RapierPlant::with_options(&model, RapierOptions::new(config.step, substeps))?;
            rapier.set_actuation(Actuation::from_model(&model))?;
            let mu = config.contact.friction_coefficient;
            let floor = Transform::from_translation(Vector3::new(
                0.0,
                0.0,
                x0.z - config.gap - ball_radius,
            ));
            rapier.add_ground_plane(&floor, mu)?;
            let tool_frame = model.frame(tool)?;
            let body = tool_frame.body.ok_or_else(|| SimError::InvalidParameter {
                name: "tool_frame",
                reason: format!("`{}` is fixed to the base", config.tool_frame),
            })?;
            rapier.add_tool_ball(body, &tool_frame.placement.translation, ball_radius, mu)?;
            rapier.set_state(&config.initial_q, &vec![0.0; n])?;
            rapier.set_force_torque_sensor(Some(sensor))?;
            Box::new(rapier)
        }
    };

    // Force control along z0, free motion along x0, y0 and about every axis (eq. 4.35–4.40).
    let selection = TaskFrameSelection::with_common_frame(
        TaskFrameAttachment::Base,
        &Matrix3::identity(),
        [true, true, false],
        [true, true, true],
    )?;
    let task = Task::new(&model, &config.tool_frame, TaskSelection::Pose)?;
    let controller = UnifiedMotionForce::new(
        DynamicDecoupling::new(&model, task)?,
        selection,
        config.gains,
        config.rotation_gains,
        config.force_gains,
        ForceGains::zero(),
        ForceDamping::Velocity,
    )?;
    let mut desired = Vector6::zeros();
    // F_d is the force of the tool on the environment: into the plane, −f_d n.
    desired
        .fixed_rows_mut::<3>(0)
        .copy_from(&(-normal * config.desired_force));
    let mut servo = ForceServo {
        model: model.clone(),
        data: model.create_data(),
        controller,
        tool,
        sensor: sensor_frame,
        reference,
        desired_force: desired,
        posture: PostureTask {
            posture: config.initial_q.to_vec(),
            kp: config.posture_gains.kp(),
            kv: config.posture_gains.kv(),
        },
        qdd0: vec![0.0; n],
        error: [0.0; 4],
    };
    let mut recorder = Recorder::new(n)
        .with_frame(tool)?
        .with_task_errors(&["ex", "ey", "ez", "force_error"])?
        .with_contact_force()?;
    crate::servo::run(
        plant.as_mut(),
        &schedule,
        ProgressMode::Auto,
        config.duration,
        &mut servo,
        Some(&mut recorder),
    )?;

    // Metrics from the true recorded state.
    let t = recorder.column("t").unwrap_or_default();
    let x = recorded_positions(&recorder)?;
    let fc = [
        recorder.column("fc_x").unwrap_or_default(),
        recorder.column("fc_y").unwrap_or_default(),
        recorder.column("fc_z").unwrap_or_default(),
    ];
    let mut force_errors = Vec::new();
    let mut tangential_errors = Vec::new();
    let mut contact_time = None;
    for i in 0..recorder.len() {
        let f_contact = Vector3::new(fc[0][i], fc[1][i], fc[2][i]);
        // F_contact is the force of the tool on the plane: f_n = −F_contact · n.
        let f_n = -f_contact.dot(&normal);
        if contact_time.is_none() && f_n > 0.0 {
            contact_time = Some(t[i]);
        }
        if t[i] >= config.settle_time {
            force_errors.push(f_n - config.desired_force);
            let x_d = reference.at(t[i])?.position;
            tangential_errors.push((tangent_projector * (x[i] - x_d)).norm());
        }
    }
    let max_abs = |v: &[f64]| v.iter().map(|e| e.abs()).fold(0.0, f64::max);
    Ok(ForceControlReport {
        max_force_error: max_abs(&force_errors),
        rms_force_error: rms(force_errors.iter().copied()),
        max_tangential_error: max_abs(&tangential_errors),
        rms_tangential_error: rms(tangential_errors.iter().copied()),
        contact_time,
        desired_force: config.desired_force,
        runs: vec![ScenarioRun {
            label: "force_control".into(),
            recorder,
        }],
    })
}

/// The servo adapter: the sensed wrench transported from the sensor to the operational point,
/// the slide reference, the null-space posture and [`UnifiedMotionForce`].
struct ForceServo {
    model: Model,
    data: Data,
    controller: UnifiedMotionForce,
    tool: FrameId,
    sensor: FrameId,
    reference: SlideReference,
    desired_force: Vector6<f64>,
    posture: PostureTask,
    qdd0: Vec<f64>,
    error: [f64; 4],
}

impl Servo for ForceServo {
    fn torque(&mut self, readings: &SensorReadings, torque: &mut [f64]) -> Result<()> {
        let (q, qd) = (readings.q.as_slice(), readings.qd.as_slice());
        let p_sensor = frame_pose(&self.model, &mut self.data, q, self.sensor)?.translation;
        let p_tool = frame_pose(&self.model, &mut self.data, q, self.tool)?.translation;
        // F_sensor at the operational point, in R0: the force unchanged, the moment about the
        // tool point M_t = M_s + (p_s − p_t) × f.
        let mut sensed = Vector6::zeros();
        if let Some(ft) = &readings.force_torque {
            let w = &ft.wrench_base;
            sensed.fixed_rows_mut::<3>(0).copy_from(&w.linear);
            sensed
                .fixed_rows_mut::<3>(3)
                .copy_from(&(w.angular + (p_sensor - p_tool).cross(&w.linear)));
        }
        let motion = self.reference.at(readings.time)?;
        let p = &self.posture;
        for i in 0..self.qdd0.len() {
            self.qdd0[i] = -p.kp * (q[i] - p.posture[i]) - p.kv * qd[i];
        }
        self.controller
            .decoupling_mut()
            .set_null_space_acceleration(&self.qdd0)?;
        let reference = MotionForceReference {
            motion,
            desired_force: self.desired_force,
            sensed_force: sensed,
            sensed_force_rate: None,
        };
        self.controller
            .compute(&self.model, &mut self.data, q, qd, &reference, torque)?;
        let e = p_tool - motion.position;
        // Sensed normal force minus f_d (both along −z0 in F_sensor and F_d).
        self.error = [e.x, e.y, e.z, self.desired_force.z - sensed.z];
        Ok(())
    }

    fn task_error(&self) -> &[f64] {
        &self.error
    }
}
