//! Tests of `osc_core::kinematics::generalized_inverse`, `resolved_rate`, `inverse_kinematics`
//! and `mobility` (§2.1.1, §2.2 and §3.1.1–3.1.2 of the notes), and of the rotation vector they
//! use.
//!
//! References: the closed forms of Example 4 (§2.2.4, checked by hand below), the four Penrose
//! conditions, Theorem 1 on matrices whose range is known by construction, nalgebra's dense
//! inverse for the Cholesky paths, and forward kinematics for the inverse kinematics.

mod support;

use approx::assert_relative_eq;
use nalgebra::{DMatrix, DVector, Matrix2, Matrix3, Vector3};
use osc_core::kinematics::generalized_inverse::*;
use osc_core::kinematics::inverse_kinematics::*;
use osc_core::kinematics::resolved_rate::*;
use osc_core::kinematics::{frame_jacobian, frame_pose, mobility};
use osc_core::model::{JointKind, ModelBuilder};
use osc_core::spatial::{Transform, rotation_vector};
use osc_core::{FrameId, Model, OscError};
use support::bodies::rod;
use support::counting_allocator::{CountingAllocator, allocations_after_warm_up};
use support::model_files::models_dir;
use support::rng::{SplitMix64, UniformSource};

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

// ---------------------------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------------------------

/// The planar 3R arm of Example 4 (§2.2.4): l1 = l2 = l3 = 1, joints about z, links along x,
/// frame `ee` at the tip of link 3.
fn planar_3r() -> (Model, FrameId) {
    let mut b = ModelBuilder::new("planar_3r");
    let mut parent = None;
    for i in 0..3 {
        let placement = if i == 0 {
            Transform::identity()
        } else {
            Transform::from_translation(Vector3::new(1.0, 0.0, 0.0))
        };
        let j = b
            .add_joint(
                format!("j{}", i + 1),
                JointKind::Revolute,
                parent,
                placement,
                Vector3::z(),
                rod(1.0, 1.0),
            )
            .unwrap();
        parent = Some(j);
    }
    b.add_frame(
        "ee",
        parent,
        Transform::from_translation(Vector3::new(1.0, 0.0, 0.0)),
    )
    .unwrap();
    let model = b.build().unwrap();
    let ee = model.frame_id("ee").unwrap();
    (model, ee)
}

/// Craig's modified DH table of the PUMA 560 (α_{i−1}, a_{i−1}, d_i), all joints revolute.
const PUMA_DH: [(f64, f64, f64); 6] = [
    (0.0, 0.0, 0.0),
    (-std::f64::consts::FRAC_PI_2, 0.0, 0.0),
    (0.0, 0.4318, 0.15005),
    (-std::f64::consts::FRAC_PI_2, 0.0203, 0.4318),
    (std::f64::consts::FRAC_PI_2, 0.0, 0.0),
    (-std::f64::consts::FRAC_PI_2, 0.0, 0.0),
];

/// A PUMA-like 6R arm (modified DH, eq. 1.8), with an extra 7th revolute joint about the tool
/// x axis when `redundant`. Frame `tool` 0.1 m along z6.
fn puma_like(redundant: bool) -> (Model, FrameId) {
    let mut b = ModelBuilder::new(if redundant { "puma7" } else { "puma" });
    let mut parent = None;
    for (i, &(alpha, a, d)) in PUMA_DH.iter().enumerate() {
        let j = b
            .add_joint(
                format!("j{}", i + 1),
                JointKind::Revolute,
                parent,
                Transform::modified_dh(alpha, a, 0.0, d),
                Vector3::z(),
                rod(0.2, 1.0),
            )
            .unwrap();
        parent = Some(j);
    }
    if redundant {
        let j = b
            .add_joint(
                "j7",
                JointKind::Revolute,
                parent,
                Transform::from_translation(Vector3::new(0.0, 0.0, 0.05)),
                Vector3::x(),
                rod(0.1, 1.0),
            )
            .unwrap();
        parent = Some(j);
    }
    b.add_frame(
        "tool",
        parent,
        Transform::from_translation(Vector3::new(0.0, 0.0, 0.1)),
    )
    .unwrap();
    let model = b.build().unwrap();
    let tool = model.frame_id("tool").unwrap();
    (model, tool)
}

/// The 2 × 3 position Jacobian (rows x, y of J0) of the 3R arm at q.
fn planar_jacobian(model: &Model, frame: FrameId, q: &[f64]) -> DMatrix<f64> {
    let mut data = model.create_data();
    let j0 = frame_jacobian(model, &mut data, q, frame).unwrap();
    DMatrix::from(j0.rows(0, 2))
}

/// A random m × n matrix of rank r (product of random m × r and r × n factors).
fn random_rank(rng: &mut SplitMix64, m: usize, n: usize, r: usize) -> DMatrix<f64> {
    rng.matrix(m, r, 1.0) * rng.matrix(r, n, 1.0)
}

// ---------------------------------------------------------------------------------------------
// Example 4 (§2.2.4): the 3R arm in the subspace q1 = q2 = 0
// ---------------------------------------------------------------------------------------------

const Q3_SAMPLES: [f64; 6] = [0.3, 0.9, std::f64::consts::FRAC_PI_2, 2.2, -0.7, -2.6];

#[test]
fn example_4_jacobian_matches_the_closed_form() {
    let (model, ee) = planar_3r();
    for &q3 in &Q3_SAMPLES {
        let (s3, c3) = q3.sin_cos();
        let j = planar_jacobian(&model, ee, &[0.0, 0.0, q3]);
        let expected = DMatrix::from_row_slice(2, 3, &[-s3, -s3, -s3, 2.0 + c3, 1.0 + c3, c3]);
        assert_relative_eq!(j, expected, epsilon = 1e-12);
    }
}

