"""Bad-input sweep over every public function and method: wrong shapes, wrong dtypes, NaN,
inf, empty arrays, strings, None, wrong frame names, huge values. Each must raise an
exception (``osc.OscError``, a ``ValueError``; ``TypeError`` only where pyo3 parses a plain
scalar parameter) and never crash or panic (a Rust panic would surface as
``pyo3_runtime.PanicException``, a ``BaseException`` that these tests do not accept). Huge but
finite values (1e300) must give an error or a finite result."""

import numpy as np
import pytest

import osc

N = 7
PANDA = osc.models.panda()
Q = np.array([0.1, -0.6, 0.2, -2.1, 0.3, 1.7, 0.5])
T = PANDA.frame_pose(Q, "flange")
R = T[:3, :3]
P = T[:3, 3]


class Arg:
    """A placeholder for an array argument of the given shape, or a frame."""

    def __init__(self, kind, shape=None, good=None, optional=False):
        self.kind, self.shape, self.good = kind, shape, good
        #: None is a valid value (an omitted optional argument)
        self.optional = optional


def vec(n, good=None, optional=False):
    if good is None:
        good = Q[:n].copy() if n <= N else np.zeros(n)
    return Arg("array", (n,), good, optional)


def mat(r, c, good, optional=False):
    return Arg("array", (r, c), good, optional)


FRAME = Arg("frame", good="flange")

BAD_ARRAYS = [
    ("too long", lambda a: np.zeros(a.shape[0] + 1) if len(a.shape) == 1 else np.zeros((a.shape[0] + 1, a.shape[1]))),
    ("too short", lambda a: np.zeros(max(a.shape[0] - 1, 0)) if len(a.shape) == 1 else np.zeros((a.shape[0], a.shape[1] - 1))),
    ("empty", lambda a: np.zeros(0)),
    ("2-D", lambda a: np.zeros((1,) + a.shape)),
    ("scalar", lambda a: 1.0),
    ("nan", lambda a: np.where(np.arange(a.good.size).reshape(a.shape) == 0, np.nan, a.good)),
    ("inf", lambda a: np.where(np.arange(a.good.size).reshape(a.shape) == 0, np.inf, a.good)),
    ("-inf", lambda a: np.where(np.arange(a.good.size).reshape(a.shape) == a.good.size - 1, -np.inf, a.good)),
    ("str", lambda a: "abc"),
    ("str list", lambda a: ["1.0"] * a.shape[0]),
    ("bytes", lambda a: b"\x00" * 8),
    ("None", lambda a: None),
    ("dict", lambda a: {"q": 1}),
    ("object array", lambda a: np.array([object()] * a.shape[0])),
    ("complex", lambda a: a.good.astype(complex) + 1j),
    ("ragged", lambda a: [1.0, [2.0, 3.0]]),
    ("datetime", lambda a: np.array(["2024-01-01"] * a.shape[0], dtype="datetime64[D]")),
]

BAD_FRAMES = ["nope", "", 999, -1, None, 3.5, b"flange", ["flange"], np.zeros(3), True]


