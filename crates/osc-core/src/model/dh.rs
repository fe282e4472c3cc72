//! Serial chains from Denavit–Hartenberg tables (§1.2 of the notes).
//!
//! Two conventions are supported:
//!
//! * [`from_modified_dh`]: the modified (Craig) convention of the notes, eq. 1.8,
//!   T_(i−1)i = Rx(α_{i−1}) · Tx(a_{i−1}) · Rz(θ_i) · Tz(ρ_i). Link frame i (the Craig frame
//!   R_i) sits on the axis of joint i, so the body frames of the model *are* the Craig frames.
//! * [`from_standard_dh`]: the standard (Paul) convention used by Corke's Robotics Toolbox,
//!   T_(i−1)i = Rz(θ_i) · Tz(d_i) · Tx(a_i) · Rx(α_i). DH frame i sits at the far end of link i,
//!   on the axis of joint i+1; the body frame of the model is the frame right after the motion
//!   of joint i (DH frame i−1 rotated by Rz(q_i) or translated by Tz(q_i)).
//!
//! In both cases the joint variable is added to the constant part of θ_i (revolute) or ρ_i
//! (prismatic), q_i = ε̄_i (θ_i − θ_offset) + ε_i (ρ_i − ρ_offset) (eq. 1.10), and the constant part
//! is folded into the joint placement so that the joint motion X_J(q) is a pure rotation about
//! (translation along) the z axis of the body frame. This works because Rz and Tz commute.
//!
//! Frames: `link0` (the base frame R_0), `link1` … `linkn` (R_1 … R_n of the table's convention)
//! and, when a tool transform is given, `tool` (R_(n+1), with T_n(n+1) of eq. 1.12). Joints are
//! named `joint1` … `jointn`.

use super::{JointKind, JointLimits, Model, ModelBuilder};
use crate::spatial::{SpatialInertia, Transform};
use crate::{OscError, Result};

/// One row of a modified (Craig) Denavit–Hartenberg table, eq. 1.8, with the dynamic
/// parameters of link i.
///
/// The joint variable adds to `theta` (revolute: θ_i = theta + q_i, ρ_i = d) or to `d`
/// (prismatic: ρ_i = d + q_i, θ_i = theta).
#[derive(Debug, Clone, PartialEq)]
pub struct DhRow {
    /// α_{i−1}: angle from z_{i−1} to z_i about x_{i−1} (rad).
    pub alpha_prev: f64,
    /// a_{i−1}: distance from z_{i−1} to z_i along x_{i−1} (m).
    pub a_prev: f64,
    /// θ_i at q_i = 0: the constant joint angle of a prismatic joint, the angle offset of a
    /// revolute joint (rad).
    pub theta: f64,
    /// ρ_i (written d_i in most tables) at q_i = 0: the constant offset of a revolute joint, the
    /// offset of a prismatic joint (m).
    pub d: f64,
    /// Revolute (q_i = θ_i − theta) or prismatic (q_i = ρ_i − d).
    pub kind: JointKind,
    /// Inertia of link i expressed in the Craig frame R_i (on the axis of joint i).
    pub inertia: SpatialInertia,
    /// Motor-side rotor inertia J_m (kg·m²); the link side sees G² J_m on A_ii.
    pub rotor_inertia: f64,
    /// Gear ratio G between motor and joint.
    pub gear_ratio: f64,
    /// Joint limits (in q_i, i.e. after removing the offset).
    pub limits: JointLimits,
}

impl DhRow {
    /// A massless revolute row, θ_i = theta_offset + q_i, ρ_i = d, no rotor, no limits.
    pub fn revolute(alpha_prev: f64, a_prev: f64, d: f64, theta_offset: f64) -> Self {
        Self {
            alpha_prev,
            a_prev,
            theta: theta_offset,
            d,
            kind: JointKind::Revolute,
            inertia: SpatialInertia::zero(),
            rotor_inertia: 0.0,
            gear_ratio: 1.0,
            limits: JointLimits::default(),
        }
    }

    /// A massless prismatic row, θ_i = theta, ρ_i = d_offset + q_i, no rotor, no limits.
    pub fn prismatic(alpha_prev: f64, a_prev: f64, theta: f64, d_offset: f64) -> Self {
        Self {
            kind: JointKind::Prismatic,
            ..Self::revolute(alpha_prev, a_prev, d_offset, theta)
        }
    }

    /// The same row with link inertia `inertia` (in the Craig frame R_i).
    pub fn with_inertia(mut self, inertia: SpatialInertia) -> Self {
        self.inertia = inertia;
        self
    }

