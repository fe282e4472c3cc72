"""Matplotlib figures of the notes: robot skeletons (with singular directions), inertia
ellipsoids and belted ellipsoids (chapter 6), and time series.

matplotlib is imported by the functions, not by ``import osc`` (install it with the
``examples`` extra). Every function takes numpy arrays (or sequences of numbers) and returns the
matplotlib object it drew into; nothing is shown or saved. ::

    import numpy as np, osc
    puma = osc.models.puma560()
    ax = osc.plot.skeleton(puma, np.zeros(6), frame="flange", singular_direction=[1, 0, 0])
    run = osc.scenarios.goal_position()["runs"]["goal_position"]
    fig = osc.plot.trajectory_figure(run["t"], run["x"], run["q"], markers=[0.5])
    fig.savefig("goal_position.png")
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from ._native import Model

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure
    from mpl_toolkits.mplot3d.axes3d import Axes3D

__all__ = ["skeleton", "configurations", "time_series", "trajectory_figure", "ellipsoid"]

Frame = Union[str, int]
#: Times of vertical marker lines: one time, a sequence of times, or {label: time}.
Markers = Union[float, Sequence[float], Mapping[str, float], None]

#: A 6-vector singular direction is drawn by its linear part when that part's norm exceeds
#: this fraction of the whole vector's norm, else by its angular part.
LINEAR_PART_TOLERANCE = 1e-6

_LINEAR_STYLE = dict(color="tab:red", linestyle="-", label="singular direction (linear)")
_ANGULAR_STYLE = dict(color="tab:purple", linestyle="--", label="singular direction (angular)")


# --- validation --------------------------------------------------------------------------------


def _joint_vector(model: Model, q: Any, name: str = "q") -> np.ndarray:
    q = np.asarray(q, dtype=float)
    if q.shape != (model.dof,):
        raise ValueError(f"`{name}` must have shape ({model.dof},), got an array of shape {q.shape}")
    if not np.all(np.isfinite(q)):
        raise ValueError(f"`{name}` must be finite, got {q}")
    return q


def _direction(d: Any) -> Tuple[np.ndarray, str]:
    """The vector to draw and its kind ("linear" or "angular") of a 3- or 6-vector."""
    d = np.asarray(d, dtype=float)
    if d.shape not in ((3,), (6,)):
        raise ValueError(
            "`singular_direction` must have 3 elements (v) or 6 elements ([v; ω]), "
            f"got an array of shape {d.shape}"
        )
    if not np.all(np.isfinite(d)):
        raise ValueError(f"`singular_direction` must be finite, got {d}")
    norm = np.linalg.norm(d)
    if norm == 0.0:
        raise ValueError("`singular_direction` must be nonzero")
    if d.shape == (3,) or np.linalg.norm(d[:3]) > LINEAR_PART_TOLERANCE * norm:
        return d[:3], "linear"
    return d[3:], "angular"


def _positive(value: float, name: str) -> float:
    value = float(value)
    if not (np.isfinite(value) and value > 0.0):
        raise ValueError(f"`{name}` must be a positive number, got {value}")
    return value


def _same_length(values: Optional[Sequence[Any]], k: int, name: str, of: str) -> None:
    if values is not None and len(values) != k:
        raise ValueError(f"`{name}` must have one entry per {of} ({k}), got {len(values)}")


def _series(t: Any, series: Any, name: str = "series") -> Tuple[np.ndarray, np.ndarray]:
    t = np.asarray(t, dtype=float)
    if t.ndim != 1:
        raise ValueError(f"`t` must be a 1-D array, got an array of shape {t.shape}")
    y = np.asarray(series, dtype=float)
    if y.ndim == 1:
        y = y[:, None]
    if y.ndim != 2 or y.shape[0] != t.shape[0]:
        raise ValueError(
            f"`{name}` must have shape (N,) or (N, k) with N = len(t) = {t.shape[0]}, "
            f"got an array of shape {np.shape(series)}"
        )
    return t, y


def _markers(markers: Markers) -> List[Tuple[Optional[str], float]]:
    if markers is None:
        return []
    if isinstance(markers, Mapping):
        items = [(str(k), v) for k, v in markers.items()]
    else:
        items = [(None, v) for v in np.atleast_1d(np.asarray(markers, dtype=float)).ravel()]
    out = []
    for label, time in items:
        time = float(time)
        if not np.isfinite(time):
            raise ValueError(f"`markers` must be finite times, got {time}")
        out.append((label, time))
    return out


# --- skeletons ----------------------------------------------------------------------------------


def _frame_index(model: Model, frame: Optional[Frame]) -> int:
    if frame is None:
        return len(model.frame_names) - 1
    model.frame_placement(frame)  # the model's own error for an unknown name or index
    return model.frame_index(frame) if isinstance(frame, str) else int(frame)


def _origins(model: Model, q: np.ndarray) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(base origin (3), body origins (B, 3), frame origins (F, 3)) at q, base frame."""
    poses = model.frame_poses(q)
    bodies = [(-1 if b is None or b < 0 else b) for b in model.frame_bodies]
    n_bodies = len(model.parents)
    base = np.zeros(3)
    body_origins = np.full((n_bodies, 3), np.nan)
    for f in reversed(range(len(bodies))):  # the first frame of each body wins
        # the body frame is the frame pose times the inverse of its placement in the body
        T = poses[f] @ np.linalg.inv(model.frame_placement(f))
        if bodies[f] < 0:
            base = T[:3, 3]
        else:
            body_origins[bodies[f]] = T[:3, 3]
    if np.isnan(body_origins).any():
        missing = sorted(set(np.nonzero(np.isnan(body_origins))[0]))
        raise ValueError(f"the model has bodies without a frame: {missing}")
    return base, body_origins, poses[:, :3, 3]


