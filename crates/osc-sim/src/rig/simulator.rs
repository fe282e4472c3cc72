//! [`RigSimulator`]: N arms rigidly holding one free rigid object, integrated on osc-core's
//! joint-space dynamics with the loop-closure constraints (module docs of [`super`]).

use nalgebra::{DVector, Vector6};
use osc_core::OscError;
use osc_core::dynamics::{kinetic_energy, potential_energy};
use osc_core::multi_arm::MultiArmRig;
use osc_core::spatial::Transform;

use super::dynamics::{BaumgarteGains, ConstrainedDynamics, RankLossPolicy};
use super::integrator::{RigStages, StageControl};
use super::projection::ProjectionConfig;
use super::state::RigState;
use crate::error::{Result, SimError, check_positive, check_vector};
use crate::integrator::Integrator;
use crate::simulator::DEFAULT_STEP;

/// Step, integrator, stabilisation and projection of a [`RigSimulator`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigSimulatorConfig {
    /// The fixed step h (s), > 0. Default 1 ms.
    pub step: f64,
    /// [`Integrator::Rk4`] (default) or [`Integrator::SemiImplicitEuler`];
    /// [`Integrator::SymplecticEuler`] is not available for closed chains (an error).
    pub integrator: Integrator,
    /// Baumgarte stabilisation in the constrained accelerations.
    pub baumgarte: BaumgarteGains,
    /// Projection onto the constraint manifold after each step; `None`: Baumgarte alone.
    pub projection: Option<ProjectionConfig>,
    /// What a rank-deficient constraint matrix does.
    pub rank_loss: RankLossPolicy,
}

impl Default for RigSimulatorConfig {
    fn default() -> Self {
        Self {
            step: DEFAULT_STEP,
            integrator: Integrator::Rk4,
            baumgarte: BaumgarteGains::default(),
            projection: Some(ProjectionConfig::default()),
            rank_loss: RankLossPolicy::Error,
        }
    }
}

/// The result of [`RigSimulator::assemble`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Assembly {
    /// Gauss–Newton iterations done.
    pub iterations: usize,
    /// Largest |Φ| component at the assembled state (m, rad).
    pub position_error: f64,
    /// Largest |Φ̇| component at the assembled state (m/s, rad/s).
    pub velocity_error: f64,
}

/// Gauss–Newton iterations of [`RigSimulator::assemble`].
pub const ASSEMBLY_ITERATIONS: usize = 100;

/// Largest joint or object-coordinate change of one assembly iteration (rad, m).
const ASSEMBLY_MAX_STEP: f64 = 0.2;

/// A closed-chain multi-arm simulator (module docs of [`super`]).
///
/// Invariant: after every public method that changes the state or the inputs, the
/// constrained dynamics has been evaluated at the current state with the held torques and
/// external wrench, so [`Self::grasp_wrenches`], [`Self::joint_accelerations`] and
/// [`Self::object_acceleration`] are current.
#[derive(Debug, Clone)]
pub struct RigSimulator {
    rig: MultiArmRig,
    config: RigSimulatorConfig,
    dynamics: ConstrainedDynamics,
    stages: RigStages,
    state: RigState,
    backup: RigState,
    start_time: f64,
    step_count: u64,
    command: DVector<f64>,
    external: Vector6<f64>,
    wrenches: Vec<Vector6<f64>>,
    qdd: DVector<f64>,
    scratch: DVector<f64>,
    evaluated: bool,
    /// Torques of a control law at the stages of a step and at its start
    /// ([`Self::step_with_control`]).
    stage_torque: Vec<f64>,
    law_torque: Vec<f64>,
}

