"""osc.AugmentedObject, osc.VirtualLinkage, osc.minimum_norm_grasp_wrenches and
osc.MultiArmTracking (chapter 8) against identities and numpy compositions of the published
pieces, osc.RapierRig's static hold of a 2 kg box, and bad input as osc.OscError."""
import numpy as np
import pytest

import osc
from multi_arm_rigs import G, Q_ARM, rot_z, three_pumas_plate, two_pumas_box

RNG = np.random.default_rng(13)


def skew(v):
    return np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])


def updated(rig, q, qd):
    a = osc.AugmentedObject(rig)
    a.update(q, qd)
    return a


def object_point(rig, q, i):
    """x from arm i's grasp frame: world_T_grasp · (O_T_grasp)⁻¹."""
    return (rig.grasp_poses(q)[i] @ np.linalg.inv(rig.object_to_grasp(i)))[:3, 3]


@pytest.fixture(params=["two_pumas_box", "three_pumas_plate"])
def rig_state(request):
    make = {"two_pumas_box": two_pumas_box, "three_pumas_plate": three_pumas_plate}[request.param]
    rig, q, pose = make(com=(0.01, -0.02, 0.03))
    qd = RNG.uniform(-0.5, 0.5, rig.dof)
    return rig, q, qd, pose


# -- the augmented object ---------------------------------------------------------------------
def test_theorem_3_sum_and_each_arm_inertia(rig_state):
    rig, q, qd, _ = rig_state
    a = updated(rig, q, qd)
    total = a.load_inertia + sum(a.arm_inertia(i) for i in range(rig.arm_count))
    np.testing.assert_allclose(a.inertia, total, rtol=0, atol=1e-12 * np.abs(total).max())
    np.testing.assert_allclose(
        a.coriolis_centrifugal_force,
        a.load_coriolis_centrifugal_force + sum(a.arm_coriolis_centrifugal_force(i) for i in range(rig.arm_count)),
        atol=1e-12)
    np.testing.assert_allclose(
        a.gravity_force, a.load_gravity_force + sum(a.arm_gravity_force(i) for i in range(rig.arm_count)), atol=1e-10)
    for i in range(rig.arm_count):
        lo, hi = rig.joint_range(i)
        model = rig.arm_model(i)
        j = a.arm_jacobian(i)
        # Λ_i = (J_i A_i⁻¹ J_iᵀ)⁻¹ (eq. 5.1 for arm i alone at x, world axes).
        lam = np.linalg.inv(j @ np.linalg.solve(model.mass_matrix(q[lo:hi]), j.T))
        np.testing.assert_allclose(a.arm_inertia(i), lam, rtol=1e-9, atol=1e-9 * np.abs(lam).max())
        # p_i = J̄_iᵀ g_i, so J_iᵀ p_i = g_i for the square (6-joint) J_i.
        np.testing.assert_allclose(j.T @ a.arm_gravity_force(i), model.gravity_torques(q[lo:hi]), atol=1e-9)
        np.testing.assert_allclose(a.arm_torque(i, np.arange(6.0)), j.T @ np.arange(6.0), atol=1e-12)


def test_arm_jacobian_is_the_jacobian_of_x(rig_state):
    rig, q, qd, _ = rig_state
    a = updated(rig, q, qd)
    h = 1e-6
    for i in range(rig.arm_count):
        lo, hi = rig.joint_range(i)
        fd = np.zeros((3, hi - lo))
        for c in range(lo, hi):
            dq = np.zeros(rig.dof)
            dq[c] = h
            fd[:, c - lo] = (object_point(rig, q + dq, i) - object_point(rig, q - dq, i)) / (2 * h)
        np.testing.assert_allclose(a.arm_jacobian(i)[:3], fd, atol=1e-8)
    # Pose and twist from arm 0.
    np.testing.assert_allclose(a.pose, rig.grasp_poses(q)[0] @ np.linalg.inv(rig.object_to_grasp(0)), atol=1e-14)
    lo, hi = rig.joint_range(0)
    np.testing.assert_allclose(a.twist, a.arm_jacobian(0) @ qd[lo:hi], atol=1e-14)
    np.testing.assert_allclose(a.grasp_points, rig.grasp_poses(q)[:, :3, 3], atol=1e-14)


