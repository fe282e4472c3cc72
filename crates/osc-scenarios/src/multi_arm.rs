//! Chapter 8 scenarios: multi-arm rigs carrying one object, on osc-sim's closed-chain
//! integrator ([`RigSimulator`], RK4 at 1 ms with projection) under [`MultiArmTracking`]
//! (eq. 8.13 with the grasp wrenches of the virtual linkage, perfect estimates).
//!
//! * [`box_circle`] (scenario (a)): two PUMA 560s (`two_puma560_box`) carry a 2 kg box around a
//!   0.15 m circle in the horizontal plane in 3 s while holding a commanded internal tension,
//!   which changes from 5 N to 15 N at t = 1.5 s. The same run with the tension held at 5 N
//!   gives the path the tension change must leave alone.
//! * [`plate_line`] (scenario (b)): three PUMA 560s (`three_puma560_plate`) move a plate 0.1 m
//!   along a straight line while turning it 0.2 rad about the vertical (minimum-jerk profiles,
//!   2 s), the internal forces held at zero for the first second and at a set-point (5 N on every
//!   member) afterwards.
//! * [`pandas_posture`] (scenario (c)): two Pandas (`two_panda_box`) move a box 0.1 m up while
//!   their null-space postures swing (joint 1 targets ±0.3 rad at 1 Hz); the same run with fixed
//!   postures gives the object path the posture motion must not disturb (Theorem 4).
//!
//! The measured internal forces come from the simulator's constraint wrenches (what an F/T
//! sensor at each wrist measures) through the virtual linkage's G at the current grasp points,
//! [`VirtualLinkage::internal_forces`]; they are read after the torques of the tick are set, so
//! they belong to the same state as the command.

use nalgebra::{DVector, Matrix3, Vector3, Vector6};
use osc_core::controller::{ControlInput, Controller};
use osc_core::multi_arm::{
    MultiArmReference, MultiArmTracking, RigFile, VirtualLinkage, WrenchDistribution,
};
use osc_core::operational::controllers::ServoGains;
use osc_core::operational::reference::PoseReference;
use osc_core::redundancy::PostureTask;
use osc_core::spatial::Transform;
use osc_sim::Result;
use osc_sim::rig::{RigSimulator, RigSimulatorConfig};

use crate::{minimum_jerk, smooth_start_phase};

/// Servo rate of the scenarios (the simulator's step): 1 kHz.
pub const SERVO_STEP: f64 = 1e-3;

/// Natural frequency of the object's servo (translation and rotation), rad/s.
pub const OBJECT_SERVO_FREQUENCY: f64 = 20.0;

/// One recorded run of a rig scenario (one row per servo tick).
#[derive(Debug, Clone, Default)]
pub struct RigRun {
    /// What the run is.
    pub label: String,
    /// Time (s).
    pub t: Vec<f64>,
    /// Object origin x (world).
    pub position: Vec<Vector3<f64>>,
    /// Reference x_d.
    pub reference: Vec<Vector3<f64>>,
    /// Orientation error |δΦ| (rad) against the reference orientation.
    pub orientation_error: Vec<f64>,
    /// Commanded internal forces (tensions first, then internal moments).
    pub internal_commanded: Vec<Vec<f64>>,
    /// Internal forces measured from the simulator's grasp wrenches.
    pub internal_measured: Vec<Vec<f64>>,
    /// Joint positions (stacked).
    pub q: Vec<Vec<f64>>,
    /// Largest loop-closure error over the run (m or rad).
    pub max_closure_error: f64,
}

impl RigRun {
    /// Largest |x − x_d| (m) over the ticks with t ≥ `from`.
    pub fn max_position_error_after(&self, from: f64) -> f64 {
        self.t
            .iter()
            .zip(self.position.iter().zip(&self.reference))
            .filter(|(t, _)| **t >= from)
            .map(|(_, (x, r))| (x - r).norm())
            .fold(0.0, f64::max)
    }

    /// Largest |t_measured − t_commanded| over all internal components and ticks.
    pub fn max_internal_force_error(&self) -> f64 {
        self.internal_measured
            .iter()
            .zip(&self.internal_commanded)
            .flat_map(|(m, c)| m.iter().zip(c).map(|(a, b)| (a - b).abs()))
            .fold(0.0, f64::max)
    }

