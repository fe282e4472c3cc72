//! Compliant contact of a tool point with a plane (the environment of §4.4.4).
//!
//! The tool point is the origin of a model frame (e.g. a tool-centre frame). With n the unit
//! normal of the plane (pointing out of the surface, into free space), p the tool point and
//! p0 a point of the plane, the penetration is δ = (p0 − p)·n. With v = J_v q̇ the velocity of
//! the tool point, v_n = v·n and v_t = v − v_n n:
//!
//! * **normal force** (on the tool, along n): f_n = max(0, k_n δ − d_n v_n) when δ > 0, else 0.
//!   A spring–damper that only pushes: it never pulls the tool towards the surface, also while
//!   the tool leaves the surface faster than the spring relaxes.
//! * **friction** (on the tool, tangential): f_t = −μ f_n tanh(|v_t|/v_s) v_t/|v_t| (regularised
//!   Coulomb friction, 0 at v_t = 0; at most μ f_n). Near v_t = 0 it acts as a tangential
//!   damper of coefficient μ f_n / v_s, so v_s must not be too small for the step: explicit
//!   integration is stable while h μ f_n / (v_s m_eff) ≲ 2, m_eff the tool's effective mass.
//!
//! The force of the plane on the tool, F_p = f_n n + f_t, acts on the arm as the joint torques
//! J_vᵀ F_p, J_v the point Jacobian (linear rows of eq. 2.14) of the tool point. The force
//! reported as **the contact force** is the one of eq. 4.49, F_contact = −F_p: the force that
//! the tool exerts on the environment, so that at a static equilibrium
//! Γ − g(q) = J_vᵀ F_contact (eq. 4.49 with ϑ̇ = 0, ϑ = 0, Γ = J_0ᵀ F_0 of eq. 4.53).
//! The contact is a point contact: it transmits no moment about the tool point.

use nalgebra::{Unit, Vector3};
use osc_core::kinematics::point_jacobian;
use osc_core::{Data, FrameId, Model};

use crate::error::{Result, SimError, check_non_negative, check_positive};

/// A plane: a point on it and its unit normal (pointing out of the surface, into free space).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plane {
    point: Vector3<f64>,
    normal: Unit<Vector3<f64>>,
}

impl Plane {
    /// The plane through `point` with normal `normal` (normalised; must be non-zero and finite).
    pub fn new(point: Vector3<f64>, normal: Vector3<f64>) -> Result<Self> {
        crate::error::check_vector("point", point.as_slice(), 3)?;
        crate::error::check_vector("normal", normal.as_slice(), 3)?;
        let norm = normal.norm();
        if !(norm > 1e-12) {
            return Err(SimError::InvalidParameter {
                name: "normal",
                reason: "must be non-zero".into(),
            });
        }
        Ok(Self {
            point,
            normal: Unit::new_unchecked(normal / norm),
        })
    }

    /// The horizontal plane z = `height` with normal +z.
    pub fn horizontal(height: f64) -> Result<Self> {
        Self::new(Vector3::new(0.0, 0.0, height), Vector3::z())
    }

    /// A point on the plane.
    pub fn point(&self) -> &Vector3<f64> {
        &self.point
    }

    /// The unit normal (out of the surface).
    pub fn normal(&self) -> &Unit<Vector3<f64>> {
        &self.normal
    }

    /// Signed distance of `p` from the plane (positive on the free side).
    pub fn signed_distance(&self, p: &Vector3<f64>) -> f64 {
        (p - self.point).dot(&self.normal)
    }
}

/// Stiffness, damping and friction of the contact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactParameters {
    /// Normal stiffness k_n (N/m), > 0.
    pub stiffness: f64,
    /// Normal damping d_n (N·s/m), ≥ 0.
    pub damping: f64,
    /// Coulomb friction coefficient μ, ≥ 0.
    pub friction_coefficient: f64,
    /// Velocity scale v_s of the tanh friction regularisation (m/s), > 0.
    pub slip_velocity: f64,
}

impl Default for ContactParameters {
    /// k_n = 10⁴ N/m, d_n = 100 N·s/m, μ = 0.5, v_s = 0.01 m/s.
    fn default() -> Self {
        Self {
            stiffness: 1.0e4,
            damping: 100.0,
            friction_coefficient: 0.5,
            slip_velocity: 0.01,
        }
    }
}

