//! Chapter 7, §7.1–7.2: macro/mini structures. The notes' 3-dof example in closed form (with
//! the misprint of Λ0(1) corrected), the composition J0 = [V J_M, J_m] (eq. 7.3) against the
//! whole-model Jacobian, Lemma 1 against the CRBA of the mini built as its own model, Lemma 2
//! against the dense formula (7.8) on a Panda and a PUMA on a gantry, Theorem 2 and Corollary
//! 2.1 over random states and directions, the general form (moving the split toward the base
//! never increases the effective mass), equality for prismatic mechanisms, typed errors and no
//! allocation per update.

mod support;

use nalgebra::{DMatrix, Matrix2, Matrix3, Matrix6xX, Vector3, Vector6};
use osc_core::dynamics::update_joint_space_model;
use osc_core::kinematics::{express_jacobian, frame_jacobian, point_jacobian};
use osc_core::macro_mini::{MacroMini, OperationalBlock, ThreeDofExample};
use osc_core::model::{JointKind, ModelBuilder};
use osc_core::operational::{Task, TaskDynamics, TaskSelection};
use osc_core::spatial::{SpatialInertia, Transform};
use osc_core::{Data, Model, OscError};
use support::counting_allocator::{CountingAllocator, allocations_after_warm_up};
use support::model_files::load_model_file;
use support::rng::{UniformSource, XorShift64Star};

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

fn planar() -> TaskSelection {
    TaskSelection::directions(&[Vector6::x(), Vector6::y()]).unwrap()
}

fn state(model: &Model, q: &[f64]) -> Data {
    let mut data = model.create_data();
    let qd = vec![0.0; model.dof()];
    update_joint_space_model(model, &mut data, q, &qd).unwrap();
    data
}

fn decomposition(
    model: &Model,
    split: usize,
    frame: &str,
    sel: TaskSelection,
    q: &[f64],
) -> MacroMini {
    let task = Task::new(model, frame, sel).unwrap();
    let mut mm = MacroMini::new(model, split, task).unwrap();
    mm.update(model, &state(model, q)).unwrap();
    mm
}

fn dm(
    v: nalgebra::MatrixView<'_, f64, nalgebra::Dyn, nalgebra::Dyn, nalgebra::U1, nalgebra::U6>,
) -> DMatrix<f64> {
    v.into_owned()
}

fn random_q(model: &Model, rng: &mut XorShift64Star) -> Vec<f64> {
    model
        .joints()
        .iter()
        .map(|j| {
            let (lo, hi) = (j.limits.lower.max(-3.0), j.limits.upper.min(3.0));
            rng.uniform(lo, hi)
        })
        .collect()
}

fn unit(rng: &mut XorShift64Star, m: usize) -> DMatrix<f64> {
    let v = DMatrix::from_fn(m, 1, |_, _| rng.uniform(-1.0, 1.0));
    let n = v.norm();
    v / n
}

fn form(a: &DMatrix<f64>, u: &DMatrix<f64>) -> f64 {
    (u.transpose() * a * u)[(0, 0)]
}

fn rel(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a - b).amax() / b.amax().max(1e-300)
}

// ---------------------------------------------------------------------------------------------
// The notes' example (Fig. 7.3)
// ---------------------------------------------------------------------------------------------

#[test]
fn builder_reproduces_the_urdf_model_exactly() {
    let built = ThreeDofExample::URDF.model().unwrap();
    let loaded = Model::from_urdf_str(osc_models::MACRO_MINI).unwrap();
    assert_eq!(built, loaded);
    assert_eq!(built, load_model_file("macro_mini.urdf"));
    // Other parameters give another model (the parameters are used).
    let other = ThreeDofExample::new(1.0, 2.0, 1.0)
        .unwrap()
        .model()
        .unwrap();
    assert_ne!(other, loaded);
    for bad in [(0.0, 1.0, 1.0), (1.0, -2.0, 1.0), (1.0, 1.0, f64::NAN)] {
        assert!(matches!(
            ThreeDofExample::new(bad.0, bad.1, bad.2),
            Err(OscError::InvalidArgument { .. })
        ));
    }
}

