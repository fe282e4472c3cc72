//! Fixed-step integrators of the second-order system q̈ = f(q, q̇).
//!
//! The equations of motion A(q) q̈ + b(q, q̇) + g(q) = Γ (eq. 3.13) are solved for q̈ by the
//! articulated body algorithm of osc-core; everything state-dependent that the simulator adds
//! (friction, joint stops, contact) is part of f. The integrators only see f through
//! [`SecondOrderDynamics`], so the same code integrates a single arm now and a multi-arm rig
//! (a longer q) later.
//!
//! * [`Integrator::Rk4`]: the classical fourth-order Runge–Kutta method on y = (q, q̇),
//!   y′ = (q̇, f(q, q̇)). Local error O(h⁵), global O(h⁴); not symplectic (the energy of a
//!   conservative system drifts slowly, at O(h⁴)).
//! * [`Integrator::SemiImplicitEuler`]: q̇ ← q̇ + h f(q, q̇), then q ← q + h q̇ (the new
//!   velocity). First order, one evaluation of f per step. For a separable Hamiltonian
//!   (constant mass matrix) it is the symplectic Euler method and its energy error stays
//!   bounded; with a configuration-dependent A(q) it is not exactly symplectic, but it keeps
//!   the bounded, oscillating energy error of the symplectic method in practice (the energy
//!   test measures it).
//!
//! All stage buffers are allocated once in [`IntegratorWorkspace::new`]; a step allocates
//! nothing. The arithmetic is a fixed sequence of floating-point operations, so the same inputs
//! give the same result bit for bit.

use crate::error::{Result, SimError, check_length};

/// The integration scheme.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Integrator {
    /// Classical Runge–Kutta of order 4 (four evaluations of q̈ per step).
    #[default]
    Rk4,
    /// Semi-implicit (symplectic) Euler: q̇ ← q̇ + h q̈(q, q̇), q ← q + h q̇ (one evaluation).
    SemiImplicitEuler,
}

impl Integrator {
    /// Evaluations of q̈ per step.
    pub fn evaluations_per_step(self) -> usize {
        match self {
            Integrator::Rk4 => 4,
            Integrator::SemiImplicitEuler => 1,
        }
    }

    /// A short lower-case name (`"rk4"`, `"semi_implicit_euler"`), e.g. for benchmark ids.
    pub fn name(self) -> &'static str {
        match self {
            Integrator::Rk4 => "rk4",
            Integrator::SemiImplicitEuler => "semi_implicit_euler",
        }
    }
}

/// A second-order system q̈ = f(q, q̇) with `dof` coordinates.
///
/// Inputs that are constant over a step (the zero-order-held motor torques) are part of the
/// implementing type, not arguments.
pub trait SecondOrderDynamics {
    /// Number of coordinates (the length of q, q̇ and q̈).
    fn dof(&self) -> usize;

    /// Writes q̈ = f(q, q̇) into `qdd` (all three of length [`Self::dof`]).
    fn acceleration(&mut self, q: &[f64], qd: &[f64], qdd: &mut [f64]) -> Result<()>;
}

/// Preallocated stage buffers of the integrators.
#[derive(Debug, Clone)]
pub struct IntegratorWorkspace {
    n: usize,
    q_stage: Vec<f64>,
    v1: Vec<f64>,
    v2: Vec<f64>,
    v3: Vec<f64>,
    a1: Vec<f64>,
    a2: Vec<f64>,
    a3: Vec<f64>,
    a4: Vec<f64>,
}

impl IntegratorWorkspace {
    /// Buffers for a system with `dof` coordinates.
    pub fn new(dof: usize) -> Self {
        let z = || vec![0.0; dof];
        Self {
            n: dof,
            q_stage: z(),
            v1: z(),
            v2: z(),
            v3: z(),
            a1: z(),
            a2: z(),
            a3: z(),
            a4: z(),
        }
    }

    /// Number of coordinates the buffers were sized for.
    pub fn dof(&self) -> usize {
        self.n
    }