#[test]
fn example_4_general_jacobian_matches_the_notes() {
    // The full expression of Example 4 at arbitrary (q1, q2, q3).
    let (model, ee) = planar_3r();
    let mut rng = SplitMix64(4);
    for _ in 0..20 {
        let q = [
            rng.uniform(-3.0, 3.0),
            rng.uniform(-3.0, 3.0),
            rng.uniform(-3.0, 3.0),
        ];
        let (s1, c1) = q[0].sin_cos();
        let (s12, c12) = (q[0] + q[1]).sin_cos();
        let (s123, c123) = (q[0] + q[1] + q[2]).sin_cos();
        let expected = DMatrix::from_row_slice(
            2,
            3,
            &[
                -s1 - s12 - s123,
                -s12 - s123,
                -s123,
                c1 + c12 + c123,
                c12 + c123,
                c123,
            ],
        );
        assert_relative_eq!(planar_jacobian(&model, ee, &q), expected, epsilon = 1e-12);
    }
}

/// Misprints in the notes (Example 4), checked by hand and tested here:
///
/// * JJᵀ is printed as [[3s3, −3(1+c3)s3], [−3(1+c3)s3, 3c3 + 6c3 + 5]]; the correct matrix is
///   [[3s3², −3(1+c3)s3], [−3(1+c3)s3, (2+c3)² + (1+c3)² + c3²]] = [.., 3c3² + 6c3 + 5]: the
///   squares were lost.
/// * (JJᵀ)⁻¹ is printed with the factor 1/(6 s3); det JJᵀ = 3s3²(3c3² + 6c3 + 5) − 9(1+c3)²s3²
///   = 6 s3², so the factor is 1/(6 s3²) (its entries 3cc3, 3ss3 read 3c3², 3s3²).
/// * J⁺ = (1/(6 s3)) [[1+3c3, 3s3], [−2, 0], [−(5+3c3), −3s3]] is printed correctly.
#[test]
fn example_4_pseudo_inverse_matches_the_closed_form() {
    let (model, ee) = planar_3r();
    let mut ws = GeneralizedInverseWorkspace::new(2, 3);
    let mut pinv = DMatrix::zeros(3, 2);
    let mut right = DMatrix::zeros(3, 2);
    for &q3 in &Q3_SAMPLES {
        let (s3, c3) = q3.sin_cos();
        let j = planar_jacobian(&model, ee, &[0.0, 0.0, q3]);

        let jjt = &j * j.transpose();
        let jjt_expected = Matrix2::new(
            3.0 * s3 * s3,
            -3.0 * (1.0 + c3) * s3,
            -3.0 * (1.0 + c3) * s3,
            (2.0 + c3).powi(2) + (1.0 + c3).powi(2) + c3 * c3,
        );
        assert_relative_eq!(
            Matrix2::from_iterator(jjt.iter().copied()),
            jjt_expected,
            epsilon = 1e-12
        );
        assert_relative_eq!(
            jjt_expected[(1, 1)],
            3.0 * c3 * c3 + 6.0 * c3 + 5.0,
            epsilon = 1e-12
        );
        let jjt_inverse_expected = Matrix2::new(
            3.0 * c3 * c3 + 6.0 * c3 + 5.0,
            3.0 * (1.0 + c3) * s3,
            3.0 * (1.0 + c3) * s3,
            3.0 * s3 * s3,
        ) / (6.0 * s3 * s3);
        assert_relative_eq!(
            jjt_expected.try_inverse().unwrap(),
            jjt_inverse_expected,
            max_relative = 1e-12
        );

        let expected = DMatrix::from_row_slice(
            3,
            2,
            &[
                1.0 + 3.0 * c3,
                3.0 * s3,
                -2.0,
                0.0,
                -(5.0 + 3.0 * c3),
                -3.0 * s3,
            ],
        ) / (6.0 * s3);
        let r = pseudo_inverse(&j, DEFAULT_RANK_TOLERANCE, &mut pinv, &mut ws).unwrap();
        assert_eq!(r, 2, "J is of rank 2 (q3 = {q3})");
        assert_relative_eq!(pinv, expected, epsilon = 1e-12);
        right_pseudo_inverse(&j, &mut right, &mut ws).unwrap();
        assert_relative_eq!(right, expected, epsilon = 1e-12);
        // J⁺ is a right inverse: J J⁺ = I₂.
        assert_relative_eq!(&j * &pinv, DMatrix::identity(2, 2), epsilon = 1e-12);
    }
}

/// The notes print I₃ − J⁺J = [[1, −2, 1], [−2, 4, −2], [1, −2, 1]]: the factor 1/6 was lost.
/// The null space of J is spanned by n = (1, −2, 1) (J n = 0 for every q3: −s3(1 − 2 + 1) = 0,
/// (2+c3) − 2(1+c3) + c3 = 0), and the orthogonal projector onto it is n nᵀ / ‖n‖² = n nᵀ / 6.
/// The printed matrix M is not a projector: M² = 6 M.
#[test]
fn example_4_null_space_projector_is_the_printed_matrix_over_six() {
    let (model, ee) = planar_3r();
    let printed = DMatrix::from_row_slice(3, 3, &[1.0, -2.0, 1.0, -2.0, 4.0, -2.0, 1.0, -2.0, 1.0]);
    assert_relative_eq!(&printed * &printed, &printed * 6.0, epsilon = 1e-12);
    let expected = &printed / 6.0;

    let mut ws = GeneralizedInverseWorkspace::new(2, 3);
    let mut ws3 = GeneralizedInverseWorkspace::new(3, 3);
    let mut pinv = DMatrix::zeros(3, 2);
    let mut projector = DMatrix::zeros(3, 3);
    let mut rng = SplitMix64(44);
    for &q3 in &Q3_SAMPLES {
        let j = planar_jacobian(&model, ee, &[0.0, 0.0, q3]);
        pseudo_inverse(&j, DEFAULT_RANK_TOLERANCE, &mut pinv, &mut ws).unwrap();
        null_space_projector(&j, &pinv, &mut projector).unwrap();
        assert_relative_eq!(projector, expected, epsilon = 1e-12);
        assert_eq!(rank(&projector, 1e-9, &mut ws3).unwrap(), 1);

        // The general solution (eq. 2.46) solves δx = J δq for every δq0, and its null-space
        // part moves along n = (1, −2, 1) only.
        let dx = rng.vector(2, 1.0);
        let dq0 = rng.vector(3, 1.0);
        let mut dq = vec![0.0; 3];
        general_solution(&pinv, &projector, &dx, &dq0, &mut dq).unwrap();
        let dq = DVector::from_column_slice(&dq);
        assert_relative_eq!(&j * &dq, DVector::from_column_slice(&dx), epsilon = 1e-12);
        let particular = &pinv * DVector::from_column_slice(&dx);
        let homogeneous = &dq - particular;
        let n = Vector3::new(1.0, -2.0, 1.0);
        let along = n.dot(&Vector3::from_column_slice(homogeneous.as_slice())) / 6.0;
        assert_relative_eq!(
            Vector3::from_column_slice(homogeneous.as_slice()),
            n * along,
            epsilon = 1e-12
        );
    }
}