impl ContactParameters {
    /// Checks the ranges.
    pub fn validate(&self) -> Result<()> {
        check_positive("stiffness", self.stiffness)?;
        check_non_negative("damping", self.damping)?;
        check_non_negative("friction_coefficient", self.friction_coefficient)?;
        check_positive("slip_velocity", self.slip_velocity)
    }
}

/// The contact at one state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactState {
    /// True when the tool point penetrates the plane (δ > 0).
    pub active: bool,
    /// Penetration δ (m), positive inside the plane (the negated signed distance).
    pub penetration: f64,
    /// The tool point in the base frame.
    pub point: Vector3<f64>,
    /// Velocity of the tool point in the base frame.
    pub velocity: Vector3<f64>,
    /// Normal force magnitude f_n ≥ 0 (N).
    pub normal_force: f64,
    /// F_contact of eq. 4.49: the force of the tool on the environment, base frame (N).
    /// The plane pushes on the tool with −`force`.
    pub force: Vector3<f64>,
}

impl Default for ContactState {
    fn default() -> Self {
        Self {
            active: false,
            penetration: 0.0,
            point: Vector3::zeros(),
            velocity: Vector3::zeros(),
            normal_force: 0.0,
            force: Vector3::zeros(),
        }
    }
}

/// A tool point of a model in compliant contact with a plane.
#[derive(Debug, Clone, PartialEq)]
pub struct PlaneContact {
    frame: FrameId,
    body: Option<usize>,
    point_in_body: Vector3<f64>,
    plane: Plane,
    parameters: ContactParameters,
}

impl PlaneContact {
    /// The origin of model frame `tool_frame` against `plane`.
    pub fn new(
        model: &Model,
        tool_frame: &str,
        plane: Plane,
        parameters: ContactParameters,
    ) -> Result<Self> {
        parameters.validate()?;
        let frame = model.frame_id(tool_frame)?;
        let f = model.frame(frame)?;
        Ok(Self {
            frame,
            body: f.body,
            point_in_body: f.placement.translation,
            plane,
            parameters,
        })
    }

    /// The tool frame.
    pub fn frame(&self) -> FrameId {
        self.frame
    }

    /// The plane.
    pub fn plane(&self) -> &Plane {
        &self.plane
    }

    /// The parameters.
    pub fn parameters(&self) -> &ContactParameters {
        &self.parameters
    }

    /// The contact at (q, q̇); when `tau` is given, adds the joint torques J_vᵀ F_p of the plane's
    /// force on the tool to it. Uses `data` as workspace (body poses and `data.jacobian`); no
    /// allocation.
    pub fn evaluate(
        &self,
        model: &Model,
        data: &mut Data,
        q: &[f64],
        qd: &[f64],
        tau: Option<&mut [f64]>,
    ) -> Result<ContactState> {
        crate::error::check_vector("qd", qd, model.dof())?;
        let jac = point_jacobian(model, data, q, self.body, &self.point_in_body)?;
        let mut v = Vector3::zeros();
        for (c, &w) in qd.iter().enumerate() {
            v += jac.fixed_view::<3, 1>(0, c) * w;
        }
        let point = match self.body {
            Some(b) => data.body_poses[b].transform_point(&self.point_in_body),
            None => self.point_in_body,
        };
        let n = self.plane.normal.into_inner();
        let penetration = -self.plane.signed_distance(&point);
        let mut state = ContactState {
            active: penetration > 0.0,
            penetration,
            point,
            velocity: v,
            ..ContactState::default()
        };
        if !state.active {
            return Ok(state);
        }
        let p = &self.parameters;
        let v_n = v.dot(&n);
        let f_n = (p.stiffness * penetration - p.damping * v_n).max(0.0);
        let v_t = v - n * v_n;
        let speed = v_t.norm();
        // tanh(s/v_s)/s, continuous at s = 0 where it tends to 1/v_s.
        let x = speed / p.slip_velocity;
        let gain = if x < 1e-8 {
            1.0 / p.slip_velocity
        } else {
            x.tanh() / speed
        };
        let on_tool = n * f_n - v_t * (p.friction_coefficient * f_n * gain);
        state.normal_force = f_n;
        state.force = -on_tool;
        if let Some(tau) = tau {
            let jac = &data.jacobian;
            for (c, t) in tau.iter_mut().enumerate() {
                *t += jac.fixed_view::<3, 1>(0, c).dot(&on_tool);
            }
        }
        Ok(state)
    }
}
