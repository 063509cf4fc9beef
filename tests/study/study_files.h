#pragma once
// Reading a study's files back in the study tests: TSV tables, the shape model from its own
// files (X = X0 + M α from mean.tsv and modes.tsv), 3D RMS errors recomputed from trajectories.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace plavis::study {
namespace fs = std::filesystem;

/// A TSV file as header → column of strings (comment lines skipped).
using Table = std::map<std::string, std::vector<std::string>>;
inline Table ReadTsv(const fs::path& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in) << path;
  std::string line;
  std::vector<std::string> header;
  Table t;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> fields;
    std::stringstream s(line);
    for (std::string f; std::getline(s, f, '\t');) fields.push_back(f);
    if (header.empty()) {
      header = fields;
      continue;
    }
    for (std::size_t i = 0; i < header.size(); ++i) t[header[i]].push_back(fields.at(i));
  }
  return t;
}

/// The shape model as its files give it: X0 (3N) and M (3N × parameters).
struct Model {
  std::vector<std::string> parameters;
  Eigen::VectorXd x0;
  Eigen::MatrixXd m;
};
inline Model ReadModel(const fs::path& dir) {
  const Table mean = ReadTsv(dir / "mean.tsv"), modes = ReadTsv(dir / "modes.tsv");
  Model model;
  for (const auto& [column, values] : modes)
    if (column != "coordinate") model.parameters.push_back(column);
  const std::size_t n = mean.at("name").size();
  model.x0.resize(3 * n);
  model.m.resize(3 * n, model.parameters.size());
  std::map<std::string, std::size_t> row;
  for (std::size_t r = 0; r < modes.at("coordinate").size(); ++r)
    row[modes.at("coordinate")[r]] = r;
  const char* axes[3] = {"x", "y", "z"};
  for (std::size_t i = 0; i < n; ++i) {
    for (int a = 0; a < 3; ++a) {
      model.x0[3 * i + a] = std::stod(mean.at(axes[a])[i]);
      const std::size_t r = row.at(mean.at("name")[i] + "." + axes[a]);
      for (std::size_t p = 0; p < model.parameters.size(); ++p)
        model.m(3 * i + a, p) = std::stod(modes.at(model.parameters[p])[r]);
    }
  }
  return model;
}

inline Eigen::VectorXd Alpha(const Table& t, const Model& model, std::size_t row) {
  Eigen::VectorXd a(model.parameters.size());
  for (std::size_t p = 0; p < model.parameters.size(); ++p)
    a[p] = std::stod(t.at(model.parameters[p])[row]);
  return a;
}

/// sqrt((1/N) Σ ‖X_i(a) − X_i(b)‖²), X = X0 + M α (the thesis's 3D RMS over all points).
inline double Rms(const Model& model, const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  const Eigen::VectorXd xa = model.x0 + model.m * a, xb = model.x0 + model.m * b;
  return std::sqrt((xa - xb).squaredNorm() / (model.x0.size() / 3));
}

inline std::vector<double> PerFrameRms(const Model& model, const fs::path& truth,
                                       const fs::path& track) {
  const Table t = ReadTsv(truth), k = ReadTsv(track);
  EXPECT_EQ(t.at("frame").size(), k.at("frame").size());
  std::vector<double> rms;
  for (std::size_t f = 0; f < t.at("frame").size(); ++f)
    rms.push_back(Rms(model, Alpha(k, model, f), Alpha(t, model, f)));
  return rms;
}

inline double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2;
}

}  // namespace plavis::study
