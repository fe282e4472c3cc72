//! The load model of §8.1: the kinetic energy matrix of a rigid load at its centre of mass
//! (eq. 8.2), transported to an operational point (eq. 8.3–8.4), in a representation
//! (eq. 8.6), and the load's centrifugal/Coriolis and gravity forces μ_L, p_L at that point.
//!
//! # The transport (eq. 8.3–8.4)
//!
//! Let r be the vector from the operational point x to the centre of mass c of the load. For a
//! rigid body the velocity of c is v_c = v + ω × r = v − r̂ ω, so
//!
//! ```text
//! [v_c; ω] = [I  −r̂; 0  I] [v; ω],
//! T = ½ m |v − r̂ω|² + ½ ωᵀ I_C ω
//!   = ½ [v; ω]ᵀ [ m I     −m r̂          ] [v; ω]                      (eq. 8.4)
//!               [ m r̂     I_C + m r̂ᵀ r̂  ]
//! ```
//!
//! (−m r̂ᵀ = m r̂, and I_C + m r̂ᵀ r̂ is the inertia about x, the parallel-axis theorem.)
//! **Misprint:** eq. 8.3 is printed as v = v_c + r̂ ω_c; with r from x to the centre of mass,
//! as the text defines it, the relation is v = v_c − r̂ ω (equivalently v_c = v + r̂ ω), and
//! eq. 8.4 as printed is the matrix of that corrected relation. The tests check eq. 8.4
//! against the kinetic energy of the rigid body ([`SpatialInertia::kinetic_energy`]).
//!
//! # The load's dynamics at x
//!
//! Newton–Euler for the load, with the classical acceleration a of x and α = ω̇:
//! a_c = a + α × r + ω × (ω × r), f = m (a_c − g0), n_x = I_C α + ω × I_C ω + r × f, so
//! the wrench [f; n_x] that must act on the load at x is
//!
//! ```text
//! F_L = Λ_L(0) [a; α] + μ_L + p_L,
//! μ_L = [ m ω × (ω × r);  ω × I_C ω + m r × (ω × (ω × r)) ],
//! p_L = [ −m g0;  −m r × g0 ]          (g0: the gravity acceleration, e.g. (0, 0, −9.81)).
//! ```
//!
//! These are the μ_L and p_L of eq. 8.10–8.11.
//!
//! # Lemma 3 (eq. 8.7) and Lemma 4 (eq. 8.17)
//!
//! The kinetic energy of effector and load is the sum of the two quadratic forms in the same
//! operational velocities, so Λ_effector+load = Λ_effector + Λ_L (eq. 8.7); in joint space,
//! A_arm+load = A_arm + Jᵀ Λ_L J (eq. 8.17, [`super::redundant`]). The tests compare both with
//! the arm model whose last body carries the load ([`crate::Model::map_inertias`]).
//!
//! # Representations (eq. 8.6)
//!
//! Λ_L(x) = E⁻ᵀ Λ_L(0) E⁻¹ is the transformation of any Λ0 to a representation x of the
//! configuration: [`crate::operational::representation_inertia::task_inertia_in_representation`]
//! applied to [`load_inertia_at_point`] (one home for eq. 4.45 / 8.6).

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

use crate::spatial::{SpatialInertia, skew};

/// Λ_L(C) = diag(m I, I_C) (eq. 8.2): the kinetic energy matrix of the load for the velocities
/// [v_c; ω] of its centre of mass, with the rotational inertia I_C about the centre of mass
/// (in the axes the velocities are expressed in).
pub fn load_inertia_at_com(mass: f64, inertia_com: &Matrix3<f64>) -> Matrix6<f64> {
    let mut out = Matrix6::zeros();
    out.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&(Matrix3::identity() * mass));
    out.fixed_view_mut::<3, 3>(3, 3).copy_from(inertia_com);
    out
}

/// The velocity transform of eq. 8.3 (corrected sign, module docs): [v_c; ω] = T [v; ω] with
/// T = [I −r̂; 0 I], r the vector from the operational point to the centre of mass.
pub fn com_velocity_transform(r: &Vector3<f64>) -> Matrix6<f64> {
    let mut t = Matrix6::identity();
    t.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-skew(r)));
    t
}

/// Λ_L(0) of eq. 8.4 for velocities [v; ω] of the operational point: Tᵀ Λ_L(C) T with T of
/// [`com_velocity_transform`], in closed form
/// `[[m I, −m r̂], [m r̂, I_C + m r̂ᵀ r̂]]`.
pub fn load_inertia_transported(
    mass: f64,
    inertia_com: &Matrix3<f64>,
    r: &Vector3<f64>,
) -> Matrix6<f64> {
    let rx = skew(r);
    let mut out = Matrix6::zeros();
    out.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&(Matrix3::identity() * mass));
    out.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-mass * rx));
    out.fixed_view_mut::<3, 3>(3, 0).copy_from(&(mass * rx));
    out.fixed_view_mut::<3, 3>(3, 3)
        .copy_from(&(inertia_com + mass * rx.transpose() * rx));
    out
}

/// Λ_L(0) (eq. 8.4) of a load whose spatial inertia `inertia` is expressed in a frame whose
/// origin is the operational point, re-expressed in axes rotated by `rotation` (the frame's
/// orientation in those axes, e.g. world_R_O). Rows and columns [v; ω].
pub fn load_inertia_at_point(inertia: &SpatialInertia, rotation: &Matrix3<f64>) -> Matrix6<f64> {
    // In the frame's own axes: [[m I, −[h]×], [[h]×, I_o]] with h = m c (I_o = I_C + m ĉᵀ ĉ).
    let h = rotation * inertia.first_moment;
    let hx = skew(&h);
    let i_o = rotation * inertia.inertia_origin * rotation.transpose();
    let mut out = Matrix6::zeros();
    out.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&(Matrix3::identity() * inertia.mass));
    out.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-hx));
    out.fixed_view_mut::<3, 3>(3, 0).copy_from(&hx);
    out.fixed_view_mut::<3, 3>(3, 3).copy_from(&i_o);
    out
}

/// μ_L and p_L at the operational point (module docs): the wrench [f; n] beyond Λ_L(0) [a; α]
/// that moves the load, for its angular velocity `omega`, the vector `r` from x to the centre
/// of mass, the inertia `inertia_com` about the centre of mass (all in the same axes) and the
/// gravity acceleration `gravity`. Returns (μ_L, p_L).
pub fn load_bias_forces(
    mass: f64,
    inertia_com: &Matrix3<f64>,
    r: &Vector3<f64>,
    omega: &Vector3<f64>,
    gravity: &Vector3<f64>,
) -> (Vector6<f64>, Vector6<f64>) {
    let centripetal = omega.cross(&omega.cross(r));
    let f_mu = mass * centripetal;
    let n_mu = omega.cross(&(inertia_com * omega)) + r.cross(&f_mu);
    let f_p = -mass * gravity;
    let n_p = r.cross(&f_p);
    (
        Vector6::new(f_mu.x, f_mu.y, f_mu.z, n_mu.x, n_mu.y, n_mu.z),
        Vector6::new(f_p.x, f_p.y, f_p.z, n_p.x, n_p.y, n_p.z),
    )
}

/// Lemma 3 (eq. 8.7): Λ_effector+load = Λ_effector + Λ_L (both at the same operational point,
/// in the same axes).
pub fn effector_with_load(effector: &Matrix6<f64>, load: &Matrix6<f64>) -> Matrix6<f64> {
    effector + load
}
