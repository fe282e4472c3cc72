"""Unified motion and force control (§4.4.4): the tool of the Panda presses on a compliant
plane with a desired normal force (a force step from free motion to contact) while sliding
along a line.

Writes ``force_control_plane.png`` (contact force against the desired force, tangential
error) and prints the settled force error and the tangential tracking error.

Usage: python examples/python/force_control_plane.py [out_dir]
"""

import sys

import numpy as np

import _figures  # noqa: F401
import matplotlib.pyplot as plt

import osc


def main(argv=None):
    out = _figures.output_dir(argv, __doc__.splitlines()[0])
    report = osc.scenarios.force_control()
    run = next(iter(report["runs"].values()))
    t = run["t"]
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.6))
    # The plane is z = const (normal z0): the normal force is the z component of the contact
    # force, the tangential error the (x, y) part of the motion error x − x_d.
    f_n = np.abs(run["contact_force"][:, 2])
    axes[0].plot(t, f_n, label="normal contact force f_n")
    axes[0].axhline(report["desired_force"], color="k", ls="--", label="desired normal force")
    if report["contact_time"] is not None:
        axes[0].axvline(report["contact_time"], color="gray", ls=":", label="contact")
    axes[0].set(title="normal force step", xlabel="t (s)", ylabel="N")
    axes[0].legend()
    et = np.linalg.norm(np.column_stack([run["ex"], run["ey"]]), axis=1)
    axes[1].semilogy(t, np.maximum(et, 1e-16))
    axes[1].set(title="tangential tracking error |P_t (x − x_d)|", xlabel="t (s)", ylabel="m")
    fig.suptitle("Unified motion and force control on the plane (§4.4.4)")
    fig.tight_layout()
    path = out / "force_control_plane.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    metrics = {
        "rms_force_error": report["rms_force_error"],
        "max_force_error": report["max_force_error"],
        "rms_tangential_error": report["rms_tangential_error"],
        "max_tangential_error": report["max_tangential_error"],
        "desired_force": report["desired_force"],
        "figure": str(path),
    }
    print(
        "force_control_plane: settled force error RMS {:.3e} N (max {:.3e} N, desired {:.1f} N), "
        "tangential error RMS {:.3e} m (max {:.3e} m) -> {}".format(
            metrics["rms_force_error"],
            metrics["max_force_error"],
            metrics["desired_force"],
            metrics["rms_tangential_error"],
            metrics["max_tangential_error"],
            path,
        )
    )
    return metrics


if __name__ == "__main__":
    main(sys.argv[1:])
