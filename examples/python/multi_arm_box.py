"""Two PUMA 560s carry a 2 kg box around a small circle while holding a commanded internal
tension (chapter 8: the augmented object, eq. 8.13, with the virtual linkage's G⁻¹).

The rig: two PUMAs facing each other along x (bases yawed 0 and π) hold a 2 kg box
0.3 × 0.2 × 0.15 m rigidly at their flanges (`MultiArmRig.from_configuration`, loops closed
at a non-singular configuration). `osc.MultiArmTracking` moves the box's centre once around a
horizontal circle of radius 5 cm in 1 s (quintic phase, at rest at both ends), orientation
fixed, with a commanded tension of 10 N between the grasps; the plant is `osc.RapierRig`
(rapier multibodies, fixed grasp joints) at 1 kHz × 4 substeps. The tension is measured from
rapier's grasp wrenches with `VirtualLinkage.internal_forces`.

Writes ``multi_arm_box.png`` (path, tracking error, tension) and ``multi_arm_box.csv`` and
prints the tracking error and the measured tension.

Usage: python examples/python/multi_arm_box.py [out_dir]
"""

import sys

import numpy as np

import _figures  # noqa: F401
import matplotlib.pyplot as plt

import osc

#: The PUMA's configuration at the grasp: flange about 0.6 m in front of the base at about
#: the shoulder's height, its z axis horizontal, generic (non-singular) wrist angles.
Q_ARM = np.array([np.pi, -2.3, 0.1, 0.2, 0.8, 0.1])
MASS, SIZE = 2.0, (0.3, 0.2, 0.15)
RADIUS, DURATION, TENSION = 0.05, 1.0, 10.0
DT, SUBSTEPS = 1e-3, 4


def two_pumas_box():
    """(rig, q0, object pose): two PUMAs whose flanges sit 0.15 m either side of the box."""
    puma = osc.models.puma560()
    local = puma.frame_pose(Q_ARM, "flange")
    bases, grasps = [], []
    for theta in (0.0, np.pi):
        c, s = np.cos(theta), np.sin(theta)
        base = np.eye(4)
        base[:2, :2] = [[c, -s], [s, c]]
        base[:3, 3] = base[:3, :3] @ [0.15 - local[0, 3], 0.0, 0.0]
        bases.append(base)
        grasps.append(base @ local)
    pose = np.eye(4)
    pose[:3, 3] = (grasps[0][:3, 3] + grasps[1][:3, 3]) / 2
    a, b, h = SIZE
    inertia = MASS / 12 * np.diag([b * b + h * h, a * a + h * h, a * a + b * b])
    q0 = np.tile(Q_ARM, 2)
    rig = osc.MultiArmRig.from_configuration(
        [puma, puma], bases, ["flange", "flange"], q0, pose, MASS, object_inertia=inertia)
    return rig, q0, pose


def circle(t, center):
    """x_d, ẋ_d, ẍ_d: one turn of radius RADIUS about `center` in the horizontal plane, starting
    at `center` + (0, 0, 0) (phase θ = 2π s(t/T), s the rest-to-rest quintic)."""
    tau = min(max(t / DURATION, 0.0), 1.0)
    s = 10 * tau**3 - 15 * tau**4 + 6 * tau**5
    ds = (30 * tau**2 - 60 * tau**3 + 30 * tau**4) / DURATION
    dds = (60 * tau - 180 * tau**2 + 120 * tau**3) / DURATION**2
    th, dth, ddth = 2 * np.pi * s, 2 * np.pi * ds, 2 * np.pi * dds
    c, sn = np.cos(th), np.sin(th)
    x = center + RADIUS * np.array([c - 1.0, sn, 0.0])
    v = RADIUS * dth * np.array([-sn, c, 0.0])
    a = RADIUS * ddth * np.array([-sn, c, 0.0]) + RADIUS * dth**2 * np.array([-c, -sn, 0.0])
    return x, v, a


