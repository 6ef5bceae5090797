#!/usr/bin/env python3
"""Writes data/models/full.json and data/models/trivial.json.

    python3 data/models/generate.py            # from anywhere; writes next to this file

Python standard library only. Every number of the two anatomical models is set here, once,
with a comment that says where it comes from; data/models/README.md explains the anatomy and
the modelling choices. Tags used in the comments:

    [D]    DESIGN.md (the contract: skeleton, structure names, identification ranges)
    [R§n]  the reference notes on the 2017 simulator (dogadov2017-model.md), section n,
           converted to our frame (see "Frames" below)
    [A]    our anatomical or modelling reasoning (the README says why)

Frames (crates/model/src/lib.rs): the global frame is the metacarpal's, origin at the MCP
centre, +x distal, +y dorsal, +z ulnar (right hand). Each phalanx's local frame has its
origin at its proximal joint centre with the bone along +x; flexion turns the distal bones
about -z, toward -y. The 2017 simulator's frame has its origin at the metacarpal base, z
distal, y dorsal, x ulnar [R§1.2], so
    ours = (their z - 64.6, their y, their x).

Node positions are given in the local frame of the bone they lie on (or over), so one file
serves every posture; the assembler drapes the strings between the named nodes at the
requested posture. Junctions (where fibres, ligaments and bands meet) are free nodes.
"""

import json
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))

# --------------------------------------------------------------------------------------
# Skeleton numbers used to place nodes [D "The skeleton"]. main() checks them against
# data/skeleton/middle_finger.json.
# --------------------------------------------------------------------------------------
MC_LEN, MC_R, MCP_R = 64.6, 4.5, 5.0  # metacarpal: length, shaft radius, MCP head radius
P1_LEN, P1_R, PIP_R = 44.6, 4.0, 5.4  # proximal phalanx (P1), PIP head
P2_LEN, P2_R, DIP_R = 26.3, 3.0, 4.0  # middle phalanx (P2), DIP head
P3_LEN, P3_R = 17.4, 2.5  # distal phalanx (P3)
PULLEY_B_R = 2.0  # pulley b, the condyles of the P1 head (its radius is identified) [D]

# Named free nodes start this far outside the surface they lie on (mm): the assembler
# pushes only the interior nodes of a string out of the bones, not the named ones.
CLEAR = 0.05

# The sides of the finger: ulnar nodes at z > 0, radial nodes at z < 0 [lib.rs frames].
SIDES = {"u": +1.0, "r": -1.0}
SIDE_NAME = {"u": "ulnar", "r": "radial"}


def ring(x, angle_deg, radius, side=1.0):
    """A point at axial position x on a circle of `radius` about a bone's x axis, at
    `angle_deg` from dorsal (+y) toward the side's lateral direction (+z ulnar for side
    +1, -z radial for side -1): 0 = dorsal midline, 90 = mid-lateral, 180 = palmar midline.
    This is the 2017 model's alpha, "from dorsal toward +x (ulnar)" [R§2]."""
    a = math.radians(angle_deg)
    return [x, radius * math.cos(a), side * radius * math.sin(a)]


def on_sphere(center_x, x, radius):
    """The dorsal-midline point at axial position x of a sphere of `radius` centred at
    (center_x, 0, 0)."""
    return [x, math.sqrt(radius**2 - (x - center_x) ** 2), 0.0]


def r4(p):
    return [round(v, 4) for v in p]


def toward(p, q, dist):
    """The point `dist` mm from p toward q."""
    d = [b - a for a, b in zip(p, q)]
    n = math.sqrt(sum(v * v for v in d))
    return [a + v * dist / n for a, v in zip(p, d)]


def p1_to_global(local, mcp_deg):
    """A P1-frame point in the global frame at MCP flexion `mcp_deg` (no ab/adduction)."""
    t = math.radians(mcp_deg)
    x, y, z = local
    return [x * math.cos(t) + y * math.sin(t), -x * math.sin(t) + y * math.cos(t), z]


# --------------------------------------------------------------------------------------
# Materials: (E in MPa, A in mm^2); an element's stiffness is E A / L. The 2017 set is
# [R§5]; DESIGN.md's identification starts from E 65-157 MPa and A 0.3-1.8 mm^2 for bands
# and 0.01 mm^2 per fibre [D "Experiments"]. Every band value is inside those ranges.
# --------------------------------------------------------------------------------------
MAT = {
    # [R§5] xml 8, 12, 14: EDC tendon, F-J and the medial band: E 114.03, A 1.5
    "edc": (114.03, 1.5),
    # [R§5] xml 2, 4, 13: lateral bands and the interosseous continuation: E 157.02, A 1.1
    "lateral_band": (157.02, 1.1),
    # [R§5] xml 1: terminal tendon: E 96.97, A 0.9
    "terminal": (96.97, 0.9),
    # [R§5] xml 6: medial tendon: E 125.31, A 1.1
    "medial_tendon": (125.31, 1.1),
    # [R§5] xml 10, 11: hood: E 64.87, A 1.1; E rounded to 65, the bottom of DESIGN's range
    "hood": (65.0, 1.1),
    # [R§5] xml 9, 15, 16, 17: ligaments and thin tendons: E 150, A 0.3
    "ligament": (150.0, 0.3),
    # [D] 0.01 mm^2 per fibre; E 150 as the 2017 thin structures [R§5]
    "fibre": (150.0, 0.01),
    # [A] flexor tendons (absent from the 2017 model [R§0]). In series with their muscle only,
    # so their stiffness changes no force; 150 MPa and 4 mm^2 (a flexor tendon is 3-5 mm wide
    # and 1-2 mm thick), 400 N/mm per 1.5 mm element, below the contact stiffness.
    "flexor": (150.0, 4.0),
}