#[test]
fn example_4_urdf_model_gives_the_same_pseudo_inverse() {
    let path = models_dir().join("planar_3r.urdf");
    if !path.exists() {
        eprintln!(
            "{} not present; covered by the ModelBuilder arm",
            path.display()
        );
        return;
    }
    let model = Model::from_urdf_file(&path).unwrap();
    let ee = model.frame_id("ee").unwrap();
    let mut ws = GeneralizedInverseWorkspace::new(2, 3);
    let mut pinv = DMatrix::zeros(3, 2);
    let q3: f64 = 1.1;
    let (s3, c3) = q3.sin_cos();
    let j = planar_jacobian(&model, ee, &[0.0, 0.0, q3]);
    pseudo_inverse(&j, DEFAULT_RANK_TOLERANCE, &mut pinv, &mut ws).unwrap();
    let expected = DMatrix::from_row_slice(
        3,
        2,
        &[
            1.0 + 3.0 * c3,
            3.0 * s3,
            -2.0,
            0.0,
            -(5.0 + 3.0 * c3),
            -3.0 * s3,
        ],
    ) / (6.0 * s3);
    assert_relative_eq!(pinv, expected, epsilon = 1e-12);
}

#[test]
fn stretched_3r_arm_has_mobility_one_in_the_plane() {
    // At q = 0 the arm is stretched along x: the position Jacobian is [[0, 0, 0], [3, 2, 1]],
    // of rank 1; J0 (6 × 3) has rank 2 (v_y and ω_z).
    let (model, ee) = planar_3r();
    let j = planar_jacobian(&model, ee, &[0.0; 3]);
    assert_relative_eq!(
        j,
        DMatrix::from_row_slice(2, 3, &[0.0, 0.0, 0.0, 3.0, 2.0, 1.0]),
        epsilon = 1e-15
    );
    let mut ws = GeneralizedInverseWorkspace::new(2, 3);
    assert_eq!(rank(&j, DEFAULT_RANK_TOLERANCE, &mut ws).unwrap(), 1);
    let mut ws6 = GeneralizedInverseWorkspace::new(6, 3);
    let mut data = model.create_data();
    assert_eq!(
        mobility(
            &model,
            &mut data,
            &[0.0; 3],
            ee,
            DEFAULT_RANK_TOLERANCE,
            &mut ws6
        )
        .unwrap(),
        2
    );
    // In the notes' subspace q1 = q2 = 0 the row v_x = −s3 (1, 1, 1) is proportional to the
    // row ω_z = (1, 1, 1), so J0 still has rank 2 there; at a generic q the mobility is 3.
    assert_eq!(
        mobility(
            &model,
            &mut data,
            &[0.0, 0.0, 1.0],
            ee,
            DEFAULT_RANK_TOLERANCE,
            &mut ws6
        )
        .unwrap(),
        2
    );
    assert_eq!(
        mobility(
            &model,
            &mut data,
            &[0.4, 0.7, 1.0],
            ee,
            DEFAULT_RANK_TOLERANCE,
            &mut ws6
        )
        .unwrap(),
        3
    );
    // The Cholesky right inverse refuses the singular JJᵀ, the SVD one does not.
    let mut out = DMatrix::zeros(3, 2);
    assert!(matches!(
        right_pseudo_inverse(&j, &mut out, &mut ws),
        Err(OscError::SingularMatrix { .. })
    ));
    assert_eq!(
        pseudo_inverse(&j, DEFAULT_RANK_TOLERANCE, &mut out, &mut ws).unwrap(),
        1
    );
    // J⁺ of the rank-1 matrix a bᵀ (a = e_y, b = (3, 2, 1)) is b aᵀ / ‖b‖².
    let expected = DMatrix::from_row_slice(3, 2, &[0.0, 3.0, 0.0, 2.0, 0.0, 1.0]) / 14.0;
    assert_relative_eq!(out, expected, epsilon = 1e-15);
}

// ---------------------------------------------------------------------------------------------
// Theorem 1 (eq. 2.34)
// ---------------------------------------------------------------------------------------------

#[test]
fn theorem_1_on_the_stretched_arm() {
    let (model, ee) = planar_3r();
    let j = planar_jacobian(&model, ee, &[0.0; 3]);
    let mut ws = GeneralizedInverseWorkspace::new(2, 3);
    // The range of J is the y axis: the tip can only move sideways.
    assert!(is_consistent(&j, &[0.0, 1.0], 1e-9, &mut ws).unwrap());
    assert!(is_consistent(&j, &[0.0, -250.0], 1e-9, &mut ws).unwrap());
    assert!(!is_consistent(&j, &[1.0, 0.0], 1e-9, &mut ws).unwrap());
    assert!(!is_consistent(&j, &[1e-3, 1.0], 1e-9, &mut ws).unwrap());
    assert!(is_consistent(&j, &[0.0, 0.0], 1e-9, &mut ws).unwrap());
    // Away from the singularity J has full row rank: every δx is reachable.
    let j = planar_jacobian(&model, ee, &[0.0, 0.0, 0.8]);
    assert!(is_consistent(&j, &[1.0, 0.0], 1e-9, &mut ws).unwrap());
}