    /// Largest distance between this run's object path and `other`'s (same ticks).
    pub fn max_path_difference(&self, other: &RigRun) -> f64 {
        self.position
            .iter()
            .zip(&other.position)
            .map(|(a, b)| (a - b).norm())
            .fold(0.0, f64::max)
    }

    /// Largest |q_i(t) − q_i(0)| of joint `joint` over the run.
    pub fn joint_excursion(&self, joint: usize) -> f64 {
        let q0 = self.q.first().map_or(0.0, |q| q[joint]);
        self.q
            .iter()
            .map(|q| (q[joint] - q0).abs())
            .fold(0.0, f64::max)
    }

    /// The run as CSV: t, x, x_d, |δΦ|, commanded and measured internal forces.
    pub fn to_csv(&self) -> String {
        let k = self.internal_commanded.first().map_or(0, Vec::len);
        let mut out = String::from("t,x,y,z,x_d,y_d,z_d,orientation_error");
        for i in 0..k {
            out.push_str(&format!(",internal_cmd_{i}"));
        }
        for i in 0..k {
            out.push_str(&format!(",internal_meas_{i}"));
        }
        out.push('\n');
        for i in 0..self.t.len() {
            let (x, r) = (self.position[i], self.reference[i]);
            out.push_str(&format!(
                "{},{},{},{},{},{},{},{:e}",
                self.t[i], x.x, x.y, x.z, r.x, r.y, r.z, self.orientation_error[i]
            ));
            for v in self.internal_commanded[i]
                .iter()
                .chain(&self.internal_measured[i])
            {
                out.push_str(&format!(",{v:e}"));
            }
            out.push('\n');
        }
        out
    }
}

/// The reference and internal-force set-point at time t.
struct Sample {
    pose: PoseReference,
    internal: Vec<f64>,
}

/// What changes the controller between ticks (scenario (c)'s posture targets).
type Adjust<'a> = dyn FnMut(f64, &mut MultiArmTracking) -> Result<()> + 'a;

/// Runs `file`'s rig for `duration` s from its nominal configuration under
/// [`MultiArmTracking`], following `reference(t)`.
fn run_rig(
    file: &RigFile,
    label: &str,
    (step, continuous): (f64, bool),
    duration: f64,
    mut reference: impl FnMut(f64, &Transform) -> Result<Sample>,
    adjust: &mut Adjust<'_>,
) -> Result<RigRun> {
    let rig = file.rig.clone();
    let n = rig.dof();
    let config = RigSimulatorConfig {
        step,
        ..RigSimulatorConfig::default()
    };
    let mut sim = RigSimulator::new(rig.clone(), config)?;
    sim.assemble(
        0.0,
        file.nominal_q.as_slice(),
        &vec![0.0; n],
        Some(&file.nominal_object_pose),
        &Vector6::zeros(),
    )?;
    let start = sim.state().object_pose;
    let gains = ServoGains::critically_damped(OBJECT_SERVO_FREQUENCY)?;
    let mut controller =
        MultiArmTracking::new(&rig, gains, gains, WrenchDistribution::VirtualLinkage)?;
    let mut data = rig.create_data();
    let mut linkage = VirtualLinkage::new(rig.arm_count())?;
    let mut tau = vec![0.0; n];
    let mut h = vec![0.0; 6 * rig.arm_count()];
    let mut points = vec![Vector3::zeros(); rig.arm_count()];
    let mut measured = vec![0.0; linkage.internal_dim()];
    let mut run = RigRun {
        label: label.to_string(),
        ..RigRun::default()
    };
    let ticks = (duration / step).round() as usize;
    for _ in 0..=ticks {
        let (t, q, qd) = {
            let s = sim.state();
            (s.t, s.q.clone(), s.qd.clone())
        };
        adjust(t, &mut controller)?;
        let sample = reference(t, &start)?;
        let mut command = MultiArmReference::new(sample.pose, rig.arm_count());
        command.internal_forces.copy_from_slice(&sample.internal);
        controller.torque(
            &rig,
            &mut data,
            &ControlInput::new(q.as_slice(), qd.as_slice()),
            &command,
            &mut tau,
        )?;
        sim.set_command(&tau)?;
        // Grasp wrenches of this state and command → internal forces.
        let object = sim.state().object_pose;
        for (i, w) in sim.grasp_wrenches().iter().enumerate() {
            h[6 * i..6 * i + 6].copy_from_slice(w.as_slice());
            points[i] = sim.grasp_pose(i).translation;
        }
        linkage.update(&points, &object.translation)?;
        linkage.internal_forces(&h, &mut measured)?;
        let rotation_error = orientation_angle(&object.rotation, &sample_orientation(&command));
        run.t.push(t);
        run.position.push(object.translation);
        run.reference.push(command.pose.position);
        run.orientation_error.push(rotation_error);
        run.internal_commanded.push(sample.internal.clone());
        run.internal_measured.push(measured.clone());
        run.q.push(q.as_slice().to_vec());
        run.max_closure_error = run.max_closure_error.max(sim.constraint_position_error());
        if t + 0.5 * step >= duration {
            break;
        }
        if continuous {
            // The control law at every RK4 stage (no zero-order hold inside the step).
            let internal = sample.internal.clone();
            let mut law = |t: f64, q: &[f64], qd: &[f64], out: &mut [f64]| -> Result<()> {
                let sample = reference(t, &start)?;
                let mut command = MultiArmReference::new(sample.pose, internal.len() / 6 + 1);
                command.internal_forces.copy_from_slice(&internal);
                controller.torque(&rig, &mut data, &ControlInput::new(q, qd), &command, out)?;
                Ok(())
            };
            sim.step_with_control(&mut law)?;
        } else {
            sim.step()?;
        }
    }
    Ok(run)
}

