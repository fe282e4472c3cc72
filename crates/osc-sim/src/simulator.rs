//! The single-arm simulator: the articulated dynamics of any `osc_core::Model`, integrated with
//! RK4 or semi-implicit Euler on osc-core's articulated body algorithm, or with the symplectic
//! Euler method in the momenta on its CRBA, LᵀDL and ∂T/∂q ([`crate::integrator`]).
//!
//! At every evaluation of the right-hand side (four per RK4 step, one per Euler step) the
//! simulator forms the joint torque
//!
//! Γ = sat(Γ_cmd) + Γ_friction(q̇) + Γ_stop(q, q̇) + J_vᵀ F_plane(q, q̇)
//!
//! ([`crate::actuation`], [`crate::contact`]) and solves A(q) q̈ + b(q, q̇) + g(q) = Γ (eq. 3.13)
//! for q̈ with `osc_core::dynamics::forward_dynamics` (ABA, rotor inertia included). The motor
//! command Γ_cmd is held over the step (zero-order hold); everything else is re-evaluated at
//! each stage. After the step the contact and the force/torque sensor are updated at the new
//! state.
//!
//! **Determinism.** A step is a fixed sequence of floating-point operations on the state, the
//! held command and the seeded noise sources: no hash maps, no threads, no clocks. Time is
//! t = t₀ + s h (s the step count since the last [`Simulator::set_state`]), not a running sum.
//!
//! **No allocation.** Every buffer (stage states, torques, sensor readings, the `Data`
//! workspace) is allocated at construction; [`Simulator::step`], [`Simulator::measure`] and
//! [`Simulator::set_command`] allocate nothing.

use nalgebra::Vector3;
use osc_core::dynamics::{
    forward_dynamics, gravity_torques, kinetic_energy, kinetic_energy_gradient_from_kinematics,
    ltdl_factor, ltdl_solve, mass_matrix, mass_matrix_product, potential_energy,
};
use osc_core::kinematics::{forward_kinematics, frame_pose};
use osc_core::{Data, FrameId, Model, OscError};

use crate::actuation::Actuation;
use crate::contact::{ContactState, PlaneContact};
use crate::error::{Result, SimError, check_positive, check_vector};
use crate::integrator::{Integrator, IntegratorWorkspace, MechanicalSystem, SecondOrderDynamics};
use crate::plant::Plant;
use crate::progress::ProgressMode;
use crate::recording::Recorder;
use crate::sensors::{EncoderModel, Encoders, ForceTorqueSensor, SensorReadings};
use crate::servo::{ControlLoop, ReferenceSource, RunSummary, ServoSchedule};
use crate::state::State;

/// Default plant step: 1 ms.
pub const DEFAULT_STEP: f64 = 1.0e-3;

/// Step, integrator and servo timing of a [`Simulator`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimulatorConfig {
    /// The fixed step h (s), > 0. Default 1 ms.
    pub step: f64,
    /// The integration scheme. Default RK4.
    pub integrator: Integrator,
    /// Servo period of [`Simulator::run`] (s), a multiple of `step`; `None`: every step.
    pub servo_period: Option<f64>,
    /// Period of the servo's refresh hook (s), a multiple of the servo period; `None`: never.
    pub refresh_period: Option<f64>,
    /// Progress indicator of [`Simulator::run`].
    pub progress: ProgressMode,
}

impl Default for SimulatorConfig {
    fn default() -> Self {
        Self {
            step: DEFAULT_STEP,
            integrator: Integrator::Rk4,
            servo_period: None,
            refresh_period: None,
            progress: ProgressMode::Auto,
        }
    }
}

impl SimulatorConfig {
    /// The default configuration with another integrator.
    pub fn with_integrator(integrator: Integrator) -> Self {
        Self {
            integrator,
            ..Self::default()
        }
    }

    /// The servo schedule this configuration describes (validated).
    pub fn schedule(&self) -> Result<ServoSchedule> {
        check_positive("step", self.step)?;
        ServoSchedule::new(
            self.step,
            self.servo_period.unwrap_or(self.step),
            self.refresh_period,
        )
    }
}

