//! [`RapierPlant`]: an `osc_core::Model` simulated by rapier's reduced-coordinate multibody.
//!
//! Set-up (`../shared/notes/crates.md` §2, "GOTCHA"s):
//! * gravity: rapier's default (0, −9.81, 0) (Y up) is replaced by the model's gravity;
//! * rapier moves a body's builder mass properties into its local mass properties only when a
//!   step handles user changes; they are recomputed right after insertion, so that the first
//!   forward kinematics (COM offsets in the link Jacobians) and M(q) read before stepping are
//!   right;
//! * the multibody's root starts as a 6-dof free joint; it is collapsed onto the fixed base
//!   (`forward_kinematics(bodies, true)`) before any joint coordinate is written (GOTCHA 1);
//! * rapier's default joint damping (0.1 N·m·s/rad on every angular dof) is zeroed (GOTCHA 2),
//!   or replaced by the model's viscous coefficient `Joint::damping` if asked for;
//! * rotor inertia: `Joint::armature` goes to rapier's per-dof armature, which rapier adds to
//!   the diagonal of its joint-space mass matrix exactly as osc-core's CRBA adds it to A_ii;
//! * every link has `can_sleep(false)` and no collider: no contact and no mass other than the
//!   model's (see [`RapierPlant::add_ground_plane`], [`RapierPlant::add_tool_ball`]);
//! * contact forces are read back after every step from rapier's contact impulses on the tool
//!   colliders ([`super::contact_forces`]: [`RapierPlant::contact_state`], F_contact of
//!   eq. 4.49) and feed the optional wrist force/torque sensor
//!   ([`RapierPlant::set_force_torque_sensor`]);
//! * the state is read from the multibody: q from the joint coordinates, q̇ from the
//!   generalized velocities, never from the rigid bodies' velocities, which lag one substep
//!   (GOTCHA 3).
//!
//! Each step applies Γ = sat(Γ_cmd) + Γ_friction(q̇) + Γ_stop(q, q̇) (the simulator core's
//! [`Actuation`], ideal by default, so that Γ = Γ_cmd), with the passive terms evaluated at the
//! state at the start of each torque refresh ([`TorqueRefresh`]), as equal and opposite wrenches
//! ([`super::joint_torques`]).
//!
//! rapier's integrator is first order: each substep of length h = dt / substeps assembles
//! M(q), solves v ← v + h M̃⁻¹ f (M̃ with a linearised, semi-implicit gyroscopic/Coriolis term)
//! and then q ← q + h v (semi-implicit Euler). Its error against an exact solution is O(h), and
//! only h matters.

use nalgebra::{DMatrix, Vector3};
use osc_core::kinematics::point_jacobian;
use osc_core::spatial::Transform;
use osc_core::{Data, FrameId, Model, OscError};
use rapier3d_f64::prelude::{Multibody, PhysicsWorld, RigidBodyHandle};

use super::builder::{BuildOptions, MultibodyLayout, insert_model, missing, prepare_multibody};
use super::contact_forces::{ContactReadback, ToolCollider};
use super::conversions::{transform_from_rapier, vector_to_rapier};
use super::joint_torques::JointWrenches;
use super::multibody_state::{read_joint_state, write_joint_state};
use crate::actuation::Actuation;
use crate::contact::ContactState;
use crate::error::{Result, SimError, check_positive, check_vector};
use crate::sensors::{EncoderModel, Encoders, ForceTorqueSensor, SensorReadings};

/// How often the joint torques are converted into body wrenches.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TorqueRefresh {
    /// One rapier step per plant step, split into `substeps` internal substeps
    /// (`IntegrationParameters::num_solver_iterations`). The world-frame wrenches (and the
    /// passive torques) are computed once, at the start of the step, and held over its
    /// substeps: a revolute joint then receives Γⱼ cos δ, δ the rotation of its parent within
    /// the step (an O(dt²) effect), a prismatic pair drifts apart by O(dt · v). Collision
    /// detection runs once per step.
    #[default]
    PerStep,
    /// `substeps` rapier steps of length dt / substeps (one internal substep each) per plant
    /// step, with the wrenches recomputed before each: the joint torques are exactly held (a
    /// zero-order hold in joint space), friction and stops are refreshed every substep, and
    /// collision detection runs every substep, at the cost of rapier's per-step overhead.
    PerSubstep,
}

