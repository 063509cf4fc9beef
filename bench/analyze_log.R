# The base-R equivalent of the core of `plavis analyze log`, for the speed comparison of
# docs/BENCHMARKS.md: read the tidy TSV, drop practice and incongruent (McGurk) trials, build the
# confusion table of every condition × SNR and its relative transmitted information T (eq. 5.8).
# Usage: Rscript bench/analyze_log.R LOG.tsv
args <- commandArgs(trailingOnly = TRUE)
d <- read.delim(args[1], colClasses = "character", quote = "", comment.char = "",
                na.strings = character(0))
d <- d[d$practice != "1" & (d$video_consonant == "" | d$video_consonant == d$audio_consonant), ]
relT <- function(M) {
  P <- M / sum(M); ps <- rowSums(P); pr <- colSums(P)
  nz <- P > 0
  sum(P[nz] * log2((P / outer(ps, pr))[nz])) / -sum(ps[ps > 0] * log2(ps[ps > 0]))
}
labels <- sort(unique(c(d$audio_consonant, d$response)))
for (key in split(seq_len(nrow(d)), list(d$condition, d$snr_db), drop = TRUE)) {
  M <- table(factor(d$audio_consonant[key], labels), factor(d$response[key], labels))
  cat(d$condition[key[1]], d$snr_db[key[1]], sum(M), sum(diag(M)) / sum(M), relT(M), "\n")
}