/// A simulated arm: model, state, actuation, contact, sensors (module docs).
#[derive(Debug, Clone)]
pub struct Simulator {
    model: Model,
    data: Data,
    config: SimulatorConfig,
    schedule: ServoSchedule,
    actuation: Actuation,
    contact: Option<PlaneContact>,
    force_torque: Option<ForceTorqueSensor>,
    encoders: Encoders,
    state: State,
    start_time: f64,
    step_count: u64,
    command: Vec<f64>,
    applied: Vec<f64>,
    stage_torque: Vec<f64>,
    backup_q: Vec<f64>,
    backup_qd: Vec<f64>,
    workspace: IntegratorWorkspace,
    contact_state: ContactState,
    readings: SensorReadings,
    configuration: MechanicalConfiguration,
}

/// The right-hand side q̈ = f(q, q̇) of one step: borrows of the simulator's parts.
struct ArmDynamics<'a> {
    model: &'a Model,
    data: &'a mut Data,
    actuation: &'a Actuation,
    contact: Option<&'a PlaneContact>,
    applied: &'a [f64],
    torque: &'a mut [f64],
    configuration: &'a mut MechanicalConfiguration,
}

/// The configuration q of the symplectic step ([`MechanicalSystem::set_configuration`]) and
/// whether `data.joint_space.mass_matrix` / `data.joint_space.ltdl` hold A(q) and its LᵀDL
/// factor.
///
/// The symplectic step factors A at q_k and at q_{k+1}; the second factor is the first of the
/// next step, so it is kept. Only the symplectic step writes these two fields of the
/// simulator's `Data` (ABA, the contact, the sensors and the energies leave them alone) and
/// the model never changes, so the factor is valid whenever q is the same.
#[derive(Debug, Clone)]
struct MechanicalConfiguration {
    q: Vec<f64>,
    factored: bool,
}

impl ArmDynamics<'_> {
    /// Γ = sat(Γ_cmd) + Γ_friction + Γ_stop + J_vᵀ F_plane at (q, q̇), into `self.torque`.
    fn total_torque(&mut self, q: &[f64], qd: &[f64]) -> Result<()> {
        self.torque.copy_from_slice(self.applied);
        self.actuation.add_passive_torques(q, qd, self.torque);
        if let Some(contact) = self.contact {
            contact.evaluate(self.model, self.data, q, qd, Some(self.torque))?;
        }
        Ok(())
    }
}

impl SecondOrderDynamics for ArmDynamics<'_> {
    fn dof(&self) -> usize {
        self.model.dof()
    }

    fn acceleration(&mut self, q: &[f64], qd: &[f64], qdd: &mut [f64]) -> Result<()> {
        self.total_torque(q, qd)?;
        let a = forward_dynamics(self.model, self.data, q, qd, self.torque)?;
        qdd.copy_from_slice(a.as_slice());
        Ok(())
    }

    fn as_mechanical(&mut self) -> Option<&mut dyn MechanicalSystem> {
        Some(self)
    }
}

/// A(q) by CRBA and its sparse LᵀDL factor, ∂T/∂q by osc-core's O(n) recursion, g(q) by the
/// composite-COM pass: the pieces of the symplectic step.
impl MechanicalSystem for ArmDynamics<'_> {
    fn set_configuration(&mut self, q: &[f64]) -> Result<()> {
        let configuration = &mut *self.configuration;
        if configuration.factored && configuration.q == q {
            // A(q) is factored already; the joint transforms (used by ∂T/∂q) are refreshed.
            forward_kinematics(self.model, self.data, q)?;
            return Ok(());
        }
        configuration.factored = false;
        configuration.q.copy_from_slice(q);
        mass_matrix(self.model, self.data, q)?;
        ltdl_factor(self.model, self.data)?;
        configuration.factored = true;
        Ok(())
    }

    fn apply_mass_matrix(&self, v: &[f64], out: &mut [f64]) -> Result<()> {
        Ok(mass_matrix_product(self.model, self.data, v, out)?)
    }

    fn solve_mass_matrix(&self, x: &mut [f64]) -> Result<()> {
        Ok(ltdl_solve(self.model, self.data, x)?)
    }

    fn kinetic_energy_gradient(&mut self, qd: &[f64], out: &mut [f64]) -> Result<()> {
        // `set_configuration` left the joint transforms of the kinematic state at q (CRBA or FK)
        // and nothing since moves them (the contact's Jacobian is at q, g uses scratch): they
        // are not recomputed for each iteration.
        let gradient = kinetic_energy_gradient_from_kinematics(self.model, self.data, qd)?;
        out.copy_from_slice(gradient.as_slice());
        Ok(())
    }

    fn applied_forces(&mut self, qd: &[f64], out: &mut [f64]) -> Result<()> {
        // `total_torque` borrows the whole system: lend it the configuration (no allocation).
        let q = std::mem::take(&mut self.configuration.q);
        let torque = self.total_torque(&q, qd);
        self.configuration.q = q;
        torque?;
        let g = gravity_torques(self.model, self.data, &self.configuration.q)?;
        for ((o, t), gi) in out.iter_mut().zip(self.torque.iter()).zip(g.iter()) {
            *o = t - gi;
        }
        Ok(())
    }
}

