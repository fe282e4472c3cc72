//! Contact forces read back from the rapier backend (`rapier_backend::contact_forces`) and the
//! wrist force/torque sensor fed with them, against commanded static forces, Coulomb's law,
//! the ABA simulator's compliant-contact equilibrium and the sensor's transport formula.

use nalgebra::{Matrix3, Vector3};
use osc_core::dynamics::gravity_torques;
use osc_core::kinematics::frame_jacobian;
use osc_core::model::{JointKind, ModelBuilder};
use osc_core::spatial::{SpatialInertia, Transform};
use osc_core::{Data, Model};
use osc_sim::Plant;
use osc_sim::contact::{ContactParameters, Plane, PlaneContact};
use osc_sim::progress::ProgressMode;
use osc_sim::rapier_backend::{RapierOptions, RapierPlant, TorqueRefresh};
use osc_sim::sensors::{ForceTorqueParameters, ForceTorqueSensor};
use osc_sim::{Integrator, Simulator, SimulatorConfig};

const DT: f64 = 1e-3;
/// Height of the shoulder above the floor z = 0, link length, tool-ball radius.
const H0: f64 = 0.5;
const LINK: f64 = 0.5;
const RADIUS: f64 = 0.03;

fn rod(mass: f64) -> SpatialInertia {
    SpatialInertia::from_com(
        mass,
        Vector3::new(LINK / 2.0, 0.0, 0.0),
        Matrix3::from_diagonal(&Vector3::new(
            1e-4,
            mass * LINK * LINK / 12.0,
            mass * LINK * LINK / 12.0,
        )),
    )
    .unwrap()
}

/// A two-link arm in the vertical x–z plane (both joints about +y, shoulder at height H0),
/// frame "tool" at the centre of the tool ball (tip of link 2) and frame "wrist" on link 2,
/// offset and rotated so that the sensor's moment and axes are non-trivial.
fn planar_arm() -> Model {
    let mut b = ModelBuilder::new("planar_2r");
    let l1 = b
        .add_joint(
            "shoulder",
            JointKind::Revolute,
            None,
            Transform::from_translation(Vector3::new(0.0, 0.0, H0)),
            Vector3::y(),
            rod(1.5),
        )
        .unwrap();
    let l2 = b
        .add_joint(
            "elbow",
            JointKind::Revolute,
            Some(l1),
            Transform::from_translation(Vector3::new(LINK, 0.0, 0.0)),
            Vector3::y(),
            rod(1.0),
        )
        .unwrap();
    b.add_frame(
        "tool",
        Some(l2),
        Transform::from_translation(Vector3::new(LINK, 0.0, 0.0)),
    )
    .unwrap();
    let axis = Vector3::new(0.3, -0.5, 0.8).normalize();
    b.add_frame(
        "wrist",
        Some(l2),
        Transform::new(
            Transform::rotation_about(&axis, 0.9),
            Vector3::new(0.35, 0.02, -0.01),
        ),
    )
    .unwrap();
    b.build().unwrap()
}

/// Joint angles putting the tool ball's centre at height `height` with the shoulder at q1.
/// A rotation q about +y maps x to (cos q, 0, −sin q): tip z = H0 − L sin q1 − L sin(q1 + q2).
fn arm_pose(q1: f64, height: f64) -> [f64; 2] {
    let s = (H0 - LINK * q1.sin() - height) / LINK;
    [q1, s.asin() - q1]
}

/// Γ = g(q) + J_vᵀ(−F_d n) + J_vᵀ f_t at the tool point: gravity compensation, a push of F_d
/// into the plane of normal n and an extra tool force f_t.
fn press_torque(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    fd: f64,
    n: &Vector3<f64>,
    extra: &Vector3<f64>,
) -> Vec<f64> {
    let g = gravity_torques(model, data, q).unwrap().clone();
    let tool = model.frame_id("tool").unwrap();
    let jac = frame_jacobian(model, data, q, tool).unwrap();
    let f = -n * fd + extra;
    (0..model.dof())
        .map(|c| g[c] + jac.fixed_view::<3, 1>(0, c).dot(&f))
        .collect()
}

