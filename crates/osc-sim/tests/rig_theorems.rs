//! Chapter 8's theorems on the closed-chain simulator: the simulator's constrained dynamics
//! (Schur complement on the loop closures) against osc-core's augmented object.
//!
//! * Theorem 3: at rest with g = 0 and no torques, a wrench F at the object gives
//!   ẍ = Λ⊕⁻¹ F (two and three PUMAs).
//! * Eq. 8.13: the decoupling torques Γ_i = J_iᵀ(Λ_i F* + μ_i + p_i + F_c,i) (the
//!   `MultiArmTracking` controller, perfect estimates) give ẍ = F*, also moving and with gravity.
//! * Theorem 4 (two Pandas): null-space torques projected with each arm's dynamically consistent
//!   J̄_i do not accelerate the object; projected with the pseudo-inverse J⁺ they do.
//! * Eq. 8.13 with estimates: with an estimate rig (other inertias, object, gravity) the object
//!   obeys Λ⊕ ẍ + μ⊕ + p⊕ = Λ̂⊕ F* + μ̂⊕ + p̂⊕.

use nalgebra::{DMatrix, DVector, Vector3, Vector6};
use osc_core::OscError;
use osc_core::controller::{ControlInput, Controller};
use osc_core::multi_arm::{
    AugmentedObject, MultiArmReference, MultiArmRig, MultiArmTracking, RigArm, RigFile, RigObject,
    WrenchDistribution,
};
use osc_core::operational::controllers::ServoGains;
use osc_core::operational::reference::PoseReference;
use osc_core::spatial::SpatialInertia;
use osc_sim::rig::{RigSimulator, RigSimulatorConfig, RigState};

fn rig_file(name: &str, gravity: Option<Vector3<f64>>) -> RigFile {
    let mut file = osc_sim::models::rig(name).unwrap();
    if let Some(g) = gravity {
        file.rig = MultiArmRig::new(file.rig.arms().to_vec(), *file.rig.object(), g).unwrap();
    }
    file
}

fn assembled(file: &RigFile, velocity: bool) -> RigSimulator {
    let n = file.rig.dof();
    let mut sim = RigSimulator::new(file.rig.clone(), RigSimulatorConfig::default()).unwrap();
    let qd: Vec<f64> = if velocity {
        (0..n).map(|i| 0.3 * ((i as f64) * 1.7).sin()).collect()
    } else {
        vec![0.0; n]
    };
    sim.assemble(
        0.0,
        file.nominal_q.as_slice(),
        &qd,
        Some(&file.nominal_object_pose),
        &Vector6::zeros(),
    )
    .unwrap();
    sim
}

/// A reference at the state's pose and velocity with a feed-forward acceleration, and 7 N of
/// tension: the servo errors vanish and F* is that acceleration (returned as well).
fn feed_forward_reference(s: &RigState, arms: usize) -> (MultiArmReference, Vector6<f64>) {
    let (a_d, alpha_d) = (Vector3::new(0.4, -0.2, 0.3), Vector3::new(0.1, 0.5, -0.2));
    let v = s.object_velocity;
    let pose = PoseReference::new(
        s.object_pose.translation,
        Vector3::new(v[0], v[1], v[2]),
        a_d,
        s.object_pose.rotation,
        Vector3::new(v[3], v[4], v[5]),
        alpha_d,
    )
    .unwrap();
    let mut reference = MultiArmReference::new(pose, arms);
    reference.internal_forces[0] = 7.0;
    let f_star = Vector6::new(a_d.x, a_d.y, a_d.z, alpha_d.x, alpha_d.y, alpha_d.z);
    (reference, f_star)
}

fn relative(a: &Vector6<f64>, b: &Vector6<f64>) -> f64 {
    (a - b).norm() / b.norm().max(1e-300)
}

