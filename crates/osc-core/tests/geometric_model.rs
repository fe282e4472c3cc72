//! Tests of `osc_core::kinematics::geometric_model`: x = G(q) (eq. 1.14–1.15), J = E(x) J0
//! (eq. 2.16–2.17) and δx0 = E⁺ δx (eq. 2.37).
//!
//! J is checked against central finite differences of G for every position × orientation
//! representation on a 6-dof chain, at configurations away from the representation
//! singularities; the coordinates themselves against the pose from forward kinematics.

mod support;

use approx::assert_relative_eq;
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use osc_core::kinematics::geometric_model::*;
use osc_core::kinematics::{frame_jacobian, frame_pose};
use osc_core::model::{JointKind, ModelBuilder};
use osc_core::spatial::representation::{
    EulerAngles, EulerParameters, OrientationRepresentation, PositionRepresentation,
};
use osc_core::spatial::{SpatialInertia, Transform};
use osc_core::{FrameId, Model, OscError};
use support::coordinates::{ORIENTATIONS, POSITIONS, wrap_angle};
use support::counting_allocator::{CountingAllocator, allocations_after_warm_up};
use support::finite_difference::shifted;
use support::rng::{SplitMix64, UniformSource};

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

fn body() -> SpatialInertia {
    SpatialInertia::from_com(
        1.0,
        Vector3::new(0.05, 0.0, 0.0),
        Matrix3::from_diagonal(&Vector3::new(0.01, 0.01, 0.01)),
    )
    .unwrap()
}

/// A 6-dof chain with general (non-coordinate) axes, one prismatic joint and offsets in every
/// direction, so that no entry of J is trivially zero. Frame `tool` at an offset on body 6.
fn six_dof_chain() -> (Model, FrameId) {
    let mut b = ModelBuilder::new("chain6");
    // (kind, placement xyz, placement rpy, axis)
    type JointRow = (JointKind, [f64; 3], [f64; 3], [f64; 3]);
    let joints: [JointRow; 6] = [
        (
            JointKind::Revolute,
            [0.0, 0.0, 0.3],
            [0.0, 0.0, 0.0],
            [0.0, 0.0, 1.0],
        ),
        (
            JointKind::Revolute,
            [0.1, 0.0, 0.2],
            [0.3, 0.0, 0.0],
            [0.0, 1.0, 0.0],
        ),
        (
            JointKind::Prismatic,
            [0.4, 0.05, 0.0],
            [0.0, 0.2, 0.0],
            [1.0, 0.2, 0.0],
        ),
        (
            JointKind::Revolute,
            [0.1, 0.0, 0.1],
            [0.0, 0.0, 0.4],
            [1.0, 0.0, 0.3],
        ),
        (
            JointKind::Revolute,
            [0.0, 0.1, 0.2],
            [0.5, 0.0, 0.0],
            [0.0, 1.0, 1.0],
        ),
        (
            JointKind::Revolute,
            [0.1, 0.0, 0.0],
            [0.0, -0.3, 0.0],
            [0.2, 0.3, 1.0],
        ),
    ];
    let mut parent = None;
    for (i, (kind, xyz, rpy, axis)) in joints.iter().enumerate() {
        let j = b
            .add_joint(
                format!("j{i}"),
                *kind,
                parent,
                Transform::from_xyz_rpy(*xyz, *rpy),
                Vector3::from(*axis),
                body(),
            )
            .unwrap();
        parent = Some(j);
    }
    b.add_frame(
        "tool",
        parent,
        Transform::from_xyz_rpy([0.05, 0.02, 0.15], [0.1, -0.2, 0.3]),
    )
    .unwrap();
    let model = b.build().unwrap();
    let tool = model.frame_id("tool").unwrap();
    (model, tool)
}

/// Configurations where every representation is well away from its singular set: ρ > 0.2
/// (cylindrical), ρ sin φ > 0.2 (spherical), sin θ > 0.3 (Euler angles), λ0 > 0.2 (the sign
/// convention λ0 ≥ 0 does not flip within a finite-difference step).
fn regular_configurations(model: &Model, frame: FrameId, count: usize) -> Vec<Vec<f64>> {
    let mut rng = SplitMix64(21);
    let mut data = model.create_data();
    let mut out = Vec::new();
    while out.len() < count {
        let q: Vec<f64> = (0..model.dof()).map(|_| rng.uniform(-1.5, 1.5)).collect();
        let pose = frame_pose(model, &mut data, &q, frame).unwrap();
        let p = pose.translation;
        let rho_xy = p.x.hypot(p.y);
        let s33 = pose.rotation[(2, 2)];
        let sin_theta = (1.0 - s33 * s33).max(0.0).sqrt();
        let lambda0 = EulerParameters::from_rotation(&pose.rotation).unwrap().l0;
        if rho_xy > 0.2 && sin_theta > 0.3 && lambda0 > 0.2 {
            out.push(q);
        }
    }
    out
}