/// The arm with its tool ball (friction `mu_tool`) touching the floor z = 0 (friction
/// `mu_floor`) at rest.
fn arm_on_floor(
    model: &Model,
    refresh: TorqueRefresh,
    substeps: usize,
    mu_tool: f64,
    mu_floor: f64,
) -> RapierPlant {
    let options = RapierOptions {
        torque_refresh: refresh,
        ..RapierOptions::new(DT, substeps)
    };
    let mut plant = RapierPlant::with_options(model, options).unwrap();
    plant
        .add_tool_ball(1, &Vector3::new(LINK, 0.0, 0.0), RADIUS, mu_tool)
        .unwrap();
    plant
        .add_ground_plane(&Transform::identity(), mu_floor)
        .unwrap();
    plant
        .set_state(&arm_pose(0.2, RADIUS), &[0.0, 0.0])
        .unwrap();
    plant
}

/// Runs `steps` steps of the press controller; returns the largest |F − F_end| over the last
/// 100 steps (how steady the read-back is).
fn press(plant: &mut RapierPlant, fd: f64, extra: &Vector3<f64>, steps: usize) -> f64 {
    let model = plant.model().clone();
    let mut data = Data::new(&model);
    let n = Vector3::z();
    let mut history = Vec::new();
    for _ in 0..steps {
        let tau = press_torque(&model, &mut data, plant.q(), fd, &n, extra);
        plant.step(&tau).unwrap();
        history.push(plant.contact_state().force);
    }
    let last = *history.last().unwrap();
    history[steps - 100..]
        .iter()
        .map(|f| (f - last).norm())
        .fold(0.0, f64::max)
}

#[test]
fn a_static_press_reads_back_the_commanded_force_in_every_mode() {
    // Gravity compensation plus a commanded push F_d into the floor: at rest Γ − g = J_vᵀ F_c
    // (eq. 4.49), so the read-back contact force (tool on floor) must be −F_d n = (0, 0, −F_d),
    // whatever the substeps and torque-refresh mode. Reading rapier's impulse as a per-substep
    // impulse (dividing by dt/substeps) would give substeps × F_d.
    let model = planar_arm();
    let fd = 20.0;
    for (refresh, substeps) in [
        (TorqueRefresh::PerStep, 1),
        (TorqueRefresh::PerStep, 4),
        (TorqueRefresh::PerStep, 8),
        (TorqueRefresh::PerSubstep, 4),
        (TorqueRefresh::PerSubstep, 8),
    ] {
        let mut plant = arm_on_floor(&model, refresh, substeps, 1.0, 1.0);
        let ripple = press(&mut plant, fd, &Vector3::zeros(), 600);
        let c = *plant.contact_state();
        let rel = (c.force - Vector3::new(0.0, 0.0, -fd)).norm() / fd;
        println!(
            "{refresh:?} × {substeps}: F = [{:.5}, {:.5}, {:.5}] N, |F + F_d n|/F_d = {rel:.2e}, \
             f_n = {:.5}, δ = {:.2e} m, point = [{:.4}, {:.4}, {:.2e}], |v| = {:.1e}, \
             ripple (last 100 steps) = {ripple:.1e} N",
            c.force.x,
            c.force.y,
            c.force.z,
            c.normal_force,
            c.penetration,
            c.point.x,
            c.point.y,
            c.point.z,
            c.velocity.norm()
        );
        assert!(c.active);
        assert!(rel < 1e-5, "{refresh:?} × {substeps}: {rel:e}");
        assert!((c.normal_force - fd).abs() / fd < 1e-5);
        // Pushing *into* the floor: the force of the tool on the floor points down.
        assert!(c.force.z < 0.0);
        // The contact point is on the floor, below the ball centre.
        let centre = plant
            .frame_position(model.frame_id("tool").unwrap())
            .unwrap();
        assert!(c.point.z.abs() < 2e-3, "{}", c.point.z);
        assert!((c.point.xy() - centre.xy()).norm() < 1e-3);
        assert!(c.penetration > -1e-3 && c.penetration < 5e-3);
        assert!(c.velocity.norm() < 1e-3);
        assert!(ripple < 1e-3 * fd);
    }
}