impl Simulator {
    /// A simulator of `model` at rest at q = 0, t = 0, zero command, with
    /// [`Actuation::from_model`] (saturation, friction and stops as in the model), ideal
    /// encoders, no contact and no force/torque sensor.
    ///
    /// Note that q = 0 may lie outside a joint's limits (e.g. the Panda's joint 4): set a state
    /// inside them, or switch the stops off.
    pub fn new(model: Model, config: SimulatorConfig) -> Result<Self> {
        let schedule = config.schedule()?;
        let n = model.dof();
        let actuation = Actuation::from_model(&model);
        actuation.validate(n)?;
        let data = model.create_data();
        let mut sim = Self {
            data,
            config,
            schedule,
            actuation,
            contact: None,
            force_torque: None,
            encoders: Encoders::new(EncoderModel::ideal())?,
            state: State::zeros(n),
            start_time: 0.0,
            step_count: 0,
            command: vec![0.0; n],
            applied: vec![0.0; n],
            stage_torque: vec![0.0; n],
            backup_q: vec![0.0; n],
            backup_qd: vec![0.0; n],
            workspace: IntegratorWorkspace::new(n),
            contact_state: ContactState::default(),
            readings: SensorReadings::zeros(n),
            configuration: MechanicalConfiguration {
                q: vec![0.0; n],
                factored: false,
            },
            model,
        };
        sim.refresh_observations()?;
        Ok(sim)
    }

    /// The model.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The configuration.
    pub fn config(&self) -> &SimulatorConfig {
        &self.config
    }

    /// The servo schedule of [`Self::run`].
    pub fn schedule(&self) -> &ServoSchedule {
        &self.schedule
    }

    /// The fixed step h.
    pub fn step_size(&self) -> f64 {
        self.config.step
    }

    /// The integrator.
    pub fn integrator(&self) -> Integrator {
        self.config.integrator
    }

    /// Changes the integrator (the state is kept).
    pub fn set_integrator(&mut self, integrator: Integrator) {
        self.config.integrator = integrator;
    }

    /// Changes the servo timing of [`Self::run`] (validated against the step).
    pub fn set_servo_rates(
        &mut self,
        servo_period: Option<f64>,
        refresh_period: Option<f64>,
    ) -> Result<()> {
        let config = SimulatorConfig {
            servo_period,
            refresh_period,
            ..self.config
        };
        self.schedule = config.schedule()?;
        self.config = config;
        Ok(())
    }

    /// Changes the progress indicator of [`Self::run`].
    pub fn set_progress(&mut self, progress: ProgressMode) {
        self.config.progress = progress;
    }

    /// The actuation model.
    pub fn actuation(&self) -> &Actuation {
        &self.actuation
    }

    /// Replaces the actuation model (validated). The held command is re-saturated.
    pub fn set_actuation(&mut self, actuation: Actuation) -> Result<()> {
        actuation.validate(self.model.dof())?;
        self.actuation = actuation;
        self.actuation.saturate(&self.command, &mut self.applied);
        Ok(())
    }

    /// The contact, if any.
    pub fn contact(&self) -> Option<&PlaneContact> {
        self.contact.as_ref()
    }

    /// Sets or removes the plane contact. The contact must have been built for this model.
    pub fn set_contact(&mut self, contact: Option<PlaneContact>) -> Result<()> {
        if let Some(c) = &contact {
            self.model.frame(c.frame())?;
        }
        let previous = std::mem::replace(&mut self.contact, contact);
        if let Err(e) = self.refresh_observations() {
            self.contact = previous;
            self.refresh_observations()?;
            return Err(e);
        }
        Ok(())
    }

    /// The contact at the current state (inactive without a contact model).
    pub fn contact_state(&self) -> &ContactState {
        &self.contact_state
    }

    /// The force/torque sensor, if any.
    pub fn force_torque_sensor(&self) -> Option<&ForceTorqueSensor> {
        self.force_torque.as_ref()
    }

