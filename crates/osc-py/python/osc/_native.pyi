"""Type stubs of the native extension ``osc._native`` (re-exported by ``osc``).

Conventions: q, q̇, τ have the model's dof n, in the order of ``Model.joint_names``; Jacobians
are 6 × n with rows [v; ω] (linear first) in the base frame; rotation matrices are 3 × 3 with
the frame axes as columns; every array argument accepts anything ``numpy.asarray(x,
dtype=float)`` accepts for real numbers; every result is a new C-ordered float64 array unless
``out=`` (a float64, C-contiguous, writeable array of the result's shape) is given, which is
then filled and returned. Errors raise :class:`OscError` (a ``ValueError``).
"""

import os
from typing import Any, Callable, Dict, List, Literal, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

Array = npt.NDArray[np.float64]
ArrayLike = npt.ArrayLike
#: A frame name (see ``Model.frame_names``) or frame index.
Frame = Union[str, int]
#: "pose" (m = 6), "position" (m = 3, the v rows), "orientation" (m = 3, the ω rows), or an
#: (m, 6) array of orthonormal rows S selecting directions of [v; ω] (task Jacobian S J0).
TaskSpec = Union[str, ArrayLike, None]
#: "cartesian", "cylindrical" (ρ, θ, z) or "spherical" (ρ, θ, φ).
PositionRep = str
#: "direction_cosines" (9), "euler_angles" (ZXZ, 3) or "euler_parameters" (4).
OrientationRep = str
#: "rk4", "semi_implicit_euler" or "symplectic_euler".
Integrator = str
#: The damping threshold in (0, 1) on σ_min/σ_max of Λ⁻¹ below which Λ is the damped inverse,
#: or None for the exact inverse (a singular Λ⁻¹ raises). Omitted (or ``...``): the model's
#: setting ``Model.singularity_threshold``.
SingularityThreshold = Optional[float]
#: Every controller class: each runs in `Simulator.run` / `RapierSimulator.run`.
Controller = Union[
    "PassiveController",
    "DynamicDecoupling",
    "GoalPositionController",
    "TrajectoryTracking",
    "UnifiedMotionForce",
    "TwoRateController",
    "TaskHierarchy",
    "SingularityAwareController",
    "DextrousCoordination",
    "ComputedTorque",
    "JointPid",
]
#: "elbow", "wrist" or "head": the three basic singularities of the PUMA 560 (Fig. 5.4).
PumaSingularity = str

__version__: str

class OscError(ValueError):
    """Error raised by osc: bad input (shape, dtype, NaN/inf, unknown frame, invalid
    argument), a singular configuration or matrix, or a model that cannot be built."""