def test_load_model_eq_8_4(rig_state):
    rig, q, qd, _ = rig_state
    a = updated(rig, q, qd)
    m, rot = rig.object_mass, a.pose[:3, :3]
    r = rot @ rig.object_com
    i_c = rot @ rig.object_inertia @ rot.T
    lam = np.block([[m * np.eye(3), -m * skew(r)], [m * skew(r), i_c + m * skew(r).T @ skew(r)]])
    np.testing.assert_allclose(a.load_inertia, lam, atol=1e-14)
    # Kinetic energy of the rigid load: ½ m |v + ω × r|² + ½ ωᵀ I_C ω = ½ ẋᵀ Λ_L ẋ.
    v, w = a.twist[:3], a.twist[3:]
    energy = 0.5 * m * np.sum((v + np.cross(w, r)) ** 2) + 0.5 * w @ i_c @ w
    assert abs(0.5 * a.twist @ a.load_inertia @ a.twist - energy) < 1e-14
    g0 = rig.gravity_acceleration
    np.testing.assert_allclose(a.load_gravity_force, np.r_[-m * g0, -m * np.cross(r, g0)], atol=1e-13)
    mu_f = m * np.cross(w, np.cross(w, r))
    np.testing.assert_allclose(
        a.load_coriolis_centrifugal_force, np.r_[mu_f, np.cross(w, i_c @ w) + np.cross(r, mu_f)], atol=1e-14)


def test_decoupling_force_eq_8_13(rig_state):
    rig, q, qd, _ = rig_state
    a = updated(rig, q, qd)
    f_star = RNG.normal(size=6)
    np.testing.assert_allclose(
        a.decoupling_force(f_star), a.inertia @ f_star + a.coriolis_centrifugal_force + a.gravity_force, atol=1e-12)


# -- force distribution -----------------------------------------------------------------------
def resultant(points, x, h):
    f = h[:, :3].sum(axis=0)
    n = sum(h[i, 3:] + np.cross(points[i] - x, h[i, :3]) for i in range(len(points)))
    return np.r_[f, n]


def test_minimum_effort_against_a_constrained_least_squares_solve(rig_state):
    rig, q, qd, _ = rig_state
    a = updated(rig, q, qd)
    wrench = RNG.normal(size=6) * 10
    forces = a.minimum_effort_forces(wrench)
    np.testing.assert_allclose(forces.sum(axis=0), wrench, atol=1e-10)
    # KKT of min ½ Σ |J_iᵀ F_i|² s.t. Σ F_i = F, solved densely.
    n = rig.arm_count
    big = np.zeros((6 * n + 6, 6 * n + 6))
    for i in range(n):
        j = a.arm_jacobian(i)
        big[6 * i:6 * i + 6, 6 * i:6 * i + 6] = j @ j.T
        big[6 * i:6 * i + 6, 6 * n:] = -np.eye(6)
        big[6 * n:, 6 * i:6 * i + 6] = np.eye(6)
    sol = np.linalg.solve(big, np.r_[np.zeros(6 * n), wrench])
    np.testing.assert_allclose(forces.reshape(-1), sol[:6 * n], atol=1e-10 * np.abs(sol).max())
    tau = a.minimum_effort_torques(wrench)
    expected = np.concatenate([a.arm_jacobian(i).T @ forces[i] for i in range(n)])
    np.testing.assert_allclose(tau, expected, atol=1e-10)


def test_minimum_norm_grasp_wrenches_is_the_pseudo_inverse():
    points = RNG.normal(size=(3, 3))
    x = RNG.normal(size=3)
    wrench = RNG.normal(size=6)
    h = osc.minimum_norm_grasp_wrenches(points, x, wrench)
    assert h.shape == (3, 6)
    np.testing.assert_allclose(resultant(points, x, h), wrench, atol=1e-12)
    w = np.hstack([np.block([[np.eye(3), np.zeros((3, 3))], [skew(p - x), np.eye(3)]]) for p in points])
    np.testing.assert_allclose(h.reshape(-1), np.linalg.pinv(w) @ wrench, atol=1e-12)