#[test]
fn theorem_3_object_acceleration_is_the_augmented_inverse_inertia_times_the_wrench() {
    for name in ["two_puma560_box", "three_puma560_plate"] {
        let file = rig_file(name, Some(Vector3::zeros()));
        let mut sim = assembled(&file, false);
        let rig = sim.rig().clone();
        let mut data = rig.create_data();
        let mut aug = AugmentedObject::new(&rig).unwrap();
        let s = sim.state().clone();
        aug.update(&rig, &mut data, s.q.as_slice(), s.qd.as_slice())
            .unwrap();
        for f in [
            Vector6::new(3.0, -1.0, 2.0, 0.2, 0.1, -0.3),
            Vector6::new(0.0, 0.0, 0.0, 0.0, 0.5, 0.0),
            Vector6::new(-4.0, 0.0, 1.0, 0.0, 0.0, 0.0),
        ] {
            sim.set_external_wrench(&f).unwrap();
            let expected = aug.inertia().try_inverse().unwrap() * f;
            let e = relative(&sim.object_acceleration(), &expected);
            println!("{name}: |ẍ − Λ⊕⁻¹F| / |Λ⊕⁻¹F| = {e:.2e}");
            assert!(e < 1e-9, "{name}: {e}");
        }
    }
}

#[test]
fn eq_8_13_the_decoupling_torques_give_the_commanded_acceleration() {
    for name in ["two_puma560_box", "three_puma560_plate", "two_panda_box"] {
        for moving in [false, true] {
            let file = rig_file(name, None);
            let mut sim = assembled(&file, moving);
            let rig = sim.rig().clone();
            let gains = ServoGains::critically_damped(10.0).unwrap();
            let mut ctl =
                MultiArmTracking::new(&rig, gains, gains, WrenchDistribution::VirtualLinkage)
                    .unwrap();
            let mut data = rig.create_data();
            let s = sim.state().clone();
            let (reference, f_star) = feed_forward_reference(&s, rig.arm_count());
            let mut tau = vec![0.0; rig.dof()];
            ctl.torque(
                &rig,
                &mut data,
                &ControlInput::new(s.q.as_slice(), s.qd.as_slice()),
                &reference,
                &mut tau,
            )
            .unwrap();
            sim.set_command(&tau).unwrap();
            let e = relative(&sim.object_acceleration(), &f_star);
            println!("{name} (moving: {moving}): |ẍ − F*| / |F*| = {e:.2e}");
            assert!(e < 1e-8, "{name} {moving}: {e}");
        }
    }
}

#[test]
fn theorem_4_null_space_torques_with_the_consistent_inverse_leave_the_object_alone() {
    let file = rig_file("two_panda_box", None);
    let mut sim = assembled(&file, true);
    let rig = sim.rig().clone();
    let mut data = rig.create_data();
    let mut aug = AugmentedObject::new(&rig).unwrap();
    let s = sim.state().clone();
    aug.update(&rig, &mut data, s.q.as_slice(), s.qd.as_slice())
        .unwrap();
    let base: Vec<f64> = (0..rig.dof())
        .map(|i| 2.0 * ((i as f64) * 0.9).cos())
        .collect();
    sim.set_command(&base).unwrap();
    let a0 = sim.object_acceleration();
    let qdd0 = sim.joint_accelerations().to_vec();
    let gamma0 = |i: usize, k: usize| 3.0 * (((7 * i + k) as f64) * 1.3).sin();
    // Projected with J̄_i (the arm's own TaskDynamics at x: Nᵀ = I − Jᵀ J̄ᵀ).
    let mut consistent = base.clone();
    for i in 0..rig.arm_count() {
        let r = rig.joint_range(i);
        let g0: Vec<f64> = (0..r.len()).map(|k| gamma0(i, k)).collect();
        aug.arm_dynamics(i)
            .add_null_space_torque(&g0, &mut consistent[r])
            .unwrap();
    }
    sim.set_command(&consistent).unwrap();
    let a_consistent = sim.object_acceleration();
    let internal_motion =
        DVector::from_vec(sim.joint_accelerations().to_vec()) - DVector::from_vec(qdd0);
    // Projected with J⁺ = Jᵀ(JJᵀ)⁻¹: Nᵀ = I − Jᵀ (JJᵀ)⁻¹ J.
    let mut pseudo = base.clone();
    for i in 0..rig.arm_count() {
        let r = rig.joint_range(i);
        let j: DMatrix<f64> =
            DMatrix::from_column_slice(6, r.len(), aug.arm_jacobian(i).as_slice());
        let g0 = DVector::from_iterator(r.len(), (0..r.len()).map(|k| gamma0(i, k)));
        let jjt_inv = (&j * j.transpose()).try_inverse().unwrap();
        let projected = &g0 - j.transpose() * (jjt_inv * (&j * &g0));
        for (k, v) in r.clone().zip(projected.iter()) {
            pseudo[k] += v;
        }
    }
    sim.set_command(&pseudo).unwrap();
    let a_pseudo = sim.object_acceleration();
    let consistent_change = (a_consistent - a0).norm();
    let pseudo_change = (a_pseudo - a0).norm();
    println!(
        "object acceleration change: J̄ {consistent_change:.2e}, J⁺ {pseudo_change:.2e} (|ẍ0| {:.2e}); internal joint motion {:.2e}",
        a0.norm(),
        internal_motion.norm()
    );
    assert!(consistent_change < 1e-10, "{consistent_change}");
    assert!(pseudo_change > 1e-3, "{pseudo_change}");
    assert!(
        internal_motion.norm() > 1e-2,
        "the null-space torques did move the arms"
    );
}