def model_calls():
    """(label, callable taking the concrete args, placeholder args, kwargs)."""
    m = PANDA
    yield "frame_pose", m.frame_pose, [vec(N), FRAME]
    yield "frame_position", m.frame_position, [vec(N), FRAME]
    yield "frame_rotation", m.frame_rotation, [vec(N), FRAME]
    yield "frame_poses", m.frame_poses, [vec(N)]
    yield "frame_placement", m.frame_placement, [FRAME]
    yield "jacobian", m.jacobian, [vec(N), FRAME]
    yield "point_jacobian", m.point_jacobian, [vec(N), FRAME, vec(3, np.array([0.1, 0, 0]))]
    yield "jacobian_dot_qdot", m.jacobian_dot_qdot, [vec(N), vec(N), FRAME]
    yield "frame_velocity", m.frame_velocity, [vec(N), vec(N), FRAME]
    yield "pose_coordinates", m.pose_coordinates, [vec(N), FRAME]
    yield "representation_jacobian", m.representation_jacobian, [vec(N), FRAME]
    yield "inverse_kinematics", lambda f, t, q0: m.inverse_kinematics(f, t, q0, max_iterations=5), [FRAME, mat(4, 4, T), vec(N)]
    yield "mass_matrix", m.mass_matrix, [vec(N)]
    yield "mass_matrix_inverse", m.mass_matrix_inverse, [vec(N)]
    yield "gravity_torques", m.gravity_torques, [vec(N)]
    yield "coriolis_centrifugal", m.coriolis_centrifugal, [vec(N), vec(N)]
    yield "nonlinear_effects", m.nonlinear_effects, [vec(N), vec(N)]
    yield "inverse_dynamics", m.inverse_dynamics, [vec(N), vec(N), vec(N)]
    yield "forward_dynamics", m.forward_dynamics, [vec(N), vec(N), vec(N)]
    yield "coriolis_coefficients", m.coriolis_coefficients, [vec(N)]
    yield "centrifugal_coefficients", m.centrifugal_coefficients, [vec(N)]
    yield "coriolis_centrifugal_coefficients", m.coriolis_centrifugal_coefficients, [vec(N)]
    yield "christoffel_symbols", m.christoffel_symbols, [vec(N)]
    yield "mass_matrix_derivatives", m.mass_matrix_derivatives, [vec(N)]
    yield "coriolis_matrix", m.coriolis_matrix, [vec(N), vec(N)]
    yield "kinetic_energy", m.kinetic_energy, [vec(N), vec(N)]
    yield "potential_energy", m.potential_energy, [vec(N)]
    yield "task_inertia", m.task_inertia, [vec(N), FRAME]
    yield "task_inertia_inverse", m.task_inertia_inverse, [vec(N), FRAME]
    yield "task_bias", m.task_bias, [vec(N), vec(N), FRAME]
    yield "dynamically_consistent_inverse", m.dynamically_consistent_inverse, [vec(N), FRAME]
    yield "null_space_projector", m.null_space_projector, [vec(N), FRAME]
    yield "operational_dynamics", m.operational_dynamics, [vec(N), vec(N), FRAME]
    yield "task_inertia_in_representation", m.task_inertia_in_representation, [vec(N), FRAME]
    yield "null_space_torque", lambda q, qd, p, k: m.null_space_torque(q, qd, p, k, 2.0, joint_limit_margin=0.1, joint_limit_stiffness=10.0), [vec(N), vec(N), vec(N, np.zeros(N)), vec(N, np.ones(N))]
    yield "dissipative_torque", lambda q, qd, f: m.dissipative_torque(q, qd, f, 10.0, 2.0), [vec(N), vec(N), FRAME]
    yield "dissipation_matrix", lambda q, f: m.dissipation_matrix(q, f, 10.0, 2.0), [vec(N), FRAME]
    U = np.array([0.0, 0.6, 0.8])
    POINT = np.array([0.0, 0.0, 0.1])
    yield "effective_mass", m.effective_mass, [vec(N), FRAME, vec(3, U)]
    yield "effective_mass(point)", lambda q, f, u, p: m.effective_mass(q, f, u, point=p), [vec(N), FRAME, vec(3, U), vec(3, POINT, optional=True)]
    yield "effective_inertia", m.effective_inertia, [vec(N), FRAME, vec(3, U)]
    yield "effective_inertial_property", m.effective_inertial_property, [vec(N), FRAME, vec(6, np.ones(6))]
    yield "inertial_properties", lambda q, f, p: m.inertial_properties(q, f, point=p), [vec(N), FRAME, vec(3, POINT, optional=True)]
    yield "inertial_map", lambda q, f, p: m.inertial_map(q, f, kind="angular", resolution=5, point=p), [vec(N), FRAME, vec(3, POINT, optional=True)]
    yield "inertia_ellipsoid", lambda q, f, p: m.inertia_ellipsoid(q, f, resolution=(5, 7), scale=0.01, point=p), [vec(N), FRAME, vec(3, POINT, optional=True)]
    yield "belted_ellipsoid", lambda q, f, p: m.belted_ellipsoid(q, f, kind="angular", resolution=(5, 7), point=p), [vec(N), FRAME, vec(3, POINT, optional=True)]
    yield "with_gravity_acceleration", m.with_gravity_acceleration, [vec(3, np.array([0, 0, -9.81]))]
    yield "with_scaled_inertias", m.with_scaled_inertias, [vec(N, np.ones(N))]


LAMBDA = osc.rotation_to_euler_parameters(R)
PUMA = osc.models.puma560()
PUMA_CLOSED = osc.PumaSingularities(PUMA)
Q_PUMA = np.array([0.3, 0.5, 0.1, 0.4, 0.05, 0.2])
MACRO_MINI = osc.MacroMini(PANDA, 1, "flange")
Q_RIG = np.array([0.1, -0.6, 0.4, 0.2, 0.7, -0.3, -0.2, -0.5, 0.5, 0.1, 0.6, 0.4])
OBJECT_POSE = np.eye(4)
RIG = osc.MultiArmRig.from_configuration(
    [PUMA, PUMA], [np.eye(4), np.diag([-1.0, -1.0, 1.0, 1.0]) + np.eye(4, k=3) * 0.9], ["flange", "flange"],
    Q_RIG, OBJECT_POSE, 2.0)