#[test]
fn theorem_1_on_random_rank_deficient_matrices() {
    let mut rng = SplitMix64(1);
    for &(m, n, r) in &[(6, 7, 4), (6, 3, 2), (5, 5, 3), (3, 8, 1), (6, 6, 6)] {
        let mut ws = GeneralizedInverseWorkspace::new(m, n);
        for _ in 0..10 {
            let j = random_rank(&mut rng, m, n, r);
            // δx = J δq is in the range by construction.
            let dq = DVector::from_column_slice(&rng.vector(n, 1.0));
            let inside = &j * dq;
            assert!(is_consistent(&j, inside.as_slice(), 1e-9, &mut ws).unwrap());
            if r < m {
                // Add a component orthogonal to the range (from the left null space of J).
                let svd = j.clone().svd(true, false);
                let u = svd.u.unwrap();
                let mut order: Vec<usize> = (0..svd.singular_values.len()).collect();
                order.sort_by(|&a, &b| {
                    svd.singular_values[b]
                        .partial_cmp(&svd.singular_values[a])
                        .unwrap()
                });
                let outside = u.column(order[r]).into_owned();
                let dx = &inside + &outside * (0.1 * inside.norm().max(1.0));
                assert!(!is_consistent(&j, dx.as_slice(), 1e-9, &mut ws).unwrap());
                // Scaling δx does not change the answer (rank (J | α δx) = rank (J | δx)).
                let tiny = &dx * 1e-8;
                assert!(!is_consistent(&j, tiny.as_slice(), 1e-9, &mut ws).unwrap());
            } else {
                let dx = rng.vector(m, 1.0);
                assert!(is_consistent(&j, &dx, 1e-9, &mut ws).unwrap());
            }
        }
    }
    // J = 0: only δx = 0 is consistent.
    let mut ws = GeneralizedInverseWorkspace::new(3, 4);
    let zero = DMatrix::zeros(3, 4);
    assert!(is_consistent(&zero, &[0.0; 3], 1e-9, &mut ws).unwrap());
    assert!(!is_consistent(&zero, &[0.0, 1.0, 0.0], 1e-9, &mut ws).unwrap());
    assert_eq!(rank(&zero, 1e-9, &mut ws).unwrap(), 0);
}

// ---------------------------------------------------------------------------------------------
// Moore–Penrose, right and damped inverses
// ---------------------------------------------------------------------------------------------

#[test]
fn pseudo_inverse_satisfies_the_penrose_conditions() {
    let mut rng = SplitMix64(2);
    let shapes = [
        (6, 7, 6),
        (6, 7, 4),
        (6, 3, 3),
        (6, 3, 2),
        (4, 4, 2),
        (3, 9, 1),
        (9, 3, 3),
        (2, 3, 2),
    ];
    let mut worst: f64 = 0.0;
    for &(m, n, r) in &shapes {
        let mut ws = GeneralizedInverseWorkspace::new(m, n);
        let mut p = DMatrix::zeros(n, m);
        for _ in 0..20 {
            let j = random_rank(&mut rng, m, n, r);
            let rank_used = pseudo_inverse(&j, 1e-10, &mut p, &mut ws).unwrap();
            assert_eq!(rank_used, r, "{m}×{n} of rank {r}");
            assert_eq!(rank(&j, 1e-10, &mut ws).unwrap(), r);
            let scale = j.norm() * p.norm();
            let c1 = (&j * &p * &j - &j).amax() / j.amax();
            let c2 = (&p * &j * &p - &p).amax() / p.amax();
            let jp = &j * &p;
            let pj = &p * &j;
            let c3 = (&jp - jp.transpose()).amax();
            let c4 = (&pj - pj.transpose()).amax();
            worst = worst.max(c1).max(c2).max(c3).max(c4);
            assert!(
                c1 < 1e-10 && c2 < 1e-10 && c3 < 1e-10 && c4 < 1e-10,
                "{m}×{n} rank {r}: Penrose residuals {c1:e} {c2:e} {c3:e} {c4:e} (‖J‖‖J⁺‖ = {scale})"
            );
        }
    }
    eprintln!("worst Penrose residual: {worst:e}");
}

#[test]
fn singular_values_match_nalgebra() {
    let mut rng = SplitMix64(3);
    for &(m, n) in &[(6, 7), (6, 3), (3, 3), (2, 5)] {
        let mut ws = GeneralizedInverseWorkspace::new(m, n);
        let j = rng.matrix(m, n, 1.0);
        let ours = singular_values(&j, &mut ws).unwrap().to_vec();
        let mut reference: Vec<f64> = j
            .clone()
            .svd(false, false)
            .singular_values
            .iter()
            .copied()
            .collect();
        reference.sort_by(|a, b| b.partial_cmp(a).unwrap());
        for (a, b) in ours.iter().zip(&reference) {
            assert_relative_eq!(a, b, max_relative = 1e-12);
        }
        assert_eq!(ours.len(), m.min(n));
    }
}

