# Reference values for crates/stats/tests: the two-way ANOVAs of anova_published.rs and the
# type-7 percentiles of percentiles.rs, from R.
#
# Written for R 4.2.2 (Debian's r-base-core 4.2.2.20221110; see README.md beside this file),
# base R only. Prints each number with 17 significant digits (enough to read back the same
# double; the tests hold the shortest such decimal, which may have fewer digits) and then
# the tables as `print(summary(aov(...)))` shows them with default options, which
# anova_published.rs compares character for character (run it in a UTF-8 locale for the
# quotes of the significance codes).
#
#     Rscript scripts/reference/reference.R

cat("#", R.version.string, "\n\n")

# R's own copy of the data set (datasets package), in the order the tests hold it: wool A
# then B, tension L, M, H within each, 9 looms per cell.
data(warpbreaks)
stopifnot(all(warpbreaks$wool == rep(c("A", "B"), each = 27)),
          all(warpbreaks$tension == rep(rep(c("L", "M", "H"), each = 9), 2)))

# Montgomery, Design and Analysis of Experiments, Example 5.1 (Table 5.1): battery life (h),
# material type 1-3 x temperature 15/70/125 F, 4 per cell, material-major.
battery <- data.frame(
  y = c(130, 155, 74, 180, 34, 40, 80, 75, 20, 70, 82, 58,
        150, 188, 159, 126, 136, 122, 106, 115, 25, 70, 58, 45,
        138, 110, 168, 160, 174, 120, 150, 139, 96, 104, 82, 60),
  material = factor(rep(c("1", "2", "3"), each = 12), levels = c("1", "2", "3")),
  temperature = factor(rep(rep(c("15", "70", "125"), each = 4), 3),
                       levels = c("15", "70", "125")))

# study_shape_matches_statsmodels_and_r's data, in the test's loop order (k, then posture,
# then bundle) and order of operations; factor levels in the order the test lists them.
bundles <- c("ui_medial", "ri_medial", "ue_lateral", "re_lateral")
postures <- c("extension", "mid-flexion", "flexion")
study <- expand.grid(i = 0:3, j = 0:2, k = 0:59)
study$y <- with(study, 0.8 + 0.02 * i + 0.05 * j + 0.004 * i * j +
                  0.05 * sin(k * 1.3 + i * 0.7 + j * 0.4) + 0.03 * cos((k * k) * 0.37))
study$bundle <- factor(bundles[study$i + 1], levels = bundles)
study$posture <- factor(postures[study$j + 1], levels = postures)

# 17 significant digits; NA for the residual row's F and p.
g17 <- function(x) ifelse(is.na(x), "NA", sprintf("%.17g", x))

show_numbers <- function(name, fit) {
  t <- summary(fit)[[1]]
  cat("#", name, "\n# term, df, sum_sq, mean_sq, F, p\n")
  for (r in seq_len(nrow(t))) {
    cat(trimws(rownames(t)[r]),
        g17(c(t[r, "Df"], t[r, "Sum Sq"], t[r, "Mean Sq"], t[r, "F value"],
              t[r, "Pr(>F)"])),
        sep = ", ")
    cat("\n")
  }
  cat("\n")
}

fits <- list(
  warpbreaks = aov(breaks ~ wool * tension, data = warpbreaks),
  battery = aov(y ~ material * temperature, data = battery),
  `study shape` = aov(y ~ bundle * posture, data = study))
for (name in names(fits)) show_numbers(name, fits[[name]])

for (name in names(fits)) {
  cat("# print(summary(aov(...))):", name, "\n")
  print(summary(fits[[name]]))
  cat("\n")
}

cat("# percentiles: quantile(d, q, type = 7)\n")
d <- c(3.2, -1.5, 7.25, 0.1, 7.25, 2.0, 11.0, -4.75, 0.3)
for (q in c(0.05, 0.1, 0.25, 0.5, 0.9, 0.95)) {
  cat("D q=", q, ": ", g17(quantile(d, q, type = 7, names = FALSE)), "\n", sep = "")
}
x <- sin(0:59 * 1.7) * 3 + 5
for (q in c(0.05, 0.5, 0.95)) {
  cat("sin(1.7 k) * 3 + 5, k = 0..59, q=", q, ": ",
      g17(quantile(x, q, type = 7, names = FALSE)), "\n", sep = "")
}
cat("[1.0, 2.0] q=0.3:", g17(quantile(c(1, 2), 0.3, type = 7, names = FALSE)), "\n")
cat("[0.1, 0.7] q=0.05:", g17(quantile(c(0.1, 0.7), 0.05, type = 7, names = FALSE)), "\n")