    /// Sets or removes the force/torque sensor; its filter starts in steady state at the current
    /// contact.
    pub fn set_force_torque_sensor(&mut self, sensor: Option<ForceTorqueSensor>) -> Result<()> {
        if let Some(s) = &sensor {
            self.model.frame(s.frame())?;
        }
        self.force_torque = sensor;
        self.refresh_observations()
    }

    /// Replaces the encoder model (the noise source is re-seeded from `model.seed`).
    pub fn set_encoders(&mut self, model: EncoderModel) -> Result<()> {
        self.encoders = Encoders::new(model)?;
        Ok(())
    }

    /// The encoders.
    pub fn encoders(&self) -> &Encoders {
        &self.encoders
    }

    /// The current state.
    pub fn state(&self) -> &State {
        &self.state
    }

    /// Current simulated time.
    pub fn time(&self) -> f64 {
        self.state.t
    }

    /// Sets the state (time t, positions q, velocities q̇); the step count restarts at t. The
    /// contact and the force/torque sensor are re-evaluated (the sensor in steady state).
    pub fn set_state(&mut self, t: f64, q: &[f64], qd: &[f64]) -> Result<()> {
        let n = self.model.dof();
        check_vector("t", &[t], 1)?;
        check_vector("q", q, n)?;
        check_vector("qd", qd, n)?;
        self.state.t = t;
        self.state.q.copy_from_slice(q);
        self.state.qd.copy_from_slice(qd);
        self.start_time = t;
        self.step_count = 0;
        self.refresh_observations()
    }

    /// Steps taken since the last [`Self::set_state`].
    pub fn step_count(&self) -> u64 {
        self.step_count
    }

    /// The held motor command (before saturation).
    pub fn command(&self) -> &[f64] {
        &self.command
    }

    /// The motor torque applied over the next step (after saturation).
    pub fn applied_torque(&self) -> &[f64] {
        &self.applied
    }

    /// The total joint torque Γ of the last evaluation of the right-hand side (motor, friction,
    /// stops and contact), i.e. of the last RK4 stage of the last step.
    pub fn last_stage_torque(&self) -> &[f64] {
        &self.stage_torque
    }

    /// Sets the motor command, held until the next call (zero-order hold); saturated per the
    /// actuation model. No allocation.
    pub fn set_command(&mut self, torque: &[f64]) -> Result<()> {
        check_vector("torque", torque, self.model.dof())?;
        self.command.copy_from_slice(torque);
        self.actuation.saturate(&self.command, &mut self.applied);
        Ok(())
    }

    /// Advances the state by one step h with the held command (module docs). On error the
    /// state is left as it was.
    pub fn step(&mut self) -> Result<()> {
        let h = self.config.step;
        let n = self.model.dof();
        self.backup_q.copy_from_slice(self.state.q.as_slice());
        self.backup_qd.copy_from_slice(self.state.qd.as_slice());
        let mut dynamics = ArmDynamics {
            model: &self.model,
            data: &mut self.data,
            actuation: &self.actuation,
            contact: self.contact.as_ref(),
            applied: &self.applied,
            torque: &mut self.stage_torque,
            configuration: &mut self.configuration,
        };
        let result = self.workspace.step(
            self.config.integrator,
            &mut dynamics,
            self.state.q.as_mut_slice(),
            self.state.qd.as_mut_slice(),
            h,
        );
        if let Err(e) = result {
            self.restore();
            // A non-finite stage value rejected by the ABA is a diverging integration.
            return Err(match e {
                SimError::Core(OscError::NonFinite { argument, index }) => SimError::Diverged {
                    time: self.state.t,
                    quantity: argument,
                    joint: index,
                },
                other => other,
            });
        }
        for i in 0..n {
            let quantity = if !self.state.q[i].is_finite() {
                "q"
            } else if !self.state.qd[i].is_finite() {
                "qd"
            } else {
                continue;
            };
            let time = self.state.t;
            self.restore();
            return Err(SimError::Diverged {
                time,
                quantity,
                joint: i,
            });
        }
        self.step_count += 1;
        self.state.t = self.start_time + self.step_count as f64 * h;
        if let Some(ft) = &mut self.force_torque {
            ft.advance(h);
        }
        self.update_contact_and_sensor()
    }

    fn restore(&mut self) {
        self.state.q.copy_from_slice(&self.backup_q);
        self.state.qd.copy_from_slice(&self.backup_qd);
    }

