#!/usr/bin/env python3
"""Reference values for crates/stats/tests/stats/noncentral_f.rs: the noncentral F
distribution's CDF and survival function from scipy (scipy.stats.ncf, which evaluates
Boost.Math's non_central_f), on the grid that scripts/reference/repeated_measures.R
evaluates with R's pf(q, df1, df2, ncp).

R's pf with ncp sums its series to an absolute error of 1e-9 (pnbeta's errmax), so it
agrees with scipy to ~1e-9 in the body and not at all far in the lower tail (at
pf(8, 2, 118, 300) it prints 7.2e-43 where scipy gives 1.726e-38); the tests hold scipy's
digits to 1e-11 relative and R's to 1e-9 absolute.

Written for Python 3.11 with scipy 1.17.1 (pip install scipy==1.17.1). Prints repr(), the
shortest decimal that reads back as the same double.

    python3 scripts/reference/noncentral_f.py
"""

import scipy
from scipy.stats import f, ncf

GRID = [
    (1.5, 3, 12, 0.0),
    (1.5, 3, 12, 2.5),
    (4.0, 2, 18, 10.0),
    (0.2, 6, 708, 1.0),
    (3.2, 3, 177, 40.0),
    (8.0, 2, 118, 300.0),
    (2.5, 6, 354, 0.5),
    (25.0, 5, 10, 100.0),
    (1.2, 1, 9, 0.01),
]

print("# scipy", scipy.__version__)
print("# q, df1, df2, ncp, lower, upper")
for q, d1, d2, ncp in GRID:
    # ncf needs ncp > 0; at 0 it is the central F.
    dist = f(d1, d2) if ncp == 0 else ncf(d1, d2, ncp)
    print(q, d1, d2, ncp, repr(float(dist.cdf(q))), repr(float(dist.sf(q))), sep=", ")
