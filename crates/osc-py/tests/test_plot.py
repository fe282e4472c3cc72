"""osc.plot: skeletons (segments at the frame origins, singular-direction arrows), the
configurations figure, time series and the trajectory figure; bad input raises ValueError."""

import subprocess
import sys

import numpy as np
import pytest

matplotlib = pytest.importorskip("matplotlib")
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import osc  # noqa: E402
import osc.plot  # noqa: E402

from conftest import MODELS  # noqa: E402


@pytest.fixture(autouse=True)
def close_figures():
    yield
    plt.close("all")


@pytest.fixture(scope="module")
def puma():
    return osc.models.puma560()


def random_q(model, seed=0):
    return np.random.default_rng(seed).uniform(-np.pi, np.pi, model.dof)


def body_lines(ax):
    return {line.get_gid(): line for line in ax.lines if str(line.get_gid()).startswith("body ")}


def arrow(ax):
    (quiver,) = [c for c in ax.collections if c.get_gid() == "singular_direction"]
    # Line3DCollection of the quiver: the shaft (tip, tail), then the two head strokes
    tip, tail = np.asarray(quiver._segments3d[0], dtype=float)
    return quiver, tail, tip


def test_import_does_not_need_matplotlib():
    code = "import sys, osc; osc.plot.skeleton; assert 'matplotlib' not in sys.modules"
    subprocess.run([sys.executable, "-c", code], check=True)


def test_skeleton_segments_join_the_body_origins(puma):
    q = random_q(puma)
    ax = osc.plot.skeleton(puma, q, frame="flange")
    origins = puma.frame_poses(q)[:, :3, 3]
    index = {name: i for i, name in enumerate(puma.frame_names)}
    lines = body_lines(ax)
    assert len(lines) == len(puma.parents) == 6
    assert len(ax.lines) == 6  # the flange is the origin of link6: no tool segment
    for b, parent in enumerate(puma.parents):
        start = origins[index["base_link"]] if parent < 0 else origins[index[f"link{parent + 1}"]]
        end = origins[index[f"link{b + 1}"]]
        segment = np.column_stack(lines[f"body {b}"].get_data_3d())
        np.testing.assert_allclose(segment, [start, end], atol=1e-12)
    (ee,) = [c for c in ax.collections if c.get_gid() == "end_effector"]
    np.testing.assert_allclose(np.column_stack(ee._offsets3d)[0], origins[index["flange"]], atol=1e-12)
    assert ax.get_xlabel() == "x [m]" and ax.get_zlabel() == "z [m]"
    spans = [np.ptp(ax.get_xlim3d()), np.ptp(ax.get_ylim3d()), np.ptp(ax.get_zlim3d())]
    np.testing.assert_allclose(spans, spans[0])  # equal scales


def test_skeleton_draws_the_tool_segment():
    m = osc.models.planar_3r()
    q = [0.3, -0.4, 0.5]
    ax = osc.plot.skeleton(m, q, frame="ee")
    (tool,) = [line for line in ax.lines if line.get_gid() == "tool"]
    np.testing.assert_allclose(
        np.column_stack(tool.get_data_3d()), [m.frame_position(q, "link3"), m.frame_position(q, "ee")], atol=1e-12
    )
    assert len(ax.lines) == 4


@pytest.mark.parametrize("name", sorted(MODELS))
def test_skeleton_of_every_bundled_model(name):
    m = osc.models.load(name)
    ax = osc.plot.skeleton(m, random_q(m, 1), frame=MODELS[name], title=name, label=name)
    assert len(body_lines(ax)) == len(m.parents)
    assert ax.get_title() == name
    assert name in [t.get_text() for t in ax.get_legend().get_texts()]


def test_arrow_at_the_end_effector(puma):
    q = random_q(puma, 2)
    ax = osc.plot.skeleton(puma, q, frame="flange", singular_direction=[0.0, 3.0, 4.0], arrow_length=0.5)
    quiver, tail, tip = arrow(ax)
    np.testing.assert_allclose(tail, puma.frame_position(q, "flange"), atol=1e-12)
    np.testing.assert_allclose(tip - tail, [0.0, 0.3, 0.4], atol=1e-12)
    assert quiver.get_label() == "singular direction (linear)"
    # the equal-aspect box holds the arrow
    for lim, x in zip([ax.get_xlim3d(), ax.get_ylim3d(), ax.get_zlim3d()], tip):
        assert lim[0] <= x <= lim[1]


