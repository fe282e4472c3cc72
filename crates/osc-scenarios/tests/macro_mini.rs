//! Dextrous dynamic coordination (§7.3) in closed loop on the PUMA 560 on a 2-axis gantry
//! (osc-sim with the controller's own model as the plant, i.e. perfect estimates), and the
//! qualitative claims of §7.3 on the three-strategy scenario, with numeric margins.

use nalgebra::Vector3;
use osc_core::ControlInput;
use osc_core::dynamics::forward_dynamics;
use osc_core::macro_mini::DextrousCoordination;
use osc_core::operational::controllers::{DynamicDecoupling, ServoGains, TrajectoryTracking};
use osc_core::operational::reference::PoseReference;
use osc_core::operational::{Task, TaskSelection};
use osc_core::redundancy::JointLimitPotential;
use osc_core::{Controller, Model};
use osc_scenarios::macro_mini::{self, MacroMiniConfig, Strategy};
use osc_scenarios::{ScenarioReport, pose_at, smooth_start_phase};
use osc_sim::actuation::Actuation;
use osc_sim::integrator::{IntegratorWorkspace, SecondOrderDynamics};
use osc_sim::{ControlLoop, Integrator, Recorder, Simulator, SimulatorConfig};

const SPLIT: usize = 2;

fn rig() -> Model {
    osc_sim::models::puma560_gantry().unwrap()
}

/// The mini's working range of the scenario (mid-range (0, 0, 0, 0.52, 0, 0)).
fn working_range() -> ([f64; 6], [f64; 6]) {
    let c = MacroMiniConfig::default();
    (c.working_lower, c.working_upper)
}

fn decoupling(model: &Model) -> DynamicDecoupling {
    DynamicDecoupling::new(
        model,
        Task::new(model, "flange", TaskSelection::Position).unwrap(),
    )
    .unwrap()
}

fn gains() -> ServoGains {
    ServoGains::critically_damped(6.0).unwrap()
}

/// The small horizontal circle (r = 0.04 m, 1 Hz, smooth start) about the start x0.
fn circle(x0: Vector3<f64>, r0: nalgebra::Matrix3<f64>, t: f64) -> PoseReference {
    let (phi, phid, phidd) = smooth_start_phase(t, 2.0 * std::f64::consts::PI, 0.2);
    let r = 0.04;
    let (s, c) = phi.sin_cos();
    PoseReference::new(
        x0 + r * Vector3::new(c - 1.0, s, 0.0),
        r * phid * Vector3::new(-s, c, 0.0),
        r * phidd * Vector3::new(-s, c, 0.0) - r * phid * phid * Vector3::new(c, s, 0.0),
        r0,
        Vector3::zeros(),
        Vector3::zeros(),
    )
    .unwrap()
}

/// The closed loop in continuous time: the plant q̈ = ABA(q, q̇, Γ) with Γ from the controller
/// at every stage of osc-sim's RK4 (no zero-order hold, which would add an O(h) error that
/// depends on the joint motion), the reference at the stage's time.
struct ClosedLoop<'a, C> {
    model: &'a Model,
    plant: osc_core::Data,
    workspace: osc_core::Data,
    controller: C,
    x0: Vector3<f64>,
    r0: nalgebra::Matrix3<f64>,
    t: f64,
    h: f64,
    stage: usize,
    tau: Vec<f64>,
}

impl<C> SecondOrderDynamics for ClosedLoop<'_, C>
where
    C: Controller<System = Model, Reference = PoseReference>,
{
    fn dof(&self) -> usize {
        self.model.dof()
    }

    fn acceleration(&mut self, q: &[f64], qd: &[f64], qdd: &mut [f64]) -> osc_sim::Result<()> {
        // RK4 evaluates f at t, t + h/2, t + h/2, t + h.
        let t = self.t + [0.0, 0.5, 0.5, 1.0][self.stage % 4] * self.h;
        self.stage += 1;
        let reference = circle(self.x0, self.r0, t);
        self.controller.torque(
            self.model,
            &mut self.workspace,
            &ControlInput::new(q, qd),
            &reference,
            &mut self.tau,
        )?;
        qdd.copy_from_slice(
            forward_dynamics(self.model, &mut self.plant, q, qd, &self.tau)?.as_slice(),
        );
        Ok(())
    }
}