AUGMENTED = osc.AugmentedObject(RIG)
GRASP_POINTS = RIG.grasp_poses(Q_RIG)[:, :3, 3]
LINKAGE = osc.VirtualLinkage(2)
RIG_ZERO = np.zeros(12)
MULTI_ARM_TRACKING = osc.MultiArmTracking(RIG, 10.0, 2.0)


def updated_augmented():
    AUGMENTED.update(Q_RIG, RIG_ZERO)
    return AUGMENTED


def updated_linkage():
    LINKAGE.update(GRASP_POINTS, np.zeros(3))
    return LINKAGE


def function_calls():
    yield "representation_matrix", lambda xp, xr: osc.representation_matrix("spherical", "euler_parameters", xp, xr), [vec(3, np.array([1.0, 0.3, 1.0])), vec(4, LAMBDA)]
    yield "representation_left_inverse", lambda xp, xr: osc.representation_left_inverse("cylindrical", "euler_angles", xp, xr), [vec(3, np.array([1.0, 0.3, 1.0])), vec(3, np.array([0.1, 0.5, 0.2]))]
    yield "position_to_coordinates", lambda p: osc.position_to_coordinates(p, "spherical"), [vec(3, P)]
    yield "coordinates_to_position", lambda x: osc.coordinates_to_position(x, "cylindrical"), [vec(3, np.array([1.0, 0.3, 1.0]))]
    yield "rotation_to_coordinates", lambda r: osc.rotation_to_coordinates(r, "direction_cosines"), [mat(3, 3, R)]
    yield "coordinates_to_rotation", lambda x: osc.coordinates_to_rotation(x, "euler_parameters"), [vec(4, LAMBDA)]
    yield "rotation_to_euler_angles", osc.rotation_to_euler_angles, [mat(3, 3, R)]
    yield "euler_angles_to_rotation", osc.euler_angles_to_rotation, [vec(3, np.array([0.1, 0.5, 0.2]))]
    yield "rotation_to_euler_parameters", osc.rotation_to_euler_parameters, [mat(3, 3, R)]
    yield "euler_parameters_to_rotation", osc.euler_parameters_to_rotation, [vec(4, LAMBDA)]
    yield "axis_angle_to_euler_parameters", lambda a: osc.axis_angle_to_euler_parameters(a, 0.3), [vec(3, np.array([0, 0, 1.0]))]
    yield "axis_angle_to_rotation", lambda a: osc.axis_angle_to_rotation(a, 0.3), [vec(3, np.array([0, 0, 1.0]))]
    yield "rotation_to_direction_cosines", osc.rotation_to_direction_cosines, [mat(3, 3, R)]
    yield "rotation_vector", osc.rotation_vector, [mat(3, 3, R)]
    yield "skew", osc.skew, [vec(3, P)]
    yield "orientation_error", osc.orientation_error, [mat(3, 3, R), mat(3, 3, np.eye(3))]
    yield "angular_motion_from_euler_parameters", osc.angular_motion_from_euler_parameters, [vec(4, LAMBDA), vec(4, np.zeros(4)), vec(4, np.zeros(4))]
    yield "angular_motion_from_direction_cosines", osc.angular_motion_from_direction_cosines, [vec(9, R.T.reshape(-1)), vec(9, np.zeros(9)), vec(9, np.zeros(9))]
    yield "euler_parameter_rates", osc.euler_parameter_rates, [vec(4, LAMBDA), vec(3, P), vec(3, P)]
    yield "direction_cosine_rates", osc.direction_cosine_rates, [mat(3, 3, R), vec(3, P), vec(3, P)]
    yield "selection_matrices", lambda f, g: osc.selection_matrices([True, False, True], [True, True, False], f, g), [mat(3, 3, R, True), mat(3, 3, np.eye(3), True)]
    yield "singularities", lambda q, f: osc.singularities(PANDA, q, f), [vec(N), FRAME]
    yield "singularities(closed_form)", lambda q, f: osc.singularities(PUMA, q, f, closed_form=True), [vec(6, Q_PUMA), FRAME]
    yield "PumaSingularities.factors", PUMA_CLOSED.factors, [vec(6, Q_PUMA)]
    yield "PumaSingularities.normalized_factors", PUMA_CLOSED.normalized_factors, [vec(6, Q_PUMA)]
    yield "PumaSingularities.determinant", PUMA_CLOSED.determinant, [vec(6, Q_PUMA)]
    yield "PumaSingularities.singular_direction", lambda q, f: PUMA_CLOSED.singular_direction(PUMA, q, f, "wrist"), [vec(6, Q_PUMA), FRAME]
    yield "PumaSingularities.reduced_jacobian", lambda q, f: PUMA_CLOSED.reduced_jacobian(PUMA, q, f, ["elbow", "head"]), [vec(6, Q_PUMA), FRAME]
    yield "MacroMini", lambda f: osc.MacroMini(PANDA, 1, f), [FRAME]
    yield "MacroMini.update", MACRO_MINI.update, [vec(N)]
    yield "MultiArmRig.grasp_poses", RIG.grasp_poses, [vec(12, Q_RIG)]
    yield "MultiArmRig.closure_error", RIG.closure_error, [vec(12, Q_RIG), mat(4, 4, OBJECT_POSE)]
    yield "MultiArmRig.from_configuration", lambda q, x: osc.MultiArmRig.from_configuration([PUMA, PUMA], [np.eye(4), np.eye(4)], ["flange", 7], q, x, 2.0), [vec(12, Q_RIG), mat(4, 4, OBJECT_POSE)]
    yield "AugmentedObject.update", AUGMENTED.update, [vec(12, Q_RIG), vec(12, RIG_ZERO)]
    yield "AugmentedObject.decoupling_force", lambda f: updated_augmented().decoupling_force(f), [vec(6, np.ones(6))]
    yield "AugmentedObject.arm_torque", lambda f: updated_augmented().arm_torque(1, f), [vec(6, np.ones(6))]
    yield "AugmentedObject.minimum_effort_forces", lambda f: updated_augmented().minimum_effort_forces(f), [vec(6, np.ones(6))]
    yield "AugmentedObject.minimum_effort_torques", lambda f: updated_augmented().minimum_effort_torques(f), [vec(6, np.ones(6))]
    yield "VirtualLinkage.update", LINKAGE.update, [mat(2, 3, GRASP_POINTS), vec(3, np.zeros(3))]
    yield "VirtualLinkage.internal_forces", lambda h: updated_linkage().internal_forces(h), [vec(12, np.ones(12))]
    yield "VirtualLinkage.internal_forces(N, 6)", lambda h: updated_linkage().internal_forces(h), [mat(2, 6, np.ones((2, 6)))]
    yield "VirtualLinkage.grasp_wrenches", lambda r, t: updated_linkage().grasp_wrenches(r, t), [vec(6, np.ones(6)), vec(6, np.ones(6), True)]
    # (any number of points is valid here, so only the point and the wrench are swept)
    yield "minimum_norm_grasp_wrenches", lambda x, w: osc.minimum_norm_grasp_wrenches(GRASP_POINTS, x, w), [vec(3, np.zeros(3)), vec(6, np.ones(6))]
    yield "RapierRig", lambda q: osc.RapierRig(RIG, q), [vec(12, Q_RIG)]
    yield "RapierRig.step", lambda tau, w: osc.RapierRig(RIG, Q_RIG).step(tau, w), [vec(12, RIG_ZERO, True), vec(6, np.zeros(6), True)]


