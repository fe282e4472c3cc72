//! Conversions between osc's nalgebra types and rapier's glam types.
//!
//! rapier 0.36 exposes glam (`DVec3`, `DQuat`, `DPose3`) in its public API and nalgebra 0.35 in
//! its multibody internals (mass matrix, Jacobians, generalized velocities), see
//! `../shared/notes/crates.md` §2. These helpers are written out by hand (a handful of
//! component copies) so that they do not depend on which glam ↔ nalgebra `From` impls a
//! feature of some other crate happens to switch on.

use nalgebra::{Matrix3, Quaternion, Rotation3, UnitQuaternion, Vector3};
use osc_core::spatial::Transform;
use rapier3d_f64::math::{Pose, Rotation, Vector};

/// nalgebra vector → rapier (glam) vector.
#[inline]
pub fn vector_to_rapier(v: &Vector3<f64>) -> Vector {
    Vector::new(v.x, v.y, v.z)
}

/// rapier (glam) vector → nalgebra vector.
#[inline]
pub fn vector_from_rapier(v: Vector) -> Vector3<f64> {
    Vector3::new(v.x, v.y, v.z)
}

/// Rotation matrix S (columns: the child axes in the parent frame, eq. 1.1) → rapier unit
/// quaternion. `s` must be a rotation (orthonormal, det +1).
pub fn rotation_to_rapier(s: &Matrix3<f64>) -> Rotation {
    let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(*s));
    Rotation::from_xyzw(q.i, q.j, q.k, q.w)
}

/// rapier unit quaternion → rotation matrix S.
pub fn rotation_from_rapier(r: Rotation) -> Matrix3<f64> {
    UnitQuaternion::new_normalize(Quaternion::new(r.w, r.x, r.y, r.z))
        .to_rotation_matrix()
        .into_inner()
}

/// osc [`Transform`] (p = S p′ + d, eq. 1.4) → rapier pose (same convention: rotation, then
/// translation).
pub fn transform_to_rapier(t: &Transform) -> Pose {
    Pose::from_parts(
        vector_to_rapier(&t.translation),
        rotation_to_rapier(&t.rotation),
    )
}

/// rapier pose → osc [`Transform`].
pub fn transform_from_rapier(p: &Pose) -> Transform {
    Transform::new(
        rotation_from_rapier(p.rotation),
        vector_from_rapier(p.translation),
    )
}