    /// The acceleration q̈ = f(q, q̇) evaluated at the start of the last step (the first stage of
    /// either integrator).
    pub fn initial_acceleration(&self) -> &[f64] {
        &self.a1
    }

    /// Advances (q, q̇) by one step of length `h` with `integrator`, in place.
    ///
    /// On an error of f (e.g. a non-finite stage state rejected by the ABA) q and q̇ are left
    /// unchanged.
    pub fn step<D: SecondOrderDynamics + ?Sized>(
        &mut self,
        integrator: Integrator,
        system: &mut D,
        q: &mut [f64],
        qd: &mut [f64],
        h: f64,
    ) -> Result<()> {
        check_length("system dof", system.dof(), self.n)?;
        check_length("q", q.len(), self.n)?;
        check_length("qd", qd.len(), self.n)?;
        if !(h.is_finite() && h > 0.0) {
            return Err(SimError::InvalidParameter {
                name: "h",
                reason: format!("must be finite and > 0, got {h}"),
            });
        }
        match integrator {
            Integrator::Rk4 => self.rk4(system, q, qd, h),
            Integrator::SemiImplicitEuler => self.semi_implicit_euler(system, q, qd, h),
        }
    }

    /// q̇_{k+1} = q̇_k + h f(q_k, q̇_k), q_{k+1} = q_k + h q̇_{k+1}.
    fn semi_implicit_euler<D: SecondOrderDynamics + ?Sized>(
        &mut self,
        system: &mut D,
        q: &mut [f64],
        qd: &mut [f64],
        h: f64,
    ) -> Result<()> {
        system.acceleration(q, qd, &mut self.a1)?;
        for i in 0..self.n {
            let v = qd[i] + h * self.a1[i];
            qd[i] = v;
            q[i] += h * v;
        }
        Ok(())
    }

    /// Classical RK4 on y = (q, v), y′ = (v, f(q, v)):
    ///
    /// k1 = (v0, a1 = f(q0, v0)),
    /// k2 = (v1, a2 = f(q0 + h/2 v0, v1)),      v1 = v0 + h/2 a1,
    /// k3 = (v2, a3 = f(q0 + h/2 v1, v2)),      v2 = v0 + h/2 a2,
    /// k4 = (v3, a4 = f(q0 + h v2, v3)),        v3 = v0 + h a3,
    /// q ← q0 + h/6 (v0 + 2v1 + 2v2 + v3),  v ← v0 + h/6 (a1 + 2a2 + 2a3 + a4).
    fn rk4<D: SecondOrderDynamics + ?Sized>(
        &mut self,
        system: &mut D,
        q: &mut [f64],
        qd: &mut [f64],
        h: f64,
    ) -> Result<()> {
        let n = self.n;
        let half = 0.5 * h;
        system.acceleration(q, qd, &mut self.a1)?;
        for i in 0..n {
            self.v1[i] = qd[i] + half * self.a1[i];
            self.q_stage[i] = q[i] + half * qd[i];
        }
        system.acceleration(&self.q_stage, &self.v1, &mut self.a2)?;
        for i in 0..n {
            self.v2[i] = qd[i] + half * self.a2[i];
            self.q_stage[i] = q[i] + half * self.v1[i];
        }
        system.acceleration(&self.q_stage, &self.v2, &mut self.a3)?;
        for i in 0..n {
            self.v3[i] = qd[i] + h * self.a3[i];
            self.q_stage[i] = q[i] + h * self.v2[i];
        }
        system.acceleration(&self.q_stage, &self.v3, &mut self.a4)?;
        let sixth = h / 6.0;
        for i in 0..n {
            q[i] += sixth * (qd[i] + 2.0 * self.v1[i] + 2.0 * self.v2[i] + self.v3[i]);
            qd[i] += sixth * (self.a1[i] + 2.0 * self.a2[i] + 2.0 * self.a3[i] + self.a4[i]);
        }
        Ok(())
    }
}
