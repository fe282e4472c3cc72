//! Chapter 8, multi-arm systems: the load model (eq. 8.2–8.7), Lemma 4 against the CRBA of
//! the arm carrying the load, the augmented object (Theorem 3 by kinetic energy, μ_i by
//! inverse dynamics), the virtual linkage and the force distributions, Theorem 4 on two
//! Pandas, the multi-arm controller in a dense closed-chain solve (ẍ = F*, internal forces,
//! null-space consistency) and no allocation per control step.

mod support;

use nalgebra::{DMatrix, DVector, Matrix3, Matrix6, Matrix6xX, Vector3, Vector6};
use osc_core::dynamics::{mass_matrix, nonlinear_effects};
use osc_core::kinematics::frame_pose;
use osc_core::multi_arm::distribution::jacobian_gram;
use osc_core::multi_arm::load::{
    com_velocity_transform, load_bias_forces, load_inertia_at_com, load_inertia_at_point,
    load_inertia_transported,
};
use osc_core::multi_arm::redundant::{loaded_mass_matrix, multi_arm_consistent_inverse};
use osc_core::multi_arm::{
    AugmentedObject, MinimumEffort, MultiArmReference, MultiArmRig, MultiArmTracking, RigArm,
    RigData, RigObject, VirtualLinkage, WrenchDistribution, degrees_of_redundancy,
    minimum_norm_grasp_wrenches, reflected_load,
};
use osc_core::operational::controllers::ServoGains;
use osc_core::operational::reference::PoseReference;
use osc_core::operational::representation_inertia::task_inertia_in_representation;
use osc_core::redundancy::PostureTask;
use osc_core::spatial::representation::{
    OrientationRepresentation, PositionRepresentation, orientation_coordinates,
    representation_left_inverse, representation_matrix,
};
use osc_core::spatial::{SpatialInertia, SpatialMotion, Transform};
use osc_core::{ControlInput, Controller, Model, OscError};
use support::bodies::box_moments;
use support::counting_allocator::{CountingAllocator, allocations_after_warm_up};
use support::model_files::load_model_file;
use support::rng::{UniformSource, XorShift64Star};

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

const G0: Vector3<f64> = Vector3::new(0.0, 0.0, -9.81);

fn rel(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a - b).amax() / b.amax().max(1e-300)
}

fn v6(v: &Vector6<f64>) -> DMatrix<f64> {
    DMatrix::from_column_slice(6, 1, v.as_slice())
}

fn m6(m: &Matrix6<f64>) -> DMatrix<f64> {
    DMatrix::from_column_slice(6, 6, m.as_slice())
}

/// The held box: 2 kg, 0.3 × 0.2 × 0.1 m, centre of mass off the operational point.
fn box_inertia() -> SpatialInertia {
    SpatialInertia::from_com(
        2.0,
        Vector3::new(0.03, -0.02, 0.01),
        Matrix3::from_diagonal(&box_moments(2.0, [0.3, 0.2, 0.1])),
    )
    .unwrap()
}

struct ArmSpec {
    file: &'static str,
    frame: &'static str,
    base: Transform,
    q: Vec<f64>,
}

/// A consistent rig: each arm at its q, the object frame at the mean of the grasp points
/// (rotated generically), `object_to_grasp` from the grasp poses.
fn make_rig(
    specs: &[ArmSpec],
    object: SpatialInertia,
    gravity: Vector3<f64>,
) -> (MultiArmRig, Vec<f64>) {
    let mut poses = Vec::new();
    let mut models = Vec::new();
    for s in specs {
        let model = load_model_file(s.file);
        let f = model.frame_id(s.frame).unwrap();
        let mut data = model.create_data();
        let pose = s
            .base
            .compose(&frame_pose(&model, &mut data, &s.q, f).unwrap());
        poses.push(pose);
        models.push((model, f));
    }
    let centre = poses.iter().map(|p| p.translation).sum::<Vector3<f64>>() / poses.len() as f64;
    let world_t_o = Transform::new(
        Transform::rotation_about(&Vector3::new(0.3, -0.5, 0.8).normalize(), 0.7),
        centre + Vector3::new(0.01, 0.02, -0.015),
    );
    let arms = specs
        .iter()
        .zip(models)
        .zip(&poses)
        .map(|((s, (model, f)), pose)| RigArm {
            model,
            base: s.base,
            grasp_frame: f,
            object_to_grasp: world_t_o.inverse().compose(pose),
        })
        .collect();
    let q = specs.iter().flat_map(|s| s.q.clone()).collect();
    (
        MultiArmRig::new(arms, RigObject { inertia: object }, gravity).unwrap(),
        q,
    )
}

fn yaw(angle: f64, at: [f64; 3]) -> Transform {
    Transform::new(
        Transform::rotation_about(&Vector3::z(), angle),
        Vector3::new(at[0], at[1], at[2]),
    )
}

fn two_pumas(gravity: Vector3<f64>) -> (MultiArmRig, Vec<f64>) {
    make_rig(
        &[
            ArmSpec {
                file: "puma560_akb.urdf",
                frame: "flange",
                base: yaw(0.0, [0.0, 0.0, 0.0]),
                q: vec![0.1, -0.5, 0.4, 0.3, 0.6, -0.2],
            },
            ArmSpec {
                file: "puma560_akb.urdf",
                frame: "flange",
                base: yaw(std::f64::consts::PI, [1.1, 0.05, 0.0]),
                q: vec![-0.2, -0.4, 0.5, -0.3, 0.7, 0.4],
            },
        ],
        box_inertia(),
        gravity,
    )
}

fn three_pumas(gravity: Vector3<f64>) -> (MultiArmRig, Vec<f64>) {
    let specs: Vec<ArmSpec> = (0..3)
        .map(|k| {
            let a = 2.0 * std::f64::consts::PI * k as f64 / 3.0;
            ArmSpec {
                file: "puma560_akb.urdf",
                frame: "flange",
                base: yaw(
                    a + std::f64::consts::PI,
                    [0.9 * a.cos(), 0.9 * a.sin(), 0.0],
                ),
                q: vec![
                    0.1 * k as f64,
                    -0.5 + 0.05 * k as f64,
                    0.4,
                    0.3,
                    0.6 - 0.1 * k as f64,
                    -0.2,
                ],
            }
        })
        .collect();
    make_rig(&specs, box_inertia(), gravity)
}

fn two_pandas(gravity: Vector3<f64>) -> (MultiArmRig, Vec<f64>) {
    make_rig(
        &[
            ArmSpec {
                file: "panda.urdf",
                frame: "flange",
                base: yaw(0.3, [0.0, -0.45, 0.0]),
                q: vec![0.2, -0.5, 0.1, -2.0, 0.2, 1.6, 0.6],
            },
            ArmSpec {
                file: "panda.urdf",
                frame: "flange",
                base: yaw(-0.2, [0.05, 0.45, 0.02]),
                q: vec![-0.3, -0.6, -0.1, -2.2, -0.1, 1.7, 0.9],
            },
        ],
        box_inertia(),
        gravity,
    )
}

