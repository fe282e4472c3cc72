//! Helpers shared by the integration tests of `osc-core`. Each test binary includes this
//! directory module with `mod support;` (a directory, so that cargo does not build it as a
//! test of its own) and uses the part it needs, hence `allow(dead_code)`.
//!
//! * [`counting_allocator`]: a per-thread counting global allocator, installed only by the
//!   binaries that count allocations.
//! * [`rng`]: seeded SplitMix64 and xorshift64* generators.
//! * [`property`]: a proptest driver that reports the worst error of a run.
//! * [`random_robot`]: random chains and trees (`RobotSpec`) with valid inertias.
//! * [`bodies`]: closed-form inertias (box, rod).
//! * [`control`]: a controller's tick from a bare (q, q̇); sensed wrenches at a frame.
//! * [`finite_difference`]: central differences (displaced configurations, the Jacobian of a
//!   pose by differences of forward kinematics).
//! * [`coordinates`]: the lists of representations, angle wrap-around.
//! * [`dynamics`]: owned results of the algorithms (A(q)).
//! * [`model_files`]: paths to and loading of `models/*.urdf`.
//! * [`puma560`]: published PUMA 560 reference values.
//! * [`strategies`]: proptest strategies for rotations and vectors.

#![allow(dead_code)]

pub mod bodies;
pub mod control;
pub mod coordinates;
pub mod counting_allocator;
pub mod dynamics;
pub mod finite_difference;
pub mod model_files;
pub mod property;
pub mod puma560;
pub mod random_robot;
pub mod rng;
pub mod strategies;