/// Options of a [`RapierPlant`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RapierOptions {
    /// Step dt of the plant (s), > 0.
    pub dt: f64,
    /// Substeps per step (≥ 1); rapier's integration step is h = dt / substeps.
    pub substeps: usize,
    /// When torques are turned into body wrenches.
    pub torque_refresh: TorqueRefresh,
    /// Use the model's `Joint::damping` as rapier's implicit joint damping (default `false`:
    /// zero damping; viscous friction belongs to the [`Actuation`] model, explicit, like the
    /// ABA simulator's).
    pub model_damping: bool,
    /// Build options (rapier joint limits).
    pub build: BuildOptions,
}

impl RapierOptions {
    /// `dt` and `substeps` with the defaults for everything else.
    pub fn new(dt: f64, substeps: usize) -> Self {
        Self {
            dt,
            substeps,
            torque_refresh: TorqueRefresh::default(),
            model_damping: false,
            build: BuildOptions::default(),
        }
    }
}

/// rapier's step length and internal substeps for `options` ([`TorqueRefresh`]): one rapier
/// step of dt with `substeps` internal substeps, or one rapier step of dt / substeps with one.
pub(crate) fn configure_steps(world: &mut PhysicsWorld, options: &RapierOptions) {
    match options.torque_refresh {
        TorqueRefresh::PerStep => {
            world.integration_parameters.dt = options.dt;
            world.integration_parameters.num_solver_iterations = options.substeps;
        }
        TorqueRefresh::PerSubstep => {
            world.integration_parameters.dt = options.dt / options.substeps as f64;
            world.integration_parameters.num_solver_iterations = 1;
        }
    }
}

/// Checks `dt` (positive, finite) and `substeps` (≥ 1).
pub(crate) fn check_options(options: &RapierOptions) -> Result<()> {
    check_positive("dt", options.dt)?;
    if options.substeps == 0 {
        return Err(SimError::InvalidParameter {
            name: "substeps",
            reason: "must be at least 1".into(),
        });
    }
    Ok(())
}

/// An osc [`Model`] built as a rapier multibody with a fixed root, stepped with joint torques.
pub struct RapierPlant {
    pub(super) model: Model,
    pub(super) options: RapierOptions,
    pub(super) world: PhysicsWorld,
    pub(super) layout: MultibodyLayout,
    wrenches: JointWrenches,
    pub(super) actuation: Actuation,
    pub(super) encoders: Encoders,
    pub(super) readings: SensorReadings,
    /// Held motor command and its saturated version.
    pub(super) command: Vec<f64>,
    pub(super) applied: Vec<f64>,
    /// Γ of the last torque refresh (applied + friction + stops).
    total: Vec<f64>,
    /// Scratch of length n for `apply_displacements`.
    displacement: Vec<f64>,
    pub(super) q: Vec<f64>,
    pub(super) qd: Vec<f64>,
    backup_q: Vec<f64>,
    backup_qd: Vec<f64>,
    start_time: f64,
    step_count: u64,
    /// The tool colliders ([`RapierPlant::add_tool_ball`]) whose contacts are read back.
    pub(super) tools: Vec<ToolCollider>,
    /// Contact impulses of the current step and the resulting contact state.
    pub(super) contact: ContactReadback,
    /// The wrist force/torque sensor, if any.
    pub(super) force_torque: Option<ForceTorqueSensor>,
    /// osc-core workspace (tool-point Jacobian, sensor pose), allocated once.
    pub(super) data: Data,
}

impl RapierPlant {
    /// The contact of the tool colliders during the last step (module docs of
    /// [`super::contact_forces`]): `force` is F_contact of eq. 4.49, the mean force of the tool
    /// on the environment over the step, base frame. Inactive before the first step and after
    /// [`RapierPlant::set_state`].
    pub fn contact_state(&self) -> &ContactState {
        self.contact.state()
    }