/// A rig velocity that respects the loop closure: q̇_i = J_i⁺ ν + (I − J_i⁺ J_i) z_i.
fn consistent_velocity(
    rig: &MultiArmRig,
    data: &mut RigData,
    aug: &mut AugmentedObject,
    q: &[f64],
    nu: &Vector6<f64>,
    rng: &mut XorShift64Star,
) -> Vec<f64> {
    aug.update(rig, data, q, &vec![0.0; rig.dof()]).unwrap();
    let mut qd = vec![0.0; rig.dof()];
    for i in 0..rig.arm_count() {
        let j = DMatrix::from_column_slice(
            6,
            aug.arm_jacobian(i).ncols(),
            aug.arm_jacobian(i).as_slice(),
        );
        let n = j.ncols();
        let pinv = j.transpose() * (&j * j.transpose()).try_inverse().unwrap();
        let z = DVector::from_vec(rng.vector(n, 0.5));
        let v = &pinv * DVector::from_column_slice(nu.as_slice())
            + (DMatrix::identity(n, n) - &pinv * &j) * z;
        qd[rig.joint_range(i)].copy_from_slice(v.as_slice());
    }
    qd
}

#[test]
fn load_inertia_is_the_kinetic_energy_of_the_rigid_load() {
    // Eq. 8.4 against ½ vᵀ I v of the spatial inertia, in the object's axes and rotated.
    let inertia = box_inertia();
    let r = inertia.com();
    let i_c = inertia.inertia_com();
    let transported = load_inertia_transported(inertia.mass, &i_c, &r);
    let t = com_velocity_transform(&r);
    let via_com = t.transpose() * load_inertia_at_com(inertia.mass, &i_c) * t;
    assert!(rel(&m6(&via_com), &m6(&transported)) < 1e-14);
    let rot = Transform::rotation_about(&Vector3::new(1.0, 2.0, -0.5).normalize(), 1.1);
    let world = load_inertia_at_point(&inertia, &rot);
    assert!(
        rel(
            &m6(&load_inertia_at_point(&inertia, &Matrix3::identity())),
            &m6(&transported)
        ) < 1e-14
    );
    let mut rng = XorShift64Star(3);
    for _ in 0..20 {
        let nu = Vector6::from_vec(rng.vector(6, 2.0));
        let (v, w) = (
            nu.fixed_rows::<3>(0).into_owned(),
            nu.fixed_rows::<3>(3).into_owned(),
        );
        // The body velocity in the object frame (origin x).
        let energy = inertia.kinetic_energy(&SpatialMotion::new(
            rot.transpose() * w,
            rot.transpose() * v,
        ));
        let quad = 0.5 * nu.dot(&(world * nu));
        assert!(
            (quad - energy).abs() < 1e-12 * energy.abs().max(1.0),
            "{quad} vs {energy}"
        );
        // Eq. 8.3 (corrected sign): v_c = v + ω × r.
        let vc = t * Vector6::new(v.x, v.y, v.z, w.x, w.y, w.z);
        assert!((vc.fixed_rows::<3>(0) - (v + w.cross(&r))).amax() < 1e-14);
    }
}

#[test]
fn load_inertia_in_a_representation_keeps_the_kinetic_energy() {
    // Eq. 8.6: Λ_L(x) = E⁻ᵀ Λ_L(0) E⁻¹ gives ½ ẋᵀ Λ_L(x) ẋ = T for ẋ = E ν (spherical
    // position, ZXZ Euler angles: square E).
    let inertia = box_inertia();
    let rot = Transform::rotation_about(&Vector3::new(0.2, 1.0, 0.4).normalize(), 0.9);
    let lambda0 = load_inertia_at_point(&inertia, &rot);
    let p = Vector3::new(0.4, 0.3, 0.5);
    let (pr, rr) = (
        PositionRepresentation::Spherical,
        OrientationRepresentation::EulerAngles,
    );
    let x_p = osc_core::spatial::representation::position_coordinates(pr, &p).unwrap();
    let mut x_r = [0.0; 3];
    orientation_coordinates(rr, &rot, &mut x_r).unwrap();
    let mut e = DMatrix::zeros(6, 6);
    let mut e_inv = DMatrix::zeros(6, 6);
    representation_matrix(pr, &x_p, rr, &x_r, &mut e).unwrap();
    representation_left_inverse(pr, &x_p, rr, &x_r, &mut e_inv).unwrap();
    let mut lambda_x = DMatrix::zeros(6, 6);
    task_inertia_in_representation(&lambda0, &e_inv, &mut lambda_x).unwrap();
    let mut rng = XorShift64Star(5);
    for _ in 0..10 {
        let nu = DVector::from_vec(rng.vector(6, 1.0));
        let xd = &e * &nu;
        let t_x = 0.5 * xd.dot(&(&lambda_x * &xd));
        let t0 = 0.5 * nu.dot(&(m6(&lambda0) * &nu));
        assert!((t_x - t0).abs() < 1e-12 * t0, "{t_x} vs {t0}");
    }
}

#[test]
fn load_bias_forces_are_newton_euler() {
    // F_L = Λ_L(0)[a; α] + μ_L + p_L against the spatial equation f = I a_s + v ×* I v − I a_g
    // in the object frame (a_s the spatial acceleration, a_g the gravity acceleration).
    let inertia = box_inertia();
    let mut rng = XorShift64Star(11);
    for _ in 0..10 {
        let w = Vector3::from_vec(rng.vector(3, 2.0));
        let v = Vector3::from_vec(rng.vector(3, 1.0));
        let a = Vector3::from_vec(rng.vector(3, 3.0));
        let alpha = Vector3::from_vec(rng.vector(3, 3.0));
        let (mu, p) = load_bias_forces(
            inertia.mass,
            &inertia.inertia_com(),
            &inertia.com(),
            &w,
            &G0,
        );
        let lambda = load_inertia_at_point(&inertia, &Matrix3::identity());
        let f = lambda * Vector6::new(a.x, a.y, a.z, alpha.x, alpha.y, alpha.z) + mu + p;
        let vel = SpatialMotion::new(w, v);
        // Spatial acceleration of the origin: classical a − ω × v; gravity as −g0 base acceleration.
        let acc = SpatialMotion::new(alpha, a - w.cross(&v) - G0);
        let iv = inertia.mul_motion(&vel);
        let ia = inertia.mul_motion(&acc);
        let vxf = vel.cross_force(&iv);
        let n = ia.angular + vxf.angular;
        let fl = ia.linear + vxf.linear;
        let expect = Vector6::new(fl.x, fl.y, fl.z, n.x, n.y, n.z);
        assert!(
            (f - expect).amax() < 1e-12 * expect.amax(),
            "{f} vs {expect}"
        );
    }
}