    /// The same row with motor-side rotor inertia J_m and gear ratio G (armature G² J_m).
    pub fn with_rotor(mut self, rotor_inertia: f64, gear_ratio: f64) -> Self {
        self.rotor_inertia = rotor_inertia;
        self.gear_ratio = gear_ratio;
        self
    }

    /// The same row with joint limits `limits`.
    pub fn with_limits(mut self, limits: JointLimits) -> Self {
        self.limits = limits;
        self
    }

    /// The constant part of T_(i−1)i, the joint placement: eq. 1.8 evaluated at q_i = 0.
    /// Then T_(i−1)i(q_i) = placement · Rz(q_i) (revolute) or placement · Tz(q_i) (prismatic).
    pub fn placement(&self) -> Transform {
        Transform::modified_dh(self.alpha_prev, self.a_prev, self.theta, self.d)
    }

    /// T_(i−1)i(q_i) of eq. 1.8.
    pub fn transform(&self, q: f64) -> Transform {
        match self.kind {
            JointKind::Revolute => {
                Transform::modified_dh(self.alpha_prev, self.a_prev, self.theta + q, self.d)
            }
            JointKind::Prismatic => {
                Transform::modified_dh(self.alpha_prev, self.a_prev, self.theta, self.d + q)
            }
        }
    }
}

/// One row of a standard (Paul) Denavit–Hartenberg table, T_(i−1)i = Rz(θ_i) Tz(d_i) Tx(a_i)
/// Rx(α_i), as in Corke's Robotics Toolbox, with the dynamic parameters of link i.
///
/// The joint variable adds to `theta` (revolute: θ_i = theta + q_i) or to `d` (prismatic:
/// d_i = d + q_i).
#[derive(Debug, Clone, PartialEq)]
pub struct StandardDhRow {
    /// θ_i at q_i = 0: the joint angle (prismatic) or the angle offset (revolute) (rad).
    pub theta: f64,
    /// d_i at q_i = 0: the offset along z_{i−1} (m).
    pub d: f64,
    /// a_i: length of the common normal, along x_i (m).
    pub a: f64,
    /// α_i: twist from z_{i−1} to z_i about x_i (rad).
    pub alpha: f64,
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// Inertia of link i expressed in DH frame i (the frame at the far end of the link, as in
    /// the toolbox: COM r_i and inertia about the COM with axes parallel to frame i).
    pub inertia: SpatialInertia,
    /// Motor-side rotor inertia J_m (kg·m²).
    pub rotor_inertia: f64,
    /// Gear ratio G.
    pub gear_ratio: f64,
    /// Joint limits (in q_i).
    pub limits: JointLimits,
}

impl StandardDhRow {
    /// A massless revolute row, θ_i = theta_offset + q_i, no rotor, no limits.
    pub fn revolute(d: f64, a: f64, alpha: f64, theta_offset: f64) -> Self {
        Self {
            theta: theta_offset,
            d,
            a,
            alpha,
            kind: JointKind::Revolute,
            inertia: SpatialInertia::zero(),
            rotor_inertia: 0.0,
            gear_ratio: 1.0,
            limits: JointLimits::default(),
        }
    }

    /// A massless prismatic row, d_i = d_offset + q_i, no rotor, no limits.
    pub fn prismatic(theta: f64, a: f64, alpha: f64, d_offset: f64) -> Self {
        Self {
            kind: JointKind::Prismatic,
            ..Self::revolute(d_offset, a, alpha, theta)
        }
    }

    /// The same row with link inertia `inertia` (in DH frame i).
    pub fn with_inertia(mut self, inertia: SpatialInertia) -> Self {
        self.inertia = inertia;
        self
    }

    /// The same row with motor-side rotor inertia J_m and gear ratio G (armature G² J_m).
    pub fn with_rotor(mut self, rotor_inertia: f64, gear_ratio: f64) -> Self {
        self.rotor_inertia = rotor_inertia;
        self.gear_ratio = gear_ratio;
        self
    }

    /// The same row with joint limits `limits`.
    pub fn with_limits(mut self, limits: JointLimits) -> Self {
        self.limits = limits;
        self
    }

    /// The constant tail C_i of T_(i−1)i: with the joint motion M(q_i) = Rz(q_i) (revolute) or
    /// Tz(q_i) (prismatic), T_(i−1)i(q_i) = M(q_i) · C_i, because Rz and Tz commute.
    /// C_i maps DH frame i to the body frame of link i.
    pub fn tail(&self) -> Transform {
        let (st, ct) = self.theta.sin_cos();
        let (sa, ca) = self.alpha.sin_cos();
        // Rz(θ) Tz(d) Tx(a) Rx(α)
        let rotation =
            nalgebra::Matrix3::new(ct, -st * ca, st * sa, st, ct * ca, -ct * sa, 0.0, sa, ca);
        Transform::new(
            rotation,
            nalgebra::Vector3::new(self.a * ct, self.a * st, self.d),
        )
    }