def _set_equal_limits(ax: "Axes3D", extra: List[np.ndarray], keep_limits: bool) -> None:
    points = [np.column_stack(line.get_data_3d()) for line in ax.lines] + extra
    if keep_limits:
        lims = np.array([ax.get_xlim3d(), ax.get_ylim3d(), ax.get_zlim3d()])
        points.append(lims.T)
    p = np.vstack([np.asarray(x, dtype=float).reshape(-1, 3) for x in points])
    lo, hi = p.min(axis=0), p.max(axis=0)
    center = (lo + hi) / 2
    half = (hi - lo).max() / 2
    half = half * 1.05 if half > 0 else 0.5
    ax.set_xlim3d(center[0] - half, center[0] + half)
    ax.set_ylim3d(center[1] - half, center[1] + half)
    ax.set_zlim3d(center[2] - half, center[2] + half)
    ax.set_box_aspect((1, 1, 1))


def skeleton(
    model: Model,
    q: Any,
    *,
    ax: Optional["Axes3D"] = None,
    frame: Optional[Frame] = None,
    singular_direction: Optional[Any] = None,
    arrow_length: float = 0.2,
    title: Optional[str] = None,
    color: Optional[Any] = None,
    label: Optional[str] = None,
) -> "Axes3D":
    """Draw the skeleton of ``model`` at ``q`` in 3D.

    One line per body, from its parent's origin (the base origin for a root body) to its own
    origin (gid ``"body <i>"``), plus one from the end-effector's body origin to the
    end-effector origin when they differ (gid ``"tool"``); dots at the joint origins, a square
    at the base and a star at the end-effector. Equal axis scales, axes in metres.

    Parameters
    ----------
    model : Model
        Any model (``osc.models.<name>()``, ``Model.from_urdf``, ...).
    q : array_like, shape (n,)
        Joint positions.
    ax : Axes3D, optional
        3D axes to draw into (default: a new figure). Several skeletons may share one.
    frame : str or int, optional
        The end-effector frame (default: the model's last frame, e.g. ``flange``).
    singular_direction : array_like, shape (3,) or (6,), optional
        Drawn as an arrow of length ``arrow_length`` at the end-effector origin (gid
        ``"singular_direction"``). A 6-vector [v; ω] is drawn by its linear part v, or by its
        angular part ω (dashed, another colour) when v is negligible.
    arrow_length : float
        Length of the arrow (m).
    title, color, label : optional
        Axes title, line colour (default: the next colour of the cycle), legend label.

    Returns
    -------
    Axes3D
        The axes drawn into.

    Raises
    ------
    ValueError
        ``q`` of the wrong shape, a ``singular_direction`` not of length 3 or 6 (or zero), a
        non-positive ``arrow_length``, a 2D ``ax``; the model's :class:`OscError` for an
        unknown frame.
    """
    q = _joint_vector(model, q)
    ee = _frame_index(model, frame)
    arrow = None if singular_direction is None else _direction(singular_direction)
    arrow_length = _positive(arrow_length, "arrow_length")
    if ax is not None and getattr(ax, "name", None) != "3d":
        raise ValueError("`ax` must be a 3D Axes (created with projection='3d')")
    base, origins, frame_origins = _origins(model, q)
    if ax is None:
        import matplotlib.pyplot as plt

        ax = plt.figure().add_subplot(projection="3d")
    keep_limits = bool(ax.lines or ax.collections)

    parents = model.parents
    for b, p in enumerate(parents):
        start = base if p is None or p < 0 else origins[p]
        segment = np.vstack([start, origins[b]])
        (line,) = ax.plot(*segment.T, color=color, linewidth=2.5, solid_capstyle="round")
        line.set_gid(f"body {b}")
        if b == 0 and label is not None:
            line.set_label(label)
        color = line.get_color()
    ee_origin = frame_origins[ee]
    ee_body = model.frame_bodies[ee]
    ee_parent = base if ee_body is None or ee_body < 0 else origins[ee_body]
    if not np.allclose(ee_parent, ee_origin, rtol=0.0, atol=1e-12):
        segment = np.vstack([ee_parent, ee_origin])
        (line,) = ax.plot(*segment.T, color=color, linewidth=2.5, solid_capstyle="round")
        line.set_gid("tool")
    ax.scatter(*base, marker="s", s=60, color=color, edgecolors="k", gid="base")
    ax.scatter(*origins.T, marker="o", s=25, color=color, edgecolors="k", gid="joints")
    ax.scatter(*ee_origin, marker="*", s=150, color=color, edgecolors="k", gid="end_effector")

    extra = []
    if arrow is not None:
        vector, kind = arrow
        style = _LINEAR_STYLE if kind == "linear" else _ANGULAR_STYLE
        ax.quiver(
            *ee_origin, *vector, length=arrow_length, normalize=True, linewidth=2,
            arrow_length_ratio=0.25, gid="singular_direction", **style,
        )
        extra.append(ee_origin + arrow_length * vector / np.linalg.norm(vector))
    _set_equal_limits(ax, extra, keep_limits)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    if title is not None:
        ax.set_title(title)
    if label is not None or arrow is not None:
        ax.legend(loc="upper left", fontsize="small")
    return ax