/// (flange positions, joint positions) every step of the continuous-time closed loop of
/// `controller` from rest at `q0`, for `duration` s at RK4 step `h`.
fn run_continuous<C>(
    controller: C,
    model: &Model,
    q0: &[f64],
    duration: f64,
    h: f64,
) -> (Vec<Vector3<f64>>, Vec<Vec<f64>>)
where
    C: Controller<System = Model, Reference = PoseReference>,
{
    let frame = model.frame_id("flange").unwrap();
    let (x0, r0) = pose_at(model, frame, q0).unwrap();
    let mut system = ClosedLoop {
        model,
        plant: model.create_data(),
        workspace: model.create_data(),
        controller,
        x0,
        r0,
        t: 0.0,
        h,
        stage: 0,
        tau: vec![0.0; model.dof()],
    };
    let mut integrator = IntegratorWorkspace::new(model.dof());
    let (mut q, mut qd) = (q0.to_vec(), vec![0.0; q0.len()]);
    let steps = (duration / h).round() as usize;
    let (mut xs, mut qs) = (Vec::with_capacity(steps + 1), Vec::with_capacity(steps + 1));
    for k in 0..=steps {
        xs.push(pose_at(model, frame, &q).unwrap().0);
        qs.push(q.clone());
        if k == steps {
            break;
        }
        system.t = k as f64 * h;
        system.stage = 0;
        integrator
            .step(Integrator::Rk4, &mut system, &mut q, &mut qd, h)
            .unwrap();
    }
    (xs, qs)
}

/// With perfect estimates the null-space torque changes nothing at the end effector (eq. 5.5):
/// the flange follows the same path with the plain whole-system tracking controller (no
/// null-space torque at all) and with the coordination (mid-range attraction, limit avoidance,
/// dissipation, Nᵀ g), while the joints move very differently. Continuous-time control on the
/// same model (the controller at every RK4 stage of osc-sim's integrator, h = 1 ms, 2 s, a
/// 4 cm circle); the motion stays inside every joint limit. Measured: the paths agree to
/// 7.9e-13 m while the joint paths differ by 0.74 rad. (With osc-sim's zero-order-held servo at
/// 0.1 ms they differ by 3e-6 m: the O(h) hold error depends on the joint motion.)
#[test]
fn the_end_effector_path_does_not_depend_on_the_null_space_torque() {
    let model = rig();
    let (lo, hi) = working_range();
    // Start away from the mid-range so that Γ_nd works during the whole run.
    let q0 = [0.0, 0.0, 0.3, -0.25, 0.3, 0.2, 0.3, 0.4];
    let plain = TrajectoryTracking::new(decoupling(&model), gains(), ServoGains::zero());
    let coordinated = DextrousCoordination::new(
        &model,
        decoupling(&model),
        SPLIT,
        gains(),
        ServoGains::zero(),
    )
    .unwrap()
    .with_working_range(&lo, &hi)
    .unwrap()
    .with_mid_range_gain(160.0)
    .unwrap()
    .with_joint_limit_avoidance(JointLimitPotential::new(&model, 0.15, 200.0).unwrap())
    .unwrap()
    .with_dissipation(4.0)
    .unwrap();
    let (duration, h) = (2.0, 1e-3);
    let (xa, qa) = run_continuous(plain, &model, &q0, duration, h);
    let (xb, qb) = run_continuous(coordinated, &model, &q0, duration, h);
    let worst = xa
        .iter()
        .zip(&xb)
        .map(|(a, b)| (a - b).amax())
        .fold(0.0, f64::max);
    let mut joint_difference: f64 = 0.0;
    for (a, b) in qa.iter().zip(&qb) {
        for (i, (u, v)) in a.iter().zip(b).enumerate() {
            joint_difference = joint_difference.max((u - v).abs());
            let limits = model.joints()[i].limits;
            for w in [u, v] {
                assert!(
                    *w > limits.lower && *w < limits.upper,
                    "joint {i} left its limits: {w}"
                );
            }
        }
    }
    // The end effector really moved (the circle), and so did the internal motion.
    let span = xa.iter().map(|x| x.x).fold(f64::MIN, f64::max)
        - xa.iter().map(|x| x.x).fold(f64::MAX, f64::min);
    println!(
        "max |x_plain − x_coordinated| = {worst:e} m; joint paths differ by up to {joint_difference:.3} rad; x span {span:.3} m"
    );
    assert!(span > 0.05, "x span {span}");
    assert!(
        joint_difference > 0.1,
        "the null-space torque did nothing: {joint_difference}"
    );
    assert!(worst < 1e-9, "end-effector paths differ by {worst:e} m");
}

