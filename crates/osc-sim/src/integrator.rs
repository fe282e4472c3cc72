//! Fixed-step integrators of the second-order system q̈ = f(q, q̇).
//!
//! The equations of motion A(q) q̈ + b(q, q̇) + g(q) = Γ (eq. 3.13) are solved for q̈ by the
//! articulated body algorithm of osc-core; everything state-dependent that the simulator adds
//! (friction, joint stops, contact) is part of f. The integrators see the system through
//! [`SecondOrderDynamics`] (q̈ only) and, for the symplectic method, [`MechanicalSystem`] (A(q),
//! ∂T/∂q and the applied forces), so the same code integrates a single arm now and a
//! multi-arm rig (a longer q) later.
//!
//! * [`Integrator::Rk4`]: the classical fourth-order Runge–Kutta method on y = (q, q̇),
//!   y′ = (q̇, f(q, q̇)). Local error O(h⁵), global O(h⁴); not symplectic (the energy of a
//!   conservative system drifts slowly, at O(h⁴)).
//! * [`Integrator::SemiImplicitEuler`]: q̇ ← q̇ + h f(q, q̇), then q ← q + h q̇ (the new
//!   velocity), as in MuJoCo's Euler. First order, one evaluation of f per step. For a
//!   constant mass matrix (a separable Hamiltonian) it is the symplectic Euler method and its
//!   energy error stays bounded; with a configuration-dependent A(q) it is not symplectic, and
//!   on an arm such as the PUMA its energy error grows slowly (the energy tests measure it).
//! * [`Integrator::SymplecticEuler`]: the symplectic Euler method of the Hamiltonian system in
//!   (q, p = A(q) q̇), H = ½ pᵀA⁻¹p + U:
//!
//!   p_{k+1} = p_k + h (∂T/∂q(q_k, v) − g(q_k) + Γ_k),   v = A(q_k)⁻¹ p_{k+1},
//!   q_{k+1} = q_k + h v,   q̇_{k+1} = A(q_{k+1})⁻¹ p_{k+1},
//!
//!   with ∂T/∂q = ½ (q̇ᵀ A_{q_i} q̇)_i the term of Lagrange's equations (eq. 3.3) that makes the
//!   Hamiltonian non-separable. The first line is implicit in v and is solved by fixed-point
//!   iteration (the map contracts by about h ‖A⁻¹ ∂²T/∂q∂q̇‖, ≈ 10⁻³ at 1 ms, so a few
//!   iterations reach round-off). The map (q_k, p_k) → (q_{k+1}, p_{k+1}) is exactly
//!   symplectic for Γ = 0, so the energy error of a conservative arm stays bounded, O(h), for
//!   exponentially long times, whatever A(q). The non-conservative forces Γ_k (motor, friction,
//!   stops, contact) are evaluated explicitly at (q_k, q̇_k), as in the semi-implicit method.
//!   The state exchanged with the caller stays (q, q̇): p is recomputed as A(q_k) q̇_k at the
//!   start of a step, which reproduces the p of the previous step up to round-off. Cost per
//!   step: one factorisation of A (the simulator keeps the factor at q_{k+1} for the next
//!   step) and a few O(n) gradient passes.
//!
//! All stage buffers are allocated once in [`IntegratorWorkspace::new`]; a step allocates
//! nothing. The arithmetic is a fixed sequence of floating-point operations (the fixed-point
//! iteration stops on a deterministic test), so the same inputs give the same result bit for
//! bit.

use crate::error::{Result, SimError, check_length};

/// The integration scheme.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Integrator {
    /// Classical Runge–Kutta of order 4 (four evaluations of q̈ per step).
    #[default]
    Rk4,
    /// Semi-implicit Euler: q̇ ← q̇ + h q̈(q, q̇), q ← q + h q̇ (one evaluation); symplectic only
    /// for a constant mass matrix.
    SemiImplicitEuler,
    /// Symplectic Euler in the momenta p = A(q) q̇ (module docs): exactly symplectic for any
    /// A(q); the energy error of a conservative system stays bounded.
    SymplecticEuler,
}

impl Integrator {
    /// Every integrator, in a fixed order (for tests, benchmarks and name lookup).
    pub const ALL: [Integrator; 3] = [
        Integrator::Rk4,
        Integrator::SemiImplicitEuler,
        Integrator::SymplecticEuler,
    ];

    /// Evaluations of the applied forces (friction, stops, contact) per step: four for RK4,
    /// one for either Euler method.
    pub fn evaluations_per_step(self) -> usize {
        match self {
            Integrator::Rk4 => 4,
            Integrator::SemiImplicitEuler | Integrator::SymplecticEuler => 1,
        }
    }

    /// A short lower-case name (`"rk4"`, `"semi_implicit_euler"`, `"symplectic_euler"`), e.g.
    /// for benchmark ids.
    pub fn name(self) -> &'static str {
        match self {
            Integrator::Rk4 => "rk4",
            Integrator::SemiImplicitEuler => "semi_implicit_euler",
            Integrator::SymplecticEuler => "symplectic_euler",
        }
    }

    /// The integrator called `name` (as returned by [`Integrator::name`]).
    pub fn from_name(name: &str) -> Option<Integrator> {
        Integrator::ALL.into_iter().find(|i| i.name() == name)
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

    /// The system as a [`MechanicalSystem`], if it is one (needed by
    /// [`Integrator::SymplecticEuler`]). Default: `None`.
    fn as_mechanical(&mut self) -> Option<&mut dyn MechanicalSystem> {
        None
    }
}

