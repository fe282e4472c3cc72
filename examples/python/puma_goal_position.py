"""PUMA 560 goal-position motion with velocity saturation (§4.3.3, eq. 4.29-4.33).

The desired velocity ẋ_d = (k_p/k_v)(x_goal − x) is saturated at V_max (ν = sat(V_max/|ẋ_d|)),
so the flange moves on the straight line to the goal at V_max except while accelerating and
decelerating. Writes ``puma_goal_position.png`` (the path against the line, the speed against
V_max) and prints the maximum deviation from the line and the peak speed.

Usage: python examples/python/puma_goal_position.py [out_dir]
"""

import sys

import numpy as np

import _figures  # noqa: F401
import matplotlib.pyplot as plt

import osc


def main(argv=None):
    out = _figures.output_dir(argv, __doc__.splitlines()[0])
    report = osc.scenarios.goal_position()
    run = report["runs"]["goal_position"]
    t, x = run["t"], run["x"]
    speed = np.linalg.norm(np.gradient(x, t, axis=0), axis=1)
    start, end = x[0], x[-1]
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.6))
    d = end - start
    axis = d / np.linalg.norm(d)
    along = (x - start) @ axis
    off = np.linalg.norm((x - start) - np.outer(along, axis), axis=1)
    axes[0].plot(along * 1e3, off * 1e3)
    axes[0].set(
        title="path: distance from the straight line",
        xlabel="distance along the line (mm)",
        ylabel="deviation (mm)",
    )
    axes[1].plot(t, speed, label="|ẋ| (flange)")
    axes[1].axhline(report["v_max"], color="k", ls="--", label="V_max")
    axes[1].set(title="speed", xlabel="t (s)", ylabel="m/s")
    axes[1].legend()
    fig.suptitle("PUMA 560 goal position with V_max (§4.3.3)")
    fig.tight_layout()
    path = out / "puma_goal_position.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    metrics = {
        "max_line_deviation": report["max_line_deviation"],
        "peak_speed": report["peak_speed"],
        "v_max": report["v_max"],
        "final_error": report["final_error"],
        "figure": str(path),
    }
    print(
        "puma_goal_position: max deviation from the line {:.3e} m, peak speed {:.4f} m/s "
        "(V_max {:.4f} m/s), final error {:.2e} m -> {}".format(
            metrics["max_line_deviation"],
            metrics["peak_speed"],
            metrics["v_max"],
            metrics["final_error"],
            path,
        )
    )
    return metrics


if __name__ == "__main__":
    main(sys.argv[1:])
