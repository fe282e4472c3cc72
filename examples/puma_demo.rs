//! Loads the PUMA 560 (Armstrong–Khatib–Burdick parameters) and prints the joint-space dynamic
//! model A(q), b(q, q̇), g(q) and the basic Jacobian J0 of the flange at a pose, with the checks
//! that tie them together.
//!
//! Run: `cargo run --release --example puma_demo`

use nalgebra::DVector;
use osc::Model;
use osc::dynamics::{
    coriolis_centrifugal, forward_dynamics, gravity_torques, inverse_dynamics, mass_matrix,
};
use osc::kinematics::{frame_jacobian, frame_pose};

fn main() -> Result<(), osc::OscError> {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/models/puma560_akb.urdf");
    let model = Model::from_urdf_file(path)?;
    let mut data = model.create_data();
    let flange = model.frame_id("flange")?;

    let q = [0.0, -0.6, 1.2, 0.3, 0.8, -0.4];
    let qd = [0.5, -0.3, 0.8, 1.0, -0.6, 0.2];
    let qdd = [0.1, 0.2, -0.3, 0.4, 0.0, 0.5];

    println!(
        "{}: {} dof, joints {:?}",
        model.name(),
        model.dof(),
        model.joint_names().collect::<Vec<_>>()
    );
    println!("q  = {q:?}\nq̇  = {qd:?}");
    let pose = frame_pose(&model, &mut data, &q, flange)?;
    println!("flange position (m): {:.4}", pose.translation.transpose());
    let a = mass_matrix(&model, &mut data, &q)?.clone();
    println!("A(q) (kg·m², rotor inertias included):{a:.4}");
    let b = coriolis_centrifugal(&model, &mut data, &q, &qd)?.clone();
    println!("b(q, q̇) (N·m):{:.4}", b.transpose());
    let g = gravity_torques(&model, &mut data, &q)?.clone();
    println!("g(q) (N·m):{:.4}", g.transpose());
    let j0 = frame_jacobian(&model, &mut data, &q, flange)?.clone();
    println!("J0(q) of the flange, rows [v; ω] in the base frame:{j0:.4}");

    // The pieces fit together: Γ = A q̈ + b + g by RNEA, and ABA inverts it.
    let tau = inverse_dynamics(&model, &mut data, &q, &qd, &qdd)?.clone();
    let composed = &a * DVector::from_row_slice(&qdd) + &b + &g;
    println!("Γ = RNEA(q, q̇, q̈):{:.4}", tau.transpose());
    println!(
        "max |RNEA − (A q̈ + b + g)| = {:.2e}",
        (&tau - composed).amax()
    );
    let back = forward_dynamics(&model, &mut data, &q, &qd, tau.as_slice())?;
    println!(
        "max |ABA(RNEA(q̈)) − q̈|      = {:.2e}",
        (back - DVector::from_row_slice(&qdd)).amax()
    );
    Ok(())
}