def configurations(
    model: Model,
    qs: Any,
    *,
    frame: Optional[Frame] = None,
    singular_directions: Optional[Sequence[Optional[Any]]] = None,
    titles: Optional[Sequence[Optional[str]]] = None,
    arrow_length: float = 0.2,
) -> "Figure":
    """One 3D :func:`skeleton` per configuration, side by side (e.g. the three basic singular
    configurations of the PUMA with their singular directions).

    Parameters
    ----------
    model : Model
        The robot.
    qs : array_like, shape (k, n)
        The configurations.
    frame : str or int, optional
        The end-effector frame (default: the model's last frame).
    singular_directions : sequence of k array_like or None, optional
        A 3- or 6-vector per configuration (None: no arrow), see :func:`skeleton`.
    titles : sequence of k str, optional
        A title per subplot.
    arrow_length : float
        Length of the arrows (m).

    Returns
    -------
    Figure
        The figure; its k axes are ``fig.axes``.

    Raises
    ------
    ValueError
        No configuration, a configuration of the wrong length, ``singular_directions`` or
        ``titles`` not of length k, or a bad singular direction.
    """
    qs = [_joint_vector(model, q, f"qs[{i}]") for i, q in enumerate(qs)]
    k = len(qs)
    if k == 0:
        raise ValueError("`qs` must hold at least one configuration")
    _same_length(singular_directions, k, "singular_directions", "configuration")
    _same_length(titles, k, "titles", "configuration")
    directions = list(singular_directions) if singular_directions is not None else [None] * k
    for d in directions:
        if d is not None:
            _direction(d)
    _positive(arrow_length, "arrow_length")
    _frame_index(model, frame)

    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(4.5 * k, 4.8))
    for i, q in enumerate(qs):
        ax = fig.add_subplot(1, k, i + 1, projection="3d")
        skeleton(
            model, q, ax=ax, frame=frame, singular_direction=directions[i],
            arrow_length=arrow_length, title=None if titles is None else titles[i],
        )
    return fig