fn sample_orientation(command: &MultiArmReference) -> Matrix3<f64> {
    command.pose.orientation
}

/// The rotation angle of R R_dᵀ.
fn orientation_angle(r: &Matrix3<f64>, r_d: &Matrix3<f64>) -> f64 {
    let e = r * r_d.transpose();
    let s = 0.5
        * Vector3::new(
            e[(2, 1)] - e[(1, 2)],
            e[(0, 2)] - e[(2, 0)],
            e[(1, 0)] - e[(0, 1)],
        );
    s.norm().atan2(0.5 * (e.trace() - 1.0))
}

fn no_adjustment(_: f64, _: &mut MultiArmTracking) -> Result<()> {
    Ok(())
}

fn bundled(name: &str) -> Result<RigFile> {
    osc_sim::models::rig(name)
}

/// Scenario (a), two PUMAs and a box: the circle run with the tension step and the one with the
/// tension held (module docs), and the circle's radius and period.
#[derive(Debug, Clone)]
pub struct BoxCircle {
    /// Tension 5 N, then 15 N from t = 1.5 s.
    pub with_tension_step: RigRun,
    /// Tension 5 N throughout.
    pub with_constant_tension: RigRun,
}

/// Radius (m) and period (s) of scenario (a)'s circle.
pub const BOX_CIRCLE: (f64, f64) = (0.15, 3.0);

/// Scenario (a) (module docs) at the servo rate of [`SERVO_STEP`].
pub fn box_circle() -> Result<BoxCircle> {
    box_circle_with_step(SERVO_STEP, false)
}

/// Scenario (a) with servo period (and simulator step) `step`; with `continuous`, the control
/// law is evaluated at every RK4 stage ([`RigSimulator::step_with_control`]: continuous-time
/// control, no zero-order hold of the torques inside a step).
pub fn box_circle_with_step(step: f64, continuous: bool) -> Result<BoxCircle> {
    let file = bundled("two_puma560_box")?;
    let (radius, period) = BOX_CIRCLE;
    let omega = 2.0 * std::f64::consts::PI / period;
    let circle = |step: bool| {
        move |t: f64, start: &Transform| -> Result<Sample> {
            // Start at rest at the box's position: centre one radius along −x.
            let (phi, phid, phidd) = smooth_start_phase(t, omega, 0.25);
            let (s, c) = phi.sin_cos();
            let centre = start.translation - Vector3::new(radius, 0.0, 0.0);
            let position = centre + radius * Vector3::new(c, s, 0.0);
            let velocity = radius * phid * Vector3::new(-s, c, 0.0);
            let acceleration = radius * phidd * Vector3::new(-s, c, 0.0)
                - radius * phid * phid * Vector3::new(c, s, 0.0);
            let pose = PoseReference::new(
                position,
                velocity,
                acceleration,
                start.rotation,
                Vector3::zeros(),
                Vector3::zeros(),
            )?;
            let mut internal = vec![0.0; 6];
            internal[0] = if step && t >= 1.5 { 15.0 } else { 5.0 };
            Ok(Sample { pose, internal })
        }
    };
    let with_tension_step = run_rig(
        &file,
        "tension 5 N → 15 N at 1.5 s",
        (step, continuous),
        period,
        circle(true),
        &mut no_adjustment,
    )?;
    let with_constant_tension = run_rig(
        &file,
        "tension 5 N",
        (step, continuous),
        period,
        circle(false),
        &mut no_adjustment,
    )?;
    Ok(BoxCircle {
        with_tension_step,
        with_constant_tension,
    })
}