KAPPA = 1000.0  # contact penalty stiffness (N/mm), as the demo model and DESIGN's example [D]
# One node per mm, as the 2017 model [R§8.1]; fibres and flexors coarser, to keep the
# full model near 550 free nodes.
ELEMENT_LENGTH = 1.0
FIBRE_ELEMENT_LENGTH = 2.5
FLEXOR_ELEMENT_LENGTH = 1.5
# Finer elements where a string wraps a small pulley as a joint turns [A]: the interosseous
# and lumbrical tendons over pulleys a and f (radius 3 mm) and the lateral bands over pulley b
# (radius 2 mm) at the PIP. A node of a wrapped string is pushed along the pulley's normal,
# not along the bisector of its two elements; where the string meets and leaves the pulley
# that changes its tension by about T h^2 / (4 r^2) (h the element length, r the radius:
# 6 % for 1 mm elements on pulley b), and by a different amount as the string slides on, so
# that the tension, and with it the stretch of the bands, ripples as the joints turn. With 1
# mm elements that ripple made the tendon-excursion moment arms of the intrinsics differ from
# the torque ones by up to 15 % in the trivial model (crates/model/tests/physics/
# virtual_work.rs allows 5 %); with these, by less than 4 %. (The full model's node count
# grows from 543 to 819, data/models/README.md.)
INTRINSIC_ELEMENT_LENGTH = 0.5
BAND_ELEMENT_LENGTH = 0.4
# Pre-strains are measured on the drape at the study's extension posture (MCP, PIP, DIP) =
# (10, 10, 10) deg [D "Experiments"], where the 2017 drivers built the network [R§10].
# Every string has the same pre-strain, -0.1 %: its rest length is 0.1 % longer than its
# drape in extension [A]. That is well inside the rest-length uncertainty of the study
# (its Monte Carlo varies band lengths by +-1.5 mm, 3 % [D "Experiments"]), and it starts
# the strings of an unloaded muscle just slack, not exactly at the tension-only kink, where
# the solver would chase 1e-6 mm stretches of every element.
REFERENCE_POSTURE = {"mcp": 10.0, "pip": 10.0, "dip": 10.0}
PRE_STRAIN = -0.001

# Obstacles each string may touch. The extensor strings need not touch the flexor pulleys
# c-e; the flexors touch the bones and pulleys c-e only.
BONES = ["metacarpal_shaft", "mcp_head", "metacarpal_base_cap", "proximal_shaft", "pip_head",
         "middle_shaft", "dip_head", "distal_shaft", "fingertip_cap"]
EXTENSOR_OBSTACLES = BONES + ["pulley_b"]
# Pulley a, the deep transverse metacarpal ligament (DTML): the interossei pass dorsal to it,
# the lumbrical palmar [A, anatomy; R§7: the 2017 lumbrical pulley at 0.9 l4, and its
# interosseous pulleys, which were switched off]. Pulley f, the superficial transverse
# metacarpal ligament, is palmar to the lumbrical: a and f make the lumbrical's canal.
INTRINSIC_OBSTACLES = BONES + ["pulley_a", "pulley_b"]
LUMBRICAL_OBSTACLES = BONES + ["pulley_a", "pulley_f", "pulley_b"]
FLEXOR_OBSTACLES = BONES + ["pulley_c", "pulley_d", "pulley_e"]
FIBRE_OBSTACLES = ["mcp_head", "proximal_shaft", "pip_head", "pulley_b"]

# --------------------------------------------------------------------------------------
# Restraints (sagittal bands, transverse retinacular ligaments, midline restraints) as
# guides. A band over a flexed joint head slides to the side, where its path is shorter,
# unless something holds it [D "lateral stability"]. But the real restraints let the band
# glide along its course, and a short string from a band node to a bone point would not:
# it is stretched by the band's gliding (the EDC glides 15 mm over the MCP between
# extension and flexion) and takes a large share of the forces (with short ligaments to the
# volar plate and the flexor sheath we measured 2 N in the sagittal bands and 10 N in the
# retinacular ligaments under 2.9 N loads; the flexed finger hung on its ligaments).
# So a restraint is one long element from the band node to a fixed node GUIDE_LENGTH mm away
# on the lateral axis (+-z) of a bone, a pair of them (one each side) for a midline node: it
# pulls the node back when the node leaves its line, with a stiffness E A / L, and since its
# length changes by only d^2 / (2 L) when the node moves a distance d in the sagittal plane,
# it hardly notices the gliding. Its rest length is the distance to the anchor from the
# farthest point of the node's expected course (in the sagittal plane), so it is slack, and
# carries nothing and drags nothing, anywhere on that course, and taut once the node is off
# its line by more than (d_max^2 - d^2) / (2 L), at most 18^2 / 8000 = 0.04 mm. (Guides
# taut all along the course would have a tension that varies with d; the pull toward the
# anchors' foot that comes with it, ~1e-5 N, dragged the strings of unloaded muscles about
# and kept them from converging.) Two kinds:
#   line guides:  the anchor abreast of the middle of the node's course along its bone;
#   axis guides:  the anchor on a joint's flexion axis, for nodes that go round that joint's
#                 head (their distance from the axis, and so the guide's length, stays the
#                 same however far they go round it); this makes a sagittal band insert
#                 where the real ones do, at the level of the joint axis.
# This is the 2017 model's "midline penalty", a spring on the lateral coordinate of chosen
# nodes [R§8.4], made of an element to a fixed node as DESIGN.md asks.
GUIDE_LENGTH = 4000.0
# Lateral stiffness E A / L of one guide (only that product matters; E is the ligaments' 150
# MPa [R§5], and A follows):
#   midline restraints and sagittal bands: 40 N/mm, twenty times the most that a band over a
#   flexed head takes away (its tension times the wrap angle over the head radius,
#   5.9 N * 1.6 / 5 mm = 1.9 N/mm), so that a band stays within 0.1 mm of the midline when
#   the hood pulls it sideways with 3-4 N (the 2017 penalty was 173 N/mm [R§8.3]);
#   transverse retinacular ligaments: 4.5 N/mm, a 10 mm ligament of the 2017 ligament
#   material (E 150 MPa, A 0.3 mm^2 [R§5]).
GUIDE_E = 150.0
MAT["midline_guide"] = (GUIDE_E, 40.0 * GUIDE_LENGTH / GUIDE_E)
MAT["ligament_guide"] = (GUIDE_E, 4.5 * GUIDE_LENGTH / GUIDE_E)
JOINT_AXIS = {  # (bone, local x of the joint centre on that bone's axis)
    "mcp": ("metacarpal", 0.0),
    "pip": ("middle", 0.0),
    "dip": ("distal", 0.0),
}