#[test]
fn right_pseudo_inverse_is_the_moore_penrose_inverse_at_full_row_rank() {
    let mut rng = SplitMix64(5);
    for &(m, n) in &[(6, 7), (6, 6), (3, 7), (2, 3)] {
        let mut ws = GeneralizedInverseWorkspace::new(m, n);
        let mut p = DMatrix::zeros(n, m);
        let mut r = DMatrix::zeros(n, m);
        for _ in 0..10 {
            let j = rng.matrix(m, n, 1.0);
            pseudo_inverse(&j, 1e-12, &mut p, &mut ws).unwrap();
            right_pseudo_inverse(&j, &mut r, &mut ws).unwrap();
            assert_relative_eq!(r, p, max_relative = 1e-9, epsilon = 1e-10);
            // Independent reference: Jᵀ (JJᵀ)⁻¹ with nalgebra's dense inverse.
            let reference = j.transpose() * (&j * j.transpose()).try_inverse().unwrap();
            assert_relative_eq!(r, reference, max_relative = 1e-9, epsilon = 1e-10);
        }
        // A matrix of row rank m − 1 is refused.
        let j = random_rank(&mut rng, m, n, m - 1);
        assert!(matches!(
            right_pseudo_inverse(&j, &mut r, &mut ws),
            Err(OscError::SingularMatrix { .. })
        ));
    }
}

#[test]
fn damped_pseudo_inverse_matches_its_definition_and_its_svd_form() {
    let mut rng = SplitMix64(6);
    let (m, n) = (6, 7);
    let mut ws = GeneralizedInverseWorkspace::new(m, n);
    let mut d = DMatrix::zeros(n, m);
    for &lambda in &[0.0, 1e-3, 0.1, 1.0] {
        for rank_j in [6, 4] {
            let j = random_rank(&mut rng, m, n, rank_j);
            if lambda == 0.0 && rank_j < m {
                assert!(damped_pseudo_inverse(&j, lambda, &mut d, &mut ws).is_err());
                continue;
            }
            damped_pseudo_inverse(&j, lambda, &mut d, &mut ws).unwrap();
            let gram = &j * j.transpose() + DMatrix::identity(m, m) * (lambda * lambda);
            let reference = j.transpose() * gram.try_inverse().unwrap();
            assert_relative_eq!(d, reference, max_relative = 1e-8, epsilon = 1e-9);
            // SVD form: J^λ = Σ σ_i/(σ_i² + λ²) v_i u_iᵀ, bounded by 1/(2λ).
            let svd = j.clone().svd(true, true);
            let (u, vt) = (svd.u.unwrap(), svd.v_t.unwrap());
            let mut svd_form = DMatrix::zeros(n, m);
            for (i, s) in svd.singular_values.iter().enumerate() {
                svd_form += vt.row(i).transpose()
                    * u.column(i).transpose()
                    * (s / (s * s + lambda * lambda));
            }
            assert_relative_eq!(d, svd_form, max_relative = 1e-8, epsilon = 1e-9);
            if lambda > 0.0 {
                let largest = d.clone().svd(false, false).singular_values.max();
                assert!(largest <= 1.0 / (2.0 * lambda) + 1e-9);
            }
        }
    }
    assert!(matches!(
        damped_pseudo_inverse(&rng.matrix(m, n, 1.0), -1.0, &mut d, &mut ws),
        Err(OscError::InvalidArgument { .. })
    ));
}

// ---------------------------------------------------------------------------------------------
// Null space (eq. 2.46, 3.3)
// ---------------------------------------------------------------------------------------------

#[test]
fn null_space_projector_is_idempotent_and_annihilated_by_j() {
    let mut rng = SplitMix64(7);
    for &(m, n, r) in &[(6, 7, 6), (3, 7, 3), (6, 7, 4), (2, 3, 2), (6, 3, 2)] {
        let mut ws = GeneralizedInverseWorkspace::new(m, n);
        let mut p = DMatrix::zeros(n, m);
        let mut nproj = DMatrix::zeros(n, n);
        for _ in 0..10 {
            let j = random_rank(&mut rng, m, n, r);
            pseudo_inverse(&j, 1e-10, &mut p, &mut ws).unwrap();
            null_space_projector(&j, &p, &mut nproj).unwrap();
            assert!((&nproj * &nproj - &nproj).amax() < 1e-12, "N² = N");
            assert!((&j * &nproj).amax() < 1e-12 * j.amax().max(1.0), "J N = 0");
            assert!((&nproj - nproj.transpose()).amax() < 1e-12, "Nᵀ = N for J⁺");
            // Its rank is the dimension of the null space, n − r.
            let mut wsn = GeneralizedInverseWorkspace::new(n, n);
            assert_eq!(rank(&nproj, 1e-8, &mut wsn).unwrap(), n - r);
        }
    }
}

#[test]
fn null_space_projector_of_a_weighted_generalized_inverse() {
    // J# = W⁻¹Jᵀ(J W⁻¹ Jᵀ)⁻¹ (W symmetric positive definite) is a generalized inverse that is not
    // the Moore–Penrose one: N = I − J#J is still idempotent with J N = 0, but not symmetric.
    let mut rng = SplitMix64(8);
    let (m, n) = (3, 7);
    let mut nproj = DMatrix::zeros(n, n);
    for _ in 0..10 {
        let j = rng.matrix(m, n, 1.0);
        let a = rng.matrix(n, n, 1.0);
        let w = &a * a.transpose() + DMatrix::identity(n, n);
        let w_inv = w.try_inverse().unwrap();
        let j_sharp = &w_inv * j.transpose() * (&j * &w_inv * j.transpose()).try_inverse().unwrap();
        assert!((&j * &j_sharp * &j - &j).amax() < 1e-10);
        null_space_projector(&j, &j_sharp, &mut nproj).unwrap();
        assert!((&nproj * &nproj - &nproj).amax() < 1e-10);
        assert!((&j * &nproj).amax() < 1e-10);
        assert!((&nproj - nproj.transpose()).amax() > 1e-3);
        let dx = rng.vector(m, 1.0);
        let dq0 = rng.vector(n, 1.0);
        let mut dq = vec![0.0; n];
        general_solution(&j_sharp, &nproj, &dx, &dq0, &mut dq).unwrap();
        assert_relative_eq!(
            &j * DVector::from_column_slice(&dq),
            DVector::from_column_slice(&dx),
            epsilon = 1e-10
        );
    }
}

