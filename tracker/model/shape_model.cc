#include "tracker/model/shape_model.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <string>
#include <unordered_map>
#include <vector>

#include "core/atomic_output.h"
#include "core/error.h"
#include "core/json.h"
#include "core/line_reader.h"
#include "core/text.h"

// The model folder (docs/FORMATS.md, "Shape model folder"), written by SaveShapeModel:
//
//   model.json  {"format": "plavis-shape-model-1", "units": "mm", "frame": "skull: ...",
//                "points": [{"name": "LT", "groups": ["LT"]}, ...],
//                "parameters": ["jaw1", ..., "lar1"],
//                "normalisation": "parameters in units of their standard deviation over ..."}
//   mean.tsv    header "name<TAB>x<TAB>y<TAB>z", then one row per point in model.json's order:
//               X0 in mm.
//   modes.tsv   header "coordinate<TAB>jaw1<TAB>...", then one row per coordinate in the order
//               of the 3N vector ("LT.x", "LT.y", "LT.z", next point ...): M_X in mm per σ.
//
// Plain tab-separated text without quoting, "\n" line ends, numbers in the shortest form that
// reads back to the same double (std::to_chars), so a save/load round trip is exact. Python:
// csv.reader(f, delimiter="\t") or numpy.loadtxt(f, skiprows=1, usecols=(1, 2, 3)).

