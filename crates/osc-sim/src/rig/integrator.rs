//! RK4 and semi-implicit Euler on the closed-chain state (q, q̇, world_T_O, ν).
//!
//! The joint coordinates and the object position are integrated component-wise, the object
//! orientation on SO(3) by the Runge–Kutta–Munthe-Kaas method: over one step R = exp([ξ]×) R₀
//! with local coordinates ξ (ξ₀ = 0) that obey ξ̇ = J_l(ξ)⁻¹ ω ([`super::state`]), an ODE in
//! a vector space to which classical RK4 applies, so the step keeps order 4 and R stays a
//! rotation. RK4 stages (a = the constrained accelerations of [`super::dynamics`]):
//!
//! ```text
//! k1 = f(x₀, v₀),  v1 = v₀ + h/2 a1,  x₂ = x₀ + h/2 v₀,  ξ₂ = h/2 ω₀
//! k2 = f(x₂, v1),  v2 = v₀ + h/2 a2,  x₃ = x₀ + h/2 v1,  ξ₃ = h/2 J_l⁻¹(ξ₂) ω1
//! k3 = f(x₃, v2),  v3 = v₀ + h a3,    x₄ = x₀ + h v2,    ξ₄ = h J_l⁻¹(ξ₃) ω2
//! k4 = f(x₄, v3)
//! x ← x₀ + h/6 (v₀ + 2v1 + 2v2 + v3),  v ← v₀ + h/6 (a1 + 2a2 + 2a3 + a4),
//! ξ = h/6 (ω₀ + 2 J_l⁻¹(ξ₂)ω1 + 2 J_l⁻¹(ξ₃)ω2 + J_l⁻¹(ξ₄)ω3),  R ← exp([ξ]×) R₀
//! ```
//!
//! Semi-implicit Euler: v ← v₀ + h a(x₀, v₀), x ← x₀ + h v, R ← exp(h [ω]×) R₀; first order;
//! followed by the projection of positions and velocities it is the usual symplectic-Euler /
//! SHAKE-like scheme of constrained mechanics.
//!
//! The first stage reuses the evaluation at the current state that the simulator keeps (the
//! one that reports the grasp wrenches), so an RK4 step costs three new evaluations plus the
//! one at the end of the step.

use nalgebra::{DVector, Vector3, Vector6};
use osc_core::multi_arm::MultiArmRig;
use osc_core::spatial::Transform;

use super::dynamics::ConstrainedDynamics;
use super::state::{RigState, dexp_inv, exp_so3};
use crate::error::Result;

/// Stage buffers (allocated once).
#[derive(Debug, Clone)]
pub(crate) struct RigStages {
    q: DVector<f64>,
    qd: DVector<f64>,
    v: [DVector<f64>; 3],
    a: [DVector<f64>; 4],
    nu: [Vector6<f64>; 3],
    nu_dot: [Vector6<f64>; 4],
    xi_rate: [Vector3<f64>; 4],
}

/// ω of a twist [v; ω].
fn angular(v: &Vector6<f64>) -> Vector3<f64> {
    Vector3::new(v[3], v[4], v[5])
}

/// v of a twist [v; ω].
fn linear(v: &Vector6<f64>) -> Vector3<f64> {
    Vector3::new(v[0], v[1], v[2])
}

/// A control law evaluated inside a step: Γ(t, q, q̇) into the last argument (stacked).
pub type StageControl<'a> = dyn FnMut(f64, &[f64], &[f64], &mut [f64]) -> Result<()> + 'a;

impl RigStages {
    pub(crate) fn new(dof: usize) -> Self {
        let z = || DVector::zeros(dof);
        Self {
            q: z(),
            qd: z(),
            v: [z(), z(), z()],
            a: [z(), z(), z(), z()],
            nu: [Vector6::zeros(); 3],
            nu_dot: [Vector6::zeros(); 4],
            xi_rate: [Vector3::zeros(); 4],
        }
    }

    /// Copies the constrained accelerations of the last solve into stage `k`.
    fn take(&mut self, k: usize, dynamics: &ConstrainedDynamics, rig: &MultiArmRig) {
        for (i, block) in dynamics.arms.iter().enumerate() {
            self.a[k]
                .rows_mut(rig.joint_range(i).start, block.qdd.len())
                .copy_from(&block.qdd);
        }
        self.nu_dot[k] = dynamics.object_acceleration;
    }

    /// Evaluates the constrained dynamics at the stage state in `self.q`, `self.qd`, `pose`, `nu`.
    #[allow(clippy::too_many_arguments)]
    fn evaluate(
        &mut self,
        k: usize,
        dynamics: &mut ConstrainedDynamics,
        rig: &MultiArmRig,
        tau: &[f64],
        external: &Vector6<f64>,
        pose: &Transform,
        nu: &Vector6<f64>,
    ) -> Result<()> {
        dynamics.update_model(rig, self.q.as_slice(), self.qd.as_slice(), pose, nu)?;
        dynamics.solve(rig, tau, external, nu)?;
        self.take(k, dynamics, rig);
        Ok(())
    }

