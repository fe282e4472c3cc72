//! The rig description of chapter 8 (`multi_arm::rig`): validation, gravity in each base
//! frame, the stacked joint layout, and loops closed by construction.

use nalgebra::{Matrix3, Vector3};
use osc_core::multi_arm::{MultiArmRig, RigArm, RigObject};
use osc_core::spatial::{SpatialInertia, Transform};
use osc_core::{Model, OscError};

fn puma() -> Model {
    Model::from_urdf_str(osc_models::PUMA560_AKB).unwrap()
}

fn box_object(mass: f64) -> RigObject {
    RigObject {
        inertia: SpatialInertia::from_com(mass, Vector3::zeros(), Matrix3::identity() * 0.01)
            .unwrap(),
    }
}

fn two_pumas() -> (Vec<RigArm>, Vec<f64>, Transform) {
    let model = puma();
    let flange = model.frame_id("flange").unwrap();
    let arm = |x: f64, yaw: f64| RigArm {
        model: model.clone(),
        base: Transform::from_xyz_rpy([x, 0.0, 0.0], [0.0, 0.0, yaw]),
        grasp_frame: flange,
        object_to_grasp: Transform::identity(),
    };
    let q = vec![
        0.1, -0.6, 0.4, 0.2, 0.7, -0.3, -0.2, -0.5, 0.5, 0.1, 0.6, 0.4,
    ];
    let object = Transform::from_xyz_rpy([0.4, 0.1, 0.3], [0.1, 0.2, 0.3]);
    (
        vec![arm(0.0, 0.0), arm(0.9, std::f64::consts::PI)],
        q,
        object,
    )
}

#[test]
fn loops_close_at_the_configuration_they_were_built_from() {
    let (arms, q, object) = two_pumas();
    let rig = MultiArmRig::from_configuration(
        arms,
        box_object(2.0),
        Vector3::new(0.0, 0.0, -9.81),
        &q,
        &object,
    )
    .unwrap();
    assert_eq!(rig.dof(), 12);
    assert_eq!(rig.joint_range(1), 6..12);
    let mut data = rig.create_data();
    let mut poses = vec![Transform::identity(); 2];
    let (dp, dr) = rig
        .closure_error(&mut data, &q, &object, &mut poses)
        .unwrap();
    assert!(dp < 1e-14 && dr < 1e-14, "{dp} {dr}");
    // Another configuration opens the loops by a measurable amount.
    let mut q2 = q.clone();
    q2[1] += 0.01;
    let (dp, dr) = rig
        .closure_error(&mut data, &q2, &object, &mut poses)
        .unwrap();
    assert!(dp > 1e-3 && dr > 1e-3, "{dp} {dr}");
    // The small-angle branch of the orientation error is exact: a rotation by 1e-9 rad of the
    // object about x reads as 1e-9 rad.
    let turned = object * Transform::from_rotation(Transform::rotation_about(&Vector3::x(), 1e-9));
    let (_, dr) = rig
        .closure_error(&mut data, &q, &turned, &mut poses)
        .unwrap();
    assert!((dr - 1e-9).abs() < 1e-15, "{dr}");
}

#[test]
fn each_arm_gets_world_gravity_in_its_base_frame() {
    let (arms, q, object) = two_pumas();
    let g = Vector3::new(0.0, 0.0, -9.81);
    let mut tilted = arms;
    tilted[1].base = Transform::from_xyz_rpy([0.9, 0.0, 0.0], [0.3, 0.0, 1.0]);
    let rig = MultiArmRig::from_configuration(tilted, box_object(2.0), g, &q, &object).unwrap();
    let r = rig.arm(1).base.rotation;
    let expected = r.transpose() * g;
    assert!((rig.arm(1).model.gravity_acceleration() - expected).norm() < 1e-15);
    assert!((r * rig.arm(1).model.gravity_acceleration() - g).norm() < 1e-14);
    assert_eq!(rig.arm(0).model.gravity_acceleration(), g);
}

#[test]
fn bad_rigs_are_typed_errors() {
    let (arms, q, object) = two_pumas();
    let g = Vector3::new(0.0, 0.0, -9.81);
    let invalid = |r: Result<MultiArmRig, OscError>| match r {
        Err(OscError::InvalidModel(m)) => m,
        other => panic!("expected InvalidModel, got {other:?}"),
    };
    invalid(MultiArmRig::new(vec![], box_object(1.0), g));
    let m = invalid(MultiArmRig::new(arms.clone(), box_object(0.0), g));
    assert!(m.contains("positive"), "{m}");
    let mut bad_frame = arms.clone();
    bad_frame[1].grasp_frame = osc_core::FrameId(999);
    let m = invalid(MultiArmRig::new(bad_frame, box_object(1.0), g));
    assert!(m.contains("rig arm 1"), "{m}");
    let mut bad_base = arms.clone();
    bad_base[0].base.rotation[(0, 0)] = 2.0;
    invalid(MultiArmRig::new(bad_base, box_object(1.0), g));
    let mut nan_base = arms.clone();
    nan_base[0].base.translation.x = f64::NAN;
    invalid(MultiArmRig::new(nan_base, box_object(1.0), g));
    invalid(MultiArmRig::new(
        arms.clone(),
        box_object(1.0),
        Vector3::new(0.0, f64::NAN, 0.0),
    ));
    match MultiArmRig::from_configuration(arms.clone(), box_object(1.0), g, &q[..11], &object) {
        Err(OscError::DimensionMismatch { argument: "q", .. }) => {}
        other => panic!("{other:?}"),
    }
    let mut skew = object;
    skew.rotation *= 1.5;
    match MultiArmRig::from_configuration(arms, box_object(1.0), g, &q, &skew) {
        Err(OscError::InvalidArgument {
            argument: "world_to_object",
            ..
        }) => {}
        other => panic!("{other:?}"),
    }
}