#[test]
fn three_dof_example_in_closed_form() {
    // I1 = 1, m2 = 2, m3 = 1, q2 = q3 = 0.5.
    let (i1, m2, m3, q2, q3) = (1.0, 2.0, 1.0, 0.5, 0.5);
    let ex = ThreeDofExample::new(i1, m2, m3).unwrap();
    let model = ex.model().unwrap();
    for q1 in [0.0, 0.7, -2.1] {
        let q = [q1, q2, q3];
        let data = state(&model, &q);
        // The notes' A(q).
        let a_notes = DMatrix::from_row_slice(
            3,
            3,
            &[
                i1 + m2 * q2 * q2 + m3 * (q2 * q2 + q3 * q3),
                -m3 * q3,
                m3 * q2,
                -m3 * q3,
                m2 + m3,
                0.0,
                m3 * q2,
                0.0,
                m3,
            ],
        );
        assert!((&data.joint_space.mass_matrix - &a_notes).amax() < 1e-12);
        // The notes' J0(1): the planar rows of J0 expressed in R1.
        let mut d = model.create_data();
        let ee = model.frame_id("ee").unwrap();
        let mut j0 = frame_jacobian(&model, &mut d, &q, ee).unwrap().clone();
        express_jacobian(&mut j0, &Transform::rotation_about(&Vector3::z(), q1));
        let j_notes = DMatrix::from_row_slice(2, 3, &[-q3, 1.0, 0.0, q2, 0.0, 1.0]);
        assert!((j0.rows(0, 2).into_owned() - &j_notes).amax() < 1e-12);

        // η from the notes' definition; Λ0(1) from their own A and J: Λ0(1)⁻¹ = J A⁻¹ Jᵀ.
        let eta = (i1 + m2 * q2 * q2) / (i1 + m2 * (q2 * q2 + q3 * q3));
        assert!((eta - 0.75).abs() < 1e-15);
        let lambda1 = (&j_notes * a_notes.clone().try_inverse().unwrap() * j_notes.transpose())
            .try_inverse()
            .unwrap();
        // The notes print Λ0(1)_11 = m2 + m3 η = 2.75: a misprint (m2 and m3 swapped). Their
        // own A and J give m3 + m2 η = 2.5.
        assert!((lambda1[(0, 0)] - (m3 + m2 * eta)).abs() < 1e-12);
        assert!((lambda1[(0, 0)] - 2.5).abs() < 1e-12);
        assert!((lambda1[(0, 0)] - (m2 + m3 * eta)).abs() > 0.2);
        assert!(lambda1[(0, 1)].abs() < 1e-12 && (lambda1[(1, 1)] - 1.0).abs() < 1e-12);

        let mm = decomposition(&model, 1, "ee", planar(), &q);
        let omega = Matrix2::new(q1.cos(), -q1.sin(), q1.sin(), q1.cos());
        let expected = omega * Matrix2::new(2.5, 0.0, 0.0, 1.0) * omega.transpose();
        let lambda0 = mm.inertia().unwrap();
        assert!(
            (lambda0 - expected).amax() < 1e-12,
            "Λ0 = Ω Λ0(1) Ωᵀ at q1 = {q1}"
        );
        assert!((lambda0 - ex.inertia(q)).amax() < 1e-12);
        // Λ_m = diag(m2 + m3, m3) = diag(3, 1) in R1 (= R0 at q1 = 0).
        let expected_m = omega * Matrix2::new(3.0, 0.0, 0.0, 1.0) * omega.transpose();
        let lm = mm.mini_inertia().unwrap();
        assert!((lm - expected_m).amax() < 1e-12);
        assert!((lm - ex.mini_inertia(q1)).amax() < 1e-12);
        if q1 == 0.0 {
            assert!((lm - Matrix2::new(3.0, 0.0, 0.0, 1.0)).amax() < 1e-12);
            assert!((lambda0 - Matrix2::new(2.5, 0.0, 0.0, 1.0)).amax() < 1e-12);
        }
        // A_m = A22 (Lemma 1) and the decomposition Λ0⁻¹ = Λ_m⁻¹ + Λ̄_C.
        assert!((mm.mini_mass_matrix() - a_notes.view((1, 1), (2, 2))).amax() < 1e-12);
        let sum = mm.mini_inertia_inverse() + mm.coupling_inertia_inverse();
        assert!((sum - mm.inertia_inverse()).amax() < 1e-14);
    }
}

// ---------------------------------------------------------------------------------------------
// Models: the mini alone, a PUMA on a gantry, prismatic mechanisms
// ---------------------------------------------------------------------------------------------

/// The mini (joints `split..`) as its own model, its base fixed at `base_pose` (the pose of the
/// macro's last link R_M at the current q_M: its base frame is then R0), with its frames.
fn mini_alone(model: &Model, base_pose: Transform, split: usize) -> Model {
    let mut b = ModelBuilder::new("mini");
    for k in split..model.dof() {
        let j = &model.joints()[k];
        let (parent, placement) = if k == split {
            (None, base_pose * j.placement)
        } else {
            (Some(model.parent(k).unwrap() - split), j.placement)
        };
        let body = b
            .add_joint(
                j.name.clone(),
                j.kind,
                parent,
                placement,
                j.axis.vector(),
                *model.inertia(k),
            )
            .unwrap();
        b.set_armature(body, j.armature).unwrap();
    }
    for f in model.frames() {
        if let Some(body) = f.body.filter(|&b| b >= split) {
            b.add_frame(f.name.clone(), Some(body - split), f.placement)
                .unwrap();
        }
    }
    b.build().unwrap()
}