class Model:
    """An immutable robot model (kinematic tree, inertias, rotor inertias, limits, frames,
    gravity acceleration, singularity threshold) with hidden workspaces reused by every method.
    Build it with ``Model.from_urdf``, ``Model.from_urdf_string``, ``Model.from_dh`` or
    ``osc.models.<name>()``; ``with_*`` methods return modified copies. A model may be shared
    by Python threads; inverse kinematics, the Christoffel forms and the operational-space
    calls of models with 24 or more dof release the GIL."""

    # -- construction ---------------------------------------------------------------------
    @staticmethod
    def from_urdf(
        path: Union[str, os.PathLike[str]],
        *,
        strict: bool = False,
        gravity_acceleration: Optional[ArrayLike] = None,
    ) -> "Model":
        """Loads a URDF file (revolute, continuous, prismatic and fixed joints; Drake-style
        rotor inertias; meshes ignored); ``gravity_acceleration`` g0 defaults to (0, 0, -9.81)."""
    @staticmethod
    def from_urdf_string(
        xml: str, *, strict: bool = False, gravity_acceleration: Optional[ArrayLike] = None
    ) -> "Model":
        """Loads URDF text."""
    @staticmethod
    def from_dh(
        rows: Sequence[Union[Sequence[float], Dict[str, Any]]],
        *,
        convention: Optional[str] = "modified",
        tool: Optional[ArrayLike] = None,
        name: Optional[str] = "dh_robot",
        gravity_acceleration: Optional[ArrayLike] = None,
        strict: bool = False,
    ) -> "Model":
        """A serial chain from a modified (Craig, default) or standard (Paul) DH table; rows
        are 4-tuples (modified: alpha = alpha_(i-1), a = a_(i-1), d, theta; standard: d, a,
        alpha, theta) or dicts with kinematic keys, ``type``, ``mass``, ``com``, ``inertia``,
        ``rotor_inertia``, ``gear_ratio``, ``lower``, ``upper``, ``velocity``, ``effort``."""
    def copy(self) -> "Model":
        """A copy (seldom needed: models are immutable and thread-safe)."""
    def __copy__(self) -> "Model": ...
    def __deepcopy__(self, memo: Any) -> "Model": ...
    def with_gravity_acceleration(self, gravity_acceleration: ArrayLike) -> "Model":
        """A copy with another gravity acceleration g0 (3, base frame)."""
    def with_singularity_threshold(self, singularity_threshold: Optional[float]) -> "Model":
        """A copy whose operational-space calls use ``singularity_threshold`` (in (0, 1), or
        None for the exact inverse) when they are not given one."""
    def with_scaled_inertias(self, scale: Union[float, ArrayLike]) -> "Model":
        """A copy with every link inertia scaled (a number or n factors): an estimate model."""

    # -- attributes -----------------------------------------------------------------------
    @property
    def name(self) -> str: ...
    @property
    def warnings(self) -> List[str]:
        """What the loader changed or interpreted (repaired inertias, mimic joints)."""
    @property
    def dof(self) -> int:
        """Number of degrees of freedom n."""
    @property
    def joint_names(self) -> List[str]:
        """Joint names in the order of q."""
    @property
    def joint_types(self) -> List[str]:
        """"revolute" or "prismatic" per joint."""
    @property
    def parents(self) -> List[int]:
        """Parent body per body (-1: base)."""
    @property
    def frame_names(self) -> List[str]:
        """Every frame (every URDF link), in index order."""
    @property
    def frame_bodies(self) -> List[int]:
        """The body carrying each frame (-1: base)."""
    @property
    def lower_limits(self) -> Array: ...
    @property
    def upper_limits(self) -> Array: ...
    @property
    def velocity_limits(self) -> Array: ...
    @property
    def effort_limits(self) -> Array: ...
    @property
    def armature(self) -> Array:
        """Link-side rotor inertias G² J_m (n)."""
    @property
    def damping(self) -> Array: ...
    @property
    def friction(self) -> Array: ...
    @property
    def total_mass(self) -> float: ...
    @property
    def link_masses(self) -> Array: ...
    @property
    def gravity_acceleration(self) -> Array:
        """The gravity acceleration g0 in the base frame (3, m/s²); read-only."""
    @property
    def singularity_threshold(self) -> Optional[float]:
        """The default ``singularity_threshold`` of the operational-space calls (1e-6 unless
        set by ``with_singularity_threshold``; None: exact inverse); read-only."""
    def has_frame(self, name: str) -> bool: ...
    def frame_index(self, name: str) -> int: ...
    def frame_placement(self, frame: Frame) -> Array:
        """Placement (4 × 4) of the frame in its body frame."""

    # -- kinematics -----------------------------------------------------------------------
    def frame_pose(self, q: ArrayLike, frame: Frame, *, out: Optional[Array] = None) -> Array:
        """T_0f(q), 4 × 4."""
    def frame_position(
        self, q: ArrayLike, frame: Frame, *, out: Optional[Array] = None
    ) -> Array:
        """Origin of the frame (3)."""
    def frame_rotation(
        self, q: ArrayLike, frame: Frame, *, out: Optional[Array] = None
    ) -> Array:
        """Orientation of the frame (3 × 3)."""
    def frame_poses(self, q: ArrayLike, *, out: Optional[Array] = None) -> Array:
        """Every frame pose, (F, 4, 4)."""
    def jacobian(
        self,
        q: ArrayLike,
        frame: Frame,
        *,
        task: TaskSpec = None,
        out: Optional[Array] = None,
    ) -> Array:
        """Basic Jacobian J0 (6 × n, rows [v; ω], base frame), or its task rows (m × n)."""
    def point_jacobian(
        self, q: ArrayLike, frame: Frame, point: ArrayLike, *, out: Optional[Array] = None
    ) -> Array:
        """Basic Jacobian (6 × n) of the point with coordinates ``point`` in ``frame``."""
    def jacobian_dot_qdot(
        self,
        q: ArrayLike,
        qd: ArrayLike,
        frame: Frame,
        *,
        task: TaskSpec = None,
        out: Optional[Array] = None,
    ) -> Array:
        """J̇(q, q̇) q̇ (6, or m with ``task``)."""
    def frame_velocity(
        self, q: ArrayLike, qd: ArrayLike, frame: Frame, *, out: Optional[Array] = None
    ) -> Array:
        """[v; ω] = J0 q̇ (6)."""
    def pose_coordinates(
        self,
        q: ArrayLike,
        frame: Frame,
        position_rep: Optional[PositionRep] = None,
        orientation_rep: Optional[OrientationRep] = None,
    ) -> Array:
        """x = G(q) = (x_p; x_r) (3 + m_r); defaults Cartesian and Euler parameters."""
    def representation_jacobian(
        self,
        q: ArrayLike,
        frame: Frame,
        position_rep: Optional[PositionRep] = None,
        orientation_rep: Optional[OrientationRep] = None,
    ) -> Array:
        """J = E(x) J0 ((3 + m_r) × n)."""
    def inverse_kinematics(
        self,
        frame: Frame,
        target: ArrayLike,
        q0: ArrayLike,
        *,
        posture: Optional[ArrayLike] = None,
        max_iterations: int = 200,
        position_tolerance: float = 1e-10,
        orientation_tolerance: float = 1e-10,
        damping: Optional[float] = None,
    ) -> Tuple[Array, Dict[str, float]]:
        """q with frame_pose(q, frame) = target (4 × 4), and convergence info. Releases the GIL."""

    # -- dynamics -------------------------------------------------------------------------
    def mass_matrix(self, q: ArrayLike, *, out: Optional[Array] = None) -> Array:
        """A(q) (n × n), rotor inertias included (CRBA)."""
    def mass_matrix_inverse(self, q: ArrayLike, *, out: Optional[Array] = None) -> Array:
        """A(q)⁻¹ (n × n) from the LᵀDL factor."""
    def gravity_torques(self, q: ArrayLike, *, out: Optional[Array] = None) -> Array:
        """The gravity torques g(q) (n)."""
    def coriolis_centrifugal(
        self, q: ArrayLike, qd: ArrayLike, *, out: Optional[Array] = None
    ) -> Array:
        """b(q, q̇) (n), the centrifugal and Coriolis torques (without gravity)."""
    def nonlinear_effects(
        self, q: ArrayLike, qd: ArrayLike, *, out: Optional[Array] = None
    ) -> Array:
        """b(q, q̇) + g(q) (n) (RNEA at q̈ = 0)."""
    def inverse_dynamics(
        self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike, *, out: Optional[Array] = None
    ) -> Array:
        """Γ = A q̈ + b + g (n) (RNEA)."""
    def forward_dynamics(
        self, q: ArrayLike, qd: ArrayLike, tau: ArrayLike, *, out: Optional[Array] = None
    ) -> Array:
        """q̈ = A⁻¹(Γ − b − g) (n) (ABA)."""
    def coriolis_coefficients(self, q: ArrayLike) -> Array:
        """B (n × n(n−1)/2) of eq. 3.17: b = B[q̇q̇] + C[q̇²] (eq. 3.16). Releases the GIL."""
    def centrifugal_coefficients(self, q: ArrayLike) -> Array:
        """C (n × n) of eq. 3.18: b = B[q̇q̇] + C[q̇²] (eq. 3.16). Releases the GIL."""
    def coriolis_centrifugal_coefficients(self, q: ArrayLike) -> Array:
        """B (n × n(n+1)/2) of eq. 4.13: b = B[q̇q̇] with products j ≤ k. Releases the GIL."""
    def christoffel_symbols(self, q: ArrayLike) -> Array:
        """b_i,jk as an (n, n, n) array [i, j, k]. Releases the GIL."""
    def mass_matrix_derivatives(self, q: ArrayLike) -> Array:
        """∂A/∂q_k as an (n, n, n) array [k, i, j]. Releases the GIL."""
    def coriolis_matrix(self, q: ArrayLike, qd: ArrayLike) -> Array:
        """C(q, q̇) (n × n) with b = C q̇, Ȧ − 2C skew-symmetric. Releases the GIL."""
    def kinetic_energy(self, q: ArrayLike, qd: ArrayLike) -> float: ...
    def potential_energy(self, q: ArrayLike) -> float: ...

    # -- operational space ----------------------------------------------------------------
    def task_inertia(
        self,
        q: ArrayLike,
        frame: Frame,
        *,
        task: TaskSpec = None,
        singularity_threshold: SingularityThreshold = ...,
        out: Optional[Array] = None,
    ) -> Array:
        """Λ = (J A⁻¹ Jᵀ)⁻¹ (6 × 6, Λ0; m × m with ``task``); damped near singularities
        unless the threshold (the model's ``singularity_threshold`` by default) is None."""
    def task_inertia_inverse(
        self,
        q: ArrayLike,
        frame: Frame,
        *,
        task: TaskSpec = None,
        method: Optional[str] = None,
        out: Optional[Array] = None,
    ) -> Array:
        """Λ⁻¹ = J A⁻¹ Jᵀ (m × m)."""
    def task_bias(
        self,
        q: ArrayLike,
        qd: ArrayLike,
        frame: Frame,
        *,
        task: TaskSpec = None,
        singularity_threshold: SingularityThreshold = ...,
    ) -> Tuple[Array, Array]:
        """(μ, p): μ = J̄ᵀ b − Λ J̇q̇, p = J̄ᵀ g (m each)."""
    def dynamically_consistent_inverse(
        self,
        q: ArrayLike,
        frame: Frame,
        *,
        task: TaskSpec = None,
        singularity_threshold: SingularityThreshold = ...,
        out: Optional[Array] = None,
    ) -> Array:
        """J̄ = A⁻¹ Jᵀ Λ (n × m)."""
    def null_space_projector(
        self,
        q: ArrayLike,
        frame: Frame,
        *,
        task: TaskSpec = None,
        singularity_threshold: SingularityThreshold = ...,
        out: Optional[Array] = None,
    ) -> Array:
        """Nᵀ = I − Jᵀ J̄ᵀ (n × n)."""
    def operational_dynamics(
        self,
        q: ArrayLike,
        qd: ArrayLike,
        frame: Frame,
        *,
        task: TaskSpec = None,
        singularity_threshold: SingularityThreshold = ...,
    ) -> Dict[str, Any]:
        """Keys named as the methods returning the same arrays: jacobian (J),
        jacobian_dot_qdot (J̇q̇), task_inertia (Λ), task_inertia_inverse (Λ⁻¹),
        dynamically_consistent_inverse (J̄), null_space_projector (Nᵀ); the forces of
        ``task_bias``: coriolis_centrifugal_force (μ), gravity_force (p); and conditioning (a
        dict: regularized, reciprocal_condition_estimate, eigenvalue_range)."""
    def task_inertia_in_representation(
        self,
        q: ArrayLike,
        frame: Frame,
        position_rep: Optional[PositionRep] = None,
        orientation_rep: Optional[OrientationRep] = None,
        *,
        singularity_threshold: SingularityThreshold = ...,
    ) -> Array:
        """Λ(x) = E⁺ᵀ Λ0 E⁺ ((3 + m_r) × (3 + m_r), eq. 4.45)."""

    # -- redundancy -------------------------------------------------------------------------
    def null_space_torque(
        self,
        q: ArrayLike,
        qd: ArrayLike,
        posture: ArrayLike,
        stiffness: Union[float, ArrayLike],
        damping: float,
        *,
        joint_limit_margin: Optional[float] = None,
        joint_limit_stiffness: float = 0.0,
        out: Optional[Array] = None,
    ) -> Array:
        """Γ0 = −A(∇V0 + k_vq q̇) (n) of a posture potential (+ joint-limit band)."""
    def dissipative_torque(
        self,
        q: ArrayLike,
        qd: ArrayLike,
        frame: Frame,
        k_v: float,
        k_vq: float,
        *,
        task: TaskSpec = None,
        singularity_threshold: SingularityThreshold = ...,
    ) -> Array:
        """Γ_dis = −k_v JᵀΛJ q̇ + Nᵀ(−k_vq A q̇) = −D q̇ (n)."""
    def dissipation_matrix(
        self,
        q: ArrayLike,
        frame: Frame,
        k_v: float,
        k_vq: float,
        *,
        task: TaskSpec = None,
        singularity_threshold: SingularityThreshold = ...,
    ) -> Array:
        """D = (k_v − k_vq) JᵀΛJ + k_vq A (n × n)."""

    # -- inertial properties (chapter 6) --------------------------------------------------
    def effective_mass(
        self, q: ArrayLike, frame: Frame, u: ArrayLike, *, point: Optional[ArrayLike] = None
    ) -> float:
        """m_u = 1/(uᵀ Λ_v⁻¹ u) (eq. 6.3, kg) at the frame origin (or ``point``, frame
        coordinates) along ``u`` (base frame, normalised). Raises OscError for a zero ``u``
        or where the point cannot accelerate along u."""
    def effective_inertia(self, q: ArrayLike, frame: Frame, u: ArrayLike) -> float:
        """I_u = 1/(uᵀ Λ_ω⁻¹ u) (eq. 6.4, kg m²) about ``u`` (base frame, normalised)."""
    def effective_inertial_property(
        self, q: ArrayLike, frame: Frame, w: ArrayLike, *, point: Optional[ArrayLike] = None
    ) -> float:
        """σ_w = 1/(wᵀ Λ0⁻¹ w) (eq. 6.5) along the 6-vector ``w`` ([v; ω], normalised)."""
    def inertial_properties(
        self, q: ArrayLike, frame: Frame, *, point: Optional[ArrayLike] = None
    ) -> Dict[str, Any]:
        """Λ0⁻¹ and its blocks: keys ``inertia_inverse`` (6 × 6), ``linear_inertia_inverse``
        Λ_v⁻¹, ``angular_inertia_inverse`` Λ_ω⁻¹, ``coupling`` Λ̄_vω, ``linear_inertia`` Λ_v,
        ``angular_inertia`` Λ_ω (3 × 3 each), ``mass_extremes`` / ``inertia_extremes``
        (dicts: minimum, minimum_direction, maximum, maximum_direction, values, directions)
        and ``point`` (3, base frame)."""
    def inertial_map(
        self,
        q: ArrayLike,
        frame: Frame,
        *,
        kind: Optional[Literal["linear", "angular"]] = None,
        resolution: Union[int, Tuple[int, int], None] = None,
        point: Optional[ArrayLike] = None,
    ) -> Tuple[Array, Array]:
        """(directions (rows, cols, 3), values (rows, cols)): m_u (linear, default) or I_u
        (angular) over a latitude/longitude grid of unit directions (default 19 × 37)."""
    def inertia_ellipsoid(
        self,
        q: ArrayLike,
        frame: Frame,
        *,
        kind: Optional[Literal["linear", "angular"]] = None,
        resolution: Union[int, Tuple[int, int], None] = None,
        scale: Optional[float] = None,
        point: Optional[ArrayLike] = None,
    ) -> Array:
        """The ellipsoid vᵀ Λ⁻¹ v = 1 as (rows, cols, 3) world vertices point + scale √m_u u
        (radius √m_u along u)."""
    def belted_ellipsoid(
        self,
        q: ArrayLike,
        frame: Frame,
        *,
        kind: Optional[Literal["linear", "angular"]] = None,
        resolution: Union[int, Tuple[int, int], None] = None,
        scale: Optional[float] = None,
        point: Optional[ArrayLike] = None,
    ) -> Array:
        """The belted ellipsoid wᵀ Λ⁻¹ w / √(wᵀ w) = 1 (eq. 6.8) as (rows, cols, 3) world
        vertices point + scale m_u u (radius m_u along u)."""