#[test]
fn the_stored_impulse_is_per_rapier_step_not_per_substep() {
    // Raw check of rapier's semantics on a 2 kg vertical slider resting on the floor: the
    // normal impulses stored in the narrow phase after one rapier step sum to m g dt_rapier for
    // any number of solver substeps (not m g dt_rapier / substeps).
    let mass = 2.0;
    let mut b = ModelBuilder::new("slider");
    b.add_joint(
        "z",
        JointKind::Prismatic,
        None,
        Transform::identity(),
        Vector3::z(),
        SpatialInertia::from_com(mass, Vector3::zeros(), Matrix3::identity() * 0.01).unwrap(),
    )
    .unwrap();
    let model = b.build().unwrap();
    for (refresh, substeps) in [
        (TorqueRefresh::PerStep, 1),
        (TorqueRefresh::PerStep, 4),
        (TorqueRefresh::PerStep, 16),
        (TorqueRefresh::PerSubstep, 4),
    ] {
        let options = RapierOptions {
            torque_refresh: refresh,
            ..RapierOptions::new(DT, substeps)
        };
        let mut plant = RapierPlant::with_options(&model, options).unwrap();
        let ball = plant
            .add_tool_ball(0, &Vector3::zeros(), RADIUS, 0.5)
            .unwrap();
        plant.add_ground_plane(&Transform::identity(), 0.5).unwrap();
        plant.set_state(&[RADIUS], &[0.0]).unwrap();
        for _ in 0..500 {
            plant.step(&[0.0]).unwrap();
        }
        let world = plant.world();
        let raw: f64 = world
            .narrow_phase
            .contact_pairs_with(ball)
            .flat_map(|p| p.solver_manifolds())
            .flat_map(|m| m.points.iter())
            .map(|pt| pt.data.impulse)
            .sum();
        let h_rapier = world.integration_parameters.dt;
        let weight = mass * 9.81;
        println!(
            "{refresh:?} × {substeps}: Σλ_n / (m g dt_rapier) = {:.6}, read-back f_n / m g = {:.6}",
            raw / (weight * h_rapier),
            plant.contact_state().normal_force / weight
        );
        assert!((raw / (weight * h_rapier) - 1.0).abs() < 1e-3);
        assert!((plant.contact_state().normal_force / weight - 1.0).abs() < 1e-3);
        let f = plant.contact_state().force;
        assert!((f - Vector3::new(0.0, 0.0, -weight)).norm() < 1e-3 * weight);
    }
}

