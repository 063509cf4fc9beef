#include "tracker/model/trajectory.h"

#include <cmath>
#include <numbers>
#include <set>
#include <string>
#include <vector>

#include "core/atomic_output.h"
#include "core/error.h"
#include "core/line_reader.h"
#include "core/text.h"

namespace plavis::tracker {
namespace fs = std::filesystem;

namespace {

constexpr double kDegPerRad = 180.0 / std::numbers::pi;
const std::vector<std::string> kPoseColumns = {"tx", "ty", "tz", "rx", "ry", "rz"};
constexpr const char* kLeading[2] = {"time_s", "frame"};
constexpr const char* kTrailing[2] = {"cost", "evals"};

bool Reserved(std::string_view name) {
  for (const char* c : kLeading)
    if (name == c) return true;
  for (const char* c : kTrailing)
    if (name == c) return true;
  for (const auto& c : kPoseColumns)
    if (name == c) return true;
  return false;
}

/// The parameter names of a header, checked against the fixed columns around them.
std::vector<std::string> ParseHeader(const std::vector<std::string_view>& fields,
                                     const std::string& file, std::int64_t line,
                                     const std::vector<std::string>& expected) {
  const std::size_t fixed = 2 + kPoseColumns.size() + 2;
  const std::string layout =
      "expected the columns time_s frame <parameters> tx ty tz rx ry rz cost evals";
  if (fields.size() < fixed + 1) {
    core::ThrowInput(file, line, {},
                     core::Format("header has %zu columns; %s", fields.size(), layout.c_str()));
  }
  for (std::size_t c = 0; c < 2; ++c) {
    if (fields[c] != kLeading[c]) {
      core::ThrowInput(
          file, line, fields[c],
          "unknown header column at position " + std::to_string(c + 1) + "; " + layout);
    }
  }
  const std::size_t params = fields.size() - fixed;
  for (std::size_t k = 0; k < kPoseColumns.size() + 2; ++k) {
    const std::string_view want =
        k < kPoseColumns.size() ? std::string_view(kPoseColumns[k]) : kTrailing[k - 6];
    const std::string_view got = fields[2 + params + k];
    if (got != want) {
      core::ThrowInput(file, line, got,
                       "unknown header column (expected '" + std::string(want) + "' at position " +
                           std::to_string(3 + params + k) + "); " + layout);
    }
  }
  std::vector<std::string> names;
  std::set<std::string_view> seen;
  for (std::size_t k = 0; k < params; ++k) {
    const std::string_view name = fields[2 + k];
    if (name.empty() || Reserved(name) || !seen.insert(name).second) {
      core::ThrowInput(file, line, name,
                       "parameter column name is empty, reserved or repeated; " + layout);
    }
    names.emplace_back(name);
  }
  if (!expected.empty() && names != expected) {
    std::string want;
    for (const auto& e : expected) want += " " + e;
    std::string got;
    for (const auto& n : names) got += " " + n;
    core::ThrowInput(file, line, {},
                     "parameter columns are" + got + "; expected the model's" + want);
  }
  return names;
}

}  // namespace

double Trajectory::FrameRate() const {
  if (frames.size() < 2) {
    throw core::InputError(
        core::Format("trajectory: %zu frame(s); a frame rate needs at least two", frames.size()));
  }
  const double span = frames.back().time_s - frames.front().time_s;
  const double rate = static_cast<double>(frames.size() - 1) / span;
  if (!(span > 0) || !std::isfinite(rate)) {
    throw core::InputError("trajectory: times do not increase; no frame rate");
  }
  const double period = 1 / rate;
  for (std::size_t k = 1; k < frames.size(); ++k) {
    const double dt = frames[k].time_s - frames[k - 1].time_s;
    if (std::abs(dt - period) > 1e-6 * period) {
      throw core::InputError(
          core::Format("trajectory: frame %d (time %.9g s) is %.9g s after the previous one, "
                       "the mean interval is %.9g s: the frame rate is not constant",
                       frames[k].frame, frames[k].time_s, dt, period));
    }
  }
  return rate;
}

Trajectory ReadTrajectory(const fs::path& path, const std::vector<std::string>& expected) {
  const std::string file = path.string();
  if (!fs::is_regular_file(path)) core::ThrowInput(file, 0, {}, "no such trajectory file");
  core::LineReader reader(file);
  core::FieldSplitter splitter(core::Delimiter::kTab);
  std::vector<std::string_view> fields;
  std::vector<std::string> columns;
  std::string error;
  Trajectory out;
  bool have_header = false;
  std::string_view line;
  while (reader.Next(line)) {
    const std::int64_t n = reader.line_number();
    if (core::Trim(line).empty() || line.front() == '#') continue;
    splitter.Split(line, fields, &error);
    if (!have_header) {
      out.parameters = ParseHeader(fields, file, n, expected);
      columns.assign(fields.begin(), fields.end());
      have_header = true;
      continue;
    }
    if (fields.size() != columns.size()) {
      core::ThrowInput(file, n, {},
                       core::Format("%zu fields, expected %zu (one per header column)",
                                    fields.size(), columns.size()));
    }
    const auto number = [&](std::size_t c) {
      const auto v = core::ParseDouble(core::Trim(fields[c]));
      if (!v) {
        core::ThrowInput(file, n, columns[c],
                         "'" + std::string(fields[c]) + "' is not a finite number");
      }
      return *v;
    };
    const auto integer = [&](std::size_t c) {
      const auto v = core::ParseInt(core::Trim(fields[c]));
      if (!v || *v < 0 || *v > 2147483647) {
        core::ThrowInput(file, n, columns[c],
                         "'" + std::string(fields[c]) + "' is not a non-negative integer");
      }
      return static_cast<int>(*v);
    };
    TrajectoryFrame f;
    f.time_s = number(0);
    f.frame = integer(1);
    const std::size_t p = out.parameters.size();
    f.alpha.resize(static_cast<Eigen::Index>(p));
    for (std::size_t k = 0; k < p; ++k) f.alpha(static_cast<Eigen::Index>(k)) = number(2 + k);
    for (int a = 0; a < 3; ++a) {
      f.pose.t(a) = number(2 + p + a);
      f.pose.r(a) = number(5 + p + a) / kDegPerRad;
    }
    const std::string_view cost = core::Trim(fields[8 + p]);
    f.cost = (cost == "nan" || cost == "NaN" || cost == "NA") ? std::nan("") : number(8 + p);
    f.evals = integer(9 + p);
    if (!out.frames.empty() && !(f.time_s > out.frames.back().time_s)) {
      core::ThrowInput(file, n, "time_s",
                       core::Format("time %.9g s does not increase (previous frame at %.9g s)",
                                    f.time_s, out.frames.back().time_s));
    }
    out.frames.push_back(std::move(f));
  }
  if (!have_header) core::ThrowInput(file, 0, {}, "empty trajectory file (no header)");
  return out;
}

void WriteTrajectory(const Trajectory& trajectory, const fs::path& path) {
  std::string text = "time_s\tframe";
  for (const auto& name : trajectory.parameters) text += "\t" + name;
  for (const auto& c : kPoseColumns) text += "\t" + c;
  text += "\tcost\tevals\n";
  const auto p = static_cast<Eigen::Index>(trajectory.parameters.size());
  for (std::size_t i = 0; i < trajectory.frames.size(); ++i) {
    const TrajectoryFrame& f = trajectory.frames[i];
    if (f.alpha.size() != p) {
      throw core::InputError(core::Format(
          "%s: frame %zu has %ld parameter values for %ld parameters", path.string().c_str(), i + 1,
          static_cast<long>(f.alpha.size()), static_cast<long>(p)));
    }
    text += core::FormatNumber(f.time_s) + "\t" + std::to_string(f.frame);
    for (Eigen::Index k = 0; k < p; ++k) text += "\t" + core::FormatNumber(f.alpha(k));
    for (int a = 0; a < 3; ++a) text += "\t" + core::FormatNumber(f.pose.t(a));
    for (int a = 0; a < 3; ++a) text += "\t" + core::FormatNumber(f.pose.r(a) * kDegPerRad);
    text += "\t" + (std::isnan(f.cost) ? std::string("nan") : core::FormatNumber(f.cost));
    text += "\t" + std::to_string(f.evals) + "\n";
  }
  core::PrepareOutputParent(path);
  core::WriteFileAtomically(path, text);
}

}  // namespace plavis::tracker