# -- representations ----------------------------------------------------------------------
def representation_matrix(
    position_rep: PositionRep, orientation_rep: OrientationRep, x_p: ArrayLike, x_r: ArrayLike
) -> Array:
    """E(x) = diag(E_p, E_r), (3 + m_r) × 6: ẋ = E [v; ω]."""

def representation_left_inverse(
    position_rep: PositionRep, orientation_rep: OrientationRep, x_p: ArrayLike, x_r: ArrayLike
) -> Array:
    """E⁺(x), 6 × (3 + m_r): [v; ω] = E⁺ ẋ."""

def position_to_coordinates(p: ArrayLike, rep: Optional[PositionRep] = None) -> Array: ...
def coordinates_to_position(x_p: ArrayLike, rep: Optional[PositionRep] = None) -> Array: ...
def rotation_to_coordinates(r: ArrayLike, rep: OrientationRep) -> Array: ...
def coordinates_to_rotation(x_r: ArrayLike, rep: OrientationRep) -> Array: ...
def rotation_to_euler_angles(r: ArrayLike) -> Array:
    """ZXZ Euler angles (ψ, θ, φ); raises at θ = 0, π."""

def euler_angles_to_rotation(angles: ArrayLike) -> Array: ...
def rotation_to_euler_parameters(r: ArrayLike) -> Array:
    """Euler parameters (λ0, λ1, λ2, λ3), λ0 ≥ 0."""

def euler_parameters_to_rotation(lambda_: ArrayLike) -> Array: ...
def axis_angle_to_euler_parameters(axis: ArrayLike, angle: float) -> Array: ...
def axis_angle_to_rotation(axis: ArrayLike, angle: float) -> Array: ...
def rotation_to_direction_cosines(r: ArrayLike) -> Array: ...
def rotation_vector(r: ArrayLike) -> Array:
    """θ u with exp(θ û) = r."""

def skew(v: ArrayLike) -> Array: ...
def orientation_error(r: ArrayLike, r_d: ArrayLike, kind: Optional[str] = None) -> Array:
    """δΦ with R = exp(δΦ̂) R_d: "euler_parameters" (default), "direction_cosines", "exact"."""

def angular_motion_from_euler_parameters(
    lambda_d: ArrayLike, lambda_dot: ArrayLike, lambda_ddot: ArrayLike
) -> Tuple[Array, Array]:
    """(ω_d, ω̇_d) from (λ_d, λ̇_d, λ̈_d)."""

def angular_motion_from_direction_cosines(
    x_rd: ArrayLike, x_rd_dot: ArrayLike, x_rd_ddot: ArrayLike
) -> Tuple[Array, Array]:
    """(ω_d, ω̇_d) from (x_rd, ẋ_rd, ẍ_rd) (9 each)."""

def euler_parameter_rates(
    lambda_: ArrayLike, omega: ArrayLike, omega_dot: ArrayLike
) -> Tuple[Array, Array]:
    """(λ̇, λ̈) of λ moving with (ω, ω̇)."""

def direction_cosine_rates(
    r: ArrayLike, omega: ArrayLike, omega_dot: ArrayLike
) -> Tuple[Array, Array]:
    """(ẋ_r, ẍ_r) (9 each) of r moving with (ω, ω̇)."""

def selection_matrices(
    motion_axes: Sequence[bool],
    rotation_axes: Sequence[bool],
    force_frame: Optional[ArrayLike] = None,
    moment_frame: Optional[ArrayLike] = None,
) -> Tuple[Array, Array]:
    """(Ω, Ω̄), 6 × 6 each (eq. 4.39-4.40)."""

# -- bundled models -----------------------------------------------------------------------
def bundled_model(name: str, *, gravity_acceleration: Optional[ArrayLike] = None) -> Model: ...
def bundled_model_names() -> List[Tuple[str, str]]: ...
def bundled_urdf(name: str) -> str: ...

# -- singular configurations (§5.2) ------------------------------------------------------------
def singularities(
    model: Model,
    q: ArrayLike,
    frame: Frame,
    *,
    task: TaskSpec = None,
    length_scale: float = 0.5,
    threshold: float = 0.05,
    closed_form: bool = False,
) -> Dict[str, Any]:
    """The singular directions at q (§5.2.1-5.2.2, eq. 5.15-5.16), one call: the SVD of
    W J (W = diag(I, L I), L = `length_scale`), the directions with σ_i/σ_max ≤ η
    (`threshold`) paired with null motions and classified Type 1 / Type 2; with
    `closed_form=True` (PUMA 560 models only) the closed-form locks of eq. 5.15 whose
    normalised factor |s_i| ≤ η.

    Returns a dict: count, singular_values (m,), ratios (m,), weights (m,),
    reciprocal_condition, threshold, length_scale, source ("numeric" or "closed_form"),
    directions (list of dicts: ratio, direction (6, [v; ω] base frame), task_direction (m,),
    weighted_direction (m,), kind ("type1"/"type2"), first_order (g), curvature (κ),
    rotation_rate (ρ), rotation_direction (m,), rotation_gain, authority, puma ("elbow",
    "wrist", "head" or None), null_motion (n,)), and names, factors (3,),
    normalized_factors (3,), determinant for the closed form (None otherwise)."""

class PumaSingularities:
    """The PUMA 560 closed form det J0 = a2 · s_elbow · s_wrist · s_head (eq. 5.15, §5.2.3):
    s_elbow = d4 c3 + a3 s3 (Type 1), s_wrist = s5 (Type 2), s_head = a2 c2 + a3 c23 − d4 s23
    (Type 2), in standard-DH angles q − offsets."""

    def __init__(self, model: Model) -> None:
        """The closed form matching `model` (puma560 or puma560_corke); OscError otherwise."""
    @staticmethod
    def corke() -> "PumaSingularities": ...
    @staticmethod
    def akb() -> "PumaSingularities": ...
    def factors(self, q: ArrayLike) -> Array:
        """[s_elbow, s_wrist, s_head] (3,)."""
    def normalized_factors(self, q: ArrayLike) -> Array:
        """The factors scaled to [-1, 1] (3,), compared with η in eq. 5.16."""
    def determinant(self, q: ArrayLike) -> float:
        """a2 · Π s_i = det J0 of any frame fixed to link 6."""
    @property
    def determinant_constant(self) -> float: ...
    @property
    def lengths(self) -> Tuple[float, float, float]: ...
    @property
    def offsets(self) -> Array: ...
    @property
    def names(self) -> Tuple[str, str, str]: ...
    @property
    def kinds(self) -> Dict[str, str]: ...
    def singular_direction(
        self, model: Model, q: ArrayLike, frame: Frame, singularity: PumaSingularity
    ) -> Array:
        """The singular direction (6,) of one lock for `frame` (fixed to link 6), [v; ω]."""
    def reduced_jacobian(
        self,
        model: Model,
        q: ArrayLike,
        frame: Frame,
        dropped: Union[PumaSingularity, Sequence[PumaSingularity]],
    ) -> Array:
        """J0 without the rows of the `dropped` singular directions ((6 - k) × 6, §5.2.1)."""