#[test]
fn on_a_tilted_floor_the_friction_basis_is_rebuilt_correctly() {
    // A ball on an x–y–z gantry (three prismatic carriages, 1 kg each: the ball translates
    // freely) resting on a floor tilted by θ about a skew horizontal axis, held by friction
    // (μ = 1 > tan θ). The x and y carriages' weights go to the base through their joints; the
    // z carriage's weight m g only the floor can hold, so the force on the floor is
    // (0, 0, −m g), split into a normal part m g cos θ and a tangential part m g sin θ.
    // A wrong tangent basis (rapier stores the friction impulses in its solver basis) would
    // tilt it.
    let mass = 1.0; // the z carriage
    let theta = 0.3;
    let mut b = ModelBuilder::new("xyz_gantry");
    let mut parent = None;
    for (name, axis) in [
        ("x", Vector3::x()),
        ("y", Vector3::y()),
        ("z", Vector3::z()),
    ] {
        parent = Some(
            b.add_joint(
                name,
                JointKind::Prismatic,
                parent,
                Transform::identity(),
                axis,
                SpatialInertia::from_com(1.0, Vector3::zeros(), Matrix3::identity() * 0.01)
                    .unwrap(),
            )
            .unwrap(),
        );
    }
    let model = b.build().unwrap();
    let axis = Vector3::new(1.0, 2.0, 0.0).normalize();
    let tilt = Transform::from_rotation(Transform::rotation_about(&axis, theta));
    for substeps in [1, 4] {
        let mut plant = RapierPlant::new(&model, DT, substeps).unwrap();
        plant
            .add_tool_ball(2, &Vector3::zeros(), RADIUS, 1.0)
            .unwrap();
        plant.add_ground_plane(&tilt, 1.0).unwrap();
        plant
            .set_state(&[0.0, 0.0, RADIUS / theta.cos()], &[0.0; 3])
            .unwrap();
        for _ in 0..500 {
            plant.step(&[0.0; 3]).unwrap();
        }
        let c = *plant.contact_state();
        let weight = mass * 9.81;
        let err = (c.force - Vector3::new(0.0, 0.0, -weight)).norm() / weight;
        println!(
            "tilted floor × {substeps}: F = [{:.2e}, {:.2e}, {:.5}] N, f_n / (m g cos θ) = {:.6}, \
             |F − m g|/m g = {err:.1e}",
            c.force.x,
            c.force.y,
            c.force.z,
            c.normal_force / (weight * theta.cos())
        );
        assert!(c.active);
        assert!(err < 1e-3, "{err:e}");
        assert!((c.normal_force / (weight * theta.cos()) - 1.0).abs() < 1e-3);
    }
}

#[test]
fn the_press_force_equals_the_aba_simulator_equilibrium() {
    // Same arm and torques in the ABA simulator with its compliant plane contact at the ball
    // centre (plane z = radius): its static equilibrium force must be the rapier read-back.
    let model = planar_arm();
    let fd = 20.0;
    let mut plant = arm_on_floor(&model, TorqueRefresh::PerStep, 4, 1.0, 1.0);
    press(&mut plant, fd, &Vector3::zeros(), 600);
    let rapier = plant.contact_state().force;

    let config = SimulatorConfig {
        step: DT,
        integrator: Integrator::Rk4,
        progress: ProgressMode::Off,
        ..SimulatorConfig::default()
    };
    let mut sim = Simulator::new(model.clone(), config).unwrap();
    let parameters = ContactParameters {
        friction_coefficient: 0.5,
        slip_velocity: 0.05,
        ..ContactParameters::default()
    };
    sim.set_contact(Some(
        PlaneContact::new(
            &model,
            "tool",
            Plane::horizontal(RADIUS).unwrap(),
            parameters,
        )
        .unwrap(),
    ))
    .unwrap();
    sim.set_state(0.0, &arm_pose(0.2, RADIUS), &[0.0, 0.0])
        .unwrap();
    let mut data = Data::new(&model);
    for _ in 0..1500 {
        let q = sim.state().q.as_slice().to_vec();
        let tau = press_torque(&model, &mut data, &q, fd, &Vector3::z(), &Vector3::zeros());
        sim.set_command(&tau).unwrap();
        sim.step().unwrap();
    }
    let aba = sim.contact_state().force;
    let diff = (rapier - aba).norm() / fd;
    println!(
        "rapier F = [{:.5}, {:.5}, {:.5}], ABA F = [{:.5}, {:.5}, {:.5}], |ΔF|/F_d = {diff:.2e}",
        rapier.x, rapier.y, rapier.z, aba.x, aba.y, aba.z
    );
    assert!(sim.contact_state().active);
    assert!(diff < 1e-5, "{diff:e}");
}

