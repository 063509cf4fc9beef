# Independent derivation (base R 4.2.2, no extra packages) of the expected values of
# tests/analysis/stat_tests_test.cc: McNemar, exact binomial, repeated-measures ANOVA with
# Greenhouse-Geisser epsilon, paired t-test, Holm adjustment, chi-squared upper tail.
# Run from the project root:  Rscript tests/r/stat_tests.R
# Every number is printed with 15 significant digits; the C++ test pastes them as literals.
options(digits = 15, warn = 1)
f15 <- function(x) trimws(formatC(x, digits = 15, format = "g"))
say <- function(label, ...) cat(label, paste(f15(unlist(list(...))), collapse = " "), "\n")

## ---- McNemar ---------------------------------------------------------------------------------
# A paired 2x2 table with discordant cells a (x correct, y wrong) and b (the reverse); the
# concordant cells do not enter the statistic. Columns printed: chi2 p chi2_corrected
# p_corrected p_exact.
mcnemar_case <- function(a, b, concordant = c(7, 9)) {
  tab <- matrix(c(concordant[1], b, a, concordant[2]), 2, 2)  # tab[1,2] = a, tab[2,1] = b
  u <- mcnemar.test(tab, correct = FALSE)
  k <- mcnemar.test(tab, correct = TRUE)
  e <- binom.test(b, a + b, p = 0.5)  # two-sided exact test
  say(sprintf("mcnemar a=%g b=%g: chi2 p chi2c pc p_exact =", a, b),
      u$statistic, u$p.value, k$statistic, k$p.value, e$p.value)
}
mcnemar_case(4, 0)   # the thesis's check: chi2(1) = 4.00, p = 0.046
mcnemar_case(12, 5)
mcnemar_case(30, 45)
mcnemar_case(3, 3)   # a = b: R applies no continuity correction (statistic 0), exact p = 1
mcnemar_case(1, 0)

# McNemar from paired binary outcomes.
px <- c(1, 1, 0, 1, 1, 1, 0, 1, 1, 0, 1, 1, 1, 0, 1) == 1
py <- c(0, 1, 0, 0, 1, 0, 1, 0, 1, 0, 0, 1, 0, 0, 1) == 1
cat("paired a =", sum(px & !py), "b =", sum(!px & py), "\n")
up <- mcnemar.test(factor(px, c(TRUE, FALSE)), factor(py, c(TRUE, FALSE)), correct = FALSE)
say("mcnemar paired: chi2 p =", up$statistic, up$p.value)

## ---- Repeated-measures ANOVA -----------------------------------------------------------------
# Orthonormal Helmert-type contrasts of k levels (k x (k-1), columns orthonormal, orthogonal to
# the unit vector).
helmert <- function(k) { H <- contr.helmert(k); sweep(H, 2, sqrt(colSums(H^2)), "/") }
# Greenhouse-Geisser epsilon from the sample covariance S of the contrast scores Y %*% C.
gg_explicit <- function(Y, C) {
  S <- cov(Y %*% C)
  sum(diag(S))^2 / (ncol(C) * sum(diag(S %*% S)))
}
# Second route to epsilon: R's own multivariate code, stats:::sphericity on the SSD of an mlm
# (the epsilon that anova.mlm(test = "Spherical") prints and uses for its "G-G Pr" column).
gg_mlm <- function(Y, M, X, idata) {
  fit <- lm(Y ~ 1)
  Mm <- model.matrix(M, idata); Xm <- model.matrix(X, idata)
  Tm <- stats:::Thin.row(stats:::proj.matrix(Mm) - stats:::proj.matrix(Xm))
  a <- anova(fit, M = M, X = X, idata = idata, test = "Spherical")
  list(eps = stats:::sphericity(SSD(fit), T = Tm)$GG.eps, F = a[1, "F"], p_gg = a[1, "G-G Pr"])
}
# F, dfs, SS and p of one stratum of summary(aov(... + Error(subject/...))).
stratum <- function(sfit, stratum_name, term) {
  t <- sfit[[stratum_name]][[1]]
  rn <- trimws(rownames(t))
  e <- t[rn == term, ]; r <- t[rn == "Residuals", ]
  list(df = e$Df, df_err = r$Df, ss = e$`Sum Sq`, ss_err = r$`Sum Sq`, F = e$`F value`,
       p = e$`Pr(>F)`)
}
report_effect <- function(label, st, eps, mlm) {
  stopifnot(abs(eps - mlm$eps) < 1e-9, abs(st$F - mlm$F) < 1e-9 * st$F)
  p_gg <- pf(st$F, st$df * eps, st$df_err * eps, lower.tail = FALSE)
  stopifnot(abs(p_gg - mlm$p_gg) < 1e-9)
  cat(label, ": df =", st$df, "df_err =", st$df_err, "\n")
  say(paste0("  ", label, " ss ss_err F p eta2 =", ""), st$ss, st$ss_err, st$F, st$p,
      st$ss / (st$ss + st$ss_err))
  say(paste0("  ", label, " gg_eps p_gg ="), eps, p_gg)
}

# Design 1: 6 subjects x A (3 levels) x B (2 levels); columns a1b1 a1b2 a2b1 a2b2 a3b1 a3b2
# (B varies fastest, as WithinSubjectData).
Y2 <- matrix(c(
  0.62, 0.70, 0.55, 0.71, 0.40, 0.66,
  0.71, 0.74, 0.60, 0.69, 0.52, 0.70,
  0.55, 0.69, 0.48, 0.68, 0.31, 0.59,
  0.80, 0.83, 0.77, 0.79, 0.58, 0.81,
  0.66, 0.72, 0.52, 0.75, 0.45, 0.63,
  0.59, 0.78, 0.50, 0.66, 0.38, 0.72), nrow = 6, byrow = TRUE)