    /// The tool colliders whose contacts are read back, in the order they were added.
    pub fn tool_colliders(&self) -> &[ToolCollider] {
        &self.tools
    }

    /// The force/torque sensor, if any.
    pub fn force_torque_sensor(&self) -> Option<&ForceTorqueSensor> {
        self.force_torque.as_ref()
    }

    /// Sets or removes the wrist force/torque sensor, fed with [`RapierPlant::contact_state`]
    /// after every step; its filter starts in steady state at the current contact state.
    /// [`RapierPlant::measure`] then reports `force_torque: Some(..)`. Error: a sensor frame
    /// that does not exist in this plant's model.
    pub fn set_force_torque_sensor(&mut self, sensor: Option<ForceTorqueSensor>) -> Result<()> {
        if let Some(s) = &sensor {
            self.model.frame(s.frame())?;
        }
        self.force_torque = sensor;
        self.settle_force_torque_sensor()
    }

    /// Turns the contact sums of the completed plant step into the contact state (the contact
    /// point's velocity from its body's point Jacobian) and updates the force/torque sensor
    /// (input from the new state, then the lag advanced by dt).
    fn finish_contact_readback(&mut self) -> Result<()> {
        let dt = self.options.dt;
        let mut velocity = Vector3::zeros();
        if let Some((body, point)) = self.contact.contact_point() {
            let pose = self.body_pose(body).ok_or_else(|| missing("rigid body"))?;
            let in_body = pose.inverse_transform_point(&point);
            let jac = point_jacobian(&self.model, &mut self.data, &self.q, Some(body), &in_body)?;
            for (c, &w) in self.qd.iter().enumerate() {
                velocity += jac.fixed_view::<3, 1>(0, c) * w;
            }
        }
        self.contact.finish(dt, velocity);
        if let Some(ft) = &mut self.force_torque {
            ft.update_input(&self.model, &mut self.data, &self.q, self.contact.state())?;
            ft.advance(dt);
        }
        Ok(())
    }

    /// Forgets the contact (inactive state, zero sums) and settles the sensor at it: after the
    /// state was set by hand, the contact force is unknown until the next step.
    fn reset_contact_readback(&mut self) -> Result<()> {
        self.contact = ContactReadback::default();
        self.settle_force_torque_sensor()
    }

    /// The force/torque sensor's input from the current contact state, its filter settled there.
    fn settle_force_torque_sensor(&mut self) -> Result<()> {
        if let Some(ft) = &mut self.force_torque {
            ft.update_input(&self.model, &mut self.data, &self.q, self.contact.state())?;
            ft.settle();
        }
        Ok(())
    }
}

impl std::fmt::Debug for RapierPlant {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RapierPlant")
            .field("model", &self.model.name())
            .field("options", &self.options)
            .field("time", &self.time())
            .field("q", &self.q)
            .field("qd", &self.qd)
            .finish_non_exhaustive()
    }
}

/// The plant's multibody (the layout's handles were returned by this world and are never
/// removed).
pub(crate) fn multibody_of<'w>(
    world: &'w PhysicsWorld,
    layout: &MultibodyLayout,
) -> Result<&'w Multibody> {
    world
        .multibody_joints
        .get(layout.joints[0])
        .map(|(mb, _)| mb)
        .ok_or_else(|| missing("multibody"))
}

impl RapierPlant {
    /// Builds `model` in a new rapier world, stepped by `dt` in `substeps` substeps, at rest at
    /// q = 0, t = 0, with ideal actuation and encoders. Errors: `dt` not positive and finite,
    /// `substeps` = 0, a model without joints.
    pub fn new(model: &Model, dt: f64, substeps: usize) -> Result<Self> {
        Self::with_options(model, RapierOptions::new(dt, substeps))
    }

