"""Chapter 6, inertial properties: Model.effective_mass / effective_inertia /
effective_inertial_property / inertial_properties / inertial_map / inertia_ellipsoid /
belted_ellipsoid against numpy computations from mass_matrix and point_jacobian, the radius
identities of the ellipsoid (√m_u) and the belted ellipsoid (m_u, eq. 6.8), the response to a
unit force through forward_dynamics, Corke's published Λ0(qn), and bad input."""

import numpy as np
import pytest

import osc

ARMS = [("puma560_corke", "flange"), ("panda", "flange"), ("ur5", "tool0")]
OFFSET = np.array([0.02, -0.01, 0.1])


def random_q(model, seed):
    return np.random.default_rng(seed).uniform(-2.5, 2.5, model.dof)


def unit(v):
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def reference_inverse(model, q, frame, point=None):
    """J0 A⁻¹ J0ᵀ with numpy (dense inverse) at the frame origin or at ``point``."""
    j = model.jacobian(q, frame) if point is None else model.point_jacobian(q, frame, point)
    return j @ np.linalg.inv(model.mass_matrix(q)) @ j.T


@pytest.mark.parametrize("name, frame", ARMS)
@pytest.mark.parametrize("seed", [1, 2, 3])
def test_values_match_numpy(name, frame, seed):
    model = osc.models.load(name)
    q = random_q(model, seed)
    rng = np.random.default_rng(100 + seed)
    for point in (None, OFFSET):
        ref = reference_inverse(model, q, frame, point)
        props = model.inertial_properties(q, frame, point=point)
        scale = np.abs(ref).max()
        np.testing.assert_allclose(props["inertia_inverse"], ref, atol=1e-11 * scale, rtol=0)
        np.testing.assert_allclose(props["linear_inertia_inverse"], ref[:3, :3], atol=1e-11 * scale, rtol=0)
        np.testing.assert_allclose(props["angular_inertia_inverse"], ref[3:, 3:], atol=1e-11 * scale, rtol=0)
        np.testing.assert_allclose(props["coupling"], ref[:3, 3:], atol=1e-11 * scale, rtol=0)
        np.testing.assert_allclose(props["linear_inertia"], np.linalg.inv(ref[:3, :3]), rtol=1e-9)
        np.testing.assert_allclose(props["angular_inertia"], np.linalg.inv(ref[3:, 3:]), rtol=1e-9)
        pose = model.frame_pose(q, frame)
        where = pose[:3, 3] if point is None else pose[:3, :3] @ point + pose[:3, 3]
        np.testing.assert_allclose(props["point"], where, atol=1e-14)
        for _ in range(5):
            u = rng.normal(size=3)
            m = model.effective_mass(q, frame, u, point=point)
            assert m == pytest.approx(1.0 / (unit(u) @ ref[:3, :3] @ unit(u)), rel=1e-11)
            i = model.effective_inertia(q, frame, u)
            assert i == pytest.approx(1.0 / (unit(u) @ ref[3:, 3:] @ unit(u)), rel=1e-11)
            w = rng.normal(size=6)
            s = model.effective_inertial_property(q, frame, w, point=point)
            assert s == pytest.approx(1.0 / (unit(w) @ ref @ unit(w)), rel=1e-11)
        for key, block in (("mass_extremes", ref[:3, :3]), ("inertia_extremes", ref[3:, 3:])):
            ext = props[key]
            lam = np.linalg.eigvalsh(block)
            assert ext["minimum"] == pytest.approx(1.0 / lam[-1], rel=1e-10)
            assert ext["maximum"] == pytest.approx(1.0 / lam[0], rel=1e-10)
            np.testing.assert_allclose(ext["values"], np.sort(1.0 / lam), rtol=1e-10)
            d = ext["minimum_direction"]
            assert 1.0 / (d @ block @ d) == pytest.approx(ext["minimum"], rel=1e-10)
            d = ext["maximum_direction"]
            assert 1.0 / (d @ block @ d) == pytest.approx(ext["maximum"], rel=1e-10)
            np.testing.assert_allclose(ext["directions"].T @ ext["directions"], np.eye(3), atol=1e-12)


