//! The same closed-chain rig on rapier ([`RapierRig`]) and on osc-sim's own integrator
//! ([`RigSimulator`], RK4 with projection): how far apart the object trajectories are, open
//! loop, for the bundled two-PUMA box rig, and how that distance shrinks with rapier's substeps.

use nalgebra::Vector6;
use osc_sim::rapier_backend::{ObjectTrajectory, RapierOptions, RapierRig};
use osc_sim::rig::{RigSimulator, RigSimulatorConfig};

/// Open-loop torques: joint 1 of both arms ±10 N·m (a slow sway), the rest limp.
fn torque(t: f64, dof: usize, out: &mut [f64]) {
    out.fill(0.0);
    let s = 10.0 * (2.0 * std::f64::consts::PI * t).sin();
    out[0] = s;
    out[dof / 2] = s;
}

fn own(file: &osc_core::multi_arm::RigFile, steps: usize) -> ObjectTrajectory {
    let n = file.rig.dof();
    let mut sim = RigSimulator::new(file.rig.clone(), RigSimulatorConfig::default()).unwrap();
    sim.assemble(
        0.0,
        file.nominal_q.as_slice(),
        &vec![0.0; n],
        Some(&file.nominal_object_pose),
        &Vector6::zeros(),
    )
    .unwrap();
    let mut out = ObjectTrajectory::default();
    let mut tau = vec![0.0; n];
    for k in 0..=steps {
        let s = sim.state();
        out.time.push(s.t);
        out.pose.push(s.object_pose);
        out.twist.push(s.object_velocity);
        if k == steps {
            break;
        }
        torque(s.t, n, &mut tau);
        sim.set_command(&tau).unwrap();
        sim.step().unwrap();
    }
    out
}

#[test]
fn rapier_converges_to_the_own_closed_chain_integrator() {
    let file = osc_sim::models::rig("two_puma560_box").unwrap();
    let steps = 1000; // 1 s at 1 kHz
    let reference = own(&file, steps);
    let travel = (reference.position(steps) - reference.position(0)).norm();
    let mut distances = Vec::new();
    for substeps in [4, 10, 40] {
        // rapier starts from the same assembled q (the nominal one closes the loops to 1e-12).
        let mut rapier = RapierRig::new(
            &file.rig,
            RapierOptions::new(1e-3, substeps),
            file.nominal_q.as_slice(),
        )
        .unwrap();
        let n = file.rig.dof();
        let run = rapier
            .run_open_loop(steps, |_, t, tau| torque(t, n, tau))
            .unwrap();
        let d = reference.difference(&run).unwrap();
        println!(
            "× {substeps:2} substeps: object {:.2e} m / {:.2e} rad from osc-sim's RK4 (the object travels {travel:.3} m)",
            d.position, d.orientation
        );
        distances.push(d.position);
    }
    assert!(travel > 0.01, "the rig moved: {travel}");
    // First order in rapier's substep: the distance shrinks as the substeps grow.
    assert!(
        distances[0] > distances[1] && distances[1] > distances[2],
        "{distances:?}"
    );
    assert!(distances[0] < 1e-2 * travel.max(1.0), "{distances:?}");
    assert!(distances[2] < 2e-4, "{distances:?}");
}