/// One arm holding the object as a "rig", and the same arm with the object added to its
/// grasping body (a copy of the model with that body's inertia increased).
fn arm_with_load(file: &'static str, q: &[f64]) -> (MultiArmRig, Model, Vec<f64>) {
    let (rig, q) = make_rig(
        &[ArmSpec {
            file,
            frame: "flange",
            base: yaw(0.4, [0.1, -0.2, 0.3]),
            q: q.to_vec(),
        }],
        box_inertia(),
        G0,
    );
    let arm = rig.arm(0);
    let frame = arm.model.frame(arm.grasp_frame).unwrap();
    let body = frame.body.unwrap();
    // body_T_O = placement of the grasp frame in the body · grasp_T_O.
    let body_t_o = frame.placement.compose(&arm.object_to_grasp.inverse());
    let load = rig.object().inertia.transformed(&body_t_o);
    let loaded = arm
        .model
        .map_inertias(|i, inertia| if i == body { *inertia + load } else { *inertia });
    (rig, loaded, q)
}

#[test]
fn lemma_4_mass_matrix_with_load_is_the_crba_of_the_loaded_arm() {
    // A + Jᵀ Λ_L J (eq. 8.17) against the CRBA of the arm whose last body carries the load,
    // and Lemma 3 (eq. 8.7): Λ of the loaded arm at x is Λ_arm + Λ_L.
    for (file, q) in [
        ("puma560_akb.urdf", vec![0.1, -0.5, 0.4, 0.3, 0.6, -0.2]),
        ("panda.urdf", vec![0.2, -0.5, 0.1, -2.0, 0.2, 1.6, 0.6]),
    ] {
        let (rig, loaded, q) = arm_with_load(file, &q);
        let mut data = rig.create_data();
        let mut aug = AugmentedObject::new(&rig).unwrap();
        aug.update(&rig, &mut data, &q, &vec![0.0; q.len()])
            .unwrap();
        let a = data.arms[0].joint_space.mass_matrix.clone();
        let n = a.nrows();
        let mut a_plus = DMatrix::zeros(n, n);
        loaded_mass_matrix(&a, aug.arm_jacobian(0), aug.load_inertia(), &mut a_plus).unwrap();
        let mut loaded_data = loaded.create_data();
        let crba = mass_matrix(&loaded, &mut loaded_data, &q).unwrap().clone();
        let e = rel(&a_plus, &crba);
        eprintln!("{file}: Lemma 4 relative error {e:e}");
        assert!(e < 1e-12, "{file}: Lemma 4 relative error {e:e}");
        // Lemma 3: (J A₊⁻¹ Jᵀ)⁻¹ = Λ_arm + Λ_L.
        let j = DMatrix::from_column_slice(6, n, aug.arm_jacobian(0).as_slice());
        let lambda_loaded = (&j * crba.clone().try_inverse().unwrap() * j.transpose())
            .try_inverse()
            .unwrap();
        let sum = m6(&(aug.arm_inertia(0) + aug.load_inertia()));
        let e = rel(&lambda_loaded, &sum);
        eprintln!("{file}: Lemma 3 relative error {e:e}");
        assert!(e < 1e-9, "{file}: Lemma 3 relative error {e:e}");
        assert!(rel(&m6(aug.inertia()), &sum) < 1e-14);
    }
}

#[test]
fn theorem_3_augmented_inertia_is_the_total_kinetic_energy() {
    // ½ νᵀ Λ⊕ ν = Σ ½ q̇_iᵀ A_i q̇_i + T_L for loop-closing velocities of non-redundant arms.
    for (name, (rig, q)) in [("2 PUMAs", two_pumas(G0)), ("3 PUMAs", three_pumas(G0))] {
        let mut data = rig.create_data();
        let mut aug = AugmentedObject::new(&rig).unwrap();
        let mut rng = XorShift64Star(17);
        for _ in 0..5 {
            let nu = Vector6::from_vec(rng.vector(6, 1.0));
            let qd = consistent_velocity(&rig, &mut data, &mut aug, &q, &nu, &mut rng);
            aug.update(&rig, &mut data, &q, &qd).unwrap();
            assert!((aug.twist() - nu).amax() < 1e-12);
            let mut energy = 0.5 * nu.dot(&(aug.load_inertia() * nu));
            for i in 0..rig.arm_count() {
                let v = DVector::from_column_slice(&qd[rig.joint_range(i)]);
                energy += 0.5 * v.dot(&(&data.arms[i].joint_space.mass_matrix * &v));
                // Every arm's J_i q̇_i is the object twist (loop closure at x).
                let ji = aug.arm_jacobian(i) * &v;
                assert!((ji - DVector::from_column_slice(nu.as_slice())).amax() < 1e-12);
                // Grasp points from the object geometry agree with the arm's kinematics.
                let f = rig.arm(i).grasp_frame;
                let p = rig
                    .arm(i)
                    .base
                    .transform_point(&data.arms[i].frame_poses[f.0].translation);
                assert!((p - aug.grasp_point(i)).amax() < 1e-12);
            }
            let quad = 0.5 * nu.dot(&(aug.inertia() * nu));
            eprintln!(
                "{name}: Theorem 3 energy relative error {:e}",
                (quad - energy).abs() / energy
            );
            assert!(
                (quad - energy).abs() < 1e-10 * energy,
                "{name}: {quad} vs {energy}"
            );
        }
    }
}

/// J̇ q̇ of x for arm i by central differences of J(q) along q̇ (world axes).
fn bias_by_differences(rig: &MultiArmRig, q: &[f64], qd: &[f64], i: usize) -> DVector<f64> {
    let h = 1e-6;
    let mut data = rig.create_data();
    let mut aug = AugmentedObject::new(rig).unwrap();
    let range = rig.joint_range(i);
    let v = DVector::from_column_slice(&qd[range.clone()]);
    let mut jac = |s: f64| {
        let qs: Vec<f64> = q.iter().zip(qd).map(|(a, b)| a + s * b).collect();
        aug.update(rig, &mut data, &qs, &vec![0.0; qs.len()])
            .unwrap();
        DMatrix::from_column_slice(6, v.len(), aug.arm_jacobian(i).as_slice())
    };
    (jac(h) - jac(-h)) * &v / (2.0 * h)
}