/// A gantry: prismatic x then prismatic z (4 kg in all), a ball on the z carriage.
fn gantry() -> Model {
    let mut b = ModelBuilder::new("gantry");
    let inertia =
        |m: f64| SpatialInertia::from_com(m, Vector3::zeros(), Matrix3::identity() * 0.01).unwrap();
    let x = b
        .add_joint(
            "x",
            JointKind::Prismatic,
            None,
            Transform::identity(),
            Vector3::x(),
            inertia(3.0),
        )
        .unwrap();
    let z = b
        .add_joint(
            "z",
            JointKind::Prismatic,
            Some(x),
            Transform::identity(),
            Vector3::z(),
            inertia(1.0),
        )
        .unwrap();
    b.add_frame("tool", Some(z), Transform::identity()).unwrap();
    b.build().unwrap()
}

#[test]
fn a_sliding_tool_reads_coulomb_friction_with_rapiers_average_combine_rule() {
    // Push down with F_n = 30 N and along +x with 2 μ F_n: the ball slides along +x and the
    // tangential force of the tool on the floor is +μ F_n along the motion (the floor's
    // friction on the tool opposes it). rapier combines the two colliders' coefficients with
    // `CoefficientCombineRule::Average` by default: (0.4 + 0.4)/2 and (0.2 + 0.6)/2 both give
    // μ = 0.4.
    let model = gantry();
    let fn_cmd = 30.0;
    let mu = 0.4;
    for (mu_tool, mu_floor) in [(0.4, 0.4), (0.2, 0.6)] {
        for (refresh, substeps) in [(TorqueRefresh::PerStep, 4), (TorqueRefresh::PerSubstep, 4)] {
            let options = RapierOptions {
                torque_refresh: refresh,
                ..RapierOptions::new(DT, substeps)
            };
            let mut plant = RapierPlant::with_options(&model, options).unwrap();
            plant
                .add_tool_ball(1, &Vector3::zeros(), RADIUS, mu_tool)
                .unwrap();
            plant
                .add_ground_plane(&Transform::identity(), mu_floor)
                .unwrap();
            plant.set_state(&[0.0, RADIUS], &[0.0, 0.0]).unwrap();
            let weight = 4.0 * 9.81;
            let push = 2.0 * mu * fn_cmd;
            let tau = [push, 1.0 * 9.81 - fn_cmd];
            let mut ratio_range = (f64::INFINITY, f64::NEG_INFINITY);
            for k in 0..400 {
                plant.step(&tau).unwrap();
                if k >= 200 {
                    let c = plant.contact_state();
                    let r = c.force.x / c.normal_force;
                    ratio_range = (ratio_range.0.min(r), ratio_range.1.max(r));
                }
            }
            let c = *plant.contact_state();
            let ratio = c.force.xy().norm() / c.normal_force;
            println!(
                "μ_tool {mu_tool}, μ_floor {mu_floor}, {refresh:?} × {substeps}: v_x = {:.3} m/s \
                 (tool point {:.3}), f_n = {:.4} N, F = [{:.4}, {:.2e}, {:.4}], |F_t|/f_n = {ratio:.5} \
                 (range over the last 200 steps {:.5}..{:.5})",
                plant.qd()[0],
                c.velocity.x,
                c.normal_force,
                c.force.x,
                c.force.y,
                c.force.z,
                ratio_range.0,
                ratio_range.1
            );
            // The gantry's x carriage does not rest on the floor: only the z carriage's weight
            // (gravity-compensated) and F_n press on it.
            let _ = weight;
            assert!(plant.qd()[0] > 0.1, "not sliding: {}", plant.qd()[0]);
            assert!((c.velocity.x - plant.qd()[0]).abs() < 1e-6);
            assert!((c.normal_force - fn_cmd).abs() / fn_cmd < 1e-2);
            assert!((ratio - mu).abs() / mu < 1e-4, "{ratio}");
            // Along the motion (tool on floor), in the plane.
            assert!(c.force.x > 0.0 && c.force.y.abs() < 1e-6 * fn_cmd);
            assert!(ratio_range.1 - ratio_range.0 < 1e-2 * mu);
        }
    }
}

