//! Random robots built with `ModelBuilder` from one parameter vector per joint, each parameter
//! in [−1, 1]: proptest strategies shrink them, seeded generators fill them
//! ([`random_joint_params`]).
//!
//! Layout of a joint's parameters:
//!
//! | index  | meaning                                                                    |
//! |--------|----------------------------------------------------------------------------|
//! | 0      | joint type ([`Joints::Random`]: prismatic when > 0.4)                      |
//! | 1–5    | joint axis (`random_axis`)                                                 |
//! | 6–9    | placement rotation (`random_rotation`)                                     |
//! | 10–12  | placement translation 0.5 p ([`Joints::PumaLike`]: a = 0.5 p10, d = 0.3 p11) |
//! | 13–23  | body inertia (`random_inertia`)                                            |
//! | 24     | q: π p for revolute joints, 0.5 p for prismatic ones                       |
//! | 25, 26 | q̇ = 2 p, q̈ = 3 p                                                           |
//! | 27     | parent choice ([`Topology::Tree`])                                         |
//! | 28–34  | rotation and translation (0.4 p) of the frame `f{i}` ([`RobotSpec::frames`]) |
//! | 35     | armature 0.5 (p + 1) ([`RobotSpec::armature`])                             |
//!
//! [`BODY_PARAMS`] parameters per joint suffice without frames and armature, [`ALL_PARAMS`]
//! with them.

use std::f64::consts::PI;
use std::ops::RangeInclusive;

use nalgebra::{Matrix3, Vector3};
use osc_core::Model;
use osc_core::model::{JointKind, ModelBuilder};
use osc_core::spatial::{SpatialInertia, Transform};
use proptest::prelude::*;

use super::bodies::box_moments;
use super::rng::UniformSource;

/// Parameters per joint read by [`random_robot`] without frames and armature.
pub const BODY_PARAMS: usize = 28;

/// Parameters per joint read by [`random_robot`] with frames and armature.
pub const ALL_PARAMS: usize = 36;

/// How the bodies hang together.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Topology {
    /// Serial chain: the parent of body i is body i − 1.
    Chain,
    /// The parent of body i is any earlier body, chosen by parameter 27 (the base for body 0).
    Tree,
    /// Two branches off joint 1 (body 0): bodies 1, 3, 5, … and 2, 4, 6, ….
    TwoBranches,
}

impl Topology {
    /// The parent of body `i`, with `choice` = parameter 27.
    pub fn parent(self, i: usize, choice: f64) -> Option<usize> {
        match (self, i) {
            (_, 0) => None,
            (Topology::Chain, _) => Some(i - 1),
            (Topology::Tree, _) => Some((((choice + 1.0) / 2.0 * i as f64) as usize).min(i - 1)),
            (Topology::TwoBranches, _) => Some(i.saturating_sub(2)),
        }
    }
}

/// The joints and their placements.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Joints {
    /// Revolute or prismatic joints, arbitrary or coordinate axes, random placements.
    Random,
    /// A PUMA-like arm: revolute joints about z placed by modified DH (eq. 1.8) with the twists
    /// 0, −π/2, 0, −π/2, π/2, −π/2 (repeated every six joints) and random lengths and offsets.
    PumaLike,
}

/// What [`random_robot`] builds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotSpec {
    /// How the bodies hang together.
    pub topology: Topology,
    /// The joints and their placements.
    pub joints: Joints,
    /// A frame `f{i}` at a random placement on every body i, and a frame `fixed` on the base.
    pub frames: bool,
    /// A link-side rotor inertia on every joint.
    pub armature: bool,
}

impl RobotSpec {
    /// The parameters per joint this spec reads.
    pub fn params_per_joint(&self) -> usize {
        if self.frames || self.armature {
            ALL_PARAMS
        } else {
            BODY_PARAMS
        }
    }
}

/// A random robot and a random state.
pub struct RandomRobot {
    pub model: Model,
    pub q: Vec<f64>,
    pub qd: Vec<f64>,
    pub qdd: Vec<f64>,
    /// The rotor inertia set on each joint (all 0 without [`RobotSpec::armature`]).
    pub armature: Vec<f64>,
}

/// `v` normalised, or `fallback` when |v| < 0.1.
fn unit(v: Vector3<f64>, fallback: Vector3<f64>) -> Vector3<f64> {
    let n = v.norm();
    if n < 0.1 { fallback } else { v / n }
}

/// Rotation from axis p[0..3] and angle π p[3].
fn random_rotation(p: &[f64]) -> Matrix3<f64> {
    let axis = unit(Vector3::new(p[0], p[1], p[2]), Vector3::z());
    Transform::rotation_about(&axis, PI * p[3])
}