fn column(r: &Recorder, name: &str) -> Vec<f64> {
    r.column(name).unwrap()
}

/// The mini returns to mid-range with the dissipation −k_vq A q̇ (§5.1.3), and without it
/// oscillates about mid-range (the operational damping −k_v Λ ẋ does not see internal
/// motions). The goal is the flange at the mid-range posture with the gantry at 0; the run
/// starts at the mid-range posture with the gantry displaced by (0.15, −0.1) m, so the task
/// moves the flange back (mostly with the mini) and the potential then brings the gantry under
/// it. Measured: with k_vq = 4 s⁻¹ the mini (0.19 rad off at most) is within 2.3e-10 rad of
/// mid-range after 12 s; with k_vq = 0 it still swings by 0.28 rad over the last 2 s, crossing
/// mid-range again and again.
#[test]
fn the_mini_converges_to_mid_range_only_with_the_dissipation() {
    let model = rig();
    let (lo, hi) = working_range();
    let mid: Vec<f64> = lo.iter().zip(&hi).map(|(a, b)| 0.5 * (a + b)).collect();
    let mut q_goal = vec![0.0, 0.0];
    q_goal.extend(&mid);
    let frame = model.frame_id("flange").unwrap();
    let (x_goal, r_goal) = pose_at(&model, frame, &q_goal).unwrap();
    let mut q0 = q_goal.clone();
    q0[0] = 0.15;
    q0[1] = -0.1;
    let hold = PoseReference::stationary(x_goal, r_goal).unwrap();
    let deviation = |k_vq: f64| -> (Vec<f64>, Vec<f64>, f64) {
        let c = DextrousCoordination::new(
            &model,
            decoupling(&model),
            SPLIT,
            gains(),
            ServoGains::zero(),
        )
        .unwrap()
        .with_working_range(&lo, &hi)
        .unwrap()
        .with_mid_range_gain(160.0)
        .unwrap()
        .with_dissipation(k_vq)
        .unwrap();
        let config = SimulatorConfig {
            step: 1e-3,
            integrator: Integrator::Rk4,
            servo_period: Some(1e-3),
            refresh_period: None,
            progress: osc_sim::progress::ProgressMode::Off,
        };
        let mut sim = Simulator::new(model.clone(), config).unwrap();
        sim.set_actuation(Actuation::ideal(&model)).unwrap();
        sim.set_state(0.0, &q0, &[0.0; 8]).unwrap();
        let mut control = ControlLoop::fixed(c, model.clone(), hold);
        let mut rec = Recorder::new(8).with_frame(frame).unwrap();
        sim.run(12.0, &mut control, Some(&mut rec)).unwrap();
        let t = column(&rec, "t");
        // max_i |q_i − q_mid,i| over the mini joints, and the signed deviation of j2.
        let mut norm = vec![0.0; t.len()];
        let mut signed = vec![0.0; t.len()];
        for i in SPLIT..8 {
            let q = column(&rec, &format!("q{i}"));
            for k in 0..t.len() {
                norm[k] = f64::max(norm[k], (q[k] - mid[i - SPLIT]).abs());
                if i == 3 {
                    signed[k] = q[k] - mid[i - SPLIT];
                }
            }
        }
        let last = t.len() - 1;
        let error = ["x", "y", "z"]
            .iter()
            .zip(x_goal.iter())
            .map(|(axis, x)| (column(&rec, axis)[last] - x).abs())
            .fold(0.0, f64::max);
        (norm, signed, error)
    };
    let (damped, _, error_damped) = deviation(4.0);
    let (undamped, signed, _) = deviation(0.0);
    let last = damped.len() - 1;
    let peak = |v: &[f64], from: usize| v[from..].iter().cloned().fold(0.0, f64::max);
    let tail = last - 2000; // the last 2 s
    let early = peak(&damped, 0);
    println!(
        "damped: max |q_m − q_mid| {early:.3} rad during the run, {:.2e} rad at 12 s; undamped: \
         {:.3} rad over the last 2 s; final end-effector error (damped) {error_damped:.1e} m",
        damped[last],
        peak(&undamped, tail)
    );
    assert!(early > 0.05, "the mini did move: {early}");
    assert!(
        damped[last] < 1e-3 * early.max(1.0),
        "damped: {}",
        damped[last]
    );
    assert!(error_damped < 1e-6, "{error_damped}");
    // Undamped: still far from mid-range at the end, and oscillating (j2's deviation changes
    // sign several times).
    assert!(
        peak(&undamped, tail) > 0.2 * early,
        "undamped: {}",
        peak(&undamped, tail)
    );
    let crossings = signed.windows(2).filter(|w| w[0] * w[1] < 0.0).count();
    assert!(crossings >= 4, "j2 crossed mid-range {crossings} times");
}