# -- macro/mini structures (§7.1–7.2) -----------------------------------------------------

class MacroMini:
    """A model split into a macro (joints 0 .. n_M − 1) and a mini (n_M .. n − 1) for one task:
    V (eq. 7.4), J0 = [V J_M, J_m] (eq. 7.3), A_m = A22 (Lemma 1) and
    Λ0⁻¹ = Λ_m⁻¹ + Λ̄_C with Λ̄_C ⪰ 0 (eq. 7.7–7.8, Theorem 2), in the base frame R0."""

    def __init__(
        self, model: Model, split_joint: Union[int, str], frame: Frame, task: TaskSpec = None
    ) -> None:
        """OscError for n_M = 0, split_joint ≥ n, n_m < m (eq. 7.1), a mini that is not one
        subtree or does not carry the frame, an unknown frame/joint or a bad task."""
    @staticmethod
    def three_dof_example(
        link1_inertia: float = 0.8, link2_mass: float = 1.0, link3_mass: float = 0.4
    ) -> Model:
        """The notes' 3-dof arm (Fig. 7.3); the defaults give osc.models.macro_mini()."""
    def update(self, q: ArrayLike) -> None:
        """Recomputes every quantity at q (n,)."""
    @property
    def split_joint(self) -> int: ...
    @property
    def macro_dof(self) -> int: ...
    @property
    def mini_dof(self) -> int: ...
    @property
    def dim(self) -> int: ...
    @property
    def macro_body(self) -> int: ...
    def macro_rotation(self) -> Array:
        """S_M (3, 3), the rotation of R_M in R0."""
    def velocity_transformation(self) -> Array:
        """V = [I −p̂_m; 0 I] (6, 6)."""
    def macro_jacobian(self) -> Array:
        """J_M(0) (6, n_M), at the origin of R_M."""
    def mini_jacobian(self) -> Array:
        """J_m(0) (6, n_m), of the operational point."""
    def basic_jacobian(self) -> Array:
        """J0 = [V J_M, J_m] (6, n)."""
    def jacobian(self) -> Array:
        """J = S J0 (m, n)."""
    def mini_mass_matrix(self) -> Array:
        """A_m = A22 (n_m, n_m)."""
    def inertia_inverse(self) -> Array:
        """Λ0⁻¹ (m, m)."""
    def mini_inertia_inverse(self) -> Array:
        """Λ_m(0)⁻¹ (m, m)."""
    def coupling_inertia_inverse(self) -> Array:
        """Λ̄_C (m, m), non-negative definite."""
    def inertia(self) -> Array:
        """Λ0 (m, m); OscError where Λ0⁻¹ is singular."""
    def mini_inertia(self) -> Array:
        """Λ_m(0) (m, m); OscError at a singularity of the mini."""
    def block(self, block: str) -> Dict[str, Optional[Array]]:
        """"linear" or "angular" block of a pose task (eq. 7.14–7.17): inertia_inverse,
        mini_inertia_inverse, coupling_inertia_inverse (3, 3), inertia, mini_inertia (or None)."""

# -- controllers --------------------------------------------------------------------------
class MultiArmRig:
    """N arms placed in a world frame that rigidly hold one object (chapter 8): bases
    world_T_base, grasp frames, grasp placements O_T_grasp in the object frame O (origin = the
    operational point), the object's mass, centre of mass and inertia in O, world gravity.
    Stacked q, q̇, Γ follow the rig's arm order; wrenches are [f; n] in world axes."""

    def __init__(
        self,
        models: Sequence[Model],
        bases: Sequence[ArrayLike],
        grasp_frames: Sequence[Frame],
        object_to_grasp: Sequence[ArrayLike],
        object_mass: float,
        object_com: Optional[ArrayLike] = None,
        object_inertia: Optional[ArrayLike] = None,
        gravity_acceleration: Optional[ArrayLike] = None,
    ) -> None:
        """OscError for lists of different lengths, no arm, an unknown grasp frame, a
        non-rigid transform, non-finite numbers, object_mass ≤ 0, an unphysical inertia."""
    @staticmethod
    def from_configuration(
        models: Sequence[Model],
        bases: Sequence[ArrayLike],
        grasp_frames: Sequence[Frame],
        q: ArrayLike,
        object_pose: ArrayLike,
        object_mass: float,
        object_com: Optional[ArrayLike] = None,
        object_inertia: Optional[ArrayLike] = None,
        gravity_acceleration: Optional[ArrayLike] = None,
    ) -> "MultiArmRig":
        """A rig whose loops close at the stacked q with O at object_pose (4, 4)."""
    @property
    def arm_count(self) -> int: ...
    @property
    def dof(self) -> int: ...
    def joint_range(self, i: int) -> Tuple[int, int]:
        """(start, stop) of arm i's joints in the stacked vectors."""
    def arm_model(self, i: int) -> Model:
        """Arm i's model, with world gravity rotated into its base frame."""
    def base(self, i: int) -> Array:
        """world_T_base of arm i (4, 4)."""
    def grasp_frame(self, i: int) -> str: ...
    def object_to_grasp(self, i: int) -> Array:
        """O_T_grasp of arm i (4, 4)."""
    @property
    def object_mass(self) -> float: ...
    @property
    def object_com(self) -> Array: ...
    @property
    def object_inertia(self) -> Array: ...
    @property
    def gravity_acceleration(self) -> Array: ...
    def grasp_poses(self, q: ArrayLike) -> Array:
        """world_T_grasp of every arm at the stacked q: (N, 4, 4)."""
    def closure_error(self, q: ArrayLike, object_pose: ArrayLike) -> Tuple[float, float]:
        """(position error m, orientation error rad), the worst over the arms."""

def bundled_rig(name: str) -> Tuple["MultiArmRig", Array, Array]:
    """(rig, nominal_q, nominal_object_pose) of a bundled rig ("two_puma560_box",
    "three_puma560_plate", "two_panda_box")."""

class RigSimulator:
    """Closed-chain simulator of a MultiArmRig (chapter 8): Schur complement on the 6N grasp
    rows with the arms' LᵀDL factors, Baumgarte stabilisation, projection onto the loop
    closures in the metric of M; RK4 or semi-implicit Euler."""

    def __init__(
        self, rig: "MultiArmRig", dt: float = 1e-3, integrator: Optional[str] = None, *, projection: bool = True
    ) -> None: ...
    def assemble(
        self,
        q: ArrayLike,
        qd: Optional[ArrayLike] = None,
        object_pose: Optional[ArrayLike] = None,
        object_velocity: Optional[ArrayLike] = None,
        t: float = 0.0,
    ) -> Dict[str, Any]:
        """Closes the loops from an approximate state; {"iterations", "position_error",
        "velocity_error"}."""
    def step(self, tau: Optional[ArrayLike] = None, wrench: Optional[ArrayLike] = None, steps: int = 1) -> None:
        """Advances with the stacked torques and the object wrench held over the steps."""
    @property
    def t(self) -> float: ...
    @property
    def q(self) -> Array: ...
    @property
    def qd(self) -> Array: ...
    @property
    def object_pose(self) -> Array: ...
    @property
    def object_velocity(self) -> Array: ...
    @property
    def object_acceleration(self) -> Array: ...
    @property
    def joint_accelerations(self) -> Array: ...
    @property
    def grasp_wrenches(self) -> Array:
        """(N, 6): h_i, what arm i exerts on the object, moment about its grasp point."""
    def grasp_pose(self, i: int) -> Array: ...
    @property
    def constraint_error(self) -> float: ...
    def mechanical_energy(self) -> float: ...
    def run(
        self,
        duration: float,
        controller: "MultiArmTracking",
        reference: Union[Dict[str, Any], Callable[[float], Dict[str, Any]]],
        *,
        record_every: int = 1,
    ) -> Dict[str, Array]:
        """As RapierRig.run, on the closed-chain integrator (GIL-free loop)."""
