"""Fig. 5.1 / 5.2 of the notes (§5.1.4): null-space motion of the planar 3R arm.

The end-effector position is held by operational forces while a null-space torque
Γ0 = −A∇V0 (no dissipation) makes the arm oscillate. Projected with the pseudo-inverse J⁺
(Γ = JᵀF + (I − Jᵀ J⁺ᵀ)Γ0) the null-space torque disturbs the end effector; projected with
the dynamically consistent inverse J̄ (Γ = JᵀF + (I − Jᵀ J̄ᵀ)Γ0, eq. 5.7) it does not.

Writes ``null_space_3r.png`` (end-effector paths, drift over time, arm snapshots) and prints
the maximum end-effector drift of both runs.

Usage: python examples/python/null_space_3r.py [out_dir]
"""

import sys

import numpy as np

import _figures  # noqa: F401  (selects the Agg backend)
import matplotlib.pyplot as plt

import osc

LABELS = {"pseudo_inverse": "pseudo-inverse J⁺", "dynamically_consistent": "dynamically consistent J̄"}


def arm_points(model, q):
    """Base, joint and end-effector positions (x, y) of the 3R arm at q."""
    names = [n for n in model.frame_names if n != "world"]
    pts = [model.frame_pose(q, n)[:2, 3] for n in names]
    return np.array(pts)


def main(argv=None):
    out = _figures.output_dir(argv, __doc__.splitlines()[0])
    report = osc.scenarios.dynamic_consistency()
    model = osc.models.planar_3r()
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.6))
    for label, run in report["runs"].items():
        x = run["x"]
        drift = np.linalg.norm(x - x[0], axis=1)
        style = "o" if label == "dynamically_consistent" else "-"
        axes[0].plot(x[:, 0] * 1e3, x[:, 1] * 1e3, style, ms=3, label=LABELS.get(label, label))
        axes[1].semilogy(run["t"], np.maximum(drift, 1e-16), label=LABELS.get(label, label))
    axes[0].set(title="end-effector path (mm)", xlabel="x (mm)", ylabel="y (mm)")
    axes[0].axis("equal")
    axes[0].legend()
    axes[1].set(title="end-effector drift |x(t) − x₀|", xlabel="t (s)", ylabel="m")
    axes[1].legend()
    run = report["runs"]["dynamically_consistent"]
    for k in np.linspace(0, len(run["t"]) - 1, 8).astype(int):
        p = arm_points(model, run["q"][k])
        axes[2].plot(p[:, 0], p[:, 1], "o-", color=plt.cm.viridis(k / len(run["t"])), lw=1.5)
    axes[2].set(title="null-space motion with J̄ (arm snapshots)", xlabel="x (m)", ylabel="y (m)")
    axes[2].axis("equal")
    fig.suptitle("Fig. 5.1 / 5.2: dynamic consistency on the 3R arm (§5.1.4)")
    fig.tight_layout()
    path = out / "null_space_3r.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    metrics = {
        "pseudo_inverse_drift": report["pseudo_inverse_drift"],
        "dynamically_consistent_drift": report["dynamically_consistent_drift"],
        "null_space_amplitude": report["null_space_amplitude"],
        "figure": str(path),
    }
    print(
        "null_space_3r: max end-effector drift {:.3e} m with J+, {:.3e} m with J-bar "
        "(null-space amplitude {:.3f} rad) -> {}".format(
            metrics["pseudo_inverse_drift"],
            metrics["dynamically_consistent_drift"],
            metrics["null_space_amplitude"],
            path,
        )
    )
    return metrics


if __name__ == "__main__":
    main(sys.argv[1:])