#[test]
fn arm_dynamics_at_the_operational_point_match_inverse_dynamics() {
    // For a non-redundant arm, Λ_i ẍ + μ_i + p_i = J_i⁻ᵀ Γ with Γ the RNEA torque of
    // q̈ = J_i⁻¹ (ẍ − J̇_i q̇_i): checks μ_i (with the transport's velocity terms) and p_i.
    let (rig, q) = two_pumas(G0);
    let mut rng = XorShift64Star(23);
    let qd = rng.vector(rig.dof(), 1.0);
    let mut data = rig.create_data();
    let mut aug = AugmentedObject::new(&rig).unwrap();
    aug.update(&rig, &mut data, &q, &qd).unwrap();
    for i in 0..2 {
        let range = rig.joint_range(i);
        let model = &rig.arm(i).model;
        let xdd = DVector::from_vec(rng.vector(6, 2.0));
        let j = DMatrix::from_column_slice(6, 6, aug.arm_jacobian(i).as_slice());
        let bias = bias_by_differences(&rig, &q, &qd, i);
        let qdd = j.clone().try_inverse().unwrap() * (&xdd - &bias);
        let mut d = model.create_data();
        let tau = osc_core::dynamics::inverse_dynamics(
            model,
            &mut d,
            &q[range.clone()],
            &qd[range],
            qdd.as_slice(),
        )
        .unwrap()
        .clone();
        let f = j.transpose().try_inverse().unwrap() * tau;
        let xdd6 = Vector6::from_column_slice(xdd.as_slice());
        let ours = aug.arm_inertia(i) * xdd6
            + aug.arm_coriolis_centrifugal_force(i)
            + aug.arm_gravity_force(i);
        let e = rel(&v6(&ours), &DMatrix::from_column_slice(6, 1, f.as_slice()));
        eprintln!("arm {i}: Λ ẍ + μ + p vs J⁻ᵀ RNEA relative error {e:e}");
        assert!(e < 1e-7, "arm {i}: relative error {e:e}");
    }
}

#[test]
fn virtual_linkage_grasp_matrix_and_internal_forces() {
    let x = Vector3::new(0.1, -0.05, 0.4);
    let layouts: Vec<Vec<Vector3<f64>>> = vec![
        vec![Vector3::new(-0.3, 0.0, 0.4), Vector3::new(0.35, 0.1, 0.45)],
        vec![
            Vector3::new(-0.3, 0.0, 0.4),
            Vector3::new(0.35, 0.1, 0.45),
            Vector3::new(0.0, 0.4, 0.38),
        ],
        vec![
            Vector3::new(-0.3, 0.0, 0.4),
            Vector3::new(0.35, 0.1, 0.45),
            Vector3::new(0.0, 0.4, 0.38),
            Vector3::new(0.05, 0.1, 0.8),
        ],
    ];
    let mut rng = XorShift64Star(29);
    for points in &layouts {
        let n = points.len();
        let mut vl = VirtualLinkage::new(n).unwrap();
        vl.update(points, &x).unwrap();
        let g = vl.grasp_matrix();
        let gi = vl.grasp_matrix_inverse().unwrap();
        let e = (g * gi - DMatrix::identity(6 * n, 6 * n)).amax();
        eprintln!("N = {n}: |G G⁻¹ − I| = {e:e}");
        assert!(e < 1e-10, "N = {n}: |G G⁻¹ − I| = {e:e}");
        // Internal-only wrenches have zero resultant.
        let internal = rng.vector(6 * n - 6, 5.0);
        let mut h = vec![0.0; 6 * n];
        vl.grasp_wrenches(&Vector6::zeros(), &internal, &mut h)
            .unwrap();
        let res = g.rows(0, 6) * DVector::from_column_slice(&h);
        assert!(res.amax() < 1e-12 * 5.0, "N = {n}: resultant {res}");
        let mut back = vec![0.0; 6 * n - 6];
        vl.internal_forces(&h, &mut back).unwrap();
        for (a, b) in back.iter().zip(&internal) {
            assert!((a - b).abs() < 1e-10);
        }
        // Equal and opposite forces F along member (i, j), pulling apart: t_ij = F, others 0.
        for (k, &(i, j)) in vl.members().iter().enumerate() {
            let dir = (points[j] - points[i]).normalize();
            let mut h = vec![0.0; 6 * n];
            let big_f = 7.5;
            for c in 0..3 {
                h[6 * i + c] = -big_f * dir[c];
                h[6 * j + c] = big_f * dir[c];
            }
            let mut t = vec![0.0; 6 * n - 6];
            vl.internal_forces(&h, &mut t).unwrap();
            for l in 0..vl.tension_count() {
                let expect = if l == k { big_f } else { 0.0 };
                assert!(
                    (t[l] - expect).abs() < 1e-12,
                    "N = {n}, member {k}: t_{l} = {}",
                    t[l]
                );
            }
            // Squeezing is negative.
            let squeeze: Vec<f64> = h.iter().map(|v| -v).collect();
            vl.internal_forces(&squeeze, &mut t).unwrap();
            assert!((t[k] + big_f).abs() < 1e-12);
        }
    }
    // Degenerate arrangements and unsupported counts are typed errors.
    let mut vl3 = VirtualLinkage::new(3).unwrap();
    let collinear = [
        Vector3::new(0.0, 0.0, 0.0),
        Vector3::new(0.5, 0.0, 0.0),
        Vector3::new(1.0, 0.0, 0.0),
    ];
    assert!(matches!(
        vl3.update(&collinear, &x),
        Err(OscError::SingularMatrix { .. })
    ));
    // After a failed update nothing is applied with a stale G.
    let mut h3 = vec![0.0; 18];
    assert!(matches!(
        vl3.grasp_wrenches(&Vector6::zeros(), &[0.0; 12], &mut h3),
        Err(OscError::SingularMatrix { .. })
    ));
    let mut vl4 = VirtualLinkage::new(4).unwrap();
    let coplanar = [
        Vector3::new(0.0, 0.0, 0.3),
        Vector3::new(0.5, 0.0, 0.3),
        Vector3::new(0.0, 0.4, 0.3),
        Vector3::new(0.6, 0.5, 0.3),
    ];
    assert!(matches!(
        vl4.update(&coplanar, &x),
        Err(OscError::SingularMatrix { .. })
    ));
    let mut vl2 = VirtualLinkage::new(2).unwrap();
    let same = [Vector3::new(0.1, 0.0, 0.0), Vector3::new(0.1, 0.0, 0.0)];
    assert!(matches!(
        vl2.update(&same, &x),
        Err(OscError::SingularMatrix { .. })
    ));
    // G⁻¹ applied by the block structure inverts the assembled G on random layouts.
    for n in 2..=4 {
        let mut vl = VirtualLinkage::new(n).unwrap();
        for _ in 0..50 {
            let points: Vec<Vector3<f64>> = (0..n)
                .map(|_| Vector3::from_column_slice(rng.vector(3, 0.6).as_slice()))
                .collect();
            let x = Vector3::from_column_slice(rng.vector(3, 0.3).as_slice());
            vl.update(&points, &x).unwrap();
            let g = vl.grasp_matrix();
            let e =
                (g * vl.grasp_matrix_inverse().unwrap() - DMatrix::identity(6 * n, 6 * n)).amax();
            assert!(e < 1e-9, "N = {n}: |G G⁻¹ − I| = {e:e}");
        }
    }
    assert!(matches!(
        VirtualLinkage::new(5),
        Err(OscError::InvalidArgument { .. })
    ));
    assert!(matches!(
        VirtualLinkage::new(1),
        Err(OscError::InvalidArgument { .. })
    ));
}