#[test]
fn shape_and_input_errors_are_typed() {
    let mut ws = GeneralizedInverseWorkspace::new(2, 3);
    let mut out = DMatrix::zeros(3, 2);
    let wrong = DMatrix::zeros(3, 3);
    assert!(matches!(
        pseudo_inverse(&wrong, 1e-9, &mut out, &mut ws),
        Err(OscError::DimensionMismatch { .. })
    ));
    let mut nan = DMatrix::from_element(2, 3, 1.0);
    nan[(1, 2)] = f64::NAN;
    assert!(matches!(
        rank(&nan, 1e-9, &mut ws),
        Err(OscError::NonFinite { .. })
    ));
    let j = DMatrix::from_element(2, 3, 1.0);
    assert!(matches!(
        rank(&j, 1.5, &mut ws),
        Err(OscError::InvalidArgument { .. })
    ));
    let mut bad_out = DMatrix::zeros(2, 3);
    assert!(matches!(
        pseudo_inverse(&j, 1e-9, &mut bad_out, &mut ws),
        Err(OscError::DimensionMismatch { .. })
    ));
    assert!(matches!(
        is_consistent(&j, &[1.0], 1e-9, &mut ws),
        Err(OscError::DimensionMismatch { .. })
    ));
    let mut projector = DMatrix::zeros(3, 3);
    assert!(matches!(
        null_space_projector(&j, &j, &mut projector),
        Err(OscError::DimensionMismatch { .. })
    ));
}

// ---------------------------------------------------------------------------------------------
// Resolved motion rate (eq. 3.2, 3.3) and inverse kinematics
// ---------------------------------------------------------------------------------------------

/// A generic PUMA configuration (away from the shoulder, elbow and wrist singularities).
const PUMA_Q: [f64; 6] = [0.3, -0.6, 0.4, 0.5, 0.8, -0.3];

#[test]
fn square_resolved_rate_step_inverts_j0() {
    let (model, tool) = puma_like(false);
    let mut data = model.create_data();
    let mut ws = ResolvedRateWorkspace::new(&model);
    let mut rng = SplitMix64(9);
    let mut dq = vec![0.0; 6];
    for _ in 0..10 {
        let dx0 = rng.vector(6, 1.0);
        let rank_used = resolved_motion_rate_step(
            &model,
            &mut data,
            &PUMA_Q,
            tool,
            &dx0,
            None,
            RateInverse::default(),
            &mut ws,
            &mut dq,
        )
        .unwrap();
        assert_eq!(rank_used, 6);
        let j0 = frame_jacobian(&model, &mut data, &PUMA_Q, tool)
            .unwrap()
            .clone();
        let dq_v = DVector::from_column_slice(&dq);
        assert_relative_eq!(
            &j0 * dq_v,
            nalgebra::Vector6::from_column_slice(&dx0),
            epsilon = 1e-10
        );
        // The pseudo-inverse path gives the same step at a regular configuration.
        let mut dq_pinv = vec![0.0; 6];
        resolved_motion_rate_step(
            &model,
            &mut data,
            &PUMA_Q,
            tool,
            &dx0,
            None,
            RateInverse::PseudoInverse { tolerance: 1e-10 },
            &mut ws,
            &mut dq_pinv,
        )
        .unwrap();
        for (a, b) in dq.iter().zip(&dq_pinv) {
            assert_relative_eq!(a, b, epsilon = 1e-9);
        }
    }
}

#[test]
fn square_resolved_rate_step_reports_a_wrist_singularity() {
    // q5 = 0 aligns the axes of joints 4 and 6: J0 loses rank.
    let (model, tool) = puma_like(false);
    let mut data = model.create_data();
    let mut ws = ResolvedRateWorkspace::new(&model);
    let mut q = PUMA_Q;
    q[4] = 0.0;
    let mut ws6 = GeneralizedInverseWorkspace::new(6, 6);
    assert_eq!(
        mobility(&model, &mut data, &q, tool, 1e-10, &mut ws6).unwrap(),
        5
    );
    let mut dq = vec![0.0; 6];
    let dx0 = [0.01, 0.0, 0.0, 0.0, 0.0, 0.1];
    assert!(matches!(
        resolved_motion_rate_step(
            &model,
            &mut data,
            &q,
            tool,
            &dx0,
            None,
            RateInverse::default(),
            &mut ws,
            &mut dq
        ),
        Err(OscError::SingularMatrix { .. })
    ));
    // The pseudo-inverse path takes the least-squares step instead.
    let r = resolved_motion_rate_step(
        &model,
        &mut data,
        &q,
        tool,
        &dx0,
        None,
        RateInverse::PseudoInverse { tolerance: 1e-10 },
        &mut ws,
        &mut dq,
    )
    .unwrap();
    assert_eq!(r, 5);
    assert!(dq.iter().all(|v| v.is_finite()));
}