def test_six_vector_linear_and_angular_parts(puma):
    q = random_q(puma, 3)
    p = puma.frame_position(q, "flange")
    ax = osc.plot.skeleton(puma, q, frame="flange", singular_direction=[1, 0, 0, 0, 5, 0])
    quiver, tail, tip = arrow(ax)
    np.testing.assert_allclose(tip - tail, [0.2, 0, 0], atol=1e-12)
    assert quiver.get_label() == "singular direction (linear)"

    ax = osc.plot.skeleton(puma, q, frame="flange", singular_direction=[0, 0, 0, 0, 0, -2.0])
    quiver, tail, tip = arrow(ax)
    np.testing.assert_allclose(tail, p, atol=1e-12)
    np.testing.assert_allclose(tip - tail, [0, 0, -0.2], atol=1e-12)
    assert quiver.get_label() == "singular direction (angular)"
    assert quiver.get_linestyle() != arrow(osc.plot.skeleton(puma, q, singular_direction=[1, 0, 0]))[0].get_linestyle()


def test_skeletons_share_an_axes(puma):
    ax = osc.plot.skeleton(puma, np.zeros(6), color="C0")
    osc.plot.skeleton(puma, random_q(puma), ax=ax, color="C1")
    assert len(body_lines(ax)) == 6 and len(ax.lines) == 12
    assert {line.get_color() for line in ax.lines} == {"C0", "C1"}


def test_configurations_figure(puma):
    qs = [[0, 0, 0, 0, 0.5, 0], [0.3, -0.5, -np.pi / 2, 0, 0.5, 0], [0.2, -0.6, 0.4, 0.5, 0, 0.4]]
    titles = ["head", "elbow", "wrist"]
    fig = osc.plot.configurations(
        puma, qs, frame="flange", singular_directions=[[0, 1, 0], None, [0, 0, 0, 1, 0, 0]], titles=titles
    )
    assert len(fig.axes) == 3
    assert [ax.get_title() for ax in fig.axes] == titles
    assert all(ax.name == "3d" for ax in fig.axes)
    arrows = [[c for c in ax.collections if c.get_gid() == "singular_direction"] for ax in fig.axes]
    assert [len(a) for a in arrows] == [1, 0, 1]


def test_time_series_lines_and_legend():
    t = np.linspace(0, 1, 50)
    y = np.column_stack([np.sin(t), np.cos(t), t])
    ax = osc.plot.time_series(t, y, labels=["x", "y", "z"], ylabel="m", title="ee", markers=[0.25, 0.5])
    assert len(ax.lines) == 5
    np.testing.assert_array_equal(ax.lines[1].get_ydata(), np.cos(t))
    assert [text.get_text() for text in ax.get_legend().get_texts()] == ["x", "y", "z"]
    assert [line.get_xdata()[0] for line in ax.lines if line.get_gid() == "marker"] == [0.25, 0.5]
    assert ax.get_xlabel() == "t [s]" and ax.get_ylabel() == "m" and ax.get_title() == "ee"

    ax = osc.plot.time_series(t, t**2, markers={"boundary": 0.7})
    assert len(ax.lines) == 2
    assert [text.get_text() for text in ax.get_legend().get_texts()] == ["boundary"]


def test_trajectory_figure():
    t = np.linspace(0, 2, 40)
    x = np.column_stack([t, 2 * t, 3 * t])
    q = np.column_stack([np.full_like(t, np.pi / 2), -t])
    fig = osc.plot.trajectory_figure(t, x, q, markers=[1.0], title="goal")
    top, bottom = fig.axes
    assert len(top.lines) == 4 and len(bottom.lines) == 3
    np.testing.assert_allclose(bottom.lines[0].get_ydata(), 90.0)
    assert [text.get_text() for text in top.get_legend().get_texts()] == ["x", "y", "z"]
    assert [text.get_text() for text in bottom.get_legend().get_texts()] == ["q1", "q2"]
    assert "deg" in bottom.get_ylabel()
    assert fig._suptitle.get_text() == "goal"