/// argmin ½ zᵀ H z subject to C z = d, by the dense KKT system [H Cᵀ; C 0].
fn kkt(h: &DMatrix<f64>, c: &DMatrix<f64>, d: &DVector<f64>) -> DVector<f64> {
    let (n, m) = (h.nrows(), c.nrows());
    let mut k = DMatrix::zeros(n + m, n + m);
    k.view_mut((0, 0), (n, n)).copy_from(h);
    k.view_mut((0, n), (n, m)).copy_from(&c.transpose());
    k.view_mut((n, 0), (m, n)).copy_from(c);
    let mut rhs = DVector::zeros(n + m);
    rhs.rows_mut(n, m).copy_from(d);
    k.lu().solve(&rhs).unwrap().rows(0, n).into_owned()
}

#[test]
fn minimum_effort_and_minimum_norm_against_constrained_least_squares() {
    let mut rng = XorShift64Star(31);
    for (arms, dof) in [(2, 6), (3, 6), (2, 7)] {
        let jacobians: Vec<Matrix6xX<f64>> = (0..arms)
            .map(|_| Matrix6xX::from_column_slice(&rng.vector(6 * dof, 1.0)))
            .collect();
        let wrench = Vector6::from_vec(rng.vector(6, 10.0));
        let mut me = MinimumEffort::new(arms);
        let forces = me.distribute(jacobians.iter(), &wrench).unwrap().to_vec();
        // KKT: min ½ Σ F_iᵀ J_i J_iᵀ F_i s.t. Σ F_i = F.
        let mut h = DMatrix::zeros(6 * arms, 6 * arms);
        let mut c = DMatrix::zeros(6, 6 * arms);
        for (i, j) in jacobians.iter().enumerate() {
            h.view_mut((6 * i, 6 * i), (6, 6))
                .copy_from(&m6(&jacobian_gram(j)));
            c.view_mut((0, 6 * i), (6, 6)).fill_with_identity();
        }
        let z = kkt(&h, &c, &DVector::from_column_slice(wrench.as_slice()));
        let ours = DVector::from_iterator(6 * arms, forces.iter().flat_map(|f| f.iter().copied()));
        let e = (&ours - &z).amax() / z.amax();
        eprintln!("minimum effort {arms} × {dof} vs KKT: {e:e}");
        assert!(e < 1e-10, "minimum effort {arms} × {dof}: {e:e}");
        // Minimum-norm grasp wrenches: min ½ |h|² s.t. W h = F.
        let x = Vector3::from_vec(rng.vector(3, 0.3));
        let points: Vec<Vector3<f64>> = (0..arms)
            .map(|_| Vector3::from_vec(rng.vector(3, 0.5)))
            .collect();
        let mut w = DMatrix::zeros(6, 6 * arms);
        for (i, p) in points.iter().enumerate() {
            let r = p - x;
            let rx = Matrix3::new(0.0, -r.z, r.y, r.z, 0.0, -r.x, -r.y, r.x, 0.0);
            w.view_mut((0, 6 * i), (3, 3)).fill_with_identity();
            w.view_mut((3, 6 * i + 3), (3, 3)).fill_with_identity();
            w.view_mut((3, 6 * i), (3, 3)).copy_from(&rx);
        }
        let z = kkt(
            &DMatrix::identity(6 * arms, 6 * arms),
            &w,
            &DVector::from_column_slice(wrench.as_slice()),
        );
        let mut hmin = vec![0.0; 6 * arms];
        minimum_norm_grasp_wrenches(&points, &x, &wrench, &mut hmin).unwrap();
        let e = (DVector::from_vec(hmin) - &z).amax() / z.amax();
        assert!(e < 1e-10, "minimum norm {arms}: {e:e}");
    }
}

/// The closed chain's accelerations for the torques `tau` at (q, q̇), by one dense solve of
/// A_i q̈_i + J_iᵀ F_i = Γ_i − b_i − g_i, Λ_L ẍ − Σ F_i = −μ_L − p_L, J_i q̈_i − ẍ = −J̇_i q̇_i
/// (F_i: what arm i applies to the object at x). Returns (ẍ, [F_i]).
fn closed_chain(
    rig: &MultiArmRig,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
) -> (Vector6<f64>, Vec<Vector6<f64>>) {
    let mut data = rig.create_data();
    let mut aug = AugmentedObject::new(rig).unwrap();
    aug.update(rig, &mut data, q, qd).unwrap();
    let (n, arms) = (rig.dof(), rig.arm_count());
    let size = n + 6 + 6 * arms;
    let mut k = DMatrix::zeros(size, size);
    let mut rhs = DVector::zeros(size);
    for i in 0..arms {
        let r = rig.joint_range(i);
        let model = &rig.arm(i).model;
        let mut d = model.create_data();
        let a = mass_matrix(model, &mut d, &q[r.clone()]).unwrap().clone();
        let bg = nonlinear_effects(model, &mut d, &q[r.clone()], &qd[r.clone()])
            .unwrap()
            .clone();
        let j = DMatrix::from_column_slice(6, r.len(), aug.arm_jacobian(i).as_slice());
        k.view_mut((r.start, r.start), (r.len(), r.len()))
            .copy_from(&a);
        k.view_mut((r.start, n + 6 + 6 * i), (r.len(), 6))
            .copy_from(&j.transpose());
        for (c, row) in r.clone().enumerate() {
            rhs[row] = tau[row] - bg[c];
        }
        // Object: −F_i.
        k.view_mut((n, n + 6 + 6 * i), (6, 6))
            .copy_from(&(-DMatrix::<f64>::identity(6, 6)));
        // Constraint rows.
        let row = n + 6 + 6 * i;
        k.view_mut((row, r.start), (6, r.len())).copy_from(&j);
        k.view_mut((row, n), (6, 6))
            .copy_from(&(-DMatrix::<f64>::identity(6, 6)));
        let bias = bias_by_differences(rig, q, qd, i);
        rhs.rows_mut(row, 6).copy_from(&(-bias));
    }
    k.view_mut((n, n), (6, 6))
        .copy_from(&m6(aug.load_inertia()));
    let obj = -(aug.load_coriolis_centrifugal_force() + aug.load_gravity_force());
    rhs.rows_mut(n, 6).copy_from(&v6(&obj));
    let z = k.lu().solve(&rhs).unwrap();
    let xdd = Vector6::from_column_slice(z.rows(n, 6).as_slice());
    let forces = (0..arms)
        .map(|i| Vector6::from_column_slice(z.rows(n + 6 + 6 * i, 6).as_slice()))
        .collect();
    (xdd, forces)
}