def main(argv=None):
    out = _figures.output_dir(argv, __doc__.splitlines()[0])
    rig, q0, pose0 = two_pumas_box()
    sim = osc.RapierRig(rig, q0, dt=DT, substeps=SUBSTEPS)
    ctrl = osc.MultiArmTracking(rig, 400.0, 40.0)
    linkage = osc.VirtualLinkage(2)
    internal = np.zeros(linkage.internal_dim)
    internal[0] = TENSION
    center, r_d = pose0[:3, 3], pose0[:3, :3]
    tau = np.zeros(rig.dof)
    rows = []
    steps = int(round(DURATION / DT))
    for k in range(steps + 1):
        t = k * DT
        x_d, v_d, a_d = circle(t, center)
        q, qd = sim.q, sim.qd
        x = sim.object_pose
        # The tension of the last step's grasp wrenches (rapier's joint impulses), at the
        # grasp points of the current state.
        if k > 0:
            linkage.update(rig.grasp_poses(q)[:, :3, 3], x[:3, 3])
            measured = linkage.internal_forces(sim.grasp_wrenches)
        else:
            measured = np.full(linkage.internal_dim, np.nan)
        e_rot = np.linalg.norm(osc.rotation_vector(r_d.T @ x[:3, :3]))
        rows.append([t, *x[:3, 3], *x_d, np.linalg.norm(x[:3, 3] - x_d), e_rot, measured[0],
                     np.abs(measured[1:]).max(), sim.loop_closure_error[0]])
        if k == steps:
            break
        ctrl.torque(q, qd, x_d, v_d, a_d, r_d, internal_forces=internal, out=tau)
        sim.step(tau)
    data = np.array(rows)
    t, err, e_rot, tension = data[:, 0], data[:, 7], data[:, 8], data[:, 9]
    settled = t >= 0.05
    metrics = {
        "max_position_error": float(err.max()),
        "final_position_error": float(err[-1]),
        "max_orientation_error": float(e_rot.max()),
        "commanded_tension": TENSION,
        "mean_tension": float(np.mean(tension[settled])),
        "max_tension_error": float(np.abs(tension[settled] - TENSION).max()),
        "max_internal_moment": float(data[settled, 10].max()),
        "max_loop_closure_error": float(data[:, 11].max()),
    }
    header = "t,x,y,z,x_d,y_d,z_d,position_error,orientation_error,tension,max_internal_moment,loop_closure"
    np.savetxt(out / "multi_arm_box.csv", data, delimiter=",", header=header, comments="")

    fig, axes = plt.subplots(1, 3, figsize=(15, 4.6))
    axes[0].plot(data[:, 4], data[:, 5], "k--", label="desired")
    axes[0].plot(data[:, 1], data[:, 2], label="box (rapier)")
    axes[0].set(title="box centre, top view", xlabel="x (m)", ylabel="y (m)")
    axes[0].axis("equal")
    axes[0].legend()
    axes[1].semilogy(t, np.maximum(err, 1e-12), label="|x − x_d| (m)")
    axes[1].semilogy(t, np.maximum(e_rot, 1e-12), label="orientation error (rad)")
    axes[1].set(title="tracking error", xlabel="t (s)")
    axes[1].legend()
    axes[2].plot(t, tension, label="measured (rapier grasp wrenches)")
    axes[2].axhline(TENSION, color="k", ls="--", label="commanded")
    axes[2].set(title="internal tension t₁₂", xlabel="t (s)", ylabel="N")
    axes[2].legend()
    fig.suptitle("Two PUMA 560s carrying a 2 kg box with a commanded tension (ch. 8)")
    fig.tight_layout()
    path = out / "multi_arm_box.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    metrics["figure"] = str(path)
    print(
        "multi_arm_box: max position error {:.3e} m (final {:.3e} m), max orientation error "
        "{:.3e} rad; tension commanded {:.1f} N, measured mean {:.4f} N, max deviation {:.3e} N; "
        "max internal moment {:.3e} N·m; max loop-closure error {:.2e} m -> {}".format(
            metrics["max_position_error"], metrics["final_position_error"],
            metrics["max_orientation_error"], TENSION, metrics["mean_tension"],
            metrics["max_tension_error"], metrics["max_internal_moment"],
            metrics["max_loop_closure_error"], path))
    return metrics


if __name__ == "__main__":
    main(sys.argv[1:])