/// `model` mounted on prismatic carriages along `axes` (masses `masses`): the carriages are
/// joints 0.., the model's joints follow.
fn on_carriages(model: &Model, name: &str, axes: &[Vector3<f64>], masses: &[f64]) -> Model {
    let mut b = ModelBuilder::new(name);
    let mut parent = None;
    for (i, (axis, &m)) in axes.iter().zip(masses).enumerate() {
        let box_inertia = Matrix3::identity() * (0.1 * m);
        let inertia =
            SpatialInertia::from_com(m, Vector3::new(0.0, 0.0, 0.05), box_inertia).unwrap();
        parent = Some(
            b.add_joint(
                format!("carriage{i}"),
                JointKind::Prismatic,
                parent,
                Transform::identity(),
                *axis,
                inertia,
            )
            .unwrap(),
        );
    }
    let offset = axes.len();
    for (k, j) in model.joints().iter().enumerate() {
        let p = model.parent(k).map(|p| p + offset).or(parent);
        let body = b
            .add_joint(
                j.name.clone(),
                j.kind,
                p,
                j.placement,
                j.axis.vector(),
                *model.inertia(k),
            )
            .unwrap();
        b.set_armature(body, j.armature).unwrap();
        b.set_limits(body, j.limits).unwrap();
    }
    for f in model.frames() {
        b.add_frame(
            f.name.clone(),
            f.body.map(|x| x + offset).or(parent),
            f.placement,
        )
        .unwrap();
    }
    b.build().unwrap()
}

/// The PUMA 560 (AKB) on its x–y gantry as shipped: `models/puma560_gantry.urdf` (joints
/// gantry_x, gantry_y, j1 .. j6; split 2).
fn puma_on_gantry() -> Model {
    load_model_file("puma560_gantry.urdf")
}

/// The same PUMA on light carriages (40 kg and 25 kg) built here, a second rig for Lemma 2.
fn puma_on_light_gantry() -> Model {
    let puma = load_model_file("puma560_akb.urdf");
    on_carriages(
        &puma,
        "puma560_light_gantry",
        &[Vector3::x(), Vector3::y()],
        &[40.0, 25.0],
    )
}

/// A Cartesian PPP arm (x, y, z carriages; `skew` tilts the second axis in the x–y plane)
/// on `macro_axes` prismatic carriages.
fn prismatic_rig(macro_axes: &[Vector3<f64>], skew: f64) -> Model {
    let mut b = ModelBuilder::new("ppp");
    let axes = [
        Vector3::x(),
        Vector3::new(skew.sin(), skew.cos(), 0.0),
        Vector3::z(),
    ];
    let mut parent = None;
    for (i, a) in axes.iter().enumerate() {
        let m = [3.0, 2.0, 1.0][i];
        let inertia = SpatialInertia::from_com(
            m,
            Vector3::new(0.1, -0.05, 0.2),
            Matrix3::identity() * 0.02 * m,
        )
        .unwrap();
        parent = Some(
            b.add_joint(
                format!("p{i}"),
                JointKind::Prismatic,
                parent,
                Transform::from_translation(Vector3::new(0.0, 0.0, 0.1)),
                *a,
                inertia,
            )
            .unwrap(),
        );
    }
    b.add_frame(
        "tool",
        parent,
        Transform::from_translation(Vector3::new(0.2, 0.1, -0.3)),
    )
    .unwrap();
    let ppp = b.build().unwrap();
    on_carriages(&ppp, "ppp_rig", macro_axes, &vec![8.0; macro_axes.len()])
}

// ---------------------------------------------------------------------------------------------
// Kinematics (7.2–7.4) and Lemma 1
// ---------------------------------------------------------------------------------------------