/// The rig with every arm body's inertia scaled by 1 + 0.07 (k + 1) (k the body), the object's
/// by 1.5 and gravity by 1.02: an estimate with the plant's kinematics and wrong dynamics.
fn perturbed(rig: &MultiArmRig) -> MultiArmRig {
    let scale = |i: &SpatialInertia, s: f64| {
        let mut i = *i;
        i.mass *= s;
        i.first_moment *= s;
        i.inertia_origin *= s;
        i
    };
    let arms = rig
        .arms()
        .iter()
        .map(|a| RigArm {
            model: a
                .model
                .map_inertias(|k, inertia| scale(inertia, 1.0 + 0.07 * (k + 1) as f64)),
            ..a.clone()
        })
        .collect();
    let object = RigObject {
        inertia: scale(&rig.object().inertia, 1.5),
    };
    MultiArmRig::new(arms, object, 1.02 * rig.gravity_acceleration()).unwrap()
}

#[test]
fn eq_8_13_with_estimates_the_object_obeys_the_augmented_dynamics_with_hats() {
    for name in ["two_puma560_box", "three_puma560_plate", "two_panda_box"] {
        let file = rig_file(name, None);
        let mut sim = assembled(&file, true);
        let rig = sim.rig().clone();
        let estimate = perturbed(&rig);
        let gains = ServoGains::critically_damped(10.0).unwrap();
        let plain =
            MultiArmTracking::new(&rig, gains, gains, WrenchDistribution::VirtualLinkage).unwrap();
        let mut ctl = plain
            .clone()
            .with_estimate_rig(&rig, estimate.clone())
            .unwrap();
        let s = sim.state().clone();
        let input = ControlInput::new(s.q.as_slice(), s.qd.as_slice());
        let (reference, f_star) = feed_forward_reference(&s, rig.arm_count());
        let mut data = rig.create_data();
        let mut tau = vec![0.0; rig.dof()];
        ctl.torque(&rig, &mut data, &input, &reference, &mut tau)
            .unwrap();
        sim.set_command(&tau).unwrap();
        let mut aug = AugmentedObject::new(&rig).unwrap();
        aug.update(&rig, &mut data, s.q.as_slice(), s.qd.as_slice())
            .unwrap();
        let mut aug_hat = AugmentedObject::new(&estimate).unwrap();
        let mut data_hat = estimate.create_data();
        aug_hat
            .update(&estimate, &mut data_hat, s.q.as_slice(), s.qd.as_slice())
            .unwrap();
        let applied = aug_hat.inertia() * f_star
            + aug_hat.coriolis_centrifugal_force()
            + aug_hat.gravity_force();
        let expected = aug.inertia().try_inverse().unwrap()
            * (applied - aug.coriolis_centrifugal_force() - aug.gravity_force());
        let e = relative(&sim.object_acceleration(), &expected);
        let off = relative(&expected, &f_star);
        println!("{name}: |ẍ − Λ⊕⁻¹(F̂⊕ − μ⊕ − p⊕)| / |…| = {e:.2e}; |ẍ − F*| / |F*| = {off:.2e}");
        assert!(e < 1e-8, "{name}: {e}");
        assert!(off > 0.05, "{name}: the estimates should matter ({off})");
        // The plant's own rig as the estimate is the perfect-estimate law, to the last bit.
        let mut own = plain.clone().with_estimate_rig(&rig, rig.clone()).unwrap();
        let mut plain = plain;
        let mut tau_own = vec![0.0; rig.dof()];
        let mut tau_plain = vec![0.0; rig.dof()];
        own.torque(&rig, &mut data, &input, &reference, &mut tau_own)
            .unwrap();
        plain
            .torque(&rig, &mut data, &input, &reference, &mut tau_plain)
            .unwrap();
        assert_eq!(tau_own, tau_plain);
    }
}