def test_bad_input(puma):
    q = np.zeros(6)
    with pytest.raises(ValueError, match=r"`q` must have shape \(6,\)"):
        osc.plot.skeleton(puma, np.zeros(5))
    with pytest.raises(ValueError, match="3 elements .* or 6 elements"):
        osc.plot.skeleton(puma, q, singular_direction=[1, 0])
    with pytest.raises(ValueError, match="nonzero"):
        osc.plot.skeleton(puma, q, singular_direction=np.zeros(6))
    with pytest.raises(ValueError, match="arrow_length"):
        osc.plot.skeleton(puma, q, singular_direction=[1, 0, 0], arrow_length=0)
    with pytest.raises(osc.OscError, match="unknown frame"):
        osc.plot.skeleton(puma, q, frame="nope")
    with pytest.raises(ValueError, match="3D Axes"):
        osc.plot.skeleton(puma, q, ax=plt.figure().add_subplot())
    with pytest.raises(ValueError, match="qs\\[1\\]"):
        osc.plot.configurations(puma, [q, np.zeros(7)])
    with pytest.raises(ValueError, match="`titles` must have one entry per configuration"):
        osc.plot.configurations(puma, [q, q, q], titles=["a", "b"])
    with pytest.raises(ValueError, match="`singular_directions`"):
        osc.plot.configurations(puma, [q, q], singular_directions=[[1, 0, 0]])
    with pytest.raises(ValueError, match="at least one"):
        osc.plot.configurations(puma, [])
    t = np.linspace(0, 1, 10)
    with pytest.raises(ValueError, match="N = len\\(t\\) = 10"):
        osc.plot.time_series(t, np.zeros((9, 2)))
    with pytest.raises(ValueError, match="`labels`"):
        osc.plot.time_series(t, np.zeros((10, 2)), labels=["a"])
    with pytest.raises(ValueError, match="`joint_labels`"):
        osc.plot.trajectory_figure(t, np.zeros((10, 3)), np.zeros((10, 6)), joint_labels=["a"])
    with pytest.raises(ValueError, match="`joints`"):
        osc.plot.trajectory_figure(t, np.zeros((10, 3)), np.zeros((11, 6)))
    assert plt.get_fignums() == [1]  # only the 2D axes above: a rejected call opens no figure


def test_ellipsoid_draws_the_mesh_and_holds_it_in_the_limits():
    panda = osc.models.panda()
    q = random_q(panda, 3)
    ax = osc.plot.skeleton(panda, q, frame="flange")
    mesh = panda.belted_ellipsoid(q, "flange", resolution=(7, 13), scale=0.05)
    artist = osc.plot.ellipsoid(ax, mesh, color="tab:orange", label="belted")
    assert artist.get_gid() == "ellipsoid" and artist in ax.collections
    for axis, lim in zip(range(3), (ax.get_xlim3d(), ax.get_ylim3d(), ax.get_zlim3d())):
        assert lim[0] <= mesh[..., axis].min() and mesh[..., axis].max() <= lim[1]
    wire = osc.plot.ellipsoid(ax, mesh, wireframe=True, gid="wire")
    assert wire.get_gid() == "wire"


@pytest.mark.parametrize(
    "mesh, kwargs",
    [
        (np.zeros((4, 3)), {}),
        (np.zeros((1, 5, 3)), {}),
        (np.full((3, 4, 3), np.nan), {}),
        (np.zeros((3, 4, 3)), {"alpha": 0.0}),
        (np.zeros((3, 4, 3)), {"alpha": 1.5}),
    ],
)
def test_ellipsoid_rejects_bad_input(mesh, kwargs):
    ax = plt.figure().add_subplot(projection="3d")
    with pytest.raises(ValueError):
        osc.plot.ellipsoid(ax, mesh, **kwargs)
    with pytest.raises(ValueError):
        osc.plot.ellipsoid(plt.figure().add_subplot(), np.zeros((3, 4, 3)))
