"""Bad input raises ValueError (or FileNotFoundError) with the command line's message, and a
solve that does not converge raises NotConverged carrying the worst node and residual."""

import json

import pytest
import extensor


def test_an_unknown_model_name_lists_the_built_in_ones():
    with pytest.raises(ValueError, match=r'model "mine": no built-in model.*full, trivial'):
        extensor.Model.load("mine")


def test_a_missing_model_file_is_named():
    with pytest.raises(FileNotFoundError, match="nowhere/model.json"):
        extensor.Model.load("nowhere/model.json")


def test_a_posture_out_of_range_is_refused():
    model = extensor.Model.load("full")
    with pytest.raises(ValueError, match=r"pip = 150 deg is outside the range a finger can take"):
        model.scene([10, 150, 10])
    with pytest.raises(ValueError, match="unknown posture"):
        model.scene("bent")


def test_a_muscle_the_model_has_not_and_a_negative_force_are_refused():
    model = extensor.Model.load("full")
    with pytest.raises(ValueError, match=r'muscle "XYZ": not in the model \(it has EDC, UI'):
        model.scene("extension", muscles={"XYZ": 1.0})
    with pytest.raises(ValueError, match=r'muscle "EDC": force must be finite and >= 0 N'):
        model.scene("extension", muscles={"EDC": -1.0})


def test_bad_parameters_name_the_key():
    model = extensor.Model.load("full")
    with pytest.raises(ValueError, match="schema"):
        model.scene("extension", params={"schema": "extensor-params/0"})
    with pytest.raises(ValueError, match="nosuch"):
        model.scene(
            "extension",
            params={"schema": "extensor-params/1", "structures": {"nosuch": {"youngs_modulus": 90.0}}},
        )


def test_a_bad_scene_names_the_key():
    doc = json.loads(extensor.Model.load("demo").scene("extension").to_json())
    doc["elements"][0]["stiffness"] = -1.0
    with pytest.raises(ValueError, match=r"elements\[0\]\.stiffness: must be finite, > 0"):
        extensor.Scene.from_json(json.dumps(doc))
    with pytest.raises(ValueError, match="<scene>"):
        extensor.Scene.from_json("{")


def two_nodes_pulled_to_a_point() -> str:
    """A string of two free nodes whose end a muscle pulls toward its origin, and nothing
    that holds it: the pull F (x - o)/|x - o| has no zero near which Newton converges (it
    is F in magnitude everywhere but at o itself), so the solve cannot meet 1e-6 N."""
    return json.dumps({
        "schema": "extensor-scene/1",
        "kappa": 1000.0,
        "nodes": [
            {"name": "a", "position": [0.0, 0.0, 0.0], "fixed": False},
            {"name": "b", "position": [1.0, 0.3, 0.0], "fixed": False},
        ],
        "elements": [{"structure": "s", "a": 0, "b": 1, "rest_length": 1.0, "stiffness": 10.0}],
        "obstacles": [],
        "contacts": [],
        "loads": [{"muscle": "M", "node": 1, "force": 2.0, "origin": [5.0, 0.0, 0.0]}],
    })


def test_a_solve_that_does_not_converge_raises_not_converged():
    scene = extensor.Scene.from_json(two_nodes_pulled_to_a_point())
    with pytest.raises(extensor.NotConverged) as caught:
        scene.solve()
    e = caught.value
    assert isinstance(e, RuntimeError)
    assert "equilibrium not found" in str(e)
    assert e.node in ("a", "b")
    assert e.residual_n > e.tolerance_n == 1e-6
    assert e.max_residual_n == e.residual_n
    assert e.iterations > 0 and e.termination


def test_a_bad_method_is_refused():
    with pytest.raises(ValueError, match='method "bfgs"'):
        extensor.Model.load("demo").scene("extension").solve(method="bfgs")