impl RigSimulator {
    /// A simulator of `rig` with zero torques and no external wrench, and no state yet: call
    /// [`Self::assemble`] (or [`Self::set_state`] with a consistent state) before stepping
    /// (until then [`Self::step`] is an error and the reported wrenches and accelerations are
    /// zero).
    pub fn new(rig: MultiArmRig, config: RigSimulatorConfig) -> Result<Self> {
        check_positive("step", config.step)?;
        check_integrator(config.integrator)?;
        if let Some(p) = &config.projection {
            check_positive("projection position tolerance", p.position_tolerance)?;
            check_positive("projection velocity tolerance", p.velocity_tolerance)?;
            if p.max_iterations == 0 {
                return Err(SimError::InvalidParameter {
                    name: "projection max_iterations",
                    reason: "must be ≥ 1".into(),
                });
            }
        }
        let n = rig.dof();
        let dynamics = ConstrainedDynamics::new(&rig, config.baumgarte, config.rank_loss)?;
        let mut sim = Self {
            stages: RigStages::new(n),
            state: RigState::zeros(n),
            backup: RigState::zeros(n),
            start_time: 0.0,
            step_count: 0,
            command: DVector::zeros(n),
            external: Vector6::zeros(),
            wrenches: vec![Vector6::zeros(); rig.arm_count()],
            qdd: DVector::zeros(n),
            scratch: DVector::zeros(6 * rig.arm_count()),
            evaluated: false,
            stage_torque: vec![0.0; n],
            law_torque: vec![0.0; n],
            dynamics,
            config,
            rig,
        };
        sim.evaluated = false;
        Ok(sim)
    }

    /// The rig.
    pub fn rig(&self) -> &MultiArmRig {
        &self.rig
    }

    /// The configuration.
    pub fn config(&self) -> &RigSimulatorConfig {
        &self.config
    }

    /// The fixed step h.
    pub fn step_size(&self) -> f64 {
        self.config.step
    }

    /// Changes the integrator (the state is kept).
    pub fn set_integrator(&mut self, integrator: Integrator) -> Result<()> {
        check_integrator(integrator)?;
        self.config.integrator = integrator;
        Ok(())
    }

    /// The current state.
    pub fn state(&self) -> &RigState {
        &self.state
    }

    /// Current simulated time.
    pub fn time(&self) -> f64 {
        self.state.t
    }

    /// Steps taken since the last [`Self::set_state`] / [`Self::assemble`].
    pub fn step_count(&self) -> u64 {
        self.step_count
    }

    /// Sets the state as given (checked for lengths and finite values, not for consistency
    /// with the constraints: see [`Self::assemble`]); evaluates the dynamics there.
    pub fn set_state(
        &mut self,
        t: f64,
        q: &[f64],
        qd: &[f64],
        object_pose: &Transform,
        object_velocity: &Vector6<f64>,
    ) -> Result<()> {
        let n = self.rig.dof();
        check_vector("t", &[t], 1)?;
        check_vector("q", q, n)?;
        check_vector("qd", qd, n)?;
        check_vector("object_velocity", object_velocity.as_slice(), 6)?;
        check_pose(object_pose)?;
        let previous = self.state.clone();
        self.state.t = t;
        self.state.q.copy_from_slice(q);
        self.state.qd.copy_from_slice(qd);
        self.state.object_pose = *object_pose;
        self.state.object_velocity = *object_velocity;
        if let Err(e) = self.evaluate() {
            self.state = previous;
            let _ = self.evaluate();
            return Err(e);
        }
        self.start_time = t;
        self.step_count = 0;
        Ok(())
    }

