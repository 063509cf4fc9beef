// Every key `plavis analyze log|tables` writes in summary.json is documented in
// docs/FORMATS.md ("Every key of summary.json"): the table is read from the document itself,
// so a key added to the code without its line fails here.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "tests/test_util.h"

namespace plavis {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

/// The documented paths (patterns) and the named types of some of them.
struct Schema {
  std::vector<std::vector<std::string>> patterns;  ///< split at '.'
  std::map<std::string, std::string> types;        ///< path → type name (`measures`, ...)
};

std::vector<std::string> SplitPath(const std::string& path) {
  std::vector<std::string> parts;
  std::stringstream in(path);
  for (std::string part; std::getline(in, part, '.');) parts.push_back(part);
  return parts;
}

/// The cells of a Markdown table row, split at '|' not escaped as "\|".
std::vector<std::string> Cells(const std::string& row) {
  std::vector<std::string> cells;
  std::string cell;
  for (std::size_t i = 1; i < row.size(); ++i) {
    if (row[i] == '|' && row[i - 1] != '\\') {
      cells.push_back(cell);
      cell.clear();
    } else {
      cell += row[i];
    }
  }
  return cells;
}

/// The `quoted` items of a cell.
std::vector<std::string> Quoted(const std::string& cell) {
  std::vector<std::string> items;
  for (std::size_t a = cell.find('`'); a != std::string::npos; a = cell.find('`', a + 1)) {
    const std::size_t b = cell.find('`', a + 1);
    if (b == std::string::npos) break;
    items.push_back(cell.substr(a + 1, b - a - 1));
    a = b;
  }
  return items;
}

Schema ReadSchema(const fs::path& formats) {
  std::ifstream in(formats);
  Schema schema;
  bool inside = false;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("### Every key of summary.json", 0) == 0) {
      inside = true;
      continue;
    }
    if (inside && line.rfind("#", 0) == 0) break;
    if (!inside || line.rfind("| `", 0) != 0) continue;
    const std::vector<std::string> cells = Cells(line);
    if (cells.size() < 3) continue;
    std::string previous;
    std::vector<std::string> paths;
    for (std::string item : Quoted(cells[0])) {
      if (item.rfind('.', 0) == 0) item = previous.substr(0, previous.rfind('.')) + item;
      paths.push_back(item);
      previous = item;
    }
    const std::vector<std::string> type = Quoted(cells[1]);
    for (const auto& path : paths) {
      schema.patterns.push_back(SplitPath(path));
      if (type.size() == 1) schema.types[path] = type[0];
    }
  }
  return schema;
}

bool Documented(const Schema& schema, const std::string& path) {
  const std::vector<std::string> parts = SplitPath(path);
  for (const auto& pattern : schema.patterns) {
    if (pattern.size() != parts.size()) continue;
    bool match = true;
    for (std::size_t i = 0; match && i < parts.size(); ++i) {
      match = pattern[i] == parts[i] || (!pattern[i].empty() && pattern[i][0] == '<');
    }
    if (match) return true;
  }
  return false;
}

/// The paths of `value` (from `path`) that the schema does not list.
void Undocumented(const Schema& schema, const json& value, const std::string& path,
                  std::set<std::string>& out) {
  const auto typed = [&](const std::string& p) {
    const auto it = schema.types.find(p);
    return it == schema.types.end() ? p : it->second;
  };
  if (value.is_object()) {
    for (const auto& [key, child] : value.items()) {
      const std::string p = path.empty() ? key : path + "." + key;
      if (!Documented(schema, p)) out.insert(p);
      Undocumented(schema, child, typed(p), out);
    }
  } else if (value.is_array()) {
    for (const auto& child : value) Undocumented(schema, child, typed(path + "[]"), out);
  }
}

fs::path Formats() { return testing::TestData("../../docs/FORMATS.md"); }

TEST(SummaryKeys, TheCheckerFindsAnUndocumentedKey) {
  const Schema schema = ReadSchema(Formats());
  ASSERT_GT(schema.patterns.size(), 150u);
  EXPECT_EQ(schema.types.at("groups[].measures"), "measures");
  std::set<std::string> missing;
  Undocumented(schema, json::parse(R"({"kind": "x", "groups": [{"measures": {"n": 1, "bogus": 2}}],
                               "mcgurk": [{"responses": {"b": 1}}], "extra": {"y": 1}})"),
               "", missing);
  EXPECT_EQ(missing, (std::set<std::string>{"measures.bogus", "extra", "extra.y"}));
}

json SummaryOf(const std::string& arguments) {
  const auto r = testing::RunPlavis(arguments + " --json --bootstrap 100");
  EXPECT_EQ(r.exit_code, 0) << arguments << "\n" << r.err;
  return r.exit_code == 0 ? json::parse(r.out) : json();
}

TEST(SummaryKeys, EveryKeyPlavisWritesIsDocumented) {
  const Schema schema = ReadSchema(Formats());
  testing::TempDir dir;
  const std::string sim = (dir / "sim.tsv").string();
  ASSERT_EQ(
      testing::RunPlavis("analyze simulate-log --out '" + sim + "' --participants 3").exit_code, 0);
  // One participant, no snr_db, vowel or video column: the ANOVA, McNemar and the bootstrap
  // unit say why they are missing; a nil-only log has no audiovisual condition; the first
  // trial's group at 0 dB is empty (a tree with a reason).
  testing::WriteText(dir / "one.tsv",
                     "participant\tsession\ttrial\tcondition\taudio_consonant\tresponse\n"
                     "P1\t1\t1\tnil\tb\tb\nP1\t1\t2\tnil\td\tb\nP1\t1\t3\tplf\tb\tb\n");
  testing::WriteText(dir / "empty.tsv",
                     "participant\tsession\ttrial\tcondition\taudio_consonant\tsnr_db\tresponse\n"
                     "P1\t1\t1\tnil\tb\t-6\tb\nP2\t1\t1\tplf\td\t0\td\n");
  const std::vector<std::string> runs = {
      "analyze log '" + sim + "'",
      "analyze log '" + sim + "' --include-incongruent --by participant,condition",
      "analyze log '" + sim + "' --by session,vowel --bootstrap-unit trial",
      "analyze log '" + testing::TestData("analysis-r/exp2-log.tsv").string() + "'",
      "analyze log '" + (dir / "one.tsv").string() + "'",
      "analyze log '" + (dir / "empty.tsv").string() + "'",
      "analyze tables",
  };
  for (const auto& run : runs) {
    std::set<std::string> missing;
    Undocumented(schema, SummaryOf(run), "", missing);
    std::string list;
    for (const auto& m : missing) list += "\n  " + m;
    EXPECT_TRUE(missing.empty()) << run << ": keys not in docs/FORMATS.md:" << list;
  }
}

}  // namespace
}  // namespace plavis