def controller_calls():
    m = PANDA
    dd = osc.DynamicDecoupling(m, "flange")
    yield "DynamicDecoupling.torque", dd.torque, [vec(N), vec(N), vec(6, np.zeros(6))]
    yield "DynamicDecoupling.torque(null)", lambda q, qd, g: dd.torque(q, qd, np.zeros(6), null_space_torque=g), [vec(N), vec(N), vec(N, None, True)]
    yield "DynamicDecoupling.set_posture", lambda p, k: dd.set_posture(p, k, 1.0), [vec(N), vec(N, np.ones(N))]
    pc = osc.PassiveController(m, "flange", 10.0, 2.0)
    yield "PassiveController.torque", pc.torque, [vec(N), vec(N), vec(3, P), mat(3, 3, R)]
    gp = osc.GoalPositionController(m, "flange", 10.0, 2.0, v_max=0.5)
    yield "GoalPositionController.torque", gp.torque, [vec(N), vec(N), vec(3, P), mat(3, 3, R)]
    tt = osc.TrajectoryTracking(m, "flange", 10.0, 2.0)
    yield "TrajectoryTracking.torque", lambda q, qd, p, v, a, r, w, wd: tt.torque(q, qd, p, v, a, r, w, wd), [vec(N), vec(N), vec(3, P), vec(3, P, True), vec(3, P, True), mat(3, 3, R), vec(3, P, True), vec(3, P, True)]
    uf = osc.UnifiedMotionForce(m, "flange", 10.0, 2.0, 0.01, 0.1, motion_axes=(True, True, False))
    yield "UnifiedMotionForce.torque", uf.torque, [vec(N), vec(N), vec(3, P), mat(3, 3, R), vec(6, np.zeros(6)), vec(6, np.zeros(6))]
    tr = osc.TwoRateController(m, "flange", 10.0, 2.0, refresh_period=3e-3, servo_period=1e-3)
    yield "TwoRateController.torque", lambda q, qd, p, r: tr.torque(q, qd, p, orientation=r), [vec(N), vec(N), vec(3, P), mat(3, 3, R)]
    tr2 = osc.TwoRateController(m, "flange", 10.0, 2.0)
    yield "TwoRateController.refresh", tr2.refresh, [vec(N)]
    th = osc.TaskHierarchy(m, [("flange", "position"), ("flange", "orientation")])
    yield "TaskHierarchy.torque", lambda q, qd, f1, f2: th.torque(q, qd, [f1, f2]), [vec(N), vec(N), vec(3, np.zeros(3)), vec(3, np.zeros(3))]
    ct = osc.ComputedTorque(m, 10.0, 2.0)
    yield "ComputedTorque.torque", ct.torque, [vec(N), vec(N), vec(N), vec(N, None, True), vec(N, None, True)]
    sa = osc.SingularityAwareController(m, "flange", 10.0, 2.0, v_max=0.5)
    yield "SingularityAwareController.torque", sa.torque, [vec(N), vec(N), vec(3, P), mat(3, 3, R)]
    yield "SingularityAwareController.set_posture", lambda p, k: sa.set_posture(p, k, 1.0), [vec(N), vec(N, np.ones(N))]
    sp = osc.SingularityAwareController(PUMA, "flange", 10.0, 2.0)
    tp = PUMA.frame_pose(Q_PUMA, "flange")
    yield "SingularityAwareController.torque(puma)", sp.torque, [vec(6, Q_PUMA), vec(6, np.zeros(6)), vec(3, tp[:3, 3]), mat(3, 3, tp[:3, :3])]
    dc = osc.DextrousCoordination(m, "flange", 3, 10.0, 2.0, mid_range_gain=1.0, dissipation=2.0, joint_limit_margin=0.2, joint_limit_stiffness=10.0)
    yield "DextrousCoordination.torque", lambda q, qd, p, v, a, r, w, wd: dc.torque(q, qd, p, v, a, r, w, wd), [vec(N), vec(N), vec(3, P), vec(3, P, True), vec(3, P, True), mat(3, 3, R), vec(3, P, True), vec(3, P, True)]
    yield "DextrousCoordination.mid_range_potential", dc.mid_range_potential, [vec(N)]
    mt = MULTI_ARM_TRACKING
    x0 = OBJECT_POSE[:3, 3]
    yield "MultiArmTracking.torque", lambda q, qd, p, v, a, r, w, wd, t: mt.torque(q, qd, p, v, a, r, w, wd, internal_forces=t), [vec(12, Q_RIG), vec(12, RIG_ZERO), vec(3, x0), vec(3, np.zeros(3), True), vec(3, np.zeros(3), True), mat(3, 3, np.eye(3)), vec(3, np.zeros(3), True), vec(3, np.zeros(3), True), vec(6, np.zeros(6), True)]
    yield "MultiArmTracking.set_posture", lambda p, k: mt.set_posture(0, p, k, 1.0), [vec(6), vec(6, np.ones(6))]
    yield "RapierRig.run", lambda p, r, t: osc.RapierRig(RIG, Q_RIG).run(0.003, mt, dict(position=p, orientation=r, internal_forces=t)), [vec(3, x0), mat(3, 3, np.eye(3)), vec(6, np.zeros(6), True)]
    pid = osc.JointPid(np.ones(N), 0.1, 0.2, dt=0.001)
    yield "JointPid.torque", pid.torque, [vec(N), vec(N), vec(N), vec(N, None, True)]


