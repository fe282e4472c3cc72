"""Dextrous dynamic coordination of a macro/mini manipulator (§7.3 of the notes, eq. 7.19-7.21).

A PUMA 560 (the mini, 6 joints) stands on a heavy 2-axis gantry (the macro: 323 kg along x,
123 kg along y, 1000 N and 600 N; ``osc.models.puma560_gantry``). Its flange makes a step of
(0.3, 0.2, 0) m and a 2 Hz circle of 5 cm radius, moved by three strategies
(``osc.scenarios.macro_mini_coordination``):

* macro alone: the gantry tracks the end effector, the PUMA held at its mid-range posture;
* whole system: operational-space control of all 8 joints, no mid-range potential;
* dextrous: the same with the mid-range attraction of the mini joints projected into the
  dynamically consistent null space (``osc.DextrousCoordination``).

Writes ``macro_mini_coordination.png``: for the step (left) and the circle (right), the
end-effector error |x - x_d| and the mini's joint excursion max_i |q_i - q_mid,i| / h_i (1 = the
edge of its working range) against time (the two whole-system strategies have the same
end-effector error: the null-space torque does not disturb it), and prints the rise time, the circle's peak error and
the mini's excursion of each strategy.

Usage: python examples/python/macro_mini_coordination.py [out_dir]
"""

import sys

import numpy as np

import _figures  # noqa: F401
import matplotlib.pyplot as plt

import osc
import osc.plot

STRATEGIES = {
    "macro_alone": "macro alone (gantry)",
    "whole_system": "whole system, no potential",
    "dextrous": "dextrous coordination",
}
#: The scenario's working range of the PUMA joints (eq. 7.19's bounds).
LOWER = np.array([-np.pi / 2, -0.6, -0.6, -1.9198621771937625, -1.7453292519943295, -4.6425758103049164])
UPPER = np.array([np.pi / 2, 0.6, 0.6, 2.9670597283903604, 1.7453292519943295, 4.6425758103049164])


def excursion(q):
    """max_i |q_i - q_mid,i| / h_i of the mini joints (columns 2..7) per sample."""
    mid, half = 0.5 * (LOWER + UPPER), 0.5 * (UPPER - LOWER)
    return np.max(np.abs(q[:, 2:] - mid) / half, axis=1)


def seconds(t):
    """A time in s, or "never" for None."""
    return "never" if t is None else f"{t:.3f} s"


def main(argv=None):
    out = _figures.output_dir(argv, __doc__.splitlines()[0])
    s = osc.scenarios.macro_mini_coordination()
    fig, axes = plt.subplots(2, 2, sharex="col", figsize=(11, 7.5))
    for col, motion in enumerate(["step", "circle"]):
        for key, label in STRATEGIES.items():
            run = s["runs"][f"{key}_{motion}"]
            t = run["t"]
            error = np.linalg.norm(run["position_error"], axis=1)
            style = "--" if key == "whole_system" else "-"  # on the step it hides under "dextrous"
            for row, y in ((0, error), (1, excursion(run["q"]))):
                osc.plot.time_series(t, y, labels=[label], ax=axes[row, col])
                axes[row, col].lines[-1].set_linestyle(style)
                axes[row, col].legend(fontsize="small")
        axes[0, col].set_ylabel("end-effector error |x - x_d| [m]")
        axes[1, col].set_ylabel("mini joint excursion (1 = edge of range)")
        axes[1, col].axhline(1.0, color="0.4", linestyle="--", linewidth=1.0)
        axes[0, col].set_xlabel("")
        if motion == "circle":
            axes[0, col].set_yscale("log")
    axes[0, 0].set_title("step of (0.3, 0.2, 0) m")
    axes[0, 1].set_title("2 Hz circle, r = 5 cm")
    fig.suptitle("PUMA 560 on a 2-axis gantry: dextrous dynamic coordination (§7.3, eq. 7.19-7.21)")
    fig.tight_layout()
    path = out / "macro_mini_coordination.png"
    fig.savefig(path, dpi=100)
    plt.close(fig)

    st = s["strategies"]
    metrics = {key: dict(st[key]) for key in STRATEGIES}
    metrics["figure"] = str(path)
    print(
        "macro_mini_coordination: "
        + "; ".join(
            f"{key}: rise time {seconds(st[key]['rise_time'])}, circle peak error "
            f"{st[key]['circle_peak_error'] * 1e3:.2f} mm, mini excursion {st[key]['mini_excursion']:.2f} "
            f"(final {st[key]['final_mini_excursion']:.2f})"
            for key in STRATEGIES
        )
        + f"; wrote {path}"
    )
    return metrics


if __name__ == "__main__":
    main(sys.argv[1:])