#[test]
fn redundant_resolved_rate_step_is_the_general_solution() {
    let (model, tool) = puma_like(true);
    assert_eq!(model.dof(), 7);
    let mut data = model.create_data();
    let mut ws = ResolvedRateWorkspace::new(&model);
    let mut rng = SplitMix64(10);
    let q = [0.3, -0.6, 0.4, 0.5, 0.8, -0.3, 0.7];
    let mut ginv = GeneralizedInverseWorkspace::new(6, 7);
    let mut pinv = DMatrix::zeros(7, 6);
    for _ in 0..10 {
        let dx0 = rng.vector(6, 1.0);
        let dq0 = rng.vector(7, 1.0);
        let mut dq = vec![0.0; 7];
        let mut dq_particular = vec![0.0; 7];
        resolved_motion_rate_step(
            &model,
            &mut data,
            &q,
            tool,
            &dx0,
            Some(&dq0),
            RateInverse::default(),
            &mut ws,
            &mut dq,
        )
        .unwrap();
        resolved_motion_rate_step(
            &model,
            &mut data,
            &q,
            tool,
            &dx0,
            None,
            RateInverse::default(),
            &mut ws,
            &mut dq_particular,
        )
        .unwrap();
        let j0 = DMatrix::from_column_slice(
            6,
            7,
            frame_jacobian(&model, &mut data, &q, tool)
                .unwrap()
                .as_slice(),
        );
        assert_relative_eq!(
            &j0 * DVector::from_column_slice(&dq),
            DVector::from_column_slice(&dx0),
            epsilon = 1e-10
        );
        // δq − J0⁺δx0 = (I − J0⁺J0) δq0, computed here from nalgebra's SVD pseudo-inverse.
        pseudo_inverse(&j0, 1e-10, &mut pinv, &mut ginv).unwrap();
        let reference = j0.clone().pseudo_inverse(1e-12).unwrap();
        assert_relative_eq!(pinv, reference, epsilon = 1e-9);
        let homogeneous =
            DVector::from_column_slice(&dq) - DVector::from_column_slice(&dq_particular);
        let expected =
            (DMatrix::identity(7, 7) - &reference * &j0) * DVector::from_column_slice(&dq0);
        assert_relative_eq!(homogeneous, expected, epsilon = 1e-9);
        // The minimum-norm step is orthogonal to the null space.
        assert!(
            DVector::from_column_slice(&dq_particular)
                .dot(&expected)
                .abs()
                < 1e-9
        );
    }
}

#[test]
fn damped_step_refuses_a_null_space_motion() {
    let (model, tool) = puma_like(true);
    let mut data = model.create_data();
    let mut ws = ResolvedRateWorkspace::new(&model);
    let mut dq = vec![0.0; 7];
    let err = resolved_motion_rate_step(
        &model,
        &mut data,
        &[0.1; 7],
        tool,
        &[0.0; 6],
        Some(&[0.0; 7]),
        RateInverse::Damped { lambda: 0.1 },
        &mut ws,
        &mut dq,
    );
    assert!(matches!(err, Err(OscError::InvalidArgument { .. })));
}

/// Pose error between two transforms: (‖Δp‖, rotation angle).
fn pose_error(a: &Transform, b: &Transform) -> (f64, f64) {
    let dp = (a.translation - b.translation).norm();
    let dr = rotation_vector(&(a.rotation * b.rotation.transpose()))
        .unwrap()
        .norm();
    (dp, dr)
}

#[test]
fn inverse_kinematics_converges_on_the_puma_like_arm() {
    let (model, tool) = puma_like(false);
    let mut data = model.create_data();
    let mut ws = ResolvedRateWorkspace::new(&model);
    let mut rng = SplitMix64(11);
    let mut worst = (0.0_f64, 0.0_f64);
    let mut most_iterations = 0;
    for method in [
        RateInverse::PseudoInverse { tolerance: 1e-6 },
        RateInverse::Exact { tolerance: 1e-10 },
        RateInverse::Damped { lambda: 1e-3 },
    ] {
        let options = InverseKinematicsOptions {
            inverse: method,
            ..Default::default()
        };
        for _ in 0..20 {
            // A reachable target: the pose at a random configuration; start 0.4 rad away.
            let q_true: Vec<f64> = PUMA_Q.iter().map(|q| q + rng.uniform(-0.5, 0.5)).collect();
            let target = frame_pose(&model, &mut data, &q_true, tool).unwrap();
            let mut q: Vec<f64> = q_true.iter().map(|q| q + rng.uniform(-0.4, 0.4)).collect();
            let solution = inverse_kinematics(
                &model, &mut data, tool, &target, &mut q, None, &options, &mut ws,
            )
            .unwrap();
            let reached = frame_pose(&model, &mut data, &q, tool).unwrap();
            let (ep, er) = pose_error(&target, &reached);
            assert!(
                ep <= 1e-10 && er <= 1e-10,
                "{method:?}: error {ep:e} m, {er:e} rad"
            );
            assert_relative_eq!(ep, solution.position_error, epsilon = 1e-15);
            worst = (worst.0.max(ep), worst.1.max(er));
            most_iterations = most_iterations.max(solution.iterations);
        }
    }
    eprintln!(
        "IK worst error {:e} m / {:e} rad, at most {most_iterations} iterations",
        worst.0, worst.1
    );
}

#[test]
fn inverse_kinematics_of_a_redundant_arm_with_a_posture() {
    let (model, tool) = puma_like(true);
    let mut data = model.create_data();
    let mut ws = ResolvedRateWorkspace::new(&model);
    let q_true = [0.3, -0.6, 0.4, 0.5, 0.8, -0.3, 0.7];
    let target = frame_pose(&model, &mut data, &q_true, tool).unwrap();
    let posture = [0.0, -0.5, 0.5, 0.0, 0.5, 0.0, 0.0];
    let options = InverseKinematicsOptions::default();
    let mut q = [0.5, -0.3, 0.2, 0.2, 0.6, 0.0, 0.2];
    inverse_kinematics(
        &model,
        &mut data,
        tool,
        &target,
        &mut q,
        Some(&posture),
        &options,
        &mut ws,
    )
    .unwrap();
    let reached = frame_pose(&model, &mut data, &q, tool).unwrap();
    let (ep, er) = pose_error(&target, &reached);
    assert!(ep <= 1e-10 && er <= 1e-10);
}