@pytest.mark.parametrize("n", [2, 3, 4])
def test_virtual_linkage_identities(n):
    points = RNG.normal(size=(n, 3))
    x = points.mean(axis=0) + RNG.normal(size=3) * 0.1
    vl = osc.VirtualLinkage(n)
    vl.update(points, x)
    assert vl.grasps == n and vl.tension_count == n * (n - 1) // 2 and vl.internal_dim == 6 * n - 6
    g, gi = vl.grasp_matrix, vl.grasp_matrix_inverse
    np.testing.assert_allclose(g @ gi, np.eye(6 * n), atol=1e-10)
    # The first 6 rows are the resultant at x.
    h = RNG.normal(size=(n, 6))
    np.testing.assert_allclose((g @ h.reshape(-1))[:6], resultant(points, x, h), atol=1e-12)
    # Internal-only wrenches have zero resultant; internal_forces recovers the set-point.
    internal = RNG.normal(size=6 * n - 6)
    h0 = vl.grasp_wrenches(np.zeros(6), internal)
    assert h0.shape == (n, 6)
    np.testing.assert_allclose(resultant(points, x, h0), np.zeros(6), atol=1e-12)
    np.testing.assert_allclose(vl.internal_forces(h0), internal, atol=1e-10)
    np.testing.assert_allclose(vl.internal_forces(h0.reshape(-1)), internal, atol=1e-10)
    wrench = RNG.normal(size=6)
    h1 = vl.grasp_wrenches(wrench, internal)
    np.testing.assert_allclose(resultant(points, x, h1), wrench, atol=1e-12)
    # A pure member force: arms i, j pulling apart with 7 N along e_ij is a tension of 7 N.
    (i, j), k = vl.members[-1], len(vl.members) - 1
    e = (points[j] - points[i]) / np.linalg.norm(points[j] - points[i])
    pull = np.zeros((n, 6))
    pull[i, :3], pull[j, :3] = -7 * e, 7 * e
    t = vl.internal_forces(pull)[:vl.tension_count]
    np.testing.assert_allclose(t, 7.0 * (np.arange(vl.tension_count) == k), atol=1e-12)


# -- the controller ---------------------------------------------------------------------------
def composed_torque(rig, q, qd, ref, kp, kv, tension):
    """Γ from the published pieces: AugmentedObject, VirtualLinkage (rotation reference = the
    current orientation, so δΦ = 0 whatever its formula)."""
    a = updated(rig, q, qd)
    x, v, w = a.pose[:3, 3], a.twist[:3], a.twist[3:]
    f_star = np.r_[ref["acceleration"] - kp * (x - ref["position"]) - kv * (v - ref["velocity"]),
                   ref["angular_acceleration"] - kv * (w - ref["angular_velocity"])]
    need = a.load_inertia @ f_star + a.load_coriolis_centrifugal_force + a.load_gravity_force
    vl = osc.VirtualLinkage(rig.arm_count)
    vl.update(a.grasp_points, x)
    internal = np.zeros(6 * rig.arm_count - 6)
    internal[:len(tension)] = tension
    h = vl.grasp_wrenches(need, internal)
    tau = []
    for i in range(rig.arm_count):
        f_c = np.r_[h[i, :3], h[i, 3:] + np.cross(a.grasp_points[i] - x, h[i, :3])]
        f_i = a.arm_inertia(i) @ f_star + a.arm_coriolis_centrifugal_force(i) + a.arm_gravity_force(i) + f_c
        tau.append(a.arm_jacobian(i).T @ f_i)
    return np.concatenate(tau), h, f_star


