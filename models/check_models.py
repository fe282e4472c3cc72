#!/usr/bin/env python3
"""Development check of the URDF files in models/ (Python 3.11, standard library only).

An independent implementation (it shares no code with generate.py): it parses each URDF with
xml.etree, builds the kinematic tree (fixed joints kept as rigid attachments, so fixed bodies
with mass are accounted for without any merging step), and computes

    A(q) = sum_i m_i Jv_i^T Jv_i + Jw_i^T (R_i I_i R_i^T) Jw_i + diag(gear_ratio^2 rotor_inertia)
    g(q) = - sum_i Jv_i^T m_i g0                                   (notes eq. 3.12 and 3.22)

from the COM Jacobians, and Lambda = (J0 A^-1 J0^T)^-1 for a named frame (geometric Jacobian in
the base frame, [v; w]). It compares them with the published values in puma560.json and with the
closed forms of the notes' examples. Exits with status 1 on any mismatch.

Usage: python3 models/check_models.py [--ref DIR] [-v]
(the reference directory is found as in generate.py: --ref, OSC_REFERENCE_DIR, models/reference).
This is a development check; the Rust tests do the real testing.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import random
import sys
import xml.etree.ElementTree as ET

HERE = os.path.dirname(os.path.abspath(__file__))
DRAKE = "{http://drake.mit.edu}"
PI = math.pi
G0 = [0.0, 0.0, -9.81]

# ------------------------------------------------------------------ small linear algebra


def mm(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(len(b))) for j in range(len(b[0]))] for i in range(len(a))]


def mv(a, v):
    return [sum(a[i][k] * v[k] for k in range(len(v))) for i in range(len(a))]


def tr(a):
    return [list(r) for r in zip(*a)]


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def add(a, b):
    return [x + y for x, y in zip(a, b)]


def sub(a, b):
    return [x - y for x, y in zip(a, b)]


def dot(a, b):
    return sum(x * y for x, y in zip(a, b))


def inv(a):
    n = len(a)
    m = [list(map(float, r)) + [1.0 if i == j else 0.0 for j in range(n)] for i, r in enumerate(a)]
    for c in range(n):
        p = max(range(c, n), key=lambda r: abs(m[r][c]))
        if abs(m[p][c]) < 1e-300:
            raise ZeroDivisionError("singular matrix")
        m[c], m[p] = m[p], m[c]
        piv = m[c][c]
        m[c] = [x / piv for x in m[c]]
        for r in range(n):
            if r != c and m[r][c] != 0.0:
                f = m[r][c]
                m[r] = [x - f * y for x, y in zip(m[r], m[c])]
    return [r[n:] for r in m]


def cholesky_ok(a):
    n = len(a)
    L = [[0.0] * n for _ in range(n)]
    for i in range(n):
        for j in range(i + 1):
            s = a[i][j] - sum(L[i][k] * L[j][k] for k in range(j))
            if i == j:
                if s <= 0.0:
                    return False
                L[i][i] = math.sqrt(s)
            else:
                L[i][j] = s / L[j][j]
    return True


def maxabs(a, b):
    if isinstance(a[0], list):
        return max(abs(x - y) for ra, rb in zip(a, b) for x, y in zip(ra, rb))
    return max(abs(x - y) for x, y in zip(a, b))


def rpy_matrix(r, p, y):
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return [[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr]]


def axis_angle(axis, q):
    x, y, z = axis
    c, s, v = math.cos(q), math.sin(q), 1.0 - math.cos(q)
    return [[c + x * x * v, x * y * v - z * s, x * z * v + y * s],
            [y * x * v + z * s, c + y * y * v, y * z * v - x * s],
            [z * x * v - y * s, z * y * v + x * s, c + z * z * v]]


# ------------------------------------------------------------------ URDF model


def floats(s, n=None):
    v = [float(x) for x in s.split()]
    if n is not None and len(v) != n:
        raise ValueError(f"expected {n} numbers in {s!r}")
    return v


class Urdf:
    def __init__(self, path):
        self.path = path
        root = ET.parse(path).getroot()
        assert root.tag == "robot", path
        self.name = root.get("name")
        self.links = {}
        for l in root.findall("link"):
            inert = l.find("inertial")
            if inert is None:
                self.links[l.get("name")] = None
                continue
            o = inert.find("origin")
            xyz = floats(o.get("xyz", "0 0 0"), 3) if o is not None else [0.0] * 3
            rpy = floats(o.get("rpy", "0 0 0"), 3) if o is not None else [0.0] * 3
            m = float(inert.find("mass").get("value"))
            e = inert.find("inertia")
            g = {k: float(e.get(k, "0")) for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")}
            I = [[g["ixx"], g["ixy"], g["ixz"]], [g["ixy"], g["iyy"], g["iyz"]], [g["ixz"], g["iyz"], g["izz"]]]
            R = rpy_matrix(*rpy)
            self.links[l.get("name")] = (m, xyz, mm(mm(R, I), tr(R)))  # inertia in link axes
        self.joints = []
        for j in root.findall("joint"):
            o = j.find("origin")
            xyz = floats(o.get("xyz", "0 0 0"), 3) if o is not None else [0.0] * 3
            rpy = floats(o.get("rpy", "0 0 0"), 3) if o is not None else [0.0] * 3
            a = j.find("axis")
            axis = floats(a.get("xyz"), 3) if a is not None else [1.0, 0.0, 0.0]
            n = math.sqrt(dot(axis, axis))
            axis = [x / n for x in axis] if n > 0 else axis
            lim = j.find("limit")
            self.joints.append({
                "name": j.get("name"), "type": j.get("type"),
                "parent": j.find("parent").get("link"), "child": j.find("child").get("link"),
                "xyz": xyz, "R0": rpy_matrix(*rpy), "axis": axis,
                "limit": None if lim is None else {k: float(v) for k, v in lim.attrib.items()},
            })
        self.movable = [j for j in self.joints if j["type"] in ("revolute", "continuous", "prismatic")]
        self.index = {j["name"]: i for i, j in enumerate(self.movable)}
        self.armature = [0.0] * len(self.movable)
        for t in root.findall("transmission"):
            jn = t.find("joint").get("name")
            act = t.find("actuator")
            ri = act.find(DRAKE + "rotor_inertia") if act is not None else None
            gr = act.find(DRAKE + "gear_ratio") if act is not None else None
            if ri is not None:
                G = float(gr.get("value")) if gr is not None else 1.0
                self.armature[self.index[jn]] += G * G * float(ri.get("value"))
        children = {j["child"] for j in self.joints}
        roots = [l for l in self.links if l not in children]
        assert len(roots) == 1, (path, roots)
        self.root = roots[0]
        self.by_child = {j["child"]: j for j in self.joints}
        # order: parents before children
        self.order = [self.root]
        kids = {}
        for j in self.joints:
            kids.setdefault(j["parent"], []).append(j["child"])
        k = 0
        while k < len(self.order):
            self.order.extend(kids.get(self.order[k], []))
            k += 1
        assert len(self.order) == len(self.links), path

    @property
    def dof(self):
        return len(self.movable)

    def fk(self, q):
        """World (R, p) of every link frame."""
        T = {self.root: ([[1.0, 0, 0], [0, 1.0, 0], [0, 0, 1.0]], [0.0, 0.0, 0.0])}
        for name in self.order[1:]:
            j = self.by_child[name]
            Rp, pp = T[j["parent"]]
            R = mm(Rp, j["R0"])
            p = add(pp, mv(Rp, j["xyz"]))
            if j["type"] in ("revolute", "continuous"):
                R = mm(R, axis_angle(j["axis"], q[self.index[j["name"]]]))
            elif j["type"] == "prismatic":
                p = add(p, mv(R, [q[self.index[j["name"]]] * a for a in j["axis"]]))
            T[name] = (R, p)
        return T

    def support(self, link):
        s = []
        while link != self.root:
            j = self.by_child[link]
            if j["name"] in self.index:
                s.append(self.index[j["name"]])
            link = j["parent"]
        return s

    def jacobian(self, T, link, point):
        """6 x n geometric Jacobian [v; w] of a point rigidly attached to `link` (world coords)."""
        J = [[0.0] * self.dof for _ in range(6)]
        for i in self.support(link):
            j = self.movable[i]
            R, o = T[j["child"]]
            z = mv(R, j["axis"])
            if j["type"] == "prismatic":
                v, w = z, [0.0, 0.0, 0.0]
            else:
                v, w = cross(z, sub(point, o)), z
            for r in range(3):
                J[r][i] = v[r]
                J[3 + r][i] = w[r]
        return J

    def mass_matrix(self, q, armature=True):
        n = self.dof
        T = self.fk(q)
        A = [[0.0] * n for _ in range(n)]
        for name, inert in self.links.items():
            if inert is None or name == self.root:
                continue
            m, c, I = inert
            R, p = T[name]
            pc = add(p, mv(R, c))
            J = self.jacobian(T, name, pc)
            Jv, Jw = J[:3], J[3:]
            Iw = mm(mm(R, I), tr(R))
            A = [[A[a][b] + m * sum(Jv[r][a] * Jv[r][b] for r in range(3))
                  + sum(Jw[r][a] * sum(Iw[r][s] * Jw[s][b] for s in range(3)) for r in range(3))
                  for b in range(n)] for a in range(n)]
        if armature:
            for i in range(n):
                A[i][i] += self.armature[i]
        return A

    def gravity(self, q, g0=G0):
        n = self.dof
        T = self.fk(q)
        g = [0.0] * n
        for name, inert in self.links.items():
            if inert is None or name == self.root:
                continue
            m, c, _ = inert
            R, p = T[name]
            pc = add(p, mv(R, c))
            J = self.jacobian(T, name, pc)
            for i in range(n):
                g[i] -= m * sum(J[r][i] * g0[r] for r in range(3))
        return g

    def potential(self, q, g0=G0):
        T = self.fk(q)
        V = 0.0
        for name, inert in self.links.items():
            if inert is None or name == self.root:
                continue
            m, c, _ = inert
            R, p = T[name]
            V -= m * dot(g0, add(p, mv(R, c)))
        return V

    def frame(self, q, name):
        return self.fk(q)[name]

    def frame_jacobian(self, q, name):
        T = self.fk(q)
        return self.jacobian(T, name, T[name][1])

    def total_mass(self):
        return sum(v[0] for k, v in self.links.items() if v is not None and k != self.root)


# ------------------------------------------------------------------ checking helpers

FAILS = []
VERBOSE = False


def check(label, err, tol, extra=""):
    ok = err <= tol
    print(f"  [{'ok' if ok else 'FAIL'}] {label}: max err {err:.3e} (tol {tol:.1e}){extra}")
    if not ok:
        FAILS.append(label)
    return ok


def show(name, M):
    if VERBOSE:
        print(f"    {name} =")
        for r in (M if isinstance(M[0], list) else [M]):
            print("      " + " ".join(f"{x:10.5f}" for x in r))


def lam(model, q, frame):
    A = model.mass_matrix(q)
    J = model.frame_jacobian(q, frame)
    return inv(mm(mm(J, inv(A)), tr(J)))


def generic_checks(model, rng, gvec=G0):
    """Physical inertias, symmetry, positive definiteness and g = dV/dq (central differences)."""
    check_physical(model)
    worst_sym, worst_g = 0.0, 0.0
    pd = True
    for _ in range(3):
        q = []
        for j in model.movable:
            lim = j["limit"] or {}
            lo, hi = lim.get("lower", -PI), lim.get("upper", PI)
            if j["type"] == "continuous" or lo >= hi:
                lo, hi = -PI, PI
            q.append(rng.uniform(lo, hi))
        A = model.mass_matrix(q)
        worst_sym = max(worst_sym, maxabs(A, tr(A)))
        pd = pd and cholesky_ok(A)
        g = model.gravity(q, gvec)
        h = 1e-6
        for i in range(model.dof):
            qp, qm = list(q), list(q)
            qp[i] += h
            qm[i] -= h
            dV = (model.potential(qp, gvec) - model.potential(qm, gvec)) / (2 * h)
            worst_g = max(worst_g, abs(dV - g[i]))
    check(f"{model.name}: A symmetric", worst_sym, 1e-12)
    check(f"{model.name}: A positive definite", 0.0 if pd else 1.0, 0.0)
    check(f"{model.name}: g = dV/dq (finite differences)", worst_g, 1e-6)


# ------------------------------------------------------------------ the checks


def sym_eigenvalues(a):
    """Eigenvalues of a symmetric 3x3 matrix (cyclic Jacobi)."""
    m = [list(r) for r in a]
    for _ in range(50):
        off = sum(m[i][j] ** 2 for i in range(3) for j in range(3) if i != j)
        if off < 1e-30:
            break
        for p_ in range(3):
            for q_ in range(p_ + 1, 3):
                if abs(m[p_][q_]) < 1e-300:
                    continue
                th = 0.5 * math.atan2(2 * m[p_][q_], m[q_][q_] - m[p_][p_])
                c, s_ = math.cos(th), math.sin(th)
                J = [[1.0, 0, 0], [0, 1.0, 0], [0, 0, 1.0]]
                J[p_][p_], J[q_][q_], J[p_][q_], J[q_][p_] = c, c, s_, -s_
                m = mm(mm(tr(J), m), J)
    return sorted(m[i][i] for i in range(3))


# Published tensors that are not those of a rigid body (kept on purpose, see the file headers).
KNOWN_NONPHYSICAL = {("puma560_akb", "link3"), ("puma560_corke", "link3"), ("puma560_gantry", "link3")}


def check_physical(model):
    bad, known = [], []
    for name, inert in model.links.items():
        if inert is None:
            continue
        e = sym_eigenvalues(inert[2])
        tol = 1e-9 * max(1e-300, max(abs(x) for r in inert[2] for x in r))
        ok = inert[0] >= 0 and min(e) >= -tol and e[0] + e[1] >= e[2] - tol
        if not ok:
            (known if (model.name, name) in KNOWN_NONPHYSICAL else bad).append(
                f"{name} (m {inert[0]}, moments {', '.join(f'{x:.6g}' for x in e)})")
    check(f"{model.name}: every inertia physical (m >= 0, moments >= 0, triangle inequality)",
          float(len(bad)), 0.0, (" BAD: " + "; ".join(bad)) if bad else "")
    for k in known:
        print(f"    known non-physical published tensor, kept: {k}")


def check_puma(ref, rng):
    P = ref["reference_values"]
    py, ml = P["rtb_python_tests"], P["rtb_matlab_tests"]
    corke = Urdf(os.path.join(HERE, "puma560_corke.urdf"))
    akb = Urdf(os.path.join(HERE, "puma560_akb.urdf"))
    qn = [0, PI / 4, PI, 0, PI / 4, 0]
    q1 = [0, PI / 4, -PI, 1, PI / 4, 0]
    q2 = [0, PI / 2, -PI, 1, PI / 2, 0]
    results = {}
    print("puma560_corke.urdf vs puma560.json reference_values (published, 4 decimals):")
    for label, q, refM in (("RTB-python M(qn) incl. G^2 Jm", qn, py["inertia_qn"]["value"]),
                           ("RTB-MATLAB M(q1)", q1, ml["inertia_q1"]["value"]),
                           ("RTB-MATLAB M(q2)", q2, ml["inertia_q2"]["value"])):
        M = corke.mass_matrix(q)
        e = maxabs(M, refM)
        results[label] = e
        check(label, e, 1e-4)
        show("M", M)
    for label, q, refg in (("RTB-python g(qn)", qn, py["gravload_qn"]["value"]),
                           ("RTB-MATLAB g(q1)", q1, ml["gravload_q1"]["value"]),
                           ("RTB-MATLAB g(q2)", q2, ml["gravload_q2"]["value"])):
        g = corke.gravity(q)
        e = maxabs(g, refg)
        results[label] = e
        check(label, e, 1e-4)
        show("g", g)
    for label, q, refL in (("RTB-python Lambda(qn) (inertia_x, flange)", qn, py["inertia_x_qn"]["value"]),
                           ("RTB-MATLAB Lambda(q1) (cinertia, flange)", q1, ml["cinertia_q1"]["value"])):
        L = lam(corke, q, "flange")
        e = maxabs(L, refL)
        results[label] = e
        check(label, e, 1e-4)
        show("Lambda", L)
    itq = mv(corke.mass_matrix(qn), [1, 2, 3, 1, 2, 3])
    check("RTB-python itorque(qn, [1 2 3 1 2 3]) = M qdd", maxabs(itq, py["itorque_qn_qdd123123"]["value"]), 1e-4)
    J = corke.frame_jacobian(q1, "flange")
    det = abs(det_n(J))
    check("RTB-MATLAB maniplty yoshikawa |det J0(q1)|", abs(det - ml["maniplty_q1"]["value"]["yoshikawa"]), 1e-4,
          f" ({det:.5f})")
    gen = ref_generic(corke, rng)

    print("puma560_akb.urdf vs puma560_corke.urdf (link-only, joint map q_akb = q_std + (pi, pi, pi, 0, 0, 0)):")
    worst_M, worst_g, worst_p = 0.0, 0.0, 0.0
    poses = [qn, q1, q2, [0, PI / 2, -PI / 2, 0, 0, 0], [0, 0, -PI / 2, 0, 0, 0], [0] * 6]
    for _ in range(20):
        poses.append([rng.uniform(-PI, PI) for _ in range(6)])
    for qs in poses:
        qa = [qs[0] + PI, qs[1] + PI, qs[2] + PI] + list(qs[3:])
        qa2 = [qs[0], qs[1] + PI, qs[2] + PI] + list(qs[3:])
        Ms = corke.mass_matrix(qs, armature=False)
        Ma = akb.mass_matrix(qa, armature=False)
        Ma2 = akb.mass_matrix(qa2, armature=False)
        worst_M = max(worst_M, maxabs(Ms, Ma), maxabs(Ms, Ma2))
        worst_g = max(worst_g, maxabs(corke.gravity(qs), akb.gravity(qa)), maxabs(corke.gravity(qs), akb.gravity(qa2)))
        worst_p = max(worst_p, maxabs(corke.frame(qs, "flange")[1], akb.frame(qa, "flange")[1]))
    qa_n = [PI, PI / 4 + PI, 2 * PI, 0, PI / 4, 0]
    eM_n = maxabs(corke.mass_matrix(qn, armature=False), akb.mass_matrix(qa_n, armature=False))
    eg_n = maxabs(corke.gravity(qn), akb.gravity(qa_n))
    results["AKB vs Corke M(qn)"], results["AKB vs Corke g(qn)"] = eM_n, eg_n
    results["AKB vs Corke M (all poses)"], results["AKB vs Corke g (all poses)"] = worst_M, worst_g
    # puma560.md section 3: at qn the link-only M differ by <= 0.026 (M33) and g by <= 0.2 N m
    # with the link-4 COM as transcribed (0.0015 / 0.011 flipped). Over all poses the 0.038 m COM
    # shift of the 0.82 kg link 4 gives up to ~0.051 kg m^2 (M11, M22 at qr, qs) and
    # 0.82 x 9.81 x 0.038 = 0.31 N m.
    flipped = akb.links["link4"][1][2] > 0
    check("link-only M at qn", eM_n, 0.003 if flipped else 0.026, " kg m^2 (puma560.md: <= 0.026)")
    check("g at qn", eg_n, 0.02 if flipped else 0.21, " N m (puma560.md: <= 0.2)")
    check("link-only M, 26 poses, both maps", worst_M, 0.004 if flipped else 0.052, " kg m^2")
    check("g, 26 poses, both maps", worst_g, 0.02 if flipped else 0.31, " N m")
    # Khatib-lab evidence for the link-4 COM side (STANFORD_WBC_XML lumps links 3..6 into link 3):
    # lumped inertia about the lumped COM, frame-3 axes, q = 0, vs [0.192, 0.0154, 1.042 - Im3]
    # and the lumped COM distance from the elbow vs STANFORD_WBC_PARAM R3 = 0.143.
    Il, dist = lump_links(akb, ["link3", "link4", "link5", "link6"], "link3")
    print(f"    lumped links 3..6 of the AKB file: I diag ({Il[0][0]:.4f}, {Il[1][1]:.4f}, {Il[2][2]:.4f}), "
          f"COM {dist:.4f} m from the elbow (Khatib lab: 0.192, 0.0154, 0.212; R3 = 0.143)")
    if not flipped:
        check("AKB lumped I33-less-motor and Ixx vs STANFORD_WBC_XML (0.192, 0.212)",
              max(abs(Il[0][0] - 0.192), abs(Il[2][2] - (1.042 - 0.83))), 1e-3)
        check("AKB lumped COM distance vs STANFORD_WBC_PARAM R3 = 0.143", abs(dist - 0.143), 1e-3)
    check("flange (wrist centre) position", worst_p, 2e-3, " m (json: ~1.3 mm from d4, d2 + d3)")
    arm = akb.armature
    check("AKB reflected rotor inertia = Im (1.14, 4.71, 0.83, 0.2, 0.179, 0.193)",
          maxabs(arm, [1.14, 4.71, 0.83, 0.2, 0.179, 0.193]), 1e-12)
    # AKB named poses inside the limits
    bad = 0
    for pose in ([0] * 6, [0, -PI / 2, PI / 2, 0, 0, 0], [0, 0, PI / 2, 0, 0, 0]):
        for j, v in zip(akb.movable, pose):
            if not (j["limit"]["lower"] <= v <= j["limit"]["upper"]):
                bad += 1
    check("AKB named poses qz, qr, qstretch inside the mapped limits", float(bad), 0.0)
    # AKB qr = mapped std qr (mod 2 pi), with the base-rotated map
    std_qr = [0, PI / 2, -PI / 2, 0, 0, 0]
    mapped = [std_qr[0], std_qr[1] + PI, std_qr[2] + PI] + std_qr[3:]
    diff = [math.remainder(a - b, 2 * PI) for a, b in zip(mapped, [0, -PI / 2, PI / 2, 0, 0, 0])]
    check("std qr maps to AKB qr (mod 2 pi)", max(abs(x) for x in diff), 1e-12)
    ref_generic(akb, rng)
    return results, gen


def lump_links(model, names, frame):
    """Inertia (about the lumped COM, axes of `frame`) and COM distance from the `frame` origin
    of the rigid union of `names` at q = 0."""
    T = model.fk([0.0] * model.dof)
    R0, p0 = T[frame]
    items, tot, c = [], 0.0, [0.0, 0.0, 0.0]
    for ln in names:
        m, com, I = model.links[ln]
        R, p = T[ln]
        pf = mv(tr(R0), sub(add(p, mv(R, com)), p0))
        Rf = mm(tr(R0), R)
        items.append((m, pf, mm(mm(Rf, I), tr(Rf))))
        tot += m
        c = add(c, [m * x for x in pf])
    c = [x / tot for x in c]
    Il = [[0.0] * 3 for _ in range(3)]
    for m, p, I in items:
        d = sub(p, c)
        for i in range(3):
            for j in range(3):
                Il[i][j] += I[i][j] + m * ((dot(d, d) if i == j else 0.0) - d[i] * d[j])
    return Il, math.sqrt(dot(c, c))


def det_n(a):
    n = len(a)
    m = [list(r) for r in a]
    d = 1.0
    for c in range(n):
        p = max(range(c, n), key=lambda r: abs(m[r][c]))
        if m[p][c] == 0.0:
            return 0.0
        if p != c:
            m[c], m[p] = m[p], m[c]
            d = -d
        d *= m[c][c]
        for r in range(c + 1, n):
            f = m[r][c] / m[c][c]
            m[r] = [x - f * y for x, y in zip(m[r], m[c])]
    return d


def ref_generic(model, rng, gvec=G0):
    generic_checks(model, rng, gvec)
    return True


def check_planar(rng):
    m = Urdf(os.path.join(HERE, "planar_3r.urdf"))
    print("planar_3r.urdf:")
    A0 = m.mass_matrix([0, 0, 0])
    check("A(0) = [[9, 14/3, 4/3], [14/3, 8/3, 5/6], [4/3, 5/6, 1/3]]",
          maxabs(A0, [[9, 14 / 3, 4 / 3], [14 / 3, 8 / 3, 5 / 6], [4 / 3, 5 / 6, 1 / 3]]), 1e-12)
    worst = 0.0
    worst_J = 0.0
    for _ in range(10):
        q = [rng.uniform(-PI, PI) for _ in range(3)]
        A = m.mass_matrix(q)
        worst = max(worst, maxabs(A, planar_closed_form(q)))
        J = m.frame_jacobian(q, "ee")
        s1, s12, s123 = math.sin(q[0]), math.sin(q[0] + q[1]), math.sin(sum(q))
        c1, c12, c123 = math.cos(q[0]), math.cos(q[0] + q[1]), math.cos(sum(q))
        Jn = [[-s1 - s12 - s123, -s12 - s123, -s123], [c1 + c12 + c123, c12 + c123, c123]]
        worst_J = max(worst_J, maxabs(J[:2], Jn))
    check("A(q) vs closed form (rods, random q)", worst, 1e-12)
    check("ee Jacobian vs notes section 2.2.4", worst_J, 1e-12)
    q3 = 0.7
    J = m.frame_jacobian([0, 0, q3], "ee")[:2]
    Jn = [[-math.sin(q3)] * 3, [2 + math.cos(q3), 1 + math.cos(q3), math.cos(q3)]]
    check("J(q1 = q2 = 0) = [[-s3, -s3, -s3], [2 + c3, 1 + c3, c3]]", maxabs(J, Jn), 1e-12)
    check("g = 0 with gravity along -z", max(abs(x) for x in m.gravity([0.3, -0.4, 1.1])), 1e-12)
    generic_checks(m, rng, [0.0, -9.81, 0.0])


def planar_closed_form(q):
    # A_ij = sum_{k >= max(i,j)} m_k (dp_k/dq_i . dp_k/dq_j) + Izz_k, rods m = 1, l = 1.
    def pts(q):
        th, x, y, joints, coms = 0.0, 0.0, 0.0, [], []
        for k in range(3):
            joints.append((x, y))
            th += q[k]
            coms.append((x + 0.5 * math.cos(th), y + 0.5 * math.sin(th)))
            x += math.cos(th)
            y += math.sin(th)
        return joints, coms
    joints, coms = pts(q)
    A = [[0.0] * 3 for _ in range(3)]
    for k in range(3):
        for i in range(k + 1):
            for j in range(k + 1):
                di = (-(coms[k][1] - joints[i][1]), coms[k][0] - joints[i][0])
                dj = (-(coms[k][1] - joints[j][1]), coms[k][0] - joints[j][0])
                A[i][j] += di[0] * dj[0] + di[1] * dj[1] + 1.0 / 12.0
    return A


def check_rp(rng):
    m = Urdf(os.path.join(HERE, "rp_manipulator.urdf"))
    print("rp_manipulator.urdf (notes section 3.2 Example 1, gravity -g0 along y0):")
    m1, m2, l1, Izz1, Izz2, g0 = 2.0, 1.5, 0.4, 0.031, 0.0078, 9.81
    wA, wg = 0.0, 0.0
    for _ in range(10):
        q = [rng.uniform(-PI, PI), rng.uniform(0, 1)]
        A = m.mass_matrix(q)
        An = [[m1 * l1 ** 2 + Izz1 + m2 * q[1] ** 2 + Izz2, 0], [0, m2]]
        wA = max(wA, maxabs(A, An))
        g = m.gravity(q, [0.0, -g0, 0.0])
        gn = [(m1 * l1 + m2 * q[1]) * g0 * math.cos(q[0]), m2 * g0 * math.sin(q[0])]
        wg = max(wg, maxabs(g, gn))
    check("A(q) = [[m1 l1^2 + Izz1 + m2 q2^2 + Izz2, 0], [0, m2]]", wA, 1e-12)
    check("g(q) = [(m1 l1 + m2 q2) g0 c1, m2 g0 s1]", wg, 1e-12)
    generic_checks(m, rng, [0.0, -9.81, 0.0])


def check_macro_mini(rng):
    m = Urdf(os.path.join(HERE, "macro_mini.urdf"))
    print("macro_mini.urdf (notes section 7.2 example):")
    I1, m2, m3 = 0.8, 1.0, 0.4
    wA, wJ, wLm, eta_m2, eta_m3 = 0.0, 0.0, 0.0, 0.0, 0.0
    for _ in range(10):
        q = [rng.uniform(-PI, PI), rng.uniform(-1, 1), rng.uniform(-1, 1)]
        A = m.mass_matrix(q)
        a11 = I1 + m2 * q[1] ** 2 + m3 * (q[1] ** 2 + q[2] ** 2)
        An = [[a11, -m3 * q[2], m3 * q[1]], [-m3 * q[2], m2 + m3, 0], [m3 * q[1], 0, m3]]
        wA = max(wA, maxabs(A, An))
        J = m.frame_jacobian(q, "ee")
        c, s = math.cos(q[0]), math.sin(q[0])
        # J in R1 = Omega^T J (rows x, y)
        J1 = [[c * J[0][k] + s * J[1][k] for k in range(3)], [-s * J[0][k] + c * J[1][k] for k in range(3)]]
        wJ = max(wJ, maxabs(J1, [[-q[2], 1, 0], [q[1], 0, 1]]))
        Jv = J1
        L1 = inv(mm(mm(Jv, inv(A)), tr(Jv)))
        # the mini alone (j1 locked): Lambda_m(0)
        Am = [r[1:] for r in A[1:]]
        Jm = [r[1:] for r in Jv]
        Lm = inv(mm(mm(Jm, inv(Am)), tr(Jm)))
        wLm = max(wLm, maxabs(Lm, [[m2 + m3, 0], [0, m3]]))
        # notes: Lambda_0(1) = [[m2 + m3 eta, 0], [0, m3]], eta = (I1 + m2 q2^2)/(I1 + m2 (q2^2 + q3^2)).
        # Minimising the kinetic energy over the null-space motion gives m3 + m2 eta instead
        # (the masses are swapped in the printed formula; eta itself is right).
        eta = (I1 + m2 * q[1] ** 2) / (I1 + m2 * (q[1] ** 2 + q[2] ** 2))
        eta_m2 = max(eta_m2, maxabs(L1, [[m2 + m3 * eta, 0], [0, m3]]))
        eta_m3 = max(eta_m3, maxabs(L1, [[m3 + m2 * eta, 0], [0, m3]]))
    check("A(q) vs notes", wA, 1e-12)
    check("J_0(1) = [[-q3, 1, 0], [q2, 0, 1]]", wJ, 1e-12)
    check("Lambda_m(0) = diag(m2 + m3, m3)", wLm, 1e-12)
    print(f"    Lambda_0(1) as printed, [[m2 + m3 eta, 0], [0, m3]]: max err {eta_m2:.3e} (notes typo)")
    check("Lambda_0(1) = [[m3 + m2 eta, 0], [0, m3]] (eta as printed)", eta_m3, 1e-12)
    generic_checks(m, rng, [0.0, -9.81, 0.0])
    return eta_m2, eta_m3



def check_puma_gantry(rng):
    rig = Urdf(os.path.join(HERE, "puma560_gantry.urdf"))
    akb = Urdf(os.path.join(HERE, "puma560_akb.urdf"))
    print("puma560_gantry.urdf (PUMA AKB on a 2-axis gantry, notes section 7.3):")
    check("dof = 8, joints gantry_x, gantry_y, j1..j6",
          0.0 if [j["name"] for j in rig.movable] == ["gantry_x", "gantry_y"] + [f"j{i}" for i in range(1, 7)] else 1.0, 0.0)
    wA22, wA11, wA12, wg, wp, wlim = 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    mx, my = 200.0 + 100.0 + akb.total_mass(), 100.0 + akb.total_mass()
    for _ in range(6):
        qm = [rng.uniform(j["limit"]["lower"], j["limit"]["upper"]) for j in akb.movable]
        qM = [rng.uniform(-2.0, 2.0), rng.uniform(-1.5, 1.5)]
        q = qM + qm
        A = rig.mass_matrix(q)
        Am = akb.mass_matrix(qm)
        # Lemma 1 (eq. 7.6): the mini block A22 of the rig is the mini's own A.
        wA22 = max(wA22, maxabs([r[2:] for r in A[2:]], Am))
        # Prismatic x, y macro: A11 = diag(total mass moved by each axis).
        wA11 = max(wA11, maxabs([r[:2] for r in A[:2]], [[mx, 0.0], [0.0, my]]))
        # A12 (x row) = the mini's linear momentum Jacobian along x: sum m_i Jv_i,x, check vs AKB.
        T = akb.fk(qm)
        lin = [[0.0] * 6 for _ in range(3)]
        for name, inert in akb.links.items():
            if inert is None or name == akb.root:
                continue
            m, c, _ = inert
            R, p = T[name]
            J = akb.jacobian(T, name, add(p, mv(R, c)))
            for r in range(3):
                for k in range(6):
                    lin[r][k] += m * J[r][k]
        wA12 = max(wA12, maxabs([r[2:] for r in A[:2]], lin[:2]))
        wg = max(wg, maxabs(rig.gravity(q)[2:], akb.gravity(qm)), max(abs(x) for x in rig.gravity(q)[:2]))
        p_rig = rig.frame(q, "flange")[1]
        p_akb = akb.frame(qm, "flange")[1]
        wp = max(wp, maxabs(p_rig, [p_akb[0] + qM[0], p_akb[1] + qM[1], p_akb[2] + 0.67183]))
    for jr, ja in zip(rig.movable[2:], akb.movable):
        wlim = max(wlim, abs(jr["limit"]["lower"] - ja["limit"]["lower"]), abs(jr["limit"]["upper"] - ja["limit"]["upper"]),
                   abs(jr["limit"]["effort"] - ja["limit"]["effort"]))
    check("A22 = A of puma560_akb (Lemma 1, eq. 7.6), incl. rotor inertia", wA22, 1e-12)
    check(f"A11 = diag({mx:.2f}, {my:.2f}) kg (prismatic x, y gantry)", wA11, 1e-9)
    check("A12 = the PUMA's linear momentum Jacobian (x, y rows)", wA12, 1e-9)
    check("g: PUMA part = g of puma560_akb, gantry part 0", wg, 1e-9)
    check("flange = AKB flange + (q_x, q_y, 0.67183)", wp, 1e-12)
    check("PUMA joint limits and efforts = puma560_akb", wlim, 0.0)
    check("rotor inertia: none on the gantry, AKB Im on j1..j6",
          maxabs(rig.armature, [0.0, 0.0] + akb.armature), 0.0)
    generic_checks(rig, rng)

def check_panda(rng):
    for fname in ("panda.urdf", "panda_nohand.urdf"):
        m = Urdf(os.path.join(HERE, fname))
        print(f"{fname}:")
        q = [0, -0.785398, 0, -2.35619, 0, 1.5707, 0.785398]
        p = m.frame(q, "flange")[1]
        check("flange at ERD 'default' = (0.3069, 0, 0.5903) (redundant_7dof.md)", maxabs(p, [0.3069, 0, 0.5903]), 1e-4,
              f" p = ({p[0]:.5f}, {p[1]:.5f}, {p[2]:.5f})")
        R, p0 = m.frame([0] * 7, "flange")
        check("flange at q = 0: (0.088, 0, 0.333 + 0.316 + 0.384 - 0.107)", maxabs(p0, [0.088, 0, 0.926]), 1e-12)
        Rt, pt = m.frame([0] * 7, "hand_tcp")
        check("hand_tcp at q = 0 (0.088, 0, 0.926 - 0.1034), z down", maxabs(pt, [0.088, 0, 0.8226]), 1e-12)
        mass = m.total_mass()
        expect = 16.062132 if fname == "panda_nohand.urdf" else 16.062132 + 0.73 + 0.03
        check(f"moving mass {expect:.6f} kg", abs(mass - expect), 1e-9)
        generic_checks(m, rng)


def check_ur5(rng):
    m = Urdf(os.path.join(HERE, "ur5.urdf"))
    print("ur5.urdf:")
    p = m.frame([0] * 6, "tool0")[1]
    check("flange/tool0 at q = 0 = (a2 + a3, -(d4 + d6), d1 - d5)", maxabs(p, [-0.81725, -0.19145, 0.089159 - 0.09465]), 1e-12)
    # standard-DH FK at random q vs the URDF
    d = [0.089159, 0, 0, 0.10915, 0.09465, 0.0823]
    a = [0, -0.425, -0.39225, 0, 0, 0]
    al = [PI / 2, 0, 0, PI / 2, -PI / 2, 0]
    worst = 0.0
    for _ in range(5):
        q = [rng.uniform(-PI, PI) for _ in range(6)]
        T = [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]
        for i in range(6):
            ct, st, ca, sa = math.cos(q[i]), math.sin(q[i]), math.cos(al[i]), math.sin(al[i])
            A = [[ct, -st * ca, st * sa, a[i] * ct], [st, ct * ca, -ct * sa, a[i] * st], [0, sa, ca, d[i]], [0, 0, 0, 1]]
            T = mm(T, A)
        R, pp = m.frame(q, "flange")
        worst = max(worst, maxabs([r[3] for r in T[:3]], pp), maxabs([r[:3] for r in T[:3]], R))
    check("flange pose = standard-DH product (random q)", worst, 1e-12)
    check("moving mass", abs(m.total_mass() - sum([3.7, 8.393, 2.275, 1.219, 1.219, 0.1879])), 1e-12)
    generic_checks(m, rng)


def check_branching(rng):
    m = Urdf(os.path.join(HERE, "branching_test.urdf"))
    print("branching_test.urdf:")
    check("dof = 5", abs(m.dof - 5), 0)
    check("joint order", 0.0 if [j["name"] for j in m.movable] == [
        "torso_joint", "l_shoulder_joint", "l_elbow_joint", "r_shoulder_joint", "r_elbow_joint"] else 1.0, 0.0)
    check("moving mass 15.8 kg (fixed children included)", abs(m.total_mass() - 15.8), 1e-12)
    check("no rotor inertia from the plain transmission", max(m.armature), 0.0)
    generic_checks(m, rng)
    if VERBOSE:
        show("A(q = (0.1, 0.2, -0.3, 0.4, 0.05))", m.mass_matrix([0.1, 0.2, -0.3, 0.4, 0.05]))


def main(argv=None):
    global VERBOSE
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--ref")
    ap.add_argument("-v", "--verbose", action="store_true")
    args = ap.parse_args(argv)
    VERBOSE = args.verbose
    ref_dir = args.ref or os.environ.get("OSC_REFERENCE_DIR") or os.path.join(HERE, "reference")
    with open(os.path.join(ref_dir, "puma560.json"), encoding="utf-8") as f:
        puma = json.load(f)
    rng = random.Random(560)
    for fn in sorted(os.listdir(HERE)):
        if fn.endswith(".urdf"):
            ET.parse(os.path.join(HERE, fn))
    print("all .urdf files parse as XML")
    check_puma(puma, rng)
    check_planar(rng)
    check_rp(rng)
    check_macro_mini(rng)
    check_puma_gantry(rng)
    check_panda(rng)
    check_ur5(rng)
    check_branching(rng)
    if FAILS:
        print(f"\n{len(FAILS)} check(s) FAILED:")
        for f in FAILS:
            print("  " + f)
        return 1
    print("\nall checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