class AugmentedObject:
    """The augmented object of a rig (§8.1, Theorem 3) at the operational point x (origin of
    O), world axes, rows [v; ω], wrenches [f; n] with the moment about x:
    Λ⊕ = Λ_L + Σ Λ_i (eq. 8.8), μ⊕ = μ_L + Σ μ_i, p⊕ = p_L + Σ p_i (eq. 8.10–8.11),
    Γ_i = J_iᵀ F_i. ``update(q, qd)`` first; every property is of the last update."""

    def __init__(self, rig: MultiArmRig) -> None:
        """OscError for a grasp frame on an arm's fixed base."""
    def update(self, q: ArrayLike, qd: ArrayLike) -> None:
        """Recompute at the stacked rig state (Σ nᵢ each). OscError: wrong lengths, NaN,
        a singular A_i or Λ_i⁻¹."""
    @property
    def arm_count(self) -> int: ...
    @property
    def inertia(self) -> Array:
        """Λ⊕ (6, 6), eq. 8.8."""
    @property
    def coriolis_centrifugal_force(self) -> Array:
        """μ⊕ (6), eq. 8.10."""
    @property
    def gravity_force(self) -> Array:
        """p⊕ (6), eq. 8.11."""
    @property
    def load_inertia(self) -> Array:
        """Λ_L(0) of the object at x (6, 6), eq. 8.4."""
    @property
    def load_coriolis_centrifugal_force(self) -> Array:
        """μ_L (6)."""
    @property
    def load_gravity_force(self) -> Array:
        """p_L (6)."""
    def arm_inertia(self, i: int) -> Array:
        """Λ_i of arm i alone at x (6, 6)."""
    def arm_coriolis_centrifugal_force(self, i: int) -> Array:
        """μ_i of arm i at x (6)."""
    def arm_gravity_force(self, i: int) -> Array:
        """p_i of arm i at x (6)."""
    def arm_jacobian(self, i: int) -> Array:
        """J_i of the point x (6, n_i), world axes."""
    @property
    def grasp_points(self) -> Array:
        """The grasp points p_i (N, 3), world."""
    @property
    def pose(self) -> Array:
        """world_T_O (4, 4)."""
    @property
    def twist(self) -> Array:
        """[v; ω] of x (6), world."""
    def decoupling_force(self, f_star: ArrayLike) -> Array:
        """F⊕ = Λ⊕ F* + μ⊕ + p⊕ (6), eq. 8.13."""
    def arm_torque(self, i: int, force: ArrayLike) -> Array:
        """Γ_i = J_iᵀ F (n_i)."""
    def minimum_effort_forces(self, wrench: ArrayLike) -> Array:
        """F_i (N, 6) with Σ F_i = wrench minimising ½ Σ |J_iᵀ F_i|²:
        F_i = M_i⁻¹ (Σ M_k⁻¹)⁻¹ F, M_i = J_i J_iᵀ."""
    def minimum_effort_torques(self, wrench: ArrayLike, out: Optional[Array] = None) -> Array:
        """The stacked Γ_i = J_iᵀ F_i (Σ nᵢ) of ``minimum_effort_forces``."""

class VirtualLinkage:
    """The grasp matrix G of the virtual linkage (Williams & Khatib 1993) for 2, 3 or 4
    grasps: G h = [resultant at x (6); tensions t (N(N−1)/2, positive = pulling apart);
    internal moments], h = [h_1; …; h_N] the grasp wrenches (moment about p_i).
    ``update(points, x)`` first."""

    def __init__(self, grasps: int) -> None:
        """OscError unless grasps is 2, 3 or 4."""
    def update(self, points: ArrayLike, x: ArrayLike) -> None:
        """G and G⁻¹ for the grasp points (N, 3) and x (3). OscError: wrong shape, NaN,
        coincident or degenerate grasp points (singular G)."""
    @property
    def grasps(self) -> int: ...
    @property
    def members(self) -> List[Tuple[int, int]]:
        """The members (i, j) in the order of the tensions."""
    @property
    def tension_count(self) -> int: ...
    @property
    def internal_dim(self) -> int:
        """6N − 6."""
    @property
    def grasp_matrix(self) -> Array:
        """G (6N, 6N)."""
    @property
    def grasp_matrix_inverse(self) -> Array:
        """G⁻¹ (6N, 6N)."""
    def internal_forces(self, grasp_wrenches: ArrayLike) -> Array:
        """[t; m] (6N − 6) of grasp wrenches given as (N, 6) or (6N,)."""
    def grasp_wrenches(self, resultant: ArrayLike, internal: Optional[ArrayLike] = None) -> Array:
        """h = G⁻¹ [resultant; internal] as (N, 6)."""

def minimum_norm_grasp_wrenches(points: ArrayLike, x: ArrayLike, wrench: ArrayLike) -> Array:
    """h = Wᵀ (W Wᵀ)⁻¹ F (N, 6): the least-|h|² grasp wrenches (moments about the points
    (N, 3)) whose resultant at x is ``wrench``."""

class MultiArmTracking:
    """Object trajectory tracking by N arms with commanded internal forces (§8.1):
    F_i = Λ_i F* + μ_i + p_i + F_c,i, [h_i] = G⁻¹ [Λ_L F* + μ_L + p_L; t_d],
    F_c,i = [f_i; n_i + (p_i − x) × f_i], Γ_i = J_iᵀ F_i + [I − J_iᵀ J̄_iᵀ] Γ_i0 (eq. 8.21)."""

    def __init__(
        self,
        rig: MultiArmRig,
        kp: float,
        kv: float,
        *,
        kp_rot: Optional[float] = None,
        kv_rot: Optional[float] = None,
        distribution: Optional[Literal["virtual_linkage", "minimum_effort"]] = None,
        orientation_error: Optional[str] = None,
        estimate: Optional[MultiArmRig] = None,
        force_axes: Optional[Sequence[bool]] = None,
        moment_axes: Optional[Sequence[bool]] = None,
        force_frame: Optional[ArrayLike] = None,
        kf: float = 0.0,
        kvf: float = 0.0,
    ) -> None: ...
    def torque(
        self,
        q: ArrayLike,
        qd: ArrayLike,
        position: ArrayLike,
        velocity: Optional[ArrayLike] = None,
        acceleration: Optional[ArrayLike] = None,
        orientation: Optional[ArrayLike] = None,
        angular_velocity: Optional[ArrayLike] = None,
        angular_acceleration: Optional[ArrayLike] = None,
        *,
        internal_forces: Optional[ArrayLike] = None,
        force: Optional[ArrayLike] = None,
        sensed_force: Optional[ArrayLike] = None,
        out: Optional[Array] = None,
    ) -> Array:
        """The stacked Γ (Σ nᵢ) for the rig state and the object reference (world);
        internal_forces = [t_d; m_d] (6N − 6, default 0)."""
    def set_posture(
        self,
        arm: int,
        posture: ArrayLike,
        stiffness: Union[float, ArrayLike],
        damping: float,
        *,
        joint_limit_margin: Optional[float] = None,
        joint_limit_stiffness: float = 0.0,
    ) -> None:
        """A posture task in arm ``arm``'s null space (eq. 8.21)."""
    def clear_posture(self, arm: int) -> None: ...
    @property
    def arm_count(self) -> int: ...
    @property
    def dof(self) -> int: ...
    @property
    def distribution(self) -> str: ...
    @property
    def grasp_wrenches(self) -> Array:
        """Commanded h_i of the last step (N, 6)."""
    def arm_force(self, i: int) -> Array:
        """F_i of the last step (6)."""
    @property
    def position_error(self) -> Array: ...
    @property
    def orientation_error(self) -> Array: ...
    @property
    def acceleration_command(self) -> Array:
        """(F*; M*) of the last step (6)."""

class _NullSpacePosture:
    def set_posture(
        self,
        posture: ArrayLike,
        stiffness: Union[float, ArrayLike],
        damping: float,
        *,
        joint_limit_margin: Optional[float] = None,
        joint_limit_stiffness: float = 0.0,
    ) -> None:
        """Null-space posture: q̈0 = −K (q − posture) − damping q̇ (− ∇V_limits)."""
    def clear_posture(self) -> None: ...

class PassiveController:
    """Γ = Jᵀ F + ĝ, F = −k_p (x − x_goal) − k_v ẋ (§4.3.1)."""

    def __init__(
        self,
        model: Model,
        frame: Frame,
        kp: float,
        kv: float,
        *,
        kp_rot: Optional[float] = None,
        kv_rot: Optional[float] = None,
        task: TaskSpec = None,
        orientation_error: Optional[str] = None,
        gravity_compensation: bool = True,
        estimate: Optional[Model] = None,
    ) -> None: ...
    def torque(
        self,
        q: ArrayLike,
        qd: ArrayLike,
        position: ArrayLike,
        orientation: Optional[ArrayLike] = None,
        *,
        out: Optional[Array] = None,
    ) -> Array: ...
    @property
    def force(self) -> Array: ...
    @property
    def state(self) -> Dict[str, Array]: ...
    @property
    def dof(self) -> int: ...