    /// Assembles a consistent state from an approximate one: Gauss–Newton in the metric of M
    /// on Φ(q, world_T_O) = 0 from (q, `object_pose`) (`None`: the pose that closes arm 0's
    /// loop), steps limited to 0.2 rad / 0.2 m, until |Φ| ≤ 1e-13 (m, rad); then the
    /// velocities (q̇, ν) are projected M-orthogonally onto the constraints. Sets the state
    /// (time t) and returns what was reached.
    ///
    /// Errors: [`SimError::NotConverged`] after [`ASSEMBLY_ITERATIONS`] (the approximate
    /// state is too far from any closed configuration); the errors of [`Self::set_state`].
    pub fn assemble(
        &mut self,
        t: f64,
        q: &[f64],
        qd: &[f64],
        object_pose: Option<&Transform>,
        object_velocity: &Vector6<f64>,
    ) -> Result<Assembly> {
        let result = self.assemble_inner(t, q, qd, object_pose, object_velocity);
        if result.is_err() {
            // The dynamics workspace may hold an intermediate state: back to the current one.
            let _ = self.evaluate();
        }
        result
    }

    fn assemble_inner(
        &mut self,
        t: f64,
        q: &[f64],
        qd: &[f64],
        object_pose: Option<&Transform>,
        object_velocity: &Vector6<f64>,
    ) -> Result<Assembly> {
        let n = self.rig.dof();
        check_vector("q", q, n)?;
        check_vector("qd", qd, n)?;
        check_vector("object_velocity", object_velocity.as_slice(), 6)?;
        let pose = match object_pose {
            Some(p) => {
                check_pose(p)?;
                *p
            }
            None => self.object_pose_from_arm0(q)?,
        };
        let mut state = RigState {
            t,
            q: DVector::from_column_slice(q),
            qd: DVector::from_column_slice(qd),
            object_pose: pose,
            object_velocity: *object_velocity,
        };
        const TOLERANCE: f64 = 1e-13;
        let mut iterations = 0;
        loop {
            self.update_model_at(&state)?;
            let residual = self.dynamics.position_error();
            if residual <= TOLERANCE {
                break;
            }
            if iterations == ASSEMBLY_ITERATIONS {
                return Err(SimError::NotConverged {
                    quantity: "loop-closure error (assembly)",
                    iterations,
                    residual,
                });
            }
            self.dynamics.correct_positions(
                &self.rig,
                state.q.as_mut_slice(),
                &mut state.object_pose,
                &mut self.scratch,
                ASSEMBLY_MAX_STEP,
            );
            iterations += 1;
        }
        self.dynamics.project_velocities(
            &self.rig,
            state.qd.as_mut_slice(),
            &mut state.object_velocity,
            &mut self.scratch,
        );
        self.set_state(
            t,
            state.q.as_slice(),
            state.qd.as_slice(),
            &state.object_pose,
            &state.object_velocity,
        )?;
        Ok(Assembly {
            iterations,
            position_error: self.dynamics.position_error(),
            velocity_error: self.dynamics.velocity_error(),
        })
    }

    /// Sets the stacked joint torques Γ (held until the next call); re-solves the dynamics at
    /// the current state. No allocation.
    pub fn set_command(&mut self, torque: &[f64]) -> Result<()> {
        check_vector("torque", torque, self.rig.dof())?;
        self.command.copy_from_slice(torque);
        self.solve()
    }

    /// The held stacked joint torques Γ.
    pub fn command(&self) -> &[f64] {
        self.command.as_slice()
    }

    /// Sets the external wrench [f; n] applied to the object (at O, moment about O, world
    /// axes), held like the torques; re-solves the dynamics at the current state.
    pub fn set_external_wrench(&mut self, wrench: &Vector6<f64>) -> Result<()> {
        check_vector("external wrench", wrench.as_slice(), 6)?;
        self.external = *wrench;
        self.solve()
    }

    /// The held external wrench on the object.
    pub fn external_wrench(&self) -> &Vector6<f64> {
        &self.external
    }

    /// The grasp wrenches h_i (what arm i exerts on the object, [f; n] with the moment about
    /// the grasp point, world axes: the convention of `osc_core::multi_arm`; arm i's wrist
    /// force/torque sensor measures −h_i) at the current state with the held inputs.
    pub fn grasp_wrenches(&self) -> &[Vector6<f64>] {
        &self.wrenches
    }