def test_controller_torque_is_the_composition_of_the_published_pieces(rig_state):
    rig, q, qd, pose = rig_state
    kp, kv = 100.0, 20.0
    a = updated(rig, q, qd)
    ref = dict(position=pose[:3, 3] + [0.01, -0.02, 0.005], velocity=np.array([0.1, 0.0, -0.05]),
               acceleration=np.array([0.3, -0.2, 0.1]), orientation=a.pose[:3, :3],
               angular_velocity=np.array([0.0, 0.1, 0.2]), angular_acceleration=np.array([0.5, 0.0, -0.3]))
    tension = RNG.normal(size=rig.arm_count * (rig.arm_count - 1) // 2) * 5
    internal = np.zeros(6 * rig.arm_count - 6)
    internal[:len(tension)] = tension
    c = osc.MultiArmTracking(rig, kp, kv)
    out = np.zeros(rig.dof)
    tau = c.torque(q, qd, **ref, internal_forces=internal, out=out)
    assert tau is out
    expected, h, f_star = composed_torque(rig, q, qd, ref, kp, kv, tension)
    np.testing.assert_allclose(c.acceleration_command, f_star, atol=1e-12)
    np.testing.assert_allclose(c.grasp_wrenches, h, atol=1e-9)
    np.testing.assert_allclose(tau, expected, atol=1e-9 * np.abs(expected).max())
    np.testing.assert_allclose(c.position_error, a.pose[:3, 3] - ref["position"], atol=1e-14)
    # Σ F_i = F⊕ (eq. 8.13).
    total = sum(c.arm_force(i) for i in range(rig.arm_count))
    np.testing.assert_allclose(total, a.decoupling_force(f_star), atol=1e-9 * np.abs(total).max())
    # Minimum-effort distribution: the same Σ F_i.
    me = osc.MultiArmTracking(rig, kp, kv, distribution="minimum_effort")
    me.torque(q, qd, **ref)
    assert me.distribution == "minimum_effort"
    total = sum(me.arm_force(i) for i in range(rig.arm_count))
    np.testing.assert_allclose(total, a.decoupling_force(f_star), atol=1e-9 * np.abs(total).max())


def test_postures_of_six_joint_arms_change_nothing():
    # A PUMA holding the object has no null space: the projected posture torque is zero.
    rig, q, pose = two_pumas_box()
    c = osc.MultiArmTracking(rig, 100.0, 20.0)
    free = c.torque(q, np.zeros(12), pose[:3, 3], orientation=pose[:3, :3])
    c.set_posture(1, np.zeros(6), 50.0, 5.0)
    np.testing.assert_allclose(c.torque(q, np.zeros(12), pose[:3, 3], orientation=pose[:3, :3]), free, atol=1e-8)
    c.clear_posture(1)


def estimate_rig(rig, arm_scale=1.2, object_scale=1.5, gravity_scale=1.02, base_shift=0.0):
    """The rig rebuilt with scaled arm inertias, object and gravity (and arm 1's base moved by
    `base_shift` along x): an estimate rig."""
    n = rig.arm_count
    bases = [rig.base(i) for i in range(n)]
    bases[1] = bases[1].copy()
    bases[1][0, 3] += base_shift
    return osc.MultiArmRig(
        [rig.arm_model(i).with_scaled_inertias(arm_scale) for i in range(n)],
        bases,
        [rig.grasp_frame(i) for i in range(n)],
        [rig.object_to_grasp(i) for i in range(n)],
        rig.object_mass * object_scale,
        object_com=rig.object_com,
        object_inertia=rig.object_inertia * object_scale,
        gravity_acceleration=rig.gravity_acceleration * gravity_scale,
    )


def test_estimate_rig_gives_the_hatted_decoupling_force():
    # Σ F_i = Λ̂⊕ F* + μ̂⊕ + p̂⊕ of the estimate rig (eq. 8.13 with hats), not the plant's.
    rig, q, pose = two_pumas_box()
    qd = RNG.normal(size=12) * 0.3
    ref = dict(position=pose[:3, 3] + 0.01, orientation=pose[:3, :3], acceleration=[0.3, 0.0, -0.2])
    est = estimate_rig(rig)
    c = osc.MultiArmTracking(rig, 100.0, 20.0, estimate=est)
    tau = c.torque(q, qd, **ref)
    f_star = c.acceleration_command
    total = sum(c.arm_force(i) for i in range(rig.arm_count))
    expected = updated(est, q, qd).decoupling_force(f_star)
    np.testing.assert_allclose(total, expected, atol=1e-9 * np.abs(expected).max())
    plant = updated(rig, q, qd).decoupling_force(f_star)
    assert np.abs(total - plant).max() > 1.0
    # The rig's own parameters as the estimate: the perfect-estimate torques.
    same = osc.MultiArmTracking(rig, 100.0, 20.0, estimate=estimate_rig(rig, 1.0, 1.0, 1.0))
    plain = osc.MultiArmTracking(rig, 100.0, 20.0)
    np.testing.assert_allclose(same.torque(q, qd, **ref), plain.torque(q, qd, **ref), atol=1e-12)
    assert np.abs(tau - plain.torque(q, qd, **ref)).max() > 1e-3
    with pytest.raises(osc.OscError, match="arm 1: the base placement differs"):
        osc.MultiArmTracking(rig, 100.0, 20.0, estimate=estimate_rig(rig, base_shift=0.01))


def test_multi_arm_scenarios_reject_bad_periods():
    for bad in (0.0, -1e-3, float("nan")):
        with pytest.raises(osc.OscError, match="dt"):
            osc.scenarios.multi_arm_box_circle(dt=bad)
        with pytest.raises(osc.OscError, match="dt"):
            osc.scenarios.multi_arm_pandas_posture(dt=bad)


# -- rapier -----------------------------------------------------------------------------------
def test_rapier_rig_holds_the_box_with_g_plus_jt_h():
    rig, q, _ = two_pumas_box()
    sim = osc.RapierRig(rig, q, dt=1e-3, substeps=4)
    a = updated(rig, q, np.zeros(12))
    x = a.pose[:3, 3]
    vl = osc.VirtualLinkage(2)
    vl.update(a.grasp_points, x)
    h = vl.grasp_wrenches(a.load_gravity_force)  # zero internal forces
    tau = []
    for i in range(2):
        lo, hi = rig.joint_range(i)
        f_c = np.r_[h[i, :3], h[i, 3:] + np.cross(a.grasp_points[i] - x, h[i, :3])]
        # Γ_i = g_i + J_iᵀ F_c,i (J_iᵀ p_i = g_i).
        tau.append(rig.arm_model(i).gravity_torques(q[lo:hi]) + a.arm_jacobian(i).T @ f_c)
    tau = np.concatenate(tau)
    mg = rig.object_mass * G
    pose0 = sim.object_pose
    sums, mean = [], np.zeros((2, 6))
    for k in range(400):
        sim.step(tau)
        if k >= 100:
            w = sim.grasp_wrenches
            sums.append(w[:, 2].sum())
            mean += w / 300
    sums = np.array(sums)
    # rapier's bound (osc-sim tests/rapier_rig.rs): mean within 1e-7 m g, each step within 1e-6.
    assert abs(sums.mean() - mg) < 1e-7 * mg, sums.mean() - mg
    assert np.abs(sums - mg).max() < 1e-6 * mg
    np.testing.assert_allclose(mean, h, atol=1e-5)
    assert np.linalg.norm(sim.object_pose[:3, 3] - pose0[:3, 3]) < 1e-6
    assert sim.loop_closure_error[0] < 1e-6
    assert sim.t == pytest.approx(0.4)
    # The measured internal force is the commanded zero.
    assert abs(vl.internal_forces(mean)[0]) < 1e-5


def test_rapier_rig_long_step_and_object_wrench():
    rig, q, _ = two_pumas_box(gravity=(0.0, 0.0, 0.0))
    sim = osc.RapierRig(rig, q, substeps=4)
    sim.step(np.zeros(12), wrench=[0, 0, 1.0, 0, 0, 0], steps=1500)  # GIL-free chunk path
    assert sim.t == pytest.approx(1.5)
    assert sim.object_pose[2, 3] > rig.grasp_poses(q)[0][2, 3] + 1e-3  # pushed up
    assert np.all(np.isfinite(sim.q)) and sim.object_twist.shape == (6,)
    sim.set_state(q)
    np.testing.assert_allclose(sim.q, q, atol=1e-12)


# -- bad input --------------------------------------------------------------------------------
def test_bad_input_raises_osc_error():
    rig, q, pose = two_pumas_box()
    a = osc.AugmentedObject(rig)
    with pytest.raises(osc.OscError, match="update"):
        a.inertia
    with pytest.raises(osc.OscError, match="q"):
        a.update(q[:11], np.zeros(12))  # mismatched length (arm count × dof)
    with pytest.raises(osc.OscError):
        a.update(np.full(12, np.nan), np.zeros(12))
    a.update(q, np.zeros(12))
    with pytest.raises(osc.OscError, match="out of range"):
        a.arm_inertia(2)
    with pytest.raises(osc.OscError):
        a.decoupling_force(np.zeros(5))
    with pytest.raises(osc.OscError):
        osc.VirtualLinkage(5)
    vl = osc.VirtualLinkage(3)
    with pytest.raises(osc.OscError):
        vl.grasp_matrix
    with pytest.raises(osc.OscError):
        vl.update(np.zeros((2, 3)), np.zeros(3))  # mismatched grasp count
    with pytest.raises(osc.OscError, match="singular|degenerate|coincident"):
        vl.update([[0, 0, 0], [1, 0, 0], [2, 0, 0]], np.zeros(3))  # collinear: singular grasp
    with pytest.raises(osc.OscError, match="coincident"):
        osc.VirtualLinkage(2).update([[0, 0, 0], [0, 0, 0]], np.zeros(3))
    with pytest.raises(osc.OscError):
        osc.minimum_norm_grasp_wrenches(np.zeros((0, 3)), np.zeros(3), np.ones(6))
    c = osc.MultiArmTracking(rig, 10.0, 2.0)
    with pytest.raises(osc.OscError, match="internal_forces"):
        c.torque(q, np.zeros(12), pose[:3, 3], orientation=pose[:3, :3], internal_forces=np.zeros(5))
    with pytest.raises(osc.OscError):
        c.torque(q, np.zeros(12), pose[:3, 3], orientation=np.ones((3, 3)))
    with pytest.raises(osc.OscError, match="out of range"):
        c.set_posture(2, np.zeros(6), 1.0, 1.0)
    with pytest.raises(osc.OscError):
        osc.MultiArmTracking(rig, -1.0, 2.0)
    with pytest.raises(osc.OscError):
        osc.MultiArmTracking(rig, 1.0, 2.0, distribution="equal")
    with pytest.raises(osc.OscError):
        osc.RapierRig(rig, q[:6])
    with pytest.raises(osc.OscError):
        osc.RapierRig(rig, q, dt=0.0)
    with pytest.raises(osc.OscError):
        osc.RapierRig(rig, q, substeps=0)
    sim = osc.RapierRig(rig, q)
    with pytest.raises(osc.OscError):
        sim.step(np.zeros(11))
    with pytest.raises(osc.OscError):
        sim.step(np.zeros(12), wrench=[np.nan] * 6)


def test_degenerate_grasp_raises():
    puma = osc.models.puma560()
    local = puma.frame_pose(Q_ARM, "flange")
    # Both arms grasp the same point: G is singular.
    same = osc.MultiArmRig.from_configuration([puma, puma], [np.eye(4), np.eye(4)], ["flange", "flange"],
                                              np.tile(Q_ARM, 2), local, 1.0)
    c = osc.MultiArmTracking(same, 10.0, 2.0)
    with pytest.raises(osc.OscError, match="coincident|singular"):
        c.torque(np.tile(Q_ARM, 2), np.zeros(12), local[:3, 3], orientation=local[:3, :3])


def test_singular_arm_raises_in_minimum_effort():
    puma = osc.models.puma560()
    # An arm at the wrist singularity (q5 = 0): minimum effort has no M_i⁻¹.
    qs = Q_ARM.copy()
    qs[4] = 0.0
    base1 = rot_z(np.pi)
    base1[:3, 3] = [0.9, 0, 0]
    q = np.r_[qs, Q_ARM]
    rig = osc.MultiArmRig.from_configuration([puma, puma], [np.eye(4), base1], ["flange", "flange"], q,
                                             puma.frame_pose(qs, "flange"), 1.0)
    a = updated(rig, q, np.zeros(12))
    with pytest.raises(osc.OscError, match="singular|Singular"):
        a.minimum_effort_forces(np.ones(6))


def test_rapier_rig_run_is_the_python_loop():
    rig, q, pose = two_pumas_box()
    steps, dt = 200, 1e-3
    t = np.arange(steps) * dt
    center = pose[:3, 3]
    position = center + 0.02 * np.column_stack([np.sin(2 * np.pi * t), np.zeros(steps), np.zeros(steps)])
    velocity = 0.02 * 2 * np.pi * np.column_stack([np.cos(2 * np.pi * t), np.zeros(steps), np.zeros(steps)])
    internal = np.zeros((steps, 6))
    internal[:, 0] = 5.0 + 5.0 * (t > 0.1)
    ref = dict(position=position, velocity=velocity, orientation=np.repeat(pose[None, :3, :3], steps, 0),
               internal_forces=internal)
    manual_sim, manual_ctrl = osc.RapierRig(rig, q), osc.MultiArmTracking(rig, 400.0, 40.0)
    wrenches = []
    for k in range(steps):
        tau = manual_ctrl.torque(manual_sim.q, manual_sim.qd, position[k], velocity[k],
                                 orientation=pose[:3, :3], internal_forces=internal[k])
        manual_sim.step(tau)
        wrenches.append(manual_sim.grasp_wrenches)
    sim, ctrl = osc.RapierRig(rig, q), osc.MultiArmTracking(rig, 400.0, 40.0)
    rec = sim.run(steps * dt, ctrl, ref)
    assert rec["t"].shape == (steps + 1,) and rec["grasp_wrenches"].shape == (steps + 1, 2, 6)
    np.testing.assert_allclose(rec["t"][-1], steps * dt, atol=1e-12)
    np.testing.assert_array_equal(sim.q, manual_sim.q)  # deterministic: the same steps
    np.testing.assert_array_equal(rec["q"][-1], manual_sim.q)
    np.testing.assert_array_equal(rec["grasp_wrenches"][1:], np.array(wrenches))
    np.testing.assert_allclose(ctrl.grasp_wrenches, manual_ctrl.grasp_wrenches, atol=0)
    # The same reference as a function of time.
    def at(t):
        k = int(round(t / dt))
        return dict(position=position[k], velocity=velocity[k], orientation=pose[:3, :3],
                    internal_forces=internal[k])
    rec_f = osc.RapierRig(rig, q).run(steps * dt, osc.MultiArmTracking(rig, 400.0, 40.0), at)
    np.testing.assert_array_equal(rec_f["q"], rec["q"])
    np.testing.assert_allclose(rec["object_position"][-1], sim.object_pose[:3, 3], atol=0)
    # The measured tension follows the set-point change (rapier's bound: about 0.1 N).
    vl = osc.VirtualLinkage(2)
    vl.update(rig.grasp_poses(sim.q)[:, :3, 3], sim.object_pose[:3, 3])
    assert abs(vl.internal_forces(rec["grasp_wrenches"][-1])[0] - 10.0) < 0.2
    # Fixed reference and decimation.
    rec = osc.RapierRig(rig, q).run(0.01, ctrl, dict(position=center, orientation=pose[:3, :3]), record_every=4)
    assert rec["t"].shape == (4,)  # steps 0, 4, 8 and the end
    # (the controller's x is arm 0's grasp frame carried to x, rapier's object body differs from
    # it by the loop-closure error)
    np.testing.assert_allclose(rec["position_error"][:-1], rec["object_position"][:-1] - center, atol=1e-6)
    assert np.abs(rec["position_error"][1:-1]).max() > 1e-9


def test_rapier_rig_run_bad_input():
    rig, q, pose = two_pumas_box()
    sim, ctrl = osc.RapierRig(rig, q), osc.MultiArmTracking(rig, 10.0, 2.0)
    good = dict(position=pose[:3, 3], orientation=pose[:3, :3])
    other, _, _ = three_pumas_plate()
    for call in [
        lambda: sim.run(0.01, osc.MultiArmTracking(other, 1.0, 1.0), good),
        lambda: sim.run(-1.0, ctrl, good),
        lambda: sim.run(0.01, ctrl, good, record_every=0),
        lambda: sim.run(0.01, ctrl, dict(orientation=pose[:3, :3])),
        lambda: sim.run(0.01, ctrl, dict(good, force=np.zeros(3))),
        lambda: sim.run(0.01, ctrl, dict(good, internal_forces=np.zeros(5))),
        lambda: sim.run(0.01, ctrl, dict(position=np.zeros((3, 3)), orientation=np.repeat(pose[None, :3, :3], 3, 0))),
        lambda: sim.run(0.01, ctrl, dict(position=np.full(3, np.nan), orientation=pose[:3, :3])),
    ]:
        with pytest.raises(osc.OscError):
            call()
    assert sim.t == 0.0
