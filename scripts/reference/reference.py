#!/usr/bin/env python3
"""Reference values for crates/stats/tests: the two-way ANOVAs of anova_published.rs
(statsmodels) and the type-7 percentiles of percentiles.rs (numpy).

Written for Python 3.11 with numpy 2.4.6, pandas 3.1.2 and statsmodels 0.15.0 (see
README.md beside this file). Prints every value with repr(), the shortest decimal that
reads back as the same double, which is how the Rust tests write their literals.

    python3 scripts/reference/reference.py
"""

import math

import numpy as np
import pandas as pd
import statsmodels
from statsmodels.formula.api import ols
from statsmodels.stats.anova import anova_lm

# R's `warpbreaks` (datasets package), in R's order: wool A then B, tension L, M, H
# within each, 9 looms per cell (crates/stats/tests/stats/common.rs, WARPBREAKS).
WARPBREAKS = [
    26, 30, 54, 25, 70, 52, 51, 26, 67,  # A L
    18, 21, 29, 17, 12, 18, 35, 30, 36,  # A M
    36, 21, 24, 18, 10, 43, 28, 15, 26,  # A H
    27, 14, 29, 19, 29, 31, 41, 20, 44,  # B L
    42, 26, 19, 16, 39, 28, 21, 39, 29,  # B M
    20, 21, 24, 17, 13, 15, 15, 16, 28,  # B H
]

# Montgomery, Design and Analysis of Experiments, Example 5.1 (Table 5.1): battery life
# (h), material type 1-3 x temperature 15/70/125 F, 4 per cell, material-major (BATTERY).
BATTERY = [
    130, 155, 74, 180, 34, 40, 80, 75, 20, 70, 82, 58,  # type 1
    150, 188, 159, 126, 136, 122, 106, 115, 25, 70, 58, 45,  # type 2
    138, 110, 168, 160, 174, 120, 150, 139, 96, 104, 82, 60,  # type 3
]

# The percentile data of percentiles.rs (D).
D = [3.2, -1.5, 7.25, 0.1, 7.25, 2.0, 11.0, -4.75, 0.3]


def warpbreaks():
    wool = ["A" if k < 27 else "B" for k in range(54)]
    tension = [["L", "M", "H"][(k // 9) % 3] for k in range(54)]
    return pd.DataFrame({"y": [float(v) for v in WARPBREAKS], "A": wool, "B": tension})


def battery():
    material = [["1", "2", "3"][k // 12] for k in range(36)]
    temperature = [["15", "70", "125"][(k // 4) % 3] for k in range(36)]
    return pd.DataFrame({"y": [float(v) for v in BATTERY], "A": material, "B": temperature})


def study_shape():
    """study_shape_matches_statsmodels_and_r's data, evaluated in the test's order of
    operations (math.sin/cos: the C library's, as Rust's f64::sin/cos on Linux)."""
    bundles = ["ui_medial", "ri_medial", "ue_lateral", "re_lateral"]
    postures = ["extension", "mid-flexion", "flexion"]
    y, a, b = [], [], []
    for k in range(60):
        for j, posture in enumerate(postures):
            for i, bundle in enumerate(bundles):
                kf, fi, fj = float(k), float(i), float(j)
                y.append(
                    0.8
                    + 0.02 * fi
                    + 0.05 * fj
                    + 0.004 * fi * fj
                    + 0.05 * math.sin(kf * 1.3 + fi * 0.7 + fj * 0.4)
                    + 0.03 * math.cos(float(k * k) * 0.37)
                )
                a.append(bundle)
                b.append(posture)
    return pd.DataFrame({"y": y, "A": a, "B": b})


def anova(name, df):
    table = anova_lm(ols("y ~ C(A)*C(B)", df).fit(), typ=2)
    print(f"# {name}: anova_lm(ols('y ~ C(A)*C(B)', df).fit(), typ=2)")
    print("# term, df, sum_sq, mean_sq, F, p")
    labels = {"C(A)": "A", "C(B)": "B", "C(A):C(B)": "A:B", "Residual": "Residuals"}
    for term, row in table.iterrows():
        ss, dof = float(row["sum_sq"]), float(row["df"])
        f, p = float(row["F"]), float(row["PR(>F)"])
        f, p = (None, None) if math.isnan(f) else (f, p)
        print(f"{labels[term]}, {dof!r}, {ss!r}, {ss / dof!r}, {f!r}, {p!r}")
    print()


def main():
    print(f"# numpy {np.__version__}, pandas {pd.__version__}, statsmodels {statsmodels.__version__}")
    print()
    anova("warpbreaks", warpbreaks())
    anova("battery", battery())
    anova("study shape", study_shape())

    print("# percentiles: np.quantile(d, q), default method='linear' (type 7)")
    for q in [0.05, 0.1, 0.25, 0.5, 0.9, 0.95]:
        print(f"D q={q!r}: {float(np.quantile(D, q))!r}")
    x = [math.sin(k * 1.7) * 3.0 + 5.0 for k in range(60)]
    for q, v in zip([0.05, 0.5, 0.95], np.quantile(x, [0.05, 0.5, 0.95])):
        print(f"sin(1.7 k) * 3 + 5, k = 0..59, q={q!r}: {float(v)!r}")
    print(f"[1.0, 2.0] q=0.3: {float(np.quantile([1.0, 2.0], 0.3))!r}")
    print(f"[0.1, 0.7] q=0.05: {float(np.quantile([0.1, 0.7], 0.05))!r}")


if __name__ == "__main__":
    main()