    /// The constrained q̈ (stacked) at the current state with the held inputs.
    pub fn joint_accelerations(&self) -> &[f64] {
        self.qdd.as_slice()
    }

    /// The object's ν̇ = [a_O; α] (classical acceleration of O and angular acceleration,
    /// world axes) at the current state with the held inputs.
    pub fn object_acceleration(&self) -> Vector6<f64> {
        self.dynamics.object_acceleration
    }

    /// World pose of arm i's grasp frame (arm side) at the current state.
    pub fn grasp_pose(&self, i: usize) -> Transform {
        self.dynamics.arms[i].grasp_pose
    }

    /// Largest |Φ| component (loop-closure pose error, m and rad) at the current state.
    pub fn constraint_error(&self) -> f64 {
        self.dynamics.position_error()
    }

    /// Largest |Φ̇| component (m/s and rad/s) at the current state.
    pub fn constraint_velocity_error(&self) -> f64 {
        self.dynamics.velocity_error()
    }

    /// Largest |Φ| position component only (m), at the current state.
    pub fn constraint_position_error(&self) -> f64 {
        let phi = &self.dynamics.phi;
        (0..self.rig.arm_count())
            .flat_map(|i| (0..3).map(move |k| 6 * i + k))
            .map(|j| phi[j].abs())
            .fold(0.0, f64::max)
    }

    /// True when the last factorisation of the constraint matrix needed the rank-loss
    /// regularisation ([`RankLossPolicy::Regularize`]).
    pub fn regularized(&self) -> bool {
        self.dynamics.regularization_used > 0.0
    }

    /// Kinetic energy Σ ½ q̇ᵢᵀ Aᵢ q̇ᵢ + ½ νᵀ M_o ν at the current state.
    pub fn kinetic_energy(&mut self) -> Result<f64> {
        let mut t = 0.0;
        for (i, arm) in self.rig.arms().iter().enumerate() {
            let r = self.rig.joint_range(i);
            t += kinetic_energy(
                &arm.model,
                &mut self.dynamics.data.arms[i],
                &self.state.q.as_slice()[r.clone()],
                &self.state.qd.as_slice()[r],
            )?;
        }
        let nu = self.state.object_velocity;
        Ok(t + 0.5 * nu.dot(&(self.dynamics.object_mass * nu)))
    }

    /// Potential energy of gravity in the world frame, −Σ m p_C · g0 over every link and the
    /// object (world origin as zero).
    pub fn potential_energy(&mut self) -> Result<f64> {
        let g = self.rig.gravity_acceleration();
        let mut u = 0.0;
        for (i, arm) in self.rig.arms().iter().enumerate() {
            let r = self.rig.joint_range(i);
            let mass: f64 = arm.model.inertias().iter().map(|x| x.mass).sum();
            u += potential_energy(
                &arm.model,
                &mut self.dynamics.data.arms[i],
                &self.state.q.as_slice()[r],
            )? - mass * g.dot(&arm.base.translation);
        }
        let object = self.rig.object().inertia;
        let com = self.state.object_pose.transform_point(&object.com());
        Ok(u - object.mass * g.dot(&com))
    }

    /// T + U.
    pub fn mechanical_energy(&mut self) -> Result<f64> {
        Ok(self.kinetic_energy()? + self.potential_energy()?)
    }

    /// Advances the state by one step h with the held inputs: the integrator, then (if
    /// configured) the projection of positions (Gauss–Newton, until |Φ| ≤ tolerance) and of
    /// velocities (M-orthogonal), then the evaluation at the new state (grasp wrenches,
    /// accelerations). On error the state is left as it was. No allocation.
    pub fn step(&mut self) -> Result<()> {
        self.step_inner(None)
    }