/// A physically valid inertia from p[0..11]: mass in [0.1, 3], COM within 0.3 of the origin,
/// the principal moments of a solid box of sides in [0.05, 0.55], principal axes rotated at
/// random.
fn random_inertia(p: &[f64]) -> SpatialInertia {
    let mass = 0.1 + 1.45 * (p[0] + 1.0);
    let com = Vector3::new(p[1], p[2], p[3]) * 0.3;
    let side = |x: f64| 0.05 + 0.25 * (x + 1.0);
    let principal = box_moments(mass, [side(p[4]), side(p[5]), side(p[6])]);
    let r = random_rotation(&p[7..11]);
    let inertia = r * Matrix3::from_diagonal(&principal) * r.transpose();
    SpatialInertia::from_com(mass, com, inertia).expect("a box inertia is physical")
}

/// Joint axis from p[0..5]: arbitrary from p[0..3], or a coordinate axis chosen by p[4] when
/// p[3] < −0.6.
fn random_axis(p: &[f64]) -> Vector3<f64> {
    if p[3] < -0.6 {
        match ((p[4] + 1.0) * 1.5) as usize {
            0 => Vector3::x(),
            1 => Vector3::y(),
            _ => Vector3::z(),
        }
    } else {
        unit(Vector3::new(p[0], p[1], p[2]), Vector3::z())
    }
}

/// Builds the robot `spec` from one parameter vector per joint (see the module documentation);
/// each vector needs at least `spec.params_per_joint()` entries.
pub fn random_robot(params: &[Vec<f64>], spec: RobotSpec) -> RandomRobot {
    const PUMA_TWISTS: [f64; 6] = [0.0, -PI / 2.0, 0.0, -PI / 2.0, PI / 2.0, -PI / 2.0];
    let mut builder = ModelBuilder::new("random");
    let (mut q, mut qd, mut qdd, mut armature) = (vec![], vec![], vec![], vec![]);
    for (i, p) in params.iter().enumerate() {
        assert!(
            p.len() >= spec.params_per_joint(),
            "joint {i}: {} parameters, {spec:?} reads {}",
            p.len(),
            spec.params_per_joint()
        );
        let (kind, axis, placement) = match spec.joints {
            Joints::PumaLike => (
                JointKind::Revolute,
                Vector3::z(),
                Transform::modified_dh(PUMA_TWISTS[i % 6], 0.5 * p[10], 0.0, 0.3 * p[11]),
            ),
            Joints::Random => {
                let kind = if p[0] > 0.4 {
                    JointKind::Prismatic
                } else {
                    JointKind::Revolute
                };
                let placement = Transform::new(
                    random_rotation(&p[6..10]),
                    Vector3::new(p[10], p[11], p[12]) * 0.5,
                );
                (kind, random_axis(&p[1..6]), placement)
            }
        };
        let body = builder
            .add_joint(
                format!("j{i}"),
                kind,
                spec.topology.parent(i, p[27]),
                placement,
                axis,
                random_inertia(&p[13..24]),
            )
            .unwrap();
        if spec.frames {
            let frame = Transform::new(
                random_rotation(&p[28..32]),
                Vector3::new(p[32], p[33], p[34]) * 0.4,
            );
            builder
                .add_frame(format!("f{i}"), Some(body), frame)
                .unwrap();
        }
        if spec.armature {
            armature.push(0.5 * (p[35] + 1.0));
            builder.set_armature(body, armature[i]).unwrap();
        } else {
            armature.push(0.0);
        }
        q.push(match kind {
            JointKind::Revolute => PI * p[24],
            JointKind::Prismatic => 0.5 * p[24],
        });
        qd.push(2.0 * p[25]);
        qdd.push(3.0 * p[26]);
    }
    if spec.frames {
        builder
            .add_frame(
                "fixed",
                None,
                Transform::from_translation(Vector3::new(0.1, 0.2, 0.3)),
            )
            .unwrap();
    }
    RandomRobot {
        model: builder.build().unwrap(),
        q,
        qd,
        qdd,
        armature,
    }
}

/// Parameters of `joints` joints, `per_joint` each, uniform in [−1, 1].
pub fn joint_params(
    per_joint: usize,
    joints: RangeInclusive<usize>,
) -> impl Strategy<Value = Vec<Vec<f64>>> {
    prop::collection::vec(prop::collection::vec(-1.0..1.0_f64, per_joint), joints)
}

/// Parameters of `joints` joints, `per_joint` each, uniform in [−1, 1) from `rng` (joint by
/// joint).
pub fn random_joint_params(
    rng: &mut impl UniformSource,
    joints: usize,
    per_joint: usize,
) -> Vec<Vec<f64>> {
    (0..joints).map(|_| rng.vector(per_joint, 1.0)).collect()
}
