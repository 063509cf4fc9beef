# Generates, with R's own random numbers, a response log of the design of the thesis's
# experiment II (one mixed session; visual conditions ground_truth, tex_lin, tex_cst, la_lin;
# SNR -24, -18, 0 dB; a McGurk stimulus aba-aga per condition and SNR) and derives, with base R
# only, what plavis must compute from it: McNemar's tests between every two conditions (pooled
# over SNRs and at each SNR; mcnemar.test with and without continuity correction, binom.test
# for the exact p, p.adjust(method = "holm") over each family), the McNemar tests of the McGurk
# stimulus, the per-participant identification rates and the two-factor repeated-measures
# ANOVA (aov with Error). The C++ tests (tests/analysis/paired_r_test.cc,
# tests/cli/analyze_test.cc) read both files and compare.
#
#   Rscript tests/r/paired_fixtures.R          (from the repository root)
#
# Output: tests/data/analysis-r/exp2-log.tsv (the log) and tests/data/analysis-r/exp2-expected.tsv,
# tab-separated lines that start with a keyword (numbers %.17g, NA when undefined):
#   mcnemar_pooled A B pairs a b c d unpaired_a unpaired_b chi2 p chi2_corrected p_corrected
#                  p_exact p_holm p_corrected_holm p_exact_holm
#   mcnemar_snr    SNR A B (the same columns)       Holm within each SNR
#   mcgurk_mcnemar SNR A B (the same columns)       aba-aga, success = audio b; Holm per SNR
#   compare_snr    SNR A B (the same columns)       ground_truth vs tex_lin, Holm over the SNRs
#   rate           participant condition SNR n correct
#   anova          effect df df_error F p
#
# Pairing (docs/ANALYSIS.md): two trials of the same participant, vowel, audio and video
# consonants and SNR, one in each condition; the k-th presentation in A with the k-th in B in
# the order of the log; presentations without a partner are counted as unpaired. The log has
# such cases on purpose: 6 trials of P02 are missing, P03 saw 3 tex_lin stimuli twice and
# P05 the McGurk stimulus twice in la_lin; every participant starts with 4 practice trials,
# which the analysis leaves out.

args <- commandArgs(trailingOnly = FALSE)
script <- sub("^--file=", "", args[grep("^--file=", args)])
root <- normalizePath(file.path(dirname(script), "..", ".."))
out.dir <- file.path(root, "tests", "data", "analysis-r")
dir.create(out.dir, showWarnings = FALSE, recursive = TRUE)

set.seed(20050704)
conditions <- c("ground_truth", "tex_lin", "tex_cst", "la_lin")
snrs <- c(-24, -18, 0)
vowels <- c("a", "i", "u")
consonants <- c("b", "d", "g", "v", "z", "Z", "R", "l", "m", "n")
participants <- sprintf("P%02d", 1:9)
s50 <- c(ground_truth = -19, tex_lin = -20, tex_cst = -18, la_lin = -21)

design <- expand.grid(consonant = consonants, vowel = vowels, snr = snrs, condition = conditions,
                      stringsAsFactors = FALSE)
design$video <- design$consonant
mcgurk <- expand.grid(snr = snrs, condition = conditions, stringsAsFactors = FALSE)
design <- rbind(design, data.frame(consonant = "b", vowel = "a", snr = mcgurk$snr,
                                   condition = mcgurk$condition, video = "g"))

answer <- function(d, offset) {
  z <- (d$snr - s50[d$condition]) / 6 + offset
  p <- 0.1 + 0.87 / (1 + exp(-z))
  p[d$video != d$consonant] <- 0.45
  ok <- runif(nrow(d)) < p
  wrong <- vapply(d$consonant, function(c) sample(setdiff(consonants, c), 1), "")
  ifelse(ok, d$consonant, wrong)
}

rows <- list()
for (k in seq_along(participants)) {
  d <- design[sample(nrow(design)), ]
  if (participants[k] == "P03") {  # three tex_lin stimuli presented a second time
    extra <- d[d$condition == "tex_lin" & d$video == d$consonant, ][1:3, ]
    d <- rbind(d, extra)[sample(nrow(d) + 3), ]
  }
  if (participants[k] == "P05") {  # the McGurk stimulus twice in la_lin at -18 dB
    extra <- d[d$condition == "la_lin" & d$video != d$consonant & d$snr == -18, ]
    d <- rbind(d, extra)[sample(nrow(d) + 1), ]
  }
  if (participants[k] == "P02") d <- d[-sample(nrow(d), 6), ]  # six trials never answered
  d$response <- answer(d, rnorm(1, 0, 0.5))
  d$practice <- 0
  practice <- d[1:4, ]
  practice$practice <- 1
  practice$response <- answer(practice, 0)
  d <- rbind(practice, d)
  d$participant <- participants[k]
  d$trial <- seq_len(nrow(d)) - 1
  rows[[k]] <- d
}
log <- do.call(rbind, rows)
stim <- paste0(log$vowel, log$consonant, log$vowel, "_", log$vowel, log$video, log$vowel, "_",
               sprintf("%+ddB", log$snr))
out <- data.frame(participant = log$participant, session = "s1", block = 0, trial = log$trial,
                  condition = log$condition, stimulus = stim, vowel = log$vowel,
                  audio_consonant = log$consonant, video_consonant = log$video,
                  snr_db = log$snr, response = log$response,
                  correct = as.integer(log$response == log$consonant),
                  rt_ms = round(runif(nrow(log), 500, 1500)), practice = log$practice,
                  presented_at = "", answered_at = "")