/// J0 = [V J_M, J_m] (eq. 7.3) against the whole model's frame Jacobian; J_m against the mini
/// built alone; A22 against the mini's CRBA (Lemma 1, 1e-12); Λ_m against the mini's own
/// TaskDynamics.
fn check_kinematics_and_lemma_1(
    model: &Model,
    split: usize,
    frame: &str,
    sel: TaskSelection,
    q: &[f64],
) {
    let data = state(model, q);
    let task = Task::new(model, frame, sel).unwrap();
    let mut mm = MacroMini::new(model, split, task).unwrap();
    mm.update(model, &data).unwrap();
    let mut d = model.create_data();
    let whole = frame_jacobian(model, &mut d, q, task.frame)
        .unwrap()
        .clone();
    let scale = whole.amax().max(1.0);
    assert!(
        (mm.basic_jacobian() - &whole).amax() < 1e-12 * scale,
        "J0 = [V J_M, J_m]"
    );
    // V J_M from its parts: J_M of the origin of R_M (a point Jacobian of the whole model).
    let body = mm.macro_body();
    let jm_point = point_jacobian(model, &mut d, q, Some(body), &Vector3::zeros())
        .unwrap()
        .clone();
    assert!((mm.macro_jacobian() - jm_point.columns(0, split)).amax() < 1e-12 * scale);
    let composed = mm.velocity_transformation() * mm.macro_jacobian();
    assert!((composed - whole.columns(0, split)).amax() < 1e-12 * scale);
    // The mini alone, fixed at R_M's current pose.
    let mini = mini_alone(model, data.body_poses[body], split);
    let mini_q = &q[split..];
    let mut md = mini.create_data();
    let mf = mini.frame_id(frame).unwrap();
    let mini_j = frame_jacobian(&mini, &mut md, mini_q, mf).unwrap().clone();
    assert!(
        (mm.mini_jacobian() - &mini_j).amax() < 1e-12 * scale,
        "J_m(0) of the mini alone"
    );
    // J_m(0) = diag(S_M, S_M) J_m(M) (eq. 7.2): the mini at the base, rotated.
    let mini_at_origin = mini_alone(model, Transform::identity(), split);
    let mut mo = mini_at_origin.create_data();
    let mut jm_in_m = frame_jacobian(&mini_at_origin, &mut mo, mini_q, mf)
        .unwrap()
        .clone();
    let s_m = *mm.macro_rotation();
    express_jacobian(&mut jm_in_m, &s_m.transpose());
    assert!((mm.mini_jacobian() - &jm_in_m).amax() < 1e-12 * scale);
    // Lemma 1: A_m (CRBA of the mini alone) = A22.
    let md = state(&mini, mini_q);
    let a_m = &md.joint_space.mass_matrix;
    assert!(
        (mm.mini_mass_matrix() - a_m).amax() < 1e-12 * a_m.amax(),
        "Lemma 1"
    );
    // Λ_m(0) = the mini's own operational inertia (TaskDynamics on the mini model).
    let mini_task = Task {
        frame: mf,
        selection: sel,
    };
    let mut td = TaskDynamics::new(&mini, mini_task).unwrap();
    let conditioning = td.update(&mini, &md).unwrap();
    let lm_inv = dm(mm.mini_inertia_inverse());
    assert!(
        rel(&lm_inv, &td.inertia_inverse().into_owned()) < 1e-10,
        "Λ_m⁻¹ of the mini alone"
    );
    if let (Ok(lm), false) = (mm.mini_inertia(), conditioning.regularized) {
        assert!(rel(&lm.into_owned(), &td.inertia().into_owned()) < 1e-8);
    }
}

#[test]
fn composition_and_lemma_1_on_three_models() {
    let mut rng = XorShift64Star(0x7a11_0001);
    let panda = load_model_file("panda.urdf");
    let gantry = puma_on_gantry();
    let three = ThreeDofExample::URDF.model().unwrap();
    for _ in 0..20 {
        let q = random_q(&panda, &mut rng);
        check_kinematics_and_lemma_1(&panda, 1, "hand_tcp", TaskSelection::Pose, &q);
        check_kinematics_and_lemma_1(&panda, 3, "flange", TaskSelection::Position, &q);
        check_kinematics_and_lemma_1(&panda, 4, "hand_tcp", TaskSelection::Orientation, &q);
        let q = random_q(&gantry, &mut rng);
        check_kinematics_and_lemma_1(&gantry, 2, "flange", TaskSelection::Pose, &q);
        check_kinematics_and_lemma_1(&gantry, 1, "flange", TaskSelection::Pose, &q);
        let q = random_q(&three, &mut rng);
        check_kinematics_and_lemma_1(&three, 1, "ee", planar(), &q);
    }
}

// ---------------------------------------------------------------------------------------------
// Lemma 2 (eq. 7.7–7.8) against the dense formula
// ---------------------------------------------------------------------------------------------

/// (Λ0⁻¹, Λ_m⁻¹, Λ̄_C) by the notes' dense formulas: Λ0⁻¹ = J A⁻¹ Jᵀ, Λ_m⁻¹ = J_m A22⁻¹ J_mᵀ,
/// Λ̄_C = (V J_M − J_m A22⁻¹ A21)(A11 − A12 A22⁻¹ A21)⁻¹(…)ᵀ (eq. 7.8), with the task's S.
fn dense_lemma_2(
    model: &Model,
    split: usize,
    task: Task,
    q: &[f64],
) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let data = state(model, q);
    let n = model.dof();
    let a = data.joint_space.mass_matrix.clone();
    let mut d = model.create_data();
    let j0: Matrix6xX<f64> = frame_jacobian(model, &mut d, q, task.frame)
        .unwrap()
        .clone();
    let s = task.selection.matrix();
    let m = task.dim();
    let j = s.rows(0, m) * &j0;
    let (nm, nn) = (split, n - split);
    let a11 = a.view((0, 0), (nm, nm)).into_owned();
    let a21 = a.view((nm, 0), (nn, nm)).into_owned();
    let a22 = a.view((nm, nm), (nn, nn)).into_owned();
    let a22_inv = a22.try_inverse().unwrap();
    let jm_macro = j.columns(0, nm).into_owned(); // = S V J_M (eq. 7.3)
    let jm = j.columns(nm, nn).into_owned();
    let lambda0_inv = &j * a.try_inverse().unwrap() * j.transpose();
    let lambda_m_inv = &jm * &a22_inv * jm.transpose();
    let schur = &a11 - a21.transpose() * &a22_inv * &a21;
    let c = &jm_macro - &jm * &a22_inv * &a21;
    let coupling = &c * schur.try_inverse().unwrap() * c.transpose();
    (lambda0_inv, lambda_m_inv, coupling)
}