class DynamicDecoupling(_NullSpacePosture):
    """F = Λ̂F* + μ̂ + p̂, Γ = JᵀF + NᵀΓ0 (eq. 4.21, 4.18, 5.11)."""

    def __init__(
        self,
        model: Model,
        frame: Frame,
        *,
        task: TaskSpec = None,
        coriolis_compensation: bool = True,
        gravity_compensation: bool = True,
        estimate: Optional[Model] = None,
        singularity_threshold: SingularityThreshold = ...,
    ) -> None: ...
    def torque(
        self,
        q: ArrayLike,
        qd: ArrayLike,
        f_star: ArrayLike,
        *,
        force: Optional[ArrayLike] = None,
        null_space_torque: Optional[ArrayLike] = None,
        null_space_acceleration: Optional[ArrayLike] = None,
        out: Optional[Array] = None,
    ) -> Array: ...
    @property
    def dof(self) -> int: ...
    @property
    def dim(self) -> int: ...
    @property
    def force(self) -> Array: ...
    @property
    def task_inertia(self) -> Array: ...
    @property
    def state(self) -> Dict[str, Array]: ...

class GoalPositionController(_NullSpacePosture):
    """Velocity-saturated goal-position control with decoupling (eq. 4.29-4.33)."""

    def __init__(
        self,
        model: Model,
        frame: Frame,
        kp: float,
        kv: float,
        *,
        v_max: Optional[float] = None,
        kp_rot: Optional[float] = None,
        kv_rot: Optional[float] = None,
        omega_max: Optional[float] = None,
        task: TaskSpec = None,
        orientation_error: Optional[str] = None,
        coriolis_compensation: bool = True,
        gravity_compensation: bool = True,
        estimate: Optional[Model] = None,
        singularity_threshold: SingularityThreshold = ...,
    ) -> None: ...
    def torque(
        self,
        q: ArrayLike,
        qd: ArrayLike,
        position: ArrayLike,
        orientation: Optional[ArrayLike] = None,
        *,
        null_space_torque: Optional[ArrayLike] = None,
        null_space_acceleration: Optional[ArrayLike] = None,
        out: Optional[Array] = None,
    ) -> Array: ...
    @property
    def commanded_velocity(self) -> Array: ...
    @property
    def commanded_angular_velocity(self) -> Array: ...
    @property
    def v_max(self) -> float: ...
    @property
    def omega_max(self) -> float: ...
    @property
    def force(self) -> Array: ...
    @property
    def state(self) -> Dict[str, Array]: ...
    @property
    def dof(self) -> int: ...

class TrajectoryTracking(_NullSpacePosture):
    """F* = ẍ_d − k_p (x − x_d) − k_v (ẋ − ẋ_d), M* = ω̇_d − k_p,r δΦ − k_v,r (ω − ω_d)."""

    def __init__(
        self,
        model: Model,
        frame: Frame,
        kp: float,
        kv: float,
        *,
        kp_rot: Optional[float] = None,
        kv_rot: Optional[float] = None,
        task: TaskSpec = None,
        orientation_error: Optional[str] = None,
        coriolis_compensation: bool = True,
        gravity_compensation: bool = True,
        estimate: Optional[Model] = None,
        singularity_threshold: SingularityThreshold = ...,
    ) -> None: ...
    def torque(
        self,
        q: ArrayLike,
        qd: ArrayLike,
        position: ArrayLike,
        velocity: Optional[ArrayLike] = None,
        acceleration: Optional[ArrayLike] = None,
        orientation: Optional[ArrayLike] = None,
        angular_velocity: Optional[ArrayLike] = None,
        angular_acceleration: Optional[ArrayLike] = None,
        *,
        null_space_torque: Optional[ArrayLike] = None,
        null_space_acceleration: Optional[ArrayLike] = None,
        out: Optional[Array] = None,
    ) -> Array: ...
    @property
    def position_error(self) -> Array: ...
    @property
    def orientation_error(self) -> Array: ...
    @property
    def acceleration_command(self) -> Array: ...
    @property
    def force(self) -> Array: ...
    @property
    def state(self) -> Dict[str, Array]: ...
    @property
    def dof(self) -> int: ...

class DextrousCoordination:
    """Dextrous dynamic coordination of a macro/mini manipulator (section 7.3, eq. 7.19-7.21):
    whole-system trajectory tracking plus N^T Gamma0 with the mid-range attraction of the mini
    joints (split..n), joint-limit avoidance, the dissipation -k_vq A qd and N^T g."""

    def __init__(
        self,
        model: Model,
        frame: Frame,
        split: int,
        kp: float,
        kv: float,
        *,
        kp_rot: Optional[float] = None,
        kv_rot: Optional[float] = None,
        task: TaskSpec = None,
        mid_range_gain: float = 0.0,
        dissipation: float = 0.0,
        working_lower: Optional[ArrayLike] = None,
        working_upper: Optional[ArrayLike] = None,
        joint_limit_margin: Optional[float] = None,
        joint_limit_stiffness: float = 0.0,
        gradient: Optional[str] = None,
        orientation_error: Optional[str] = None,
        coriolis_compensation: bool = True,
        gravity_compensation: bool = True,
        singularity_threshold: SingularityThreshold = ...,
    ) -> None: ...
    def torque(
        self,
        q: ArrayLike,
        qd: ArrayLike,
        position: ArrayLike,
        velocity: Optional[ArrayLike] = None,
        acceleration: Optional[ArrayLike] = None,
        orientation: Optional[ArrayLike] = None,
        angular_velocity: Optional[ArrayLike] = None,
        angular_acceleration: Optional[ArrayLike] = None,
        *,
        out: Optional[Array] = None,
    ) -> Array: ...
    def mid_range_potential(self, q: ArrayLike) -> float: ...
    @property
    def split(self) -> int: ...
    @property
    def mid_range(self) -> Array: ...
    @property
    def null_space_torque(self) -> Array: ...
    @property
    def unprojected_null_space_torque(self) -> Array: ...
    @property
    def position_error(self) -> Array: ...
    @property
    def orientation_error(self) -> Array: ...
    @property
    def force(self) -> Array: ...
    @property
    def state(self) -> Dict[str, Array]: ...
    @property
    def dof(self) -> int: ...

class UnifiedMotionForce(_NullSpacePosture):
    """Unified motion and force control (eq. 4.48-4.53)."""

    def __init__(
        self,
        model: Model,
        frame: Frame,
        kp: float,
        kv: float,
        kf: float,
        kvf: float,
        *,
        kp_rot: Optional[float] = None,
        kv_rot: Optional[float] = None,
        kf_moment: Optional[float] = None,
        kvf_moment: Optional[float] = None,
        motion_axes: Optional[Sequence[bool]] = None,
        rotation_axes: Optional[Sequence[bool]] = None,
        force_frame: Optional[ArrayLike] = None,
        moment_frame: Optional[ArrayLike] = None,
        attachment: Optional[str] = None,
        damping: Optional[str] = None,
        sample_period: Optional[float] = None,
        orientation_error: Optional[str] = None,
        coriolis_compensation: bool = True,
        gravity_compensation: bool = True,
        estimate: Optional[Model] = None,
        singularity_threshold: SingularityThreshold = ...,
    ) -> None: ...
    def torque(
        self,
        q: ArrayLike,
        qd: ArrayLike,
        position: ArrayLike,
        orientation: ArrayLike,
        desired_force: ArrayLike,
        sensed_force: ArrayLike,
        *,
        velocity: Optional[ArrayLike] = None,
        acceleration: Optional[ArrayLike] = None,
        angular_velocity: Optional[ArrayLike] = None,
        angular_acceleration: Optional[ArrayLike] = None,
        sensed_force_rate: Optional[ArrayLike] = None,
        sensor_frame: Optional[Frame] = None,
        null_space_torque: Optional[ArrayLike] = None,
        null_space_acceleration: Optional[ArrayLike] = None,
        out: Optional[Array] = None,
    ) -> Array: ...
    def reset(self) -> None: ...
    @property
    def selection_matrices(self) -> Tuple[Array, Array]: ...
    @property
    def force_command(self) -> Array: ...
    @property
    def motion_command(self) -> Array: ...
    @property
    def sensed_force(self) -> Array: ...
    @property
    def force(self) -> Array: ...
    @property
    def state(self) -> Dict[str, Array]: ...
    @property
    def dof(self) -> int: ...

class TwoRateController(_NullSpacePosture):
    """Low-rate coefficients (``refresh``), high-rate servo (``torque``) (§4.4.5)."""

    def __init__(
        self,
        model: Model,
        frame: Frame,
        kp: float,
        kv: float,
        *,
        kp_rot: Optional[float] = None,
        kv_rot: Optional[float] = None,
        task: TaskSpec = None,
        refresh_period: Optional[float] = None,
        servo_period: Optional[float] = None,
        orientation_error: Optional[str] = None,
        coriolis_compensation: bool = True,
        gravity_compensation: bool = True,
        estimate: Optional[Model] = None,
        singularity_threshold: SingularityThreshold = ...,
    ) -> None: ...
    def refresh(self, q: ArrayLike) -> None: ...
    def torque(
        self,
        q: ArrayLike,
        qd: ArrayLike,
        position: ArrayLike,
        velocity: Optional[ArrayLike] = None,
        acceleration: Optional[ArrayLike] = None,
        orientation: Optional[ArrayLike] = None,
        angular_velocity: Optional[ArrayLike] = None,
        angular_acceleration: Optional[ArrayLike] = None,
        *,
        null_space_torque: Optional[ArrayLike] = None,
        null_space_acceleration: Optional[ArrayLike] = None,
        out: Optional[Array] = None,
    ) -> Array: ...
    @property
    def coriolis_centrifugal_force_coefficients(self) -> Array: ...
    @property
    def refresh_period(self) -> Optional[float]: ...
    @property
    def servo_period(self) -> Optional[float]: ...
    @property
    def position_error(self) -> Array: ...
    @property
    def orientation_error(self) -> Array: ...
    @property
    def force(self) -> Array: ...
    @property
    def state(self) -> Dict[str, Array]: ...
    @property
    def dof(self) -> int: ...