#: Arguments that accept a single number as well as an array.
SCALAR_OK = (
    "with_scaled_inertias[0]",
    "DynamicDecoupling.set_posture[1]",
    "SingularityAwareController.set_posture[1]",
    "null_space_torque[3]",
    "MultiArmTracking.set_posture[1]",
)

ALL_CALLS = list(model_calls()) + list(function_calls()) + list(controller_calls())


def good_args(args):
    return [a.good.copy() if isinstance(a.good, np.ndarray) else a.good for a in args]


@pytest.mark.parametrize("label, fn, args", ALL_CALLS, ids=[c[0] for c in ALL_CALLS])
def test_good_call_works(label, fn, args):
    fn(*good_args(args))


def cases():
    for label, fn, args in ALL_CALLS:
        for i, a in enumerate(args):
            if a.kind == "array":
                for bad_label, make in BAD_ARRAYS:
                    if a.optional and bad_label == "None":
                        continue
                    # A number is valid where it is broadcast to every joint.
                    if bad_label == "scalar" and f"{label}[{i}]".startswith(SCALAR_OK):
                        continue
                    yield f"{label}[{i}]-{bad_label}", fn, args, i, make
            else:
                for bad in BAD_FRAMES:
                    yield f"{label}[{i}]-frame={bad!r}", fn, args, i, (lambda a, bad=bad: bad)