    /// Builds `model` with explicit [`RapierOptions`].
    pub fn with_options(model: &Model, options: RapierOptions) -> Result<Self> {
        check_options(&options)?;
        let n = model.dof();
        let mut world = PhysicsWorld::new();
        world.gravity = vector_to_rapier(&model.gravity_acceleration());
        configure_steps(&mut world, &options);
        let mut layout = insert_model(model, &mut world, &options.build)?;
        prepare_multibody(
            model,
            &mut world,
            &mut layout,
            &Transform::identity(),
            options.model_damping,
        )?;
        let mut plant = Self {
            model: model.clone(),
            options,
            world,
            wrenches: JointWrenches::new(n),
            actuation: Actuation::ideal(model),
            encoders: Encoders::new(EncoderModel::ideal())?,
            readings: SensorReadings::zeros(n),
            command: vec![0.0; n],
            applied: vec![0.0; n],
            total: vec![0.0; n],
            displacement: vec![0.0; n],
            q: vec![0.0; n],
            qd: vec![0.0; n],
            backup_q: vec![0.0; n],
            backup_qd: vec![0.0; n],
            start_time: 0.0,
            step_count: 0,
            layout,
            tools: Vec::new(),
            contact: ContactReadback::default(),
            force_torque: None,
            data: Data::new(model),
        };
        let zeros = vec![0.0; n];
        plant.set_state(&zeros, &zeros)?;
        Ok(plant)
    }

    /// The simulated model.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The options the plant was built with.
    pub fn options(&self) -> &RapierOptions {
        &self.options
    }

    /// Step length dt (s).
    pub fn dt(&self) -> f64 {
        self.options.dt
    }

    /// Simulated time t = t₀ + s dt (s steps since the last [`RapierPlant::set_time`] or
    /// [`RapierPlant::set_state`], which restarts the count at the current t).
    pub fn time(&self) -> f64 {
        self.start_time + self.step_count as f64 * self.options.dt
    }

    /// Sets the simulated time (the state is left unchanged).
    pub fn set_time(&mut self, time: f64) -> Result<()> {
        check_vector("time", &[time], 1)?;
        self.start_time = time;
        self.step_count = 0;
        Ok(())
    }

    /// The actuation model (ideal by default).
    pub fn actuation(&self) -> &Actuation {
        &self.actuation
    }

    /// Replaces the actuation model (saturation, friction, stops), validated for this model.
    pub fn set_actuation(&mut self, actuation: Actuation) -> Result<()> {
        actuation.validate(self.model.dof())?;
        self.actuation = actuation;
        self.actuation.saturate(&self.command, &mut self.applied);
        Ok(())
    }

    /// Replaces the encoder model (ideal by default); the noise source restarts at its seed.
    pub fn set_encoders(&mut self, model: EncoderModel) -> Result<()> {
        self.encoders = Encoders::new(model)?;
        Ok(())
    }

    /// Joint positions q, in osc's order and sign convention.
    pub fn q(&self) -> &[f64] {
        &self.q
    }

    /// Joint velocities q̇ (rapier's generalized velocities, reordered to osc's q order).
    pub fn qd(&self) -> &[f64] {
        &self.qd
    }

    /// The state (q, q̇).
    pub fn state(&self) -> (&[f64], &[f64]) {
        (&self.q, &self.qd)
    }

    /// Sets the state (q, q̇), keeping the time: joint coordinates and generalized velocities
    /// of the multibody, then the link poses (forward kinematics), the rigid bodies' poses and
    /// world mass properties, and their velocities (COM Jacobian × q̇, so that collision
    /// prediction sees consistent body velocities). The step count restarts at the current t.
    pub fn set_state(&mut self, q: &[f64], qd: &[f64]) -> Result<()> {
        let n = self.model.dof();
        check_vector("q", q, n)?;
        check_vector("qd", qd, n)?;
        self.start_time = self.time();
        self.step_count = 0;
        self.write_state(q, qd)?;
        self.reset_contact_readback()
    }

    fn write_state(&mut self, q: &[f64], qd: &[f64]) -> Result<()> {
        let PhysicsWorld {
            bodies,
            multibody_joints,
            ..
        } = &mut self.world;
        let (mb, _) = multibody_joints
            .get_mut(self.layout.joints[0])
            .ok_or_else(|| missing("multibody"))?;
        write_joint_state(mb, bodies, &self.layout, q, qd, &mut self.displacement)?;
        self.read_state()
    }