fn check_lemma_2(
    model: &Model,
    split: usize,
    frame: &str,
    sel: TaskSelection,
    q: &[f64],
    tol: f64,
) -> f64 {
    let task = Task::new(model, frame, sel).unwrap();
    let mm = decomposition(model, split, frame, sel, q);
    let (l0, lm, lc) = dense_lemma_2(model, split, task, q);
    let scale = l0.amax();
    let errs = [
        (dm(mm.inertia_inverse()) - &l0).amax() / scale,
        (dm(mm.mini_inertia_inverse()) - &lm).amax() / scale,
        (dm(mm.coupling_inertia_inverse()) - &lc).amax() / scale,
        // The identity (7.7) of the dense matrices themselves.
        (&lm + &lc - &l0).amax() / scale,
    ];
    let worst = errs.iter().cloned().fold(0.0, f64::max);
    assert!(
        worst < tol,
        "Lemma 2 on {} split at {split}: {errs:?}",
        model.name()
    );
    // Λ0 agrees with the whole model's TaskDynamics.
    let data = state(model, q);
    let mut td = TaskDynamics::new(model, task).unwrap();
    td.update(model, &data).unwrap();
    assert!(
        rel(
            &dm(mm.inertia_inverse()),
            &td.inertia_inverse().into_owned()
        ) < tol
    );
    worst
}

#[test]
fn lemma_2_on_the_panda_split_at_joint_1() {
    let panda = load_model_file("panda.urdf");
    let mut rng = XorShift64Star(0x7a11_0002);
    let mut worst: f64 = 0.0;
    for _ in 0..200 {
        let q = random_q(&panda, &mut rng);
        worst = worst.max(check_lemma_2(
            &panda,
            1,
            "hand_tcp",
            TaskSelection::Pose,
            &q,
            1e-10,
        ));
        worst = worst.max(check_lemma_2(
            &panda,
            2,
            "flange",
            TaskSelection::Position,
            &q,
            1e-10,
        ));
    }
    eprintln!("Lemma 2, Panda: largest relative deviation from the dense (7.8) {worst:.2e}");
}

#[test]
fn lemma_2_on_a_puma_on_a_gantry() {
    for rig in [puma_on_gantry(), puma_on_light_gantry()] {
        assert_eq!(rig.dof(), 8);
        let mut rng = XorShift64Star(0x7a11_0003);
        let mut worst: f64 = 0.0;
        for _ in 0..200 {
            let q = random_q(&rig, &mut rng);
            worst = worst.max(check_lemma_2(
                &rig,
                2,
                "flange",
                TaskSelection::Pose,
                &q,
                1e-10,
            ));
            worst = worst.max(check_lemma_2(
                &rig,
                1,
                "flange",
                TaskSelection::Pose,
                &q,
                1e-10,
            ));
        }
        eprintln!(
            "Lemma 2, {}: largest relative deviation {worst:.2e}",
            rig.name()
        );
    }
}

// ---------------------------------------------------------------------------------------------
// Theorem 2, Corollary 2.1 and the general form
// ---------------------------------------------------------------------------------------------

/// Theorem 2 (eq. 7.12): for random unit w, wᵀΛ0⁻¹w ≥ wᵀΛ_m⁻¹w (σ_w(Λ0) ≤ σ_w(Λ_m)), and
/// Λ̄_C ⪰ 0; returns the largest relative violation (≤ 0 means none).
fn theorem_2(
    l0_inv: &DMatrix<f64>,
    lm_inv: &DMatrix<f64>,
    lc: &DMatrix<f64>,
    rng: &mut XorShift64Star,
) -> f64 {
    let m = l0_inv.nrows();
    let mut worst = f64::NEG_INFINITY;
    for _ in 0..20 {
        let w = unit(rng, m);
        let (a, b) = (form(l0_inv, &w), form(lm_inv, &w));
        worst = worst.max((b - a) / a);
    }
    // Λ̄_C ⪰ 0: its smallest eigenvalue, relative to ‖Λ0⁻¹‖, is a violation when negative.
    let min_eig = lc.clone().symmetric_eigen().eigenvalues.min();
    worst.max(-min_eig / l0_inv.norm())
}