# --------------------------------------------------------------------------------------
# Muscle origins, global frame. [R§7]: at the metacarpal base (their z = 0, our x = -64.6),
# with r = 4.5 mm (the metacarpal radius):
#   UI  (2r sin 140, 4r cos 140, 0) = (5.785, -13.789, 0)   -> ours (-64.6, -13.789, +5.785)
#   EDC (0, 1.1 r, 0)               = (0, 4.95, 0)          -> ours (-64.6, 4.95, 0) (+0.05 z)
#   RI  (-5.785, -13.789, 0)                                -> ours (-64.6, -13.789, -5.785)
#   LU  (2r sin -164, 4r cos -164)  = (-2.481, -17.303, 0)  -> ours (-64.6, -17.303, -2.481)
# Their +x is ulnar like our +z: the ulnar interosseous is at +z, the lumbrical radial.
# Flexors [A] (absent from the 2017 model): their bellies are in the forearm; the origins
# are put 200 mm proximal of the metacarpal base, palmar to it as the carpal tunnel is, FDS
# superficial (more palmar) to FDP, so that they pull along the palm. (An origin at the
# metacarpal base would be too near: between extension and flexion the flexors' muscle
# ends travel some 35 mm toward their origins.)
# --------------------------------------------------------------------------------------
# The EDC origin is put 0.05 mm ulnar of the midline [A]: with a perfectly sagittal pull the
# symmetric EDC would balance on the crest of the flexed heads, anywhere within its guides'
# slack (a saddle of the energy, which the solver reports as unstable); 0.05 mm, a tilt of
# 0.05 mm / 35 mm = 0.08 deg, sets it against the radial guides, 0.04 mm off the midline.
EDC_ORIGIN_Z = 0.05
ORIGINS = {
    "EDC": [-MC_LEN, 4.95, EDC_ORIGIN_Z],
    "UI": [-MC_LEN, -13.789, +5.785],
    "RI": [-MC_LEN, -13.789, -5.785],
    "LU": [-MC_LEN, -17.303, -2.481],
    "FDS": [-MC_LEN - 200.0, -11.0, 0.0],
    "FDP": [-MC_LEN - 200.0, -9.0, 0.0],
}

# Over P1 the bands carry junctions every 4 mm from 12 to 40 mm, where the fibres of both
# layers join them [A] (the 2017 grids spread 29 fibres over 70 % of the bands [R§6]).
JUNCTION_X = [12.0, 16.0, 20.0, 24.0, 28.0, 32.0, 36.0, 40.0]
FIBRES_PER_BUNDLE = 5
EDC_JUNCTIONS = (15, 12, 9, 6, 3)  # mm proximal of the MCP centre, on the metacarpal dorsum
FIBRE_OFFSET = 3  # a fibre spans 3 junctions, 12 mm along P1
# The lumbrical joins the radial lateral band 18 mm distal of the MCP, between fibre
# junctions 2 and 3 [A: it joins the band distal of the interosseous, in the proximal half
# of P1]. It must join distal of where it leaves pulley f with the MCP at 90 deg, where it
# turns over pulley f and runs along P1 from 15 mm (pulley f's centre is 15.05 mm palmar of
# the metacarpal's axis). Joining at 12 mm, as before, it had to turn back at the junction,
# and the lumbrical alone pulled the radial band off P1 into the palm.
LU_X = 18.0
LU_JUNCTION = "lateral_band.lumbrical_r"
# Pulleys a (the deep transverse metacarpal ligament) and f (the superficial one), in the
# metacarpal frame (data/skeleton/middle_finger.json; main() checks them): the x of their
# axes, 0.9 l4, is the 2017 lumbrical pulley's [R§7]; the y of their centres and their
# radius [A]. Pulley a's top, 5 mm palmar of the metacarpal's axis, is 0.4 mm above the
# line the interossei take from their origins in the study's extension, so it holds them at
# every MCP angle; its bottom, 11 mm palmar, is where the lumbrical passes (its MCP arm in
# extension, 9 mm, is the 2017 pulley's). Pulley f's top is 1.05 mm below, the lumbrical's
# canal. A radius of 3 mm (the 2017 pulley's was 2) spans the 6 mm between the interossei and
# the lumbrical and halves the discretisation error of a wrap (INTRINSIC_ELEMENT_LENGTH).
DTML_X, DTML_Y, DTML_R = -0.1 * MC_LEN, -8.0, 3.0
STML_Y, STML_R = -15.05, 3.0


def lateral_band_angle(x):
    """Angle of the lateral band from dorsal on P1 at axial position x [A]: it leaves the
    interosseous tendon mid-lateral and palmar at the P1 base (115 deg at 8 mm) and climbs
    to dorsolateral at the P1 neck (75 deg at 40 mm)."""
    return 115.0 + (75.0 - 115.0) * (x - 8.0) / (40.0 - 8.0)


