"""A scene built and solved from Python is the CLI's, bit for bit.

`cargo xtask scene` and `Model.scene(...).to_json()` must write the same bytes for the same
model, posture and loads, and `cargo xtask solve` of that file must write exactly what
`Solution.to_json()` returns: the same solver, from the same start, with the same floating
point operations. The arrays and DataFrames are then compared with the CLI's JSON with
exact equality (JSON with float_roundtrip reads back every f64 bit for bit).
"""

import json

import numpy as np
import extensor

LOADS = {"EDC": 2.9, "UI": 2.9, "RI": 2.9, "LU": 2.9}


def test_the_scene_and_its_solution_are_the_clis(tmp_path, root):
    from conftest import xtask

    model = extensor.Model.load("full")
    scene = model.scene("mid-flexion", muscles=LOADS)
    cli_scene = tmp_path / "cli_scene.json"
    muscles = ",".join(f"{m}={f}" for m, f in LOADS.items())
    xtask("scene", "--model", "full", "--posture", "mid-flexion", "--muscles", muscles,
          "--out", cli_scene)
    assert cli_scene.read_text() == scene.to_json()

    solution = scene.solve()
    solved = tmp_path / "solved.json"
    xtask("solve", cli_scene, "--out", solved)
    text = solved.read_text()
    assert text == solution.to_json()

    cli = json.loads(text)["solution"]
    assert np.array_equal(solution.positions, np.array(cli["positions"]))
    assert solution.positions.shape == (len(scene.node_names), 3)
    assert np.array_equal(solution.fingertip_force, np.array(cli["fingertip_force"]))
    assert solution.joint_torques == cli["joint_torques"]
    assert solution.iterations == cli["iterations"]
    assert solution.max_residual_n == cli["max_residual"]
    assert solution.max_residual_n < 1e-6
    elements = solution.elements
    assert np.array_equal(elements["tension_n"].to_numpy(), np.array(cli["tensions"]))
    assert np.array_equal(elements["strain"].to_numpy(), np.array(cli["strains"]))
    attachments = solution.attachments.set_index("node")
    for node, force in cli["attachment_forces"].items():
        assert attachments.loc[node, ["fx_n", "fy_n", "fz_n"]].tolist() == force
    contacts = solution.contacts
    assert np.array_equal(
        contacts[["fx_n", "fy_n", "fz_n"]].to_numpy(), np.array(cli["contact_forces"])
    )
    assert solution.undetermined_nodes == cli["undetermined_nodes"]


def test_a_scene_round_trips_through_json():
    scene = extensor.Model.load("trivial").scene([30, 45, 20], muscles={"EDC": 5.0})
    again = extensor.Scene.from_json(scene.to_json())
    assert again.to_json() == scene.to_json()
    assert again.solve().to_json() == scene.solve().to_json()


def test_the_readouts_balance():
    """Newton's third law on the solution: what the muscles put in, the bones take.

    At equilibrium every free node is balanced, so the muscle pulls, the attachment
    reactions and the contact reactions on the bones sum to zero: the sum of the forces the
    network puts on the bones (attachments and contacts, the bones' side) equals the sum of
    the muscle pulls, to the residual times the number of free nodes.
    """
    model = extensor.Model.load("full")
    scene = model.scene("extension", muscles=LOADS)
    solution = scene.solve()
    attach = solution.attachments[["fx_n", "fy_n", "fz_n"]].to_numpy().sum(axis=0)
    # The contact force is the bone's on the node: the node's on the bone is its opposite.
    contact = -solution.contacts[["fx_n", "fy_n", "fz_n"]].to_numpy().sum(axis=0)
    positions = solution.positions
    doc = json.loads(scene.to_json())
    pulls = np.zeros(3)
    for load in doc["loads"]:
        d = np.array(load["origin"]) - positions[load["node"]]
        pulls += load["force"] * d / np.linalg.norm(d)
    free = sum(not f for f in scene.fixed)
    assert np.allclose(attach + contact, pulls, atol=free * solution.max_residual_n + 1e-9)


def test_the_built_in_data_are_the_checkouts(root):
    """The package carries data/models/*.json and data/postures.json as committed."""
    for name in extensor.BUILT_IN_MODELS:
        model = extensor.Model.load(name)
        assert model.source == f"data/models/{name}.json"
        assert model.name == json.loads((root / model.source).read_text())["name"]
    postures = json.loads((root / "data/postures.json").read_text())["postures"]
    for name, p in postures.items():
        assert extensor.POSTURES[name] == (p["mcp"], p["pip"], p["dip"], p.get("abd", 0.0))
        by_name = extensor.Model.load("demo").scene(name).to_json()
        by_angles = extensor.Model.load("demo").scene(list(extensor.POSTURES[name])).to_json()
        assert by_name == by_angles


def test_a_lesioned_scene_and_its_solution_are_the_clis(tmp_path, root):
    """`lesions=[...]` is `--lesion`: the same network, the same record of what the lesions
    did under the scene's "lesions" key, the same bytes after a solve."""
    from conftest import xtask

    model = extensor.Model.load("full")
    scene = model.scene("extension", muscles={"EDC": 2.9}, lesions=["rupture:terminal_tendon"])
    cli_scene = tmp_path / "mallet_scene.json"
    xtask("scene", "--model", "full", "--posture", "extension", "--muscles", "EDC=2.9",
          "--lesion", "rupture:terminal_tendon", "--out", cli_scene)
    assert cli_scene.read_text() == scene.to_json()
    record = json.loads(scene.to_json())["lesions"]
    assert record["lesions"] == ["rupture:terminal_tendon@0.5"]
    solution = scene.solve()
    solved = tmp_path / "mallet_solved.json"
    xtask("solve", cli_scene, "--out", solved)
    assert solved.read_text() == solution.to_json()
    # Nothing of the network reaches P3: the DIP has no torque.
    assert abs(solution.joint_torques["dip_flexion"]) < 1e-4
    again = extensor.Scene.from_json(scene.to_json())
    assert again.to_json() == scene.to_json()


def test_a_bad_lesion_is_a_value_error():
    import pytest

    model = extensor.Model.load("full")
    with pytest.raises(ValueError, match="lesions: .*fraction"):
        model.scene("extension", muscles={"EDC": 2.9}, lesions=["rupture:terminal_tendon@1.5"])
    with pytest.raises(ValueError, match="no_such_structure"):
        model.scene("extension", muscles={"EDC": 2.9}, lesions=["rupture:no_such_structure"])
