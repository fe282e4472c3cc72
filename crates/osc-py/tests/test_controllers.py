"""Controllers: every torque against the closed-loop law it implements, checked through the
robot's forward dynamics (ABA) and numpy compositions; closed-loop runs with RK4."""

import numpy as np
import pytest

import osc

PANDA_Q = np.array([0.1, -0.6, 0.2, -2.1, 0.3, 1.7, 0.5])
PANDA_QD = np.array([0.2, -0.1, 0.3, 0.15, -0.2, 0.1, 0.25])


@pytest.fixture(scope="module")
def panda():
    return osc.models.panda()


def task_acceleration(m, q, qd, tau, frame, task="pose"):
    """ẍ = J q̈ + J̇ q̇ with q̈ from the articulated-body algorithm."""
    qdd = m.forward_dynamics(q, qd, tau)
    return m.jacobian(q, frame, task=task) @ qdd + m.jacobian_dot_qdot(q, qd, frame, task=task)


def rk4_step(m, q, qd, tau, dt):
    def f(q, qd):
        return qd, m.forward_dynamics(q, qd, tau)

    k1 = f(q, qd)
    k2 = f(q + 0.5 * dt * k1[0], qd + 0.5 * dt * k1[1])
    k3 = f(q + 0.5 * dt * k2[0], qd + 0.5 * dt * k2[1])
    k4 = f(q + dt * k3[0], qd + dt * k3[1])
    q = q + dt / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
    qd = qd + dt / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
    return q, qd


# ----------------------------------------------------------------------- decoupling


def test_decoupling_gives_unit_mass_task(panda):
    """With exact estimates, ẍ = F* (eq. 4.27) whatever the null-space torque."""
    c = osc.DynamicDecoupling(panda, "flange", singularity_threshold=None)
    f_star = np.array([0.5, -1.0, 2.0, 0.3, -0.2, 0.1])
    tau = c.torque(PANDA_Q, PANDA_QD, f_star)
    np.testing.assert_allclose(task_acceleration(panda, PANDA_Q, PANDA_QD, tau, "flange"), f_star, atol=1e-8)
    tau0 = c.torque(PANDA_Q, PANDA_QD, f_star, null_space_torque=np.linspace(-3, 3, 7))
    assert np.abs(tau0 - tau).max() > 0.1
    np.testing.assert_allclose(task_acceleration(panda, PANDA_Q, PANDA_QD, tau0, "flange"), f_star, atol=1e-8)
    tau1 = c.torque(PANDA_Q, PANDA_QD, f_star, null_space_acceleration=np.ones(7))
    np.testing.assert_allclose(task_acceleration(panda, PANDA_Q, PANDA_QD, tau1, "flange"), f_star, atol=1e-8)
    with pytest.raises(osc.OscError, match="not both"):
        c.torque(PANDA_Q, PANDA_QD, f_star, null_space_torque=np.ones(7), null_space_acceleration=np.ones(7))


def test_decoupling_force_matches_numpy(panda):
    """F = ΛF* + μ + p, Γ = JᵀF, from the model's own operational quantities."""
    c = osc.DynamicDecoupling(panda, "hand_tcp", task="position")
    f_star = np.array([1.0, 2.0, -1.0])
    tau = c.torque(PANDA_Q, PANDA_QD, f_star)
    d = panda.operational_dynamics(PANDA_Q, PANDA_QD, "hand_tcp", task="position")
    f = d["task_inertia"] @ f_star + d["coriolis_centrifugal_force"] + d["gravity_force"]
    np.testing.assert_allclose(c.force, f, atol=1e-10)
    np.testing.assert_allclose(tau, d["jacobian"].T @ f, atol=1e-10)
    np.testing.assert_allclose(c.task_inertia, d["task_inertia"], atol=1e-12)
    assert c.dof == 7 and c.dim == 3
    np.testing.assert_allclose(c.state["position"], panda.frame_position(PANDA_Q, "hand_tcp"), atol=1e-15)
    # switches
    no_mu = osc.DynamicDecoupling(panda, "hand_tcp", task="position", coriolis_compensation=False)
    np.testing.assert_allclose(no_mu.torque(PANDA_Q, PANDA_QD, f_star), d["jacobian"].T @ (f - d["coriolis_centrifugal_force"]), atol=1e-10)
    no_p = osc.DynamicDecoupling(panda, "hand_tcp", task="position", gravity_compensation=False)
    np.testing.assert_allclose(no_p.torque(PANDA_Q, PANDA_QD, f_star), d["jacobian"].T @ (f - d["gravity_force"]), atol=1e-10)
    # an added operational force
    extra = np.array([0.0, 0.0, 5.0])
    np.testing.assert_allclose(c.torque(PANDA_Q, PANDA_QD, f_star, force=extra), d["jacobian"].T @ (f + extra), atol=1e-10)