    /// Sets the motor command Γ_cmd, held until the next call (zero-order hold) and saturated
    /// per the actuation model.
    pub fn set_command(&mut self, torque: &[f64]) -> Result<()> {
        check_vector("torque", torque, self.model.dof())?;
        self.command.copy_from_slice(torque);
        self.actuation.saturate(&self.command, &mut self.applied);
        Ok(())
    }

    /// Sets the command to `tau` and advances by dt: [`RapierPlant::set_command`] followed by
    /// [`RapierPlant::step_held`]. With the default ideal actuation the joints receive exactly
    /// `tau`, held over the step.
    pub fn step(&mut self, tau: &[f64]) -> Result<()> {
        self.set_command(tau)?;
        self.step_held()
    }

    /// Advances the state by dt with the held command, gravity and, if colliders were added,
    /// contact; afterwards the contact state and the force/torque sensor are updated from the
    /// step's contact impulses ([`super::contact_forces`]). The joint torques are applied as
    /// equal and opposite wrenches on each joint's two bodies, replacing the previous ones
    /// ([`super::joint_torques`]). If the state becomes non-finite, it is restored (the contact
    /// state reset) and [`SimError::Diverged`] returned.
    pub fn step_held(&mut self) -> Result<()> {
        self.backup_q.copy_from_slice(&self.q);
        self.backup_qd.copy_from_slice(&self.qd);
        let passes = match self.options.torque_refresh {
            TorqueRefresh::PerStep => 1,
            TorqueRefresh::PerSubstep => self.options.substeps,
        };
        self.contact.begin_step();
        for pass in 0..passes {
            if pass > 0 {
                self.read_state()?;
            }
            self.total.copy_from_slice(&self.applied);
            self.actuation
                .add_passive_torques(&self.q, &self.qd, &mut self.total);
            let mb = multibody_of(&self.world, &self.layout)?;
            self.wrenches
                .compute(&self.model, &self.layout, mb, &self.total);
            self.wrenches.apply(&self.layout, &mut self.world.bodies);
            self.world.step();
            self.contact.accumulate(&self.world, &self.tools);
        }
        self.read_state()?;
        let bad = (0..self.model.dof()).find_map(|i| {
            if !self.q[i].is_finite() {
                Some(("q", i))
            } else if !self.qd[i].is_finite() {
                Some(("qd", i))
            } else {
                None
            }
        });
        if let Some((quantity, joint)) = bad {
            let time = self.time();
            let (q, qd) = (self.backup_q.clone(), self.backup_qd.clone());
            self.write_state(&q, &qd)?;
            self.reset_contact_readback()?;
            return Err(SimError::Diverged {
                time,
                quantity,
                joint,
            });
        }
        self.step_count += 1;
        self.finish_contact_readback()
    }

    /// The held motor command (before saturation).
    pub fn command(&self) -> &[f64] {
        &self.command
    }

    /// The motor torque applied over the next step (the command after saturation).
    pub fn applied_torque(&self) -> &[f64] {
        &self.applied
    }

    /// The total joint torque Γ of the last torque refresh (motor after saturation, friction
    /// and stops).
    pub fn last_total_torque(&self) -> &[f64] {
        &self.total
    }

    /// Samples the encoders and, if set ([`RapierPlant::set_force_torque_sensor`]), the
    /// force/torque sensor at the current state (new noise at every call). No allocation.
    pub fn measure(&mut self) -> &SensorReadings {
        self.readings.time = self.time();
        self.encoders.measure(
            &self.q,
            &self.qd,
            self.readings.q.as_mut_slice(),
            self.readings.qd.as_mut_slice(),
        );
        self.readings.force_torque = self.force_torque.as_mut().map(|ft| ft.read());
        &self.readings
    }

    /// Copies q and q̇ out of the multibody.
    fn read_state(&mut self) -> Result<()> {
        let mb = multibody_of(&self.world, &self.layout)?;
        read_joint_state(mb, &self.layout, &mut self.q, &mut self.qd)
    }

