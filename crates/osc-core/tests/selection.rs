//! Tests of `osc_core::operational::selection`: the generalized selection matrices Ω and Ω̄ of
//! §4.4.1 (eq. 4.35–4.40).
//!
//! References: the matrix products of eq. 4.39–4.40 written literally with S = R_Fᵀ (the
//! implementation sums outer products of the free axes instead), projector identities, and the
//! one-point contact task of the notes' Fig. 4.3 worked out by hand.

use nalgebra::{Matrix3, Matrix6, Quaternion, Rotation3, UnitQuaternion, Vector3, Vector6};
use osc_core::OscError;
use osc_core::operational::selection::*;
use proptest::prelude::*;

fn rotation() -> impl Strategy<Value = Matrix3<f64>> {
    prop::array::uniform4(-1.0f64..1.0)
        .prop_filter("quaternion away from zero", |q| {
            q.iter().map(|v| v * v).sum::<f64>() > 0.01
        })
        .prop_map(|q| {
            UnitQuaternion::from_quaternion(Quaternion::new(q[0], q[1], q[2], q[3]))
                .to_rotation_matrix()
                .into_inner()
        })
}

fn axes() -> impl Strategy<Value = [bool; 3]> {
    prop::array::uniform3(any::<bool>())
}

fn vector6() -> impl Strategy<Value = Vector6<f64>> {
    prop::array::uniform6(-10.0f64..10.0).prop_map(Vector6::from)
}

/// diag(a, b).
fn block_diagonal(a: &Matrix3<f64>, b: &Matrix3<f64>) -> Matrix6<f64> {
    let mut m = Matrix6::zeros();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(a);
    m.fixed_view_mut::<3, 3>(3, 3).copy_from(b);
    m
}

#[test]
fn specification_matrices_of_fig_4_3() {
    // σ_F = (1, 1, 0): free motion in the x_F y_F plane, force along z_F.
    assert_eq!(
        specification_matrix([true, true, false]),
        Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, 0.0))
    );
    assert_eq!(
        complementary_specification_matrix([true, true, false]),
        Matrix3::from_diagonal(&Vector3::new(0.0, 0.0, 1.0))
    );
    for free in [[false; 3], [true; 3], [false, true, false]] {
        assert_eq!(
            specification_matrix(free) + complementary_specification_matrix(free),
            Matrix3::identity()
        );
    }
}

proptest! {
    /// Ω and Ω̄ equal eq. 4.39–4.40 evaluated literally, diag(S_Fᵀ Σ_F S_F, S_Mᵀ Σ_M S_M) with
    /// S = Rᵀ, and are complementary orthogonal projectors: Ω + Ω̄ = I, ΩΩ̄ = Ω̄Ω = 0, Ω² = Ω,
    /// Ω̄² = Ω̄, symmetric, tr Ω = number of free axes.
    #[test]
    fn omega_properties(r_f in rotation(), r_m in rotation(), sigma_f in axes(), sigma_m in axes(),
                        x in vector6()) {
        let m = SelectionMatrices::from_frames(&r_f, sigma_f, &r_m, sigma_m).unwrap();
        let (s_f, s_m) = (r_f.transpose(), r_m.transpose());
        let literal = block_diagonal(
            &(s_f.transpose() * specification_matrix(sigma_f) * s_f),
            &(s_m.transpose() * specification_matrix(sigma_m) * s_m),
        );
        let literal_bar = block_diagonal(
            &(s_f.transpose() * complementary_specification_matrix(sigma_f) * s_f),
            &(s_m.transpose() * complementary_specification_matrix(sigma_m) * s_m),
        );
        prop_assert!((m.omega - literal).amax() <= 1e-14);
        prop_assert!((m.omega_bar - literal_bar).amax() <= 1e-14);

        let tol = 5e-15;
        prop_assert!((m.omega + m.omega_bar - Matrix6::identity()).amax() <= 2.0 * tol);
        prop_assert!((m.omega * m.omega_bar).amax() <= 2.0 * tol);
        prop_assert!((m.omega_bar * m.omega).amax() <= 2.0 * tol);
        prop_assert!((m.omega * m.omega - m.omega).amax() <= 2.0 * tol);
        prop_assert!((m.omega_bar * m.omega_bar - m.omega_bar).amax() <= 2.0 * tol);
        prop_assert!(m.omega == m.omega.transpose() && m.omega_bar == m.omega_bar.transpose());
        let free = sigma_f.iter().chain(sigma_m.iter()).filter(|s| **s).count() as f64;
        prop_assert!((m.omega.trace() - free).abs() <= 1e-14);
        // The two parts of any vector add up to it and are orthogonal.
        let (motion, force) = (m.motion_part(&x), m.force_part(&x));
        prop_assert!((motion + force - x).amax() <= 1e-13);
        prop_assert!(motion.dot(&force).abs() <= 1e-12);
    }

    /// A frame attached to the end effector: Ω(R) = diag(R, R) Ω_local diag(R, R)ᵀ, i.e. the same
    /// as a base-fixed task with the frames R R_F, R R_M.
    #[test]
    fn end_effector_attached_frames(r_f in rotation(), r_m in rotation(), r in rotation(),
                                    sigma_f in axes(), sigma_m in axes()) {
        let task = TaskFrameSelection::new(TaskFrameAttachment::EndEffector, &r_f, sigma_f, &r_m, sigma_m)
            .unwrap();
        let got = task.matrices(&r).unwrap();
        let local = SelectionMatrices::from_frames(&r_f, sigma_f, &r_m, sigma_m).unwrap();
        let big_r = block_diagonal(&r, &r);
        prop_assert!((got.omega - big_r * local.omega * big_r.transpose()).amax() <= 1e-14);
        prop_assert!((got.omega_bar - big_r * local.omega_bar * big_r.transpose()).amax() <= 1e-14);
        let base = TaskFrameSelection::new(TaskFrameAttachment::Base, &(r * r_f), sigma_f, &(r * r_m), sigma_m)
            .unwrap();
        let from_base = base.matrices(&Matrix3::identity()).unwrap();
        prop_assert!((got.omega - from_base.omega).amax() <= 1e-15);
        // A base-fixed task does not depend on the end-effector rotation.
        prop_assert_eq!(base.matrices(&r).unwrap(), from_base);
    }
}

