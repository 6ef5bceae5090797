"""The between-subjects two-way ANOVA on a DataFrame, against a published table.

Montgomery, D. C., Design and Analysis of Experiments (Wiley), Chapter 5, Example 5.1: the
battery design experiment, effective life (h) by material type (1-3) x temperature (15, 70,
125 F), 4 replicates. The book's ANOVA table: SS 10,683.72 / 39,118.72 / 9,613.78 /
18,230.75, df 2 / 2 / 4 / 27, F 7.91 / 28.97 / 3.56, P 0.0020 / < 0.0001 / 0.0186.
"""

import math

import pandas as pd
import pytest
import extensor

LIFE = [
    [[130, 155, 74, 180], [34, 40, 80, 75], [20, 70, 82, 58]],
    [[150, 188, 159, 126], [136, 122, 106, 115], [25, 70, 58, 45]],
    [[138, 110, 168, 160], [174, 120, 150, 139], [96, 104, 82, 60]],
]


def battery() -> pd.DataFrame:
    rows = []
    for m, by_temperature in enumerate(LIFE):
        for t, cell in zip([15, 70, 125], by_temperature):
            rows += [{"material": m + 1, "temperature": t, "life_h": y} for y in cell]
    return pd.DataFrame(rows)


def test_the_battery_table_is_montgomerys():
    table = extensor.anova(battery(), "life_h", ("material", "temperature"))
    assert list(table.columns) == ["term", "df", "sum_sq", "mean_sq", "f", "p"]
    assert list(table["term"]) == ["material", "temperature", "material:temperature", "residual"]
    assert list(table["df"]) == [2, 2, 4, 27]
    for got, book in zip(table["sum_sq"], [10683.72, 39118.72, 9613.78, 18230.75]):
        assert got == pytest.approx(book, abs=0.005)
    for got, book in zip(table["f"][:3], [7.91, 28.97, 3.56]):
        assert got == pytest.approx(book, abs=0.005)
    assert table["p"][0] == pytest.approx(0.0020, abs=0.00005)
    assert table["p"][1] < 0.0001
    assert table["p"][2] == pytest.approx(0.0186, abs=0.00005)
    assert math.isnan(table["f"][3]) and math.isnan(table["p"][3])


def test_a_missing_column_is_named():
    with pytest.raises(ValueError, match=r'no column "lifetime" \(it has material, temperature, life_h\)'):
        extensor.anova(battery(), "lifetime", ("material", "temperature"))


def test_an_unbalanced_design_is_refused():
    with pytest.raises(ValueError, match="anova"):
        extensor.anova(battery().iloc[1:], "life_h", ("material", "temperature"))
