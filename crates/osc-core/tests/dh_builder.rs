//! Tests of the Denavit–Hartenberg builders (`osc_core::model::dh`).
//!
//! * A 3-joint modified-DH table (revolute, prismatic, revolute, no special angles): forward
//!   kinematics equals the product of the eq. 1.8 matrices written out entry by entry here.
//! * A 3-joint standard-DH table: the frames `link{i}` equal the product of elementary
//!   Rz Tz Tx Rx matrices, and the COM and inertia given in DH frame i land where they should.
//! * The PUMA 560 AKB table (modified DH) against `models/puma560_akb.urdf`, and Corke's PUMA
//!   table (standard DH) against `models/puma560_corke.urdf`: body poses and A(q) (CRBA) at
//!   random q. Corke's table also reproduces the Robotics Toolbox's published M(qn).

mod support;

use std::f64::consts::{FRAC_PI_2, PI};

use nalgebra::{DMatrix, Matrix3, Matrix4, Vector3};
use osc_core::dynamics::mass_matrix;
use osc_core::kinematics::forward_kinematics;
use osc_core::model::dh::{DhRow, StandardDhRow, from_modified_dh, from_standard_dh};
use osc_core::model::{JointKind, Model};
use osc_core::spatial::{SpatialInertia, Transform};
use support::dynamics::mass_matrix_of;
use support::model_files::load_model_file;
use support::puma560;
use support::rng::{UniformSource, XorShift64Star};

/// Eq. 1.8 of the notes, entry by entry as printed (T_(i−1)i for α_{i−1}, a_{i−1}, θ_i, ρ_i).
fn eq_1_8(alpha: f64, a: f64, theta: f64, rho: f64) -> Matrix4<f64> {
    let (ct, st) = (theta.cos(), theta.sin());
    let (ca, sa) = (alpha.cos(), alpha.sin());
    Matrix4::new(
        ct,
        -st,
        0.0,
        a,
        st * ca,
        ct * ca,
        -sa,
        -rho * sa,
        st * sa,
        ct * sa,
        ca,
        rho * ca,
        0.0,
        0.0,
        0.0,
        1.0,
    )
}

fn rot_x(t: f64) -> Matrix4<f64> {
    let (c, s) = (t.cos(), t.sin());
    Matrix4::new(
        1.0, 0.0, 0.0, 0.0, 0.0, c, -s, 0.0, 0.0, s, c, 0.0, 0.0, 0.0, 0.0, 1.0,
    )
}

fn rot_z(t: f64) -> Matrix4<f64> {
    let (c, s) = (t.cos(), t.sin());
    Matrix4::new(
        c, -s, 0.0, 0.0, s, c, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
    )
}

fn trans(x: f64, y: f64, z: f64) -> Matrix4<f64> {
    let mut t = Matrix4::identity();
    t[(0, 3)] = x;
    t[(1, 3)] = y;
    t[(2, 3)] = z;
    t
}

fn max_abs(a: &Matrix4<f64>, b: &Matrix4<f64>) -> f64 {
    (a - b).amax()
}

fn diag_inertia(m: f64, r: [f64; 3], i: [f64; 3]) -> SpatialInertia {
    // Unchecked on purpose: the published PUMA tables hold two non-physical tensors (AKB link 1
    // has only Izz1; link 3 violates Ixx + Iyy ≥ Izz), and we want the table as published.
    SpatialInertia::from_com_unchecked(
        m,
        Vector3::from(r),
        Matrix3::from_diagonal(&Vector3::from(i)),
    )
}