namespace plavis::tracker {
namespace fs = std::filesystem;

namespace {

constexpr const char* kFormat = "plavis-shape-model-1";
constexpr const char* kUnits = "mm";
constexpr const char* kFrame =
    "skull: origin at the lower junction of the upper incisors, x to the speaker's left, y up, z "
    "out of the face";
constexpr const char* kNormalisation =
    "parameters in units of their standard deviation over the training visemes";
constexpr const char* kAxes[3] = {"x", "y", "z"};

/// Names and group tags end up in TSV cells and JSON strings: no tabs or line breaks.
bool CleanName(const std::string& name) {
  return !name.empty() && name.find_first_of("\t\r\n") == std::string::npos;
}

/// The checks shared by the constructor and the loader; returns an empty string when valid.
std::string Inconsistency(const std::vector<ModelPoint>& points, const Eigen::VectorXd& mean,
                          const Eigen::MatrixXd& modes,
                          const std::vector<std::string>& parameter_names) {
  const Eigen::Index n3 = 3 * static_cast<Eigen::Index>(points.size());
  if (points.empty()) return "a shape model needs at least one point";
  if (mean.size() != n3) {
    return core::Format("mean has %ld values for %zu points (3 per point expected)",
                        static_cast<long>(mean.size()), points.size());
  }
  if (modes.rows() != n3 || modes.cols() != static_cast<Eigen::Index>(parameter_names.size())) {
    return core::Format("modes are %ld x %ld, expected %ld x %zu (3 x points, parameters)",
                        static_cast<long>(modes.rows()), static_cast<long>(modes.cols()),
                        static_cast<long>(n3), parameter_names.size());
  }
  std::set<std::string> seen;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto& p = points[i];
    if (!CleanName(p.name)) {
      return core::Format("point %zu: name '%s' is empty or holds a tab or line break", i + 1,
                          p.name.c_str());
    }
    if (!seen.insert(p.name).second) return "point name '" + p.name + "' appears twice";
    for (const auto& g : p.groups) {
      if (!CleanName(g)) {
        return "point '" + p.name + "': group '" + g + "' is empty or holds a tab or line break";
      }
    }
  }
  seen.clear();
  for (const auto& name : parameter_names) {
    if (!CleanName(name)) return "parameter name '" + name + "' is empty or holds a tab";
    if (!seen.insert(name).second) return "parameter name '" + name + "' appears twice";
  }
  for (Eigen::Index i = 0; i < n3; ++i) {
    const std::string coordinate = points[i / 3].name + "." + kAxes[i % 3];
    if (!std::isfinite(mean(i))) return "mean of " + coordinate + " is not finite";
    for (Eigen::Index k = 0; k < modes.cols(); ++k) {
      if (!std::isfinite(modes(i, k))) {
        return "mode '" + parameter_names[k] + "' of " + coordinate + " is not finite";
      }
    }
  }
  return {};
}

// ---------------------------------------------------------------------------------------------
// Loading helpers: every error names the file and, for the tables, the line.

const core::Json& Member(const core::Json& object, const char* key, const std::string& file,
                         const std::string& where) {
  const auto it = object.find(key);
  if (it == object.end()) core::ThrowInput(file, 0, {}, where + "missing key '" + key + "'");
  return *it;
}

std::string StringMember(const core::Json& object, const char* key, const std::string& file) {
  const core::Json& value = Member(object, key, file, "");
  if (!value.is_string())
    core::ThrowInput(file, 0, {}, std::string("'") + key + "' is not a string");
  return value.get<std::string>();
}

core::Json ParseJsonFile(const fs::path& path) {
  return core::ParseJson(core::ReadFile(path), path.string());
}

struct Header {
  std::vector<ModelPoint> model_points;
  std::vector<std::string> parameters;
};

Header ReadModelJson(const fs::path& path) {
  const std::string file = path.string();
  const core::Json json = ParseJsonFile(path);
  if (!json.is_object()) core::ThrowInput(file, 0, {}, "expected a JSON object");
  const std::string format = StringMember(json, "format", file);
  if (format != kFormat) {
    core::ThrowInput(file, 0, {},
                     "format '" + format + "' is not supported (expected '" + kFormat + "')");
  }
  const std::string units = StringMember(json, "units", file);
  if (units != kUnits) {
    core::ThrowInput(file, 0, {}, "units '" + units + "' are not supported (expected 'mm')");
  }
  Header header;
  const core::Json& points = Member(json, "points", file, "");
  if (!points.is_array() || points.empty()) {
    core::ThrowInput(file, 0, {}, "'points' must be a non-empty array");
  }
  for (std::size_t i = 0; i < points.size(); ++i) {
    const std::string where = core::Format("points[%zu]: ", i);
    const core::Json& p = points[i];
    if (!p.is_object()) core::ThrowInput(file, 0, {}, where + "expected an object");
    const core::Json& name = Member(p, "name", file, where);
    if (!name.is_string()) core::ThrowInput(file, 0, {}, where + "'name' is not a string");
    ModelPoint point;
    point.name = name.get<std::string>();
    const core::Json& groups = Member(p, "groups", file, where);
    if (!groups.is_array()) core::ThrowInput(file, 0, {}, where + "'groups' is not an array");
    for (const auto& g : groups) {
      if (!g.is_string()) core::ThrowInput(file, 0, {}, where + "a group is not a string");
      point.groups.push_back(g.get<std::string>());
    }
    header.model_points.push_back(std::move(point));
  }
  const core::Json& parameters = Member(json, "parameters", file, "");
  if (!parameters.is_array()) core::ThrowInput(file, 0, {}, "'parameters' is not an array");
  for (const auto& p : parameters) {
    if (!p.is_string()) core::ThrowInput(file, 0, {}, "a parameter name is not a string");
    header.parameters.push_back(p.get<std::string>());
  }
  return header;
}

/// Reads a table whose first column holds `expected_keys` in order and whose other columns are
/// finite numbers, under the header `expected_header`.
Eigen::MatrixXd ReadTable(const fs::path& path, const std::vector<std::string>& expected_header,
                          const std::vector<std::string>& expected_keys) {
  const std::string file = path.string();
  if (!fs::exists(path)) core::ThrowInput(file, 0, {}, "missing file");
  core::LineReader reader(file);
  std::string_view line;
  if (!reader.Next(line)) core::ThrowInput(file, 1, {}, "empty file (expected a header)");
  const auto header = core::Split(line, '\t');
  std::string expected_text;
  for (const auto& h : expected_header) expected_text += (expected_text.empty() ? "" : "\\t") + h;
  if (header.size() != expected_header.size() ||
      !std::equal(header.begin(), header.end(), expected_header.begin())) {
    core::ThrowInput(file, 1, {},
                     "header does not match model.json (expected '" + expected_text + "')");
  }
  const Eigen::Index columns = static_cast<Eigen::Index>(expected_header.size()) - 1;
  Eigen::MatrixXd values(static_cast<Eigen::Index>(expected_keys.size()), columns);
  std::size_t row = 0;
  while (reader.Next(line)) {
    const std::int64_t n = reader.line_number();
    if (line.empty() && row == expected_keys.size()) continue;  // tolerate a blank last line
    if (row == expected_keys.size()) {
      core::ThrowInput(file, n, {},
                       core::Format("extra row: model.json lists %zu", expected_keys.size()));
    }
    const auto fields = core::Split(line, '\t');
    if (fields.size() != expected_header.size()) {
      core::ThrowInput(
          file, n, {},
          core::Format("%zu fields, expected %zu", fields.size(), expected_header.size()));
    }
    if (fields[0] != expected_keys[row]) {
      core::ThrowInput(
          file, n, expected_header[0],
          "'" + std::string(fields[0]) + "' where model.json gives '" + expected_keys[row] + "'");
    }
    for (Eigen::Index c = 0; c < columns; ++c) {
      const auto value = core::ParseDouble(fields[c + 1]);
      if (!value) {
        core::ThrowInput(file, n, expected_header[c + 1],
                         "'" + std::string(fields[c + 1]) + "' is not a finite number");
      }
      values(static_cast<Eigen::Index>(row), c) = *value;
    }
    ++row;
  }
  if (row != expected_keys.size()) {
    core::ThrowInput(file, reader.line_number(), {},
                     core::Format("%zu rows, model.json needs %zu (first missing: '%s')", row,
                                  expected_keys.size(), expected_keys[row].c_str()));
  }
  return values;
}

}  // namespace