#[test]
fn representation_jacobian_matches_finite_differences_of_the_geometric_model() {
    let (model, tool) = six_dof_chain();
    let n = model.dof();
    let mut data = model.create_data();
    let h = 1e-6;
    let mut worst: f64 = 0.0;
    for q in regular_configurations(&model, tool, 20) {
        for pos in POSITIONS {
            for rot in ORIENTATIONS {
                let m = coordinate_count(pos, rot);
                let mut j = DMatrix::zeros(m, n);
                representation_jacobian(&model, &mut data, &q, tool, pos, rot, &mut j).unwrap();
                let mut fd = DMatrix::zeros(m, n);
                for k in 0..n {
                    let (qp, qm) = (shifted(&q, k, h), shifted(&q, k, -h));
                    let mut xp = [0.0; MAX_COORDINATES];
                    let mut xm = [0.0; MAX_COORDINATES];
                    assert_eq!(
                        geometric_model(&model, &mut data, &qp, tool, pos, rot, &mut xp).unwrap(),
                        m
                    );
                    geometric_model(&model, &mut data, &qm, tool, pos, rot, &mut xm).unwrap();
                    // Every component is taken modulo 2π: harmless for the non-angular ones,
                    // whose differences are tiny.
                    for i in 0..m {
                        fd[(i, k)] = wrap_angle(xp[i] - xm[i]) / (2.0 * h);
                    }
                }
                let err = (&j - &fd).amax();
                worst = worst.max(err);
                assert!(
                    err < 1e-7 * (1.0 + j.amax()),
                    "{pos:?} × {rot:?} at q = {q:?}: |J − J_fd| = {err:e}"
                );
            }
        }
    }
    eprintln!("worst |E J0 − finite differences| = {worst:e}");
}

#[test]
fn geometric_model_coordinates_match_the_pose() {
    let (model, tool) = six_dof_chain();
    let mut data = model.create_data();
    for q in regular_configurations(&model, tool, 5) {
        let pose = frame_pose(&model, &mut data, &q, tool).unwrap();
        let p = pose.translation;
        let r = pose.rotation;
        let mut x = [0.0; MAX_COORDINATES];

        let m = geometric_model(
            &model,
            &mut data,
            &q,
            tool,
            PositionRepresentation::Cartesian,
            OrientationRepresentation::DirectionCosines,
            &mut x,
        )
        .unwrap();
        assert_eq!(m, 12);
        assert_relative_eq!(Vector3::new(x[0], x[1], x[2]), p, epsilon = 1e-15);
        // x_r = (s1; s2; s3), the columns of S (eq. 1.16–1.17).
        assert_relative_eq!(Matrix3::from_column_slice(&x[3..12]), r, epsilon = 1e-15);

        geometric_model(
            &model,
            &mut data,
            &q,
            tool,
            PositionRepresentation::Cylindrical,
            OrientationRepresentation::EulerAngles,
            &mut x,
        )
        .unwrap();
        // (ρ cos θ, ρ sin θ, z) = p.
        assert_relative_eq!(
            Vector3::new(x[0] * x[1].cos(), x[0] * x[1].sin(), x[2]),
            p,
            epsilon = 1e-12
        );
        // S_ψ S_θ S_φ (eq. 1.18) rebuilds S, written out with nalgebra's elementary rotations.
        let z = |a: f64| nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), a).into_inner();
        let xr = |a: f64| nalgebra::Rotation3::from_axis_angle(&Vector3::x_axis(), a).into_inner();
        assert_relative_eq!(z(x[3]) * xr(x[4]) * z(x[5]), r, epsilon = 1e-12);

        geometric_model(
            &model,
            &mut data,
            &q,
            tool,
            PositionRepresentation::Spherical,
            OrientationRepresentation::EulerParameters,
            &mut x,
        )
        .unwrap();
        // (ρ cos θ sin φ, ρ sin θ sin φ, ρ cos φ) = p (§2.1.3).
        let (rho, theta, phi) = (x[0], x[1], x[2]);
        assert_relative_eq!(
            Vector3::new(
                rho * theta.cos() * phi.sin(),
                rho * theta.sin() * phi.sin(),
                rho * phi.cos()
            ),
            p,
            epsilon = 1e-12
        );
        let quaternion = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
            x[3], x[4], x[5], x[6],
        ));
        assert_relative_eq!(
            quaternion.to_rotation_matrix().into_inner(),
            r,
            epsilon = 1e-12
        );
        assert!(x[3] >= 0.0);
    }
}

