//! Λ0⁻¹ = J0 A⁻¹ J0ᵀ (eq. 5.1 for the basic Jacobian) in O(n) by an extended force propagator,
//! without forming or factoring A.
//!
//! Λ0⁻¹ maps a wrench applied at the operational point to the acceleration it produces there
//! from rest (no velocity, no gravity): ϑ̇ = Λ0⁻¹ F (eq. 4.47 with μ = p = 0). The articulated
//! body algorithm computes exactly this response, and written for a symbolic force it gives
//! Λ0⁻¹ as a sum over the joints on the path from the operational body k to the base:
//!
//! 1. Articulated inertias, leaves to base: I^A_i = I_i + Σ_children (I^A_c − U_c D_c⁻¹ U_cᵀ),
//!    U_i = I^A_i S_i, D_i = S_iᵀ U_i + rotor inertia (as in ABA, and as CRBA's A_ii).
//! 2. The force propagator K_i (6 × 6): column j is the articulated-body force at body i caused
//!    by the j-th unit wrench at the operational point. K_k transports the wrench from the
//!    operational point to the common reference point; across joint i the part S_iᵀ K_i is
//!    taken by the joint's own acceleration and the rest is passed on through the articulated
//!    inertia, K_λ(i) = (1 − U_i D_i⁻¹ S_iᵀ) K_i.
//! 3. The forward ABA pass, with the same propagators transposed, adds up the accelerations
//!    at the operational point: Λ0⁻¹ = Σ_{i ∈ path(k)} K_iᵀ S_i D_i⁻¹ S_iᵀ K_i.
//!
//! (This is the extended-force-propagator idea of Wensing, Featherstone and Orin, 2012, for
//! one operational frame; the derivation above follows the ABA directly.) Bodies off the path
//! enter only through the articulated inertias. Written in base-frame coordinates, X and X*
//! drop out of the recursions: the cost is n rigid-inertia transforms, n rank-one updates of
//! 6 × 6 articulated inertias and n_path rank-one updates of the propagator, against CRBA +
//! LᵀDL + J0 + the solves of [`super::TaskDynamics`]; it does not give J̄ = A⁻¹ J0ᵀ Λ, μ or p,
//! for which A's factor is needed anyway. It is the route to Λ0 alone (effective inertia,
//! goal-position control without a null-space task) and a test of the LᵀDL route.
//!
//! Measured (criterion group `inverse_inertia`): on par with the LᵀDL route on the 7-dof Panda
//! (1.41–1.56 µs against 1.43–1.68 µs) and 10–30 % slower on the 6-dof PUMA and UR5. The D_i
//! of the recursion are the pivots of the same LᵀDL factorisation; the full 6 × 6 articulated
//! inertias cost more per body than CRBA's composite rigid inertias (10 parameters), so for a
//! single operational point on a short chain the two routes cost about the same.

use nalgebra::{Matrix6, Vector6};

use crate::error::check_vector;
use crate::kinematics::forward::body_poses_into;
use crate::model::Scratch;
use crate::spatial::skew;
use crate::{Data, FrameId, Model, OscError, Result};

/// Λ0⁻¹(q) = J0 A⁻¹ J0ᵀ (eq. 5.1) of the operational frame `frame` (module docs), rows and
/// columns ordered [v; ω] in the base frame at the frame's origin, like
/// [`crate::kinematics::frame_jacobian`]. O(n); no allocation. Zero for a frame fixed to the
/// base.
///
/// Everything is expressed in the base frame (at its origin), so that no spatial transform is
/// needed across the joints: the body inertias and joint axes are moved there once, after
/// forward kinematics, in `data`'s private scratch (the kinematic state and the joint-space
/// model are left alone). Errors:
/// bad `q`, an unknown frame, a foreign `data`, or [`OscError::SingularMatrix`] when a joint
/// moves no inertia (A singular).
pub fn recursive_inverse_inertia(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    frame: FrameId,
) -> Result<Matrix6<f64>> {
    let f = model.frame(frame)?;
    let Some(body) = f.body else {
        model.check_data(data)?;
        check_vector("q", q, model.dof())?;
        return Ok(Matrix6::zeros());
    };
    recursive_inverse_inertia_at_point(model, data, q, body, &f.placement.translation)
        .map(|(inverse, _)| inverse)
}

