# Reference values for crates/stats/tests/stats/rm_*.rs and noncentral_f.rs: the
# repeated-measures ANOVAs (strata, Mauchly's test, Greenhouse-Geisser and Huynh-Feldt
# epsilons and corrected p-values), the paired contrasts with Holm's correction, the
# noncentral F distribution and the power of F tests, from base R.
#
# Written for R 4.2.2 (Debian's r-base-core 4.2.2.20221110; see README.md beside this file),
# base R only: aov with Error(), mauchly.test and anova.mlm(test = "Spherical") on an mlm,
# t.test(paired = TRUE), p.adjust(method = "holm"), pf with ncp, power.anova.test. Prints
# each number with 17 significant digits, then the strata as print(summary(aov(...)))
# shows them (run it in a UTF-8 locale for the quotes of the significance codes).
#
#     LC_ALL=C.UTF-8 Rscript scripts/reference/repeated_measures.R

cat("#", R.version.string, "\n\n")
g17 <- function(x) ifelse(is.na(x), "NA", sprintf("%.17g", x))
say <- function(label, x) cat(label, paste(g17(x), collapse = ", "), "\n")

# Maxwell and Delaney's reaction times (ms), 10 subjects x angle (0, 4, 8 degrees) x noise
# (absent, present), as R's own documentation transcribes them (?SSD, "Maxwell and
# Delaney, p. 497", lifted from Baron and Li's notes); columns deg0NA deg4NA deg8NA deg0NP
# deg4NP deg8NP.
reacttime <- matrix(c(
  420, 420, 480, 480, 600, 780,
  420, 480, 480, 360, 480, 600,
  480, 480, 540, 660, 780, 780,
  420, 540, 540, 480, 780, 900,
  540, 660, 540, 480, 660, 720,
  360, 420, 360, 360, 480, 540,
  480, 480, 600, 540, 720, 840,
  480, 600, 660, 540, 720, 900,
  540, 600, 540, 480, 720, 780,
  480, 420, 540, 540, 660, 780), ncol = 6, byrow = TRUE)
long <- function(m, levels_a, levels_b = NULL) {
  k <- ncol(m)
  d <- data.frame(y = as.vector(t(m)), subj = factor(rep(seq_len(nrow(m)), each = k)))
  if (is.null(levels_b)) {
    d$a <- factor(rep(levels_a, nrow(m)), levels = levels_a)
  } else {
    d$a <- factor(rep(rep(levels_a, length(levels_b)), nrow(m)), levels = levels_a)
    d$b <- factor(rep(rep(levels_b, each = length(levels_a)), nrow(m)), levels = levels_b)
  }
  d
}

strata <- function(name, fit) {
  cat("#", name, ": stratum, term, df, sum_sq, mean_sq, F, p\n")
  s <- summary(fit)
  for (st in names(s)) {
    t <- s[[st]][[1]]
    for (r in seq_len(nrow(t))) {
      cat(st, trimws(rownames(t)[r]),
          g17(c(t[r, "Df"], t[r, "Sum Sq"], t[r, "Mean Sq"],
                if ("F value" %in% names(t)) t[r, "F value"] else NA,
                if ("Pr(>F)" %in% names(t)) t[r, "Pr(>F)"] else NA)), sep = ", ")
      cat("\n")
    }
  }
  cat("\n")
}

# Mauchly's test as R computes it, and with the term's own p in Box's omega_2 (R's code
# has 3 * p there with p the number of cells).
mauchly_both <- function(label, mlm, M, X, idata) {
  m <- mauchly.test(mlm, M = M, X = X, idata = idata)
  a <- anova(mlm, M = M, X = X, idata = idata, test = "Spherical")
  # anova.mlm prints the epsilons rounded; stats:::sphericity gives them in full.
  eps <- stats:::sphericity(SSD(mlm), M = M, X = X, idata = idata)
  pp <- a[1, "num Df"]
  n <- mlm$df.residual
  logW <- log(m$statistic)
  rho <- 1 - (2 * pp^2 + pp + 2) / (6 * pp * n)
  z <- -n * rho * logW
  f <- pp * (pp + 1) / 2 - 1
  w2 <- (pp + 2) * (pp - 1) * (pp - 2) * (2 * pp^3 + 6 * pp^2 + 3 * pp + 2) /
    (288 * (n * pp * rho)^2)
  p_own <- pchisq(z, f, lower.tail = FALSE) +
    w2 * (pchisq(z, f + 4, lower.tail = FALSE) - pchisq(z, f, lower.tail = FALSE))
  say(paste(label, "W, chi-sq, df, R's p, p with the term's own p in omega_2:"),
      c(m$statistic, z, f, m$p.value, p_own))
  say(paste(label, "GG eps, HF eps, p, GG p, HF p:"),
      c(eps$GG.eps, eps$HF.eps, a[1, "Pr(>F)"], a[1, "G-G Pr"], a[1, "H-F Pr"]))
}

d <- long(reacttime, c("0", "4", "8"), c("absent", "present"))
names(d)[3:4] <- c("angle", "noise")
fit <- aov(y ~ angle * noise + Error(subj / (angle * noise)), data = d)
strata("Maxwell & Delaney reaction times", fit)
mlm <- lm(reacttime ~ 1)
idata <- data.frame(deg = gl(3, 1, 6), noise = gl(2, 3, 6))
mauchly_both("angle", mlm, M = ~ deg + noise, X = ~ noise, idata = idata)
mauchly_both("noise", mlm, M = ~ deg + noise, X = ~ deg, idata = idata)
mauchly_both("angle:noise", mlm, M = ~ deg * noise, X = ~ deg + noise, idata = idata)
cat("\n# print(summary(aov(y ~ angle * noise + Error(subj / (angle * noise))))):\n")
print(summary(fit))