def lateral_band_pip(sg):
    """The lateral band over the PIP, in the P2 frame: on top of pulley b (radius 2 about the
    PIP axis) at the reference PIP angle, just outside the PIP head [A; R§7 PIP points]. In
    the P2 frame because the band here is 25 mm from its insertion on P3 and moves with P2,
    round the pulley."""
    rho = PULLEY_B_R + CLEAR
    z = math.sqrt((PIP_R + CLEAR) ** 2 - rho**2)
    t = math.radians(REFERENCE_POSTURE["pip"])
    # P1's dorsal direction (0, 1) seen from the P2 frame, turned t further in flexion
    return [-rho * math.sin(t), rho * math.cos(t), sg * z]


class Builder:
    def __init__(self, name, description):
        self.name = name
        self.description = description
        self.nodes = []
        self.strings = []
        self.muscles = []
        self.where = {}

    def node(self, name, body, local, fixed=False, note=""):
        assert name not in self.where, name
        self.where[name] = (body, list(local))
        n = {"name": name, "body": body, "local": r4(local)}
        if fixed:
            n["fixed"] = True
        if note:
            n["note"] = note
        self.nodes.append(n)
        return name

    def string(self, name, structure, path, mat, pre_strain=None, rest_length=None,
               fiber=None, element_length=None, obstacles=None, note=""):
        e, a = MAT[mat]
        s = {"name": name, "structure": structure}
        if fiber is not None:
            s["fiber"] = fiber
        s["path"] = list(path)
        s["youngs_modulus"] = e
        s["area"] = a
        assert (pre_strain is None) != (rest_length is None), name
        if pre_strain is not None:
            s["pre_strain"] = pre_strain
        else:
            s["rest_length"] = rest_length
        if element_length is not None:
            s["element_length"] = element_length
        s["obstacles"] = list(EXTENSOR_OBSTACLES if obstacles is None else obstacles)
        if note:
            s["note"] = note
        self.strings.append(s)

    def muscle(self, name, node, origin, note=""):
        m = {"name": name, "node": node, "origin": r4(origin)}
        if note:
            m["note"] = note
        self.muscles.append(m)

    def guide(self, name, structure, node, anchor_body, anchor, d_max, note):
        """A guide from `node` to a fixed node at `anchor` (in `anchor_body`'s frame), slack
        while the node is on its line within `d_max` mm (in the sagittal plane) of the
        anchor's foot on that plane: rest length sqrt(L^2 + d_max^2)."""
        mat = "ligament_guide" if structure == "transverse_retinacular_ligament" else "midline_guide"
        self.node(f"{name}.anchor", anchor_body, anchor, fixed=True,
                  note=f"far anchor of the guide {name} (a modelling device, see README) [A]")
        self.string(name, structure, [node, f"{name}.anchor"], mat,
                    rest_length=math.hypot(GUIDE_LENGTH, d_max),
                    element_length=GUIDE_LENGTH, obstacles=[], note=note)

    def line_guide(self, name, structure, node, side, glide_min, glide_max, note):
        """Guide for a node that glides along its bone's x axis by glide_min..glide_max mm
        from its drape position; anchored on the node's own bone, toward `side`, abreast of
        the middle of that range."""
        body, loc = self.where[node]
        centre = 0.5 * (glide_min + glide_max)
        anchor = [loc[0] + centre, loc[1], loc[2] + side * GUIDE_LENGTH]
        self.guide(name, structure, node, body, anchor, 0.5 * (glide_max - glide_min), note)

    def axis_guide(self, name, structure, node, joint, side, d_max, note):
        """Guide for a midline node that goes round `joint`'s head, never farther than `d_max`
        mm from the joint's flexion axis; anchored on that axis, toward `side`."""
        body, x = JOINT_AXIS[joint]
        self.guide(name, structure, node, body, [x, 0.0, side * GUIDE_LENGTH], d_max, note)

    def document(self):
        return {
            "schema": "extensor-model/1",
            "name": self.name,
            "description": self.description,
            "skeleton": "../skeleton/middle_finger.json",
            "kappa": KAPPA,
            "element_length": ELEMENT_LENGTH,
            "reference_posture": REFERENCE_POSTURE,
            "nodes": self.nodes,
            "strings": self.strings,
            "muscles": self.muscles,
        }


DESCRIPTIONS = {
    "full": "The middle finger's extensor mechanism: EDC, medial band and medial tendon; "
            "interosseous and lumbrical lateral bands, triangular ligament and terminal "
            "tendon; the extensor hood and both layers of intercrossing fibres on both sides "
            "(interosseous medial fibres and extensor lateral fibres, five fibres per bundle); "
            "sagittal bands, transverse retinacular ligaments and midline restraints; the "
            "flexors FDS and FDP under pulleys c-e. Generated by data/models/generate.py; "
            "data/models/README.md explains every number.",
    "trivial": "The full model without the extensor hood and the intercrossing fibres: no "
               "structure joins a lateral band to the medial band. The EDC runs alone to the "
               "base of the middle phalanx, held on the midline; the interossei and the "
               "lumbrical run along the lateral bands to the terminal tendon. Sagittal bands, "
               "retinacular and triangular ligaments, midline restraints and flexors as in "
               "the full model. Generated by data/models/generate.py; see "
               "data/models/README.md.",
}