    /// Recomputes the contact state and the sensor input at the current state.
    fn update_contact_and_sensor(&mut self) -> Result<()> {
        let (q, qd) = (self.state.q.as_slice(), self.state.qd.as_slice());
        self.contact_state = match &self.contact {
            Some(c) => c.evaluate(&self.model, &mut self.data, q, qd, None)?,
            None => ContactState::default(),
        };
        if let Some(ft) = &mut self.force_torque {
            ft.update_input(&self.model, &mut self.data, q, &self.contact_state)?;
        }
        Ok(())
    }

    /// Contact and sensor at the current state, the sensor settled (steady state).
    fn refresh_observations(&mut self) -> Result<()> {
        self.update_contact_and_sensor()?;
        if let Some(ft) = &mut self.force_torque {
            ft.settle();
        }
        Ok(())
    }

    /// Samples the encoders and the force/torque sensor at the current state (new noise at
    /// every call). No allocation.
    pub fn measure(&mut self) -> &SensorReadings {
        let r = &mut self.readings;
        r.time = self.state.t;
        self.encoders.measure(
            self.state.q.as_slice(),
            self.state.qd.as_slice(),
            r.q.as_mut_slice(),
            r.qd.as_mut_slice(),
        );
        r.force_torque = self.force_torque.as_mut().map(|ft| ft.read());
        &self.readings
    }

    /// The last readings of [`Self::measure`].
    pub fn readings(&self) -> &SensorReadings {
        &self.readings
    }

    /// Position of the origin of model frame `frame` (base frame) at the current state.
    pub fn frame_position(&mut self, frame: FrameId) -> Result<Vector3<f64>> {
        Ok(frame_pose(&self.model, &mut self.data, self.state.q.as_slice(), frame)?.translation)
    }

    /// Kinetic energy T = ½ q̇ᵀ A q̇ (eq. 3.5, rotor inertia included) at the current state.
    pub fn kinetic_energy(&mut self) -> Result<f64> {
        Ok(kinetic_energy(
            &self.model,
            &mut self.data,
            self.state.q.as_slice(),
            self.state.qd.as_slice(),
        )?)
    }

    /// Potential energy U(q) of gravity (eq. 3.21) at the current state.
    pub fn potential_energy(&mut self) -> Result<f64> {
        Ok(potential_energy(
            &self.model,
            &mut self.data,
            self.state.q.as_slice(),
        )?)
    }

    /// T + U at the current state (the stops' and the contact's spring energies not included).
    pub fn mechanical_energy(&mut self) -> Result<f64> {
        Ok(self.kinetic_energy()? + self.potential_energy()?)
    }

    /// Advances by `steps` steps with the held command.
    pub fn step_n(&mut self, steps: u64) -> Result<()> {
        for _ in 0..steps {
            self.step()?;
        }
        Ok(())
    }

    /// Runs for `duration` (rounded to whole steps) with `control` in the loop at the
    /// configured rates, recording into `recorder` when given ([`crate::servo::run`]).
    pub fn run<C, S>(
        &mut self,
        duration: f64,
        control: &mut ControlLoop<C, S>,
        recorder: Option<&mut Recorder>,
    ) -> Result<RunSummary>
    where
        C: osc_core::Controller,
        S: ReferenceSource<C::Reference>,
    {
        let schedule = self.schedule;
        let progress = self.config.progress;
        crate::servo::run(self, &schedule, progress, duration, control, recorder)
    }
}

impl Plant for Simulator {
    fn dof(&self) -> usize {
        self.model.dof()
    }

    fn time(&self) -> f64 {
        self.state.t
    }

    fn step_size(&self) -> f64 {
        self.config.step
    }

    fn positions(&self) -> &[f64] {
        self.state.q.as_slice()
    }

    fn velocities(&self) -> &[f64] {
        self.state.qd.as_slice()
    }

    fn set_command(&mut self, torque: &[f64]) -> Result<()> {
        Simulator::set_command(self, torque)
    }

    fn applied_torque(&self) -> &[f64] {
        &self.applied
    }

    fn step(&mut self) -> Result<()> {
        Simulator::step(self)
    }

    fn measure(&mut self) -> Result<&SensorReadings> {
        Ok(Simulator::measure(self))
    }

    fn frame_position(&mut self, frame: FrameId) -> Result<Vector3<f64>> {
        Simulator::frame_position(self, frame)
    }

    fn contact_force(&self) -> Vector3<f64> {
        self.contact_state.force
    }
}
