use nalgebra::{Matrix3, Unit, Vector3};

use crate::spatial::{SpatialMotion, Transform};

/// Revolute or prismatic: ε_i = 0 or 1 of eq. 1.9.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    Revolute,
    Prismatic,
}

impl JointKind {
    /// ε_i of eq. 1.9: 0 for revolute, 1 for prismatic.
    pub fn epsilon(self) -> f64 {
        match self {
            JointKind::Revolute => 0.0,
            JointKind::Prismatic => 1.0,
        }
    }
}

/// The joint axis in the joint frame, with the coordinate axes singled out so that the joint
/// transform costs a few multiplications.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum JointAxis {
    X,
    Y,
    Z,
    General(Unit<Vector3<f64>>),
}

impl JointAxis {
    /// From any non-zero vector (normalised; ±x, ±y, ±z keep the fast path only for +).
    pub fn from_vector(v: Vector3<f64>) -> Option<Self> {
        let n = v.norm();
        if !n.is_finite() || n < 1e-12 {
            return None;
        }
        let u = v / n;
        Some(if u == Vector3::x() {
            JointAxis::X
        } else if u == Vector3::y() {
            JointAxis::Y
        } else if u == Vector3::z() {
            JointAxis::Z
        } else {
            JointAxis::General(Unit::new_unchecked(u))
        })
    }

    /// The unit vector.
    #[inline]
    pub fn vector(&self) -> Vector3<f64> {
        match self {
            JointAxis::X => Vector3::x(),
            JointAxis::Y => Vector3::y(),
            JointAxis::Z => Vector3::z(),
            JointAxis::General(u) => u.into_inner(),
        }
    }

    /// a · v: one component of v for a coordinate axis.
    #[inline]
    pub fn dot(&self, v: &Vector3<f64>) -> f64 {
        match self {
            JointAxis::X => v.x,
            JointAxis::Y => v.y,
            JointAxis::Z => v.z,
            JointAxis::General(u) => u.dot(v),
        }
    }

    /// R a: one column of R for a coordinate axis.
    #[inline]
    pub fn rotated(&self, r: &Matrix3<f64>) -> Vector3<f64> {
        match self {
            JointAxis::X => r.column(0).into_owned(),
            JointAxis::Y => r.column(1).into_owned(),
            JointAxis::Z => r.column(2).into_owned(),
            JointAxis::General(u) => r * u.into_inner(),
        }
    }

    /// `r · Rot(axis, angle)` without forming Rot for the coordinate axes.
    #[inline(always)]
    pub(crate) fn rotate_right(&self, r: &Matrix3<f64>, s: f64, c: f64) -> Matrix3<f64> {
        let (c0, c1, c2) = (r.column(0), r.column(1), r.column(2));
        match self {
            JointAxis::Z => {
                Matrix3::from_columns(&[c0 * c + c1 * s, c1 * c - c0 * s, c2.into_owned()])
            }
            JointAxis::X => {
                Matrix3::from_columns(&[c0.into_owned(), c1 * c + c2 * s, c2 * c - c1 * s])
            }
            JointAxis::Y => {
                Matrix3::from_columns(&[c0 * c - c2 * s, c1.into_owned(), c2 * c + c0 * s])
            }
            JointAxis::General(u) => {
                let k = crate::spatial::skew(u);
                r * (Matrix3::identity() + k * s + k * k * (1.0 - c))
            }
        }
    }
}

/// Position, velocity and effort limits of a joint. Unbounded entries are ±∞.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimits {
    pub lower: f64,
    pub upper: f64,
    pub velocity: f64,
    pub effort: f64,
}

impl Default for JointLimits {
    fn default() -> Self {
        Self {
            lower: f64::NEG_INFINITY,
            upper: f64::INFINITY,
            velocity: f64::INFINITY,
            effort: f64::INFINITY,
        }
    }
}

/// A one-dof joint: it moves its body relative to its parent body.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    pub name: String,
    pub kind: JointKind,
    /// Axis in the joint frame.
    pub axis: JointAxis,
    /// Placement of the joint frame in the parent body frame at q_i = 0.
    pub placement: Transform,
    pub limits: JointLimits,
    /// Rotor inertia reflected to the link side, G² J_m (kg·m² or kg), added to A_ii.
    pub armature: f64,
    /// Viscous friction coefficient (link side), for simulation; not part of A, b, g.
    pub damping: f64,
    /// Coulomb friction (link side), for simulation; not part of A, b, g.
    pub friction: f64,
}

impl Joint {
    /// Transform from the parent body frame to this body frame at joint position `q`:
    /// placement · X_J(q).
    #[inline(always)]
    pub fn transform(&self, q: f64) -> Transform {
        match self.kind {
            JointKind::Revolute => {
                let (s, c) = super::sin_cos(q);
                Transform::new(
                    self.axis.rotate_right(&self.placement.rotation, s, c),
                    self.placement.translation,
                )
            }
            JointKind::Prismatic => Transform::new(
                self.placement.rotation,
                self.placement.translation + self.placement.rotation * (self.axis.vector() * q),
            ),
        }
    }

    /// Motion subspace S_i (in the joint frame): [axis; 0] for revolute, [0; axis] for prismatic.
    #[inline]
    pub fn motion_subspace(&self) -> SpatialMotion {
        match self.kind {
            JointKind::Revolute => SpatialMotion::new(self.axis.vector(), Vector3::zeros()),
            JointKind::Prismatic => SpatialMotion::new(Vector3::zeros(), self.axis.vector()),
        }
    }
}