def build(full):
    """The full model (full=True) or the trivial model (full=False)."""
    b = Builder("full" if full else "trivial", DESCRIPTIONS["full" if full else "trivial"])

    # ================= insertions (fixed) =================
    # O2, medial tendon: dorsal midline of P2 at 0.2 l2 = 5.266 mm [R§3 node 2].
    b.node("medial_tendon.ins", "middle", [0.2 * P2_LEN, P2_R, 0.0], fixed=True,
           note="medial tendon (central slip) insertion, dorsal base of P2 [R§3 O2]")
    # O1, terminal tendon: dorsal midline of P3 at 0.2 l1 = 3.48 mm [R§3 node 1].
    b.node("terminal_tendon.ins", "distal", [0.2 * P3_LEN, P3_R, 0.0], fixed=True,
           note="terminal tendon insertion, dorsal base of P3 [R§3 O1]")
    # [A] FDS: palmar P2 at 9 mm (a third of its length; the two slips insert on the palmar
    # ridges of the shaft), proximal of pulley e. FDP: palmar base of P3 at 5 mm.
    b.node("fds.ins", "middle", [9.0, -P2_R, 0.0], fixed=True,
           note="FDS insertion, palmar shaft of P2 [A]")
    b.node("fdp.ins", "distal", [5.0, -P3_R, 0.0], fixed=True,
           note="FDP insertion, palmar base of P3 [A]")

    # ================= EDC, medial band, medial tendon (dorsal midline) =================
    # EDC muscle end on the metacarpal dorsum, 30 mm proximal of the MCP [A; R§3 node 16 is
    # 25 mm proximal of J]: the EDC glides about 17 mm distally from extension to flexion
    # (MCP and PIP excursions, R theta), and the end must stay proximal of the MCP head.
    b.node("edc.muscle", "metacarpal", [-30.0, MCP_R + CLEAR, 0.0],
           note="EDC muscle end [R§3 node 16]")
    # EDC junctions every 3 mm from 3 to 15 mm proximal of the MCP, where the sagittal band
    # holds it [A]: this is the part of the EDC that lies on the MCP head somewhere between
    # extension and flexion (the EDC glides 15 mm distally over the head: its MCP excursion,
    # 5 mm/rad, 7 mm from MCP 10 to 90 deg, and the medial band's PIP excursion, 7.5 mm).
    for k in EDC_JUNCTIONS:
        b.node(f"edc.mcp_{k}", "metacarpal", [-float(k), MCP_R + CLEAR, 0.0],
               note=f"EDC {k} mm proximal of the MCP, sagittal band junction [A]")
    # J, the EDC on top of the MCP head [R§3 node 12, on the metacarpal 4.5 mm proximal]. In
    # the P1 frame at x = 0, so at any MCP angle it starts on the head where the tendon has
    # slid to (the excursion over the head is R theta) [A].
    b.node("edc.mcp", "proximal", [0.0, MCP_R + CLEAR, 0.0],
           note="EDC over the MCP head: hood apex, sagittal band junction [R§3 J]")
    # F, the EDC at the P1 base, 8 mm distal of the MCP [R§3 node 9: 9.0 mm at extension].
    b.node("edc.p1_base", "proximal", [8.0, P1_R + CLEAR, 0.0],
           note="extensor medial band at the P1 base, hood oblique fibres [R§3 F]")
    for k, x in enumerate(JUNCTION_X, start=1):
        b.node(f"medial_band.{k}", "proximal", [x, P1_R + CLEAR, 0.0],
               note=f"extensor medial band over P1 at {x:g} mm, fibre junction [A]")
    # C, the medial band on the PIP head 1 mm distal of the PIP, in the P2 frame (it is 4 mm
    # from the insertion and moves with P2) [R§3 node 8: on the PIP sphere, 43 deg past top].
    b.node("medial_band.pip", "middle", on_sphere(0.0, 1.0, PIP_R + CLEAR),
           note="extensor medial band over the PIP head, start of the medial tendon [R§3 C]")

    b.string("edc_tendon", "edc_tendon",
             ["edc.muscle"] + [f"edc.mcp_{k}" for k in EDC_JUNCTIONS] + ["edc.mcp"],
             "edc", pre_strain=PRE_STRAIN, note="EDC tendon over the metacarpal [R§4.1 t9]")
    b.string("extensor_medial_band", "extensor_medial_band",
             ["edc.mcp", "edc.p1_base"] + [f"medial_band.{k}" for k in range(1, 9)]
             + ["medial_band.pip"], "edc", pre_strain=PRE_STRAIN,
             note="EDC over the P1 base and the extensor medial band over P1 [R§4.1 t25, t3]")
    b.string("medial_tendon", "medial_tendon", ["medial_band.pip", "medial_tendon.ins"],
             "medial_tendon", pre_strain=PRE_STRAIN,
             note="medial tendon (central slip) into the base of P2 [R§4.1 t5]")
    b.muscle("EDC", "edc.muscle", ORIGINS["EDC"], note="extensor digitorum communis [R§7 M2]")

    # ================= lateral bands, interossei, lumbrical, terminal tendon =================
    for s, sg in SIDES.items():
        side = SIDE_NAME[s]
        # K, the interosseous tendon at the MCP, palmar to the flexion axis: 3 mm distal of
        # the MCP centre, 135 deg from dorsal, 5.2 mm from the axis [R§3 node 13/14: K at 148
        # deg on the metacarpal]. In the P1 frame so that it starts clear of the bones at
        # every MCP angle; at 135 deg so that the radial interosseous passes dorsal to pulley a.
        b.node(f"interosseous.mcp_{s}", "proximal", ring(3.0, 135.0, MCP_R + 0.2, sg),
               note=f"{side} interosseous tendon at the MCP, hood transverse fibres [R§3 K]")
        # E, the lateral band at the P1 base, 8 mm distal of the MCP [R§3 node 10/11: 9.0 mm,
        # 140 deg; 115 deg here, where the lateral band leaves the interosseous tendon].
        b.node(f"lateral_band.base_{s}", "proximal",
               ring(8.0, lateral_band_angle(8.0), P1_R + CLEAR, sg),
               note=f"{side} lateral band at the P1 base, hood oblique fibres [R§3 E]")
        for k, x in enumerate(JUNCTION_X, start=1):
            b.node(f"lateral_band.{k}_{s}", "proximal",
                   ring(x, lateral_band_angle(x), P1_R + CLEAR, sg),
                   note=f"{side} lateral band over P1 at {x:g} mm, fibre junction [A]")
        if s == "r":
            b.node("lateral_band.lumbrical_r", "proximal",
                   ring(LU_X, lateral_band_angle(LU_X), P1_R + CLEAR, sg),
                   note="radial lateral band where the lumbrical joins it [A]")
        b.node(f"lateral_band.pip_{s}", "middle", lateral_band_pip(sg),
               note=f"{side} lateral band on the PIP condyle (pulley b), retinacular ligament junction [A]")
        # H, the lateral bands over P2 where the triangular ligament joins them: at 10 and
        # 15 mm, 45 and 28 deg from dorsal [R§3 node 6/7: H at 7.5 mm, 28.6 deg; two rows
        # make the ligament a small sheet, as the 2017 triangle membrane [R§6]].
        b.node(f"lateral_band.p2_{s}", "middle", ring(10.0, 45.0, P2_R + CLEAR, sg),
               note=f"{side} lateral band over P2, proximal row of the triangular ligament [R§3 H]")
        b.node(f"lateral_band.p2_distal_{s}", "middle", ring(15.0, 28.0, P2_R + CLEAR, sg),
               note=f"{side} lateral band over P2, distal row of the triangular ligament [A]")
    # A, where the lateral bands conjoin into the terminal tendon: dorsal P2 at 20.5 mm
    # [R§3 node 5: 21.2 mm].
    b.node("terminal_tendon.start", "middle", [20.5, P2_R + CLEAR, 0.0],
           note="conjoined lateral bands, start of the terminal tendon [R§3 A]")
    # The terminal tendon on top of the DIP head, in the P3 frame (it is 4 mm from its
    # insertion and moves with P3), so that the drape goes over the head at any DIP angle [A].
    b.node("terminal_tendon.dip", "distal", [0.0, DIP_R + CLEAR, 0.0],
           note="terminal tendon over the DIP head [A]")

    for s, sg in SIDES.items():
        side = SIDE_NAME[s]
        band_nodes = [(x, f"lateral_band.{k}_{s}") for k, x in enumerate(JUNCTION_X, start=1)]
        if s == "r":
            band_nodes.append((LU_X, "lateral_band.lumbrical_r"))
        path = ([f"interosseous.mcp_{s}", f"lateral_band.base_{s}"]
                + [n for _, n in sorted(band_nodes)]
                + [f"lateral_band.pip_{s}", f"lateral_band.p2_{s}", f"lateral_band.p2_distal_{s}",
                   "terminal_tendon.start"])
        b.string(f"{side}_lateral_band", f"{side}_lateral_band", path, "lateral_band",
                 pre_strain=PRE_STRAIN, element_length=BAND_ELEMENT_LENGTH,
                 obstacles=INTRINSIC_OBSTACLES, note=f"{side} interosseous lateral band from the MCP to the terminal tendon [R§4.1 t21/t24, t1/t2, t16/t17]")
        # Interosseous muscle end: 20 mm from K toward the origin [R§3 node 15/17: 20.5 mm],
        # K taken at the reference posture.
        mname = "UI" if s == "u" else "RI"
        k_glob = p1_to_global(ring(3.0, 135.0, MCP_R + 0.2, sg), REFERENCE_POSTURE["mcp"])
        b.node(f"{mname}.muscle", "metacarpal", toward(k_glob, ORIGINS[mname], 20.0),
               note=f"{mname} muscle end [R§3 node 15/17]")
        b.string(f"{side}_interosseous_tendon", f"{side}_interosseous_tendon",
                 [f"{mname}.muscle", f"interosseous.mcp_{s}"], "lateral_band", pre_strain=PRE_STRAIN,
                 element_length=INTRINSIC_ELEMENT_LENGTH, obstacles=INTRINSIC_OBSTACLES,
                 note=f"{side} interosseous tendon along the metacarpal, over pulley a [R§4.1 t8/t10, A]")
        b.muscle(mname, f"{mname}.muscle", ORIGINS[mname],
                 note=f"{side} (dorsal) interosseous [R§7 M1/M3]")
    b.string("terminal_tendon", "terminal_tendon",
             ["terminal_tendon.start", "terminal_tendon.dip", "terminal_tendon.ins"],
             "terminal", pre_strain=PRE_STRAIN, note="terminal tendon over the DIP [R§4.1 t4]")

    # Lumbrical: from the radial lateral band (18 mm, LU_X) through its canal, palmar to the
    # deep transverse metacarpal ligament (pulley a) and dorsal to the superficial one (pulley
    # f), toward its origin on the FDP tendon in the palm [R§3 node 18 (joins Er), R§7 M4 and
    # its pulley; A]. The waypoint starts the tendon in the canal. Its material is the
    # interosseous tendons' [R§5 xml 2, 4, 13], not the 2017 thin structures' (xml 17: 0.3
    # mm^2, 45 N, which stretched 6 % under 2.9 N): in series with its muscle only, its
    # stiffness changes no force, but so compliant a tendon turned the small ripple of its
    # tension over pulleys a and f into a 10 % error of its tendon-excursion moment arm.
    lu_pulley = [DTML_X, 0.5 * (DTML_Y - DTML_R + STML_Y + STML_R), -3.0]
    b.node("lumbrical.pulley", "metacarpal", lu_pulley,
           note="lumbrical in its canal, between pulleys a and f [R§7, A]")
    b.node("LU.muscle", "metacarpal", toward(lu_pulley, ORIGINS["LU"], 15.0),
           note="lumbrical muscle end [R§3 node 18]")
    b.string("lumbrical_tendon", "lumbrical_tendon",
             ["LU.muscle", "lumbrical.pulley", LU_JUNCTION], "lateral_band", pre_strain=PRE_STRAIN,
             element_length=INTRINSIC_ELEMENT_LENGTH, obstacles=LUMBRICAL_OBSTACLES,
             note="lumbrical tendon through its canal (pulleys a and f) into the radial lateral band [R§4.1 t11, A]")
    b.muscle("LU", "LU.muscle", ORIGINS["LU"], note="lumbrical [R§7 M4]")

    # ================= triangular ligament =================
    # Two rows between the lateral bands over the dorsum of P2 [R§4.1 t18, R§6 triangle s1].
    for row in ("p2", "p2_distal"):
        b.string(f"triangular_ligament_{row}", "triangular_ligament",
                 [f"lateral_band.{row}_r", f"lateral_band.{row}_u"], "ligament", pre_strain=PRE_STRAIN,
                 note="triangular ligament: joins the lateral bands over P2 [R§4.1 t18]")

    # ================= restraints (guides, see above) =================
    # Sagittal bands [A]: hold the EDC on the MCP head. Axis guides at J and at the EDC
    # junctions 3 to 15 mm proximal of it, which lie on the head somewhere between extension
    # and flexion: they run from the EDC round the sides of the head to the level of the
    # flexion axis, where the real bands reach the volar plate and the deep transverse
    # metacarpal ligament. These nodes are never nearer to the MCP axis than the head's
    # radius.
    for node, d_max in [(f"edc.mcp_{k}", math.hypot(k + 2.0, MCP_R) + 1.0) for k in EDC_JUNCTIONS] + [("edc.mcp", 11.0)]:
        for s, sg in SIDES.items():
            b.axis_guide(f"sagittal_band_{node}_{s}", "sagittal_band", node, "mcp", sg, d_max,
                         note=f"{SIDE_NAME[s]} sagittal band at {node} [A]")
    # Midline restraints [A, R§8.4]: the 2017 model held the medial band, the EDC and the
    # conjoined lateral bands on the midline; the study enforced the trivial model's tendon
    # path. Both models get them (so that they differ by the hood and fibres only): without
    # them, in the full model at mid-flexion under the study loads the medial band slid 60
    # deg radially off the PIP head, and in extension it bowed 9 deg radially over P1,
    # pulled by the radial fibres (the lumbrical adds to the radial side). They stand for the
    # extensor apparatus's loose attachments to the dorsal capsules and the periosteum.
    #   F and the medial band junctions over P1: line guides; they glide along P1 with the
    #   medial band's PIP excursion (5.4 mm/rad: 7.5 mm from PIP 10 to 90 deg) and its
    #   stretch (up to 2 mm proximally at 5.9 N): -3 to +9 mm.
    for node in ["edc.p1_base"] + [f"medial_band.{k}" for k in range(1, 9)]:
        for s, sg in SIDES.items():
            b.line_guide(f"midline_restraint_{node}_{s}", "midline_restraint", node, sg,
                         -3.0, 9.0, note=f"holds {node} on the midline from the {SIDE_NAME[s]} side [A, R§8.4]")
    #   C on the PIP head, A (6.5 mm from the DIP axis in extension, nearer as the DIP
    #   flexes and the terminal tendon pulls it over the head) and the terminal tendon on
    #   the DIP head: axis guides, never nearer to the axis than the head's radius.
    for node, joint, d_max in (("medial_band.pip", "pip", 6.5),
                               ("terminal_tendon.start", "dip", 9.0),
                               ("terminal_tendon.dip", "dip", 5.5)):
        for s, sg in SIDES.items():
            b.axis_guide(f"midline_restraint_{node}_{s}", "midline_restraint", node, joint, sg,
                         d_max, note=f"holds {node} on the midline from the {SIDE_NAME[s]} side [A, R§8.4]")
    # Transverse retinacular ligaments [A]: keep each lateral band from migrating dorsally and
    # medially off the PIP condyle. A line guide toward the band's own side, anchored on P2:
    # the band there moves with P2 but for the terminal tendon's DIP excursion (4 mm/rad: 4.9
    # mm distally from DIP 10 to 80 deg) and its stretch (about 1 mm): -1.5 to +6.5 mm.
    for s, sg in SIDES.items():
        b.line_guide(f"transverse_retinacular_ligament_{s}", "transverse_retinacular_ligament",
                     f"lateral_band.pip_{s}", sg, -1.5, 6.5,
                     note=f"{SIDE_NAME[s]} transverse retinacular ligament: holds the lateral band on the PIP condyle [A, R§4.1 t6/t7]")

    # ================= hood and intercrossing fibres (full model only) =================
    if full:
        for s, sg in SIDES.items():
            side = SIDE_NAME[s]
            b.string(f"hood_transverse_{s}", "extensor_hood", ["edc.mcp", f"interosseous.mcp_{s}"],
                     "hood", pre_strain=PRE_STRAIN,
                     note=f"{side} transverse fibres of the hood: interosseous to the EDC over the MCP [R§4.1 t19/t22]")
            b.string(f"hood_oblique_{s}", "extensor_hood",
                     ["edc.p1_base", f"lateral_band.base_{s}"], "hood", pre_strain=PRE_STRAIN,
                     note=f"{side} oblique fibres of the hood at the P1 base [R§4.1 t20/t23]")
            # Interosseous medial fibres: from the lateral band into the medial band, running
            # distally and medially (lateral junction i -> medial junction i + 3) [R§6 g2/g3].
            for i in range(1, FIBRES_PER_BUNDLE + 1):
                b.string(f"{side}_interosseous_medial_fiber_{i}",
                         f"{side}_interosseous_medial_fibers",
                         [f"lateral_band.{i}_{s}", f"medial_band.{i + FIBRE_OFFSET}"], "fibre",
                         pre_strain=PRE_STRAIN, fiber=i, element_length=FIBRE_ELEMENT_LENGTH,
                         obstacles=FIBRE_OBSTACLES, note=f"{side} interosseous medial fibre {i} [R§6 g2/g3]")
            # Extensor lateral fibres: from the medial band into the lateral band, running
            # distally and laterally (medial junction i -> lateral junction i + 3) [R§6 g1/g4].
            for i in range(1, FIBRES_PER_BUNDLE + 1):
                b.string(f"{side}_extensor_lateral_fiber_{i}", f"{side}_extensor_lateral_fibers",
                         [f"medial_band.{i}", f"lateral_band.{i + FIBRE_OFFSET}_{s}"], "fibre",
                         pre_strain=PRE_STRAIN, fiber=i, element_length=FIBRE_ELEMENT_LENGTH,
                         obstacles=FIBRE_OBSTACLES, note=f"{side} extensor lateral fibre {i} [R§6 g1/g4]")

    # ================= flexors =================
    # [A] Waypoints that start each flexor between the bone and its pulleys (c on P1 at 16
    # mm, d at the distal P1, e on P2: data/skeleton/middle_finger.json), so that the drape
    # threads the pulleys at every posture; muscle ends in the palm 25 mm proximal of the MCP.
    for m in ("fds", "fdp"):
        b.node(f"{m}.pulley_c", "proximal", [16.0, -5.0, 0.0], note=f"{m.upper()} under pulley c (A2) [A]")
        b.node(f"{m}.pulley_d", "proximal", [38.5, -4.6, 0.0], note=f"{m.upper()} under pulley d (A3) [A]")
    b.node("fdp.pulley_e", "middle", [12.0, -3.75, 0.0], note="FDP under pulley e (A4) [A]")
    b.node("FDS.muscle", "metacarpal", [-25.0, -7.0, 0.0], note="FDS muscle end [A]")
    b.node("FDP.muscle", "metacarpal", [-25.0, -6.0, 0.0], note="FDP muscle end [A]")
    b.string("fds", "fds", ["FDS.muscle", "fds.pulley_c", "fds.pulley_d", "fds.ins"], "flexor",
             pre_strain=PRE_STRAIN, element_length=FLEXOR_ELEMENT_LENGTH, obstacles=FLEXOR_OBSTACLES,
             note="flexor digitorum superficialis under pulleys c and d into P2 [A]")
    b.string("fdp", "fdp", ["FDP.muscle", "fdp.pulley_c", "fdp.pulley_d", "fdp.pulley_e", "fdp.ins"],
             "flexor", pre_strain=PRE_STRAIN, element_length=FLEXOR_ELEMENT_LENGTH,
             obstacles=FLEXOR_OBSTACLES,
             note="flexor digitorum profundus under pulleys c, d and e into P3 [A]")
    # Flexor sheath [A]: the pulleys c-e are cylinders a tendon lies against, not rings, and
    # with the MCP ab/adducted a flexor pulled toward its forearm origin slides along them
    # and off their ends (with abduction of 6-10 deg and flexor loads of 1-6 N, 3 of 100
    # random postures of the full model; the energy is discontinuous at a cylinder's end
    # face, so no equilibrium exists there). The fibrous sheath holds the tendons on the
    # palmar midline: line guides at each pulley waypoint, both sides. Courses along the bone:
    # FDP at c and d glides proximally with its PIP and DIP excursions (7.5 and 5 mm/rad: 17
    # mm from extension to flexion), at e with the DIP's (6 mm), FDS at c and d with the
    # PIP's (11 mm); 2 mm more each way for stretch.
    for node, glide_min in (("fds.pulley_c", -13.0), ("fds.pulley_d", -13.0),
                            ("fdp.pulley_c", -19.0), ("fdp.pulley_d", -19.0),
                            ("fdp.pulley_e", -8.0)):
        for s, sg in SIDES.items():
            b.line_guide(f"flexor_sheath_{node}_{s}", "flexor_sheath", node, sg, glide_min, 2.0,
                         note=f"holds {node} on the palmar midline from the {SIDE_NAME[s]} side [A]")
    b.muscle("FDS", "FDS.muscle", ORIGINS["FDS"], note="flexor digitorum superficialis [A]")
    b.muscle("FDP", "FDP.muscle", ORIGINS["FDP"], note="flexor digitorum profundus [A]")
    return b.document()


