# Independent derivation (base R) of the measures of the thesis's table 5.3 matrices
# (eq. 5.1-5.8, 5.12-5.13), used as expected values by tests/analysis/measures_test.cc.
# Run from the project root:  Rscript tests/r/measures.R
options(digits = 15)
read_thesis <- function(cond) {
  m <- as.matrix(read.delim(sprintf("tests/data/thesis/thesis-table5.3-%s.tsv", cond),
                            comment.char = "#", row.names = 1, check.names = FALSE))
  t(m)  # rows = stimulus, columns = response
}
plogp <- function(p) { p <- p[p > 0]; -sum(p * log2(p)) }
for (cond in c("nil", "natural", "plf")) {
  M <- read_thesis(cond)
  N <- sum(M)
  P <- M / N
  ps <- rowSums(P); pr <- colSums(P)
  Hs <- plogp(ps); Hr <- plogp(pr); HM <- plogp(P)
  eps <- 1 - sum(diag(M)) / N
  He <- -eps * log2(eps) - (1 - eps) * log2(1 - eps)
  ds <- 2^((HM - Hs - He) / eps)
  I <- sum(ifelse(P > 0, P * log2(P / outer(ps, pr)), 0))
  Tr <- I / Hs
  mr <- sum(colSums(M) > 0); msr <- sum(M > 0)
  Imm <- I + ((mr - 1) - (msr - 1)) / (2 * N * log(2))
  cat(sprintf("%s N=%.15g Hs=%.15g Hr=%.15g HM=%.15g eps=%.15g He=%.15g ds=%.15g I=%.15g T=%.15g Imm=%.15g Tmm=%.15g\n",
              cond, N, Hs, Hr, HM, eps, He, ds, I, Tr, Imm, Imm / Hs))
  S <- outer(seq_len(nrow(M)), seq_len(nrow(M)), Vectorize(function(i, j) sum(pmin(M[i, ], M[j, ]))))
  dimnames(S) <- list(rownames(M), rownames(M))
  if (cond == "plf") {
    cat("plf similarity (table 5.4):\n"); print(S)
    D <- 1 - S / max(S)
    cat(sprintf("plf D[b,v]=%.15g D[z,Z]=%.15g D[n,l]=%.15g\n", D["b", "v"], D["z", "Z"], D["n", "l"]))
  }
}

# Feature transmission (Miller & Nicely 1955): collapse the plf matrix over feature classes,
# with the classes written out here independently of corpora/data/consonants-fr.tsv.
M <- read_thesis("plf")
feature <- list(
  nasality = c(b = "oral", m = "nasal", v = "oral", d = "oral", n = "nasal", l = "oral",
               z = "oral", Z = "oral", g = "oral", R = "oral"),
  manner = c(b = "plosive", m = "nasal", v = "fricative", d = "plosive", n = "nasal",
             l = "lateral", z = "fricative", Z = "fricative", g = "plosive", R = "trill"),
  place = c(b = "bilabial", m = "bilabial", v = "labiodental", d = "alveolar", n = "alveolar",
            l = "alveolar", z = "alveolar", Z = "postalveolar", g = "velar", R = "uvular"))
relT <- function(C) {
  P <- C / sum(C); ps <- rowSums(P); pr <- colSums(P)
  I <- sum(ifelse(P > 0, P * log2(P / outer(ps, pr)), 0)); I / plogp(ps)
}
for (f in names(feature)) {
  cl <- feature[[f]][rownames(M)]
  C <- rowsum(t(rowsum(t(M), cl[colnames(M)])), cl[rownames(M)])  # sum responses, then stimuli
  cat(sprintf("plf feature %s T=%.15g\n", f, relT(C)))
}

# Pooled Sumby-Pollack R_vc (eq. 5.9) of natural and plf against nil.
Tof <- function(cond) relT(read_thesis(cond))
for (cond in c("natural", "plf")) {
  cat(sprintf("Rvc %s=%.15g\n", cond, (Tof(cond) - Tof("nil")) / (1 - Tof("nil"))))
}
