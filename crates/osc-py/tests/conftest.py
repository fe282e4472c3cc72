"""Shared fixtures and independent numerical helpers (numpy only) for the osc tests."""

import json
import os
from pathlib import Path

import numpy as np
import pytest

import osc

#: Every bundled model and one frame of it that is moved by the last joint.
MODELS = {
    "puma560": "flange",
    "puma560_corke": "flange",
    "panda": "flange",
    "panda_nohand": "hand_tcp",
    "planar_3r": "ee",
    "ur5": "tool0",
    "rp_manipulator": "ee",
    "macro_mini": "ee",
    "puma560_gantry": "flange",
}

REPO_ROOT = Path(__file__).resolve().parents[3]


def reference_dir():
    """The published reference data: $OSC_REFERENCE_DIR, else the copy committed in
    models/reference (from the team's ../shared/reference)."""
    env = os.environ.get("OSC_REFERENCE_DIR")
    candidates = [Path(env)] if env else []
    candidates.append(REPO_ROOT / "models" / "reference")
    for c in candidates:
        if (c / "puma560.json").exists():
            return c
    return None


@pytest.fixture(scope="session")
def puma_reference():
    d = reference_dir()
    if d is None:
        pytest.fail("reference data (models/reference/puma560.json) not found")
    return json.loads((d / "puma560.json").read_text())


@pytest.fixture(params=sorted(MODELS))
def any_model(request):
    """(model, frame) for every bundled model."""
    return osc.models.load(request.param), MODELS[request.param]


def random_state(model, seed=0, scale=1.0):
    """A reproducible random (q, qd, qdd) inside the position limits where they are finite."""
    rng = np.random.default_rng(seed)
    n = model.dof
    lo, hi = model.lower_limits, model.upper_limits
    lo = np.where(np.isfinite(lo), lo, -np.pi)
    hi = np.where(np.isfinite(hi), hi, np.pi)
    q = lo + (hi - lo) * rng.uniform(0.1, 0.9, n)
    qd = scale * rng.uniform(-1, 1, n)
    qdd = scale * rng.uniform(-1, 1, n)
    return q, qd, qdd


def vee(m):
    """The vector of a (nearly) skew-symmetric 3 × 3 matrix."""
    return 0.5 * np.array([m[2, 1] - m[1, 2], m[0, 2] - m[2, 0], m[1, 0] - m[0, 1]])


def fd_jacobian(model, q, frame, h=1e-6):
    """The basic Jacobian [v; w] by central differences of the frame pose."""
    n = model.dof
    j = np.zeros((6, n))
    r0 = model.frame_pose(q, frame)[:3, :3]
    for i in range(n):
        dq = np.zeros(n)
        dq[i] = h
        tp = model.frame_pose(q + dq, frame)
        tm = model.frame_pose(q - dq, frame)
        j[:3, i] = (tp[:3, 3] - tm[:3, 3]) / (2 * h)
        j[3:, i] = vee((tp[:3, :3] - tm[:3, :3]) / (2 * h) @ r0.T)
    return j


def fd_gradient(f, x, h=1e-6):
    """Central-difference gradient of a scalar function."""
    g = np.zeros_like(x)
    for i in range(len(x)):
        dx = np.zeros_like(x)
        dx[i] = h
        g[i] = (f(x + dx) - f(x - dx)) / (2 * h)
    return g