#[test]
fn theorem_2_and_corollary_2_1_over_random_states() {
    let panda = load_model_file("panda.urdf");
    let rig = puma_on_gantry();
    let mut rng = XorShift64Star(0x7a11_0004);
    let mut worst: f64 = f64::NEG_INFINITY;
    for _ in 0..300 {
        for (model, split, frame) in [(&panda, 1, "hand_tcp"), (&rig, 2, "flange")] {
            let q = random_q(model, &mut rng);
            let mm = decomposition(model, split, frame, TaskSelection::Pose, &q);
            let (l0, lm, lc) = (
                dm(mm.inertia_inverse()),
                dm(mm.mini_inertia_inverse()),
                dm(mm.coupling_inertia_inverse()),
            );
            worst = worst.max(theorem_2(&l0, &lm, &lc, &mut rng));
            // Corollary 2.1 on the linear and angular blocks (eq. 7.14–7.18).
            for block in [OperationalBlock::Linear, OperationalBlock::Angular] {
                let b = mm.block(block).unwrap();
                let to = |x: Matrix3<f64>| DMatrix::from_column_slice(3, 3, x.as_slice());
                let (bl0, blm, blc) = (
                    to(b.inertia_inverse),
                    to(b.mini_inertia_inverse),
                    to(b.coupling_inertia_inverse),
                );
                assert!((&blm + &blc - &bl0).amax() < 1e-12 * bl0.amax(), "eq. 7.15");
                worst = worst.max(theorem_2(&bl0, &blm, &blc, &mut rng));
                // The block equals the decomposition of the position / orientation task.
                let sel = match block {
                    OperationalBlock::Linear => TaskSelection::Position,
                    OperationalBlock::Angular => TaskSelection::Orientation,
                };
                let part = decomposition(model, split, frame, sel, &q);
                assert!(rel(&dm(part.inertia_inverse()), &bl0) < 1e-12);
                assert!((dm(part.coupling_inertia_inverse()) - &blc).amax() < 1e-12 * bl0.amax());
                // Effective masses m_u = 1/(uᵀΛ⁻¹u) (eq. 7.18) compared directly.
                let u = unit(&mut rng, 3);
                let (m_u, m_u_mini) = (1.0 / form(&bl0, &u), 1.0 / form(&blm, &u));
                assert!(m_u <= m_u_mini * (1.0 + 1e-12));
                if let (Some(l), Some(lmini)) = (b.inertia, b.mini_inertia) {
                    let (l, lmini) = (to(l), to(lmini));
                    assert!(rel(&(&l * &bl0), &DMatrix::identity(3, 3)) < 1e-8);
                    assert!(rel(&(&lmini * &blm), &DMatrix::identity(3, 3)) < 1e-6);
                }
            }
        }
    }
    eprintln!("Theorem 2 / Corollary 2.1: largest relative violation {worst:.2e} (≤ 0: none)");
    assert!(worst <= 1e-12);
}

fn rank(j: &Matrix6xX<f64>, rows: &[usize]) -> usize {
    let sub = DMatrix::from_fn(rows.len(), j.ncols(), |r, c| j[(rows[r], c)]);
    let s = sub.svd(false, false).singular_values;
    let max = s.max();
    s.iter().filter(|&&v| v > 1e-8 * max).count()
}

/// The general form of Theorem 2: for every split of the Panda whose distal Jacobian has rank
/// m, moving the split toward the base never increases the effective mass 1/(uᵀΛ_m⁻¹u) along
/// any direction u; the whole arm's (Λ0) is below them all. The mini's Λ_m⁻¹ of every split is
/// checked against the dense J_m A22⁻¹ J_mᵀ first, so the chain is not only the construction.
#[test]
fn moving_the_split_toward_the_base_never_increases_the_effective_mass() {
    let panda = load_model_file("panda.urdf");
    let n = panda.dof();
    let mut rng = XorShift64Star(0x7a11_0005);
    let mut worst: f64 = f64::NEG_INFINITY;
    let mut chains = 0;
    for (sel, rows) in [
        (TaskSelection::Pose, vec![0, 1, 2, 3, 4, 5]),
        (TaskSelection::Position, vec![0, 1, 2]),
        (TaskSelection::Orientation, vec![3, 4, 5]),
    ] {
        let m = sel.dim();
        for _ in 0..100 {
            let q = random_q(&panda, &mut rng);
            let task = Task::new(&panda, "hand_tcp", sel).unwrap();
            // Splits 1 ..= n − m whose distal Jacobian spans the task.
            let mut forms: Vec<DMatrix<f64>> = Vec::new();
            let mut d = panda.create_data();
            let j0 = frame_jacobian(&panda, &mut d, &q, task.frame)
                .unwrap()
                .clone();
            for split in (1..=n - m).rev() {
                let distal = Matrix6xX::from_fn(n - split, |r, c| j0[(r, split + c)]);
                if rank(&distal, &rows) < m {
                    continue; // this distal set does not span the task; a larger one may
                }
                let mm = decomposition(&panda, split, "hand_tcp", sel, &q);
                let (_, lm, _) = dense_lemma_2(&panda, split, task, &q);
                assert!(rel(&dm(mm.mini_inertia_inverse()), &lm) < 1e-9);
                forms.push(dm(mm.mini_inertia_inverse()));
                if split == 1 {
                    forms.push(dm(mm.inertia_inverse()));
                }
            }
            chains += 1;
            for _ in 0..10 {
                let u = unit(&mut rng, m);
                let masses: Vec<f64> = forms.iter().map(|f| 1.0 / form(f, &u)).collect();
                for w in masses.windows(2) {
                    // w[0]: split further from the base, w[1]: one joint closer.
                    worst = worst.max((w[1] - w[0]) / w[0]);
                }
            }
        }
    }
    eprintln!(
        "general Theorem 2 on {chains} Panda states: largest relative increase of the effective mass {worst:.2e}"
    );
    assert!(worst <= 1e-12, "effective mass increased by {worst:e}");
}