def test_effective_mass_is_the_response_to_a_unit_force():
    """From rest, g = 0: Γ = J_vᵀ u gives uᵀ J_v q̈ = 1/m_u; Γ = J_ωᵀ u gives 1/I_u."""
    model = osc.models.panda(gravity_acceleration=[0, 0, 0])
    q = random_q(model, 7)
    j = model.point_jacobian(q, "flange", OFFSET)
    for u in (np.array([1.0, 0, 0]), unit([0.3, -0.5, 0.8])):
        qdd = model.forward_dynamics(q, np.zeros(model.dof), j[:3].T @ u)
        assert u @ j[:3] @ qdd == pytest.approx(1.0 / model.effective_mass(q, "flange", u, point=OFFSET), rel=1e-12)
        qdd = model.forward_dynamics(q, np.zeros(model.dof), j[3:].T @ u)
        assert u @ j[3:] @ qdd == pytest.approx(1.0 / model.effective_inertia(q, "flange", u), rel=1e-12)


@pytest.mark.parametrize("kind", ["linear", "angular"])
def test_ellipsoid_radii_are_sqrt_m_u_and_belted_radii_m_u(kind):
    model = osc.models.panda()
    q = random_q(model, 4)
    props = model.inertial_properties(q, "flange")
    block = props["linear_inertia_inverse" if kind == "linear" else "angular_inertia_inverse"]
    centre = props["point"]
    dirs, values = model.inertial_map(q, "flange", kind=kind, resolution=(9, 17))
    plain = model.inertia_ellipsoid(q, "flange", kind=kind, resolution=(9, 17))
    belted = model.belted_ellipsoid(q, "flange", kind=kind, resolution=(9, 17))
    assert dirs.shape == plain.shape == belted.shape == (9, 17, 3) and values.shape == (9, 17)
    np.testing.assert_allclose(np.linalg.norm(dirs, axis=2), 1.0, atol=1e-15)
    np.testing.assert_allclose(dirs[:, 0], dirs[:, -1], atol=1e-15)  # closed in longitude
    expected = 1.0 / np.einsum("rci,ij,rcj->rc", dirs, block, dirs)
    np.testing.assert_allclose(values, expected, rtol=1e-12)
    v, w = plain - centre, belted - centre
    np.testing.assert_allclose(np.linalg.norm(v, axis=2), np.sqrt(values), rtol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(w, axis=2), values, rtol=1e-12)
    # w = ‖v‖ v (Fig. 6.3); vᵀΛ⁻¹v = 1; (6.8) wᵀΛ⁻¹w / √(wᵀw) = 1.
    np.testing.assert_allclose(w, v * np.linalg.norm(v, axis=2, keepdims=True), rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(np.einsum("rci,ij,rcj->rc", v, block, v), 1.0, rtol=1e-12)
    eq_6_8 = np.einsum("rci,ij,rcj->rc", w, block, w) / np.linalg.norm(w, axis=2)
    np.testing.assert_allclose(eq_6_8, 1.0, rtol=1e-12)
    # scale and resolution conventions
    scaled = model.belted_ellipsoid(q, "flange", kind=kind, resolution=(9, 17), scale=0.01)
    np.testing.assert_allclose(scaled - centre, 0.01 * w, rtol=1e-12, atol=1e-15)
    assert model.belted_ellipsoid(q, "flange", kind=kind, resolution=5).shape == (5, 9, 3)
    assert model.inertia_ellipsoid(q, "flange").shape == (19, 37, 3)


def test_extremes_bound_the_map():
    model = osc.models.ur5()
    q = random_q(model, 9)
    props = model.inertial_properties(q, "tool0")
    _, values = model.inertial_map(q, "tool0", resolution=(91, 181))
    ext = props["mass_extremes"]
    assert values.min() >= ext["minimum"] * (1 - 1e-12)
    assert values.max() <= ext["maximum"] * (1 + 1e-12)
    assert values.min() == pytest.approx(ext["minimum"], rel=(np.pi / 90) ** 2)
    assert values.max() == pytest.approx(ext["maximum"], rel=(np.pi / 90) ** 2 * ext["maximum"] / ext["minimum"])


def test_puma_inertia_matches_published_and_bounds_the_effective_mass(puma_reference):
    """Corke's Λ0(qn) (RTB-python test_inertia_x, flange = DH frame-6 origin, [v; ω] base
    frame) is the inverse of our inertia_inverse to 1.5e-4; m_u ≤ uᵀ[Λ0]_vv u."""
    published = np.array(puma_reference["reference_values"]["rtb_python_tests"]["inertia_x_qn"]["value"])
    model = osc.models.puma560_corke()
    qn = np.array([0.0, np.pi / 4, np.pi, 0.0, np.pi / 4, 0.0])
    props = model.inertial_properties(qn, "flange")
    assert np.abs(np.linalg.inv(props["inertia_inverse"]) - published).max() <= 1.5e-4
    pv = np.linalg.inv(published)[:3, :3]
    rng = np.random.default_rng(5)
    for _ in range(10):
        u = unit(rng.normal(size=3))
        m = model.effective_mass(qn, "flange", u)
        assert m == pytest.approx(1.0 / (u @ pv @ u), rel=5e-4)
        assert m <= u @ props["linear_inertia"] @ u * (1 + 1e-12) <= u @ published[:3, :3] @ u


@pytest.mark.parametrize(
    "call",
    [
        lambda m, q: m.effective_mass(q, "flange", [0, 0, 0]),
        lambda m, q: m.effective_inertia(q, "flange", [0.0, 0.0, 0.0]),
        lambda m, q: m.effective_inertial_property(q, "flange", np.zeros(6)),
        lambda m, q: m.effective_mass(q, "panda_link0", [1, 0, 0]),
        lambda m, q: m.inertial_properties(q, "panda_link0"),
        lambda m, q: m.effective_mass(q, "flange", [1, 0, 0], point=[0, np.nan, 0]),
        lambda m, q: m.inertial_map(q, "flange", kind="diagonal"),
        lambda m, q: m.inertial_map(q, "flange", kind=3),
        lambda m, q: m.belted_ellipsoid(q, "flange", resolution=1),
        lambda m, q: m.belted_ellipsoid(q, "flange", resolution=(5, 2)),
        lambda m, q: m.belted_ellipsoid(q, "flange", resolution="fine"),
        lambda m, q: m.belted_ellipsoid(q, "flange", resolution=True),
        lambda m, q: m.belted_ellipsoid(q, "flange", resolution=(5, -3)),
        lambda m, q: m.inertia_ellipsoid(q, "flange", scale=0.0),
        lambda m, q: m.inertia_ellipsoid(q, "flange", scale=-1.0),
        lambda m, q: m.inertia_ellipsoid(q, "flange", scale=np.nan),
        lambda m, q: m.inertia_ellipsoid(q, "flange", scale="big"),
        lambda m, q: m.inertia_ellipsoid(q, "flange", kind="rotational"),
    ],
)
def test_bad_input_raises_osc_error(call):
    model = osc.models.panda()
    with pytest.raises(osc.OscError):
        call(model, random_q(model, 0))


def test_unbounded_effective_mass_raises():
    """At the PUMA's stretched-elbow singularity J_v loses rank: the effective mass along the
    arm is unbounded (OscError) and Λ_v does not exist."""
    model = osc.models.puma560_corke()
    # Elbow lock of the standard-DH model: d4 cos q3 + a3 sin q3 = 0.
    q = np.array([0.0, 0.3, np.arctan2(-0.4318, 0.0203), 0.0, 0.5, 0.0])
    with pytest.raises(osc.OscError):
        model.inertial_properties(q, "flange")
    j = model.jacobian(q, "flange")[:3]
    _, _, vt = np.linalg.svd(j @ np.linalg.inv(model.mass_matrix(q)) @ j.T)
    with pytest.raises(osc.OscError):
        model.effective_mass(q, "flange", vt[-1])