n2 <- nrow(Y2)
long2 <- data.frame(y = as.vector(t(Y2)),
                    subject = factor(rep(seq_len(n2), each = 6)),
                    A = factor(rep(rep(c("a1", "a2", "a3"), each = 2), n2)),
                    B = factor(rep(c("b1", "b2"), 3 * n2)))
s2 <- summary(aov(y ~ A * B + Error(subject / (A * B)), data = long2))
idata2 <- data.frame(A = factor(rep(1:3, each = 2)), B = factor(rep(1:2, 3)))
HA <- helmert(3); HB <- helmert(2)
CA <- kronecker(HA, matrix(1 / sqrt(2), 2, 1))
CB <- kronecker(matrix(1 / sqrt(3), 3, 1), HB)
CAB <- kronecker(HA, HB)
cat("design 3x2, 6 subjects\n")
report_effect("A", stratum(s2, "Error: subject:A", "A"), gg_explicit(Y2, CA),
              gg_mlm(Y2, ~A, ~1, idata2))
report_effect("B", stratum(s2, "Error: subject:B", "B"), gg_explicit(Y2, CB),
              gg_mlm(Y2, ~B, ~1, idata2))
report_effect("A:B", stratum(s2, "Error: subject:A:B", "A:B"), gg_explicit(Y2, CAB),
              gg_mlm(Y2, ~A + B + A:B, ~A + B, idata2))

# Design 2: 8 subjects x one factor of 4 levels, variances growing with the level.
Y1 <- matrix(c(
  12, 15, 19, 30,
  10, 14, 15, 22,
  14, 13, 20, 35,
   9, 12, 14, 18,
  11, 16, 22, 33,
  13, 15, 17, 21,
   8, 11, 16, 27,
  15, 17, 21, 24), nrow = 8, byrow = TRUE)
n1 <- nrow(Y1)
long1 <- data.frame(y = as.vector(t(Y1)), subject = factor(rep(seq_len(n1), each = 4)),
                    snr = factor(rep(c("s1", "s2", "s3", "s4"), n1)))
s1 <- summary(aov(y ~ snr + Error(subject / snr), data = long1))
idata1 <- data.frame(snr = factor(1:4))
# Third route for the one-factor epsilon: Box's (1954) formula on the double-centred covariance
# matrix of the cells (the original Greenhouse-Geisser definition).
V <- cov(Y1); k <- ncol(V)
Vdc <- V - outer(rowMeans(V), rep(1, k)) - outer(rep(1, k), colMeans(V)) + mean(V)
eps_box <- sum(diag(Vdc))^2 / ((k - 1) * sum(Vdc^2))
eps1 <- gg_explicit(Y1, helmert(4))
stopifnot(abs(eps1 - eps_box) < 1e-12)
cat("design 1 factor x 4 levels, 8 subjects\n")
report_effect("snr", stratum(s1, "Error: subject:snr", "snr"), eps1,
              gg_mlm(Y1, ~snr, ~1, idata1))

# Design 3: 2 subjects x 3 levels, the smallest design (epsilon = 1/(k-1) = 0.5, S has rank 1).
Y3 <- matrix(c(1, 2, 4,
               2, 2, 5), nrow = 2, byrow = TRUE)
long3 <- data.frame(y = as.vector(t(Y3)), subject = factor(rep(1:2, each = 3)),
                    A = factor(rep(c("x", "y", "z"), 2)))
s3 <- summary(aov(y ~ A + Error(subject / A), data = long3))
st3 <- stratum(s3, "Error: subject:A", "A")
eps3 <- gg_explicit(Y3, helmert(3))
cat("design 1 factor x 3 levels, 2 subjects\n")
say("  A ss ss_err F p gg_eps p_gg =", st3$ss, st3$ss_err, st3$F, st3$p, eps3,
    pf(st3$F, st3$df * eps3, st3$df_err * eps3, lower.tail = FALSE))

## ---- Paired t-test ---------------------------------------------------------------------------
tx <- c(0.71, 0.64, 0.80, 0.55, 0.68, 0.77, 0.59, 0.73, 0.66, 0.70)
ty <- c(0.62, 0.60, 0.71, 0.57, 0.61, 0.69, 0.52, 0.70, 0.58, 0.66)
tt <- t.test(tx, ty, paired = TRUE)
say("t.test paired: mean_diff t df p ci_low ci_high =", tt$estimate, tt$statistic,
    tt$parameter, tt$p.value, tt$conf.int[1], tt$conf.int[2])
tt2 <- t.test(c(1, 2, 3), c(1.5, 1, 4), paired = TRUE)
say("t.test paired n=3: mean_diff t df p ci_low ci_high =", tt2$estimate, tt2$statistic,
    tt2$parameter, tt2$p.value, tt2$conf.int[1], tt2$conf.int[2])

## ---- Holm ------------------------------------------------------------------------------------
hp <- c(0.01, 0.04, 0.03, 0.005, 0.2, 0.04, 0.5)
say("p.adjust holm:", p.adjust(hp, method = "holm"))
say("p.adjust holm (cummax):", p.adjust(c(0.02, 0.001, 0.019), method = "holm"))
say("p.adjust holm (capped at 1):", p.adjust(c(0.4, 0.6, 0.35), method = "holm"))

## ---- Chi-squared upper tail ------------------------------------------------------------------
say("pchisq upper (3.84,1) (10,4) (0.5,2.5) (150,3):",
    pchisq(3.84, 1, lower.tail = FALSE), pchisq(10, 4, lower.tail = FALSE),
    pchisq(0.5, 2.5, lower.tail = FALSE), pchisq(150, 3, lower.tail = FALSE))
