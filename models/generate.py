#!/usr/bin/env python3
"""Generate the URDF robot descriptions in models/ (Python 3.11, standard library only).

Usage:
    python3 models/generate.py [--ref DIR] [--out DIR] [--akb-link4-com {-,+}]

The reference parameter files (puma560.json, redundant_7dof.json) are read from, in order:
``--ref DIR``, the environment variable ``OSC_REFERENCE_DIR``, or ``models/reference`` (the
copies committed with the repository, taken from the team's ``../shared/reference``).
The output is deterministic: running the script twice gives byte-identical files.
The generated .urdf files are committed, so the Rust tests do not need this script.

Number formatting: every number is the IEEE double computed here, written with ``repr``
(shortest string that round-trips exactly). Angles that come from pi or from degrees are
written with ``%.17g`` (17 significant digits); short literal angles (0.3) keep their repr.
sin/cos of exact multiples of pi/2 are taken as exact 0/+-1, so no 6e-17 residues appear.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys

PI = math.pi
HALF_PI = math.pi / 2.0

HERE = os.path.dirname(os.path.abspath(__file__))
DEFAULT_REF = os.path.join(HERE, "reference")

GENERATED_BY = "models/generate.py"

# ---------------------------------------------------------------------------------------------
# number formatting and small linear algebra
# ---------------------------------------------------------------------------------------------


def num(x: float) -> str:
    """repr of a double; -0.0 and 0.0 are written as 0."""
    x = float(x)
    if x == 0.0:
        return "0"
    if not math.isfinite(x):
        raise ValueError(f"non-finite number {x}")
    if x == int(x) and abs(x) < 1e15:
        return str(int(x))
    return repr(x)


def vec(v) -> str:
    """(a, b, c) with num() entries, for comments."""
    return "(" + ", ".join(num(x) for x in v) + ")"


def ang(x: float) -> str:
    """An angle (rad). Values derived from pi or degrees (long reprs such as pi/4 =
    0.7853981633974483) are written with 17 significant digits; short decimal literals such as
    0.3 keep their exact shortest repr."""
    x = float(x)
    if x == 0.0:
        return "0"
    r = repr(x)
    digits = r.lstrip("-").split("e")[0].replace(".", "").lstrip("0")
    if len(digits) <= 12:
        return num(x)
    return "%.17g" % x


def exact_sc(a: float) -> tuple[float, float]:
    """(sin a, cos a), exact for multiples of pi/2."""
    k = a / HALF_PI
    r = round(k)
    if abs(k - r) < 1e-12:
        return [(0.0, 1.0), (1.0, 0.0), (0.0, -1.0), (-1.0, 0.0)][r % 4]
    return math.sin(a), math.cos(a)


def rx(a: float) -> list[list[float]]:
    s, c = exact_sc(a)
    return [[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]]


def matvec(m, v):
    return [m[0][0] * v[0] + m[0][1] * v[1] + m[0][2] * v[2],
            m[1][0] * v[0] + m[1][1] * v[1] + m[1][2] * v[2],
            m[2][0] * v[0] + m[2][1] * v[1] + m[2][2] * v[2]]


def vadd(a, b):
    return [a[0] + b[0], a[1] + b[1], a[2] + b[2]]


def clean(v):
    """Turn -0.0 into 0.0 in a vector (cosmetic)."""
    return [0.0 if x == 0.0 else x for x in v]


def modified_dh_origin(alpha_prev: float, a_prev: float, d: float):
    """URDF joint origin of a modified-DH row: Rx(alpha_{i-1}) Tx(a_{i-1}) Tz(d_i).

    xyz = (a_{i-1}, -d_i sin alpha_{i-1}, d_i cos alpha_{i-1}), rpy = (alpha_{i-1}, 0, 0).
    """
    s, c = exact_sc(alpha_prev)
    return clean([a_prev, -d * s, d * c]), [alpha_prev, 0.0, 0.0]


def standard_dh_tail(d: float, a: float, alpha: float):
    """Tz(d) Tx(a) Rx(alpha) as (xyz, rpy)."""
    return clean([a, 0.0, d]), [alpha, 0.0, 0.0]


def standard_dh_com(d: float, a: float, alpha: float, r):
    """COM r (in standard-DH frame i) expressed in the URDF link-i frame:
    c = Tz(d_i) Tx(a_i) Rx(alpha_i) r."""
    return clean(vadd([a, 0.0, d], matvec(rx(alpha), r)))


def cylinder_inertia(m: float, radius: float, length: float, axis: str):
    """Solid cylinder about its COM; axis in {'x','y','z'}. Returns dict ixx..izz."""
    i_axial = 0.5 * m * radius * radius
    i_trans = m * (3.0 * radius * radius + length * length) / 12.0
    d = {"ixx": i_trans, "iyy": i_trans, "izz": i_trans, "ixy": 0.0, "ixz": 0.0, "iyz": 0.0}
    d["i" + axis + axis] = i_axial
    return d


def link1_completion(I, axis: str):
    """PUMA link 1: only the moment about the joint-1 axis is given (0.35); the two others are
    set to half of it (thin disc), the least that makes the tensor physical. They never enter
    the fixed-base dynamics because link 1 only turns about that axis."""
    I = dict(I)
    j = I["i" + axis + axis]
    for k in "xyz":
        if k != axis:
            assert I["i" + k + k] == 0.0
            I["i" + k + k] = j / 2.0
    return I


def rtb_inertia(I):
    """RTB order [Ixx Iyy Izz Ixy Iyz Ixz] -> URDF dict."""
    return {"ixx": I[0], "iyy": I[1], "izz": I[2], "ixy": I[3], "iyz": I[4], "ixz": I[5]}


# ---------------------------------------------------------------------------------------------
# XML writer
# ---------------------------------------------------------------------------------------------


def xml_comment_text(text: str) -> str:
    if "--" in text or text.endswith("-"):
        raise ValueError("XML comments may not contain '--' or end with '-': " + text)
    return text


class Doc:
    def __init__(self, robot_name: str, drake_ns: bool = False):
        self.lines: list[str] = ['<?xml version="1.0" encoding="utf-8"?>']
        self.robot_name = robot_name
        self.drake_ns = drake_ns
        self.body: list[str] = []
        self.header: list[str] = []

    # header comment (before <robot>)
    def head(self, text: str = ""):
        self.header.append(text)

    def add(self, line: str, ind: int = 1):
        self.body.append("  " * ind + line)

    def blank(self):
        self.body.append("")

    def comment(self, text: str, ind: int = 1):
        parts = text.split("\n")
        if len(parts) == 1:
            self.add("<!-- " + xml_comment_text(text) + " -->", ind)
        else:
            self.add("<!--", ind)
            for p in parts:
                self.add("  " + xml_comment_text(p) if p else "", ind)
            self.add("-->", ind)

    def link(self, name: str, inertial=None, note: str | None = None, extra: list[str] | None = None):
        """inertial = (mass, com_xyz, rpy, inertia_dict) or None."""
        if note:
            self.comment(note)
        if inertial is None and not extra:
            self.add(f'<link name="{name}"/>')
            return
        self.add(f'<link name="{name}">')
        if inertial is not None:
            mass, com, rpy, I = inertial
            self.add("<inertial>", 2)
            self.add(origin_tag(com, rpy), 3)
            self.add(f'<mass value="{num(mass)}"/>', 3)
            self.add(
                '<inertia ixx="{}" ixy="{}" ixz="{}" iyy="{}" iyz="{}" izz="{}"/>'.format(
                    num(I["ixx"]), num(I["ixy"]), num(I["ixz"]),
                    num(I["iyy"]), num(I["iyz"]), num(I["izz"])),
                3)
            self.add("</inertial>", 2)
        for e in extra or []:
            self.add(e, 2)
        self.add("</link>")

    def joint(self, name, jtype, parent, child, xyz, rpy, axis=None, limit=None,
              dynamics=None, note=None, extra=None):
        if note:
            self.comment(note)
        self.add(f'<joint name="{name}" type="{jtype}">')
        self.add(origin_tag(xyz, rpy), 2)
        self.add(f'<parent link="{parent}"/>', 2)
        self.add(f'<child link="{child}"/>', 2)
        if axis is not None:
            self.add('<axis xyz="{} {} {}"/>'.format(*[num(a) for a in axis]), 2)
        if limit is not None:
            attrs = " ".join(f'{k}="{v}"' for k, v in limit)
            self.add(f"<limit {attrs}/>", 2)
        if dynamics is not None:
            self.add('<dynamics damping="{}" friction="{}"/>'.format(num(dynamics[0]), num(dynamics[1])), 2)
        for e in extra or []:
            self.add(e, 2)
        self.add("</joint>")

    def drake_transmission(self, joint: str, reduction: float, rotor_inertia: float, gear_ratio: float,
                           note: str | None = None):
        if note:
            self.comment(note)
        self.add(f'<transmission name="{joint}_trans">')
        self.add("<type>transmission_interface/SimpleTransmission</type>", 2)
        self.add(f'<joint name="{joint}">', 2)
        self.add("<hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>", 3)
        self.add("</joint>", 2)
        self.add(f'<actuator name="{joint}_motor">', 2)
        self.add(f"<mechanicalReduction>{num(reduction)}</mechanicalReduction>", 3)
        self.add(f'<drake:rotor_inertia value="{num(rotor_inertia)}"/>', 3)
        self.add(f'<drake:gear_ratio value="{num(gear_ratio)}"/>', 3)
        self.add("</actuator>", 2)
        self.add("</transmission>")

    def render(self) -> str:
        out = list(self.lines)
        out.append("<!--")
        for h in self.header:
            out.append(("  " + xml_comment_text(h)) if h else "")
        out.append("-->")
        ns = ' xmlns:drake="http://drake.mit.edu"' if self.drake_ns else ""
        out.append(f'<robot name="{self.robot_name}"{ns}>')
        out.extend(self.body)
        out.append("</robot>")
        return "\n".join(out) + "\n"


def origin_tag(xyz, rpy) -> str:
    return '<origin xyz="{} {} {}" rpy="{} {} {}"/>'.format(
        num(xyz[0]), num(xyz[1]), num(xyz[2]), ang(rpy[0]), ang(rpy[1]), ang(rpy[2]))


def rev_limit(lower, upper, effort, velocity, angle_fmt=True):
    f = ang if angle_fmt else num
    return [("lower", f(lower)), ("upper", f(upper)), ("effort", num(effort)), ("velocity", num(velocity))]


def pris_limit(lower, upper, effort, velocity):
    return [("lower", num(lower)), ("upper", num(upper)), ("effort", num(effort)), ("velocity", num(velocity))]


def common_header(doc: Doc, title: str, sources: list[str]):
    doc.head(title)
    doc.head("")
    doc.head(f"GENERATED by {GENERATED_BY} (Python stdlib only). Do not edit by hand: change the")
    doc.head("script (or the reference json) and regenerate. Units: SI (m, rad, kg, kg m^2, N m, N, s).")
    doc.head("URDF 1.0 conventions used throughout: a joint's child link frame IS the joint frame;")
    doc.head("joint origin = placement of that frame in the parent link frame at q = 0, rotation")
    doc.head("R = Rz(yaw) Ry(pitch) Rx(roll); <axis> is in the joint (= child link) frame; <inertial>")
    doc.head("origin xyz = COM in the link frame, and the inertia tensor is about the COM, in axes")
    doc.head("rotated from the link axes by the inertial rpy.")
    doc.head("")
    doc.head("Sources:")
    for s in sources:
        doc.head("  " + s)


def akb_sign_doc(sign: str) -> str:
    return "-0.019 (AKB transcription, towards the elbow)" if sign == "-" else "+0.019 (flipped, beyond the wrist centre)"


# ---------------------------------------------------------------------------------------------
# PUMA 560: Armstrong-Khatib-Burdick 1986, modified DH
# ---------------------------------------------------------------------------------------------

# Joint torque limits (N m, link side), the same for both PUMA models: B. Armstrong, O. Khatib and
# J. Burdick, "The explicit dynamic model and inertial parameters of the PUMA 560 arm", IEEE ICRA
# 1986, table "Maximum Torque (N-m)"; the figures the time-optimal trajectory literature quotes for
# the PUMA 560 (e.g. NASA-CR-192756). Velocity limits are still not specified (0).
PUMA_EFFORT_NM = [97.6, 186.4, 89.4, 24.2, 20.1, 21.3]
PUMA_EFFORT_DOC = ("Effort limits (N m, link side): 97.6, 186.4, 89.4, 24.2, 20.1, 21.3 = Armstrong, Khatib and "
                   "Burdick (ICRA 1986), \"Maximum Torque (N-m)\"; velocity limits not specified (0).")


def puma_akb_chain(doc: Doc, ref, akb_link4_sign: str, parent: str):
    """Joints j1..j6, links link1..link6, the fixed flange and the six transmissions of the AKB
    PUMA, with j1 attached to `parent` at its origin (puma560_akb.urdf and puma560_gantry.urdf)."""
    P = ref["puma"]
    akb = P["akb_modified_dh"]
    std = P["rtb_standard_dh"]
    links = akb["links"]
    # limits: std MATLAB qlim mapped
    offs = [0.0, PI, PI, 0.0, 0.0, 0.0]
    shift = [0.0, -2.0 * PI, 0.0, 0.0, 0.0, 0.0]
    limits = []
    for i, sl in enumerate(std["links"]):
        lo, hi = [math.radians(v) for v in sl["qlim_deg_matlab"]["value"]]
        limits.append((lo + offs[i] + shift[i], hi + offs[i] + shift[i], sl["qlim_deg_matlab"]["value"]))

    prev = parent
    for i, l in enumerate(links):
        n = l["joint"]
        doc.blank()
        xyz, rpy = modified_dh_origin(l["alpha_prev"]["value"], l["a_prev"]["value"], l["d"]["value"])
        lo, hi, deg = limits[i]
        doc.joint(
            f"j{n}", "revolute", prev, f"link{n}", xyz, rpy, axis=[0, 0, 1],
            limit=rev_limit(lo, hi, PUMA_EFFORT_NM[i], 0.0),
            note=(f"row {n}: alpha_prev {ang(l['alpha_prev']['value'])}, a_prev {num(l['a_prev']['value'])}, "
                  f"d {num(l['d']['value'])} ({l['d']['src']}); limits = std qlim {vec(deg)} deg mapped; "
                  f"effort {num(PUMA_EFFORT_NM[i])} N m (AKB 1986); velocity 0 = not specified"))
        r = list(l["r"]["value"])
        if n == 4:
            r = [0.0, 0.0, (-0.019 if akb_link4_sign == "-" else 0.019)]
        I = rtb_inertia(l["I"]["value"])
        if n == 1:
            I = link1_completion(I, "z")
        note = (f"link {n}: m {num(l['m']['value'])}, r {vec(r)}, "
                f"I [Ixx Iyy Izz] {vec(l['I']['value'][:3])} ({l['I']['src']})")
        if n == 1:
            note += "; Ixx = Iyy = Izz/2 added, see choice 3"
        if n == 3:
            note += "; Izz 0.086 not 0.066, see choice 1 (violates Ixx + Iyy >= Izz)"
        if n == 4:
            note += "; COM side: see choice 2"
        doc.blank()
        doc.link(f"link{n}", inertial=(l["m"]["value"], r, [0.0, 0.0, 0.0], I), note=note)
        prev = f"link{n}"
    doc.blank()
    doc.joint("flange_joint", "fixed", "link6", "flange", [0, 0, 0], [0, 0, 0],
              note="flange = Craig frame 6 (origin at the wrist centre, z6 along the joint-6 axis)")
    doc.link("flange")
    for l in links:
        n = l["joint"]
        doc.blank()
        doc.drake_transmission(
            f"j{n}", abs(l["G"]["value"]), l["Im_reflected"]["value"], 1.0,
            note=(f"j{n}: Im {num(l['Im_reflected']['value'])} kg m^2 link side ({l['Im_reflected']['src']}), "
                  f"gear_ratio 1; G {num(l['G']['value'])} ({l['G']['src']}); motor-side Jm {num(l['Jm']['value'])}"))


def puma_akb(ref, akb_link4_sign: str) -> str:
    P = ref["puma"]
    akb = P["akb_modified_dh"]
    std = P["rtb_standard_dh"]
    src = P["sources"]
    links = akb["links"]
    doc = Doc("puma560_akb", drake_ns=True)
    common_header(doc, "PUMA 560, Armstrong, Khatib and Burdick (1986) parameters, modified (Craig) DH frames.", [
        "puma560.json akb_modified_dh (every number below; its src tags are repeated per link):",
        "  RTB_MATLAB_AKB = " + src["RTB_MATLAB_AKB"],
        "  STANFORD_WBC_PARAM = " + src["STANFORD_WBC_PARAM"],
        "  derived = puma560.json's own correction (I3zz, see below).",
        "Joint limits: puma560.json rtb_standard_dh qlim_deg_matlab (RTB_MATLAB_STD, Wang and Chen 1991),",
        "  mapped to AKB joint angles (see Choices).",
    ])
    doc.head("")
    doc.head("Convention: modified DH, notes eq. 1.8: T_(i-1)i = Rx(alpha_(i-1)) Tx(a_(i-1)) Rz(theta_i) Tz(d_i).")
    doc.head("Each row i maps to URDF joint j<i> with origin Rx(alpha_(i-1)) Tx(a_(i-1)) Tz(d_i), i.e.")
    doc.head("xyz = (a_(i-1), -d_i sin alpha_(i-1), d_i cos alpha_(i-1)), rpy = (alpha_(i-1), 0, 0), axis z.")
    doc.head("So URDF link<i> frame = Craig frame i (origin on joint axis i), and the json's COM r_i and the")
    doc.head("inertia (about the COM, link-i axes) are written unchanged (inertial rpy = 0).")
    doc.head("base_link = Craig frame 0 (= frame 1 at q1 = 0: z0 = joint-1 axis, origin at the height of the")
    doc.head("joint-2 axis since d1 = 0). Gravity for the reference values: 9.81 m/s^2 along -z0 (the file")
    doc.head("carries no gravity). At qz the wrist centre is at (0.4115, 0.1501, 0.4331), at qr at")
    doc.head("(-0.0203, 0.1501, 0.8649): the mirror ('other arm') image of the Corke file's zero pose.")
    doc.head("")
    doc.head("DH table (alpha_(i-1) rad, a_(i-1) m, d_i m, theta offset 0), from RTB_MATLAB_AKB:")
    for l in links:
        doc.head("  row {}: alpha_prev {}, a_prev {}, d {}".format(
            l["joint"], ang(l["alpha_prev"]["value"]), num(l["a_prev"]["value"]), num(l["d"]["value"])))
    doc.head("")
    doc.head("Choices:")
    doc.head("  1. I3zz = 0.086 (json value, src derived). RTB_MATLAB_AKB literally has [0.066 0.0125 0.066];")
    doc.head("     the standard-DH model holds the same data with y/z swapped and gives 0.086, and Khatib's")
    doc.head("     lab's lumped link 3 (Izz 1.042 - 0.83 = 0.212, see choice 2) is reproduced only with 0.086.")
    doc.head("     NB (0.066, 0.0125, 0.086) violates the triangle inequality Ixx + Iyy >= Izz by 0.0075 kg m^2:")
    doc.head("     the published AKB moments are not those of one rigid body. Kept as data (the Corke file")
    doc.head("     must keep it to reproduce RTB's published values); a loader that rejects non-physical")
    doc.head("     tensors must accept this one (or offer a lenient mode).")
    doc.head("  2. Link-4 COM: r4 = (0, 0, " + ("-" if akb_link4_sign == "-" else "+") + "0.019) on z4, i.e. "
             + akb_sign_doc(akb_link4_sign) + ".")
    if akb_link4_sign == "-":
        doc.head("     Kept as transcribed in RTB_MATLAB_AKB; the standard-DH model's (0, +0.019, 0) is taken to")
        doc.head("     be the slip. Evidence: Khatib's lab model (STANFORD_WBC_XML jspace puma.xml) lumps links 3")
        doc.head("     to 6 into its link 3 with [Ixx Iyy Izz] = [0.192 0.0154 1.042], where 1.042 = 0.212 + Im3")
        doc.head("     0.83; lumping links 3 to 6 of THIS file at q = 0 (about the lumped COM, frame-3 axes) gives")
        doc.head("     [0.1922 0.0147 0.2126] with -0.019, but [0.2102 0.0147 0.2305] with +0.019. Likewise")
        doc.head("     STANFORD_WBC_PARAM R3 = 0.143 m matches the lumped COM distance from the elbow, 0.1434 m")
        doc.head("     (-0.019), not 0.1486 m (+0.019). Also: the AKB paper works in these modified-DH frames, so")
        doc.head("     RTB_MATLAB_AKB copies the number with no change of axes, while the standard-DH value needed")
        doc.head("     one (Craig z4 = standard y4); and link 4 (the wrist yoke between the forearm end and the")
        doc.head("     joint-5 axis) plausibly has its COM on the elbow side. (check_models.py repeats the lumping.)")
        doc.head("     Effect vs the Corke file (which must keep +0.019 to reproduce RTB's published values):")
        doc.head("     link-only M differs by 0.0255 kg m^2 at qn (M33; up to 0.051 at qr, qs on M11, M22) and g by")
        doc.head("     0.205 N m at qn (up to 0.29 N m); with the flipped sign these drop to 0.0015 / 0.011.")
        doc.head("     Regenerate with generate.py option akb-link4-com set to + (or env OSC_AKB_LINK4_COM=+)")
        doc.head("     for the flipped variant.")
    else:
        doc.head("     FLIPPED w.r.t. RTB_MATLAB_AKB to agree with the standard-DH model (generator option).")
    doc.head("  3. m1 = 0 and I1 = Izz 0.35 only in AKB (no link-1 mass; irrelevant for a fixed base). A tensor")
    doc.head("     diag(0, 0, 0.35) is not physical (Ixx + Iyy < Izz), so Ixx1 = Iyy1 = 0.175 (= Izz/2, a thin")
    doc.head("     disc) are ADDED: link 1 only ever turns about z1 (= joint-1 axis), so Ixx1, Iyy1 never enter")
    doc.head("     A, g or Lambda of the fixed-base arm.")
    doc.head("     Products of inertia are 0 (AKB measured principal moments only); links 4 to 6 were")
    doc.head("     estimated by AKB (thin shells), not measured.")
    doc.head("  4. Rotor inertia: one Drake-style transmission per joint. drake:rotor_inertia = AKB's own")
    doc.head("     LINK-SIDE motor+drive inertia Im (STANFORD_WBC_PARAM: 1.14, 4.71, 0.83, 0.200, 0.179, 0.193)")
    doc.head("     and drake:gear_ratio = 1, so the loader's gear_ratio^2 * rotor_inertia = Im is added to A_ii.")
    doc.head("     mechanicalReduction = |G| (RTB_MATLAB_AKB) is informational only. The motor-side Jm of")
    doc.head("     RTB_MATLAB_AKB (291, 409, 299, 35, 35, 35 micro kg m^2) gives G^2 Jm = 1.1408, 4.7542, 0.8624,")
    doc.head("     0.2024, 0.1811, 0.2058, close to Im; Im is what AKB identified and what Khatib's lab used.")
    doc.head("     No friction data (json: unknown), so no <dynamics>.")
    doc.head("  5. Joint limits: AKB gives none. The RTB standard-DH limits (qlim_deg_matlab) are mapped with")
    doc.head("     q_akb = q_std + (0, pi, pi, 0, 0, 0) (the json's joint map with the AKB base frame rotated by")
    doc.head("     pi about z0, which leaves M and g unchanged), and joint 2 is then shifted by -2 pi (the same")
    doc.head("     physical range) so that the AKB named poses qz, qr, qstretch lie inside.")
    doc.head("     " + PUMA_EFFORT_DOC)
    doc.head("  6. Frames: fixed frame 'flange' = Craig frame 6 (identity in link6; the frame-6 origin is the")
    doc.head("     wrist centre). The json defines no tool, so there is no 'tool' frame.")
    doc.head("")
    doc.head("Joint map to puma560_corke.urdf (puma560.json akb_vs_rtb_consistency): with a common base,")
    doc.head("q_akb = q_std + (pi, pi, pi, 0, 0, 0) puts every link where the Corke model puts it (~1.3 mm")
    doc.head("wrist-centre residual from d4 0.4331 vs 0.4318); joint directions agree.")
    doc.head("Named poses (RTB_MATLAB_AKB): qz = 0; qr = (0, -pi/2, pi/2, 0, 0, 0) (straight up);")
    doc.head("qstretch = (0, 0, pi/2, 0, 0, 0). All three have q5 = 0 (wrist singular).")
    doc.head("Frames (links): base_link, link1 .. link6, flange. Joints: j1 .. j6 (revolute, axis z).")

    doc.blank()
    doc.link("base_link", note="Craig frame 0 (fixed base). No inertial: a fixed base needs none.")
    puma_akb_chain(doc, ref, akb_link4_sign, "base_link")
    return doc.render()


# ---------------------------------------------------------------------------------------------
# PUMA 560: Corke's Robotics Toolbox, standard DH
# ---------------------------------------------------------------------------------------------


def puma_corke(ref) -> str:
    P = ref["puma"]
    std = P["rtb_standard_dh"]
    src = P["sources"]
    links = std["links"]
    doc = Doc("puma560_corke", drake_ns=True)
    common_header(doc, "PUMA 560, Peter Corke's Robotics Toolbox model (mdl_puma560.m / Puma560.py), standard DH.", [
        "puma560.json rtb_standard_dh (every number below):",
        "  RTB_MATLAB_STD = " + src["RTB_MATLAB_STD"],
        "  RTB_PY_STD = " + src["RTB_PY_STD"],
        "The reference values this file reproduces (puma560.json reference_values):",
        "  RTB_PY_TEST = " + src["RTB_PY_TEST"],
        "  RTB_ML_TEST = " + src["RTB_ML_TEST"],
    ])
    doc.head("")
    doc.head("Convention: standard DH, T_(i-1)i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i), theta offsets 0.")
    doc.head("Mapping to URDF: joint j<i> (axis z of its parent link frame) has origin Tz(d_(i-1)) Tx(a_(i-1))")
    doc.head("Rx(alpha_(i-1)) of the previous row (identity for j1). So URDF link<i> = DH frame i-1 turned by")
    doc.head("Rz(theta_i), and DH frame i is reached from it by Tz(d_i) Tx(a_i) Rx(alpha_i). The json's COM r_i")
    doc.head("(in DH frame i) is therefore written as c = Tz(d_i) Tx(a_i) Rx(alpha_i) r_i, and the inertia")
    doc.head("(about the COM, DH frame i axes, RTB order [Ixx Iyy Izz Ixy Iyz Ixz]) keeps its numbers with")
    doc.head("inertial rpy = (alpha_i, 0, 0). The fixed joint 'flange_joint' = Tz(d6) Tx(a6) Rx(alpha6) gives")
    doc.head("DH frame 6 (= frame 'flange'; identity here since d6 = a6 = alpha6 = 0), the frame whose origin")
    doc.head("and geometric Jacobian J0 (base frame, [v; w]) RTB uses for inertia_x / cinertia.")
    doc.head("")
    doc.head("DH table (d, a, alpha):")
    for l in links:
        doc.head("  row {}: d {}, a {}, alpha {}".format(l["joint"], num(l["d"]["value"]), num(l["a"]["value"]),
                                                      ang(l["alpha"]["value"])))
    doc.head("")
    doc.head("Choices:")
    doc.head("  1. d1 = 0 as in RTB_MATLAB_STD. RTB_PY_STD uses d1 = 26.45 in = 0.67183 m (pedestal). M(q),")
    doc.head("     g(q) and Lambda(q) do not depend on d1 (it shifts every body along the joint-1 axis z0);")
    doc.head("     only the forward kinematics z does. The published RTB_PY_TEST M, g, Lambda values hold here.")
    doc.head("  2. Rotor inertia: one Drake-style transmission per joint with drake:rotor_inertia = Jm (motor")
    doc.head("     side; 200e-6 x3, 33e-6 x3, Corke and Armstrong-Helouvry 1994) and drake:gear_ratio = G")
    doc.head("     (signed; the sign is the motor direction). The loader adds G^2 Jm to A_ii:")
    doc.head("     " + ", ".join(num(l["G"]["value"] ** 2 * l["Jm"]["value"]) for l in links) + " kg m^2,")
    doc.head("     as RTB's inertia() does (the published M(qn) includes them). mechanicalReduction = |G|.")
    doc.head("  3. Friction, <dynamics damping friction>: RTB stores MOTOR-side viscous B (N m s/rad) and")
    doc.head("     Coulomb Tc = [Tc+, Tc-] (N m). Written here at the LINK side: damping = G^2 B and")
    doc.head("     friction = |G| (|Tc+| + |Tc-|)/2 (URDF has one symmetric Coulomb value; the asymmetric pair is")
    doc.head("     in the per-joint comment). Friction is not part of M, b, g; the published rne/accel values")
    doc.head("     include RTB's friction model, the M/g/Lambda values do not.")
    doc.head("  4. Joint limits: qlim_deg_matlab (RTB_MATLAB_STD, Wang and Chen 1991). The RTB_PY_STD (ARTE)")
    doc.head("     limits are in the per-joint comments. NB qn has q3 = pi, outside both sets (MATLAB j3 is")
    doc.head("     [-225, 45] deg): use q3 = -pi (same configuration, as RTB_ML_TEST's q1 does) when limits")
    doc.head("     are enforced. " + PUMA_EFFORT_DOC)
    doc.head("  5. Link 1: m1 = 0, I = [0 0.35 0]: the 0.35 is about y1, the joint-1 axis (alpha1 = +pi/2).")
    doc.head("     diag(0, 0.35, 0) is not physical (Ixx + Izz < Iyy), so Ixx1 = Izz1 = 0.175 (a thin disc) are")
    doc.head("     ADDED; link 1 only turns about y1, so they never enter A, g or Lambda.")
    doc.head("  6. Link 3: I = [0.066 0.086 0.0125] is kept as published although Ixx + Izz < Iyy by 0.0075")
    doc.head("     kg m^2 (not the moments of one rigid body); every published M, Lambda value depends on it.")
    doc.head("     A loader that rejects non-physical tensors must accept this one (or offer a lenient mode).")
    doc.head("")
    doc.head("Named poses (RTB_MATLAB_STD): qz = 0 (L shape); qr = (0, pi/2, -pi/2, 0, 0, 0) (straight up);")
    doc.head("qs = (0, 0, -pi/2, 0, 0, 0) (stretched along +x0); qn = (0, pi/4, pi, 0, pi/4, 0) (nominal,")
    doc.head("non-singular; the RTB_PY_TEST values are at qn). RTB_ML_TEST uses q1 = (0, pi/4, -pi, 1, pi/4, 0)")
    doc.head("and q2 = (0, pi/2, -pi, 1, pi/2, 0). qz, qr, qs have q5 = 0 (wrist singular).")
    doc.head("Gravity for the reference values: 9.81 m/s^2 along -z0; RTB gravload = torque that HOLDS the arm.")
    doc.head("Frames (links): base_link, link1 .. link6, flange. Joints: j1 .. j6 (revolute, axis z).")

    doc.blank()
    doc.link("base_link", note="DH frame 0 (fixed base; d1 = 0 so it sits at shoulder height). No inertial.")
    prev = "base_link"
    tail_xyz, tail_rpy = [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]
    for l in links:
        n = l["joint"]
        d, a, alpha = l["d"]["value"], l["a"]["value"], l["alpha"]["value"]
        G, B, Tc, Jm = l["G"]["value"], l["B"]["value"], l["Tc"]["value"], l["Jm"]["value"]
        lo, hi = [math.radians(v) for v in l["qlim_deg_matlab"]["value"]]
        damping = G * G * B
        friction = abs(G) * (abs(Tc[0]) + abs(Tc[1])) / 2.0
        doc.blank()
        doc.joint(
            f"j{n}", "revolute", prev, f"link{n}", tail_xyz, tail_rpy, axis=[0, 0, 1],
            limit=rev_limit(lo, hi, PUMA_EFFORT_NM[n - 1], 0.0), dynamics=(damping, friction),
            note=(f"j{n}: origin = " + ("identity" if n == 1 else f"Tz(d{n - 1}) Tx(a{n - 1}) Rx(alpha{n - 1}) of DH row {n - 1}")
                  + f"; qlim {vec(l['qlim_deg_matlab']['value'])} deg (MATLAB; python/ARTE "
                  f"{vec(l['qlim_deg_python']['value'])}); effort {num(PUMA_EFFORT_NM[n - 1])} N m (AKB 1986), velocity 0 = not specified;\n"
                  f"dynamics (link side): damping = G^2 B = ({num(G)})^2 x {num(B)}, friction = |G| (|Tc+| + |Tc-|)/2 "
                  f"with motor-side B {num(B)}, Tc = {vec(Tc)} ({l['B']['src']})"))
        c = standard_dh_com(d, a, alpha, l["r"]["value"])
        I = rtb_inertia(l["I"]["value"])
        if n == 1:
            I = link1_completion(I, "y")
        doc.blank()
        doc.link(
            f"link{n}", inertial=(l["m"]["value"], c, [alpha, 0.0, 0.0], I),
            note=(f"link {n}: m {num(l['m']['value'])}; r (DH frame {n}) {vec(l['r']['value'])} -> "
                  f"c = Tz({num(d)}) Tx({num(a)}) Rx({ang(alpha)}) r; I [Ixx Iyy Izz] (DH frame {n} axes) "
                  f"{vec(l['I']['value'][:3])}, inertial rpy = (alpha_{n}, 0, 0) ({l['I']['src']})"))
        prev = f"link{n}"
        tail_xyz, tail_rpy = standard_dh_tail(d, a, alpha)
    doc.blank()
    doc.joint("flange_joint", "fixed", "link6", "flange", tail_xyz, tail_rpy,
              note="flange = DH frame 6: Tz(d6) Tx(a6) Rx(alpha6) from link6 (identity for this robot)")
    doc.link("flange")
    for l in links:
        n = l["joint"]
        G, Jm = l["G"]["value"], l["Jm"]["value"]
        doc.blank()
        doc.drake_transmission(
            f"j{n}", abs(G), Jm, G,
            note=(f"j{n}: Jm {num(Jm)} kg m^2 motor side, G {num(G)} ({l['Jm']['src']}); "
                  f"reflected G^2 Jm = {num(G * G * Jm)} kg m^2"))
    return doc.render()


# ---------------------------------------------------------------------------------------------
# Planar 3R (notes section 2.2.4 example 4 / section 5.1.4)
# ---------------------------------------------------------------------------------------------

P3R_L = (1.0, 1.0, 1.0)
P3R_M = (1.0, 1.0, 1.0)


def planar_3r(ref) -> str:
    doc = Doc("planar_3r")
    common_header(doc, "Planar 3R arm of the notes, section 2.2.4 (Example 4, Figure 2.4) and section 5.1.4.", [
        "Notes section 2.2.4: l1 = l2 = l3 = 1, joints about z, links along x; its Jacobian (position of",
        "  the tip, base frame) is J = [[-l1 s1 - l2 s12 - l3 s123, ...], [l1 c1 + l2 c12 + l3 c123, ...]].",
        "Notes section 5.1.4 (dynamic consistency on the same arm) gives no masses or inertias.",
    ])
    doc.head("")
    doc.head("Choices (ours, the notes give no inertial data): each link is a uniform thin rod of 1 kg and")
    doc.head("length 1 m along its x axis: COM at l/2 = 0.5 m on x, Izz = Iyy = m l^2/12 = 1/12 kg m^2,")
    doc.head("Ixx = 0 (thin rod). Only Izz and the COMs matter for motion in the plane. Check value:")
    doc.head("A(q = 0) = [[9, 14/3, 4/3], [14/3, 8/3, 5/6], [4/3, 5/6, 1/3]] kg m^2.")
    doc.head("Frames: link<i> frame on joint axis i (x along link i); joint origins at (l_(i-1), 0, 0); 'ee' =")
    doc.head("fixed frame at the tip (1, 0, 0) of link3, the operational point of the notes' example.")
    doc.head("Gravity: the tests use gravity along -z (normal to the plane of motion), so it does not act")
    doc.head("in the plane: g(q) = 0 for every q. Joint limits +-pi, effort 100 N m, velocity 10 rad/s are")
    doc.head("placeholders of ours (the notes have none).")
    doc.head("Named poses: q = (0, 0, q3) is the notes' subspace q1 = q2 = 0 (e.g. q3 = pi/2: J =")
    doc.head("[[-1, -1, -1], [2, 1, 0]]); q = 0 is singular (arm stretched).")
    doc.head("Frames (links): base_link, link1, link2, link3, ee. Joints: j1, j2, j3 (revolute, axis z).")
    doc.blank()
    doc.link("base_link", note="fixed base, R0. No inertial.")
    prev = "base_link"
    x_prev = 0.0
    for i in range(3):
        n = i + 1
        l, m = P3R_L[i], P3R_M[i]
        I = {"ixx": 0.0, "iyy": m * l * l / 12.0, "izz": m * l * l / 12.0, "ixy": 0.0, "ixz": 0.0, "iyz": 0.0}
        doc.blank()
        doc.joint(f"j{n}", "revolute", prev, f"link{n}", [x_prev, 0, 0], [0, 0, 0], axis=[0, 0, 1],
                  limit=rev_limit(-PI, PI, 100.0, 10.0))
        doc.link(f"link{n}", inertial=(m, [l / 2.0, 0, 0], [0, 0, 0], I),
                 note=f"link {n}: uniform thin rod, m = {num(m)} kg, l = {num(l)} m (our choice)")
        prev = f"link{n}"
        x_prev = l
    doc.blank()
    doc.joint("ee_joint", "fixed", "link3", "ee", [P3R_L[2], 0, 0], [0, 0, 0], note="tip of link 3")
    doc.link("ee")
    return doc.render()


# ---------------------------------------------------------------------------------------------
# RP manipulator (notes section 3.2, Example 1)
# ---------------------------------------------------------------------------------------------

RP = {
    "m1": 2.0, "m2": 1.5, "l1": 0.4,
    "I1": {"ixx": 0.012, "iyy": 0.025, "izz": 0.031},
    "I2": {"ixx": 0.0045, "iyy": 0.0061, "izz": 0.0078},
}


def rp_manipulator(ref) -> str:
    doc = Doc("rp_manipulator")
    common_header(doc, "RP manipulator of the notes, section 3.2, Example 1 (Figure 3.5).", [
        "Notes section 3.2 Example 1: joint 1 revolute, joint 2 prismatic; COM of link 1 at distance l1",
        "  from joint axis 1; COM of link 2 at distance q2 from joint axis 1; diagonal inertia tensors",
        "  at the COMs. Closed form: A = [[m1 l1^2 + Izz1 + m2 q2^2 + Izz2, 0], [0, m2]],",
        "  g = [(m1 l1 + m2 q2) g0 c1, m2 g0 s1] for gravity -g0 along y0.",
    ])
    doc.head("")
    doc.head("Choices (ours, the notes keep the parameters symbolic):")
    doc.head(f"  m1 = {num(RP['m1'])} kg, m2 = {num(RP['m2'])} kg, l1 = {num(RP['l1'])} m;")
    doc.head("  I_C1 = diag(Ixx1, Iyy1, Izz1) = diag({}, {}, {}) kg m^2;".format(
        num(RP['I1']['ixx']), num(RP['I1']['iyy']), num(RP['I1']['izz'])))
    doc.head("  I_C2 = diag(Ixx2, Iyy2, Izz2) = diag({}, {}, {}) kg m^2 (distinct numbers, each set".format(
        num(RP['I2']['ixx']), num(RP['I2']['iyy']), num(RP['I2']['izz'])))
    doc.head("  satisfies the triangle inequality). The notes give I_C in axes parallel to R0; here they are")
    doc.head("  in link axes. Both links turn only about z0 = z1, so Izz is the same in both and only Izz")
    doc.head("  enters A; Ixx, Iyy are there to catch axis mix-ups.")
    doc.head("Frames: link1 frame = joint-1 frame (z = joint axis 1, x along the link). Joint j2 is prismatic")
    doc.head("along x of link1 with its origin ON joint axis 1, so the link2 frame origin is at distance q2")
    doc.head("from axis 1 and link 2's COM is at that origin: the COM is exactly q2 from axis 1 (prismatic")
    doc.head("zero = COM on axis 1). 'ee' = fixed frame at the link2 origin (the point at q2).")
    doc.head("Gravity: the notes' example has gravity -g0 along y0 of R0 (the arm moves in a vertical plane).")
    doc.head("The file carries no gravity; the tests set the gravity vector explicitly, e.g. (0, -9.81, 0).")
    doc.head("Limits (ours): j1 +-pi, effort 100 N m, velocity 10 rad/s; j2 in [0, 1] m, 100 N, 2 m/s.")
    doc.head("Frames (links): base_link, link1, link2, ee. Joints: j1 (revolute z), j2 (prismatic x).")
    doc.blank()
    doc.link("base_link", note="R0, fixed. No inertial.")
    doc.blank()
    doc.joint("j1", "revolute", "base_link", "link1", [0, 0, 0], [0, 0, 0], axis=[0, 0, 1],
              limit=rev_limit(-PI, PI, 100.0, 10.0))
    I1 = dict(RP["I1"], ixy=0.0, ixz=0.0, iyz=0.0)
    doc.link("link1", inertial=(RP["m1"], [RP["l1"], 0, 0], [0, 0, 0], I1), note="link 1: COM at l1 on x1")
    doc.blank()
    doc.joint("j2", "prismatic", "link1", "link2", [0, 0, 0], [0, 0, 0], axis=[1, 0, 0],
              limit=pris_limit(0.0, 1.0, 100.0, 2.0), note="j2: translation q2 along x1, zero on joint axis 1")
    I2 = dict(RP["I2"], ixy=0.0, ixz=0.0, iyz=0.0)
    doc.link("link2", inertial=(RP["m2"], [0, 0, 0], [0, 0, 0], I2), note="link 2: COM at the link2 origin (q2 from axis 1)")
    doc.blank()
    doc.joint("ee_joint", "fixed", "link2", "ee", [0, 0, 0], [0, 0, 0])
    doc.link("ee")
    return doc.render()


# ---------------------------------------------------------------------------------------------
# Macro/mini manipulator (notes section 7.2 example, Figure 7.3)
# ---------------------------------------------------------------------------------------------

MM = {"m1": 5.0, "I1": 0.8, "m2": 1.0, "m3": 0.4}


def macro_mini(ref) -> str:
    doc = Doc("macro_mini")
    common_header(doc, "3-dof macro/mini manipulator of the notes, section 7.2 example (Figure 7.3).", [
        "Notes section 7.2: one revolute joint (the macro, n_M = 1) carrying two prismatic joints (the",
        "  mini, n_m = 2). In frame R1 the end-effector Jacobian is J_0(1) = [[-q3, 1, 0], [q2, 0, 1]],",
        "  i.e. the end effector is at (q2, q3) in R1. A(q) = [[I1 + m2 q2^2 + m3 (q2^2 + q3^2), -m3 q3,",
        "  m3 q2], [-m3 q3, m2 + m3, 0], [m3 q2, 0, m3]], with I1 = inertia of link 1 about joint axis 1,",
        "  the COM of link 2 on joint axis 3 and the COM of link 3 at the end effector.",
        "  Lambda_m(0) = diag(m2 + m3, m3); Lambda_0(1) printed as [[m2 + m3 eta, 0], [0, m3]] with",
        "  eta = (I1 + m2 q2^2)/(I1 + m2 (q2^2 + q3^2)) <= 1.",
    ])
    doc.head("")
    doc.head("Geometry (from the Jacobian and A above): j1 revolute about z0 at the origin; j2 prismatic")
    doc.head("along x1 with zero on joint axis 1 (q2 = x of link2 origin in R1); j3 prismatic along y of")
    doc.head("link2 with zero on the x1 axis (q3 = y of the end effector in R1). The link2 frame origin")
    doc.head("(q2, 0) lies on joint axis 3 (the line of motion of j3) and holds link 2's COM; the link3")
    doc.head("origin (q2, q3) is the end effector and holds link 3's COM.")
    doc.head("Choices (ours, the notes give only symbols):")
    doc.head(f"  I1 = {num(MM['I1'])} kg m^2 (Izz of link 1, COM on joint axis 1; m1 = {num(MM['m1'])} kg, which")
    doc.head("  does not enter A; Ixx1 = Iyy1 = I1/2, a disc). Heavy macro, light mini:")
    doc.head(f"  m2 = {num(MM['m2'])} kg, m3 = {num(MM['m3'])} kg. Links 2 and 3 are POINT MASSES (zero rotational")
    doc.head("  inertia) because the notes' A has no Izz2, Izz3 terms; with them A11 would gain Izz2 + Izz3.")
    doc.head("NOTE, typo in the notes: minimising the kinetic energy over the null-space motion gives")
    doc.head("Lambda_0(1) = [[m3 + m2 eta, 0], [0, m3]] (m2 and m3 swapped w.r.t. the printed formula; eta")
    doc.head("as printed is right). Check: q2 = 0 gives eta = I1/(I1 + m2 q3^2) and Lambda_xx = m3 + m2 eta,")
    doc.head("which -> m2 + m3 = Lambda_m,xx as q3 -> 0 and stays <= it (Theorem 2). check_models.py verifies.")
    doc.head("Gravity: the tests should use gravity along -z (normal to the plane), so g(q) = 0; a gravity")
    doc.head("vector in the plane can be set explicitly. Limits (ours): j1 +-pi, 100 N m, 10 rad/s;")
    doc.head("j2, j3 in [-1, 1] m, 100 N, 2 m/s.")
    doc.head("Frames (links): base_link, link1, link2, link3, ee (= link3 origin). Joints: j1 (revolute z),")
    doc.head("j2 (prismatic x), j3 (prismatic y).")
    doc.blank()
    doc.link("base_link", note="R0, fixed. No inertial.")
    doc.blank()
    doc.joint("j1", "revolute", "base_link", "link1", [0, 0, 0], [0, 0, 0], axis=[0, 0, 1],
              limit=rev_limit(-PI, PI, 100.0, 10.0), note="macro: revolute about z0")
    doc.link("link1", inertial=(MM["m1"], [0, 0, 0], [0, 0, 0],
                                {"ixx": MM["I1"] / 2, "iyy": MM["I1"] / 2, "izz": MM["I1"], "ixy": 0.0, "ixz": 0.0, "iyz": 0.0}),
             note="link 1: COM on joint axis 1, Izz = I1")
    doc.blank()
    doc.joint("j2", "prismatic", "link1", "link2", [0, 0, 0], [0, 0, 0], axis=[1, 0, 0],
              limit=pris_limit(-1.0, 1.0, 100.0, 2.0), note="mini 1: prismatic along x1")
    zero_I = {"ixx": 0.0, "iyy": 0.0, "izz": 0.0, "ixy": 0.0, "ixz": 0.0, "iyz": 0.0}
    doc.link("link2", inertial=(MM["m2"], [0, 0, 0], [0, 0, 0], zero_I), note="link 2: point mass on joint axis 3")
    doc.blank()
    doc.joint("j3", "prismatic", "link2", "link3", [0, 0, 0], [0, 0, 0], axis=[0, 1, 0],
              limit=pris_limit(-1.0, 1.0, 100.0, 2.0), note="mini 2: prismatic along y (perpendicular to j2)")
    doc.link("link3", inertial=(MM["m3"], [0, 0, 0], [0, 0, 0], zero_I), note="link 3: point mass at the end effector")
    doc.blank()
    doc.joint("ee_joint", "fixed", "link3", "ee", [0, 0, 0], [0, 0, 0])
    doc.link("ee")
    return doc.render()


# ---------------------------------------------------------------------------------------------
# PUMA 560 (AKB) on a 2-axis gantry: a macro/mini rig for the notes' section 7.3
# ---------------------------------------------------------------------------------------------

# The gantry (ours): a heavy bridge along x carrying a carriage along y, on which the PUMA stands
# on a pedestal. (mass kg, box size (x, y, z) m, COM in the link frame, travel m, force N).
GANTRY = {
    "x": {"mass": 200.0, "box": (0.4, 2.4, 0.3), "com": (0.0, 0.0, 0.15), "travel": (-2.0, 2.0),
          "effort": 1000.0, "velocity": 1.5},
    "y": {"mass": 100.0, "box": (0.6, 0.6, 0.5), "com": (0.0, 0.0, 0.25), "travel": (-1.5, 1.5),
          "effort": 600.0, "velocity": 1.5},
    # PUMA base (Craig frame 0, at the height of the joint-2 axis) above the carriage frame: the
    # 26.45 in = 0.67183 m pedestal of RTB's Puma560.py (d1).
    "mount_z": 0.67183,
}


def box_inertia(m: float, size):
    """Solid box about its COM, edges along the axes."""
    a, b, c = size
    return {"ixx": m * (b * b + c * c) / 12.0, "iyy": m * (a * a + c * c) / 12.0,
            "izz": m * (a * a + b * b) / 12.0, "ixy": 0.0, "ixz": 0.0, "iyz": 0.0}


def puma_gantry(ref, akb_link4_sign: str) -> str:
    gx, gy = GANTRY["x"], GANTRY["y"]
    doc = Doc("puma560_gantry", drake_ns=True)
    common_header(doc, "PUMA 560 (AKB parameters) on a 2-axis gantry: a macro/mini rig (notes section 7.3).", [
        "Gantry: ours (a heavy macro-manipulator, the notes give no numbers).",
        "PUMA 560: exactly the links, joints, limits, effort limits and rotor inertias of",
        "  puma560_akb.urdf (same generator code, see that file's header for every source and choice).",
    ])
    doc.head("")
    doc.head("Structure (8 dof, q = (q_M, q_m), the macro first): the macro-manipulator is the gantry,")
    doc.head("n_M = 2 prismatic joints; the mini-manipulator is the PUMA, n_m = 6 (its first joint j1 is")
    doc.head("joint index 2 of q: the split between macro and mini is at index 2).")
    doc.head("  base_link (world, fixed)")
    doc.head(f"   gantry_x: PRISMATIC along x0, travel [{num(gx['travel'][0])}, {num(gx['travel'][1])}] m, "
             f"effort {num(gx['effort'])} N -> carriage_x")
    doc.head(f"     ({num(gx['mass'])} kg bridge, solid box {vec(gx['box'])} m, COM {vec(gx['com'])})")
    doc.head(f"     gantry_y: PRISMATIC along y, travel [{num(gy['travel'][0])}, {num(gy['travel'][1])}] m, "
             f"effort {num(gy['effort'])} N -> carriage_y")
    doc.head(f"       ({num(gy['mass'])} kg carriage with the pedestal, solid box {vec(gy['box'])} m, COM {vec(gy['com'])})")
    doc.head(f"       puma_mount: FIXED, xyz (0, 0, {num(GANTRY['mount_z'])}) -> puma_base_link (= the AKB file's")
    doc.head("         base_link, Craig frame 0 at the height of the joint-2 axis; 0.67183 m = the 26.45 in")
    doc.head("         pedestal, RTB Puma560.py d1)")
    doc.head("         j1 .. j6 -> link1 .. link6, flange: the PUMA of puma560_akb.urdf")
    doc.head("Moving mass: gantry_x carries 200 + 100 + 23.45 (PUMA links) = 323.45 kg, gantry_y 123.45 kg;")
    doc.head("with the effort limits the gantry accelerates at most ~3.1 m/s^2 along x and ~4.9 m/s^2 along y")
    doc.head("(PUMA at rest): the slow macro of a macro/mini system. No rotor inertia and no friction on the")
    doc.head("gantry drives (no transmission, no dynamics tag); velocity limits are informational.")
    doc.head("Gravity: 9.81 m/s^2 along -z0; the gantry joints are horizontal, so g(q) has no gantry part.")
    doc.head("At q = 0 the PUMA stands at the origin of x-y; its Craig frame 0 is 0.67183 m above the carriage.")
    doc.head("Frames (links): base_link, carriage_x, carriage_y, puma_base_link, link1 .. link6, flange.")
    doc.head("Joints: gantry_x, gantry_y (prismatic), j1 .. j6 (revolute, axis z).")
    doc.blank()
    doc.link("base_link", note="world, fixed. No inertial.")
    doc.blank()
    doc.joint("gantry_x", "prismatic", "base_link", "carriage_x", [0, 0, 0], [0, 0, 0], axis=[1, 0, 0],
              limit=pris_limit(gx["travel"][0], gx["travel"][1], gx["effort"], gx["velocity"]),
              note="macro 1: the bridge, along x0")
    doc.link("carriage_x", inertial=(gx["mass"], list(gx["com"]), [0, 0, 0], box_inertia(gx["mass"], gx["box"])),
             note=f"bridge: {num(gx['mass'])} kg solid box {vec(gx['box'])}")
    doc.blank()
    doc.joint("gantry_y", "prismatic", "carriage_x", "carriage_y", [0, 0, 0], [0, 0, 0], axis=[0, 1, 0],
              limit=pris_limit(gy["travel"][0], gy["travel"][1], gy["effort"], gy["velocity"]),
              note="macro 2: the carriage, along y")
    doc.link("carriage_y", inertial=(gy["mass"], list(gy["com"]), [0, 0, 0], box_inertia(gy["mass"], gy["box"])),
             note=f"carriage and pedestal: {num(gy['mass'])} kg solid box {vec(gy['box'])}")
    doc.blank()
    doc.joint("puma_mount", "fixed", "carriage_y", "puma_base_link", [0, 0, GANTRY["mount_z"]], [0, 0, 0],
              note="the PUMA's base on top of the pedestal")
    doc.link("puma_base_link", note="= base_link of puma560_akb.urdf (Craig frame 0). No inertial.")
    puma_akb_chain(doc, ref, akb_link4_sign, "puma_base_link")
    return doc.render()



# ---------------------------------------------------------------------------------------------
# Franka Panda (redundant_7dof.json)
# ---------------------------------------------------------------------------------------------


def panda(ref, with_hand: bool) -> str:
    R = ref["r7"]
    fp = R["franka_panda"]
    src = R["sources"]
    kin = fp["kinematics_modified_dh_craig"]
    gaz = fp["inertial_sets"]["gaz2019"]["links"]
    lim = fp["joint_limits"]
    name = "panda" if with_hand else "panda_nohand"
    doc = Doc(name)
    common_header(doc, "Franka Emika Panda (FER), 7-dof, " + ("arm + Franka hand (hand and fingers as fixed bodies)."
                                                             if with_hand else "arm only (no hand mass)."), [
        "redundant_7dof.json franka_panda (every number below):",
        "  kinematics_modified_dh_craig (FER kinematics.yaml = ERD panda.urdf joint origins),",
        "  inertial_sets.gaz2019 = " + fp["inertial_sets"]["gaz2019"]["src"] + ",",
        "    i.e. Gaz, Cognetti, Oliva, Robuffo Giordano, De Luca, RA-L 2019 (identified, not official);",
        "  joint_limits (FER joint_limits.yaml; identical in FRANKA_ROS and ERD).",
        "  FRANKA_ROS = " + src["FRANKA_ROS"],
        "  ERD = " + src["ERD"],
    ])
    doc.head("")
    doc.head("Convention: modified DH (Craig), the URDF link frames ARE the Craig frames. Joint i origin =")
    doc.head("Rx(alpha_(i-1)) Tx(a_(i-1)) Tz(d_i): xyz = (a_(i-1), -d_i sin alpha_(i-1), d_i cos alpha_(i-1)),")
    doc.head("rpy = (alpha_(i-1), 0, 0), axis z. Gaz COM and inertia (about the COM, link axes) unchanged.")
    doc.head("a = " + str(kin["a"]) + ", d = " + str(kin["d"]) + ",")
    doc.head("alpha = (0, -pi/2, pi/2, pi/2, -pi/2, pi/2, pi/2).")
    if with_hand:
        doc.head("Hand: the json's gaz2019 set includes the Franka hand (0.73 kg) and two fingers (0.015 kg each),")
        doc.head("as in ERD panda.urdf, the model whose SRDF 'default' pose the json names first. The hand is")
        doc.head("fixed to the flange with rpy (0, 0, -pi/4); the fingers (prismatic 0 .. 0.04 m in ERD) are")
        doc.head("FIXED here at q_finger = 0 (closed), at z = 0.0584 in the hand frame, so the model keeps 7 dof;")
        doc.head("the loader must merge these fixed bodies into link 7. (ERD 'default' has fingers at 0.001 m,")
        doc.head("menagerie 'home' at 0.04 m: the difference in M is below 5e-5 kg m^2.) panda_nohand.urdf is the")
        doc.head("same arm without hand and fingers.")
    else:
        doc.head("No hand: links 0 .. 7 only (gaz2019 without the hand/finger entries). panda.urdf is the same")
        doc.head("arm with the hand and fingers as fixed bodies. The massless frames flange and hand_tcp are")
        doc.head("kept so both files share frame names (hand_tcp = where the Franka hand's TCP would be).")
    doc.head("Frames: 'flange' = fixed, d = 0.107 along z7 (ERD panda_link8); 'hand_tcp' = flange rotated by")
    doc.head("rpy (0, 0, -pi/4) then +0.1034 along its z (ERD panda_hand_tcp).")
    doc.head("Limits: position/velocity/effort from the json table (FER). NB q = 0 violates j4 <= -0.0698.")
    doc.head("Named poses (json named_poses): erd_srdf_default = (0, -0.785398, 0, -2.35619, 0, 1.5707, 0.785398)")
    doc.head("(flange at (0.3069, 0, 0.5903) m per redundant_7dof.md); menagerie_home = (0, 0, 0, -1.57079, 0,")
    doc.head("1.57079, -0.7853); rtb_qr = (0, -0.3, 0, -2.2, 0, 2.0, pi/4); rtb_qz = 0 (outside the j4 limit).")
    doc.head("No rotor inertia / friction: the json has none identified (menagerie's armature 0.1 and FER")
    doc.head("dynamics.yaml are simulation settings), so no transmissions. Gravity: -z0, 9.81.")
    frames = "panda_link0 .. panda_link7, flange"
    if with_hand:
        frames += ", panda_hand, panda_leftfinger, panda_rightfinger, hand_tcp"
    else:
        frames += ", hand_tcp"
    doc.head("Frames (links): " + frames + ". Joints: panda_joint1 .. panda_joint7.")

    def gaz_inertial(entry):
        I = {k: entry[k] for k in ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")}
        return (entry["m"], entry["com"], [0, 0, 0], I)

    doc.blank()
    doc.link("panda_link0", inertial=gaz_inertial(gaz[0]),
             note="link 0 = fixed base (its inertial does not enter a fixed-base model)")
    prev = "panda_link0"
    for i in range(7):
        n = i + 1
        xyz, rpy = modified_dh_origin(kin["alpha"][i], kin["a"][i], kin["d"][i])
        L = lim[i]
        doc.blank()
        doc.joint(f"panda_joint{n}", "revolute", prev, f"panda_link{n}", xyz, rpy, axis=[0, 0, 1],
                  limit=rev_limit(L["lower"], L["upper"], L["effort"], L["velocity"], angle_fmt=False),
                  note=f"row {n}: a_prev {num(kin['a'][i])}, d {num(kin['d'][i])}, alpha_prev {ang(kin['alpha'][i])}")
        assert gaz[n]["link"] == n
        doc.link(f"panda_link{n}", inertial=gaz_inertial(gaz[n]), note=f"link {n}: Gaz et al. 2019")
        prev = f"panda_link{n}"
    doc.blank()
    doc.joint("flange_joint", "fixed", "panda_link7", "flange", [0, 0, kin["flange_d"]], [0, 0, 0],
              note="flange: d = 0.107 along z7 (ERD panda_joint8 / panda_link8)")
    doc.link("flange")
    if with_hand:
        hand = [g for g in gaz if g["link"] == "hand"][0]
        finger = [g for g in gaz if g["link"] == "finger (each)"][0]
        doc.blank()
        doc.joint("panda_hand_joint", "fixed", "flange", "panda_hand", [0, 0, 0], [0, 0, -PI / 4],
                  note="hand: rpy (0, 0, -pi/4) at the flange (ERD panda_hand_joint)")
        doc.link("panda_hand", inertial=gaz_inertial(hand), note="Franka hand, Gaz set (json gaz2019 'hand')")
        for side in ("left", "right"):
            doc.blank()
            doc.joint(f"panda_{side}finger_joint", "fixed", "panda_hand", f"panda_{side}finger",
                      [0, 0, 0.0584], [0, 0, 0],
                      note=(f"{side} finger: ERD prismatic finger joint FIXED at 0 (closed); origin z 0.0584 "
                            "in the hand frame"))
            doc.link(f"panda_{side}finger", inertial=gaz_inertial(finger), note="finger (each), json gaz2019")
        parent_tcp = "panda_hand"
        tcp_xyz, tcp_rpy = [0, 0, 0.1034], [0, 0, 0]
    else:
        parent_tcp = "flange"
        tcp_xyz, tcp_rpy = [0, 0, 0.1034], [0, 0, -PI / 4]
    doc.blank()
    doc.joint("hand_tcp_joint", "fixed", parent_tcp, "hand_tcp", tcp_xyz, tcp_rpy,
              note="hand_tcp: flange, rpy (0, 0, -pi/4), then +0.1034 along z (ERD panda_hand_tcp)")
    doc.link("hand_tcp")
    return doc.render()


# ---------------------------------------------------------------------------------------------
# UR5
# ---------------------------------------------------------------------------------------------

UR5_DH = {  # standard DH, Universal Robots' published table (also ur_description, RTB mdl_ur5.m)
    "d": [0.089159, 0.0, 0.0, 0.10915, 0.09465, 0.0823],
    "a": [0.0, -0.425, -0.39225, 0.0, 0.0, 0.0],
    "alpha": [HALF_PI, 0.0, 0.0, HALF_PI, -HALF_PI, 0.0],
}
UR5_MASS = [3.7, 8.393, 2.275, 1.219, 1.219, 0.1879]  # ur_description physical_parameters.yaml
UR5_COM = [  # Universal Robots' published COMs, in standard-DH link frame i
    [0.0, -0.02561, 0.00193],
    [0.2125, 0.0, 0.11336],
    [0.15, 0.0, 0.0265],
    [0.0, -0.0018, 0.01634],
    [0.0, 0.0018, 0.01634],
    [0.0, 0.0, -0.001159],
]
# solid-cylinder approximations: (radius, length, axis in DH frame i); dims from ur_description
# config/ur5/physical_parameters.yaml 'links' (effective values: YAML keeps the LAST of its
# duplicated wrist_1/2/3 keys), axes our choice.
UR5_CYL = [
    (0.075, 0.178, "z"),
    (0.06, 0.425, "x"),
    (0.06, 0.39225, "x"),
    (0.06, 0.095, "z"),
    (0.06, 0.085, "z"),
    (0.0375, 0.0305, "z"),
]
UR5_NAMES = ["shoulder", "upper_arm", "forearm", "wrist_1", "wrist_2", "wrist_3"]
UR5_JOINTS = ["shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint", "wrist_2_joint", "wrist_3_joint"]
UR5_EFFORT = [150.0, 150.0, 150.0, 28.0, 28.0, 28.0]
UR5_VEL = [3.15, 3.15, 3.15, 3.2, 3.2, 3.2]


def ur5(ref) -> str:
    doc = Doc("ur5")
    common_header(doc, "Universal Robots UR5 (CB-series), 6-dof, standard DH frames.", [
        "Kinematics: UR's published standard-DH table (d1 0.089159, a2 -0.425, a3 -0.39225, d4 0.10915,",
        "  d5 0.09465, d6 0.0823, alpha (pi/2, 0, 0, pi/2, -pi/2, 0)); same numbers in ros-industrial",
        "  universal_robot ur_description config/ur5/physical_parameters.yaml and RTB mdl_ur5.m.",
        "Masses (3.7, 8.393, 2.275, 1.219, 1.219, 0.1879) kg: ur_description physical_parameters.yaml",
        "  (UR's own table lists 2.33 kg for the forearm; RTB mdl_ur5.m also has 2.33).",
        "COMs: UR's published table 'parameters for calculations of kinematics and dynamics' (in",
        "  standard-DH frame i), as transcribed in RTB mdl_ur5.m, EXCEPT link 5: y = +0.0018 as in UR's",
        "  table (RTB mdl_ur5.m repeats row 4's -0.0018).",
        "Inertias: NOT published by UR for the CB-series UR5. Solid-cylinder approximation (ours), using",
        "  the radius/length pairs of ur_description physical_parameters.yaml 'links' (effective values,",
        "  the YAML repeats the wrist keys and the last copy wins), about the published COM. ur_description's",
        "  own URDF inertials are cylinders placed at other points (not UR's COMs), and older versions",
        "  have a 0.6 m (not 0.06 m) wrist radius typo, so they were not copied.",
        "Limits: +-2 pi, effort (150, 150, 150, 28, 28, 28) N m, velocity (3.15 x3, 3.2 x3) rad/s",
        "  (ur_description).",
    ])
    doc.head("")
    doc.head("Convention: standard DH T_(i-1)i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i), theta offsets 0.")
    doc.head("Joint i (axis z of its parent) has origin Tz(d_(i-1)) Tx(a_(i-1)) Rx(alpha_(i-1)) of the previous")
    doc.head("row (identity for joint 1: base_link = DH frame 0 on the base mounting plane, joint-1 axis z).")
    doc.head("A COM r_i given in DH frame i is written as c = Tz(d_i) Tx(a_i) Rx(alpha_i) r_i, and the inertia")
    doc.head("(in DH frame i axes) gets inertial rpy = (alpha_i, 0, 0). Fixed frame 'flange' = DH frame 6")
    doc.head("(Tz(d6) from wrist_3_link; z out of the tool flange; this is UR's tool frame with zero TCP")
    doc.head("offset), and 'tool0' = identical child of flange (ROS-Industrial name). NB ROS-I's own 'flange'")
    doc.head("has x out of the flange and ROS-I's base_link is DH frame 0 turned by pi about z; here")
    doc.head("base_link IS DH frame 0 (the UR controller's base frame).")
    doc.head("Cylinder axes (ours): links 1, 4, 5, 6 along z_i (each housing the next joint's drive, whose")
    doc.head("axis is z_i), links 2, 3 (arm tubes) along x_i. Base: 4.0 kg cylinder r 0.06 L 0.05")
    doc.head("(ur_description), irrelevant for a fixed base.")
    doc.head("Check value: at q = 0 the flange origin is at (a2 + a3, -(d4 + d6), d1 - d5) =")
    doc.head("(-0.81725, -0.19145, -0.005491) m.")
    doc.head("Named poses (RTB mdl_ur5.m): qz = 0; qr = (pi, 0, 0, 0, pi/2, 0). Gravity: -z0, 9.81.")
    doc.head("Frames (links): base_link, shoulder_link, upper_arm_link, forearm_link, wrist_1_link,")
    doc.head("wrist_2_link, wrist_3_link, flange, tool0. Joints: " + ", ".join(UR5_JOINTS) + ".")
    doc.blank()
    doc.link("base_link", inertial=(4.0, [0, 0, 0], [0, 0, 0], cylinder_inertia(4.0, 0.06, 0.05, "z")),
             note="DH frame 0; 4.0 kg base (ur_description, 'might be incorrect'); fixed, so unused")
    prev = "base_link"
    tail_xyz, tail_rpy = [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]
    for i in range(6):
        d, a, alpha = UR5_DH["d"][i], UR5_DH["a"][i], UR5_DH["alpha"][i]
        child = UR5_NAMES[i] + "_link"
        doc.blank()
        doc.joint(UR5_JOINTS[i], "revolute", prev, child, tail_xyz, tail_rpy, axis=[0, 0, 1],
                  limit=rev_limit(-2 * PI, 2 * PI, UR5_EFFORT[i], UR5_VEL[i]),
                  note=f"joint {i + 1}: origin = " + ("identity" if i == 0 else
                                                      f"Tz(d{i}) Tx(a{i}) Rx(alpha{i}) of DH row {i}"))
        c = standard_dh_com(d, a, alpha, UR5_COM[i])
        rad, length, axis = UR5_CYL[i]
        doc.link(child, inertial=(UR5_MASS[i], c, [alpha, 0, 0], cylinder_inertia(UR5_MASS[i], rad, length, axis)),
                 note=(f"link {i + 1}: m {num(UR5_MASS[i])}; r (DH frame {i + 1}) {vec(UR5_COM[i])} -> "
                       f"c = Tz({num(d)}) Tx({num(a)}) Rx({ang(alpha)}) r; cylinder r {num(rad)} L {num(length)} "
                       f"along {axis}_{i + 1}, inertial rpy = (alpha_{i + 1}, 0, 0)"))
        prev = child
        tail_xyz, tail_rpy = standard_dh_tail(d, a, alpha)
    doc.blank()
    doc.joint("flange_joint", "fixed", "wrist_3_link", "flange", tail_xyz, tail_rpy,
              note="flange = DH frame 6: Tz(d6) Tx(a6) Rx(alpha6)")
    doc.link("flange")
    doc.joint("tool0_joint", "fixed", "flange", "tool0", [0, 0, 0], [0, 0, 0], note="tool0 = flange (zero TCP)")
    doc.link("tool0")
    return doc.render()


# ---------------------------------------------------------------------------------------------
# branching test file
# ---------------------------------------------------------------------------------------------


def branching_test(ref) -> str:
    doc = Doc("branching_test")
    common_header(doc, "branching_test: a small real-world-style URDF to exercise the loader (not a real robot).", [
        "All numbers are invented for the test (ours).",
    ])
    doc.head("")
    doc.head("Structure (5 dof; joint order in the file = depth-first order = parents before children):")
    doc.head("  world (fixed base, no inertial)")
    doc.head("   torso_joint: CONTINUOUS about z, origin xyz (0, 0, 0.5) -> torso")
    doc.head("     head_joint: FIXED -> head (2.0 kg, must be merged into torso)")
    doc.head("     l_shoulder_joint: revolute, axis (0, 0.6, 0.8) NOT axis aligned, origin with xyz and rpy")
    doc.head("       -> l_upper_arm (NO <inertial>: massless link)")
    doc.head("       l_elbow_joint: revolute, axis (0, 1, 0) -> l_forearm")
    doc.head("         l_tool_joint: FIXED, massless frame -> l_tool")
    doc.head("     r_shoulder_joint: revolute, axis (1, 0, 0), origin rpy (pi/2, 0, 0) -> r_upper_arm")
    doc.head("       r_elbow_joint: PRISMATIC along (0, 0, -1) -> r_forearm")
    doc.head("         r_gripper_joint: FIXED -> r_gripper (0.3 kg with rotated inertial, to be merged)")
    doc.head("Also: <visual> with package:// and file-less box geometry, <collision>, a robot-level")
    doc.head("<material>, <dynamics>, <safety_controller>, a <limit> with only effort/velocity on the")
    doc.head("continuous joint, inertials with rpy and products of inertia, one ROS <transmission>")
    doc.head("without drake tags (hardwareInterface inside the joint and the actuator, mechanicalReduction")
    doc.head("50): the reflected rotor inertia of that joint must be 0 (no drake:rotor_inertia), and a")
    doc.head("<gazebo> extension element that must be ignored.")
    doc.head("Frames (links): world, torso, head, l_upper_arm, l_forearm, l_tool, r_upper_arm, r_forearm,")
    doc.head("r_gripper. Joints (q order): torso_joint, l_shoulder_joint, l_elbow_joint, r_shoulder_joint,")
    doc.head("r_elbow_joint. Total moving mass = 10 + 2 + 0 + 1.5 + 1.2 + 0.8 + 0.3 = 15.8 kg.")
    doc.blank()
    doc.add('<material name="grey">')
    doc.add('<color rgba="0.6 0.6 0.6 1.0"/>', 2)
    doc.add("</material>")
    doc.blank()
    doc.link("world", note="fixed base, no inertial")
    doc.blank()
    doc.joint("torso_joint", "continuous", "world", "torso", [0, 0, 0.5], [0, 0, 0], axis=[0, 0, 1],
              limit=[("effort", "200"), ("velocity", "2")], dynamics=(0.5, 0.1),
              note="continuous joint: no position limits")
    doc.link("torso",
             inertial=(10.0, [0.01, 0.0, 0.2], [0, 0, 0],
                       {"ixx": 0.4, "iyy": 0.35, "izz": 0.12, "ixy": 0.002, "ixz": -0.01, "iyz": 0.0}),
             extra=[
                 "<visual>",
                 '  <origin xyz="0 0 0.2" rpy="0 0 0"/>',
                 "  <geometry>",
                 '    <mesh filename="package://osc_test_description/meshes/torso.dae" scale="1 1 1"/>',
                 "  </geometry>",
                 '  <material name="grey"/>',
                 "</visual>",
                 "<collision>",
                 '  <origin xyz="0 0 0.2" rpy="0 0 0"/>',
                 "  <geometry>",
                 '    <box size="0.3 0.4 0.5"/>',
                 "  </geometry>",
                 "</collision>",
             ])
    doc.blank()
    doc.joint("head_joint", "fixed", "torso", "head", [0, 0, 0.55], [0, 0, 0.3],
              note="fixed child that carries mass: merge into torso")
    doc.link("head",
             inertial=(2.0, [0.02, 0.0, 0.08], [0.1, 0.0, 0.0],
                       {"ixx": 0.012, "iyy": 0.011, "izz": 0.009, "ixy": 0.0, "ixz": 0.0, "iyz": 0.0}))
    doc.blank()
    doc.joint("l_shoulder_joint", "revolute", "torso", "l_upper_arm", [0.05, 0.22, 0.4], [0.2, -0.1, 0.3],
              axis=[0, 0.6, 0.8], limit=rev_limit(-2.0, 2.0, 80.0, 3.0, angle_fmt=False),
              note="non-axis-aligned axis (0, 0.6, 0.8) in the joint frame; origin with xyz and rpy",
              extra=['<safety_controller soft_lower_limit="-1.9" soft_upper_limit="1.9" k_position="100" k_velocity="40"/>'])
    doc.link("l_upper_arm", note="massless link (no <inertial>): its joint still moves l_forearm",
             extra=["<visual>", "  <geometry>", '    <cylinder radius="0.04" length="0.3"/>', "  </geometry>", "</visual>"])
    doc.blank()
    doc.joint("l_elbow_joint", "revolute", "l_upper_arm", "l_forearm", [0, 0, -0.3], [0, 0, 0], axis=[0, 1, 0],
              limit=rev_limit(-2.5, 0.1, 40.0, 3.0, angle_fmt=False), dynamics=(0.2, 0.05))
    doc.link("l_forearm",
             inertial=(1.2, [0.0, 0.0, -0.12], [0, 0, 0],
                       {"ixx": 0.006, "iyy": 0.0062, "izz": 0.0011, "ixy": 0.0, "ixz": 0.0003, "iyz": 0.0}))
    doc.blank()
    doc.joint("l_tool_joint", "fixed", "l_forearm", "l_tool", [0, 0, -0.25], [PI, 0, 0],
              note="massless fixed frame (an operational point)")
    doc.link("l_tool")
    doc.blank()
    doc.joint("r_shoulder_joint", "revolute", "torso", "r_upper_arm", [0.05, -0.22, 0.4], [PI / 2, 0, 0],
              axis=[1, 0, 0], limit=rev_limit(-1.5, 1.5, 80.0, 3.0, angle_fmt=False))
    doc.link("r_upper_arm",
             inertial=(1.5, [0.0, 0.15, 0.0], [0, 0, 0],
                       {"ixx": 0.012, "iyy": 0.0015, "izz": 0.012, "ixy": 0.0, "ixz": 0.0, "iyz": 0.0}))
    doc.blank()
    doc.joint("r_elbow_joint", "prismatic", "r_upper_arm", "r_forearm", [0, 0.3, 0], [-PI / 2, 0, 0], axis=[0, 0, -1],
              limit=pris_limit(0.0, 0.2, 100.0, 0.5), note="prismatic joint along -z of its frame")
    doc.link("r_forearm",
             inertial=(0.8, [0.0, 0.0, -0.1], [0, 0.2, 0],
                       {"ixx": 0.003, "iyy": 0.003, "izz": 0.0005, "ixy": 0.0001, "ixz": 0.0, "iyz": 0.0}))
    doc.blank()
    doc.joint("r_gripper_joint", "fixed", "r_forearm", "r_gripper", [0, 0, -0.22], [0, 0, PI / 4],
              note="fixed child with mass: merge into r_forearm")
    doc.link("r_gripper",
             inertial=(0.3, [0.0, 0.01, -0.04], [0.3, 0.0, -0.2],
                       {"ixx": 0.0004, "iyy": 0.0003, "izz": 0.0002, "ixy": 0.0, "ixz": 0.0, "iyz": 0.00001}))
    doc.blank()
    doc.comment("plain ROS transmission, no drake tags: no rotor inertia for l_elbow_joint")
    doc.add('<transmission name="l_elbow_trans">')
    doc.add("<type>transmission_interface/SimpleTransmission</type>", 2)
    doc.add('<joint name="l_elbow_joint">', 2)
    doc.add("<hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>", 3)
    doc.add("</joint>", 2)
    doc.add('<actuator name="l_elbow_motor">', 2)
    doc.add("<hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>", 3)
    doc.add("<mechanicalReduction>50</mechanicalReduction>", 3)
    doc.add("</actuator>", 2)
    doc.add("</transmission>")
    doc.blank()
    doc.add("<gazebo>")
    doc.add('<plugin name="ros_control" filename="libgazebo_ros_control.so"/>', 2)
    doc.add("</gazebo>")
    return doc.render()


# ---------------------------------------------------------------------------------------------


def load_refs(ref_dir: str) -> dict:
    with open(os.path.join(ref_dir, "puma560.json"), encoding="utf-8") as f:
        puma = json.load(f)
    with open(os.path.join(ref_dir, "redundant_7dof.json"), encoding="utf-8") as f:
        r7 = json.load(f)
    return {"puma": puma, "r7": r7}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--ref", help="directory with puma560.json and redundant_7dof.json")
    ap.add_argument("--out", default=HERE, help="output directory (default: this folder)")
    ap.add_argument("--akb-link4-com", choices=["-", "+"],
                    default=os.environ.get("OSC_AKB_LINK4_COM", "-"),
                    help="side of the AKB link-4 COM on z4 (default '-': as transcribed)")
    args = ap.parse_args(argv)
    ref_dir = args.ref or os.environ.get("OSC_REFERENCE_DIR") or DEFAULT_REF
    if not os.path.isfile(os.path.join(ref_dir, "puma560.json")):
        print(f"generate.py: no puma560.json in {ref_dir} (use --ref or OSC_REFERENCE_DIR)", file=sys.stderr)
        return 2
    ref = load_refs(ref_dir)
    outputs = {
        "puma560_akb.urdf": puma_akb(ref, args.akb_link4_com),
        "puma560_corke.urdf": puma_corke(ref),
        "planar_3r.urdf": planar_3r(ref),
        "rp_manipulator.urdf": rp_manipulator(ref),
        "macro_mini.urdf": macro_mini(ref),
        "puma560_gantry.urdf": puma_gantry(ref, args.akb_link4_com),
        "panda.urdf": panda(ref, with_hand=True),
        "panda_nohand.urdf": panda(ref, with_hand=False),
        "ur5.urdf": ur5(ref),
        "branching_test.urdf": branching_test(ref),
    }
    os.makedirs(args.out, exist_ok=True)
    for name, text in outputs.items():
        path = os.path.join(args.out, name)
        with open(path, "w", encoding="utf-8", newline="\n") as f:
            f.write(text)
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