/// A mechanical system in Lagrangian form, A(q) q̈ + b(q, q̇) + g(q) = Γ(q, q̇) (eq. 3.13), seen
/// through the quantities of its Hamiltonian form (T = ½ q̇ᵀ A q̇, p = A q̇): what the
/// symplectic integrator needs. Everything is evaluated at the configuration of the last
/// [`Self::set_configuration`]; all slices have length [`SecondOrderDynamics::dof`].
pub trait MechanicalSystem: SecondOrderDynamics {
    /// Moves the system to configuration q: its kinematics and the factor of A(q) that
    /// [`Self::apply_mass_matrix`] and [`Self::solve_mass_matrix`] use.
    fn set_configuration(&mut self, q: &[f64]) -> Result<()>;

    /// `out` = A v.
    fn apply_mass_matrix(&self, v: &[f64], out: &mut [f64]) -> Result<()>;

    /// `x` ← A⁻¹ x.
    fn solve_mass_matrix(&self, x: &mut [f64]) -> Result<()>;

    /// `out` = ∂T/∂q (q, q̇) = ½ (q̇ᵀ (∂A/∂q_i) q̇)_i.
    fn kinetic_energy_gradient(&mut self, qd: &[f64], out: &mut [f64]) -> Result<()>;

    /// `out` = Γ(q, q̇) − g(q): the generalized forces other than inertia (motor torques,
    /// friction, stops, contact, minus gravity).
    fn applied_forces(&mut self, qd: &[f64], out: &mut [f64]) -> Result<()>;
}

/// Fixed-point iterations of the implicit symplectic step before it fails.
pub const MAX_FIXED_POINT_ITERATIONS: usize = 50;

/// The iteration stops when the largest change of v is at most this fraction of max |vᵢ|…
const FIXED_POINT_TOLERANCE: f64 = 1e-13;

/// …or when it stops contracting (round-off reached) below this fraction.
const FIXED_POINT_STALL: f64 = 1e-9;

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
    momentum: Vec<f64>,
    force: Vec<f64>,
    gradient: Vec<f64>,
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
            momentum: z(),
            force: z(),
            gradient: z(),
        }
    }

    /// Number of coordinates the buffers were sized for.
    pub fn dof(&self) -> usize {
        self.n
    }

    /// Advances (q, q̇) by one step of length `h` with `integrator`, in place.
    ///
    /// On an error of f (e.g. a non-finite stage state rejected by the ABA) q and q̇ may hold
    /// partial results: the caller restores them (the simulator does). Errors:
    /// [`SimError::InvalidParameter`] for a bad `h` or for [`Integrator::SymplecticEuler`] on a
    /// system that is not a [`MechanicalSystem`], [`SimError::NotConverged`] when the implicit
    /// symplectic step does not converge.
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
            Integrator::SymplecticEuler => {
                let system = system
                    .as_mechanical()
                    .ok_or_else(|| SimError::InvalidParameter {
                        name: "integrator",
                        reason: "symplectic_euler needs a MechanicalSystem (A(q), ∂T/∂q); this \
                                 system provides only q̈"
                            .into(),
                    })?;
                self.symplectic_euler(system, q, qd, h)
            }
        }
    }

    /// One step of the symplectic Euler method in (q, p) (module docs).
    fn symplectic_euler(
        &mut self,
        system: &mut dyn MechanicalSystem,
        q: &mut [f64],
        qd: &mut [f64],
        h: f64,
    ) -> Result<()> {
        let n = self.n;
        system.set_configuration(q)?;
        system.apply_mass_matrix(qd, &mut self.momentum)?;
        system.applied_forces(qd, &mut self.force)?;
        // v (in v1) ← A(q_k)⁻¹ (p_k + h (∂T/∂q(q_k, v) − g + Γ)), starting from v = q̇_k; the
        // candidate p_{k+1} is kept in v2 and the new iterate is formed in v3.
        self.v1.copy_from_slice(qd);
        let mut previous_change = f64::INFINITY;
        let mut iterations = 0;
        loop {
            system.kinetic_energy_gradient(&self.v1, &mut self.gradient)?;
            for i in 0..n {
                self.v2[i] = self.momentum[i] + h * (self.force[i] + self.gradient[i]);
            }
            self.v3.copy_from_slice(&self.v2);
            system.solve_mass_matrix(&mut self.v3)?;
            iterations += 1;
            let (mut change, mut scale) = (0.0_f64, 0.0_f64);
            for i in 0..n {
                change = change.max((self.v3[i] - self.v1[i]).abs());
                scale = scale.max(self.v3[i].abs());
            }
            std::mem::swap(&mut self.v1, &mut self.v3);
            if !(change.is_finite() && scale.is_finite()) {
                // Reported like a non-finite ABA stage: the simulator turns it into Diverged.
                return Err(SimError::Core(osc_core::OscError::NonFinite {
                    argument: "qd",
                    index: self.v1.iter().position(|v| !v.is_finite()).unwrap_or(0),
                }));
            }
            let relative = if scale > 0.0 { change / scale } else { 0.0 };
            let stalled = change >= previous_change && relative <= FIXED_POINT_STALL;
            if relative <= FIXED_POINT_TOLERANCE || stalled {
                break;
            }
            if iterations == MAX_FIXED_POINT_ITERATIONS {
                return Err(SimError::NotConverged {
                    quantity: "qd",
                    iterations,
                    residual: relative,
                });
            }
            previous_change = change;
        }
        for i in 0..n {
            q[i] += h * self.v1[i];
        }
        system.set_configuration(q)?;
        qd.copy_from_slice(&self.v2);
        system.solve_mass_matrix(qd)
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