def test_decoupling_with_estimate_model(panda):
    """Λ̂, μ̂, p̂ come from the estimate model, the Jacobian from the robot."""
    est = panda.with_scaled_inertias(1.2)
    c = osc.DynamicDecoupling(panda, "flange", estimate=est)
    f_star = np.array([0.5, -1.0, 2.0, 0.3, -0.2, 0.1])
    d = est.operational_dynamics(PANDA_Q, PANDA_QD, "flange")
    f = d["task_inertia"] @ f_star + d["coriolis_centrifugal_force"] + d["gravity_force"]
    np.testing.assert_allclose(c.torque(PANDA_Q, PANDA_QD, f_star), panda.jacobian(PANDA_Q, "flange").T @ f, atol=1e-9)
    with pytest.raises(osc.OscError, match="estimate"):
        osc.DynamicDecoupling(panda, "flange", estimate=osc.models.ur5())


def test_posture_does_not_disturb_task(panda):
    c = osc.DynamicDecoupling(panda, "flange", singularity_threshold=None)
    f_star = np.array([0.2, 0.1, -0.3, 0.0, 0.1, 0.0])
    plain = c.torque(PANDA_Q, PANDA_QD, f_star)
    c.set_posture(np.zeros(7), 25.0, 10.0, joint_limit_margin=0.2, joint_limit_stiffness=50.0)
    with_posture = c.torque(PANDA_Q, PANDA_QD, f_star)
    assert np.abs(with_posture - plain).max() > 0.1
    np.testing.assert_allclose(task_acceleration(panda, PANDA_Q, PANDA_QD, with_posture, "flange"), f_star, atol=1e-8)
    # the posture torque is Nᵀ Â q̈0 with q̈0 = −K(q − q0) − k_vq q̇ (− ∇V_limits, zero here:
    # PANDA_Q is inside the margins)
    qdd0 = -25.0 * PANDA_Q - 10.0 * PANDA_QD
    n_t = panda.null_space_projector(PANDA_Q, "flange", singularity_threshold=None)
    np.testing.assert_allclose(with_posture - plain, n_t @ panda.mass_matrix(PANDA_Q) @ qdd0, atol=1e-8)
    c.clear_posture()
    np.testing.assert_allclose(c.torque(PANDA_Q, PANDA_QD, f_star), plain, atol=1e-12)


# ------------------------------------------------------------------------- passive