/// Equality of Theorem 2 for prismatic mechanisms: a Cartesian PPP mini on prismatic
/// carriages has Λ̄_C = 0 (Λ0 = Λ_m) at every state; a prismatic mini with a skewed axis does
/// not (the notes' "prismatic joints only" needs orthogonal mini axes).
#[test]
fn prismatic_mechanisms_give_equality() {
    let macro_axes = [
        Vector3::new(1.0, 1.0, 0.0) / 2f64.sqrt(),
        Vector3::new(0.0, 0.6, 0.8),
    ];
    let cartesian = prismatic_rig(&macro_axes, 0.0);
    let mut rng = XorShift64Star(0x7a11_0006);
    let mut worst: f64 = 0.0;
    for _ in 0..50 {
        let q: Vec<f64> = (0..cartesian.dof())
            .map(|_| rng.uniform(-1.0, 1.0))
            .collect();
        for split in [1, 2] {
            let mm = decomposition(&cartesian, split, "tool", TaskSelection::Position, &q);
            let lc = dm(mm.coupling_inertia_inverse());
            let l0 = dm(mm.inertia_inverse());
            worst = worst.max(lc.amax() / l0.amax());
            let (a, b) = (
                mm.inertia().unwrap().into_owned(),
                mm.mini_inertia().unwrap().into_owned(),
            );
            assert!((&a - &b).amax() < 1e-10 * b.amax());
        }
    }
    eprintln!("prismatic equality: max |Λ̄_C| / |Λ0⁻¹| = {worst:.2e}");
    assert!(worst < 1e-13);
    // A skewed mini axis (30°): the bound is strict somewhere.
    let skewed = prismatic_rig(&macro_axes, 0.5);
    let mm = decomposition(
        &skewed,
        2,
        "tool",
        TaskSelection::Position,
        &[0.1, 0.2, 0.3, 0.4, 0.5],
    );
    let skew_ratio = dm(mm.coupling_inertia_inverse()).amax() / dm(mm.inertia_inverse()).amax();
    eprintln!("skewed PPP mini: max |Λ̄_C| / |Λ0⁻¹| = {skew_ratio:.2e}");
    assert!(skew_ratio > 1e-4, "equality needs orthogonal mini axes");
}

// ---------------------------------------------------------------------------------------------
// Errors and allocation
// ---------------------------------------------------------------------------------------------

