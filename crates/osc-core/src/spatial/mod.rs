//! Chapter 1 of the notes: spatial descriptions.
//!
//! * [`Transform`]: rotation + translation, the homogeneous transformation of eq. 1.5 with the
//!   closed-form inverse of eq. 1.6.
//! * [`SpatialMotion`], [`SpatialForce`], [`SpatialInertia`]: the 6-d vectors and the rigid-body
//!   inertia used by the recursive algorithms of chapter 3 (Featherstone's spatial algebra, with
//!   the angular part first).
//! * [`representation`]: position and orientation representations (Cartesian, cylindrical,
//!   spherical; direction cosines, ZXZ Euler angles, Euler parameters) and their matrices E(x) and
//!   E⁺(x) of chapter 2.
//! * [`rotation_vector`]: θ û = log R, the inverse of the exponential map.

mod force;
mod inertia;
mod motion;
pub mod representation;
mod rotation_vector;
mod skew;
mod transform;

pub use force::SpatialForce;
pub use inertia::SpatialInertia;
pub use motion::SpatialMotion;
pub use rotation_vector::rotation_vector;
pub(crate) use rotation_vector::rotation_vector_unchecked;
pub use skew::skew;
pub use transform::Transform;