def main():
    with open(os.path.join(HERE, "..", "skeleton", "middle_finger.json")) as f:
        sk = json.load(f)
    for bone, (length, radius) in {"metacarpal": (MC_LEN, MC_R), "proximal": (P1_LEN, P1_R),
                                   "middle": (P2_LEN, P2_R), "distal": (P3_LEN, P3_R)}.items():
        assert abs(sk[bone]["length"] - length) < 1e-9, bone
        assert abs(sk[bone]["radius"] - radius) < 1e-9, bone
    for bone, r in {"metacarpal": MCP_R, "proximal": PIP_R, "middle": DIP_R}.items():
        assert abs(sk[bone]["head_radius"] - r) < 1e-9, bone
    pulleys = {p["name"]: p for p in sk["pulleys"]}
    for name, (y, r) in {"a": (DTML_Y, DTML_R), "f": (STML_Y, STML_R)}.items():
        p = pulleys[name]
        assert p["body"] == "metacarpal" and p["axis"] == [0.0, 0.0, 1.0], name
        assert p["center"][:2] == [round(DTML_X, 2), y] and p["radius"] == r, name
    for name, full in (("full", True), ("trivial", False)):
        doc = build(full)
        path = os.path.join(HERE, f"{name}.json")
        with open(path, "w") as f:
            json.dump(doc, f, indent=1)
            f.write("\n")
        print(f"wrote {path}: {len(doc['nodes'])} named nodes, {len(doc['strings'])} strings",
              file=sys.stderr)


if __name__ == "__main__":
    main()
