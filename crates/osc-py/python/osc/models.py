"""Robot models bundled with osc (the URDF files of the osc repository, embedded in the wheel).

Every function returns a new :class:`osc.Model`; ``gravity_acceleration`` overrides the
default gravity acceleration g0 = (0, 0, -9.81) m/s^2 of the base frame (the gravity torques
g(q) are ``Model.gravity_torques(q)``).

>>> import osc
>>> panda = osc.models.panda()
>>> panda.dof
7
"""

from __future__ import annotations

from typing import List, Optional, Sequence, Tuple

from . import _native
from ._native import Model

__all__ = [
    "available",
    "load",
    "urdf",
    "puma560",
    "puma560_corke",
    "panda",
    "panda_nohand",
    "planar_3r",
    "ur5",
    "rp_manipulator",
    "macro_mini",
    "puma560_gantry",
]


def available() -> List[Tuple[str, str]]:
    """The bundled models as (name, description) pairs."""
    return list(_native.bundled_model_names())


def load(name: str, gravity_acceleration: Optional[Sequence[float]] = None) -> Model:
    """The bundled model called ``name`` (see :func:`available`)."""
    return _native.bundled_model(name, gravity_acceleration=gravity_acceleration)


def urdf(name: str) -> str:
    """The URDF text of the bundled model ``name``."""
    return _native.bundled_urdf(name)


def puma560(gravity_acceleration: Optional[Sequence[float]] = None) -> Model:
    """PUMA 560 with the Armstrong-Khatib-Burdick (1986) parameters, the model of Khatib's
    course (modified DH, link-side rotor inertias). Joints ``j1``..``j6``; frames ``base_link``,
    ``link1``..``link6``, ``flange``."""
    return load("puma560", gravity_acceleration)


def puma560_corke(gravity_acceleration: Optional[Sequence[float]] = None) -> Model:
    """PUMA 560 of Corke's Robotics Toolbox (standard DH, rotor inertias G^2 Jm, friction).
    With frame ``flange`` it reproduces the toolbox's published M(qn), g(qn) and Lambda(qn),
    qn = (0, pi/4, pi, 0, pi/4, 0)."""
    return load("puma560_corke", gravity_acceleration)


def panda(gravity_acceleration: Optional[Sequence[float]] = None) -> Model:
    """Franka Emika Panda (7 dof) with its hand and fingers as fixed bodies. Joints
    ``panda_joint1``..``7``; frames ``panda_link0``..``7``, ``flange``, ``panda_hand``,
    ``panda_leftfinger``, ``panda_rightfinger``, ``hand_tcp``."""
    return load("panda", gravity_acceleration)


def panda_nohand(gravity_acceleration: Optional[Sequence[float]] = None) -> Model:
    """Franka Emika Panda (7 dof), arm only. Frames ``panda_link0``..``7``, ``flange``,
    ``hand_tcp``."""
    return load("panda_nohand", gravity_acceleration)


def planar_3r(gravity_acceleration: Optional[Sequence[float]] = None) -> Model:
    """The planar 3R arm of the notes (l = 1, 1, 1; 1 kg uniform rods), moving in the plane
    normal to gravity. Frames ``base_link``, ``link1``..``link3``, ``ee``."""
    return load("planar_3r", gravity_acceleration)


def ur5(gravity_acceleration: Optional[Sequence[float]] = None) -> Model:
    """Universal Robots UR5 (CB series). Frames ``base_link``, ``shoulder_link``, ...,
    ``wrist_3_link``, ``flange``, ``tool0``."""
    return load("ur5", gravity_acceleration)


def rp_manipulator(gravity_acceleration: Optional[Sequence[float]] = None) -> Model:
    """The RP manipulator of the notes (section 3.2, Example 1): ``j1`` revolute about z,
    ``j2`` prismatic along x. The notes' gravity is along -y: pass
    ``gravity_acceleration=(0, -9.81, 0)`` to reproduce their g(q)."""
    return load("rp_manipulator", gravity_acceleration)


def macro_mini(gravity_acceleration: Optional[Sequence[float]] = None) -> Model:
    """The macro/mini manipulator of the notes (section 7.2): ``j1`` revolute, ``j2`` and
    ``j3`` prismatic; frame ``ee``."""
    return load("macro_mini", gravity_acceleration)


def puma560_gantry(gravity_acceleration: Optional[Sequence[float]] = None) -> Model:
    """The PUMA 560 (the :func:`puma560` model) on a 2-axis gantry, a macro/mini rig for
    section 7.3 of the notes: ``gantry_x``, ``gantry_y`` prismatic (the heavy macro, 323.45 and
    123.45 kg moved, 1000 and 600 N), then ``j1``..``j6`` (the mini; split index 2). Frames
    ``base_link``, ``carriage_x``, ``carriage_y``, ``puma_base_link``, ``link1``..``link6``,
    ``flange``."""
    return load("puma560_gantry", gravity_acceleration)