#[test]
fn basic_displacement_inverts_e() {
    // E⁺ E = I (eq. 2.37–2.39): E⁺ (J δq) = J0 δq for every representation.
    let (model, tool) = six_dof_chain();
    let n = model.dof();
    let mut data = model.create_data();
    let mut rng = SplitMix64(22);
    for q in regular_configurations(&model, tool, 5) {
        let j0 = frame_jacobian(&model, &mut data, &q, tool).unwrap().clone();
        let dq = DVector::from_fn(n, |_, _| rng.uniform(-1.0, 1.0));
        let expected = &j0 * &dq;
        for pos in POSITIONS {
            for rot in ORIENTATIONS {
                let m = coordinate_count(pos, rot);
                let mut j = DMatrix::zeros(m, n);
                representation_jacobian(&model, &mut data, &q, tool, pos, rot, &mut j).unwrap();
                let mut x = [0.0; MAX_COORDINATES];
                geometric_model(&model, &mut data, &q, tool, pos, rot, &mut x).unwrap();
                let dx = &j * &dq;
                let mut dx0 = [0.0; 6];
                basic_displacement(pos, &x[..3], rot, &x[3..m], dx.as_slice(), &mut dx0).unwrap();
                for i in 0..6 {
                    assert_relative_eq!(dx0[i], expected[i], epsilon = 1e-12);
                }
            }
        }
    }
}

#[test]
fn jacobian_from_basic_follows_the_sign_of_the_euler_parameters() {
    // λ and −λ describe the same rotation; E_r(−λ) = −E_r(λ), so J(−λ) = −J(λ) in the rows
    // of x_r, consistent with d(−λ)/dt = −λ̇.
    let (model, tool) = six_dof_chain();
    let n = model.dof();
    let mut data = model.create_data();
    let q = &regular_configurations(&model, tool, 1)[0];
    let pos = PositionRepresentation::Cartesian;
    let rot = OrientationRepresentation::EulerParameters;
    let mut x = [0.0; MAX_COORDINATES];
    geometric_model(&model, &mut data, q, tool, pos, rot, &mut x).unwrap();
    let j0 = frame_jacobian(&model, &mut data, q, tool).unwrap().clone();
    let mut j_plus = DMatrix::zeros(7, n);
    let mut j_minus = DMatrix::zeros(7, n);
    jacobian_from_basic(pos, &x[..3], rot, &x[3..7], &j0, &mut j_plus).unwrap();
    let negated: Vec<f64> = x[3..7].iter().map(|v| -v).collect();
    jacobian_from_basic(pos, &x[..3], rot, &negated, &j0, &mut j_minus).unwrap();
    assert_relative_eq!(j_plus.rows(0, 3), j_minus.rows(0, 3), epsilon = 1e-15);
    assert_relative_eq!(
        j_plus.rows(3, 4).into_owned(),
        -j_minus.rows(3, 4).into_owned(),
        epsilon = 1e-15
    );
    // The Cartesian position rows are the linear rows of J0.
    assert_relative_eq!(
        j_plus.rows(0, 3).into_owned(),
        DMatrix::from(j0.rows(0, 3)),
        epsilon = 1e-15
    );
}

/// A planar arm (joints about z) with a prismatic lift along z at the base axis: its tool frame
/// always has s33 = 1 (Euler angles singular) and its origin stays on the z axis for q1 = 0
/// (cylindrical coordinates singular).
fn singular_chain() -> (Model, FrameId) {
    let mut b = ModelBuilder::new("singular");
    let lift = b
        .add_joint(
            "lift",
            JointKind::Prismatic,
            None,
            Transform::identity(),
            Vector3::z(),
            body(),
        )
        .unwrap();
    let slide = b
        .add_joint(
            "slide",
            JointKind::Prismatic,
            Some(lift),
            Transform::identity(),
            Vector3::x(),
            body(),
        )
        .unwrap();
    let turn = b
        .add_joint(
            "turn",
            JointKind::Revolute,
            Some(slide),
            Transform::identity(),
            Vector3::z(),
            body(),
        )
        .unwrap();
    b.add_frame("tool", Some(turn), Transform::identity())
        .unwrap();
    let model = b.build().unwrap();
    let tool = model.frame_id("tool").unwrap();
    (model, tool)
}

