# Checks a run's repeated-measures ANOVA (DIR/stats/repeated_measures.json) against R: the
# strata of aov(... + Error(set / (bundle * posture))), the Greenhouse-Geisser and
# Huynh-Feldt epsilons (stats:::sphericity) and Mauchly's W of each load's bundle means.
# R reads no Parquet without packages, so write each load's rows as CSV first, e.g. with
# pandas and pyarrow:
#
#     python3 -c "import pandas as pd; d = pd.read_parquet('DIR/montecarlo/bundle_means.parquet');
#       [d[d.load_n == L].to_csv(f'/tmp/bm-{L}.csv', index=False, float_format='%.17g')
#        for L in d.load_n.unique()]"
#     Rscript scripts/reference/run_repeated_measures.R /tmp/bm-2.9.csv /tmp/bm-5.9.csv
#
# Written for R 4.2.2, base R only. Prints, per load and term, F, p, the epsilons and W with
# 15, 6, 12 and 10 significant digits, to set beside the JSON's `terms`. (Mauchly's p is
# R's, whose omega_2 term differs from ours for terms of more than 2 contrasts: see
# README.md.) On the study's run at aafbe22 every F agreed to 14 digits, the epsilons to 12
# and W to 10.

for (file in commandArgs(trailingOnly = TRUE)) {
  d <- read.csv(file)
  d$set <- factor(d$set_id)
  d$bundle <- factor(d$bundle, levels = unique(d$bundle))
  d$posture <- factor(d$posture, levels = unique(d$posture))
  load <- d$load_n[1]
  s <- summary(aov(mean_force_n ~ bundle * posture + Error(set / (bundle * posture)), data = d))
  for (st in names(s)) {
    t <- s[[st]][[1]]
    if ("F value" %in% names(t) && !is.na(t[1, "F value"]))
      cat(load, trimws(rownames(t)[1]), "F", sprintf("%.15g", t[1, "F value"]),
          "p", sprintf("%.6g", t[1, "Pr(>F)"]), "\n")
  }
  # One row per set, the cells with the bundle fastest (bundle levels 4, posture levels 3).
  d <- d[order(d$set_id, d$posture, d$bundle), ]
  nb <- nlevels(d$bundle)
  np <- nlevels(d$posture)
  wide <- t(sapply(split(d$mean_force_n, d$set_id), identity))
  mlm <- lm(wide ~ 1)
  idata <- data.frame(bundle = gl(nb, 1, nb * np), posture = gl(np, nb, nb * np))
  for (spec in list(list("bundle", ~ bundle + posture, ~ posture),
                    list("posture", ~ bundle + posture, ~ bundle),
                    list("bundle:posture", ~ bundle * posture, ~ bundle + posture))) {
    e <- stats:::sphericity(SSD(mlm), M = spec[[2]], X = spec[[3]], idata = idata)
    m <- mauchly.test(mlm, M = spec[[2]], X = spec[[3]], idata = idata)
    cat(load, spec[[1]], "GG", sprintf("%.12g", e$GG.eps), "HF", sprintf("%.12g", e$HF.eps),
        "W", sprintf("%.10g", m$statistic), "\n")
  }
}
