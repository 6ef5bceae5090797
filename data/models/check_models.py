#!/usr/bin/env python3
"""Solves the anatomical models in the study's postures and loads and prints what to check.

    python3 data/models/check_models.py [--models full,trivial] [--quick] [--perturb MM]

Needs numpy and a release build of xtask (`cargo build --release -p xtask`; set XTASK to
use another binary, or SOLVER to a program that solves a scene file in place). For every
(model, posture, load case: the study loads and each muscle alone) it writes a scene with
`xtask scene`, solves it with `xtask solve`, and prints one line: iterations and residual;
the medial and terminal tendon forces, and the medial tendon force minus the EDC's (dEDC);
the largest tension of the lateral bands, fibres, hood, sagittal bands (SB), transverse
retinacular (TRL) and triangular (TL) ligaments and midline restraints (MR); the largest
angle (deg) of the taut medial band from the dorsal midline (MBang); whether each loaded
lateral band stays on its own side; the lateral bands' largest moment arm about the PIP
(pipArm, mm, negative = dorsal); the deepest penetration beyond the penalty tolerance
(contact force / kappa) over the contact pairs (pen), and the deepest penetration of a free
node into a bone it is not in contact with (other; a pulley holds only the strings that
list it). `--perturb MM` moves every free node of the starting guess MM mm toward +z
(ulnar) before solving. The Rust tests (crates/model/tests/anatomical_models.rs) check the
same things; this script is for looking at the numbers.
"""

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", ".."))
XTASK = os.environ.get("XTASK", os.path.join(ROOT, "target", "release", "xtask"))
# A solver to use instead of `xtask solve` (called as SOLVER scene.json), if set.
SOLVER = os.environ.get("SOLVER")

POSTURES = {
    "extension": (10.0, 10.0, 10.0),
    "mid-flexion": (45.0, 45.0, 10.0),
    "flexion": (90.0, 90.0, 80.0),
}
LENGTHS = {"proximal": 44.6, "middle": 26.3, "distal": 17.4}


def rz(deg):
    """Rotation about -z by deg (flexion), as in crates/model/src/skeleton/kinematics.rs."""
    t = math.radians(deg)
    c, s = math.cos(t), math.sin(t)
    return np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])


def poses(mcp, pip, dip):
    """(rotation, origin) of each bone's local frame."""
    r1 = rz(mcp)
    o1 = np.zeros(3)
    r2 = r1 @ rz(pip)
    o2 = o1 + r1 @ np.array([LENGTHS["proximal"], 0, 0])
    r3 = r2 @ rz(dip)
    o3 = o2 + r2 @ np.array([LENGTHS["middle"], 0, 0])
    return {"metacarpal": (np.eye(3), np.zeros(3)), "proximal": (r1, o1),
            "middle": (r2, o2), "distal": (r3, o3)}


def local(pose, p):
    r, o = pose
    return r.T @ (np.asarray(p) - o)


def penetration(ob, p):
    """Depth of p inside obstacle ob (scene format), or 0."""
    if ob["shape"] == "sphere":
        d = np.linalg.norm(p - np.array(ob["center"]))
        return max(0.0, ob["radius"] - d)
    s, e = np.array(ob["start"]), np.array(ob["end"])
    a = e - s
    ln = np.linalg.norm(a)
    a = a / ln
    t = (p - s) @ a
    if t <= 0 or t >= ln:
        return 0.0
    d = np.linalg.norm((p - s) - a * t)
    return max(0.0, ob["radius"] - d)


def run(args):
    r = subprocess.run(args, capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"{' '.join(args)}:\n{r.stderr}")
    return r.stderr