class TaskHierarchy(_NullSpacePosture):
    """Prioritized tasks with dynamically consistent recursive projection (§5.1)."""

    def __init__(
        self,
        model: Model,
        tasks: Sequence[Union[Frame, Tuple[Frame, TaskSpec]]],
        *,
        singularity_threshold: SingularityThreshold = ...,
    ) -> None: ...
    def torque(
        self,
        q: ArrayLike,
        qd: ArrayLike,
        f_stars: Sequence[ArrayLike],
        *,
        null_space_torque: Optional[ArrayLike] = None,
        posture_acceleration: Optional[ArrayLike] = None,
        out: Optional[Array] = None,
    ) -> Array: ...
    @property
    def forces(self) -> List[Array]: ...
    def projected_jacobian(self, k: int) -> Array: ...
    def __len__(self) -> int: ...

class SingularityAwareController(_NullSpacePosture):
    """Goal-position control with the singularity handling of §5.2 (eq. 5.15-5.18): inside
    the neighbourhood of a singularity the singular direction is dropped from the task and
    handled by null-space torques (Type 1: moves the end effector along it; Type 2: turns it)."""

    def __init__(
        self,
        model: Model,
        frame: Frame,
        kp: float,
        kv: float,
        *,
        v_max: Optional[float] = None,
        kp_rot: Optional[float] = None,
        kv_rot: Optional[float] = None,
        omega_max: Optional[float] = None,
        length_scale: Optional[float] = 0.5,
        threshold: Optional[float] = None,
        closed_form: Optional[bool] = None,
        stiffness: Optional[float] = 25.0,
        damping: Optional[float] = 10.0,
        max_rate: Optional[float] = 1.0,
        band: Optional[float] = 0.5,
        task: TaskSpec = None,
        orientation_error: Optional[str] = None,
    ) -> None: ...
    def torque(
        self,
        q: ArrayLike,
        qd: ArrayLike,
        position: ArrayLike,
        orientation: Optional[ArrayLike] = None,
        *,
        out: Optional[Array] = None,
    ) -> Array: ...
    @property
    def report(self) -> Dict[str, Any]:
        """count, directions (list of dicts, see `singularities`), weights (count + 1,),
        targets (count,), reachable (list of bool), unreachable_error."""
    @property
    def task_error(self) -> Array: ...
    @property
    def closed_form(self) -> bool: ...
    @property
    def threshold(self) -> float: ...
    @property
    def length_scale(self) -> float: ...
    @property
    def dof(self) -> int: ...

class ComputedTorque:
    """Γ = Â Γ* + b̂ + ĝ, Γ* = q̈_d + K_v ė + K_p e [+ K_i ∫e] (eq. 3.23)."""

    def __init__(
        self,
        model: Model,
        kp: Union[float, ArrayLike],
        kv: Union[float, ArrayLike],
        *,
        ki: Optional[Union[float, ArrayLike]] = None,
        integral_limit: Optional[Union[float, ArrayLike]] = None,
        dt: Optional[float] = None,
        estimate: Optional[Model] = None,
    ) -> None: ...
    @staticmethod
    def critically_damped(
        model: Model, natural_frequency: Union[float, ArrayLike]
    ) -> "ComputedTorque": ...
    def torque(
        self,
        q: ArrayLike,
        qd: ArrayLike,
        q_des: ArrayLike,
        qd_des: Optional[ArrayLike] = None,
        qdd_des: Optional[ArrayLike] = None,
        *,
        out: Optional[Array] = None,
    ) -> Array: ...
    def reset(self) -> None: ...
    @property
    def command(self) -> Array: ...
    @property
    def integral(self) -> Array: ...
    @property
    def kp(self) -> Array: ...
    @property
    def kv(self) -> Array: ...
    @property
    def dof(self) -> int: ...

class JointPid:
    """Independent-joint PID with integrator clamp and output saturation (§3.1.3)."""

    def __init__(
        self,
        kp: Union[float, ArrayLike],
        ki: Union[float, ArrayLike],
        kv: Union[float, ArrayLike],
        *,
        integral_limit: Optional[Union[float, ArrayLike]] = None,
        output_limit: Optional[Union[float, ArrayLike]] = None,
        dt: Optional[float] = None,
        dof: Optional[int] = None,
    ) -> None: ...
    def torque(
        self,
        q: ArrayLike,
        qd: ArrayLike,
        q_des: ArrayLike,
        qd_des: Optional[ArrayLike] = None,
        dt: Optional[float] = None,
        *,
        out: Optional[Array] = None,
    ) -> Array: ...
    def reset(self) -> None: ...
    @property
    def integral(self) -> Array: ...
    @property
    def kv(self) -> Array: ...
    @property
    def dof(self) -> int: ...

# --- Simulation (osc-sim) -------------------------------------------------------------------

class Simulator:
    """Articulated-dynamics simulation of a model: fixed step, RK4, semi-implicit Euler or
    symplectic Euler on the articulated body algorithm (eq. 3.13), deterministic; `run` loops in
    Rust without the GIL."""

    def __init__(
        self,
        model: Model,
        dt: float = 1e-3,
        integrator: Optional[Integrator] = "rk4",
        *,
        servo_period: Optional[float] = None,
        actuation: Optional[str] = "model",
        progress: Optional[Union[str, bool]] = "auto",
    ) -> None: ...
    def set_state(self, q: ArrayLike, qd: Optional[ArrayLike] = None, t: float = 0.0) -> None: ...
    def step(self, tau: Optional[ArrayLike] = None, steps: int = 1) -> None: ...
    def run(
        self,
        duration: float,
        controller: Optional[Union[Controller, Callable[[Dict[str, Any]], ArrayLike]]] = None,
        reference: Optional[
            Union[Dict[str, Any], Callable[[float], Dict[str, Any]]]
        ] = None,
        *,
        frame: Optional[Union[str, int]] = None,
        record_every: int = 1,
    ) -> Dict[str, Array]:
        """Runs `controller` (any controller class, in Rust without the GIL; or a callable
        f(readings) -> tau) for `duration` s. `reference`: a dict of the reference entries of
        the controller's `torque` (fixed), the same with one more leading dimension (one sample
        per servo tick) or a callable t -> dict."""
        ...
    @property
    def dof(self) -> int: ...
    @property
    def dt(self) -> float: ...
    @property
    def integrator(self) -> Integrator: ...
    @property
    def state(self) -> Dict[str, Any]: ...
    @property
    def t(self) -> float: ...
    @property
    def q(self) -> Array: ...
    @property
    def qd(self) -> Array: ...
    @property
    def energy(self) -> float: ...
    @property
    def kinetic_energy(self) -> float: ...
    @property
    def potential_energy(self) -> float: ...
    # Environment and sensors (simulator_environment.rs).
    def set_plane_contact(
        self,
        frame: Frame,
        point: ArrayLike = (0.0, 0.0, 0.0),
        normal: ArrayLike = (0.0, 0.0, 1.0),
        *,
        stiffness: Optional[float] = None,
        damping: Optional[float] = None,
        friction: Optional[float] = None,
        slip_velocity: Optional[float] = None,
        tool_radius: None = None,
    ) -> None: ...
    def remove_contact(self) -> None: ...
    @property
    def contact(self) -> Dict[str, Any]:
        """active, penetration, point (3,), velocity (3,), normal_force, force (3,): F_contact of
        eq. 4.49, the force of the tool ON the environment, base frame."""
        ...
    def set_force_torque_sensor(
        self,
        frame: Frame,
        *,
        stiffness: Optional[float] = None,
        damping: Optional[float] = None,
        force_noise: float = 0.0,
        moment_noise: float = 0.0,
        seed: int = 0,
    ) -> None: ...
    def remove_force_torque_sensor(self) -> None: ...
    def set_encoders(
        self,
        *,
        resolution: Optional[float] = None,
        position_noise: float = 0.0,
        velocity_noise: float = 0.0,
        seed: int = 0,
    ) -> None: ...
    def measure(self) -> Dict[str, Any]:
        """t, q (n,), qd (n,) and, with a force/torque sensor, wrench, wrench_base,
        wrench_rate (6,), each [moment; force] (moment first)."""
        ...

