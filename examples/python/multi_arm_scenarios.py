"""The three scenarios of chapter 8 on osc-sim's closed-chain simulator (``RigSimulator``: RK4,
1 ms, projection onto the loop closures) under ``osc.MultiArmTracking`` (virtual linkage,
perfect estimates), run in Rust by ``osc.scenarios``:

(a) two PUMA 560s carry a 2 kg box around a 0.15 m circle in 3 s, the commanded tension
    5 N → 15 N at 1.5 s (eq. 8.13 with G⁻¹), against the same run at a constant 5 N;
(b) three PUMA 560s move a plate 0.1 m and turn it 0.2 rad, internal forces 0 then 5 N on
    the three members of the virtual linkage;
(c) two Pandas lift the box while their null-space postures swing (Theorem 4, eq. 8.21),
    against the same lift with fixed postures, with the law at every RK4 stage.

Writes ``multi_arm_scenarios.png`` and one CSV per scenario, and prints the metrics.

Usage: python examples/python/multi_arm_scenarios.py [out_dir]
"""

import sys

import numpy as np

import _figures  # noqa: F401
import matplotlib.pyplot as plt

import osc


def main(argv=None):
    out = _figures.output_dir(argv, __doc__.splitlines()[0])
    a = osc.scenarios.multi_arm_box_circle()
    b = osc.scenarios.multi_arm_plate_line()
    c = osc.scenarios.multi_arm_pandas_posture(per_stage=True)
    for name, report in (("box_circle", a), ("plate_line", b), ("pandas_posture", c)):
        (out / f"multi_arm_{name}.csv").write_text(report["csv"])

    fig, axes = plt.subplots(3, 3, figsize=(15, 12))
    # (a)
    step, const = a["runs"]["tension_step"], a["runs"]["constant_tension"]
    ax = axes[0]
    ax[0].plot(step["reference"][:, 0], step["reference"][:, 1], "k--", label="desired")
    ax[0].plot(step["position"][:, 0], step["position"][:, 1], label="box")
    ax[0].set(title="(a) box centre, top view", xlabel="x (m)", ylabel="y (m)")
    ax[0].axis("equal")
    ax[0].legend()
    ax[1].plot(step["t"], step["internal_measured"][:, 0], label="measured (grasp wrenches)")
    ax[1].plot(step["t"], step["internal_commanded"][:, 0], "k--", label="commanded")
    ax[1].set(title="(a) tension t₁₂", xlabel="t (s)", ylabel="N")
    ax[1].legend()
    ax[2].semilogy(step["t"], np.maximum(np.linalg.norm(step["position"] - const["position"], axis=1), 1e-18))
    ax[2].set(title="(a) path change by the tension step", xlabel="t (s)", ylabel="m")
    # (b)
    run = b["runs"]["plate"]
    ax = axes[1]
    ax[0].semilogy(run["t"], np.maximum(np.linalg.norm(run["position"] - run["reference"], axis=1), 1e-18),
                   label="|x − x_d| (m)")
    ax[0].semilogy(run["t"], np.maximum(run["orientation_error"], 1e-18), label="|δΦ| (rad)")
    ax[0].set(title="(b) plate tracking error", xlabel="t (s)")
    ax[0].legend()
    for k in range(3):
        ax[1].plot(run["t"], run["internal_measured"][:, k], label=f"member {k + 1}")
    ax[1].plot(run["t"], run["internal_commanded"][:, 0], "k--", label="commanded")
    ax[1].set(title="(b) member tensions", xlabel="t (s)", ylabel="N")
    ax[1].legend()
    ax[2].semilogy(run["t"], np.maximum(np.abs(run["internal_measured"] - run["internal_commanded"]).max(axis=1), 1e-18))
    ax[2].set(title="(b) max internal force error", xlabel="t (s)", ylabel="N or N·m")
    # (c)
    moving, fixed = c["runs"]["postures_swinging"], c["runs"]["postures_fixed"]
    ax = axes[2]
    ax[0].plot(moving["t"], moving["q"][:, 0], label="arm 1, joint 1 (swinging)")
    ax[0].plot(fixed["t"], fixed["q"][:, 0], "k--", label="arm 1, joint 1 (fixed)")
    ax[0].set(title="(c) null-space posture motion", xlabel="t (s)", ylabel="rad")
    ax[0].legend()
    ax[1].plot(moving["t"], moving["position"][:, 2], label="box height")
    ax[1].set(title="(c) box lift", xlabel="t (s)", ylabel="z (m)")
    ax[2].semilogy(moving["t"], np.maximum(np.linalg.norm(moving["position"] - fixed["position"], axis=1), 1e-18))
    ax[2].set(title="(c) path change by the postures", xlabel="t (s)", ylabel="m")
    fig.suptitle("Chapter 8 on osc-sim's closed-chain simulator")
    fig.tight_layout()
    path = out / "multi_arm_scenarios.png"
    fig.savefig(path, dpi=100)
    plt.close(fig)

    metrics = {
        "box_circle_error": a["circle_error"],
        "box_tension_error": a["tension_error"],
        "box_path_change": a["path_change"],
        "plate_position_error": b["position_error"],
        "plate_internal_force_error": b["internal_force_error"],
        "pandas_joint_swing": c["joint_swing"],
        "pandas_path_change": c["path_change"],
        "closure_error": max(a["closure_error"], b["closure_error"], c["closure_error"]),
        "figure": str(path),
    }
    print(
        "multi_arm_scenarios: (a) circle error {:.2e} m, tension error {:.2e} N, path change "
        "{:.2e} m; (b) position error {:.2e} m, internal force error {:.2e} N; (c) joint swing "
        "{:.3f} rad, path change {:.2e} m; loop closure {:.1e} m".format(
            a["circle_error"], a["tension_error"], a["path_change"], b["position_error"],
            b["internal_force_error"], c["joint_swing"], c["path_change"], metrics["closure_error"])
    )
    return metrics


if __name__ == "__main__":
    main(sys.argv[1:])
