"""Trajectory tracking on the Panda (§4.3.4, §4.4.5): a circle with fixed orientation and a
posture task in the null space, single-rate and two-rate servo.

Writes ``trajectory_tracking.png`` (position and orientation errors over time, the circle)
and prints the RMS position and orientation errors.

Usage: python examples/python/trajectory_tracking.py [out_dir]
"""

import sys

import numpy as np

import _figures  # noqa: F401
import matplotlib.pyplot as plt

import osc


def main(argv=None):
    out = _figures.output_dir(argv, __doc__.splitlines()[0])
    report = osc.scenarios.trajectory_tracking()
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.6))
    for label, run in report["runs"].items():
        ep = np.linalg.norm(np.column_stack([run["ex"], run["ey"], run["ez"]]), axis=1)
        eo = np.linalg.norm(np.column_stack([run["ephi_x"], run["ephi_y"], run["ephi_z"]]), axis=1)
        axes[0].semilogy(run["t"], np.maximum(ep, 1e-16), label=label)
        axes[1].semilogy(run["t"], np.maximum(eo, 1e-16), label=label)
        axes[2].plot(run["x"][:, 0], run["x"][:, 1], label=label)
    axes[0].set(title="position error |x − x_d|", xlabel="t (s)", ylabel="m")
    axes[1].set(title="orientation error |δΦ|", xlabel="t (s)", ylabel="rad")
    axes[2].set(title="flange path (top view)", xlabel="x (m)", ylabel="y (m)")
    axes[2].axis("equal")
    for a in axes:
        a.legend()
    fig.suptitle("Panda trajectory tracking (§4.3.4, §4.4.5)")
    fig.tight_layout()
    path = out / "trajectory_tracking.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    s = report["single_rate"]
    metrics = {
        "rms_position": s["rms_position"],
        "rms_orientation": s["rms_orientation"],
        "two_rate": report["two_rate"],
        "figure": str(path),
    }
    line = "trajectory_tracking: RMS position error {:.3e} m, RMS orientation error {:.3e} rad".format(
        s["rms_position"], s["rms_orientation"]
    )
    if report["two_rate"] is not None:
        line += " (two-rate: {:.3e} m, {:.3e} rad)".format(
            report["two_rate"]["rms_position"], report["two_rate"]["rms_orientation"]
        )
    print(line + " -> {}".format(path))
    return metrics


if __name__ == "__main__":
    main(sys.argv[1:])