fn reference_near(aug: &AugmentedObject) -> PoseReference {
    let pose = aug.pose();
    PoseReference::new(
        pose.translation + Vector3::new(0.02, -0.01, 0.015),
        Vector3::new(0.05, 0.0, -0.02),
        Vector3::new(0.3, -0.2, 0.1),
        Transform::rotation_about(&Vector3::x(), 0.05) * pose.rotation,
        Vector3::new(0.0, 0.1, 0.0),
        Vector3::new(0.2, 0.0, -0.1),
    )
    .unwrap()
}

#[test]
fn controller_decouples_the_object_and_holds_the_internal_forces() {
    // In the dense closed-chain solve with perfect models: ẍ = F* (eq. 8.14), the grasp
    // wrenches are the commanded ones (internal forces = set-point), and changing the
    // set-point does not change ẍ.
    let gains = ServoGains::critically_damped(10.0).unwrap();
    for (name, (rig, q)) in [
        ("2 PUMAs", two_pumas(G0)),
        ("3 PUMAs", three_pumas(G0)),
        ("2 Pandas", two_pandas(G0)),
    ] {
        let mut data = rig.create_data();
        let mut aug = AugmentedObject::new(&rig).unwrap();
        let mut rng = XorShift64Star(37);
        let nu = Vector6::from_vec(rng.vector(6, 0.3));
        let qd = consistent_velocity(&rig, &mut data, &mut aug, &q, &nu, &mut rng);
        aug.update(&rig, &mut data, &q, &qd).unwrap();
        let arms = rig.arm_count();
        let mut reference = MultiArmReference::new(reference_near(&aug), arms);
        let mut ctl =
            MultiArmTracking::new(&rig, gains, gains, WrenchDistribution::VirtualLinkage).unwrap();
        let mut xdd_first = None;
        for set_point in [0.0, 15.0] {
            for (k, v) in reference.internal_forces.iter_mut().enumerate() {
                *v = if k < ctl_tensions(arms) {
                    set_point
                } else {
                    0.1 * set_point
                };
            }
            let mut tau = vec![0.0; rig.dof()];
            ctl.torque(
                &rig,
                &mut data,
                &ControlInput::new(&q, &qd),
                &reference,
                &mut tau,
            )
            .unwrap();
            let f_star = ctl.last_command().acceleration;
            let (xdd, forces) = closed_chain(&rig, &q, &qd, &tau);
            let e = (xdd - f_star).amax() / f_star.amax();
            eprintln!("{name} t = {set_point}: |ẍ − F*|/|F*| = {e:e}");
            assert!(e < 1e-8, "{name}: |ẍ − F*|/|F*| = {e:e}");
            // Measured grasp wrenches (moments about p_i) → internal forces.
            let x = aug.pose().translation;
            let mut h = vec![0.0; 6 * arms];
            for (i, f) in forces.iter().enumerate() {
                let fl = f.fixed_rows::<3>(0).into_owned();
                let n = f.fixed_rows::<3>(3) - (aug.grasp_point(i) - x).cross(&fl);
                h[6 * i..6 * i + 3].copy_from_slice(fl.as_slice());
                h[6 * i + 3..6 * i + 6].copy_from_slice(n.as_slice());
            }
            let mut internal = vec![0.0; 6 * arms - 6];
            ctl.linkage()
                .unwrap()
                .internal_forces(&h, &mut internal)
                .unwrap();
            let worst = internal
                .iter()
                .zip(reference.internal_forces.iter())
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            eprintln!("{name} t = {set_point}: internal forces max error {worst:e}");
            for (a, b) in internal.iter().zip(reference.internal_forces.iter()) {
                assert!(
                    (a - b).abs() < 1e-7,
                    "{name}: internal {a} vs set-point {b}"
                );
            }
            match xdd_first {
                None => xdd_first = Some(xdd),
                Some(x0) => assert!(
                    (xdd - x0).amax() < 1e-9 * x0.amax(),
                    "{name}: set-point moved the object"
                ),
            }
        }
        // Minimum-effort distribution decouples too.
        let mut me =
            MultiArmTracking::new(&rig, gains, gains, WrenchDistribution::MinimumEffort).unwrap();
        let mut tau = vec![0.0; rig.dof()];
        me.torque(
            &rig,
            &mut data,
            &ControlInput::new(&q, &qd),
            &reference,
            &mut tau,
        )
        .unwrap();
        let f_star = me.last_command().acceleration;
        let (xdd, _) = closed_chain(&rig, &q, &qd, &tau);
        assert!(
            (xdd - f_star).amax() < 1e-8 * f_star.amax(),
            "{name}: minimum effort"
        );
        // Σ F_i is the F⊕ of eq. 8.13.
        let sum: Vector6<f64> = (0..arms).map(|i| *me.arm_force(i)).sum();
        let f_plus = me.augmented().decoupling_force(&f_star);
        assert!((sum - f_plus).amax() < 1e-10 * f_plus.amax());
    }
}

fn ctl_tensions(arms: usize) -> usize {
    arms * (arms - 1) / 2
}

