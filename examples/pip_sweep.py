"""Sweep the PIP joint of the full model from 0 to 90 degrees under the EDC and the interossei,
and print (and, if matplotlib is installed, plot) the forces of the terminal tendon (on the
distal phalanx) and of the medial tendon, the central slip (on the middle phalanx).

    pip install ./crates/python          # once, from the checkout's root
    python examples/pip_sweep.py         # 10 steps; --steps 4 for a quick run

Every posture is solved cold from its own drape (the rule of one equilibrium per question),
so the curve does not depend on the order of the sweep.

What the full model shows (MCP and DIP at 0): the terminal tendon's force falls with PIP
flexion, from 7.3 N to none at 90 deg (the lateral bands slacken, as in Elson's test, where
the DIP cannot be extended with the PIP flexed to 90 deg), as the cadavers' terminal slip
force falls with IP flexion (Lee et al. 2008, J Biomech Eng 130:051014). The central slip's
rises, from 0.5 to 8.6 N, where the cadavers' falls too: the network's only bony attachments
are the slips' insertions, so the two slips share nearly the whole input (8.7 N) and one
falls only as the other rises; Lee et al. put the loss into the hood's connections to the
proximal phalanx, which the study's model leaves out (experiments/validation/lee2008_slip_
forces.json; try --model full_p1).
"""

import argparse

import numpy as np
import extensor


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--model", default="full", help="built-in model name or model file")
    ap.add_argument("--steps", type=int, default=10, help="PIP angles from 0 to 90 deg")
    ap.add_argument("--mcp", type=float, default=0.0, help="MCP flexion (deg)")
    ap.add_argument("--dip", type=float, default=0.0, help="DIP flexion (deg)")
    ap.add_argument("--force", type=float, default=2.9, help="force of each muscle (N)")
    ap.add_argument("--plot", default="results/pip_sweep.png", help="where to save the plot")
    a = ap.parse_args()
    if a.steps < 2:
        ap.error("--steps must be at least 2")

    model = extensor.Model.load(a.model)
    muscles = {"EDC": a.force, "UI": a.force, "RI": a.force}
    pip = np.linspace(0.0, 90.0, a.steps)
    terminal, medial = [], []
    print(f"{model.name}: EDC, UI, RI at {a.force} N, MCP {a.mcp} deg, DIP {a.dip} deg")
    print(f"{'PIP (deg)':>9} {'terminal (N)':>12} {'medial (N)':>10} {'PIP torque (N·mm)':>17}")
    for angle in pip:
        solution = model.scene([a.mcp, angle, a.dip], muscles=muscles).solve()
        forces = solution.structure_forces.set_index("structure")["force_n"]
        terminal.append(forces.get("terminal_tendon", 0.0))
        medial.append(forces.get("medial_tendon", 0.0))
        torque = solution.joint_torques["pip_flexion"]
        print(f"{angle:9.1f} {terminal[-1]:12.3f} {medial[-1]:10.3f} {torque:17.2f}")

    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed: no plot")
        return
    from pathlib import Path

    fig, ax = plt.subplots(figsize=(5, 3.5))
    ax.plot(pip, terminal, "o-", label="terminal tendon (on P3)")
    ax.plot(pip, medial, "s-", label="medial tendon, central slip (on P2)")
    ax.set_xlabel("PIP flexion (deg)")
    ax.set_ylabel("force (N)")
    ax.set_title(f"{model.name}: EDC, UI, RI at {a.force} N")
    ax.legend()
    fig.tight_layout()
    Path(a.plot).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(a.plot, dpi=150)
    print(f"wrote {a.plot}")


if __name__ == "__main__":
    main()
