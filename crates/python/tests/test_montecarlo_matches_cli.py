"""A Monte Carlo of a few sets from Python is the CLI's, and so are its statistics.

`extensor.monte_carlo` and `cargo xtask montecarlo` of the same experiment, sets and seed
must give the same tables (read back from the CLI's Parquet with pyarrow), value for value
and dtype for dtype; `extensor.statistics` of those tables must give `cargo xtask stats`'s
ANOVA rows and percentile tables. Both sides draw each set's parameters from (seed, set), so
the comparison is exact.
"""

import json

import pandas as pd
import pytest
import extensor

SETS = 2


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    from conftest import ROOT, xtask

    out = tmp_path_factory.mktemp("mc")
    experiment = ROOT / "experiments/ci/montecarlo.json"
    xtask("montecarlo", "--experiment", experiment, "--sets", SETS, "--out", out)
    xtask("stats", "--out", out)
    mine = extensor.monte_carlo(experiment=str(experiment), sets=SETS)
    return out, mine


@pytest.mark.parametrize("table", ["fiber_forces", "bundle_means", "sets", "solves"])
def test_the_tables_are_the_clis_parquet(runs, table):
    out, mine = runs
    cli = pd.read_parquet(out / "montecarlo" / f"{table}.parquet")
    pd.testing.assert_frame_equal(getattr(mine, table), cli, check_exact=True)


def test_the_sets_are_solved(runs):
    _, mine = runs
    assert sorted(mine.bundle_means["set_id"].unique()) == list(range(SETS))
    assert mine.failures.empty
    assert (mine.solves["max_residual_n"] < 1e-6).all()


def test_the_statistics_are_the_clis(runs):
    out, mine = runs
    stats = extensor.statistics(mine.bundle_means, mine.fiber_forces)
    for table in ["fiber_percentiles", "bundle_percentiles"]:
        cli = pd.read_parquet(out / "stats" / f"{table}.parquet")
        pd.testing.assert_frame_equal(getattr(stats, table), cli, check_exact=True)
    rows = json.loads((out / "stats" / "anova.json").read_text())["rows"]
    cli = pd.DataFrame(rows)[["load_n", "term", "df", "sum_sq", "mean_sq", "f", "p"]]
    cli = cli.astype({"f": float, "p": float})
    pd.testing.assert_frame_equal(stats.anova, cli, check_exact=True)