#[test]
fn without_contact_the_state_is_inactive_and_the_force_zero() {
    let model = planar_arm();
    let mut plant = arm_on_floor(&model, TorqueRefresh::PerStep, 4, 1.0, 1.0);
    // Before any step, and in the air (5 cm above the floor, gravity compensated).
    assert!(!plant.contact_state().active);
    assert_eq!(plant.contact_state().force, Vector3::zeros());
    plant
        .set_state(&arm_pose(0.2, RADIUS + 0.05), &[0.0, 0.0])
        .unwrap();
    let mut data = Data::new(&model);
    for _ in 0..200 {
        let tau = press_torque(
            &model,
            &mut data,
            plant.q(),
            0.0,
            &Vector3::z(),
            &Vector3::zeros(),
        );
        plant.step(&tau).unwrap();
        let c = plant.contact_state();
        assert!(!c.active);
        assert_eq!(c.force, Vector3::zeros());
        assert_eq!(c.normal_force, 0.0);
        assert_eq!(Plant::contact_force(&plant), Vector3::zeros());
    }
    println!(
        "in the air: penetration = {:.3e} m (a gap reads negative or 0)",
        plant.contact_state().penetration
    );
    assert!(plant.contact_state().penetration <= 0.0);
    // Press, then lift off: the old impulses left in the narrow phase must not be reported.
    plant
        .set_state(&arm_pose(0.2, RADIUS), &[0.0, 0.0])
        .unwrap();
    press(&mut plant, 20.0, &Vector3::zeros(), 300);
    assert!(plant.contact_state().active);
    let mut steps_to_release = None;
    for k in 0..300 {
        let tau = press_torque(
            &model,
            &mut data,
            plant.q(),
            -10.0,
            &Vector3::z(),
            &Vector3::zeros(),
        );
        plant.step(&tau).unwrap();
        if steps_to_release.is_none() && !plant.contact_state().active {
            steps_to_release = Some(k + 1);
        }
    }
    let centre = plant
        .frame_position(model.frame_id("tool").unwrap())
        .unwrap();
    println!(
        "lift-off: inactive after {steps_to_release:?} steps, ball centre at z = {:.3} m",
        centre.z
    );
    assert!(centre.z > RADIUS + 0.01);
    assert!(!plant.contact_state().active);
    assert_eq!(plant.contact_state().force, Vector3::zeros());
}

