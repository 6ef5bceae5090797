"""The study's other stages from Python: the feasible sets and the validation are the CLI's
Parquet, the moment arms obey the envelope theorem, the sensitivities are derivatives."""

import json

import numpy as np
import pandas as pd
import pytest
import extensor

LOADS = {"EDC": 2.9, "UI": 2.9, "RI": 2.9, "LU": 2.9}


def test_the_feasible_points_are_the_clis(tmp_path):
    from conftest import ROOT, xtask

    exp = json.loads((ROOT / "experiments/feasible.json").read_text())
    exp.update(models=["full"], postures=["mid-flexion"], loads_n=[2.9],
               montecarlo=str(ROOT / "experiments/montecarlo.json"))
    path = tmp_path / "feasible.json"
    path.write_text(json.dumps(exp))
    xtask("feasible", "--experiment", path, "--out", tmp_path)
    mine = extensor.feasible(experiment=str(path))
    cli = pd.read_parquet(tmp_path / "feasible" / "points.parquet")
    pd.testing.assert_frame_equal(mine.points, cli, check_exact=True)
    # 2^4 patterns of EDC, UI, RI and LU, the all-off one at the origin.
    assert len(mine.points) == 16 and mine.areas["failed_patterns"].tolist() == [0]
    areas = json.loads((tmp_path / "feasible" / "areas.json").read_text())["records"][0]
    assert mine.areas["tendon_area_n2"][0] == areas["tendon_area_n2"]
    assert mine.areas["fingertip_area_n2"][0] == areas["fingertip_area_n2"]


def test_the_validation_is_the_clis(tmp_path):
    from conftest import ROOT, xtask

    xtask("validate", "--model", "full", "--out", tmp_path)
    mine = extensor.validate("full", experiments=str(ROOT / "experiments/validation"))
    cli = pd.read_parquet(tmp_path / "validation" / "quantities.parquet")
    pd.testing.assert_frame_equal(mine, cli, check_exact=True)


def test_the_moment_arm_by_torque_is_minus_the_energys_derivative():
    """The envelope theorem: at equilibrium the torque on a joint is -dE*/dtheta, so the
    moment arm by torque over force equals the energy's central difference up to its
    O(h²) error (h = 0.5 deg here: well under 0.01 mm on arms of a few mm)."""
    arms = extensor.moment_arms("full", "EDC", ["extension", [0, 45, 0]])
    assert len(arms) == 6
    torque = arms["moment_arm_torque_mm"].to_numpy()
    energy = arms["moment_arm_energy_mm"].to_numpy()
    assert np.allclose(torque, energy, atol=1e-3)
    # The EDC extends the MCP and the PIP: negative arms.
    assert (arms[arms.joint != "dip_flexion"]["moment_arm_torque_mm"] < -1.0).all()


def test_the_sensitivity_is_the_derivative_of_the_tendon_force():
    """d(medial tendon force)/d(EDC force) against a central difference of two cold solves
    0.01 N either side: the same to the difference's O(h²) error."""
    s = extensor.sensitivity("full", "mid-flexion", LOADS)
    row = s[(s.output == "medial_tendon_n") & (s.parameter == "F.EDC")].iloc[0]
    model = extensor.Model.load("full")

    def medial(edc: float) -> float:
        solution = model.scene("mid-flexion", muscles={**LOADS, "EDC": edc}).solve()
        return solution.structure_forces.set_index("structure").loc["medial_tendon", "force_n"]

    h = 0.01
    fd = (medial(2.9 + h) - medial(2.9 - h)) / (2 * h)
    assert row["derivative"] == pytest.approx(fd, rel=1e-3)
    assert row["output_value"] == pytest.approx(medial(2.9), abs=1e-9)