/// Fig. 4.3: a one-point contact on a tilted surface. z_F is the desired force direction n (the
/// surface normal), σ_F = (1, 1, 0), rotations all free. Ω must select exactly the tangent plane
/// (Ω_F = I − n nᵀ) and Ω̄ exactly the normal (Ω̄_F = n nᵀ), whatever the orientation of x_F, y_F
/// in that plane.
#[test]
fn fig_4_3_contact_selects_the_tangent_plane() {
    // Surface tilted by 30° about x0, then turned by 45° about z0.
    let tilt = Rotation3::from_axis_angle(&Vector3::z_axis(), std::f64::consts::FRAC_PI_4)
        * Rotation3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_6);
    let n = tilt * Vector3::z();
    // Hand-computed normal: R_z(45°) (0, −sin 30°, cos 30°).
    let (s, c) = (0.5_f64, 0.75_f64.sqrt());
    let h = std::f64::consts::FRAC_1_SQRT_2;
    let n_expected = Vector3::new(s * h, -s * h, c);
    assert!((n - n_expected).norm() <= 1e-15);

    let expected_omega_f = Matrix3::identity() - n_expected * n_expected.transpose();
    for spin in [0.0, 0.7, -2.0] {
        // Any rotation of the task frame about its z axis describes the same task.
        let r_f = (tilt * Rotation3::from_axis_angle(&Vector3::z_axis(), spin)).into_inner();
        let task = TaskFrameSelection::with_common_frame(
            TaskFrameAttachment::Base,
            &r_f,
            [true, true, false],
            [true; 3],
        )
        .unwrap();
        let m = task.matrices(&Matrix3::identity()).unwrap();
        assert!((m.omega.fixed_view::<3, 3>(0, 0) - expected_omega_f).amax() <= 1e-15);
        assert!(
            (m.omega_bar.fixed_view::<3, 3>(0, 0) - n_expected * n_expected.transpose()).amax()
                <= 1e-15
        );
        assert!((m.omega.fixed_view::<3, 3>(3, 3) - Matrix3::identity()).amax() <= 1e-15);
        assert!(m.omega_bar.fixed_view::<3, 3>(3, 3).amax() <= 1e-15);
        assert!(m.omega.fixed_view::<3, 3>(0, 3).amax() == 0.0);

        // A force along n is entirely force-controlled; a velocity in the plane is untouched.
        let force = Vector6::new(n.x, n.y, n.z, 0.0, 0.0, 0.0) * 5.0;
        assert!(m.motion_part(&force).norm() <= 1e-14);
        assert!((m.force_part(&force) - force).norm() <= 1e-14);
        let in_plane = r_f.column(0) * 0.3 - r_f.column(1) * 1.2;
        let velocity = Vector6::new(in_plane.x, in_plane.y, in_plane.z, 0.1, 0.2, 0.3);
        assert!((m.motion_part(&velocity) - velocity).norm() <= 1e-14);
        assert!(m.force_part(&velocity).norm() <= 1e-14);
    }
}

#[test]
fn free_motion_and_invalid_frames() {
    let free = TaskFrameSelection::free_motion()
        .matrices(&Matrix3::identity())
        .unwrap();
    assert_eq!(free, SelectionMatrices::free_motion());
    assert_eq!(
        TaskFrameSelection::default(),
        TaskFrameSelection::free_motion()
    );

    let r = Rotation3::new(Vector3::new(0.1, -0.4, 0.9)).into_inner();
    let mut nan = r;
    nan[(0, 1)] = f64::NAN;
    let reflection = -r;
    assert!(matches!(
        SelectionMatrices::from_frames(&nan, [true; 3], &r, [true; 3]),
        Err(OscError::NonFinite {
            argument: "force_frame",
            ..
        })
    ));
    assert!(matches!(
        TaskFrameSelection::new(
            TaskFrameAttachment::Base,
            &r,
            [true; 3],
            &reflection,
            [true; 3]
        ),
        Err(OscError::InvalidArgument {
            argument: "moment_frame",
            ..
        })
    ));
    let ee = TaskFrameSelection::with_common_frame(
        TaskFrameAttachment::EndEffector,
        &r,
        [true, false, true],
        [false; 3],
    )
    .unwrap();
    assert!(matches!(
        ee.matrices(&(2.0 * r)),
        Err(OscError::InvalidArgument {
            argument: "end_effector_rotation",
            ..
        })
    ));
    // A base-fixed task ignores the end-effector rotation altogether.
    let base = TaskFrameSelection::with_common_frame(
        TaskFrameAttachment::Base,
        &r,
        [true, false, true],
        [false; 3],
    )
    .unwrap();
    assert!(base.matrices(&nan).is_ok());
    assert_eq!(base.attachment(), TaskFrameAttachment::Base);
    assert_eq!(base.motion_axes(), [true, false, true]);
    assert_eq!(base.rotation_axes(), [false; 3]);
    assert_eq!(base.force_frame(), &r);
    assert_eq!(base.moment_frame(), &r);
}