def analyse(scene, posture):
    sol = scene["solution"]
    pos = np.array(sol["positions"])
    nodes = scene["nodes"]
    els = scene["elements"]
    ten = np.array(sol["tensions"])
    kappa = scene["kappa"]
    out = {"iterations": sol["iterations"], "residual": sol["max_residual"]}
    att = sol["attachment_forces"]
    out["medial_tendon"] = float(np.linalg.norm(att.get("medial_tendon.ins", [0, 0, 0])))
    out["terminal_tendon"] = float(np.linalg.norm(att.get("terminal_tendon.ins", [0, 0, 0])))
    out["loads"] = {l["muscle"]: l["force"] for l in scene["loads"]}
    # largest tension per structure, and per fibre string
    by_struct = {}
    by_string = {}
    for e, t in zip(els, ten):
        by_struct[e["structure"]] = max(by_struct.get(e["structure"], 0.0), float(t))
        by_string[e.get("string")] = max(by_string.get(e.get("string"), 0.0), float(t))
    out["structures"] = by_struct
    out["strings"] = by_string
    # penetrations
    contact_of = {}
    for (n, o), f in zip(scene["contacts"], sol["contact_forces"]):
        contact_of[(n, o)] = np.linalg.norm(f)
    worst_contact = 0.0  # depth - |f|/kappa over contact pairs
    worst_other = (0.0, None)
    for i, n in enumerate(nodes):
        if n["fixed"]:
            continue
        for j, ob in enumerate(scene["obstacles"]):
            d = penetration(ob, pos[i])
            if d <= 0:
                continue
            if (i, j) in contact_of:
                worst_contact = max(worst_contact, d - contact_of[(i, j)] / kappa)
            elif d > worst_other[0] and not ob["name"].startswith("pulley_"):
                # a bone it is not in contact with (pulleys restrain only the strings that
                # list them: a the intrinsics', f the lumbrical's, c-e the flexors')
                worst_other = (d, f"{n['name']} in {ob['name']}")
    out["max_depth_minus_tolerance"] = worst_contact
    out["max_depth_outside_contacts"] = worst_other
    out["max_contact_depth"] = max([f / kappa for f in contact_of.values()] + [0.0])
    # band geometry, in the local frame of the bone each node lies over
    P = poses(*posture)
    node_strings = {}
    for e in els:
        for k in (e["a"], e["b"]):
            node_strings.setdefault(k, set()).add(e.get("string"))

    def over(p):
        """(body, local point, lateral angle) for the bone segment nearest to p: the angle
        (deg) of p from the sagittal plane, seen from the nearest point of that bone's axis
        (around the shaft for a node over a shaft, from the joint centre over a head)."""
        best = None
        for body, (lo, hi) in {"metacarpal": (-64.6, 0.0), "proximal": (0, 44.6),
                               "middle": (0, 26.3), "distal": (0, 17.4)}.items():
            q = local(P[body], p)
            foot = min(max(q[0], lo), hi)
            v = q - np.array([foot, 0.0, 0.0])
            d = np.linalg.norm(v)
            if best is None or d < best[0]:
                if lo < q[0] < hi:
                    ang = abs(math.degrees(math.atan2(v[2], v[1])))
                else:
                    ang = math.degrees(math.atan2(abs(v[2]), math.hypot(v[0], max(v[1], 0.0))))
                best = (d, body, q, ang)
        return best[1], best[2], best[3]

    mb_angle = 0.0
    side_ok = True
    taut_mb = set()
    for e, t in zip(els, ten):
        if e.get("string") == "extensor_medial_band" and t > 1e-3:
            taut_mb.update((e["a"], e["b"]))
    loaded = {side: by_string.get(f"{side}_lateral_band", 0.0) > 1e-2 for side in ("ulnar", "radial")}
    for i in range(len(nodes)):
        strings = node_strings.get(i, set())
        p = pos[i]
        if i in taut_mb and not nodes[i]["fixed"]:
            body, q, ang = over(p)
            mb_angle = max(mb_angle, ang)
        for side, sg in (("ulnar", 1), ("radial", -1)):
            if f"{side}_lateral_band" in strings and loaded[side]:
                name = nodes[i]["name"]
                body, q, _ = over(p)
                # the span from the distal triangular-ligament row to A converges on the
                # midline: judge the side only proximal of it
                if body == "middle" and local(P["middle"], p)[0] > 15.0:
                    continue
                if body == "distal":
                    continue
                if sg * q[2] < -1e-6:
                    side_ok = False
                    out.setdefault("wrong_side", []).append(name)
    # Moment arm of each lateral band about the PIP axis: for the elements within 7 mm of the
    # PIP centre, the moment about the flexion axis of a unit pull on the distal bone along
    # the element toward the proximal end (negative = extension = the band passes dorsal).
    c = P["middle"][1]
    axis = P["middle"][0] @ np.array([0.0, 0.0, -1.0])
    pip_arm = {}
    for e in els:
        for side in ("ulnar", "radial"):
            if e.get("string") == f"{side}_lateral_band" and loaded[side]:
                a, bb = pos[e["a"]], pos[e["b"]]
                if np.linalg.norm(0.5 * (a + bb) - c) < 7.0:
                    u = (a - bb) / np.linalg.norm(a - bb)
                    m = np.cross(bb - c, u) @ axis
                    pip_arm[side] = max(pip_arm.get(side, -1e9), float(m))
    min_pip_y = pip_arm
    out["medial_band_max_angle_deg"] = mb_angle
    out["lateral_bands_on_own_side"] = side_ok
    out["lateral_band_min_height_over_pip"] = min_pip_y
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--models", default="full,trivial")
    ap.add_argument("--quick", action="store_true", help="only the study loads")
    ap.add_argument("--perturb", type=float, default=0.0)
    ap.add_argument("--postures", default=",".join(POSTURES))
    ap.add_argument("--verbose", action="store_true")
    a = ap.parse_args()
    cases = [("all 2.9", "--load", "2.9"), ("all 5.9", "--load", "5.9")]
    if not a.quick:
        for m in ["EDC", "UI", "RI", "LU", "FDS", "FDP"]:
            cases.append((f"{m} 2.9", "--muscles", f"{m}=2.9"))
    tmp = tempfile.mkdtemp()
    for model in a.models.split(","):
        for pname in a.postures.split(","):
            posture = POSTURES[pname]
            for label, flag, val in cases:
                path = os.path.join(tmp, f"{model}_{pname}_{label.replace(' ', '_')}.json")
                run([XTASK, "scene", "--model", model, "--posture", pname, flag, val, "--out", path])
                if a.perturb:
                    with open(path) as f:
                        sc = json.load(f)
                    for n in sc["nodes"]:
                        if not n["fixed"]:
                            n["position"][2] += a.perturb
                    with open(path, "w") as f:
                        json.dump(sc, f)
                try:
                    run([SOLVER, path] if SOLVER else [XTASK, "solve", path])
                except RuntimeError as e:
                    print(f"{model:8s} {pname:12s} {label:8s} FAILED: {str(e).strip().splitlines()[-1]}")
                    continue
                with open(path) as f:
                    sc = json.load(f)
                r = analyse(sc, posture)
                s = r["structures"]
                fib = [v for k, v in r["strings"].items() if k and "fiber" in k]
                print(f"{model:8s} {pname:12s} {label:8s} it {r['iterations']:4d} res {r['residual']:.1e} "
                      f"medial {r['medial_tendon']:.3f} terminal {r['terminal_tendon']:.3f} "
                      f"dEDC {r['medial_tendon'] - r['loads'].get('EDC', 0):+.1e} LBu {s.get('ulnar_lateral_band', 0):.2f} LBr {s.get('radial_lateral_band', 0):.2f} "
                      f"fib {max(fib) if fib else 0:.3f} hood {s.get('extensor_hood', 0):.2f} "
                      f"SB {s.get('sagittal_band', 0):.2f} TRL {s.get('transverse_retinacular_ligament', 0):.2f} "
                      f"TL {s.get('triangular_ligament', 0):.2f} "
                      f"MBang {r['medial_band_max_angle_deg']:.1f} side {'ok' if r['lateral_bands_on_own_side'] else 'NO'} "
                      f"pipArm {max(r['lateral_band_min_height_over_pip'].values()) if r['lateral_band_min_height_over_pip'] else float('nan'):.2f} "
                      f"pen {r['max_depth_minus_tolerance']:.1e} other {r['max_depth_outside_contacts'][0]:.1e} "
                      f"{r['max_depth_outside_contacts'][1] or ''} {' '.join(r.get('wrong_side', [])[:3])}")
                if a.verbose:
                    for k, v in sorted(s.items()):
                        print(f"      {k:40s} {v:.4f}")


if __name__ == "__main__":
    main()