/// [`recursive_inverse_inertia`] of the point with coordinates `point` in the frame of body
/// `body`, with the point's position in the base frame at q (for
/// [`crate::inertial::InertialProperties`]). Checks `data`, `q` and `body`.
pub(crate) fn recursive_inverse_inertia_at_point(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    body: usize,
    point: &nalgebra::Vector3<f64>,
) -> Result<(Matrix6<f64>, nalgebra::Vector3<f64>)> {
    model.check_data(data)?;
    check_vector("q", q, model.dof())?;
    if body >= model.dof() {
        return Err(OscError::IndexOutOfRange {
            kind: "body",
            index: body,
            len: model.dof(),
        });
    }
    let data = &mut data.scratch;
    body_poses_into(model, q, &mut data.joint_transforms, &mut data.body_poses);
    articulated_inertias(model, data)?;

    // K_k: unit wrenches [moment; force] at the operational point p (base axes) as spatial
    // forces at the base origin, [M + p × F; F].
    let p = data.body_poses[body].transform_point(point);
    let mut propagator = Matrix6::identity();
    propagator.fixed_view_mut::<3, 3>(0, 3).copy_from(&skew(&p));

    // Ω = Σ K_iᵀ S_i D_i⁻¹ S_iᵀ K_i (angular first), K_λ(i) = K_i − U_i D_i⁻¹ S_iᵀ K_i.
    let mut omega = Matrix6::zeros();
    let mut i = Some(body);
    while let Some(b) = i {
        let s = data.velocities[b].to_vector();
        let w = propagator.tr_mul(&s); // (S_iᵀ K_i)ᵀ
        let d_inv = data.aba_d_inv[b];
        omega.ger(d_inv, &w, &w, 1.0);
        i = model.parents[b];
        if i.is_some() {
            propagator.ger(-d_inv, &data.aba_u[b], &w, 1.0);
        }
    }

    // Angular-first [α; a] ↔ [M; F] to the [v; ω] order of J0.
    let mut out = Matrix6::zeros();
    for (r, rs) in [(0, 3), (3, 0)] {
        for (c, cs) in [(0, 3), (3, 0)] {
            out.fixed_view_mut::<3, 3>(r, c)
                .copy_from(&omega.fixed_view::<3, 3>(rs, cs));
        }
    }
    Ok((out, p))
}

/// Pass 1 of the module docs in base-frame coordinates, from the body poses in `data`: S_i into
/// `data.velocities`, I^A_i into `data.articulated_inertias`, U_i and D_i⁻¹ into `data.aba_u`,
/// `data.aba_d_inv`.
fn articulated_inertias(model: &Model, data: &mut Scratch) -> Result<()> {
    for i in 0..model.dof() {
        let pose = &data.body_poses[i];
        data.velocities[i] = pose.act_motion(&model.joints[i].motion_subspace());
        data.articulated_inertias[i] = model.inertias[i].transformed(pose).to_matrix();
    }
    for i in (0..model.dof()).rev() {
        let ia = data.articulated_inertias[i];
        let s: Vector6<f64> = data.velocities[i].to_vector();
        let u = ia * s;
        let d = s.dot(&u) + model.joints[i].armature;
        if !(d > f64::EPSILON * (1.0 + ia.amax())) {
            return Err(OscError::SingularMatrix {
                what: "joint-space inertia A(q) (a joint moves no inertia)",
            });
        }
        let d_inv = 1.0 / d;
        data.aba_u[i] = u;
        data.aba_d_inv[i] = d_inv;
        if let Some(p) = model.parents[i] {
            // I^A_λ += I^A_i − U_i D_i⁻¹ U_iᵀ (same coordinates: no transform).
            let parent = &mut data.articulated_inertias[p];
            *parent += ia;
            parent.ger(-d_inv, &u, &u, 1.0);
        }
    }
    Ok(())
}
