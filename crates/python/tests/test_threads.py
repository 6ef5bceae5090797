"""Solves released from the GIL run side by side in Python threads and give what one thread
gives, bit for bit; the Monte Carlo gives the same tables on one rayon thread as on all."""

import json
import os
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor

import pandas as pd
import extensor

POSTURES = ["extension", "mid-flexion", "flexion", [30, 60, 20]]


def solve(posture) -> str:
    model = extensor.Model.load("full")
    scene = model.scene(posture, muscles={"EDC": 2.9, "UI": 2.9, "RI": 2.9, "LU": 2.9})
    return scene.solve().to_json()


def test_threads_give_what_one_thread_gives():
    one = [solve(p) for p in POSTURES]
    with ThreadPoolExecutor(max_workers=4) as pool:
        many = list(pool.map(solve, POSTURES * 2))
    assert many == one * 2


def test_the_monte_carlo_does_not_depend_on_the_thread_count(tmp_path):
    from conftest import ROOT

    experiment = ROOT / "experiments/ci/montecarlo.json"
    here = extensor.monte_carlo(experiment=str(experiment), sets=2).bundle_means
    script = (
        "import extensor, sys\n"
        f"t = extensor.monte_carlo(experiment={str(experiment)!r}, sets=2).bundle_means\n"
        "t.to_parquet(sys.argv[1])\n"
    )
    out = tmp_path / "one_thread.parquet"
    env = dict(os.environ, RAYON_NUM_THREADS="1")
    subprocess.run([sys.executable, "-c", script, str(out)], env=env, check=True)
    pd.testing.assert_frame_equal(pd.read_parquet(out), here, check_exact=True)