    /// One RK4 step (module docs); `dynamics` holds the evaluation at `state` on entry. With
    /// `control`, the torques of stages 2–4 are recomputed by the control law at each stage's
    /// time and state into `tau_stage` (continuous-time control); without it `tau` is held.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn rk4(
        &mut self,
        dynamics: &mut ConstrainedDynamics,
        rig: &MultiArmRig,
        tau: &[f64],
        external: &Vector6<f64>,
        state: &mut RigState,
        h: f64,
        mut control: Option<&mut StageControl<'_>>,
        tau_stage: &mut [f64],
    ) -> Result<()> {
        let half = 0.5 * h;
        let t0 = state.t;
        let (r0, p0) = (state.object_pose.rotation, state.object_pose.translation);
        let nu0 = state.object_velocity;
        self.take(0, dynamics, rig);
        self.xi_rate[0] = angular(&nu0);
        // Stage 2.
        self.q.copy_from(&state.q);
        self.q.axpy(half, &state.qd, 1.0);
        self.v[0].copy_from(&state.qd);
        self.v[0].axpy(half, &self.a[0], 1.0);
        self.qd.copy_from(&self.v[0]);
        self.nu[0] = nu0 + self.nu_dot[0] * half;
        let xi = self.xi_rate[0] * half;
        let pose = Transform::new(exp_so3(&xi) * r0, p0 + linear(&nu0) * half);
        let nu = self.nu[0];
        let torque: &[f64] = match control.as_deref_mut() {
            Some(law) => {
                law(t0 + half, self.q.as_slice(), self.qd.as_slice(), tau_stage)?;
                &*tau_stage
            }
            None => tau,
        };
        self.evaluate(1, dynamics, rig, torque, external, &pose, &nu)?;
        self.xi_rate[1] = dexp_inv(&xi, &angular(&nu));
        // Stage 3.
        self.q.copy_from(&state.q);
        self.q.axpy(half, &self.v[0], 1.0);
        self.v[1].copy_from(&state.qd);
        self.v[1].axpy(half, &self.a[1], 1.0);
        self.qd.copy_from(&self.v[1]);
        self.nu[1] = nu0 + self.nu_dot[1] * half;
        let xi = self.xi_rate[1] * half;
        let pose = Transform::new(exp_so3(&xi) * r0, p0 + linear(&self.nu[0]) * half);
        let nu = self.nu[1];
        let torque: &[f64] = match control.as_deref_mut() {
            Some(law) => {
                law(t0 + half, self.q.as_slice(), self.qd.as_slice(), tau_stage)?;
                &*tau_stage
            }
            None => tau,
        };
        self.evaluate(2, dynamics, rig, torque, external, &pose, &nu)?;
        self.xi_rate[2] = dexp_inv(&xi, &angular(&nu));
        // Stage 4.
        self.q.copy_from(&state.q);
        self.q.axpy(h, &self.v[1], 1.0);
        self.v[2].copy_from(&state.qd);
        self.v[2].axpy(h, &self.a[2], 1.0);
        self.qd.copy_from(&self.v[2]);
        self.nu[2] = nu0 + self.nu_dot[2] * h;
        let xi = self.xi_rate[2] * h;
        let pose = Transform::new(exp_so3(&xi) * r0, p0 + linear(&self.nu[1]) * h);
        let nu = self.nu[2];
        let torque: &[f64] = match control.as_deref_mut() {
            Some(law) => {
                law(t0 + h, self.q.as_slice(), self.qd.as_slice(), tau_stage)?;
                &*tau_stage
            }
            None => tau,
        };
        self.evaluate(3, dynamics, rig, torque, external, &pose, &nu)?;
        self.xi_rate[3] = dexp_inv(&xi, &angular(&nu));
        // Combination.
        let sixth = h / 6.0;
        let n = state.q.len();
        for i in 0..n {
            state.q[i] +=
                sixth * (state.qd[i] + 2.0 * self.v[0][i] + 2.0 * self.v[1][i] + self.v[2][i]);
            state.qd[i] +=
                sixth * (self.a[0][i] + 2.0 * self.a[1][i] + 2.0 * self.a[2][i] + self.a[3][i]);
        }
        let dp = (linear(&nu0)
            + linear(&self.nu[0]) * 2.0
            + linear(&self.nu[1]) * 2.0
            + linear(&self.nu[2]))
            * sixth;
        let xi =
            (self.xi_rate[0] + self.xi_rate[1] * 2.0 + self.xi_rate[2] * 2.0 + self.xi_rate[3])
                * sixth;
        state.object_pose = Transform::new(exp_so3(&xi) * r0, p0 + dp);
        state.object_velocity = nu0
            + (self.nu_dot[0] + self.nu_dot[1] * 2.0 + self.nu_dot[2] * 2.0 + self.nu_dot[3])
                * sixth;
        Ok(())
    }

    /// One semi-implicit Euler step; `dynamics` holds the evaluation at `state` on entry.
    pub(crate) fn semi_implicit_euler(
        &mut self,
        dynamics: &ConstrainedDynamics,
        rig: &MultiArmRig,
        state: &mut RigState,
        h: f64,
    ) {
        self.take(0, dynamics, rig);
        state.qd.axpy(h, &self.a[0], 1.0);
        state.q.axpy(h, &state.qd, 1.0);
        state.object_velocity += self.nu_dot[0] * h;
        let nu = state.object_velocity;
        let pose = &mut state.object_pose;
        pose.translation += linear(&nu) * h;
        pose.rotation = exp_so3(&(angular(&nu) * h)) * pose.rotation;
    }
}