#[test]
fn modified_dh_forward_kinematics_is_the_product_of_eq_1_8() {
    // (alpha_prev, a_prev, theta (offset for R), d (offset for P)); no special angles.
    let rows = [
        DhRow::revolute(0.0, 0.0, 0.3, 0.1),
        DhRow::prismatic(-1.1, 0.2, 0.4, 0.05),
        DhRow::revolute(0.7, 0.5, -0.1, -0.3),
    ];
    let tool = Transform::from_xyz_rpy([0.1, -0.02, 0.05], [0.2, -0.4, 0.9]);
    let model = from_modified_dh("mdh3", &rows, Some(tool)).unwrap();
    assert_eq!(model.dof(), 3);
    assert_eq!(
        model.joint_names().collect::<Vec<_>>(),
        ["joint1", "joint2", "joint3"]
    );
    assert_eq!(model.joints()[1].kind, JointKind::Prismatic);
    assert_eq!(
        model.frame_names().collect::<Vec<_>>(),
        ["link0", "link1", "link2", "link3", "tool"]
    );
    let mut data = model.create_data();
    let mut rng = XorShift64Star(0x9e37_79b9_7f4a_7c15);
    let mut worst: f64 = 0.0;
    for _ in 0..50 {
        let q = rng.vector(3, PI);
        forward_kinematics(&model, &mut data, &q).unwrap();
        // q1 = θ1 − 0.1, q2 = ρ2 − 0.05, q3 = θ3 + 0.3 (eq. 1.10 with the offsets).
        let t01 = eq_1_8(0.0, 0.0, 0.1 + q[0], 0.3);
        let t12 = eq_1_8(-1.1, 0.2, 0.4, 0.05 + q[1]);
        let t23 = eq_1_8(0.7, 0.5, -0.3 + q[2], -0.1);
        let expected = [t01, t01 * t12, t01 * t12 * t23];
        for (i, t) in expected.iter().enumerate() {
            worst = worst.max(max_abs(&data.body_poses[i].to_homogeneous(), t));
            let frame = model.frame_id(&format!("link{}", i + 1)).unwrap();
            worst = worst.max(max_abs(&data.frame_poses[frame.0].to_homogeneous(), t));
        }
        let tool_frame = model.frame_id("tool").unwrap();
        let t0tool = expected[2] * tool.to_homogeneous(); // eq. 1.12
        worst = worst.max(max_abs(
            &data.frame_poses[tool_frame.0].to_homogeneous(),
            &t0tool,
        ));
        let base = model.frame_id("link0").unwrap();
        assert_eq!(data.frame_poses[base.0], Transform::identity());
    }
    println!("modified DH: max |T − Π eq.1.8| = {worst:.3e}");
    assert!(worst < 1e-14, "{worst}");
}