class RapierSimulator:
    """rapier3d-f64 multibody simulation of a model (fixed base) with the API of `Simulator`:
    the plane of `set_plane_contact` is a rapier half-space touched by a tool ball, the contact
    forces read back from rapier's per-step impulses (F = Σ impulses / dt). rapier
    is first order (semi-implicit Euler per substep, h = dt / substeps): its error against
    `Simulator` RK4 is O(h). `run` is the same loop as `Simulator.run` (GIL released with a
    built-in controller)."""

    def __init__(
        self,
        model: Model,
        dt: float = 1e-3,
        substeps: int = 4,
        *,
        torque_refresh: Optional[str] = "per_step",
        servo_period: Optional[float] = None,
        actuation: Optional[str] = "model",
        progress: Optional[Union[str, bool]] = "auto",
    ) -> None: ...
    def set_state(self, q: ArrayLike, qd: Optional[ArrayLike] = None, t: float = 0.0) -> None: ...
    def step(self, tau: Optional[ArrayLike] = None, steps: int = 1) -> None: ...
    def run(
        self,
        duration: float,
        controller: Optional[Union[Controller, Callable[[Dict[str, Any]], ArrayLike]]] = None,
        reference: Optional[
            Union[Dict[str, Any], Callable[[float], Dict[str, Any]]]
        ] = None,
        *,
        frame: Optional[Union[str, int]] = None,
        record_every: int = 1,
    ) -> Dict[str, Array]:
        """Runs `controller` (any controller class, in Rust without the GIL; or a callable
        f(readings) -> tau) for `duration` s. `reference`: a dict of the reference entries of
        the controller's `torque` (fixed), the same with one more leading dimension (one sample
        per servo tick) or a callable t -> dict."""
        ...
    @property
    def dof(self) -> int: ...
    @property
    def dt(self) -> float: ...
    @property
    def substeps(self) -> int: ...
    @property
    def torque_refresh(self) -> str: ...
    @property
    def state(self) -> Dict[str, Any]: ...
    @property
    def t(self) -> float: ...
    @property
    def q(self) -> Array: ...
    @property
    def qd(self) -> Array: ...
    def mass_matrix(self) -> Array:
        """rapier's joint-space M(q) (n, n) at the current q (equals Model.mass_matrix(q))."""
        ...
    def frame_position(self, frame: Frame) -> Array: ...
    def set_plane_contact(
        self,
        frame: Frame,
        point: ArrayLike = (0.0, 0.0, 0.0),
        normal: ArrayLike = (0.0, 0.0, 1.0),
        *,
        stiffness: None = None,
        damping: None = None,
        friction: float = 0.5,
        slip_velocity: None = None,
        tool_radius: float = 0.005,
    ) -> None: ...
    def remove_contact(self) -> None: ...
    @property
    def contact(self) -> Dict[str, Any]:
        """active, penetration, point (3,), velocity (3,), normal_force, force (3,): F_contact of
        eq. 4.49 (the tool ON the environment, base frame), from rapier's per-step impulses."""
        ...
    def set_force_torque_sensor(
        self,
        frame: Frame,
        *,
        stiffness: Optional[float] = None,
        damping: Optional[float] = None,
        force_noise: float = 0.0,
        moment_noise: float = 0.0,
        seed: int = 0,
    ) -> None: ...
    def remove_force_torque_sensor(self) -> None: ...
    def measure(self) -> Dict[str, Any]:
        """t, q (n,), qd (n,) and, with a force/torque sensor, wrench, wrench_base,
        wrench_rate (6,), each [moment; force] (moment first)."""
        ...

class RapierRig:
    """A multi-arm rig on rapier3d-f64: multibody arms, a free object, fixed grasp joints;
    grasp wrenches h_i (N, 6) read back from the joints' impulses (what arm i exerts on the
    object, moment about its grasp point)."""

    def __init__(
        self,
        rig: MultiArmRig,
        q0: ArrayLike,
        dt: float = 1e-3,
        substeps: Optional[int] = None,
        *,
        torque_refresh: Optional[Literal["per_step", "per_substep"]] = None,
    ) -> None:
        """OscError: bad dt/substeps, q0 of the wrong length or not finite."""
    def set_state(self, q: ArrayLike, qd: Optional[ArrayLike] = None) -> None: ...
    def step(
        self,
        tau: Optional[ArrayLike] = None,
        wrench: Optional[ArrayLike] = None,
        steps: Optional[int] = None,
    ) -> None:
        """Advance ``steps`` steps (default 1) with tau (Σ nᵢ) and an optional object wrench
        (6, world, moment about O) held; the GIL is released for > 1000 steps."""
    @property
    def t(self) -> float: ...
    @property
    def dt(self) -> float: ...
    @property
    def q(self) -> Array: ...
    @property
    def qd(self) -> Array: ...
    @property
    def object_pose(self) -> Array:
        """world_T_O (4, 4)."""
    @property
    def object_twist(self) -> Array:
        """[v; ω] at O's origin (6)."""
    @property
    def grasp_wrenches(self) -> Array:
        """h_i of the last step (N, 6)."""
    @property
    def loop_closure_error(self) -> Tuple[float, float]:
        """(m, rad), the worst over the grasps."""
    def run(
        self,
        duration: float,
        controller: MultiArmTracking,
        reference: Union[Dict[str, Any], Callable[[float], Dict[str, Any]]],
        *,
        record_every: int = 1,
    ) -> Dict[str, Array]:
        """Runs ``controller`` (for this rig) for ``duration`` s in Rust without the GIL, one
        control step per step. ``reference``: the entries of ``MultiArmTracking.torque``
        (fixed, or one sample per step), or a callable t -> dict of them (called every step,
        with the GIL). Ctrl-C stops the run within 256 steps. Returns t, q, qd, tau, object_position,
        object_rotation, grasp_wrenches (K, N, 6), position_error, loop_closure_error."""

def scenario_dynamic_consistency(
    *,
    duration: Optional[float] = None,
    dt: Optional[float] = None,
    integrator: Optional[Integrator] = None,
    model: Optional[Model] = None,
) -> Dict[str, Any]: ...
def scenario_goal_position(
    *,
    v_max: Optional[float] = None,
    duration: Optional[float] = None,
    dt: Optional[float] = None,
    integrator: Optional[Integrator] = None,
    model: Optional[Model] = None,
) -> Dict[str, Any]: ...
def scenario_trajectory_tracking(
    *,
    duration: Optional[float] = None,
    dt: Optional[float] = None,
    integrator: Optional[Integrator] = None,
    model: Optional[Model] = None,
) -> Dict[str, Any]: ...
def scenario_force_control(
    *,
    desired_force: Optional[float] = None,
    backend: Optional[str] = None,
    duration: Optional[float] = None,
    dt: Optional[float] = None,
    integrator: Optional[Integrator] = None,
    model: Optional[Model] = None,
) -> Dict[str, Any]: ...
def scenario_passive_vs_decoupling(
    *,
    duration: Optional[float] = None,
    dt: Optional[float] = None,
    integrator: Optional[Integrator] = None,
    model: Optional[Model] = None,
) -> Dict[str, Any]: ...
def scenario_robustness(
    *,
    duration: Optional[float] = None,
    dt: Optional[float] = None,
    integrator: Optional[Integrator] = None,
    model: Optional[Model] = None,
) -> Dict[str, Any]: ...
def scenario_fig_5_5(
    *,
    distance: Optional[float] = None,
    closed_form: Optional[bool] = None,
    duration: Optional[float] = None,
    dt: Optional[float] = None,
    integrator: Optional[Integrator] = None,
    model: Optional[Model] = None,
) -> Dict[str, Any]: ...
def scenario_fig_5_6(
    *,
    angle: Optional[float] = None,
    closed_form: Optional[bool] = None,
    duration: Optional[float] = None,
    dt: Optional[float] = None,
    integrator: Optional[Integrator] = None,
    model: Optional[Model] = None,
) -> Dict[str, Any]: ...
def scenario_macro_mini_coordination(
    *,
    step: Optional[ArrayLike] = None,
    circle_radius: Optional[float] = None,
    circle_frequency: Optional[float] = None,
    mid_range_gain: Optional[float] = None,
    dissipation: Optional[float] = None,
    gradient: Optional[str] = None,
    duration: Optional[float] = None,
    dt: Optional[float] = None,
    integrator: Optional[Integrator] = None,
    model: Optional[Model] = None,
) -> Dict[str, Any]: ...
def scenario_multi_arm_box_circle(
    *, dt: Optional[float] = None, per_stage: bool = False
) -> Dict[str, Any]:
    """Chapter 8 scenario (a): two PUMAs carry a box around a circle with a tension step."""
def scenario_multi_arm_plate_line() -> Dict[str, Any]:
    """Chapter 8 scenario (b): three PUMAs move and turn a plate, internal forces commanded."""
def scenario_multi_arm_pandas_posture(
    *, dt: Optional[float] = None, per_stage: bool = False
) -> Dict[str, Any]:
    """Chapter 8 scenario (c): two Pandas lift a box while their null-space postures swing."""