bool ModelPoint::InGroup(std::string_view group) const {
  return std::find(groups.begin(), groups.end(), group) != groups.end();
}

ShapeModel::ShapeModel(std::vector<ModelPoint> points, Eigen::VectorXd mean, Eigen::MatrixXd modes,
                       std::vector<std::string> parameter_names)
    : points_(std::move(points)),
      mean_(std::move(mean)),
      modes_(std::move(modes)),
      parameter_names_(std::move(parameter_names)) {
  const std::string problem = Inconsistency(points_, mean_, modes_, parameter_names_);
  if (!problem.empty()) throw core::InputError("shape model: " + problem);
}

int ShapeModel::PointIndex(std::string_view name) const {
  for (std::size_t i = 0; i < points_.size(); ++i) {
    if (points_[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

Eigen::VectorXd ShapeModel::Synthesize(const Eigen::VectorXd& alpha) const {
  if (alpha.size() != modes_.cols()) {
    throw core::InputError(core::Format("shape model: %ld parameter values for %ld parameters",
                                        static_cast<long>(alpha.size()),
                                        static_cast<long>(modes_.cols())));
  }
  return mean_ + modes_ * alpha;
}

Eigen::Matrix3Xd ShapeModel::SynthesizePoints(const Eigen::VectorXd& alpha) const {
  const Eigen::VectorXd x = Synthesize(alpha);
  return Eigen::Map<const Eigen::Matrix3Xd>(x.data(), 3, point_count());
}

void SaveShapeModel(const ShapeModel& model, const fs::path& dir) {
  core::AtomicDirectory out(dir);
  core::Json json;
  json["format"] = kFormat;
  json["units"] = kUnits;
  json["frame"] = kFrame;
  core::Json points = core::Json::array();
  for (const auto& p : model.points()) {
    core::Json point;
    point["name"] = p.name;
    point["groups"] = p.groups;
    points.push_back(std::move(point));
  }
  json["points"] = std::move(points);
  json["parameters"] = model.parameter_names();
  json["normalisation"] = kNormalisation;
  core::WriteFileAtomically(out.staging() / "model.json", json.dump(2) + "\n");

  std::string mean = "name\tx\ty\tz\n";
  for (int i = 0; i < model.point_count(); ++i) {
    mean += model.points()[i].name;
    for (int a = 0; a < 3; ++a) mean += "\t" + core::FormatNumber(model.mean()(3 * i + a));
    mean += "\n";
  }
  core::WriteFileAtomically(out.staging() / "mean.tsv", mean);

  std::string modes = "coordinate";
  for (const auto& name : model.parameter_names()) modes += "\t" + name;
  modes += "\n";
  for (Eigen::Index r = 0; r < model.modes().rows(); ++r) {
    modes += model.points()[r / 3].name + "." + kAxes[r % 3];
    for (Eigen::Index k = 0; k < model.modes().cols(); ++k) {
      modes += "\t" + core::FormatNumber(model.modes()(r, k));
    }
    modes += "\n";
  }
  core::WriteFileAtomically(out.staging() / "modes.tsv", modes);
  out.Commit();
}

ShapeModel LoadShapeModel(const fs::path& dir) {
  if (!fs::is_directory(dir)) {
    throw core::InputError(dir.string() + ": not a shape model folder (no such folder)");
  }
  const fs::path json_path = dir / "model.json";
  const Header header = ReadModelJson(json_path);
  // Name checks first, so that a duplicate name is reported against model.json rather than as a
  // mismatch in the tables.
  {
    const std::string problem = Inconsistency(
        header.model_points,
        Eigen::VectorXd::Zero(3 * static_cast<Eigen::Index>(header.model_points.size())),
        Eigen::MatrixXd::Zero(3 * static_cast<Eigen::Index>(header.model_points.size()),
                              static_cast<Eigen::Index>(header.parameters.size())),
        header.parameters);
    if (!problem.empty()) core::ThrowInput(json_path.string(), 0, {}, problem);
  }
  std::vector<std::string> names, coordinates;
  for (const auto& p : header.model_points) {
    names.push_back(p.name);
    for (const char* axis : kAxes) coordinates.push_back(p.name + "." + axis);
  }
  const Eigen::MatrixXd mean_table = ReadTable(dir / "mean.tsv", {"name", "x", "y", "z"}, names);
  std::vector<std::string> modes_header = {"coordinate"};
  modes_header.insert(modes_header.end(), header.parameters.begin(), header.parameters.end());
  const Eigen::MatrixXd modes = ReadTable(dir / "modes.tsv", modes_header, coordinates);
  // mean_table is N × 3 (column-major): its transpose laid out flat is x1 y1 z1 x2 ...
  const Eigen::MatrixXd mean_points = mean_table.transpose();
  Eigen::VectorXd mean = Eigen::Map<const Eigen::VectorXd>(mean_points.data(), mean_points.size());
  return ShapeModel(header.model_points, std::move(mean), modes, header.parameters);
}

}  // namespace plavis::tracker