def test_passive_controller_law(panda):
    kp, kv, kpr, kvr = 80.0, 15.0, 30.0, 4.0
    c = osc.PassiveController(panda, "flange", kp, kv, kp_rot=kpr, kv_rot=kvr)
    t = panda.frame_pose(PANDA_Q, "flange")
    goal_p = t[:3, 3] + [0.05, -0.02, 0.03]
    goal_r = osc.axis_angle_to_rotation([0, 0, 1], 0.2) @ t[:3, :3]
    tau = c.torque(PANDA_Q, PANDA_QD, goal_p, goal_r)
    j = panda.jacobian(PANDA_Q, "flange")
    v = j @ PANDA_QD
    dphi = osc.orientation_error(t[:3, :3], goal_r)
    f = np.r_[-kp * (t[:3, 3] - goal_p) - kv * v[:3], -kpr * dphi - kvr * v[3:]]
    np.testing.assert_allclose(c.force, f, atol=1e-12)
    np.testing.assert_allclose(tau, j.T @ f + panda.gravity_torques(PANDA_Q), atol=1e-10)
    # position task, no gravity compensation, estimate-free
    p = osc.PassiveController(panda, "flange", kp, kv, task="position", gravity_compensation=False)
    np.testing.assert_allclose(p.torque(PANDA_Q, PANDA_QD, goal_p), j[:3].T @ f[:3], atol=1e-12)
    # ĝ of an estimate model
    est = panda.with_scaled_inertias(0.9)
    e = osc.PassiveController(panda, "flange", kp, kv, task="position", estimate=est)
    np.testing.assert_allclose(e.torque(PANDA_Q, PANDA_QD, goal_p), j[:3].T @ f[:3] + est.gravity_torques(PANDA_Q), atol=1e-10)
    with pytest.raises(osc.OscError, match="orientation"):
        c.torque(PANDA_Q, PANDA_QD, goal_p)  # a pose task needs a goal orientation


def test_passive_controller_converges():
    """Closed loop (RK4, 1 ms) on the planar 3R arm with the non-redundant task (x, y, θz) of
    the tip: the passive controller brings the tip to the goal pose (eq. 4.19-4.20)."""
    m = osc.models.planar_3r()
    s = np.array([[1.0, 0, 0, 0, 0, 0], [0, 1.0, 0, 0, 0, 0], [0, 0, 0, 0, 0, 1.0]])
    c = osc.PassiveController(m, "ee", 60.0, 30.0, kp_rot=20.0, kv_rot=15.0, task=s)
    q, qd = np.array([0.3, 0.8, 0.6]), np.zeros(3)
    goal = m.frame_pose(np.array([0.6, 0.5, 0.4]), "ee")
    for _ in range(6000):
        q, qd = rk4_step(m, q, qd, c.torque(q, qd, goal[:3, 3], goal[:3, :3]), 1e-3)
    np.testing.assert_allclose(m.frame_pose(q, "ee"), goal, atol=1e-4)
    np.testing.assert_allclose(q, [0.6, 0.5, 0.4], atol=1e-3)


# ------------------------------------------------------------------ goal position


def test_goal_position_law(panda):
    kp, kv, vmax, kpr, kvr, wmax = 100.0, 20.0, 0.2, 50.0, 10.0, 0.5
    c = osc.GoalPositionController(panda, "flange", kp, kv, v_max=vmax, kp_rot=kpr, kv_rot=kvr, omega_max=wmax, singularity_threshold=None)
    t = panda.frame_pose(PANDA_Q, "flange")
    goal_p = t[:3, 3] + [0.3, 0.1, -0.2]
    goal_r = osc.axis_angle_to_rotation([1, 0, 0], 0.6) @ t[:3, :3]
    tau = c.torque(PANDA_Q, PANDA_QD, goal_p, goal_r)
    v = panda.frame_velocity(PANDA_Q, PANDA_QD, "flange")
    xd = kp / kv * (goal_p - t[:3, 3])
    nu = min(1.0, vmax / np.linalg.norm(xd))
    wd = -kpr / kvr * osc.orientation_error(t[:3, :3], goal_r)
    nur = min(1.0, wmax / np.linalg.norm(wd))
    np.testing.assert_allclose(c.commanded_velocity, nu * xd, atol=1e-12)
    assert np.linalg.norm(c.commanded_velocity) == pytest.approx(vmax)
    np.testing.assert_allclose(c.commanded_angular_velocity, nur * wd, atol=1e-12)
    f_star = np.r_[-kv * (v[:3] - nu * xd), -kvr * (v[3:] - nur * wd)]
    np.testing.assert_allclose(task_acceleration(panda, PANDA_Q, PANDA_QD, tau, "flange"), f_star, atol=1e-8)
    assert c.v_max == vmax and c.omega_max == wmax
    assert osc.GoalPositionController(panda, "flange", kp, kv).v_max == np.inf