#[test]
fn theorem_4_on_two_pandas() {
    // J̄_i(A₊ᵢ) of eq. 8.20 equals the arm's own A_i⁻¹ J_iᵀ Λ_i (1e-12), and null-space
    // postures built with it leave the object's acceleration unchanged in the closed chain,
    // while the pseudo-inverse projector does not.
    let (rig, q) = two_pandas(G0);
    let mut data = rig.create_data();
    let mut aug = AugmentedObject::new(&rig).unwrap();
    let mut rng = XorShift64Star(41);
    let nu = Vector6::from_vec(rng.vector(6, 0.3));
    let qd = consistent_velocity(&rig, &mut data, &mut aug, &q, &nu, &mut rng);
    aug.update(&rig, &mut data, &q, &qd).unwrap();
    let red = degrees_of_redundancy(&rig, &aug, 1e-9).unwrap();
    assert_eq!(red.arm_redundancy, vec![1, 1]);
    assert_eq!(red.object_dof, 6);
    assert_eq!((red.system_dof, red.system_redundancy), (8, 2));
    for i in 0..2 {
        let a = data.arms[i].joint_space.mass_matrix.clone();
        let mut a_plus = DMatrix::zeros(7, 7);
        loaded_mass_matrix(
            &a,
            aug.arm_jacobian(i),
            &reflected_load(&aug, i),
            &mut a_plus,
        )
        .unwrap();
        let mut jbar = DMatrix::zeros(7, 6);
        multi_arm_consistent_inverse(&a_plus, aug.arm_jacobian(i), &mut jbar).unwrap();
        // The arm's own J̄ (base axes) in world axes: J̄_b R6ᵀ.
        let rb = rig.arm(i).base.rotation;
        let mut r6 = DMatrix::zeros(6, 6);
        r6.view_mut((0, 0), (3, 3)).copy_from(&rb);
        r6.view_mut((3, 3), (3, 3)).copy_from(&rb);
        let own = aug.arm_dynamics(i).dynamically_consistent_inverse() * r6.transpose();
        let e = rel(&jbar, &own);
        eprintln!("Theorem 4 arm {i}: relative error {e:e}");
        assert!(e < 1e-12, "arm {i}: relative error {e:e}");
    }
    let gains = ServoGains::critically_damped(10.0).unwrap();
    let reference = MultiArmReference::new(reference_near(&aug), 2);
    let mut plain =
        MultiArmTracking::new(&rig, gains, gains, WrenchDistribution::VirtualLinkage).unwrap();
    let mut tau0 = vec![0.0; rig.dof()];
    plain
        .torque(
            &rig,
            &mut data,
            &ControlInput::new(&q, &qd),
            &reference,
            &mut tau0,
        )
        .unwrap();
    let mut with_posture = plain.clone();
    for i in 0..2 {
        let target: Vec<f64> = q[rig.joint_range(i)].iter().map(|v| v + 0.4).collect();
        with_posture
            .set_posture(i, Some(PostureTask::uniform(&target, 50.0, 5.0).unwrap()))
            .unwrap();
    }
    let mut tau1 = vec![0.0; rig.dof()];
    with_posture
        .torque(
            &rig,
            &mut data,
            &ControlInput::new(&q, &qd),
            &reference,
            &mut tau1,
        )
        .unwrap();
    let (x0, _) = closed_chain(&rig, &q, &qd, &tau0);
    let (x1, _) = closed_chain(&rig, &q, &qd, &tau1);
    let moved: f64 = tau0
        .iter()
        .zip(&tau1)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(moved > 1.0, "the postures must act ({moved})");
    assert!(
        (x1 - x0).amax() < 1e-10 * x0.amax().max(1.0),
        "J̄ null space moved the object: {}",
        (x1 - x0).amax()
    );
    // The same Γ0 with the pseudo-inverse projector I − Jᵀ (J⁺)ᵀ, J⁺ = Jᵀ(JJᵀ)⁻¹.
    let mut tau2 = tau0.clone();
    for i in 0..2 {
        let r = rig.joint_range(i);
        let j = DMatrix::from_column_slice(6, 7, aug.arm_jacobian(i).as_slice());
        let pinv = j.transpose() * (&j * j.transpose()).try_inverse().unwrap();
        // Γ0 = A q̈0 of the same posture.
        let target: Vec<f64> = q[r.clone()].iter().map(|v| v + 0.4).collect();
        let mut p = PostureTask::uniform(&target, 50.0, 5.0).unwrap();
        let qdd0 =
            DVector::from_column_slice(p.acceleration(&q[r.clone()], &qd[r.clone()]).unwrap());
        let gamma0 = &data.arms[i].joint_space.mass_matrix * qdd0;
        let proj = (DMatrix::identity(7, 7) - j.transpose() * pinv.transpose()) * gamma0;
        for (c, row) in r.enumerate() {
            tau2[row] += proj[c];
        }
    }
    let (x2, _) = closed_chain(&rig, &q, &qd, &tau2);
    eprintln!(
        "null space: J̄ |Δẍ| = {:e}, J⁺ |Δẍ| = {:e}, |ẍ| = {:e}",
        (x1 - x0).amax(),
        (x2 - x0).amax(),
        x0.amax()
    );
    assert!(
        (x2 - x0).amax() > 1e-3,
        "pseudo-inverse projector should disturb the object: {}",
        (x2 - x0).amax()
    );
}

#[test]
fn degrees_of_redundancy_of_non_redundant_rigs() {
    let (rig, q) = two_pumas(G0);
    let mut data = rig.create_data();
    let mut aug = AugmentedObject::new(&rig).unwrap();
    aug.update(&rig, &mut data, &q, &vec![0.0; q.len()])
        .unwrap();
    let red = degrees_of_redundancy(&rig, &aug, 1e-9).unwrap();
    assert_eq!(red.arm_redundancy, vec![0, 0]);
    assert_eq!((red.system_dof, red.system_redundancy), (6, 0));
}

#[test]
fn bad_input_is_a_typed_error() {
    let (rig, q) = two_pumas(G0);
    let (rig3, _) = three_pumas(G0);
    let mut aug = AugmentedObject::new(&rig).unwrap();
    let mut data3 = rig3.create_data();
    assert!(matches!(
        aug.update(&rig, &mut data3, &q, &vec![0.0; q.len()]),
        Err(OscError::DimensionMismatch { .. })
    ));
    let mut data = rig.create_data();
    assert!(aug.update(&rig, &mut data, &q[..6], &q[..6]).is_err());
    let mut nan = q.clone();
    nan[3] = f64::NAN;
    assert!(matches!(
        aug.update(&rig, &mut data, &nan, &q),
        Err(OscError::NonFinite { .. })
    ));
    let gains = ServoGains::critically_damped(10.0).unwrap();
    let mut ctl =
        MultiArmTracking::new(&rig, gains, gains, WrenchDistribution::VirtualLinkage).unwrap();
    aug.update(&rig, &mut data, &q, &vec![0.0; q.len()])
        .unwrap();
    let mut reference = MultiArmReference::new(reference_near(&aug), 2);
    reference.internal_forces = DVector::zeros(3);
    let mut tau = vec![0.0; 12];
    assert!(matches!(
        ctl.torque(
            &rig,
            &mut data,
            &ControlInput::new(&q, &q),
            &reference,
            &mut tau
        ),
        Err(OscError::DimensionMismatch { .. })
    ));
    assert!(matches!(
        ctl.set_posture(2, None),
        Err(OscError::IndexOutOfRange { .. })
    ));
    assert!(matches!(
        MultiArmTracking::new(&rig3, gains, gains, WrenchDistribution::VirtualLinkage).map(|_| ()),
        Ok(())
    ));
}

