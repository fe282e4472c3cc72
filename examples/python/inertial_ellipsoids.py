"""Inertial properties at the end effector (chapter 6 of the notes, Fig. 6.2, 6.4 and 6.5).

* ``inertial_ellipsoids.png`` (Fig. 6.2 / 6.4): the PUMA 560 and the Panda at two poses each,
  the ellipsoid vᵀ Λ_v⁻¹ v = 1 (radius √m_u along u) beside the belted ellipsoid
  wᵀ Λ_v⁻¹ w / √(wᵀ w) = 1 (eq. 6.8, radius m_u: the effective mass itself), drawn at the
  flange of the arm's skeleton. One length scale per robot and kind, so the poses compare.
* ``inertial_ellipsoids_fig_6_5.png`` (Fig. 6.5): the Panda (7 dof) moving through its
  self-motion with the flange pose held fixed — q̇ along the null space of J0 (6 × 7), each
  step corrected back onto the pose by ``Model.inverse_kinematics`` (pose error < 1e-6
  checked at every step) — with the belted ellipsoid of the effective mass at a few points of
  the motion, and m_u along the base axes against the self-motion arc length.

Prints the range (min, max) of m_u along x0 over the self-motion. Usage:
python examples/python/inertial_ellipsoids.py [out_dir]
"""

import sys

import numpy as np

import _figures  # noqa: F401
import matplotlib.pyplot as plt

import osc
import osc.plot

FRAME = "flange"
#: Largest drawn radius (m) of each robot's ellipsoids.
DRAWN_RADIUS = 0.25
RESOLUTION = (25, 49)


def poses():
    """(label, model, [(pose label, q), ...]) for Fig. 6.2 / 6.4."""
    puma = osc.models.puma560_corke()
    panda = osc.models.panda()
    return [
        ("PUMA 560", puma, [
            ("q = (0, π/4, π, 0, π/4, 0)", np.array([0.0, np.pi / 4, np.pi, 0.0, np.pi / 4, 0.0])),
            ("q = (0.6, 0.5, 2.8, 0, 0.8, 0)", np.array([0.6, 0.5, 2.8, 0.0, 0.8, 0.0])),
        ]),
        ("Panda", panda, [
            ("ready pose", np.array([0.0, -np.pi / 4, 0.0, -3 * np.pi / 4, 0.0, np.pi / 2, np.pi / 4])),
            ("reaching out", np.array([0.4, 0.3, 0.0, -1.4, 0.0, 1.8, 0.7])),
        ]),
    ]


def ellipsoids_figure(out_dir):
    rows = poses()
    fig = plt.figure(figsize=(18, 9.5))
    k = 0
    summary = {}
    for robot, model, qs in rows:
        m_max = max(model.inertial_properties(q, FRAME)["mass_extremes"]["maximum"] for _, q in qs)
        scales = {"ellipsoid": DRAWN_RADIUS / np.sqrt(m_max), "belted": DRAWN_RADIUS / m_max}
        for pose, q in qs:
            props = model.inertial_properties(q, FRAME)
            ext = props["mass_extremes"]
            summary[f"{robot}, {pose}"] = (ext["minimum"], ext["maximum"])
            for kind in ("ellipsoid", "belted"):
                k += 1
                ax = fig.add_subplot(2, 4, k, projection="3d")
                osc.plot.skeleton(model, q, ax=ax, frame=FRAME, color="0.3")
                if kind == "ellipsoid":
                    mesh = model.inertia_ellipsoid(q, FRAME, resolution=RESOLUTION, scale=scales[kind])
                    name = "ellipsoid vᵀΛ_v⁻¹v = 1 (radius √m_u)"
                    color = "tab:blue"
                else:
                    mesh = model.belted_ellipsoid(q, FRAME, resolution=RESOLUTION, scale=scales[kind])
                    name = "belted ellipsoid (6.8) (radius m_u)"
                    color = "tab:orange"
                osc.plot.ellipsoid(ax, mesh, color=color, alpha=0.3)
                ax.set_title(
                    f"{robot}, {pose}\n{name}\nm_u ∈ [{ext['minimum']:.2f}, {ext['maximum']:.2f}] kg",
                    fontsize=9,
                )
    fig.suptitle(
        "Effective mass at the flange (Fig. 6.2 / 6.4): ellipsoid (blue, radius √m_u) beside "
        "belted ellipsoid (orange, radius m_u)"
    )
    fig.tight_layout()
    fig.savefig(out_dir / "inertial_ellipsoids.png", dpi=80)
    plt.close(fig)
    return summary


def null_direction(model, q, previous):
    """The unit vector spanning the null space of J0(q) (6 × 7), with the sign of `previous`."""
    _, s, vt = np.linalg.svd(model.jacobian(q, FRAME))
    z = vt[-1]
    if previous is not None and z @ previous < 0:
        z = -z
    return z


