//! Chapter 6 of the notes: the inertial properties of a manipulator at an operational point —
//! effective mass and inertia, their extremes over directions, and the ellipsoid and belted
//! ellipsoid that draw them.
//!
//! # The matrices
//!
//! Everything is read off Λ0⁻¹ = J0 A⁻¹ J0ᵀ (6 × 6, [v; ω] rows in the base frame), which
//! always exists (Hogan's matrix; Λ0 itself does not at a singularity). With
//! J0 = [J_v; J_ω] (eq. 6.6) its blocks are (eq. 6.7)
//!
//! ```text
//! Λ0⁻¹ = [ Λ_v⁻¹    Λ̄_vω  ]     Λ_v⁻¹ = J_v A⁻¹ J_vᵀ  (6.1)
//!        [ Λ̄_vωᵀ   Λ_ω⁻¹ ]     Λ_ω⁻¹ = J_ω A⁻¹ J_ωᵀ  (6.2)
//!                               Λ̄_vω  = J_v A⁻¹ J_ωᵀ
//! ```
//!
//! Λ_v is the inverse of the linear block of Λ0⁻¹ — the inertia of the *position* task, the
//! orientation left free — not the linear block of Λ0 (which is the inertia felt with the
//! orientation held). By the Schur complement \[Λ0\]_vv = (Λ_v⁻¹ − Λ̄_vω Λ_ω Λ̄_vωᵀ)⁻¹ ⪰ Λ_v,
//! so m_u(Λ_v) ≤ uᵀ Λ_v u ≤ uᵀ \[Λ0\]_vv u (the first by Cauchy–Schwarz).
//!
//! # Effective mass and inertia (§6.2)
//!
//! ```text
//! 1/m_u(Λ_v) = uᵀ Λ_v⁻¹ u   (6.3)      1/I_u(Λ_ω) = uᵀ Λ_ω⁻¹ u   (6.4)
//! σ_w(Λ0)    = 1/(wᵀ Λ0⁻¹ w)   (6.5, w a unit 6-vector: mixes units)
//! ```
//!
//! From rest and without gravity, a unit force along u applied at the point (Γ = J_vᵀ u)
//! accelerates it along u by 1/m_u; a unit moment about u (Γ = J_ωᵀ u) by 1/I_u rad/s². The
//! extremes over the directions are the eigen-pairs of the 3 × 3 blocks: the smallest effective
//! mass 1/λ_max along the eigenvector of the largest eigenvalue of Λ_v⁻¹, the largest 1/λ_min
//! ([`PrincipalAxes`]).
//!
//! # Ellipsoid and belted ellipsoid (§6.4)
//!
//! The ellipsoid vᵀ Λ⁻¹ v = 1 has radius √m_u along u. The belted ellipsoid moves each of its
//! points v to w = ‖v‖ v (Fig. 6.3), so its radius along u is ‖v‖² = m_u itself, and its
//! equation is (6.8)
//!
//! ```text
//! wᵀ Λ⁻¹ w / √(wᵀ w) = 1.
//! ```
//!
//! The sentence before (6.8) says this comes from replacing v by v/√(vᵀv); that substitution
//! gives vᵀΛ⁻¹v / vᵀv = 1, a condition on the direction only (no surface). The substitution that
//! gives (6.8) is v → v/√‖v‖ (the inverse of w = ‖v‖ v). The tests check the construction
//! (w = ‖v‖ v, (6.8), radius m_u), not the sentence.
//!
//! Both surfaces are built on one latitude/longitude [`DirectionGrid`] of unit vectors u, the
//! vertex along u at radius r(u) = √m_u or m_u ([`ellipsoid_surface`]); [`sphere_map`] gives
//! m_u on the same grid.
//!
//! # What is here
//!
//! * [`InertialProperties`]: the workspace of one frame (and optional point on it): Λ0⁻¹ from the
//!   LᵀDL factor of A ([`InertialProperties::update`]) or from q alone by the O(n) recursion of
//!   [`crate::operational::recursive_inverse_inertia()`]
//!   ([`InertialProperties::update_from_configuration`]), its blocks and every quantity above.
//! * The same quantities from a given 3 × 3 Λ⁻¹ block: [`effective_mass_from_inverse`],
//!   [`effective_inertia_from_inverse`], [`principal_axes_from_inverse`], [`sphere_map`],
//!   [`ellipsoid_surface`]; σ_w from a 6 × 6 Λ0⁻¹: [`effective_inertial_property_from_inverse`].

mod directions;
mod effective;
mod ellipsoid;
mod principal;
mod properties;

pub use directions::DirectionGrid;
pub use effective::{
    effective_inertia_from_inverse, effective_inertial_property_from_inverse,
    effective_mass_from_inverse,
};
pub use ellipsoid::{EllipsoidKind, ellipsoid_surface, sphere_map};
pub use principal::{PrincipalAxes, principal_axes_from_inverse};
pub use properties::{InertialBlock, InertialProperties};