    fn step_inner(&mut self, control: Option<&mut StageControl<'_>>) -> Result<()> {
        if !self.evaluated {
            return Err(SimError::InvalidParameter {
                name: "state",
                reason: "no valid state: call assemble or set_state first".into(),
            });
        }
        let h = self.config.step;
        self.backup.clone_from(&self.state);
        let result = self.advance(h, control);
        if let Err(e) = result {
            let time = self.backup.t;
            self.state.clone_from(&self.backup);
            let _ = self.evaluate();
            return Err(match e {
                SimError::Core(OscError::NonFinite { argument, index }) => SimError::Diverged {
                    time,
                    quantity: argument,
                    joint: index,
                },
                other => other,
            });
        }
        self.step_count += 1;
        self.state.t = self.start_time + self.step_count as f64 * h;
        Ok(())
    }

    /// Advances by `steps` steps with the held inputs.
    pub fn step_n(&mut self, steps: u64) -> Result<()> {
        for _ in 0..steps {
            self.step()?;
        }
        Ok(())
    }

    /// One step with the torques of a control law Γ(t, q, q̇) evaluated at the current state and,
    /// with RK4, again at every stage of the step (continuous-time control: no zero-order hold
    /// of the torques inside the step; the semi-implicit Euler step holds the first evaluation).
    /// The held command afterwards is the law's torque at the start of the step. No allocation
    /// besides what the law does.
    ///
    /// Errors: those of the law and of [`Self::step`].
    pub fn step_with_control(&mut self, control: &mut StageControl<'_>) -> Result<()> {
        let t = self.state.t;
        let mut tau = std::mem::take(&mut self.law_torque);
        let first = control(
            t,
            self.state.q.as_slice(),
            self.state.qd.as_slice(),
            &mut tau,
        );
        let result = first
            .and_then(|()| self.set_command(&tau))
            .and_then(|()| self.step_inner(Some(control)));
        self.law_torque = tau;
        result
    }

    fn advance(&mut self, h: f64, control: Option<&mut StageControl<'_>>) -> Result<()> {
        match self.config.integrator {
            Integrator::Rk4 => {
                let mut buffer = std::mem::take(&mut self.stage_torque);
                let r = self.stages.rk4(
                    &mut self.dynamics,
                    &self.rig,
                    self.command.as_slice(),
                    &self.external,
                    &mut self.state,
                    h,
                    control,
                    &mut buffer,
                );
                self.stage_torque = buffer;
                r?
            }
            Integrator::SemiImplicitEuler => {
                self.stages
                    .semi_implicit_euler(&self.dynamics, &self.rig, &mut self.state, h)
            }
            Integrator::SymplecticEuler => check_integrator(Integrator::SymplecticEuler)?,
        }
        check_finite_state(&self.state)?;
        self.update_model_at_current()?;
        if let Some(p) = self.config.projection {
            // One Gauss–Newton position step and the velocity projection per iteration, both
            // from the factor at the current state, then one re-evaluation (which checks them).
            let mut iterations = 0;
            loop {
                let position = self.dynamics.position_error() > p.position_tolerance;
                let velocity = self.dynamics.velocity_error() > p.velocity_tolerance;
                if !position && !velocity {
                    break;
                }
                if iterations == p.max_iterations {
                    let (quantity, residual) = if position {
                        (
                            "loop-closure error (projection)",
                            self.dynamics.position_error(),
                        )
                    } else {
                        (
                            "loop-closure velocity error (projection)",
                            self.dynamics.velocity_error(),
                        )
                    };
                    return Err(SimError::NotConverged {
                        quantity,
                        iterations,
                        residual,
                    });
                }
                if position {
                    self.dynamics.correct_positions(
                        &self.rig,
                        self.state.q.as_mut_slice(),
                        &mut self.state.object_pose,
                        &mut self.scratch,
                        f64::INFINITY,
                    );
                }
                if velocity {
                    self.dynamics.project_velocities(
                        &self.rig,
                        self.state.qd.as_mut_slice(),
                        &mut self.state.object_velocity,
                        &mut self.scratch,
                    );
                }
                iterations += 1;
                self.update_model_at_current()?;
            }
        }
        self.solve()
    }