def test_goal_position_straight_line_at_vmax():
    """PUMA 560, decoupled goal-position control (§4.3.3) of the full pose: from rest, the
    flange moves on the straight line to the goal, at most at V_max, and stops there
    (RK4 at 1 kHz, 2 s; the goal is the pose of a nearby configuration, 0.139 m away)."""
    m = osc.models.puma560()
    q0 = np.array([0.2, -0.9, 1.3, 0.1, 0.7, 0.0])
    q, qd = q0.copy(), np.zeros(6)
    start = m.frame_position(q0, "flange")
    goal = m.frame_pose(q0 + np.array([0.3, 0.2, -0.3, 0.2, -0.2, 0.3]), "flange")
    vmax = 0.25
    c = osc.GoalPositionController(m, "flange", 200.0, 40.0, v_max=vmax, omega_max=1.0)
    direction = (goal[:3, 3] - start) / np.linalg.norm(goal[:3, 3] - start)
    max_off_line, max_speed = 0.0, 0.0
    for _ in range(2000):
        q, qd = rk4_step(m, q, qd, c.torque(q, qd, goal[:3, 3], goal[:3, :3]), 1e-3)
        x = m.frame_position(q, "flange") - start
        max_off_line = max(max_off_line, np.linalg.norm(x - (x @ direction) * direction))
        max_speed = max(max_speed, np.linalg.norm(m.frame_velocity(q, qd, "flange")[:3]))
    np.testing.assert_allclose(m.frame_pose(q, "flange"), goal, atol=1e-4)
    # off the line and above V_max only by the 1 ms zero-order hold of the torque
    assert max_off_line < 1e-5
    assert vmax * 0.99 < max_speed <= vmax * (1 + 1e-4)


# --------------------------------------------------------------- trajectory tracking


def test_trajectory_tracking_law(panda):
    kp, kv, kpr, kvr = 100.0, 20.0, 60.0, 12.0
    c = osc.TrajectoryTracking(panda, "flange", kp, kv, kp_rot=kpr, kv_rot=kvr, singularity_threshold=None)
    t = panda.frame_pose(PANDA_Q, "flange")
    xd, vd, ad = t[:3, 3] + [0.01, 0.02, -0.01], np.array([0.1, 0, 0.05]), np.array([0.3, -0.2, 0.1])
    rd = osc.axis_angle_to_rotation([0, 1, 0], 0.1) @ t[:3, :3]
    wd, wdd = np.array([0.1, 0.2, 0.0]), np.array([0.0, 0.1, -0.3])
    tau = c.torque(PANDA_Q, PANDA_QD, xd, vd, ad, rd, wd, wdd)
    v = panda.frame_velocity(PANDA_Q, PANDA_QD, "flange")
    dphi = osc.orientation_error(t[:3, :3], rd)
    f_star = np.r_[ad - kp * (t[:3, 3] - xd) - kv * (v[:3] - vd), wdd - kpr * dphi - kvr * (v[3:] - wd)]
    np.testing.assert_allclose(c.acceleration_command, f_star, atol=1e-12)
    np.testing.assert_allclose(c.position_error, t[:3, 3] - xd, atol=1e-15)
    np.testing.assert_allclose(c.orientation_error, dphi, atol=1e-15)
    np.testing.assert_allclose(task_acceleration(panda, PANDA_Q, PANDA_QD, tau, "flange"), f_star, atol=1e-8)