CASES = list(cases())


@pytest.mark.parametrize("label, fn, args, index, make", CASES, ids=[c[0] for c in CASES])
def test_bad_input_raises(label, fn, args, index, make):
    values = good_args(args)
    values[index] = make(args[index])
    with pytest.raises(osc.OscError):
        fn(*values)


HUGE_CASES = [
    (f"{label}[{i}]", fn, args, i) for label, fn, args in ALL_CALLS for i, a in enumerate(args) if a.kind == "array"
]


@pytest.mark.parametrize("label, fn, args, index", HUGE_CASES, ids=[c[0] for c in HUGE_CASES])
@pytest.mark.parametrize("huge", [1e300, -1e300, 1e154])
def test_huge_values_error_or_finite(label, fn, args, index, huge):
    values = good_args(args)
    values[index] = np.full(args[index].shape, huge)
    try:
        result = fn(*values)
    except osc.OscError:
        return
    flat = []

    def collect(r):
        if isinstance(r, dict):
            for v in r.values():
                collect(v)
        elif isinstance(r, (tuple, list)):
            for v in r:
                collect(v)
        elif isinstance(r, (np.ndarray, float, int)):
            flat.append(np.asarray(r, dtype=float).ravel())

    collect(result)
    if flat:
        assert np.all(np.isfinite(np.concatenate(flat))), label