    /// Pose of body i in the base frame, as rapier's rigid body holds it (the osc body frame,
    /// see [`super::builder`]). `None` if i ≥ n.
    pub fn body_pose(&self, i: usize) -> Option<Transform> {
        let handle = self.layout.bodies.get(i)?;
        self.world
            .bodies
            .get(*handle)
            .map(|rb| transform_from_rapier(rb.position()))
    }

    /// Pose of body i as the multibody's link holds it (after the last forward kinematics).
    pub fn link_pose(&self, i: usize) -> Option<Transform> {
        let id = self.layout.link_ids.get(i)?;
        multibody_of(&self.world, &self.layout)
            .ok()?
            .link(*id)
            .map(|link| transform_from_rapier(link.local_to_world()))
    }

    /// Pose of model frame `frame` in the base frame from rapier's body poses (the frame's
    /// placement on its body, eq. 1.12–1.13).
    pub fn frame_pose(&self, frame: FrameId) -> Result<Transform> {
        let f = self.model.frame(frame)?;
        Ok(match f.body {
            Some(b) => self.body_pose(b).ok_or_else(|| missing("rigid body"))? * f.placement,
            None => f.placement,
        })
    }

    /// Position of the origin of model frame `frame` in the base frame.
    pub fn frame_position(&self, frame: FrameId) -> Result<Vector3<f64>> {
        Ok(self.frame_pose(frame)?.translation)
    }

    /// rapier's joint-space inverse mass matrix M⁻¹(q) at the current q, armature included, in
    /// osc's q order: the LU factor of M = Σ Jᵢᵀ Mᵢ Jᵢ + armature that rapier assembles
    /// (`Multibody::dof_inverse_inertia` re-assembles it at dt = 0, i.e. without the implicit
    /// damping term), applied to the identity. Allocates; for tests and diagnostics.
    pub fn inverse_mass_matrix(&mut self) -> Result<DMatrix<f64>> {
        let n = self.model.dof();
        let PhysicsWorld {
            bodies,
            multibody_joints,
            ..
        } = &mut self.world;
        let (mb, _) = multibody_joints
            .get_mut(self.layout.joints[0])
            .ok_or_else(|| missing("multibody"))?;
        mb.forward_kinematics(bodies, false);
        mb.update_rigid_bodies(bodies, true);
        mb.dof_inverse_inertia(bodies);
        let inverse = mb
            .inv_augmented_mass()
            .solve(&DMatrix::identity(n, n))
            .ok_or(OscError::SingularMatrix {
                what: "rapier's joint-space mass matrix",
            })?;
        let dofs = &self.layout.dofs;
        Ok(DMatrix::from_fn(n, n, |i, k| inverse[(dofs[i], dofs[k])]))
    }

    /// rapier's joint-space mass matrix M(q) (armature included), the inverse of
    /// [`RapierPlant::inverse_mass_matrix`]. Allocates; for tests and diagnostics.
    pub fn mass_matrix(&mut self) -> Result<DMatrix<f64>> {
        Ok(self
            .inverse_mass_matrix()?
            .try_inverse()
            .ok_or(OscError::SingularMatrix {
                what: "rapier's joint-space mass matrix",
            })?)
    }

    /// The rapier world (bodies, colliders, narrow phase), e.g. to read contacts.
    pub fn world(&self) -> &PhysicsWorld {
        &self.world
    }

    /// Mutable access to the rapier world, for scenes that add their own objects. Changing the
    /// multibody itself (joints, gravity, integration parameters) breaks the plant's
    /// invariants.
    pub fn world_mut(&mut self) -> &mut PhysicsWorld {
        &mut self.world
    }

    /// The rigid body of osc body i.
    pub fn body_handle(&self, i: usize) -> Option<RigidBodyHandle> {
        self.layout.bodies.get(i).copied()
    }

    /// The fixed base body.
    pub fn base_handle(&self) -> RigidBodyHandle {
        self.layout.base
    }

    /// Where the osc bodies and joints are in the rapier world.
    pub fn layout(&self) -> &MultibodyLayout {
        &self.layout
    }
}