/// The three strategies of §7.3 on fast motions (default config). Measured: rise time 0.336 s
/// (macro alone) vs 0.176 s (both whole-system strategies); circle peak error 71 mm vs 0.11 mm;
/// the mini ends at 2.29 of its working range without the potential and at 0.00 with it, the
/// gantry having followed the end effector 0.40 m.
#[test]
fn dextrous_coordination_is_as_fast_as_the_mini_and_keeps_it_in_range() {
    let r = macro_mini::run(&MacroMiniConfig::default()).unwrap();
    println!("{}", r.summary());
    let macro_alone = r.metrics(Strategy::MacroAlone);
    let whole = r.metrics(Strategy::WholeSystem);
    let dextrous = r.metrics(Strategy::Dextrous);
    let rise = |m: &macro_mini::StrategyMetrics| m.rise_time.expect("the step reaches 90 %");
    // The gantry alone is slow (force-limited), the two whole-system strategies fast, and
    // about equally fast.
    assert!(rise(macro_alone) > 1.5 * rise(dextrous), "{}", r.summary());
    assert!(
        (rise(whole) - rise(dextrous)).abs() < 0.2 * rise(whole),
        "{}",
        r.summary()
    );
    assert!(
        macro_alone.circle_peak_error > 3.0 * dextrous.circle_peak_error,
        "{}",
        r.summary()
    );
    // Without the potential the mini leaves its working range and stays out of it; with it,
    // it comes back (and the gantry followed the end effector).
    assert!(whole.final_mini_excursion > 1.0, "{}", r.summary());
    assert!(dextrous.final_mini_excursion < 0.2, "{}", r.summary());
    assert!(
        dextrous.mini_excursion < whole.mini_excursion,
        "{}",
        r.summary()
    );
    assert!(dextrous.macro_travel > 0.8 * 0.3605, "{}", r.summary());
    // The macro alone holds the mini near mid-range (the saturated gantry disturbs its PD).
    assert!(macro_alone.mini_excursion < 0.3, "{}", r.summary());
    for m in &r.strategies {
        assert!(m.step_final_error < 5e-3, "{}", r.summary());
    }
}