def test_trajectory_tracking_circle_closed_loop():
    """UR5 tool0 tracking a 5 cm circle at 1 rad/s with its orientation held (RK4 1 kHz, 2 s):
    from a 1 cm initial offset the error decays as ë + k_v ė + k_p e = 0 (k_p = 400, k_v = 40:
    both poles at −20 s⁻¹, so e(t) = e0 (1 + 20 t) e^(−20 t))."""
    m = osc.models.ur5()
    q, qd = np.array([0.3, -1.2, 1.5, -1.6, -1.5, 0.2]), np.zeros(6)
    start = m.frame_pose(q, "tool0")
    center = start[:3, 3] + [0.01, 0.0, 0.0]
    c = osc.TrajectoryTracking(m, "tool0", 400.0, 40.0, singularity_threshold=None)
    r, w = 0.05, 1.0
    err = []
    for k in range(2000):
        t = k * 1e-3
        xd = center + r * np.array([np.cos(w * t) - 1, np.sin(w * t), 0])
        vd = r * w * np.array([-np.sin(w * t), np.cos(w * t), 0])
        ad = -r * w * w * np.array([np.cos(w * t), np.sin(w * t), 0])
        tau = c.torque(q, qd, xd, vd, ad, start[:3, :3])
        err.append(np.linalg.norm(c.position_error))
        q, qd = rk4_step(m, q, qd, tau, 1e-3)
    assert err[0] == pytest.approx(0.01, rel=1e-6)
    for k in (200, 500, 1000):
        t = k * 1e-3
        # the continuous-time decay, up to the 1 ms zero-order hold of the torque
        assert err[k] == pytest.approx(0.01 * (1 + 20 * t) * np.exp(-20 * t), abs=1e-5)
    assert max(err[1500:]) < 5e-6


# ----------------------------------------------------------------- unified force


def test_unified_motion_force_law(panda):
    """On the free robot: ẍ = Ω F*_motion + Ω̄ F*_force + Λ⁻¹ F_s (eq. 4.50-4.53)."""
    kp, kv, kf, kvf = 100.0, 20.0, 0.02, 3.0
    c = osc.UnifiedMotionForce(panda, "flange", kp, kv, kf, kvf, motion_axes=(True, True, False), rotation_axes=(True, True, True), singularity_threshold=None)
    t = panda.frame_pose(PANDA_Q, "flange")
    fd = np.array([0, 0, -10.0, 0, 0, 0])
    fs = np.array([0.5, -0.2, -7.0, 0.1, 0.0, 0.05])
    tau = c.torque(PANDA_Q, PANDA_QD, t[:3, 3], t[:3, :3], fd, fs)
    omega, omega_bar = c.selection_matrices
    ref_omega, ref_omega_bar = osc.selection_matrices([True, True, False], [True, True, True])
    np.testing.assert_allclose(omega, ref_omega, atol=1e-15)
    np.testing.assert_allclose(omega_bar, ref_omega_bar, atol=1e-15)
    v = panda.frame_velocity(PANDA_Q, PANDA_QD, "flange")
    f_motion = np.r_[-kv * v[:3], -kv * v[3:]]  # at the reference pose, zero desired motion
    f_force = -kf * (fs - fd) - kvf * v
    np.testing.assert_allclose(c.force_command, f_force, atol=1e-12)
    np.testing.assert_allclose(c.motion_command, f_motion, atol=1e-12)
    lam_inv = panda.task_inertia_inverse(PANDA_Q, "flange")
    expected = omega @ f_motion + omega_bar @ f_force + lam_inv @ fs
    np.testing.assert_allclose(task_acceleration(panda, PANDA_Q, PANDA_QD, tau, "flange"), expected, atol=1e-8)


