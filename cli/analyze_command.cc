// `plavis analyze ...`: each subcommand parses its options and calls the analysis library.
#include <malloc.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>

#include "analysis/comparison.h"
#include "analysis/confusion.h"
#include "analysis/features.h"
#include "analysis/hclust.h"
#include "analysis/json_text.h"
#include "analysis/measures.h"
#include "analysis/report.h"
#include "analysis/response_log.h"
#include "analysis/summary.h"
#include "analysis/synthetic_log.h"
#include "cli/command.h"
#include "cli/embedded.h"
#include "core/atomic_output.h"
#include "core/error.h"
#include "core/text.h"

namespace plavis::cli {
namespace {

using analysis::FeatureTable;
using core::Json;

constexpr const char* kDefaultInventory = "consonants-fr.tsv";

FeatureTable LoadInventory(const std::string& path) {
  if (!path.empty()) return FeatureTable::Read(path);
  const auto text = EmbeddedData(kDefaultInventory);
  return FeatureTable::Parse(*text, std::string("(embedded) corpora/data/") + kDefaultInventory);
}

analysis::ConfusionMatrix EmbeddedThesisTable(const std::string& condition) {
  const std::string key = "thesis-table5.3-" + condition + ".tsv";
  return analysis::ParseCountTable(*EmbeddedData(key), "(embedded) corpora/data/" + key,
                                   analysis::Orientation::kStimuliAsColumns);
}

void PrintJson(const Json& j) { std::cout << analysis::JsonText(j) << "\n"; }

std::string Fmt(const analysis::Measured& m, int decimals = 4) {
  return m.value ? core::Format("%.*f", decimals, *m.value) : "null (" + m.reason + ")";
}

// ---- analyze counts -------------------------------------------------------------------------

struct CountsArgs {
  std::string file;
  std::string stimuli = "columns";
  bool json = false;
};

void RunCounts(const CountsArgs& args) {
  const auto orientation = analysis::ParseOrientation(args.stimuli, "--stimuli");
  const analysis::ConfusionMatrix m = analysis::ReadCountTable(args.file, orientation);
  const analysis::MatrixMeasures measures = analysis::ComputeMeasures(m);
  const Eigen::MatrixXd s = analysis::Similarity(m);
  if (args.json) {
    Json j = analysis::MeasuresToJson(measures);
    j["labels"] = m.stimuli;
    j["response_labels"] = m.responses;
    j["similarity"] = analysis::MatrixToJson(s);
    j["dissimilarity"] =
        s.maxCoeff() > 0 ? analysis::MatrixToJson(analysis::Dissimilarity(s)) : Json(nullptr);
    PrintJson(j);
    return;
  }
  std::printf("%s: %zu stimuli × %zu responses\n", args.file.c_str(), m.stimuli.size(),
              m.responses.size());
  std::printf("  N                    %.0f\n", measures.n);
  std::printf("  identification rate  %s\n", Fmt(measures.identification_rate).c_str());
  std::printf("  error rate ε         %s   (eq. 5.4)\n", Fmt(measures.error_rate).c_str());
  std::printf("  H(s)                 %s bits (eq. 5.2)\n", Fmt(measures.H_s).c_str());
  std::printf("  H(r)                 %s bits\n", Fmt(measures.H_r).c_str());
  std::printf("  H(M)                 %s bits (eq. 5.3)\n", Fmt(measures.H_M).c_str());
  std::printf("  H_ε                  %s bits (eq. 5.5)\n", Fmt(measures.H_error).c_str());
  std::printf("  error dispersion d_s %s categories/stimulus (eq. 5.6)\n",
              Fmt(measures.error_dispersion).c_str());
  std::printf("  I(s;r)               %s bits (eq. 5.7)\n", Fmt(measures.I).c_str());
  std::printf("  T = I/H(s)           %s   (eq. 5.8)\n", Fmt(measures.T).c_str());
  std::printf("  T, Miller-Madow      %s\n", Fmt(measures.T_miller_madow).c_str());
  std::printf("similarity S (eq. 5.12):\n");
  for (Eigen::Index i = 0; i < s.rows(); ++i) {
    std::printf("  %-4s", m.stimuli[i].c_str());
    for (Eigen::Index j = 0; j < s.cols(); ++j) std::printf(" %5g", s(i, j));
    std::printf("\n");
  }
}

// ---- analyze cluster ------------------------------------------------------------------------

struct ClusterArgs {
  std::string file;
  std::string method = "single";
  bool json = false;
  std::optional<double> cut;
};

void RunCluster(const ClusterArgs& args) {
  const analysis::Linkage linkage = analysis::ParseLinkage(args.method, "--method");
  const analysis::LabelledSquare d = analysis::ReadSquareTable(args.file);
  const analysis::Dendrogram tree = analysis::Cluster(d.values, d.labels, linkage);
  Json j = analysis::DendrogramToJson(tree);
  if (args.cut) j["classes"] = analysis::CutTree(tree, *args.cut);
  if (args.json) {
    PrintJson(j);
    return;
  }
  std::printf("%s: %s linkage of %zu labels\nstep  merge          height\n", args.file.c_str(),
              args.method.c_str(), tree.labels.size());
  for (std::size_t i = 0; i < tree.merge.size(); ++i) {
    const auto name = [&](int v) {
      return v < 0 ? tree.labels[-v - 1] : "(" + std::to_string(v) + ")";
    };
    std::printf("%4zu  %-6s %-6s %.6g\n", i + 1, name(tree.merge[i][0]).c_str(),
                name(tree.merge[i][1]).c_str(), tree.height[i]);
  }
  std::printf("order:");
  for (const int o : tree.order) std::printf(" %s", tree.labels[o - 1].c_str());
  std::printf("\n");
  if (args.cut) {
    std::printf("classes at height %g:", *args.cut);
    const auto classes = analysis::CutTree(tree, *args.cut);
    for (std::size_t i = 0; i < classes.size(); ++i)
      std::printf(" %s=%d", tree.labels[i].c_str(), classes[i]);
    std::printf("\n");
  }
}

// ---- options shared by log and tables ----------------------------------------------------------

struct ReportArgs {
  std::string out;
  bool json = false;
  std::string features;
  std::string audio_only = "nil";
  std::string method = "single";
  double cut = 0.5;
  int bootstrap = 2000;
  std::uint64_t seed = analysis::BootstrapOptions{}.seed;
  bool thesis_orientation = false;
};

void AddReportOptions(CLI::App* cmd, ReportArgs& a) {
  cmd->add_option("--out", a.out, "Output folder: report.html, summary.json, confusion/*.tsv");
  cmd->add_flag("--json", a.json, "Print summary.json to stdout (also with --out)");
  cmd->add_option("--features", a.features,
                  "Phoneme inventory with features (TSV; default: the embedded French consonants)");
  cmd->add_option("--audio-only", a.audio_only, "Audio-only condition for Sumby-Pollack (eq. 5.9)")
      ->capture_default_str();
  cmd->add_option("--method", a.method, "Tree linkage: single|complete|average|ward.D2|...")
      ->capture_default_str();
  cmd->add_option("--cut", a.cut, "Height at which trees are cut into classes")
      ->capture_default_str();
  cmd->add_option("--bootstrap", a.bootstrap,
                  "Bootstrap replicates for the 95 % intervals (at least 100)")
      ->capture_default_str();
  cmd->add_option("--seed", a.seed, "Bootstrap seed")->capture_default_str();
  cmd->add_flag("--thesis-orientation", a.thesis_orientation,
                "Write confusion/*.tsv with stimuli as columns, as the thesis prints them");
}

analysis::SummaryOptions ToSummaryOptions(const ReportArgs& a) {
  analysis::SummaryOptions o;
  o.audio_only = a.audio_only;
  o.tree_linkage = analysis::ParseLinkage(a.method, "--method");
  o.cut_height = a.cut;
  o.bootstrap.replicates = a.bootstrap;
  o.bootstrap.seed = a.seed;
  return o;
}

void Emit(const Json& summary, const ReportArgs& a) {
  if (a.out.empty() && !a.json) throw core::InputError("--out DIR or --json is required");
  if (!a.out.empty()) {
    analysis::WriteReportFolder(summary, a.out, a.thesis_orientation);
    std::fprintf(stderr, "wrote %s/report.html, summary.json and confusion/\n", a.out.c_str());
  }
  if (a.json) PrintJson(summary);
}

// ---- the trial selection (log and compare) ------------------------------------------------

struct SelectionArgs {
  std::string stimulus = "audio";
  bool include_practice = false;
  bool include_incongruent = false;
};

void AddSelectionOptions(CLI::App* cmd, SelectionArgs& a) {
  cmd->add_option("--stimulus", a.stimulus, "audio or video consonant as the stimulus")
      ->capture_default_str();
  cmd->add_flag("--include-practice", a.include_practice, "Keep familiarisation (practice) trials");
  cmd->add_flag("--include-incongruent", a.include_incongruent,
                "Keep McGurk (audio ≠ video) trials in the confusion matrices and tests");
}

analysis::TrialSelection ToSelection(const SelectionArgs& a) {
  analysis::TrialSelection s;
  if (a.stimulus == "audio") {
    s.stimulus = analysis::StimulusSide::kAudio;
  } else if (a.stimulus == "video") {
    s.stimulus = analysis::StimulusSide::kVideo;
  } else {
    throw core::InputError("--stimulus: expected 'audio' or 'video', got '" + a.stimulus + "'");
  }
  s.include_practice = a.include_practice;
  s.include_incongruent = a.include_incongruent;
  return s;
}

std::vector<std::string> ParseColumns(const std::string& text, const std::string& option) {
  std::vector<std::string> columns;
  for (const auto field : core::Split(text, ',')) {
    const std::string column(core::Trim(field));
    if (column.empty()) throw core::InputError(option + ": empty column name in '" + text + "'");
    columns.push_back(column);
  }
  return columns;
}

// ---- analyze log ------------------------------------------------------------------------------

struct LogArgs {
  std::string log;
  std::string by;  ///< empty: condition,snr_db (condition alone for a log without snr_db)
  std::string bootstrap_unit = "participant";
  bool quiet = false;
  SelectionArgs selection;
  ReportArgs report;
};

/// Asks the kernel to back the heap with 2 MiB pages (transparent huge pages, where the system
/// grants them to regions that ask: /sys/kernel/mm/transparent_hugepage/enabled = madvise, as
/// on Debian, or always). Every first touch of a 4 KiB page is a page fault, about 5 µs each on
/// the benchmark's virtual machine: 5,600 of them, a sixth of the time of the whole report on
/// a 10^6-row log with 1,792 participants. The heap is grown once by kHugeHeap of address
/// space (memory is only used where it is touched, now by 2 MiB at a time: the peak resident
/// size rounds up) and that range advised; beyond it, or where the advice is refused, pages
/// stay small, as before. Call after RunLog's mallopt(M_TRIM_THRESHOLD), which keeps the range
/// in the heap.
void UseHugePagesForTheHeap() {
  constexpr std::size_t kHugeHeap = std::size_t{256} << 20;
  constexpr std::uintptr_t kHugePage = std::uintptr_t{2} << 20;
  constexpr int kGlibcTopPad = 128 << 10;  // glibc's default M_TOP_PAD
  mallopt(M_TOP_PAD, static_cast<int>(kHugeHeap));
  // Larger than the free space at the top of the heap: the heap grows, by kHugeHeap more.
  void* first_block = std::malloc(kHugePage);
  mallopt(M_TOP_PAD, kGlibcTopPad);
  if (first_block == nullptr) return;
  const auto begin =
      (reinterpret_cast<std::uintptr_t>(first_block) + kHugePage - 1) & ~(kHugePage - 1);
  const auto end = reinterpret_cast<std::uintptr_t>(sbrk(0));
  if (end > begin) madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
  std::free(first_block);
}

void RunLog(const LogArgs& args) {
  // The analysis allocates and frees buffers of megabytes: keep freed memory in the heap for
  // the next ones instead of handing it back to the kernel, whose fresh pages each cost a page
  // fault (a fifth of the fixed cost of a 10^6-row log on the benchmark machine).
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  UseHugePagesForTheHeap();
  if (!args.report.out.empty()) core::PrepareOutputParent(args.report.out);
  analysis::SummaryOptions options = ToSummaryOptions(args.report);
  const bool default_by = args.by.empty();
  // Without --by, the default grouping (condition, and snr_db when the log has it) needs no
  // key beyond the reader's own; it is set once the log has been read.
  options.by = default_by ? std::vector<std::string>{"condition"} : ParseColumns(args.by, "--by");
  options.bootstrap_unit = analysis::ParseBootstrapUnit(args.bootstrap_unit, "--bootstrap-unit");
  options.Check();
  if (args.report.out.empty() && !args.report.json)
    throw core::InputError("--out DIR or --json is required");

  const FeatureTable inventory = LoadInventory(args.report.features);
  analysis::LogOptions log_options;
  log_options.selection = ToSelection(args.selection);
  log_options.quiet = args.quiet;
  log_options.extra_keys = options.by;
  if (analysis::ParticipantKeyNeeded(options)) log_options.extra_keys.push_back("participant");
  const analysis::LogCube cube = analysis::ReadResponseLog(args.log, inventory, log_options);
  if (default_by) options.by = analysis::DefaultGrouping(cube);
  Emit(analysis::SummarizeLog(cube, inventory, options), args.report);
}

// ---- analyze compare ------------------------------------------------------------------------

struct CompareArgs {
  std::string log;
  std::string conditions;
  std::string by;
  std::string features;
  bool mcgurk = false;
  bool json = false;
  bool quiet = false;
  SelectionArgs selection;
};

void PrintComparison(const Json& j) {
  std::printf("McNemar %s vs %s (%s; success: %s)\n", j["condition_a"].get<std::string>().c_str(),
              j["condition_b"].get<std::string>().c_str(), j["trials"].get<std::string>().c_str(),
              j["success"].get<std::string>().c_str());
  std::printf("a: both correct, b: only %s, c: only %s, d: neither\n",
              j["condition_a"].get<std::string>().c_str(),
              j["condition_b"].get<std::string>().c_str());
  const auto by = j["by"].get<std::vector<std::string>>();
  std::string head;
  for (const auto& c : by) head += core::Format("%-10s ", c.c_str());
  std::printf("%s%6s %5s %5s %5s %5s %8s %9s %9s %9s %9s %9s\n", head.c_str(), "pairs", "a", "b",
              "c", "d", "chi2", "p", "p_corr", "p_exact", "p_holm", "p_ex_holm");
  const auto num = [](const Json& v, const char* f) {
    return v.is_null() ? std::string("NA") : core::Format(f, v.get<double>());
  };
  for (const auto& t : j["tests"]) {
    std::string values;
    for (const auto& c : by) {
      values += core::Format(
          "%-10s ", t[c].is_string() ? t[c].get<std::string>().c_str() : num(t[c], "%g").c_str());
    }
    std::printf("%s%6.0f %5.0f %5.0f %5.0f %5.0f %8s %9s %9s %9s %9s %9s\n", values.c_str(),
                t["pairs"].get<double>(), t["a"].get<double>(), t["b"].get<double>(),
                t["c"].get<double>(), t["d"].get<double>(), num(t["chi2"], "%.3f").c_str(),
                num(t["p"], "%.4g").c_str(), num(t["p_corrected"], "%.4g").c_str(),
                num(t["p_exact"], "%.4g").c_str(), num(t["p_holm"], "%.4g").c_str(),
                num(t["p_exact_holm"], "%.4g").c_str());
  }
}

void RunCompare(const CompareArgs& args) {
  const std::vector<std::string> conditions = ParseColumns(args.conditions, "--conditions");
  if (conditions.size() != 2) {
    throw core::InputError("--conditions: expected two conditions A,B, got '" + args.conditions +
                           "'");
  }
  analysis::CompareOptions options;
  options.a = conditions[0];
  options.b = conditions[1];
  if (!args.by.empty()) options.pairing.by = ParseColumns(args.by, "--by");
  options.pairing.Check("--by");
  if (args.mcgurk) options.pairing.trials = analysis::PairedTrials::kMcGurk;
  analysis::LogOptions log_options;
  log_options.selection = ToSelection(args.selection);
  log_options.quiet = args.quiet;
  const FeatureTable inventory = LoadInventory(args.features);
  const analysis::LogCube cube = analysis::ReadResponseLog(args.log, inventory, log_options);
  const Json j = analysis::CompareJson(cube, options);
  if (args.json) {
    PrintJson(j);
  } else {
    PrintComparison(j);
  }
}

// ---- analyze tables ----------------------------------------------------------------------------

struct TablesArgs {
  std::vector<std::string> tables;
  std::string stimuli = "columns";
  ReportArgs report;
};

void RunTables(const TablesArgs& args) {
  if (!args.report.out.empty()) core::PrepareOutputParent(args.report.out);
  const analysis::SummaryOptions options = ToSummaryOptions(args.report);
  const auto orientation = analysis::ParseOrientation(args.stimuli, "--stimuli");
  std::vector<std::pair<std::string, analysis::ConfusionMatrix>> tables;
  if (args.tables.empty()) {
    for (const char* c : {"nil", "natural", "plf"}) tables.emplace_back(c, EmbeddedThesisTable(c));
  }
  for (const auto& spec : args.tables) {
    const auto eq = spec.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == spec.size()) {
      throw core::InputError("table '" + spec + "': expected NAME=FILE, e.g. plf=plf.tsv");
    }
    tables.emplace_back(spec.substr(0, eq),
                        analysis::ReadCountTable(spec.substr(eq + 1), orientation));
  }
  Json summary = analysis::SummarizeTables(tables, LoadInventory(args.report.features), options);
  summary["source"] =
      args.tables.empty() ? "thesis table 5.3 (embedded): nil, natural, plf" : "count tables";
  Emit(summary, args.report);
}

// ---- analyze simulate-log -----------------------------------------------------------------

struct SimulateArgs {
  std::string out;
  int experiment = 1;
  analysis::SyntheticLogOptions options;
};

void RunSimulate(const SimulateArgs& args) {
  const analysis::SyntheticExperiment design =
      analysis::SyntheticExperimentDesign(args.experiment, args.options);
  core::PrepareOutputParent(args.out);
  std::map<std::string, analysis::ConfusionMatrix> patterns;
  for (std::size_t i = 0; i < design.conditions.size(); ++i) {
    patterns[design.conditions[i]] = EmbeddedThesisTable(design.error_tables[i]);
  }
  core::AtomicFile file(args.out);
  const auto rows =
      analysis::WriteSyntheticLog(file.stream(), design.conditions, patterns, design.options);
  file.Commit();
  std::fprintf(stderr, "wrote %s: %lld simulated trials (participants sim-P01...)\n",
               args.out.c_str(), static_cast<long long>(rows));
}

void AddCountsCommand(CLI::App* analyze) {
  auto counts = std::make_shared<CountsArgs>();
  auto* c = analyze->add_subcommand("counts",
                                    "Measures of one confusion matrix (eq. 5.1-5.8, 5.12-5.13)");
  c->add_option("FILE", counts->file, "Labelled count table (TSV)")
      ->required()
      ->check(CLI::ExistingFile);
  c->add_option("--stimuli", counts->stimuli,
                "Where the stimuli are in FILE: columns (as the thesis prints them) or rows")
      ->capture_default_str();
  c->add_flag("--json", counts->json, "Print one JSON object");
  c->callback([counts] { RunCounts(*counts); });
}

void AddClusterCommand(CLI::App* analyze) {
  auto cluster = std::make_shared<ClusterArgs>();
  auto* k = analyze->add_subcommand(
      "cluster", "Hierarchical clustering of a dissimilarity table, as R's hclust");
  k->add_option("FILE", cluster->file, "Square labelled dissimilarity table (TSV)")
      ->required()
      ->check(CLI::ExistingFile);
  k->add_option("--method", cluster->method,
                "single|complete|average|ward.D2|ward.D|mcquitty|median|centroid")
      ->capture_default_str();
  k->add_option("--cut", cluster->cut, "Also cut the tree at this height (R's cutree h=)");
  k->add_flag("--json", cluster->json, "Print {labels, merge, height, order} as JSON");
  k->callback([cluster] { RunCluster(*cluster); });
}

void AddLogCommand(CLI::App* analyze) {
  auto log = std::make_shared<LogArgs>();
  auto* l =
      analyze->add_subcommand("log", "Full analysis of a tidy response log, with an HTML report");
  l->add_option("LOG", log->log, "Response log (TSV, or CSV by extension; '-' for stdin)")
      ->required();
  l->add_option("--by", log->by,
                "Grouping columns of the per-group table, comma-separated (any column of the "
                "log); default: condition,snr_db (condition without an snr_db column)");
  AddSelectionOptions(l, log->selection);
  l->add_option("--bootstrap-unit", log->bootstrap_unit,
                "What the intervals resample: participant (whole participants, a cluster "
                "bootstrap; trial for a single-participant log) or trial")
      ->capture_default_str();
  l->add_flag("--quiet", log->quiet, "No progress bar");
  AddReportOptions(l, log->report);
  l->callback([log] { RunLog(*log); });
}

void AddCompareCommand(CLI::App* analyze) {
  auto compare = std::make_shared<CompareArgs>();
  auto* m = analyze->add_subcommand(
      "compare", "McNemar's tests between two conditions on paired trials of a response log");
  m->add_option("LOG", compare->log, "Response log (TSV, or CSV by extension; '-' for stdin)")
      ->required();
  m->add_option("--conditions", compare->conditions, "The two conditions, A,B")->required();
  m->add_option("--by", compare->by,
                "One test per value of these columns (snr_db, vowel, audio_consonant, "
                "video_consonant, participant); default: one pooled test");
  m->add_flag("--mcgurk", compare->mcgurk,
              "Pair the incongruent (McGurk) trials; success = the audio consonant answered");
  AddSelectionOptions(m, compare->selection);
  m->add_option("--features", compare->features, "Phoneme inventory with features (TSV)");
  m->add_flag("--json", compare->json, "Print one JSON object");
  m->add_flag("--quiet", compare->quiet, "No progress bar");
  m->callback([compare] { RunCompare(*compare); });
}

void AddTablesCommand(CLI::App* analyze) {
  auto tables = std::make_shared<TablesArgs>();
  auto* t = analyze->add_subcommand(
      "tables", "Report on named count tables (default: the thesis's table 5.3, embedded)");
  t->add_option("TABLES", tables->tables, "NAME=FILE count tables, e.g. nil=nil.tsv plf=plf.tsv");
  t->add_option("--stimuli", tables->stimuli, "Where the stimuli are in the files: columns or rows")
      ->capture_default_str();
  AddReportOptions(t, tables->report);
  t->callback([tables] { RunTables(*tables); });
}

void AddSimulateLogCommand(CLI::App* analyze) {
  auto sim = std::make_shared<SimulateArgs>();
  auto* s = analyze->add_subcommand(
      "simulate-log",
      "Write a synthetic response log of experiment I or II (participants 'sim-...')");
  s->add_option("--out", sim->out, "Output log (TSV)")->required();
  s->add_option("--experiment", sim->experiment,
                "1: sessions nil, natural, plf at 6 SNRs; 2: one session mixing ground_truth, "
                "tex_lin, tex_cst, la_lin at -24, -18, 0 dB")
      ->capture_default_str();
  s->add_option("--participants", sim->options.participants, "Number of simulated participants")
      ->capture_default_str();
  s->add_option("--seed", sim->options.seed, "Random seed")->capture_default_str();
  s->add_option("--practice", sim->options.practice_trials, "Practice trials per session")
      ->capture_default_str();
  s->add_option("--repeat", sim->options.repeats,
                "Sessions per condition and participant (the three sessions run this many times)")
      ->capture_default_str();
  s->callback([sim] { RunSimulate(*sim); });
}

}  // namespace

void AddAnalyzeCommands(CLI::App& app) {
  auto* analyze =
      app.add_subcommand("analyze", "Statistics of confusion matrices and response logs");
  analyze->require_subcommand(1);
  AddCountsCommand(analyze);
  AddClusterCommand(analyze);
  AddLogCommand(analyze);
  AddCompareCommand(analyze);
  AddTablesCommand(analyze);
  AddSimulateLogCommand(analyze);
}

}  // namespace plavis::cli