# --- time series --------------------------------------------------------------------------------


def time_series(
    t: Any,
    series: Any,
    *,
    labels: Optional[Sequence[str]] = None,
    ylabel: Optional[str] = None,
    title: Optional[str] = None,
    ax: Optional["Axes"] = None,
    markers: Markers = None,
) -> "Axes":
    """Plot the columns of ``series`` against ``t`` (e.g. end-effector coordinates or joint
    angles vs time).

    Parameters
    ----------
    t : array_like, shape (N,)
        Times (s).
    series : array_like, shape (N,) or (N, k)
        One line per column.
    labels : sequence of k str, optional
        Legend labels of the columns.
    ylabel, title : str, optional
        The y-axis label and the title (the x axis is ``t [s]``).
    ax : Axes, optional
        Axes to draw into (default: a new figure).
    markers : float, sequence of float or {label: float}, optional
        Times of dotted vertical lines (gid ``"marker"``), e.g. when a neighbourhood
        boundary is crossed; labelled ones appear in the legend.

    Returns
    -------
    Axes
        The axes drawn into (``ax.lines``: the k series, then the markers).

    Raises
    ------
    ValueError
        ``t`` not 1-D, ``series`` rows not matching ``t``, ``labels`` not of length k, or a
        non-finite marker time.
    """
    t, y = _series(t, series)
    _same_length(labels, y.shape[1], "labels", "column of `series`")
    marks = _markers(markers)
    if ax is None:
        import matplotlib.pyplot as plt

        ax = plt.figure().add_subplot()
    lines = ax.plot(t, y)
    if labels is not None:
        for line, text in zip(lines, labels):
            line.set_label(text)
    for text, time in marks:
        line = ax.axvline(time, color="0.35", linestyle=":", linewidth=1.2, gid="marker")
        if text is not None:
            line.set_label(text)
    ax.set_xlabel("t [s]")
    if ylabel is not None:
        ax.set_ylabel(ylabel)
    if title is not None:
        ax.set_title(title)
    if labels is not None or any(text is not None for text, _ in marks):
        ax.legend(fontsize="small")
    return ax


def _default_labels(k: int, names: Sequence[str], prefix: str) -> List[str]:
    return list(names[:k]) if k <= len(names) else [f"{prefix}{i + 1}" for i in range(k)]