# Paired contrasts: angle pairs within each noise level, then noise within each angle;
# one family for Holm. Difference = first level - second.
cat("\n# paired contrasts: within, first, second, mean difference, t, df, p, CI low, CI high\n")
rows <- list()
cell <- function(a, b) reacttime[, (b - 1) * 3 + a]
for (b in 1:2) for (i in 1:2) for (j in (i + 1):3)
  rows[[length(rows) + 1]] <- list(paste("noise", b), i, j, cell(i, b) - cell(j, b))
for (a in 1:3)
  rows[[length(rows) + 1]] <- list(paste("angle", a), 1, 2, cell(a, 1) - cell(a, 2))
ps <- c()
for (r in rows) {
  tt <- t.test(r[[4]], mu = 0)
  ps <- c(ps, tt$p.value)
  cat(r[[1]], r[[2]], r[[3]], g17(c(mean(r[[4]]), tt$statistic, tt$parameter, tt$p.value,
      tt$conf.int)), sep = ", ")
  cat("\n")
}
say("holm:", p.adjust(ps, method = "holm"))

# A one-way design: NCSS's repeated-measures example (Chapter 214, four drugs, five
# subjects; reaction times).
drugs <- matrix(c(30, 28, 16, 34,
                  14, 18, 10, 22,
                  24, 20, 18, 30,
                  38, 34, 20, 44,
                  26, 28, 14, 30), ncol = 4, byrow = TRUE)
dd <- long(drugs, c("1", "2", "3", "4"))
strata("\n# drugs (one-way)", aov(y ~ a + Error(subj / a), data = dd))
mlm1 <- lm(drugs ~ 1)
mauchly_both("drug", mlm1, M = ~ drug, X = ~ 1, idata = data.frame(drug = gl(4, 1)))

# The study's shape (crates/stats/tests/stats/anova_published.rs, study_shape_...): 60
# sets x 4 bundles x 3 postures, the sets as subjects.
bundles <- c("ui_medial", "ri_medial", "ue_lateral", "re_lateral")
postures <- c("extension", "mid-flexion", "flexion")
study <- expand.grid(i = 0:3, j = 0:2, k = 0:59)
study$y <- with(study, 0.8 + 0.02 * i + 0.05 * j + 0.004 * i * j +
                  0.05 * sin(k * 1.3 + i * 0.7 + j * 0.4) + 0.03 * cos((k * k) * 0.37))
study$bundle <- factor(bundles[study$i + 1], levels = bundles)
study$posture <- factor(postures[study$j + 1], levels = postures)
study$set <- factor(study$k)
strata("\n# study shape, sets as subjects",
       aov(y ~ bundle * posture + Error(set / (bundle * posture)), data = study))
wide <- t(sapply(0:59, function(k) study$y[study$k == k]))  # columns: bundle fastest
mlm2 <- lm(wide ~ 1)
idata2 <- data.frame(bundle = gl(4, 1, 12), posture = gl(3, 4, 12))
mauchly_both("study bundle", mlm2, M = ~ bundle + posture, X = ~ posture, idata = idata2)
mauchly_both("study posture", mlm2, M = ~ bundle + posture, X = ~ bundle, idata = idata2)
mauchly_both("study bundle:posture", mlm2, M = ~ bundle * posture, X = ~ bundle + posture,
             idata = idata2)

# The noncentral F distribution: pf(q, df1, df2, ncp), lower and upper tails.
cat("\n# pf: q, df1, df2, ncp, lower, upper\n")
for (a in list(c(1.5, 3, 12, 0), c(1.5, 3, 12, 2.5), c(4, 2, 18, 10), c(0.2, 6, 708, 1),
               c(3.2, 3, 177, 40), c(8, 2, 118, 300), c(2.5, 6, 354, 0.5),
               c(25, 5, 10, 100), c(1.2, 1, 9, 0.01))) {
  cat(g17(c(a, pf(a[1], a[2], a[3], a[4]), pf(a[1], a[2], a[3], a[4], lower.tail = FALSE))),
      sep = ", ")
  cat("\n")
}

# The power of a one-way between-subjects F test: power.anova.test computes
# pf(qf(1 - alpha, g - 1, (n - 1) g), g - 1, (n - 1) g, (g - 1) n between / within,
# lower.tail = FALSE).
cat("\n# power.anova.test: groups, n, between.var, within.var, sig.level, power\n")
for (a in list(c(4, 5, 1, 3, 0.05), c(3, 20, 0.2, 1, 0.001), c(4, 60, 0.05, 1, 0.001))) {
  pw <- power.anova.test(groups = a[1], n = a[2], between.var = a[3], within.var = a[4],
                         sig.level = a[5])$power
  cat(g17(c(a, pw)), sep = ", ")
  cat("\n")
}
cat("# power.anova.test(groups = 3, between.var = 0.2, within.var = 1, sig.level = 0.001, power = 0.9)$n:",
    g17(power.anova.test(groups = 3, between.var = 0.2, within.var = 1, sig.level = 0.001,
                         power = 0.9)$n), "\n")