write.table(out, file.path(out.dir, "exp2-log.tsv"), sep = "\t", quote = FALSE,
            row.names = FALSE)

## ---- expected values ----------------------------------------------------------------------
scored <- out[out$practice == 0, ]
scored$order <- seq_len(nrow(scored))
scored$key <- paste(scored$participant, scored$vowel, scored$audio_consonant,
                    scored$video_consonant, scored$snr_db)
scored$success <- scored$response == scored$audio_consonant
# rank of each presentation among the same participant's presentations of the same stimulus in
# the same condition, in log order
scored$rank <- ave(scored$order, scored$key, scored$condition, FUN = function(o) rank(o))

f17 <- function(x) ifelse(is.na(x), "NA", trimws(formatC(x, digits = 17, format = "g")))
lines <- character(0)
emit <- function(...) lines <<- c(lines, paste(c(...), collapse = "\t"))

# McNemar of two conditions on the trials `d` (a data frame of one kind of trial).
mcnemar_row <- function(d, A, B) {
  x <- d[d$condition == A, ]; y <- d[d$condition == B, ]
  m <- merge(x, y, by = c("key", "rank"))
  a <- sum(m$success.x & m$success.y); b <- sum(m$success.x & !m$success.y)
  c <- sum(!m$success.x & m$success.y); dd <- sum(!m$success.x & !m$success.y)
  tab <- matrix(c(a, c, b, dd), 2, 2)  # rows: A correct/wrong, columns: B correct/wrong
  u <- suppressWarnings(mcnemar.test(tab, correct = FALSE))
  k <- suppressWarnings(mcnemar.test(tab, correct = TRUE))
  e <- if (b + c > 0) binom.test(b, b + c, p = 0.5)$p.value else 1
  list(counts = c(nrow(m), a, b, c, dd, nrow(x) - nrow(m), nrow(y) - nrow(m)),
       stat = c(unname(u$statistic), u$p.value, unname(k$statistic), k$p.value, e))
}
family <- function(tag, prefix, rows) {
  p <- sapply(rows, function(r) r$stat[2]); pc <- sapply(rows, function(r) r$stat[4])
  pe <- sapply(rows, function(r) r$stat[5])
  holm <- function(v) { w <- ifelse(is.na(v), 1, v); h <- p.adjust(w, "holm"); h[is.na(v)] <- NA; h }
  hp <- holm(p); hpc <- holm(pc); hpe <- holm(pe)
  for (i in seq_along(rows)) {
    emit(tag, prefix[[i]], f17(rows[[i]]$counts), f17(rows[[i]]$stat), f17(hp[i]), f17(hpc[i]),
         f17(hpe[i]))
  }
}
pairs <- combn(conditions, 2)
congruent <- scored[scored$video_consonant == scored$audio_consonant, ]
incongruent <- scored[scored$video_consonant != scored$audio_consonant, ]
pooled <- lapply(seq_len(ncol(pairs)), function(i) mcnemar_row(congruent, pairs[1, i], pairs[2, i]))
family("mcnemar_pooled", lapply(seq_len(ncol(pairs)), function(i) pairs[, i]), pooled)
for (s in snrs) {
  at <- congruent[congruent$snr_db == s, ]
  rows <- lapply(seq_len(ncol(pairs)), function(i) mcnemar_row(at, pairs[1, i], pairs[2, i]))
  family("mcnemar_snr", lapply(seq_len(ncol(pairs)), function(i) c(s, pairs[, i])), rows)
  atm <- incongruent[incongruent$snr_db == s, ]
  rows <- lapply(seq_len(ncol(pairs)), function(i) mcnemar_row(atm, pairs[1, i], pairs[2, i]))
  family("mcgurk_mcnemar", lapply(seq_len(ncol(pairs)), function(i) c(s, pairs[, i])), rows)
}

# `plavis analyze compare LOG --conditions ground_truth,tex_lin --by snr_db`: one family of the
# three SNR tests of that pair.
rows <- lapply(snrs, function(s) mcnemar_row(congruent[congruent$snr_db == s, ], "ground_truth",
                                             "tex_lin"))
family("compare_snr", lapply(snrs, function(s) c(s, "ground_truth", "tex_lin")), rows)

# Per-participant identification rates and the repeated-measures ANOVA (%), congruent trials.
rates <- aggregate(cbind(n = 1, correct = congruent$success) ~ participant + condition + snr_db,
                   data = congruent, FUN = sum)
for (i in seq_len(nrow(rates))) {
  emit("rate", rates$participant[i], rates$condition[i], f17(rates$snr_db[i]), f17(rates$n[i]),
       f17(rates$correct[i]))
}
rates$y <- 100 * rates$correct / rates$n
rates$participant <- factor(rates$participant)
rates$condition <- factor(rates$condition, levels = conditions)
rates$snr <- factor(rates$snr_db)
fit <- summary(aov(y ~ condition * snr + Error(participant / (condition * snr)), data = rates))
for (st in list(c("Error: participant:condition", "condition"),
                c("Error: participant:snr", "snr"),
                c("Error: participant:condition:snr", "condition:snr"))) {
  t <- fit[[st[1]]][[1]]
  rn <- trimws(rownames(t))
  e <- t[rn == st[2], ]; r <- t[rn == "Residuals", ]
  emit("anova", st[2], f17(e$Df), f17(r$Df), f17(e$`F value`), f17(e$`Pr(>F)`))
}
writeLines(lines, file.path(out.dir, "exp2-expected.tsv"))
cat("wrote", file.path(out.dir, "exp2-log.tsv"), "and exp2-expected.tsv:", length(lines),
    "lines\n")