def trajectory_figure(
    t: Any,
    end_effector: Any,
    joints: Any,
    *,
    ee_labels: Optional[Sequence[str]] = None,
    joint_labels: Optional[Sequence[str]] = None,
    markers: Markers = None,
    title: Optional[str] = None,
) -> "Figure":
    """End-effector coordinates (top) and joint angles in degrees (bottom) against time.

    Parameters
    ----------
    t : array_like, shape (N,)
        Times (s).
    end_effector : array_like, shape (N, m)
        End-effector coordinates (m), e.g. the ``x`` of a scenario run.
    joints : array_like, shape (N, n)
        Joint angles (rad), plotted in degrees.
    ee_labels, joint_labels : sequence of str, optional
        Legend labels (default: x, y, z and q1 .. qn).
    markers : float, sequence of float or {label: float}, optional
        Times of vertical lines on both panels (see :func:`time_series`).
    title : str, optional
        The figure title.

    Returns
    -------
    Figure
        The figure; ``fig.axes`` are the two panels (shared time axis).

    Raises
    ------
    ValueError
        Arrays whose rows do not match ``t``, or labels of the wrong length.
    """
    _, ee = _series(t, end_effector, "end_effector")
    _, q = _series(t, joints, "joints")
    ee_labels = _default_labels(ee.shape[1], ["x", "y", "z"], "x") if ee_labels is None else ee_labels
    joint_labels = _default_labels(q.shape[1], [], "q") if joint_labels is None else joint_labels
    _same_length(ee_labels, ee.shape[1], "ee_labels", "column of `end_effector`")
    _same_length(joint_labels, q.shape[1], "joint_labels", "column of `joints`")
    _markers(markers)

    import matplotlib.pyplot as plt

    fig, (top, bottom) = plt.subplots(2, 1, sharex=True, figsize=(8, 6.5))
    time_series(t, ee, labels=ee_labels, ylabel="end-effector coordinates [m]", ax=top, markers=markers)
    time_series(t, np.degrees(q), labels=joint_labels, ylabel="joint angles [deg]", ax=bottom, markers=markers)
    top.set_xlabel("")
    if title is not None:
        fig.suptitle(title)
    fig.tight_layout()
    return fig


def ellipsoid(
    ax: "Axes3D",
    mesh: Any,
    *,
    color: Optional[Any] = None,
    alpha: float = 0.35,
    label: Optional[str] = None,
    wireframe: bool = False,
    gid: str = "ellipsoid",
) -> Any:
    """Draw a closed surface given as a (rows, cols, 3) vertex grid — the output of
    ``Model.inertia_ellipsoid`` or ``Model.belted_ellipsoid`` (world coordinates) — into the
    3D axes ``ax`` (e.g. the axes of :func:`skeleton`, so that it sits at the end effector),
    and widen the equal-scale limits to hold it.

    Parameters
    ----------
    ax : Axes3D
        3D axes (created with ``projection="3d"``).
    mesh : array_like, shape (rows, cols, 3)
        Vertices, finite; rows ≥ 2, cols ≥ 2.
    color, alpha, label : optional
        Face colour (default: the next colour of the cycle), opacity in (0, 1], legend label.
    wireframe : bool
        Draw the grid lines only (``plot_wireframe``) instead of a shaded surface.
    gid : str
        The gid of the drawn collection.

    Returns
    -------
    The matplotlib collection drawn.

    Raises
    ------
    ValueError
        A 2D ``ax``, a mesh of the wrong shape or with non-finite values, ``alpha`` not in
        (0, 1].
    """
    if getattr(ax, "name", None) != "3d":
        raise ValueError("`ax` must be a 3D Axes (created with projection='3d')")
    m = np.asarray(mesh, dtype=float)
    if m.ndim != 3 or m.shape[2] != 3 or m.shape[0] < 2 or m.shape[1] < 2:
        raise ValueError(f"`mesh` must have shape (rows, cols, 3), got {m.shape}")
    if not np.isfinite(m).all():
        raise ValueError("`mesh` holds non-finite values")
    alpha = float(alpha)
    if not (0.0 < alpha <= 1.0):
        raise ValueError(f"`alpha` must be in (0, 1], got {alpha}")
    keep_limits = bool(ax.lines or ax.collections)
    if color is None:
        try:
            color = ax._get_lines.get_next_color()
        except AttributeError:  # pragma: no cover - older matplotlib
            color = "tab:blue"
    x, y, z = m[..., 0], m[..., 1], m[..., 2]
    if wireframe:
        artist = ax.plot_wireframe(x, y, z, color=color, alpha=alpha, linewidth=0.6)
    else:
        artist = ax.plot_surface(
            x, y, z, color=color, alpha=alpha, linewidth=0.2, edgecolor=color, shade=True
        )
    artist.set_gid(gid)
    if label is not None:
        artist.set_label(label)
    _set_equal_limits(ax, [m.reshape(-1, 3)], keep_limits)
    return artist