#[test]
fn standard_dh_frames_com_and_inertia() {
    // (d, a, alpha, theta offset) / (theta, a, alpha, d offset)
    let inertia = SpatialInertia::from_com(
        1.7,
        Vector3::new(-0.12, 0.03, 0.05),
        Matrix3::new(
            0.02, 0.001, -0.002, 0.001, 0.03, 0.0005, -0.002, 0.0005, 0.025,
        ),
    )
    .unwrap();
    let rows = [
        StandardDhRow::revolute(0.4, 0.1, 1.2, 0.2),
        StandardDhRow::prismatic(-0.5, 0.3, -0.8, 0.15),
        StandardDhRow::revolute(-0.05, 0.35, 0.6, -0.4).with_inertia(inertia),
    ];
    let tool = Transform::from_xyz_rpy([0.0, 0.0, 0.1], [0.0, 0.3, 0.0]);
    let model = from_standard_dh("sdh3", &rows, Some(tool)).unwrap();
    let mut data = model.create_data();
    let mut rng = XorShift64Star(0x1234_5678_9abc_def1);
    let (mut worst_t, mut worst_c, mut worst_i): (f64, f64, f64) = (0.0, 0.0, 0.0);
    for _ in 0..50 {
        let q = rng.vector(3, PI);
        forward_kinematics(&model, &mut data, &q).unwrap();
        // T = Rz(θ) Tz(d) Tx(a) Rx(α), from elementary matrices.
        let t01 = rot_z(0.2 + q[0]) * trans(0.0, 0.0, 0.4) * trans(0.1, 0.0, 0.0) * rot_x(1.2);
        let t12 = rot_z(-0.5) * trans(0.0, 0.0, 0.15 + q[1]) * trans(0.3, 0.0, 0.0) * rot_x(-0.8);
        let t23 = rot_z(-0.4 + q[2]) * trans(0.0, 0.0, -0.05) * trans(0.35, 0.0, 0.0) * rot_x(0.6);
        let expected = [t01, t01 * t12, t01 * t12 * t23];
        for (i, t) in expected.iter().enumerate() {
            let frame = model.frame_id(&format!("link{}", i + 1)).unwrap();
            worst_t = worst_t.max(max_abs(&data.frame_poses[frame.0].to_homogeneous(), t));
        }
        let tool_frame = model.frame_id("tool").unwrap();
        worst_t = worst_t.max(max_abs(
            &data.frame_poses[tool_frame.0].to_homogeneous(),
            &(expected[2] * tool.to_homogeneous()),
        ));
        // COM of link 3: T_03 · r in the base; inertia about the COM: R_03 I R_03ᵀ.
        let t03 = expected[2];
        let r03: Matrix3<f64> = t03.fixed_view::<3, 3>(0, 0).into_owned();
        let com_expected =
            r03 * Vector3::new(-0.12, 0.03, 0.05) + t03.fixed_view::<3, 1>(0, 3).into_owned();
        let body = &data.body_poses[2];
        let com = body.transform_point(&model.inertia(2).com());
        worst_c = worst_c.max((com - com_expected).amax());
        let i_world = body.rotation * model.inertia(2).inertia_com() * body.rotation.transpose();
        let i_expected = r03 * inertia.inertia_com() * r03.transpose();
        worst_i = worst_i.max((i_world - i_expected).amax());
    }
    println!("standard DH: max |T − Π| = {worst_t:.3e}, COM {worst_c:.3e}, inertia {worst_i:.3e}");
    assert!(worst_t < 1e-14 && worst_c < 1e-14 && worst_i < 1e-15);
    assert!((model.total_mass() - 1.7).abs() < 1e-15);
}

#[test]
fn rotor_inertia_of_a_dh_row_adds_g2_jm_to_the_diagonal() {
    let link = SpatialInertia::from_com(
        2.0,
        Vector3::new(0.2, 0.0, 0.0),
        Matrix3::from_diagonal(&Vector3::new(0.01, 0.02, 0.02)),
    )
    .unwrap();
    let bare = [
        DhRow::revolute(0.0, 0.0, 0.0, 0.0).with_inertia(link),
        DhRow::revolute(0.5, 0.4, 0.0, 0.0).with_inertia(link),
    ];
    let mut geared = bare.clone();
    geared[1] = geared[1].clone().with_rotor(3e-4, -40.0);
    let a = from_modified_dh("bare", &bare, None).unwrap();
    let b = from_modified_dh("geared", &geared, None).unwrap();
    let q = [0.3, -0.7];
    let ma = mass_matrix_of(&a, &q);
    let mb = mass_matrix_of(&b, &q);
    let diff = &mb - &ma;
    assert!((diff[(1, 1)] - 1600.0 * 3e-4).abs() < 1e-13, "{diff}");
    assert!(diff[(0, 0)].abs() < 1e-15 && diff[(0, 1)].abs() < 1e-15);
}

type AkbRow = (f64, f64, f64, f64, [f64; 3], [f64; 3], f64);
type CorkeRow = (f64, f64, f64, f64, [f64; 3], [f64; 3], f64, f64);