    /// The full evaluation at the current state: model, then solve.
    fn evaluate(&mut self) -> Result<()> {
        self.evaluated = false;
        self.update_model_at_current()?;
        self.solve()?;
        self.evaluated = true;
        Ok(())
    }

    fn update_model_at_current(&mut self) -> Result<()> {
        let s = &self.state;
        self.dynamics.update_model(
            &self.rig,
            s.q.as_slice(),
            s.qd.as_slice(),
            &s.object_pose,
            &s.object_velocity,
        )
    }

    fn update_model_at(&mut self, s: &RigState) -> Result<()> {
        self.dynamics.update_model(
            &self.rig,
            s.q.as_slice(),
            s.qd.as_slice(),
            &s.object_pose,
            &s.object_velocity,
        )
    }

    /// The solve at the current model with the held inputs; copies the results out.
    fn solve(&mut self) -> Result<()> {
        if !self.evaluated {
            return Ok(());
        }
        self.dynamics.solve(
            &self.rig,
            self.command.as_slice(),
            &self.external,
            &self.state.object_velocity,
        )?;
        for (i, block) in self.dynamics.arms.iter().enumerate() {
            self.qdd
                .rows_mut(self.rig.joint_range(i).start, block.qdd.len())
                .copy_from(&block.qdd);
            self.wrenches[i] = self.dynamics.grasp_wrench(i);
        }
        Ok(())
    }

    /// world_T_O that closes arm 0's loop at q: world_T_grasp0(q) · (O_T_grasp0)⁻¹.
    fn object_pose_from_arm0(&mut self, q: &[f64]) -> Result<Transform> {
        let arm = self.rig.arm(0);
        let r = self.rig.joint_range(0);
        let grasp = osc_core::kinematics::frame_pose(
            &arm.model,
            &mut self.dynamics.data.arms[0],
            &q[r],
            arm.grasp_frame,
        )?;
        Ok(arm.base * grasp * arm.object_to_grasp.inverse())
    }
}

fn check_integrator(integrator: Integrator) -> Result<()> {
    if integrator == Integrator::SymplecticEuler {
        return Err(SimError::InvalidParameter {
            name: "integrator",
            reason: "symplectic_euler (the momentum form) is not implemented for closed-chain \
                     rigs; use rk4 or semi_implicit_euler (with projection)"
                .into(),
        });
    }
    Ok(())
}

fn check_pose(pose: &Transform) -> Result<()> {
    let finite = pose
        .rotation
        .iter()
        .chain(pose.translation.iter())
        .all(|v| v.is_finite());
    let orthonormal =
        (pose.rotation.transpose() * pose.rotation - nalgebra::Matrix3::identity()).amax() < 1e-9
            && pose.rotation.determinant() > 0.0;
    if finite && orthonormal {
        Ok(())
    } else {
        Err(SimError::InvalidParameter {
            name: "object_pose",
            reason: "not a finite rigid transform".into(),
        })
    }
}

fn check_finite_state(s: &RigState) -> Result<()> {
    if let Some(j) = s.q.iter().position(|v| !v.is_finite()) {
        return Err(SimError::Core(OscError::NonFinite {
            argument: "q",
            index: j,
        }));
    }
    if let Some(j) = s.qd.iter().position(|v| !v.is_finite()) {
        return Err(SimError::Core(OscError::NonFinite {
            argument: "qd",
            index: j,
        }));
    }
    let pose_ok = s
        .object_pose
        .rotation
        .iter()
        .chain(s.object_pose.translation.iter())
        .chain(s.object_velocity.iter())
        .all(|v| v.is_finite());
    if !pose_ok {
        return Err(SimError::Core(OscError::NonFinite {
            argument: "object state",
            index: 0,
        }));
    }
    Ok(())
}