@pytest.mark.parametrize(
    "make",
    [
        lambda: osc.DynamicDecoupling(PANDA, "nope"),
        lambda: osc.DynamicDecoupling(PANDA, None),
        lambda: osc.DynamicDecoupling(PANDA, "flange", task="knee"),
        lambda: osc.DynamicDecoupling(PANDA, "flange", singularity_threshold=-1.0),
        lambda: osc.DynamicDecoupling(PANDA, "flange", estimate=osc.models.ur5()),
        lambda: osc.PassiveController(PANDA, "flange", -1.0, 1.0),
        lambda: osc.PassiveController(PANDA, "flange", np.nan, 1.0),
        lambda: osc.PassiveController(PANDA, "flange", 1.0, 1.0, orientation_error="nope"),
        lambda: osc.GoalPositionController(PANDA, "flange", 1.0, 1.0, v_max=-1.0),
        lambda: osc.GoalPositionController(PANDA, "flange", 1.0, 1.0, omega_max=np.nan),
        lambda: osc.TrajectoryTracking(PANDA, "flange", 1.0, np.inf),
        lambda: osc.UnifiedMotionForce(PANDA, "flange", 1.0, 1.0, -1.0, 1.0),
        lambda: osc.UnifiedMotionForce(PANDA, "flange", 1.0, 1.0, 1.0, 1.0, motion_axes=(True,)),
        lambda: osc.UnifiedMotionForce(PANDA, "flange", 1.0, 1.0, 1.0, 1.0, force_frame=np.ones((3, 3))),
        lambda: osc.UnifiedMotionForce(PANDA, "flange", 1.0, 1.0, 1.0, 1.0, attachment="wall"),
        lambda: osc.UnifiedMotionForce(PANDA, "flange", 1.0, 1.0, 1.0, 1.0, damping="viscous"),
        lambda: osc.TwoRateController(PANDA, "nope", 1.0, 1.0),
        lambda: osc.TaskHierarchy(PANDA, []),
        lambda: osc.TaskHierarchy(PANDA, [("flange", "pose", 3)]),
        lambda: osc.TaskHierarchy(PANDA, None),
        lambda: osc.ComputedTorque(PANDA, [1.0, 2.0], 1.0),
        lambda: osc.ComputedTorque(PANDA, "a", 1.0),
        lambda: osc.ComputedTorque(PANDA, 1.0, -1.0),
        lambda: osc.SingularityAwareController(PANDA, "nope", 1.0, 1.0),
        lambda: osc.SingularityAwareController(PANDA, "flange", 1.0, 1.0, threshold=0.0),
        lambda: osc.SingularityAwareController(PANDA, "flange", 1.0, 1.0, threshold=1.0),
        lambda: osc.SingularityAwareController(PANDA, "flange", 1.0, 1.0, length_scale=-0.5),
        lambda: osc.SingularityAwareController(PANDA, "flange", 1.0, 1.0, closed_form=True),
        lambda: osc.SingularityAwareController(PANDA, "flange", 1.0, 1.0, band=1.5),
        lambda: osc.SingularityAwareController(PANDA, "flange", 1.0, 1.0, task="knee"),
        lambda: osc.singularities(PANDA, Q, "flange", threshold=0.0),
        lambda: osc.singularities(PANDA, Q, "flange", threshold=1.0),
        lambda: osc.singularities(PANDA, Q, "flange", length_scale=0.0),
        lambda: osc.singularities(PANDA, Q, "flange", closed_form=True),
        lambda: osc.PumaSingularities(PANDA),
        lambda: osc.MacroMini(PANDA, 0, "flange"),
        lambda: osc.MacroMini(PANDA, 7, "flange"),
        lambda: osc.MacroMini(PANDA, -1, "flange"),
        lambda: osc.MacroMini(PANDA, 2, "flange"),
        lambda: osc.MacroMini(PANDA, 5, "flange", task="position"),
        lambda: osc.MacroMini(PANDA, None, "flange"),
        lambda: osc.MacroMini(PANDA, 1.5, "flange"),
        lambda: osc.MacroMini(PANDA, "knee", "flange"),
        lambda: osc.MacroMini(PANDA, 1, "flange", task="knee"),
        lambda: osc.MacroMini(PANDA, 1, "flange").inertia(),
        lambda: osc.MacroMini(PANDA, 1, "flange", task="position").block("linear"),
        lambda: osc.MacroMini.three_dof_example(0.0, 1.0, 1.0),
        lambda: osc.MacroMini.three_dof_example(1.0, np.nan, 1.0),
        lambda: PUMA_CLOSED.singular_direction(PUMA, Q_PUMA, "flange", None),
        lambda: PUMA_CLOSED.singular_direction(PUMA, Q_PUMA, "flange", "shoulder"),
        lambda: PUMA_CLOSED.reduced_jacobian(PUMA, Q_PUMA, "flange", [None]),
        lambda: osc.DextrousCoordination(PANDA, "flange", 0, 1.0, 1.0),
        lambda: osc.DextrousCoordination(PANDA, "flange", 7, 1.0, 1.0),
        lambda: osc.DextrousCoordination(PANDA, "flange", -2, 1.0, 1.0),
        lambda: osc.DextrousCoordination(PANDA, "flange", "3", 1.0, 1.0),
        lambda: osc.DextrousCoordination(PANDA, "nope", 3, 1.0, 1.0),
        lambda: osc.DextrousCoordination(PANDA, "flange", 3, 1.0, 1.0, mid_range_gain=-1.0),
        lambda: osc.DextrousCoordination(PANDA, "flange", 3, 1.0, 1.0, dissipation=np.inf),
        lambda: osc.DextrousCoordination(PANDA, "flange", 3, 1.0, 1.0, gradient="steepest"),
        lambda: osc.DextrousCoordination(PANDA, "flange", 3, 1.0, 1.0, working_lower=[0.0] * 4),
        lambda: osc.DextrousCoordination(PANDA, "flange", 3, 1.0, 1.0, working_lower=[0.0] * 3, working_upper=[1.0] * 3),
        lambda: osc.DextrousCoordination(PANDA, "flange", 3, 1.0, 1.0, working_lower=[1.0] * 4, working_upper=[0.0] * 4),
        lambda: osc.DextrousCoordination(PANDA, "flange", 3, 1.0, 1.0, joint_limit_margin=-0.1),
        lambda: osc.DextrousCoordination(PANDA, "flange", 3, 1.0, 1.0, task="knee"),
        lambda: osc.scenarios.macro_mini_coordination(step=[np.nan, 0.0, 0.0]),
        lambda: osc.scenarios.macro_mini_coordination(circle_radius=-0.1),
        lambda: osc.scenarios.macro_mini_coordination(gradient="steepest"),
        lambda: osc.JointPid([1.0, 2.0], [1.0], 0.0),
        lambda: osc.JointPid([1.0], [0.0], [0.0], output_limit=-1.0),
        lambda: osc.Model.from_dh([(0, 0, 0, 0)], gravity_acceleration=[np.nan, 0, 0]),
        lambda: osc.models.load("panda", gravity_acceleration="down"),
        lambda: osc.Model.from_urdf_string(osc.models.urdf("ur5"), gravity_acceleration=[0, 0]),
        lambda: PANDA.with_singularity_threshold(0.0),
        lambda: PANDA.with_singularity_threshold(np.nan),
        lambda: PANDA.with_singularity_threshold("small"),
        lambda: PANDA.task_inertia(Q, "flange", singularity_threshold="small"),
        lambda: PANDA.task_inertia(Q, "flange", singularity_threshold=True),
        lambda: PANDA.task_bias(Q, Q, "flange", singularity_threshold=-1.0),
        lambda: PANDA.operational_dynamics(Q, Q, "flange", singularity_threshold=[1e-6]),
        lambda: PANDA.inverse_kinematics("flange", np.eye(3), Q),
        lambda: PANDA.pose_coordinates(Q, "flange", "polar"),
        lambda: PANDA.pose_coordinates(Q, "flange", "cartesian", "rodrigues"),
        lambda: PANDA.pose_coordinates(Q, "flange", 3),
        lambda: osc.representation_matrix("cartesian", "euler_parameters", [0, 0, 0], [1, 0, 0]),
        lambda: PANDA.jacobian(Q, "flange", out=np.empty((6, 6))),
        lambda: PANDA.jacobian(Q, "flange", out="out"),
        lambda: PANDA.mass_matrix(Q, out=np.empty((7, 7), dtype=np.int64)),
        lambda: osc.MultiArmTracking(RIG, -1.0, 1.0),
        lambda: osc.MultiArmTracking(RIG, 1.0, 1.0, kv_rot=np.nan),
        lambda: osc.MultiArmTracking(RIG, 1.0, 1.0, distribution="equal"),
        lambda: osc.MultiArmTracking(RIG, 1.0, 1.0, orientation_error="nope"),
        lambda: osc.VirtualLinkage(1),
        lambda: osc.VirtualLinkage(-2),
        lambda: osc.VirtualLinkage(2).grasp_matrix,
        lambda: osc.AugmentedObject(RIG).inertia,
        lambda: osc.RapierRig(RIG, Q_RIG, dt=-1.0),
        lambda: osc.RapierRig(RIG, Q_RIG, substeps=0),
        lambda: osc.RapierRig(RIG, Q_RIG, substeps=True),
        lambda: osc.RapierRig(RIG, Q_RIG, torque_refresh="sometimes"),
        lambda: osc.RapierRig(RIG, Q_RIG).step(steps=-1),
        lambda: osc.minimum_norm_grasp_wrenches(np.zeros(3), np.zeros(3), np.ones(6)),
        lambda: osc.minimum_norm_grasp_wrenches(np.full((2, 3), np.nan), np.zeros(3), np.ones(6)),
        lambda: osc.minimum_norm_grasp_wrenches(np.zeros((2, 4)), np.zeros(3), np.ones(6)),
    ],
)
def test_bad_constructor_and_option_arguments(make):
    with pytest.raises(osc.OscError):
        make()