/// PUMA 560, Armstrong, Khatib & Burdick 1986, modified DH, from
/// models/reference/puma560.json `akb_modified_dh` (RTB `mdl_puma560akb.m`): rows
/// (α_{i−1}, a_{i−1}, d_i), all θ offsets 0; m_i, r_i (COM in Craig frame i), I_i =
/// (Ixx, Iyy, Izz) about the COM (products 0; I3zz = 0.086 as the json corrects it), and
/// AKB's link-side rotor inertia Im_i (STANFORD_WBC_PARAM) with gear ratio 1, as in
/// `models/puma560_akb.urdf`.
fn puma_akb_rows() -> Vec<DhRow> {
    // (α_{i−1}, a_{i−1}, d_i, m_i, r_i, (Ixx, Iyy, Izz)_i, Im_i)
    let table: [AkbRow; 6] = [
        (0.0, 0.0, 0.0, 0.0, [0.0, 0.0, 0.0], [0.0, 0.0, 0.35], 1.14),
        (
            -FRAC_PI_2,
            0.0,
            0.2435,
            17.4,
            [0.068, 0.006, -0.016],
            [0.13, 0.524, 0.539],
            4.71,
        ),
        (
            0.0,
            0.4318,
            -0.0934,
            4.8,
            [0.0, -0.07, 0.014],
            [0.066, 0.0125, 0.086],
            0.83,
        ),
        (
            FRAC_PI_2,
            -0.0203,
            0.4331,
            0.82,
            [0.0, 0.0, -0.019],
            [0.0018, 0.0018, 0.0013],
            0.200,
        ),
        (
            -FRAC_PI_2,
            0.0,
            0.0,
            0.34,
            [0.0, 0.0, 0.0],
            [0.0003, 0.0003, 0.0004],
            0.179,
        ),
        (
            FRAC_PI_2,
            0.0,
            0.0,
            0.09,
            [0.0, 0.0, 0.032],
            [0.00015, 0.00015, 4e-5],
            0.193,
        ),
    ];
    table
        .iter()
        .map(|&(alpha, a, d, m, r, i, im)| {
            DhRow::revolute(alpha, a, d, 0.0)
                .with_inertia(diag_inertia(m, r, i))
                .with_rotor(im, 1.0)
        })
        .collect()
}

/// PUMA 560, Corke's Robotics Toolbox (`mdl_puma560.m`, d1 = 0), standard DH, from
/// models/reference/puma560.json `rtb_standard_dh`: rows (d_i, a_i, α_i), θ offsets 0;
/// m_i, r_i (COM in DH frame i), I_i = (Ixx, Iyy, Izz) about the COM, motor-side Jm_i and gear
/// ratio G_i.
fn puma_corke_rows() -> Vec<StandardDhRow> {
    // (d_i, a_i, α_i, m_i, r_i, (Ixx, Iyy, Izz)_i, Jm_i, G_i)
    let table: [CorkeRow; 6] = [
        (
            0.0,
            0.0,
            FRAC_PI_2,
            0.0,
            [0.0, 0.0, 0.0],
            [0.0, 0.35, 0.0],
            200e-6,
            -62.6111,
        ),
        (
            0.0,
            0.4318,
            0.0,
            17.4,
            [-0.3638, 0.006, 0.2275],
            [0.13, 0.524, 0.539],
            200e-6,
            107.815,
        ),
        (
            0.15005,
            0.0203,
            -FRAC_PI_2,
            4.8,
            [-0.0203, -0.0141, 0.07],
            [0.066, 0.086, 0.0125],
            200e-6,
            -53.7063,
        ),
        (
            0.4318,
            0.0,
            FRAC_PI_2,
            0.82,
            [0.0, 0.019, 0.0],
            [0.0018, 0.0013, 0.0018],
            33e-6,
            76.0364,
        ),
        (
            0.0,
            0.0,
            -FRAC_PI_2,
            0.34,
            [0.0, 0.0, 0.0],
            [0.0003, 0.0004, 0.0003],
            33e-6,
            71.923,
        ),
        (
            0.0,
            0.0,
            0.0,
            0.09,
            [0.0, 0.0, 0.032],
            [0.00015, 0.00015, 4e-5],
            33e-6,
            76.686,
        ),
    ];
    table
        .iter()
        .map(|&(d, a, alpha, m, r, i, jm, g)| {
            StandardDhRow::revolute(d, a, alpha, 0.0)
                .with_inertia(diag_inertia(m, r, i))
                .with_rotor(jm, g)
        })
        .collect()
}