#[test]
fn an_estimate_rig_with_other_kinematics_is_rejected() {
    let rig = rig_file("two_puma560_box", None).rig;
    let gains = ServoGains::critically_damped(10.0).unwrap();
    let ctl =
        MultiArmTracking::new(&rig, gains, gains, WrenchDistribution::VirtualLinkage).unwrap();
    let mut arms = rig.arms().to_vec();
    arms[1].base.translation.x += 0.01;
    let moved = MultiArmRig::new(arms, *rig.object(), rig.gravity_acceleration()).unwrap();
    let one_arm = MultiArmRig::new(
        rig.arms()[..1].to_vec(),
        *rig.object(),
        rig.gravity_acceleration(),
    )
    .unwrap();
    for (estimate, message) in [
        (moved, "arm 1: the base placement differs"),
        (
            one_arm,
            "the estimate rig must have the plant's 2 arms, got 1",
        ),
    ] {
        let err = ctl.clone().with_estimate_rig(&rig, estimate).unwrap_err();
        assert!(
            matches!(
                err,
                OscError::InvalidArgument {
                    argument: "estimate",
                    ..
                }
            ),
            "{err}"
        );
        assert!(err.to_string().contains(message), "{err}");
    }
}

#[test]
fn motion_force_control_of_the_object_against_an_environment_returning_the_desired_force() {
    // Ω̄: force along world z; the environment (an external wrench on the object) returns −F_d.
    // Then ẍ = Ω F*_motion + Ω̄ F*_force with F*_force = −k_f (F_s − F_d) − k_vf ẋ (module docs).
    use osc_core::operational::controllers::ForceGains;
    use osc_core::operational::selection::SelectionMatrices;
    let selection = SelectionMatrices::from_frames(
        &nalgebra::Matrix3::identity(),
        [true, true, false],
        &nalgebra::Matrix3::identity(),
        [true, true, true],
    )
    .unwrap();
    let gains = ForceGains::new(0.05, 4.0).unwrap();
    for name in ["two_puma560_box", "three_puma560_plate", "two_panda_box"] {
        let file = rig_file(name, None);
        let mut sim = assembled(&file, true);
        let rig = sim.rig().clone();
        let g = ServoGains::critically_damped(10.0).unwrap();
        let mut ctl = MultiArmTracking::new(&rig, g, g, WrenchDistribution::VirtualLinkage)
            .unwrap()
            .with_force_control(selection, gains);
        let s = sim.state().clone();
        let mut reference = MultiArmReference::new(
            PoseReference::new(
                s.object_pose.translation + Vector3::new(0.01, -0.02, 0.03),
                Vector3::new(0.1, 0.0, 0.0),
                Vector3::new(0.2, 0.3, 0.0),
                s.object_pose.rotation,
                Vector3::zeros(),
                Vector3::new(0.0, 0.1, 0.0),
            )
            .unwrap(),
            rig.arm_count(),
        );
        let f_d = Vector6::new(0.5, 0.0, -8.0, 0.0, 0.0, 0.0);
        reference.force = f_d;
        reference.sensed_force = Some(Vector6::new(0.3, 0.1, -6.5, 0.2, 0.0, 0.0));
        reference.internal_forces[0] = 5.0;
        let mut data = rig.create_data();
        let mut tau = vec![0.0; rig.dof()];
        ctl.torque(
            &rig,
            &mut data,
            &ControlInput::new(s.q.as_slice(), s.qd.as_slice()),
            &reference,
            &mut tau,
        )
        .unwrap();
        sim.set_command(&tau).unwrap();
        sim.set_external_wrench(&(-selection.force_part(&f_d)))
            .unwrap();
        let f_motion = ctl.last_command().acceleration;
        let f_force =
            -gains.kf() * (reference.sensed_force.unwrap() - f_d) - gains.kvf() * s.object_velocity;
        let expected = selection.motion_part(&f_motion) + selection.force_part(&f_force);
        let e = relative(&sim.object_acceleration(), &expected);
        println!("{name}: |ẍ − (ΩF*_m + Ω̄F*_f)| / |…| = {e:.2e}");
        assert!(e < 1e-8, "{name}: {e}");
        // The force term matters: without the environment the object accelerates along z.
        sim.set_external_wrench(&Vector6::zeros()).unwrap();
        let free = (sim.object_acceleration() - expected).norm();
        assert!(free > 1e-2, "{name}: {free}");
    }
}