def test_pyo3_scalar_parameters_raise_type_error():
    """Plain scalar parameters are parsed by pyo3: a wrong type is a TypeError (still an
    exception, never a crash)."""
    with pytest.raises(TypeError):
        osc.PassiveController(PANDA, "flange", "stiff", 1.0)
    with pytest.raises(TypeError):
        PANDA.inverse_kinematics("flange", T, Q, max_iterations="many")


def test_state_survives_errors():
    """A failed call leaves the model usable and its results unchanged."""
    m = osc.models.panda()
    ref = m.mass_matrix(Q)
    for bad in (np.full(N, np.nan), "x", np.zeros(3)):
        with pytest.raises(osc.OscError):
            m.mass_matrix(bad)
    np.testing.assert_array_equal(m.mass_matrix(Q), ref)


def test_out_array_is_unchanged_when_the_result_is_not_finite():
    """A result that overflows raises and leaves the caller's `out=` array as it was."""
    m = osc.models.panda()
    huge = np.full(N, 1e200)  # finite input, b(q, q̇) ~ q̇² overflows
    for call, shape in (
        (lambda out: m.inverse_dynamics(Q, huge, np.zeros(N), out=out), (N,)),
        (lambda out: m.nonlinear_effects(Q, huge, out=out), (N,)),
    ):
        out = np.arange(float(np.prod(shape))).reshape(shape)
        before = out.copy()
        with pytest.raises(osc.OscError, match="finite"):
            call(out)
        np.testing.assert_array_equal(out, before)
    # and a good call still writes it.
    out = np.zeros(N)
    m.inverse_dynamics(Q, np.zeros(N), np.zeros(N), out=out)
    np.testing.assert_allclose(out, m.gravity_torques(Q), atol=1e-12)


def test_messages_name_the_argument_and_the_actual_problem():
    m = osc.models.panda()
    q = np.zeros(N)
    cases = [
        (lambda: m.jacobian(q, -1), "`frame` index must be ≥ 0 (frames are numbered from 0), got -1"),
        (lambda: m.task_inertia(q, "flange", task=np.zeros((6, 2))), "shape (any, 6), got an array of shape (6, 2)"),
        (lambda: osc.PassiveController(m, "flange", -1e300, 1.0), "got -1e300"),
        (lambda: osc.rotation_vector(np.zeros((3, 3))), "`r`: not a rotation matrix"),
    ]
    for call, message in cases:
        with pytest.raises(osc.OscError) as info:
            call()
        assert message in str(info.value), str(info.value)
        assert len(str(info.value)) < 300, str(info.value)
