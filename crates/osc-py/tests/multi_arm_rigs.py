"""Test rigs of chapter 8 shared by the multi-arm tests: N PUMA 560s around the origin holding
an object at the grasps' centroid (the rigs of osc-sim's tests/rapier_rig.rs)."""
import numpy as np

import osc

#: The PUMA's configuration in every rig: flange about 0.6 m in front of the base at about the
#: shoulder's height, its z axis horizontal, generic (non-singular) wrist angles.
Q_ARM = np.array([np.pi, -2.3, 0.1, 0.2, 0.8, 0.1])
G = 9.81


def rot_z(theta):
    c, s = np.cos(theta), np.sin(theta)
    h = np.eye(4)
    h[:2, :2] = [[c, -s], [s, c]]
    return h


def box_inertia(m, a, b, c):
    return np.diag([m * (b * b + c * c), m * (a * a + c * c), m * (a * a + b * b)]) / 12.0


def puma_rig(n, radius, phi0, mass, inertia, com=(0.0, 0.0, 0.0), q_arm=Q_ARM, gravity=(0, 0, -G)):
    """(rig, q, object_pose): arm k's base yawed by φ₀ + 2πk/n, its flange at `radius`."""
    puma = osc.models.puma560()
    local = puma.frame_pose(q_arm, "flange")
    bases, grasps = [], []
    for k in range(n):
        base = rot_z(phi0 + 2 * np.pi * k / n)
        base[:3, 3] = base[:3, :3] @ [radius - local[0, 3], 0.0, 0.0]
        bases.append(base)
        grasps.append(base @ local)
    pose = np.eye(4)
    pose[:3, 3] = np.mean([g[:3, 3] for g in grasps], axis=0)
    q = np.tile(q_arm, n)
    rig = osc.MultiArmRig.from_configuration(
        [puma] * n, bases, ["flange"] * n, q, pose, mass,
        object_com=com, object_inertia=inertia, gravity_acceleration=gravity)
    return rig, q, pose


def two_pumas_box(**kw):
    """Two PUMAs facing each other along x holding a 2 kg box 0.3 × 0.2 × 0.15 m."""
    return puma_rig(2, 0.15, 0.0, 2.0, box_inertia(2.0, 0.3, 0.2, 0.15), **kw)


def three_pumas_plate(**kw):
    """Three PUMAs at 120° holding a 1.5 kg plate 0.5 × 0.5 × 0.02 m."""
    return puma_rig(3, 0.25, 0.3, 1.5, box_inertia(1.5, 0.5, 0.5, 0.02), **kw)