def test_unified_force_rate_damping(panda):
    c = osc.UnifiedMotionForce(panda, "flange", 100.0, 20.0, 0.02, 0.5, motion_axes=(True, True, False), damping="force_rate", sample_period=0.001)
    t = panda.frame_pose(PANDA_Q, "flange")
    fd = np.zeros(6)
    c.torque(PANDA_Q, PANDA_QD, t[:3, 3], t[:3, :3], fd, np.r_[0, 0, 1.0, 0, 0, 0])
    c.torque(PANDA_Q, PANDA_QD, t[:3, 3], t[:3, :3], fd, np.r_[0, 0, 1.5, 0, 0, 0])
    # Ḟ_s by backward difference: 0.5 / 1 ms along z
    assert c.force_command[2] == pytest.approx(-0.02 * 1.5 - 0.5 * 500.0)
    with pytest.raises(osc.OscError, match="sample_period"):
        osc.UnifiedMotionForce(panda, "flange", 1.0, 1.0, 1.0, 1.0, damping="force_rate")


# ---------------------------------------------------------------------- two-rate


def test_two_rate_refreshed_every_step_equals_tracking(panda):
    kw = dict(kp_rot=60.0, kv_rot=12.0, singularity_threshold=None)
    tr = osc.TwoRateController(panda, "flange", 100.0, 20.0, refresh_period=1e-3, servo_period=1e-3, **kw)
    single = osc.TrajectoryTracking(panda, "flange", 100.0, 20.0, **kw)
    t = panda.frame_pose(PANDA_Q, "flange")
    args = (t[:3, 3] + 0.01, [0.1, 0, 0], [0, 0.2, 0], t[:3, :3], [0.1, 0, 0.1], [0, 0, 0])
    np.testing.assert_allclose(tr.torque(PANDA_Q, PANDA_QD, *args), single.torque(PANDA_Q, PANDA_QD, *args), atol=1e-8)
    # M_μ[q̇q̇] is μ
    n = 7
    products = np.array([PANDA_QD[i] * PANDA_QD[j] for i in range(n) for j in range(i, n)])
    mu, _ = panda.task_bias(PANDA_Q, PANDA_QD, "flange", singularity_threshold=None)
    np.testing.assert_allclose(tr.coriolis_centrifugal_force_coefficients @ products, mu, atol=1e-9)


def test_two_rate_needs_refresh(panda):
    tr = osc.TwoRateController(panda, "flange", 100.0, 20.0, task="position")
    t = panda.frame_pose(PANDA_Q, "flange")
    with pytest.raises(osc.OscError, match="refresh"):
        tr.torque(PANDA_Q, PANDA_QD, t[:3, 3])
    tr.refresh(PANDA_Q)
    assert np.all(np.isfinite(tr.torque(PANDA_Q, PANDA_QD, t[:3, 3])))


# ------------------------------------------------------------------ task hierarchy


def test_task_hierarchy_achieves_levels(panda):
    h = osc.TaskHierarchy(panda, [("flange", "position"), ("flange", "orientation")], singularity_threshold=None)
    assert len(h) == 2
    f1, f2 = np.array([0.3, -0.2, 0.1]), np.array([0.1, 0.0, -0.2])
    tau = h.torque(PANDA_Q, PANDA_QD, [f1, f2])
    np.testing.assert_allclose(task_acceleration(panda, PANDA_Q, PANDA_QD, tau, "flange", "position"), f1, atol=1e-8)
    np.testing.assert_allclose(task_acceleration(panda, PANDA_Q, PANDA_QD, tau, "flange", "orientation"), f2, atol=1e-8)
    # a posture level below does not disturb them
    tau_p = h.torque(PANDA_Q, PANDA_QD, [f1, f2], posture_acceleration=-10 * PANDA_Q)
    np.testing.assert_allclose(task_acceleration(panda, PANDA_Q, PANDA_QD, tau_p, "flange", "position"), f1, atol=1e-8)
    np.testing.assert_allclose(task_acceleration(panda, PANDA_Q, PANDA_QD, tau_p, "flange", "orientation"), f2, atol=1e-8)
    assert len(h.forces) == 2 and h.projected_jacobian(1).shape == (3, 7)
    with pytest.raises(osc.OscError, match="one per level"):
        h.torque(PANDA_Q, PANDA_QD, [f1])