def self_motion(model, q0, step=0.02, max_steps=120):
    """Configurations along the self-motion through q0 at the fixed flange pose, both ways,
    stopping at a joint limit; with the largest pose error met (after correction)."""
    target = model.frame_pose(q0, FRAME)
    lo, hi = model.lower_limits, model.upper_limits
    worst = 0.0
    branches = []
    for sign in (1.0, -1.0):
        q, z, path = q0.copy(), None, []
        for _ in range(max_steps):
            z = null_direction(model, q, z if z is not None else sign * null_direction(model, q0, None))
            # midpoint step along the null space, then back onto the pose
            z_mid = null_direction(model, q + 0.5 * step * z, z)
            trial = q + step * z_mid
            trial, info = model.inverse_kinematics(FRAME, target, trial, max_iterations=50)
            pose = model.frame_pose(trial, FRAME)
            error = max(np.abs(pose[:3, 3] - target[:3, 3]).max(), np.abs(pose[:3, :3] - target[:3, :3]).max())
            if np.any(trial < lo + 0.05) or np.any(trial > hi - 0.05):
                break
            if error >= 1e-6:
                raise RuntimeError(f"pose error {error:.1e} on the self-motion")
            worst = max(worst, error)
            q = trial
            path.append(q.copy())
        branches.append(path)
    qs = branches[1][::-1] + [q0.copy()] + branches[0]
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(qs, axis=0), axis=1))])
    return np.array(qs), arc - arc[len(branches[1])], worst


def self_motion_figure(out_dir):
    panda = osc.models.panda()
    q0 = np.array([0.0, -np.pi / 4, 0.0, -3 * np.pi / 4, 0.0, np.pi / 2, np.pi / 4])
    qs, arc, worst = self_motion(panda, q0)
    axes_u = np.eye(3)
    masses = np.array([[panda.effective_mass(q, FRAME, u) for u in axes_u] for q in qs])
    extremes = np.array(
        [[panda.inertial_properties(q, FRAME)["mass_extremes"][k] for k in ("minimum", "maximum")] for q in qs]
    )
    picks = np.linspace(0, len(qs) - 1, 4).round().astype(int)
    scale = DRAWN_RADIUS / extremes[picks, 1].max()
    fig = plt.figure(figsize=(16, 8))
    colors = ["tab:blue", "tab:orange", "tab:green", "tab:red"]
    for i, (p, c) in enumerate(zip(picks, colors)):
        ax = fig.add_subplot(2, 4, i + 1, projection="3d")
        osc.plot.skeleton(panda, qs[p], ax=ax, frame=FRAME, color="0.3")
        mesh = panda.belted_ellipsoid(qs[p], FRAME, resolution=RESOLUTION, scale=scale)
        osc.plot.ellipsoid(ax, mesh, color=c, alpha=0.35)
        ax.view_init(elev=20, azim=-60)
        ax.set_title(
            f"s = {arc[p]:+.2f} rad: m_x = {masses[p, 0]:.2f} kg\nm_u ∈ [{extremes[p, 0]:.2f}, {extremes[p, 1]:.2f}] kg",
            fontsize=9,
        )
    ax = fig.add_subplot(2, 1, 2)
    for j, name in enumerate("xyz"):
        ax.plot(arc, masses[:, j], label=f"m_u along {name}0")
    ax.fill_between(arc, extremes[:, 0], extremes[:, 1], color="0.85", label="[min, max] over directions")
    for p, c in zip(picks, colors):
        ax.axvline(arc[p], color=c, linestyle=":")
    ax.set_xlabel("self-motion arc length s = ∫‖q̇‖ [rad] (flange pose fixed)")
    ax.set_ylabel("effective mass [kg]")
    ax.legend(fontsize="small")
    ax.grid(alpha=0.3)
    fig.suptitle("Fig. 6.5: effective mass of the Panda along its self-motion (belted ellipsoids)")
    fig.tight_layout()
    fig.savefig(out_dir / "inertial_ellipsoids_fig_6_5.png", dpi=80)
    plt.close(fig)
    return {
        "self_motion_states": len(qs),
        "self_motion_arc": float(arc[-1] - arc[0]),
        "max_pose_error": worst,
        "m_x_range": (float(masses[:, 0].min()), float(masses[:, 0].max())),
        "m_min_range": (float(extremes[:, 0].min()), float(extremes[:, 0].max())),
        "m_max_range": (float(extremes[:, 1].min()), float(extremes[:, 1].max())),
        "joint_span": float(np.ptp(qs, axis=0).max()),
    }


def main(argv=None):
    out_dir = _figures.output_dir(argv, description=__doc__.splitlines()[0])
    summary = ellipsoids_figure(out_dir)
    metrics = self_motion_figure(out_dir)
    lo, hi = metrics["m_x_range"]
    print(
        f"inertial_ellipsoids: Panda self-motion over {metrics['self_motion_arc']:.2f} rad "
        f"({metrics['self_motion_states']} states, pose error ≤ {metrics['max_pose_error']:.1e}): "
        f"m_u along x0 from {lo:.3f} to {hi:.3f} kg"
    )
    for name, (a, b) in summary.items():
        print(f"  {name}: m_u in [{a:.3f}, {b:.3f}] kg")
    metrics["poses"] = summary
    return metrics


if __name__ == "__main__":
    main(sys.argv[1:])