#[test]
fn the_force_torque_sensor_reads_the_contact_wrench_at_its_origin() {
    // Sensor "wrist" on link 2, offset from the ball and rotated: base-frame reading =
    // (moment (p_c − p_s) × F_c, force F_c) with F_c the read-back contact force (sensors.rs
    // convention), sensor-axes reading = R_sᵀ × base-frame reading. τ_s = 0: the reading is the
    // input of the step exactly.
    let model = planar_arm();
    let mut plant = arm_on_floor(&model, TorqueRefresh::PerStep, 4, 1.0, 1.0);
    assert!(plant.measure().force_torque.is_none());
    let ideal = ForceTorqueParameters {
        damping: 0.0,
        ..ForceTorqueParameters::default()
    };
    plant
        .set_force_torque_sensor(Some(
            ForceTorqueSensor::new(&model, "wrist", ideal).unwrap(),
        ))
        .unwrap();
    // A sideways component too (within friction), so that the moment has all components.
    press(&mut plant, 20.0, &Vector3::new(4.0, 0.0, 0.0), 600);
    let c = *plant.contact_state();
    let pose = plant.frame_pose(model.frame_id("wrist").unwrap()).unwrap();
    let reading = plant.measure().force_torque.expect("a sensor reading");
    let moment = (c.point - pose.translation).cross(&c.force);
    let rt = pose.rotation.transpose();
    let scale = c.force.norm();
    let errors = [
        (reading.wrench_base.linear - c.force).norm() / scale,
        (reading.wrench_base.angular - moment).norm() / scale,
        (reading.wrench.linear - rt * c.force).norm() / scale,
        (reading.wrench.angular - rt * moment).norm() / scale,
    ];
    println!(
        "F_c = [{:.4}, {:.4}, {:.4}] N, M_s = [{:.4}, {:.4}, {:.4}] N·m, relative errors \
         [base F, base M, sensor F, sensor M] = {:.1e} {:.1e} {:.1e} {:.1e}",
        c.force.x,
        c.force.y,
        c.force.z,
        moment.x,
        moment.y,
        moment.z,
        errors[0],
        errors[1],
        errors[2],
        errors[3]
    );
    // The commanded +4 N along x acts at the ball centre, the contact force at the contact
    // point a radius lower: the lever arms differ, so F_c.x is near, not at, 4 N.
    assert!(c.active && c.force.x > 1.0, "{:?}", c.force);
    assert!(moment.x.abs() > 0.05 && moment.y.abs() > 0.05 && moment.z.abs() > 0.05);
    assert!(errors.iter().all(|e| *e < 1e-8), "{errors:?}");

    // With the default lag (τ_s = 1 ms) the settled reading is the same wrench.
    plant
        .set_force_torque_sensor(Some(
            ForceTorqueSensor::new(&model, "wrist", ForceTorqueParameters::default()).unwrap(),
        ))
        .unwrap();
    press(&mut plant, 20.0, &Vector3::new(4.0, 0.0, 0.0), 200);
    let c = *plant.contact_state();
    let reading = plant.measure().force_torque.unwrap();
    let lagged = (reading.wrench_base.linear - c.force).norm() / c.force.norm();
    println!("τ_s = 1 ms, settled: |f_s − F_c|/|F_c| = {lagged:.1e}");
    assert!(lagged < 1e-4);

    // Lifted off: the sensor reads zero again.
    plant.set_state(&arm_pose(0.2, 0.2), &[0.0, 0.0]).unwrap();
    let reading = plant.measure().force_torque.unwrap();
    assert_eq!(reading.wrench_base.linear, Vector3::zeros());

    // A sensor built for another model whose frame does not exist here: an error, no panic.
    let mut other = ModelBuilder::new("other");
    other
        .add_joint(
            "j",
            JointKind::Revolute,
            None,
            Transform::identity(),
            Vector3::z(),
            rod(1.0),
        )
        .unwrap();
    for k in 0..6 {
        other
            .add_frame(format!("f{k}"), Some(0), Transform::identity())
            .unwrap();
    }
    let other = other.build().unwrap();
    let foreign = ForceTorqueSensor::new(&other, "f5", ideal).unwrap();
    assert!(plant.set_force_torque_sensor(Some(foreign)).is_err());
}

#[test]
fn the_plant_trait_reports_the_read_back_contact_force() {
    let model = planar_arm();
    let mut plant = arm_on_floor(&model, TorqueRefresh::PerSubstep, 4, 1.0, 1.0);
    plant
        .set_force_torque_sensor(Some(
            ForceTorqueSensor::new(&model, "wrist", ForceTorqueParameters::default()).unwrap(),
        ))
        .unwrap();
    let mut data = Data::new(&model);
    let dynamic: &mut dyn Plant = &mut plant;
    for _ in 0..400 {
        let q = dynamic.positions().to_vec();
        let tau = press_torque(
            &model,
            &mut data,
            &q,
            15.0,
            &Vector3::z(),
            &Vector3::zeros(),
        );
        dynamic.set_command(&tau).unwrap();
        dynamic.step().unwrap();
    }
    let through_trait = dynamic.contact_force();
    assert!(dynamic.measure().unwrap().force_torque.is_some());
    println!(
        "Plant::contact_force = [{:.4}, {:.4}, {:.4}]",
        through_trait.x, through_trait.y, through_trait.z
    );
    assert_eq!(through_trait, plant.contact_state().force);
    assert!((through_trait - Vector3::new(0.0, 0.0, -15.0)).norm() < 1e-2);
}