/// Scenario (b) (module docs): the line-and-turn run of three PUMAs and a plate.
pub fn plate_line() -> Result<RigRun> {
    let file = bundled("three_puma560_plate")?;
    let duration = 2.0;
    // Within the rig's dexterous range: larger horizontal moves bring an arm's wrist near its
    // lock (the torques grow past 1e6 N·m at 0.2 m / 0.3 rad).
    let travel = Vector3::new(0.1, 0.0, 0.0);
    let turn = 0.2;
    run_rig(
        &file,
        "line 0.1 m + turn 0.2 rad, internal 0 then 5 N",
        (SERVO_STEP, false),
        duration,
        |t, start| {
            let (s, sd, sdd) = minimum_jerk(t, 0.0, duration);
            let angle = turn * s;
            let rz = Transform::rotation_about(&Vector3::z(), angle);
            let pose = PoseReference::new(
                start.translation + travel * s,
                travel * sd,
                travel * sdd,
                rz * start.rotation,
                Vector3::z() * (turn * sd),
                Vector3::z() * (turn * sdd),
            )?;
            let mut internal = vec![0.0; 12];
            if t >= 1.0 {
                internal[..3].fill(5.0); // the three members (tensions)
            }
            Ok(Sample { pose, internal })
        },
        &mut no_adjustment,
    )
}

/// Scenario (c): two Pandas lift a box while their postures swing, and the same lift with
/// fixed postures.
#[derive(Debug, Clone)]
pub struct PandasPosture {
    /// Null-space posture targets moving (joint 1 of each arm ±0.3 rad at 1 Hz).
    pub moving_postures: RigRun,
    /// Posture targets fixed at the start configuration.
    pub fixed_postures: RigRun,
}

/// Scenario (c) (module docs) at the servo rate of [`SERVO_STEP`].
pub fn pandas_posture() -> Result<PandasPosture> {
    pandas_posture_with(SERVO_STEP, false)
}

/// Scenario (c) at the servo period `step` (both runs); with `continuous`, the control law at
/// every RK4 stage in both runs (see [`box_circle_with_step`]).
pub fn pandas_posture_with(step: f64, continuous: bool) -> Result<PandasPosture> {
    let file = bundled("two_panda_box")?;
    let duration = 2.0;
    let lift = Vector3::new(0.0, 0.0, 0.1);
    let reference = |t: f64, start: &Transform| -> Result<Sample> {
        let (s, sd, sdd) = minimum_jerk(t, 0.0, duration);
        let pose = PoseReference::new(
            start.translation + lift * s,
            lift * sd,
            lift * sdd,
            start.rotation,
            Vector3::zeros(),
            Vector3::zeros(),
        )?;
        Ok(Sample {
            pose,
            internal: vec![0.0; 6],
        })
    };
    let nominal: Vec<DVector<f64>> = (0..file.rig.arm_count())
        .map(|i| {
            let r = file.rig.joint_range(i);
            DVector::from_column_slice(&file.nominal_q.as_slice()[r])
        })
        .collect();
    let posture_at = |t: f64, swing: bool, controller: &mut MultiArmTracking| -> Result<()> {
        for (i, q0) in nominal.iter().enumerate() {
            let mut target = q0.clone();
            if swing {
                target[0] += 0.3 * (2.0 * std::f64::consts::PI * t).sin();
            }
            let task = PostureTask::uniform(target.as_slice(), 25.0, 10.0)?;
            controller.set_posture(i, Some(task))?;
        }
        Ok(())
    };
    let moving_postures = run_rig(
        &file,
        "postures swinging",
        (step, continuous),
        duration,
        reference,
        &mut |t, c| posture_at(t, true, c),
    )?;
    let fixed_postures = run_rig(
        &file,
        "postures fixed",
        (step, continuous),
        duration,
        reference,
        &mut |t, c| posture_at(t, false, c),
    )?;
    Ok(PandasPosture {
        moving_postures,
        fixed_postures,
    })
}