#[test]
fn inverse_kinematics_reports_an_unreachable_target() {
    let (model, tool) = puma_like(false);
    let mut data = model.create_data();
    let mut ws = ResolvedRateWorkspace::new(&model);
    // The arm reaches less than 1 m; ask for a point 3 m away.
    let target = Transform::from_translation(Vector3::new(3.0, 0.0, 0.5));
    let mut q = PUMA_Q.to_vec();
    let options = InverseKinematicsOptions {
        max_iterations: 100,
        ..Default::default()
    };
    match inverse_kinematics(
        &model, &mut data, tool, &target, &mut q, None, &options, &mut ws,
    ) {
        Err(OscError::NoConvergence {
            iterations,
            residual,
            ..
        }) => {
            assert_eq!(iterations, 100);
            assert!(residual > 1.0, "residual {residual}");
        }
        other => panic!("expected NoConvergence, got {other:?}"),
    }
    assert!(q.iter().all(|v| v.is_finite()));
    // The square exact path stops with a typed error too (singularity or no convergence).
    let mut q = PUMA_Q.to_vec();
    let exact = InverseKinematicsOptions {
        max_iterations: 100,
        inverse: RateInverse::Exact { tolerance: 1e-10 },
        ..Default::default()
    };
    assert!(matches!(
        inverse_kinematics(
            &model, &mut data, tool, &target, &mut q, None, &exact, &mut ws
        ),
        Err(OscError::NoConvergence { .. } | OscError::SingularMatrix { .. })
    ));
}

#[test]
fn rotation_vector_inverts_rodrigues() {
    let mut rng = SplitMix64(12);
    for _ in 0..100 {
        let axis = Vector3::new(
            rng.uniform(-1.0, 1.0),
            rng.uniform(-1.0, 1.0),
            rng.uniform(-1.0, 1.0),
        )
        .normalize();
        let angle = rng.uniform(0.0, std::f64::consts::PI);
        let r = Transform::rotation_about(&axis, angle);
        assert_relative_eq!(rotation_vector(&r).unwrap(), axis * angle, epsilon = 1e-9);
    }
    let r = Transform::rotation_about(&Vector3::z(), std::f64::consts::PI);
    assert_relative_eq!(
        rotation_vector(&r).unwrap().norm(),
        std::f64::consts::PI,
        epsilon = 1e-12
    );
    assert_relative_eq!(
        rotation_vector(&Matrix3::identity()).unwrap(),
        Vector3::zeros()
    );
}

// ---------------------------------------------------------------------------------------------
// No allocation after the workspaces are built
// ---------------------------------------------------------------------------------------------

#[test]
fn the_counting_allocator_counts() {
    assert_eq!(
        allocations_after_warm_up(|| drop(std::hint::black_box(vec![1u8; 16]))),
        1
    );
}

#[test]
fn per_cycle_functions_do_not_allocate() {
    let (model, tool) = puma_like(true);
    let mut data = model.create_data();
    let mut rng = SplitMix64(13);
    let j = rng.matrix(6, 7, 1.0);
    let dx = rng.vector(6, 1.0);
    let dq0 = rng.vector(7, 1.0);
    let mut ws = GeneralizedInverseWorkspace::new(6, 7);
    let mut p = DMatrix::zeros(7, 6);
    let mut nproj = DMatrix::zeros(7, 7);
    let mut dq = vec![0.0; 7];
    let mut rate = ResolvedRateWorkspace::new(&model);
    let q = [0.3, -0.6, 0.4, 0.5, 0.8, -0.3, 0.7];
    let target = frame_pose(&model, &mut data, &q, tool).unwrap();
    let options = InverseKinematicsOptions::default();
    let mut counts: Vec<(&str, usize)> = Vec::new();
    counts.push((
        "singular_values",
        allocations_after_warm_up(|| {
            singular_values(&j, &mut ws).unwrap();
        }),
    ));
    counts.push((
        "rank",
        allocations_after_warm_up(|| {
            rank(&j, 1e-10, &mut ws).unwrap();
        }),
    ));
    counts.push((
        "is_consistent",
        allocations_after_warm_up(|| {
            is_consistent(&j, &dx, 1e-9, &mut ws).unwrap();
        }),
    ));
    counts.push((
        "pseudo_inverse",
        allocations_after_warm_up(|| {
            pseudo_inverse(&j, 1e-10, &mut p, &mut ws).unwrap();
        }),
    ));
    counts.push((
        "right_pseudo_inverse",
        allocations_after_warm_up(|| {
            right_pseudo_inverse(&j, &mut p, &mut ws).unwrap();
        }),
    ));
    counts.push((
        "damped_pseudo_inverse",
        allocations_after_warm_up(|| {
            damped_pseudo_inverse(&j, 0.1, &mut p, &mut ws).unwrap();
        }),
    ));
    counts.push((
        "null_space_projector",
        allocations_after_warm_up(|| {
            null_space_projector(&j, &p, &mut nproj).unwrap();
        }),
    ));
    counts.push((
        "general_solution",
        allocations_after_warm_up(|| {
            general_solution(&p, &nproj, &dx, &dq0, &mut dq).unwrap();
        }),
    ));
    counts.push((
        "resolved_motion_rate_step",
        allocations_after_warm_up(|| {
            resolved_motion_rate_step(
                &model,
                &mut data,
                &q,
                tool,
                &dx,
                Some(&dq0),
                RateInverse::default(),
                &mut rate,
                &mut dq,
            )
            .unwrap();
        }),
    ));
    counts.push((
        "inverse_kinematics",
        allocations_after_warm_up(|| {
            let mut q_ik = [0.4, -0.5, 0.3, 0.6, 0.7, -0.2, 0.6];
            inverse_kinematics(
                &model, &mut data, tool, &target, &mut q_ik, None, &options, &mut rate,
            )
            .unwrap();
        }),
    ));
    let count: usize = counts.iter().map(|c| c.1).sum();
    assert_eq!(
        count, 0,
        "heap allocations in the per-cycle calls: {counts:?}"
    );

    // The square (LU) path.
    let (model6, tool6) = puma_like(false);
    let mut data6 = model6.create_data();
    let mut rate6 = ResolvedRateWorkspace::new(&model6);
    let mut dq6 = vec![0.0; 6];
    let count = allocations_after_warm_up(|| {
        resolved_motion_rate_step(
            &model6,
            &mut data6,
            &PUMA_Q,
            tool6,
            &dx,
            None,
            RateInverse::default(),
            &mut rate6,
            &mut dq6,
        )
        .unwrap();
    });
    assert_eq!(count, 0);
}
