"""The 3-dof macro/mini manipulator of the notes (§7.2, Fig. 7.3) and its reduced inertia.

One revolute macro joint (link 1, inertia I1 about axis 1) carries a 2-dof prismatic mini
(point masses m2, m3); the end effector is at (q2, q3) in R1. `osc.MacroMini` splits the arm
at joint 2 for the planar position task and gives Λ0 (the whole arm) and Λ_m(0) (the mini with
the macro locked). The figure draws the arm in the plane with the two belted ellipses of Fig.
7.3 at the end effector: for every unit direction u, the point u · m_u with m_u = 1/(uᵀΛ⁻¹u),
the effective mass along u (Corollary 2.1: m_u(Λ0) ≤ m_u(Λ_m), Theorem 2). The closed forms
are Λ_m = diag(m2 + m3, m3) and Λ0(1) = diag(m3 + m2 η, m3), η = (I1 + m2 q2²)/(I1 + m2 (q2² +
q3²)) in R1 (the notes print m2 + m3 η, a misprint).

Writes ``macro_mini_3dof.png`` and prints the largest ratio m_u(Λ0)/m_u(Λ_m) (≤ 1) and the
deviation from the closed form.

Usage: python examples/python/macro_mini_3dof.py [out_dir]
"""

import sys

import numpy as np

import _figures  # noqa: F401
import matplotlib.pyplot as plt

import osc

PLANAR = np.array([[1.0, 0, 0, 0, 0, 0], [0, 1.0, 0, 0, 0, 0]])
# The parameters of models/macro_mini.urdf (heavy macro, light mini).
I1, M2, M3 = 0.8, 1.0, 0.4
CONFIGURATIONS = [(0.2, 0.75, 0.45), (2.3, 0.75, -0.3), (4.3, 0.6, 0.55)]
SCALE = 0.2  # m of drawing per kg of effective mass


def belt(inverse, n=361):
    """Points u · m_u over unit u in the plane (the 2D belted ellipsoid), m_u = 1/(uᵀΛ⁻¹u)."""
    t = np.linspace(0.0, 2 * np.pi, n)
    u = np.stack([np.cos(t), np.sin(t)], axis=1)
    m_u = 1.0 / np.einsum("ki,ij,kj->k", u, inverse, u)
    return u * m_u[:, None], m_u


def closed_form(q):
    q1, q2, q3 = q
    eta = (I1 + M2 * q2**2) / (I1 + M2 * (q2**2 + q3**2))
    om = np.array([[np.cos(q1), -np.sin(q1)], [np.sin(q1), np.cos(q1)]])
    return om @ np.diag([M3 + M2 * eta, M3]) @ om.T, om @ np.diag([M2 + M3, M3]) @ om.T, eta


def main(argv=None):
    out = _figures.output_dir(argv, __doc__.splitlines()[0])
    model = osc.models.macro_mini()
    mm = osc.MacroMini(model, "j2", "ee", task=PLANAR)
    fig, axes = plt.subplots(1, 2, figsize=(13, 6))
    ax = axes[0]
    worst_ratio, least_ratio, worst_closed = 0.0, np.inf, 0.0
    colors = plt.cm.viridis(np.linspace(0.1, 0.8, len(CONFIGURATIONS)))
    for q, color in zip(CONFIGURATIONS, colors):
        mm.update(q)
        l0, lm = mm.inertia(), mm.mini_inertia()
        c0, cm, eta = closed_form(q)
        worst_closed = max(worst_closed, np.abs(l0 - c0).max(), np.abs(lm - cm).max())
        q1, q2, q3 = q
        r = np.array([[np.cos(q1), -np.sin(q1)], [np.sin(q1), np.cos(q1)]])
        joint3 = r @ np.array([q2, 0.0])  # link 2's origin, on joint axis 3
        ee = r @ np.array([q2, q3])
        tail = r @ np.array([-0.15, 0.0])
        ax.plot([tail[0], joint3[0]], [tail[1], joint3[1]], "-", color=color, lw=6, alpha=0.5)
        ax.plot([joint3[0], ee[0]], [joint3[1], ee[1]], "-", color=color, lw=3)
        ax.plot(0, 0, "ko", ms=9)
        ax.plot(*joint3, "s", color=color, ms=7)
        ax.plot(*ee, "o", color=color, ms=6)
        p0, m0 = belt(mm.inertia_inverse())
        pm, m_mini = belt(mm.mini_inertia_inverse())
        worst_ratio = max(worst_ratio, (m0 / m_mini).max())
        least_ratio = min(least_ratio, (m0 / m_mini).min())
        ax.plot(ee[0] + SCALE * pm[:, 0], ee[1] + SCALE * pm[:, 1], "--", color="tab:red", lw=1.3)
        ax.plot(ee[0] + SCALE * p0[:, 0], ee[1] + SCALE * p0[:, 1], "-", color="tab:blue", lw=1.6)
        ax.annotate(f"η = {eta:.2f}", ee, textcoords="offset points", xytext=(8, -14), fontsize=9)
    ax.plot([], [], "--", color="tab:red", label="Λ_m(0): mini alone (macro locked)")
    ax.plot([], [], "-", color="tab:blue", label="Λ0: macro/mini")
    ax.set(title=f"Fig. 7.3: belted ellipsoids u·m_u at the end effector ({SCALE} m per kg)", xlabel="x0 (m)", ylabel="y0 (m)")
    ax.axis("equal")
    ax.grid(alpha=0.3)
    ax.legend(loc="lower left", fontsize=9)
    # Effective mass against the direction angle (relative to x1) for the first configuration.
    mm.update(CONFIGURATIONS[0])
    t = np.linspace(0, np.pi, 181)
    q1 = CONFIGURATIONS[0][0]
    u = np.stack([np.cos(t + q1), np.sin(t + q1)], axis=1)
    for inverse, label, style, color in [
        (mm.mini_inertia_inverse(), "m_u(Λ_m), mini", "--", "tab:red"),
        (mm.inertia_inverse(), "m_u(Λ0), macro/mini", "-", "tab:blue"),
    ]:
        m_u = 1.0 / np.einsum("ki,ij,kj->k", u, inverse, u)
        axes[1].plot(np.degrees(t), m_u, style, color=color, label=label)
    axes[1].set(
        title=f"q = {CONFIGURATIONS[0]}: effective mass vs direction (angle from x1)",
        xlabel="angle of u from x1 (deg)",
        ylabel="m_u (kg)",
    )
    axes[1].grid(alpha=0.3)
    axes[1].legend()
    fig.suptitle(f"§7.2 macro/mini arm, I1 = {I1}, m2 = {M2}, m3 = {M3}: Theorem 2, m_u(Λ0) ≤ m_u(Λ_m)")
    fig.tight_layout()
    path = out / "macro_mini_3dof.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    metrics = {
        "max_mass_ratio": worst_ratio,
        "min_mass_ratio": least_ratio,
        "closed_form_error": worst_closed,
        "figure": str(path),
    }
    print(
        "macro_mini_3dof: m_u(Λ0)/m_u(Λ_m) in [{:.4f}, {:.6f}] (≤ 1), closed-form deviation {:.1e} -> {}".format(
            least_ratio, worst_ratio, worst_closed, path
        )
    )
    return metrics


if __name__ == "__main__":
    main(sys.argv[1:])