/// Max differences of body poses, of frame `ee_dh` vs `ee_urdf`, and of A(q), over random q.
fn compare_with_urdf(dh: &Model, urdf: &Model, ee_dh: &str, ee_urdf: &str) -> (f64, f64, f64) {
    assert_eq!(dh.dof(), urdf.dof());
    let n = dh.dof();
    let (mut dd, mut du) = (dh.create_data(), urdf.create_data());
    let (fd, fu) = (dh.frame_id(ee_dh).unwrap(), urdf.frame_id(ee_urdf).unwrap());
    let mut rng = XorShift64Star(0xdead_beef_cafe_f00d);
    let (mut pose, mut ee, mut a): (f64, f64, f64) = (0.0, 0.0, 0.0);
    for _ in 0..40 {
        let q = rng.vector(n, PI);
        forward_kinematics(dh, &mut dd, &q).unwrap();
        forward_kinematics(urdf, &mut du, &q).unwrap();
        for i in 0..n {
            pose = pose.max(max_abs(
                &dd.body_poses[i].to_homogeneous(),
                &du.body_poses[i].to_homogeneous(),
            ));
        }
        ee = ee.max(max_abs(
            &dd.frame_poses[fd.0].to_homogeneous(),
            &du.frame_poses[fu.0].to_homogeneous(),
        ));
        let ad: DMatrix<f64> = mass_matrix(dh, &mut dd, &q).unwrap().clone();
        let au = mass_matrix(urdf, &mut du, &q).unwrap();
        a = a.max((&ad - au).amax());
    }
    (pose, ee, a)
}

#[test]
fn puma_akb_modified_dh_equals_the_akb_urdf() {
    let dh = from_modified_dh("puma560_akb_dh", &puma_akb_rows(), None).unwrap();
    let urdf = load_model_file("puma560_akb.urdf");
    // The URDF adds Ixx1 = Iyy1 = 0.175 to the json's Izz1-only link 1 (models/README.md);
    // link 1 only turns about z1, so those two moments cannot enter A: A must still agree.
    let (pose, ee, a) = compare_with_urdf(&dh, &urdf, "link6", "flange");
    println!("PUMA AKB, DH vs URDF: poses {pose:.3e}, flange {ee:.3e}, A {a:.3e}");
    assert!(pose < 1e-14 && ee < 1e-14, "{pose} {ee}");
    assert!(a < 1e-12, "{a}");
}

#[test]
fn puma_corke_standard_dh_equals_the_corke_urdf_and_rtb_mass_matrix() {
    let dh = from_standard_dh("puma560_corke_dh", &puma_corke_rows(), None).unwrap();
    let urdf = load_model_file("puma560_corke.urdf");
    // link6 of the DH model is DH frame 6; the URDF's `flange` is DH frame 6 too.
    let (pose, ee, a) = compare_with_urdf(&dh, &urdf, "link6", "flange");
    println!("PUMA Corke, standard DH vs URDF: poses {pose:.3e}, flange {ee:.3e}, A {a:.3e}");
    assert!(pose < 1e-14 && ee < 1e-14, "{pose} {ee}");
    assert!(a < 1e-12, "{a}");

    // Published: RTB-python tests/test_DHRobot.py test_inertia, M(qn) incl. G²Jm, 4 decimals.
    let published = puma560::rtb_inertia_at_qn();
    let mut data = dh.create_data();
    let m = mass_matrix(&dh, &mut data, &puma560::QN).unwrap();
    let err = (m - &published).amax();
    println!("PUMA Corke standard DH: max |M(qn) − RTB| = {err:.3e}");
    assert!(err <= 5.1e-5, "{err}\n{m}");
}
