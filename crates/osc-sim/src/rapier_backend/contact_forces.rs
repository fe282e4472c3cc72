//! Contact forces read back from rapier: the contact impulses on the tool colliders
//! ([`super::RapierPlant::add_tool_ball`]) turned into a [`ContactState`] after every plant step, and
//! the wrist force/torque sensor ([`crate::sensors::ForceTorqueSensor`], §4.4.3) fed with it.
//!
//! # What rapier stores
//!
//! After a `PhysicsWorld::step`, every contact pair of the narrow phase holds, for each of its
//! solver manifolds (`ContactPair::solver_manifolds`) and each manifold point that the solver
//! used (`ContactManifoldData::solver_contacts`, `SolverContact::contact_indices` → index in
//! `ContactManifold::points`):
//!
//! * `points[i].data.impulse` λ_n ≥ 0: the normal impulse on the **first** collider's body
//!   along `−manifold.data.normal` (the manifold normal points out of collider 1, towards
//!   collider 2; the solver's `force_dir1 = −normal`);
//! * `points[i].data.tangent_impulse` (λ_t1, λ_t2): the friction impulse on the first body
//!   along the solver's tangent basis t₁ = `force_dir1.orthonormal_vector()`
//!   (`rapier3d_f64::utils::OrthonormalBasis`), t₂ = force_dir1 × t₁. Since rapier 0.36 this
//!   basis is a deterministic function of the normal
//!   (`dynamics/solver/contact_constraint/mod.rs`, `compute_tangent_contact_directions`), so it
//!   can be rebuilt here;
//! * `points[i].local_p1`, `local_p2`, `dist`: the contact points in the two colliders' local
//!   frames and their signed distance (< 0: penetration), from the narrow phase, i.e. from the
//!   poses at the **start** of the step (before the solver moved the bodies).
//!
//! The second body receives the opposite impulse.
//!
//! # Per step, not per substep
//!
//! Read in `dynamics/solver/contact_constraint/generic_contact_constraint.rs` (the constraint
//! of a contact involving a multibody link; `contact_with_coulomb_friction.rs` does the same for
//! rigid bodies) and `dynamics/solver/staged_island_solver/worker.rs` of rapier3d-f64 0.36.1:
//! `generate` starts each point with `impulse = warm-start`, `impulse_accumulator =
//! −warm-start`; each of the `num_solver_iterations` substeps first banks the previous
//! substep's impulse (`impulse_accumulator += impulse`, in `update`) and then solves, so that
//! after the last substep `total_impulse() = impulse_accumulator + impulse` is the **sum of
//! the impulses of all the substeps of the step**. `writeback_impulses` runs once, after the
//! last substep, and stores that total in `data.impulse` / `data.tangent_impulse` (the last
//! substep's own value goes to `warmstart_impulse`). rapier's own `ContactForceEvent`
//! (`geometry/mod.rs`, `from_contact_pair`) likewise divides it by the step's `dt`. Hence
//!
//! F = λ / dt_rapier,   dt_rapier = `IntegrationParameters::dt` of the rapier step,
//!
//! the force averaged over the rapier step (N = N·s / s). The test
//! `tests/rapier_contact.rs` confirms it numerically: a static press with F_d = 20 N reads
//! 20 N for 1, 4 and 8 substeps (dividing by the substep length instead would read 4 F_d or
//! 8 F_d).
//!
//! With [`TorqueRefresh::PerStep`](super::TorqueRefresh) one rapier step of length dt (with
//! `num_solver_iterations = substeps`) makes up the plant step. With
//! [`TorqueRefresh::PerSubstep`](super::TorqueRefresh) a plant step is `substeps` rapier steps
//! of dt / substeps, each writing its own impulses; they are summed over the plant step and
//! divided by the plant's dt: the reported force is again the **mean force over the plant
//! step**, in both modes.
//!
//! # The contact state
//!
//! Summed over every tool collider, contact pair, solver manifold and point of the plant
//! step, with λ_n the normal impulses:
//!
//! * `force` = F_contact of eq. 4.49 = −(Σ impulses of the environment on the tool) / dt: the
//!   force of the tool **on the environment**, base frame (rapier's world frame is the base
//!   frame: the fixed base body sits at the identity). Pressing down on a floor gives a force
//!   along −n (into the floor);
//! * `normal_force` = Σ λ_n / dt ≥ 0 (N);
//! * `active` = Σ λ_n > 0: some contact transmitted a normal impulse during the step;
//! * `point` = the λ_n-weighted mean of the contact points (the midpoint of the two surface
//!   points `local_p1`, `local_p2` mapped by the colliders' poses *after* the step);
//! * `penetration` = −(λ_n-weighted mean of `dist`) when active, positive inside (as
//!   [`ContactState::penetration`]); when inactive, −(smallest `dist`) of the speculative
//!   points of the last rapier step (negative: a gap), or 0 without any contact point;
//! * `velocity` = J_v(q) q̇ of `point` taken as a point of the body carrying the tool collider
//!   with the largest normal impulse, at the state after the step (zero when inactive).
//!
//! A tool–tool contact contributes to both tools with opposite signs (zero net force).
//!
//! # The force/torque sensor
//!
//! After each step the sensor's input is recomputed from the new contact state
//! (`ForceTorqueSensor::update_input`: the contact force transported to the sensor origin,
//! moment (p_c − p_s) × F_contact, in the sensor axes) and then the lag is advanced by dt with
//! that input held. Unlike the ABA [`crate::Simulator`], which holds the input of the start
//! of the step, the input used here is the mean force of the step just simulated. After
//! [`super::RapierPlant::set_state`] the contact is unknown until the next step: the state is reset
//! (inactive) and the sensor settled at zero.
//!
//! No allocation per step: the state and sums are plain values, osc-core's `Data` of the plant
//! is allocated at construction.

