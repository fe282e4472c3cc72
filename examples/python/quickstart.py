"""osc from Python: the PUMA 560's joint-space and operational-space model at a pose, and one
operational-space control step computed in a single call.

Run: python examples/python/quickstart.py
"""

import numpy as np

import osc


def main() -> None:
    np.set_printoptions(precision=4, suppress=True)
    puma = osc.models.puma560()
    q = np.array([0.0, -0.6, 1.2, 0.3, 0.8, -0.4])
    qd = np.array([0.5, -0.3, 0.8, 1.0, -0.6, 0.2])
    print(f"{puma.name}: {puma.dof} dof, joints {puma.joint_names}")
    print("flange pose T_06(q):\n", puma.frame_pose(q, "flange"))
    a = puma.mass_matrix(q)
    print("A(q):\n", a)
    print("b(q, q̇):", puma.coriolis_centrifugal(q, qd))
    print("g(q):  ", puma.gravity_torques(q))
    j0 = puma.jacobian(q, "flange")
    print("J0(q) of the flange, rows [v; ω]:\n", j0)
    lam = puma.task_inertia(q, "flange")
    print("Λ0(q) = J0⁻ᵀ A J0⁻¹ (eq. 4.44):\n", lam)
    print("max |Λ0 − J0⁻ᵀ A J0⁻¹| =", np.abs(lam - np.linalg.inv(j0).T @ a @ np.linalg.inv(j0)).max())

    # One dynamic-decoupling step F = Λ F* + μ + p, Γ = Jᵀ F, computed entirely in Rust.
    controller = osc.DynamicDecoupling(puma, "flange")
    f_star = np.array([0.5, 0.0, -0.2, 0.0, 0.1, 0.0])
    tau = controller.torque(q, qd, f_star)
    qdd = puma.forward_dynamics(q, qd, tau)
    xdd = j0 @ qdd + puma.jacobian_dot_qdot(q, qd, "flange")
    print("Γ =", tau)
    print("ẍ − F* after the decoupling step (eq. 4.27):", xdd - f_star)


if __name__ == "__main__":
    main()