#[test]
fn bad_splits_are_typed_errors() {
    let panda = load_model_file("panda.urdf");
    let pose = Task::new(&panda, "hand_tcp", TaskSelection::Pose).unwrap();
    let position = Task::new(&panda, "hand_tcp", TaskSelection::Position).unwrap();
    let orientation = Task::new(&panda, "hand_tcp", TaskSelection::Orientation).unwrap();
    match MacroMini::new(&panda, 0, pose) {
        Err(OscError::InvalidArgument { argument, reason }) => {
            assert_eq!(argument, "split_joint");
            assert!(reason.contains("n_M ≥ 1"), "{reason}");
        }
        other => panic!("{other:?}"),
    }
    for split in [7, 8, 100] {
        assert_eq!(
            MacroMini::new(&panda, split, pose).unwrap_err(),
            OscError::IndexOutOfRange {
                kind: "split joint",
                index: split,
                len: 7
            }
        );
    }
    // n_m < m (eq. 7.1): a 5-dof mini for a pose; a 3-dof mini only for 3-dimensional tasks.
    match MacroMini::new(&panda, 2, pose) {
        Err(OscError::InvalidArgument { argument, reason }) => {
            assert_eq!(argument, "split_joint");
            assert!(
                reason.contains("n_m = 5") && reason.contains("m = 6") && reason.contains("7.1"),
                "{reason}"
            );
        }
        other => panic!("{other:?}"),
    }
    let err = MacroMini::new(&panda, 4, pose).unwrap_err();
    assert!(err.to_string().contains("n_m = 3"), "{err}");
    assert!(MacroMini::new(&panda, 4, position).is_ok());
    assert!(MacroMini::new(&panda, 4, orientation).is_ok());
    assert!(MacroMini::new(&panda, 5, position).is_err());
    // A frame the mini does not carry.
    let link2 = Task::new(&panda, "panda_link2", TaskSelection::Position).unwrap();
    let err = MacroMini::new(&panda, 3, link2).unwrap_err();
    assert!(err.to_string().contains("not carried by the mini"), "{err}");
    // A mini that is not one subtree (a branching tree split before one arm).
    let tree = load_model_file("branching_test.urdf");
    let names: Vec<&str> = tree.joint_names().collect();
    let l_shoulder = names.iter().position(|n| *n == "l_shoulder_joint").unwrap();
    let tool = Task::new(
        &tree,
        "l_tool",
        TaskSelection::Directions {
            rows: nalgebra::SMatrix::<f64, 6, 6>::identity(),
            count: 1,
        },
    )
    .unwrap();
    let err = MacroMini::new(&tree, l_shoulder, tool).unwrap_err();
    assert!(err.to_string().contains("one subtree"), "{err}");
    // The block of a task other than a pose.
    let mm = decomposition(
        &panda,
        1,
        "hand_tcp",
        TaskSelection::Position,
        &[0.0, -0.5, 0.0, -2.0, 0.0, 1.5, 0.7],
    );
    assert!(matches!(
        mm.block(OperationalBlock::Linear),
        Err(OscError::InvalidArgument {
            argument: "block",
            ..
        })
    ));
    // A workspace of another model.
    let mut mm = MacroMini::new(&panda, 1, pose).unwrap();
    let three = ThreeDofExample::URDF.model().unwrap();
    assert!(matches!(
        mm.update(&three, &three.create_data()),
        Err(OscError::WorkspaceMismatch { .. })
    ));
}

#[test]
fn a_singular_mini_reports_a_typed_error_for_its_own_inertia_only() {
    // The PUMA wrist lock (q5 = 0 in AKB angles) is a singularity of the mini of the gantry rig.
    let rig = puma_on_gantry();
    let q = [0.3, -0.2, 0.0, -0.5, 0.8, 0.2, 0.0, 0.0];
    let mm = decomposition(&rig, 2, "flange", TaskSelection::Pose, &q);
    assert!(matches!(
        mm.mini_inertia(),
        Err(OscError::SingularMatrix { .. })
    ));
    assert!(mm.mini_inertia_inverse().iter().all(|v| v.is_finite()));
    // Along the mini's singular direction w, Λ_m⁻¹ vanishes (to rounding); Λ0⁻¹ = Λ_m⁻¹ + Λ̄_C
    // keeps what the gantry's translations supply there.
    let lm = dm(mm.mini_inertia_inverse());
    let eig = lm.clone().symmetric_eigen();
    let w = eig.eigenvectors.column(eig.eigenvalues.imin()).into_owned();
    let scale = dm(mm.inertia_inverse()).norm();
    let along = |a: &DMatrix<f64>| (w.transpose() * a * &w)[(0, 0)] / scale;
    let (mini_along, whole_along) = (along(&lm), along(&dm(mm.inertia_inverse())));
    eprintln!(
        "wrist lock: w = {:?}, wᵀΛ_m⁻¹w = {mini_along:.1e}, wᵀΛ0⁻¹w = {whole_along:.1e} (relative)",
        w.as_slice()
    );
    assert!(mini_along.abs() < 1e-12);
    let coupling_along = along(&dm(mm.coupling_inertia_inverse()));
    assert!((whole_along - coupling_along).abs() < 1e-12);
    // Here the gantry's translations supply that direction: Λ0 exists where Λ_m does not.
    assert!(whole_along > 1e-6);
    assert!(mm.inertia().is_ok());
}

#[test]
fn update_does_not_allocate() {
    let rig = puma_on_gantry();
    let task = Task::new(&rig, "flange", TaskSelection::Pose).unwrap();
    let mut mm = MacroMini::new(&rig, 2, task).unwrap();
    let mut data = rig.create_data();
    let q = [0.1, 0.2, 0.3, -0.4, 0.5, -0.6, 0.7, 0.8];
    let qd = [0.0; 8];
    let allocations = allocations_after_warm_up(|| {
        update_joint_space_model(&rig, &mut data, &q, &qd).unwrap();
        mm.update(&rig, &data).unwrap();
        let b = mm.block(OperationalBlock::Linear).unwrap();
        std::hint::black_box(b);
    });
    assert_eq!(allocations, 0);
}