#[test]
fn singular_representations_are_reported() {
    let (model, tool) = singular_chain();
    let mut data = model.create_data();
    let mut j = DMatrix::zeros(6, 3);
    let mut x = [0.0; MAX_COORDINATES];
    // Euler angles: s33 = 1 at every configuration.
    assert!(matches!(
        geometric_model(
            &model,
            &mut data,
            &[0.2, 0.3, 0.4],
            tool,
            PositionRepresentation::Cartesian,
            OrientationRepresentation::EulerAngles,
            &mut x
        ),
        Err(OscError::SingularRepresentation { .. })
    ));
    // Cylindrical coordinates on the z axis (slide = 0): E_p has 1/ρ entries.
    let mut j7 = DMatrix::zeros(7, 3);
    assert!(matches!(
        representation_jacobian(
            &model,
            &mut data,
            &[0.2, 0.0, 0.4],
            tool,
            PositionRepresentation::Cylindrical,
            OrientationRepresentation::EulerParameters,
            &mut j7
        ),
        Err(OscError::SingularRepresentation { .. })
    ));
    // Off the axis the same call succeeds, and the Euler-parameter block is finite.
    representation_jacobian(
        &model,
        &mut data,
        &[0.2, 0.5, 0.4],
        tool,
        PositionRepresentation::Cylindrical,
        OrientationRepresentation::EulerParameters,
        &mut j7,
    )
    .unwrap();
    assert!(j7.iter().all(|v| v.is_finite()));
    // Shape errors.
    assert!(matches!(
        representation_jacobian(
            &model,
            &mut data,
            &[0.2, 0.5, 0.4],
            tool,
            PositionRepresentation::Cylindrical,
            OrientationRepresentation::EulerParameters,
            &mut j
        ),
        Err(OscError::DimensionMismatch { .. })
    ));
    let mut short = [0.0; 5];
    assert!(matches!(
        geometric_model(
            &model,
            &mut data,
            &[0.2, 0.5, 0.4],
            tool,
            PositionRepresentation::Cartesian,
            OrientationRepresentation::EulerParameters,
            &mut short
        ),
        Err(OscError::DimensionMismatch { .. })
    ));
    // E_r of Euler angles is refused at sin θ = 0 also on the low-level path.
    let j0 = frame_jacobian(&model, &mut data, &[0.2, 0.5, 0.4], tool)
        .unwrap()
        .clone();
    let angles = EulerAngles::new(0.1, 0.0, 0.2).to_array();
    assert!(matches!(
        jacobian_from_basic(
            PositionRepresentation::Cartesian,
            &[0.5, 0.0, 0.2],
            OrientationRepresentation::EulerAngles,
            &angles,
            &j0,
            &mut j
        ),
        Err(OscError::SingularRepresentation { .. })
    ));
}

// ---------------------------------------------------------------------------------------------
// No allocation in the per-cycle calls
// ---------------------------------------------------------------------------------------------

#[test]
fn geometric_model_functions_do_not_allocate() {
    assert_eq!(
        allocations_after_warm_up(|| drop(std::hint::black_box(vec![1u8; 8]))),
        1
    );
    let (model, tool) = six_dof_chain();
    let mut data = model.create_data();
    let q = regular_configurations(&model, tool, 1).remove(0);
    let j0 = frame_jacobian(&model, &mut data, &q, tool).unwrap().clone();
    for pos in POSITIONS {
        for rot in ORIENTATIONS {
            let m = coordinate_count(pos, rot);
            let mut x = [0.0; MAX_COORDINATES];
            let mut j = DMatrix::zeros(m, 6);
            let dx = vec![0.1; m];
            let mut dx0 = [0.0; 6];
            let count = allocations_after_warm_up(|| {
                geometric_model(&model, &mut data, &q, tool, pos, rot, &mut x).unwrap();
                representation_jacobian(&model, &mut data, &q, tool, pos, rot, &mut j).unwrap();
                jacobian_from_basic(pos, &x[..3], rot, &x[3..m], &j0, &mut j).unwrap();
                basic_displacement(pos, &x[..3], rot, &x[3..m], &dx, &mut dx0).unwrap();
            });
            assert_eq!(count, 0, "{pos:?} × {rot:?}");
        }
    }
}