# ------------------------------------------------------------------- joint space


def test_computed_torque_decouples(panda):
    kp, kv = np.linspace(50, 110, 7), 20.0
    c = osc.ComputedTorque(panda, kp, kv)
    q_des, qd_des, qdd_des = PANDA_Q + 0.1, np.full(7, 0.2), np.full(7, -0.3)
    tau = c.torque(PANDA_Q, PANDA_QD, q_des, qd_des, qdd_des)
    gamma_star = qdd_des + kv * (qd_des - PANDA_QD) + kp * (q_des - PANDA_Q)
    np.testing.assert_allclose(c.command, gamma_star, atol=1e-12)
    np.testing.assert_allclose(panda.forward_dynamics(PANDA_Q, PANDA_QD, tau), gamma_star, atol=1e-9)
    cd = osc.ComputedTorque.critically_damped(panda, 10.0)
    np.testing.assert_allclose(cd.kp, 100.0)
    np.testing.assert_allclose(cd.kv, 20.0)
    ci = osc.ComputedTorque(panda, 100, 20, ki=5.0, dt=0.01)
    ci.torque(PANDA_Q, PANDA_QD, q_des)
    np.testing.assert_allclose(ci.integral, 0.1 * 0.01, atol=1e-15)
    ci.reset()
    np.testing.assert_allclose(ci.integral, 0.0)
    with pytest.raises(osc.OscError, match="dt"):
        osc.ComputedTorque(panda, 100, 20, ki=5.0)


def test_joint_pid_law():
    pid = osc.JointPid([10.0, 20.0], 2.0, [1.0, 0.5], dt=0.01)
    q, qd, q_des, qd_des = np.array([0.1, -0.2]), np.array([0.5, 0.0]), np.array([0.3, 0.1]), np.array([0.0, 0.2])
    tau = pid.torque(q, qd, q_des, qd_des)
    e, ed = q_des - q, qd_des - qd
    np.testing.assert_allclose(tau, [10, 20] * e + 2.0 * e * 0.01 + [1.0, 0.5] * ed, atol=1e-15)
    np.testing.assert_allclose(pid.integral, e * 0.01)
    sat = osc.JointPid(100.0, 0.0, 0.0, output_limit=1.0, dof=2)
    np.testing.assert_allclose(sat.torque(q, qd, q_des, dt=0.01), [1.0, 1.0])
    with pytest.raises(osc.OscError, match="dt"):
        osc.JointPid([1.0], [0.0], [0.0]).torque([0.0], [0.0], [1.0])
    with pytest.raises(osc.OscError, match="dof"):
        osc.JointPid(1.0, 0.0, 0.0)


def test_torque_out_parameter(panda):
    c = osc.DynamicDecoupling(panda, "flange")
    out = np.empty(7)
    r = c.torque(PANDA_Q, PANDA_QD, np.zeros(6), out=out)
    assert r is out
    np.testing.assert_array_equal(out, c.torque(PANDA_Q, PANDA_QD, np.zeros(6)))


def test_reprs(panda):
    for c in [
        osc.DynamicDecoupling(panda, "flange"),
        osc.PassiveController(panda, "flange", 1.0, 1.0),
        osc.GoalPositionController(panda, "flange", 1.0, 1.0),
        osc.TrajectoryTracking(panda, "flange", 1.0, 1.0),
        osc.UnifiedMotionForce(panda, "flange", 1.0, 1.0, 1.0, 1.0),
        osc.TwoRateController(panda, "flange", 1.0, 1.0),
        osc.TaskHierarchy(panda, ["flange"]),
        osc.ComputedTorque(panda, 1.0, 1.0),
        osc.JointPid([1.0], [0.0], [0.0]),
    ]:
        assert repr(c).startswith("osc.")