#[test]
fn one_multi_arm_control_step_does_not_allocate() {
    let gains = ServoGains::critically_damped(10.0).unwrap();
    for (name, (rig, q)) in [
        ("2 PUMAs", two_pumas(G0)),
        ("3 PUMAs", three_pumas(G0)),
        ("2 Pandas", two_pandas(G0)),
    ] {
        let mut data = rig.create_data();
        let mut aug = AugmentedObject::new(&rig).unwrap();
        let qd: Vec<f64> = (0..rig.dof())
            .map(|k| 0.1 * ((k % 5) as f64 - 2.0))
            .collect();
        let n = allocations_after_warm_up(|| aug.update(&rig, &mut data, &q, &qd).unwrap());
        assert_eq!(n, 0, "{name}: AugmentedObject::update");
        let reference = MultiArmReference::new(reference_near(&aug), rig.arm_count());
        for dist in [
            WrenchDistribution::VirtualLinkage,
            WrenchDistribution::MinimumEffort,
        ] {
            let mut ctl = MultiArmTracking::new(&rig, gains, gains, dist).unwrap();
            if rig.arm(0).model.dof() == 7 {
                for i in 0..rig.arm_count() {
                    let target = q[rig.joint_range(i)].to_vec();
                    ctl.set_posture(i, Some(PostureTask::uniform(&target, 20.0, 4.0).unwrap()))
                        .unwrap();
                }
            }
            let mut tau = vec![0.0; rig.dof()];
            let input = ControlInput::new(&q, &qd);
            let n = allocations_after_warm_up(|| {
                ctl.torque(&rig, &mut data, &input, &reference, &mut tau)
                    .unwrap();
            });
            assert_eq!(n, 0, "{name} {dist:?}: control step");
            assert!(tau.iter().all(|v| v.is_finite()));
        }
        let mut me = MinimumEffort::new(rig.arm_count());
        let mut tau = vec![0.0; rig.dof()];
        let w = Vector6::new(1.0, 2.0, 3.0, 0.1, 0.2, 0.3);
        let n = allocations_after_warm_up(|| me.torques(&rig, &aug, &w, &mut tau).unwrap());
        assert_eq!(n, 0, "{name}: MinimumEffort::torques");
    }
}

#[test]
fn motion_force_form_of_the_augmented_object_law() {
    // Eq. 4.50–4.52 on the augmented object: with Ω = I it is eq. 8.13; with z force-
    // controlled, the motion input along z has no effect and the force feedforward appears
    // along z only.
    use osc_core::operational::selection::SelectionMatrices;
    let (rig, q) = two_pumas(G0);
    let mut data = rig.create_data();
    let mut aug = AugmentedObject::new(&rig).unwrap();
    let qd: Vec<f64> = (0..rig.dof()).map(|k| 0.05 * k as f64).collect();
    aug.update(&rig, &mut data, &q, &qd).unwrap();
    let f_m = Vector6::new(0.3, -0.2, 0.5, 0.1, 0.0, -0.1);
    let f_f = Vector6::new(0.0, 0.0, -0.4, 0.0, 0.0, 0.0);
    let f_d = Vector6::new(1.0, 2.0, -10.0, 0.3, 0.2, 0.1);
    let free = SelectionMatrices::free_motion();
    let a = aug.motion_force_decoupling_force(&free, &f_m, &f_f, &f_d);
    assert!((a - aug.decoupling_force(&f_m)).amax() < 1e-12 * a.amax());
    let sel = SelectionMatrices::from_frames(
        &Matrix3::identity(),
        [true, true, false],
        &Matrix3::identity(),
        [true, true, true],
    )
    .unwrap();
    let b = aug.motion_force_decoupling_force(&sel, &f_m, &f_f, &f_d);
    let mut f_m_noz = f_m;
    f_m_noz[2] = 7.0;
    let c = aug.motion_force_decoupling_force(&sel, &f_m_noz, &f_f, &f_d);
    assert!((b - c).amax() < 1e-12 * b.amax());
    let mut combined = f_m;
    combined[2] = f_f[2];
    let mut expect = aug.decoupling_force(&combined);
    expect[2] += f_d[2];
    assert!((b - expect).amax() < 1e-12 * b.amax());
}

/// The snippet of the README proposal (with `osc_core` for `osc` and the models path).
#[test]
fn readme_example_runs() -> osc_core::Result<()> {
    use osc_core::multi_arm::{MultiArmReference, MultiArmTracking, RigArm, RigObject};
    let puma = Model::from_urdf_file(support::model_files::model_path("puma560_akb.urdf"))?;
    let flange = puma.frame_id("flange")?;
    let bases = [
        Transform::identity(),
        Transform::new(
            Transform::rotation_about(&Vector3::z(), std::f64::consts::PI),
            Vector3::new(1.1, 0.0, 0.0),
        ),
    ];
    let qs = [
        [0.1, -0.5, 0.4, 0.3, 0.6, -0.2],
        [-0.2, -0.4, 0.5, -0.3, 0.7, 0.4],
    ];
    // Grasp poses in the world; the object frame O (the operational point) at their midpoint.
    let mut grasps = Vec::new();
    for (base, q) in bases.iter().zip(&qs) {
        grasps.push(base.compose(&frame_pose(&puma, &mut puma.create_data(), q, flange)?));
    }
    let world_t_o =
        Transform::from_translation((grasps[0].translation + grasps[1].translation) / 2.0);
    let arms = bases
        .iter()
        .zip(&grasps)
        .map(|(base, grasp)| RigArm {
            model: puma.clone(),
            base: *base,
            grasp_frame: flange,
            object_to_grasp: world_t_o.inverse().compose(grasp),
        })
        .collect();
    let inertia = SpatialInertia::from_com(
        2.0,
        Vector3::zeros(),
        Matrix3::from_diagonal(&Vector3::new(0.008, 0.015, 0.02)),
    )?;
    let rig = MultiArmRig::new(arms, RigObject { inertia }, Vector3::new(0.0, 0.0, -9.81))?;
    let mut data = rig.create_data();
    let (q, qd) = (qs.concat(), vec![0.0; 12]);

    let mut augmented = AugmentedObject::new(&rig)?;
    augmented.update(&rig, &mut data, &q, &qd)?;
    println!("Λ⊕ = {:.3}", augmented.inertia());

    let gains = ServoGains::critically_damped(10.0)?;
    let mut ctl = MultiArmTracking::new(&rig, gains, gains, WrenchDistribution::VirtualLinkage)?;
    let hold = PoseReference::new(
        world_t_o.translation,
        Vector3::zeros(),
        Vector3::zeros(),
        world_t_o.rotation,
        Vector3::zeros(),
        Vector3::zeros(),
    )?;
    let mut reference = MultiArmReference::new(hold, 2);
    reference.internal_forces[0] = 10.0; // 10 N tension: the arms pull the box apart
    let mut tau = vec![0.0; 12];
    ctl.torque(
        &rig,
        &mut data,
        &ControlInput::new(&q, &qd),
        &reference,
        &mut tau,
    )?;
    println!("Γ = {tau:.2?}");
    assert!(tau.iter().all(|v| v.is_finite()));
    Ok(())
}