use nalgebra::Vector3;
use rapier3d_f64::prelude::{ColliderHandle, PhysicsWorld};
use rapier3d_f64::utils::OrthonormalBasis;

use super::conversions::vector_from_rapier;
use crate::contact::ContactState;

/// A tool collider added by [`super::RapierPlant::add_tool_ball`] and the osc body carrying it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ToolCollider {
    /// The rapier collider.
    pub collider: ColliderHandle,
    /// The osc body (index in q order) it is attached to.
    pub body: usize,
}

/// Impulse sums of the current plant step and the contact state of the last completed step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ContactReadback {
    /// Σ impulse of the environment on the tools (N·s, base frame).
    impulse_on_tool: Vector3<f64>,
    /// Σ λ_n (N·s).
    normal_impulse: f64,
    /// Σ λ_n p (N·s·m).
    weighted_point: Vector3<f64>,
    /// Σ λ_n dist (N·s·m).
    weighted_distance: f64,
    /// Smallest contact distance of the last rapier step (∞ without contact points).
    deepest: f64,
    /// The body carrying the point with the largest normal impulse, and that impulse.
    body: Option<(usize, f64)>,
    /// The contact state of the last completed step.
    state: ContactState,
}

impl Default for ContactReadback {
    fn default() -> Self {
        Self {
            impulse_on_tool: Vector3::zeros(),
            normal_impulse: 0.0,
            weighted_point: Vector3::zeros(),
            weighted_distance: 0.0,
            deepest: f64::INFINITY,
            body: None,
            state: ContactState::default(),
        }
    }
}

impl ContactReadback {
    /// The contact state of the last completed step.
    pub(crate) fn state(&self) -> &ContactState {
        &self.state
    }

    /// Clears the sums (the state of the last step is kept until the step completes).
    pub(crate) fn begin_step(&mut self) {
        let state = self.state;
        *self = Self {
            state,
            ..Self::default()
        };
    }

    /// Adds the contact impulses on `tools` of the rapier step just taken to the sums of the
    /// plant step.
    pub(crate) fn accumulate(&mut self, world: &PhysicsWorld, tools: &[ToolCollider]) {
        let PhysicsWorld {
            narrow_phase,
            colliders,
            ..
        } = world;
        self.deepest = f64::INFINITY;
        for tool in tools {
            for pair in narrow_phase.contact_pairs_with(tool.collider) {
                // +1: the tool is the first collider, whose body receives the impulses as
                // stored; −1: it is the second one, which receives their opposite.
                let sign = if pair.collider1 == tool.collider {
                    1.0
                } else if pair.collider2 == tool.collider {
                    -1.0
                } else {
                    continue;
                };
                let (Some(c1), Some(c2)) =
                    (colliders.get(pair.collider1), colliders.get(pair.collider2))
                else {
                    continue;
                };
                for manifold in pair.solver_manifolds() {
                    let dir1 = -manifold.data.normal;
                    let t1 = dir1.orthonormal_vector();
                    let t2 = dir1.cross(t1);
                    for contact in &manifold.data.solver_contacts {
                        let Some(point) =
                            manifold.points.get(contact.contact_indices()[0] as usize)
                        else {
                            continue;
                        };
                        self.deepest = self.deepest.min(point.dist);
                        let lambda_n = point.data.impulse;
                        let lambda_t = point.data.tangent_impulse;
                        let on_first = dir1 * lambda_n + t1 * lambda_t.x + t2 * lambda_t.y;
                        self.impulse_on_tool += vector_from_rapier(on_first) * sign;
                        if lambda_n > 0.0 {
                            let world = (c1.position().transform_point(point.local_p1)
                                + c2.position().transform_point(point.local_p2))
                                * 0.5;
                            self.normal_impulse += lambda_n;
                            self.weighted_point += vector_from_rapier(world) * lambda_n;
                            self.weighted_distance += point.dist * lambda_n;
                            if self.body.is_none_or(|(_, best)| lambda_n > best) {
                                self.body = Some((tool.body, lambda_n));
                            }
                        }
                    }
                }
            }
        }
    }

    /// The mean contact point of the step (base frame) and the body carrying the point with the
    /// largest normal impulse, when there was a normal impulse.
    pub(crate) fn contact_point(&self) -> Option<(usize, Vector3<f64>)> {
        match self.body {
            Some((body, _)) if self.normal_impulse > 0.0 => {
                Some((body, self.weighted_point / self.normal_impulse))
            }
            _ => None,
        }
    }

    /// Turns the sums of the completed plant step of length `dt` into the contact state, with
    /// `velocity` the velocity of the contact point (zero without contact).
    pub(crate) fn finish(&mut self, dt: f64, velocity: Vector3<f64>) {
        let mut state = ContactState::default();
        if self.normal_impulse > 0.0 {
            state.active = true;
            state.point = self.weighted_point / self.normal_impulse;
            state.penetration = -self.weighted_distance / self.normal_impulse;
            state.normal_force = self.normal_impulse / dt;
            state.force = -self.impulse_on_tool / dt;
            state.velocity = velocity;
        } else if self.deepest.is_finite() {
            // No normal impulse (hence no friction either): zero force, and the gap.
            state.penetration = -self.deepest;
        }
        self.state = state;
    }
}