    /// T_(i−1)i(q_i) = Rz(θ_i) Tz(d_i) Tx(a_i) Rx(α_i).
    pub fn transform(&self, q: f64) -> Transform {
        let moved = match self.kind {
            JointKind::Revolute => Self {
                theta: self.theta + q,
                ..self.clone()
            },
            JointKind::Prismatic => Self {
                d: self.d + q,
                ..self.clone()
            },
        };
        moved.tail()
    }
}

/// Builds a serial chain from a modified (Craig) Denavit–Hartenberg table: body i is link i
/// with frame R_i and T_(i−1)i(q_i) = Rx(α_{i−1}) Tx(a_{i−1}) Rz(θ_i) Tz(ρ_i) (eq. 1.8); the
/// end-effector frame `tool` is R_(n+1) with the constant T_n(n+1) of eq. 1.12 when given.
///
/// The joint placement is eq. 1.8 at q_i = 0 and the joint motion is Rz(q_i) or Tz(q_i) about the
/// z axis of R_i. Frames `link0` (base), `link1` … `linkn` and `tool`; joints `joint1` … `jointn`.
/// Rotor inertias enter as armature G² J_m.
pub fn from_modified_dh(
    name: impl Into<String>,
    rows: &[DhRow],
    tool: Option<Transform>,
) -> Result<Model> {
    let mut builder = ModelBuilder::new(name);
    builder.add_frame("link0", None, Transform::identity())?;
    for (i, row) in rows.iter().enumerate() {
        check_row(i, &[row.alpha_prev, row.a_prev, row.theta, row.d])?;
        let parent = i.checked_sub(1);
        let body = builder.add_joint(
            format!("joint{}", i + 1),
            row.kind,
            parent,
            row.placement(),
            nalgebra::Vector3::z(),
            row.inertia,
        )?;
        builder.set_rotor(body, row.rotor_inertia, row.gear_ratio)?;
        builder.set_limits(body, row.limits)?;
        builder.add_frame(format!("link{}", i + 1), Some(body), Transform::identity())?;
    }
    if let Some(tool) = tool {
        builder.add_frame("tool", rows.len().checked_sub(1), tool)?;
    }
    builder.build()
}

/// Builds a serial chain from a standard (Paul) Denavit–Hartenberg table, T_(i−1)i(q_i) =
/// Rz(θ_i) Tz(d_i) Tx(a_i) Rx(α_i) (Corke's Robotics Toolbox convention), with the link inertias
/// given in DH frame i as the toolbox does.
///
/// The body frame of link i is DH frame i−1 moved by the joint (Rz(q_i) or Tz(q_i)), so that
/// T_(i−1)i = M(q_i) · C_i with the constant tail C_i = [`StandardDhRow::tail`]. Body i's joint
/// placement is C_(i−1) (identity for the first joint), its inertia is the row inertia moved by
/// C_i, and the frame `link{i}` (DH frame i) sits at C_i on body i. `link0` is the base frame;
/// `tool` is placed at C_n · tool on the last body.
pub fn from_standard_dh(
    name: impl Into<String>,
    rows: &[StandardDhRow],
    tool: Option<Transform>,
) -> Result<Model> {
    let mut builder = ModelBuilder::new(name);
    builder.add_frame("link0", None, Transform::identity())?;
    let mut placement = Transform::identity();
    for (i, row) in rows.iter().enumerate() {
        check_row(i, &[row.theta, row.d, row.a, row.alpha])?;
        let tail = row.tail();
        let body = builder.add_joint(
            format!("joint{}", i + 1),
            row.kind,
            i.checked_sub(1),
            placement,
            nalgebra::Vector3::z(),
            row.inertia.transformed(&tail),
        )?;
        builder.set_rotor(body, row.rotor_inertia, row.gear_ratio)?;
        builder.set_limits(body, row.limits)?;
        builder.add_frame(format!("link{}", i + 1), Some(body), tail)?;
        placement = tail;
    }
    if let Some(tool) = tool {
        let body = rows.len().checked_sub(1);
        builder.add_frame("tool", body, placement * tool)?;
    }
    builder.build()
}

fn check_row(index: usize, values: &[f64]) -> Result<()> {
    if values.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(OscError::InvalidModel(format!(
            "DH row {} (joint{}) holds a non-finite parameter",
            index,
            index + 1
        )))
    }
}
