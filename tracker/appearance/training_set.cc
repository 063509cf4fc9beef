#include "tracker/appearance/training_set.h"

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <unordered_map>

#include "core/error.h"
#include "core/progress.h"
#include "core/text.h"
#include "tracker/build/triangulation.h"
#include "tracker/build/tsv_table.h"

namespace plavis::tracker {
namespace fs = std::filesystem;

std::vector<Correspondence> ReadCalibrationFolder(const fs::path& dir) {
  if (!fs::is_directory(dir))
    throw core::InputError(dir.string() +
                           ": no such calibration folder (expected object.tsv "
                           "and labels.tsv, docs/FORMATS.md)");
  const TsvTable object(dir / "object.tsv", {"bead", "x", "y", "z"});
  std::unordered_map<std::string, Eigen::Vector3d> beads;
  for (std::size_t r = 0; r < object.size(); ++r) {
    const Eigen::Vector3d x(object.Number(r, "x"), object.Number(r, "y"), object.Number(r, "z"));
    if (!beads.emplace(object.At(r, "bead"), x).second)
      object.Fail(r, "bead", "duplicate bead '" + object.At(r, "bead") + "'");
  }
  const TsvTable labels(dir / "labels.tsv", {"bead", "u", "v"});
  std::vector<Correspondence> out;
  for (std::size_t r = 0; r < labels.size(); ++r) {
    const auto it = beads.find(labels.At(r, "bead"));
    if (it == beads.end())
      labels.Fail(r, "bead", "unknown bead '" + labels.At(r, "bead") + "' (not in object.tsv)");
    out.push_back(
        {it->first, it->second, Eigen::Vector2d(labels.Number(r, "u"), labels.Number(r, "v"))});
  }
  if (out.size() < 6)
    throw core::InputError(labels.name() + ": " + std::to_string(out.size()) +
                           " labelled beads, the DLT needs at least 6 (eq. 1.6)");
  return out;
}

namespace {

/// SESSION/tracking/<look>/ as read.
struct LookFolder {
  std::vector<Correspondence> calibration;
  std::vector<fs::path> images;  // per viseme of the session, in its order
};

LookFolder ReadLookFolder(const fs::path& dir, const SessionData& session) {
  if (!fs::is_directory(dir)) {
    throw core::InputError(dir.string() +
                           ": no such folder (a session filmed without the tracking camera: "
                           "film it again with plavis speaker synth)");
  }
  LookFolder out;
  out.calibration = ReadCalibrationFolder(dir / "calibration");
  const TsvTable visemes(dir / "visemes.tsv", {"viseme", "image"});
  if (visemes.size() != session.visemes.size()) {
    throw core::InputError(core::Format("%s: %zu visemes, expected the session's %zu",
                                        visemes.name().c_str(), visemes.size(),
                                        session.visemes.size()));
  }
  for (std::size_t r = 0; r < visemes.size(); ++r) {
    if (visemes.At(r, "viseme") != session.visemes[r]) {
      visemes.Fail(r, "viseme",
                   "'" + visemes.At(r, "viseme") + "', expected the session's viseme '" +
                       session.visemes[r] + "' (same order as SESSION/visemes.tsv)");
    }
    const fs::path image = dir / visemes.At(r, "image");
    if (!fs::is_regular_file(image)) visemes.Fail(r, "image", "no file " + image.string());
    out.images.push_back(image);
  }
  return out;
}

}  // namespace

std::vector<bool> HeldOutVisemes(int n, int reference, const TrainingSetOptions& o) {
  const int wanted = std::min(n - 2, static_cast<int>(std::lround(o.test_fraction * n)));
  std::vector<bool> test(n, false);
  int count = 0;
  for (int pass = 0; pass < o.test_stride && count < wanted; ++pass) {
    for (int p = (o.test_offset + pass) % o.test_stride; p < n && count < wanted;
         p += o.test_stride) {
      const int q = p == reference ? p + 1 : p;
      if (q >= n || test[q]) continue;
      test[q] = true;
      ++count;
    }
  }
  return test;
}

void CheckLookName(const std::string& look, const std::string& what) {
  if (look != "beads" && look != "teleconference") {
    throw core::InputError(what + ": '" + look + "', expected beads or teleconference");
  }
}

void TrainingSetOptions::Check() const {
  calibration.Check();
  inversion.Check();
  if (!(test_fraction >= 0 && test_fraction < 1))
    throw core::InputError(
        core::Format("training set: test_fraction = %g, expected in [0, 1)", test_fraction));
  if (test_stride < 1)
    throw core::InputError(
        core::Format("training set: test_stride = %d, expected >= 1", test_stride));
  if (test_offset < 0 || test_offset >= test_stride) {
    throw core::InputError(
        core::Format("training set: test_offset = %d, expected in [0, test_stride = %d)",
                     test_offset, test_stride));
  }
}

TriangulatedSession TriangulateSession(const SessionData& session, const ShapeModel& model,
                                       const CalibrationOptions& options, bool quiet) {
  TriangulatedSession out;
  // 1. Every studio view by DLT (eq. 1.6), as BuildModel.
  std::vector<Matrix34> cameras;
  for (std::size_t c = 0; c < session.cameras.size(); ++c) {
    std::vector<Correspondence> correspondences;
    for (const auto& [bead, uv] : session.calibration_labels[c])
      correspondences.push_back(
          {session.object_beads[bead], session.object_positions.col(bead), uv});
    out.calibration.push_back(Calibrate(session.cameras[c].name, correspondences, options));
    cameras.push_back(out.calibration.back().P);
  }
  // 2. The model's points in the session.
  std::unordered_map<std::string, int> session_index;
  for (std::size_t p = 0; p < session.points.size(); ++p)
    session_index[session.points[p].name] = static_cast<int>(p);
  std::vector<int> of_model(model.point_count());
  for (int i = 0; i < model.point_count(); ++i) {
    const auto it = session_index.find(model.points()[i].name);
    if (it == session_index.end()) {
      throw core::InputError((session.dir / "points.tsv").string() + ": no point '" +
                             model.points()[i].name + "' of the shape model");
    }
    of_model[i] = it->second;
  }
  // 3. Each point of each viseme (eq. 1.7); seen in fewer than two views: missing (NaN).
  core::Progress progress("triangulating visemes",
                          static_cast<std::int64_t>(session.visemes.size()), quiet);
  for (std::size_t v = 0; v < session.visemes.size(); ++v) {
    std::vector<std::vector<Observation>> views(session.points.size());
    for (const Label& l : session.labels[v]) views[l.point].push_back({&cameras[l.camera], l.uv});
    Eigen::Matrix3Xd world = Eigen::Matrix3Xd::Constant(3, model.point_count(), NAN);
    int missing = 0;
    for (int i = 0; i < model.point_count(); ++i) {
      if (views[of_model[i]].size() < 2) {
        ++missing;
        continue;
      }
      world.col(i) = Triangulate(model.points()[i].name, views[of_model[i]]).point;
    }
    out.world_points.push_back(std::move(world));
    out.missing.push_back(missing);
    progress.Update(static_cast<std::int64_t>(v + 1));
  }
  progress.Finish();
  return out;
}

TrainingSet BuildTrainingSet(const fs::path& session_dir, const ShapeModel& model,
                             const std::string& look, const TrainingSetOptions& options) {
  options.Check();
  CheckLookName(look, "--look");
  const SessionData session = ReadSession(session_dir);
  const LookFolder folder = ReadLookFolder(session_dir / "tracking" / look, session);

  TrainingSet set;
  set.look = look;
  // The tracking camera by DLT on its own images of the calibration object.
  set.calibration =
      Calibrate("tracking camera '" + look + "'", folder.calibration, options.calibration);
  set.camera.name = "tracking_" + look;
  set.camera.P = set.calibration.P;
  const cv::Mat first = cv::imread(folder.images.front().string(), cv::IMREAD_COLOR);
  if (first.empty())
    throw core::InputError(folder.images.front().string() + ": not a readable image");
  set.camera.width = first.cols;
  set.camera.height = first.rows;

  // (α, t, r) of each viseme: the model inverted on its triangulated points.
  TriangulatedSession triangulated =
      TriangulateSession(session, model, options.calibration, options.quiet);
  set.studio_calibration = std::move(triangulated.calibration);
  core::Progress progress("inverting the shape model",
                          static_cast<std::int64_t>(session.visemes.size()), options.quiet);
  for (std::size_t v = 0; v < session.visemes.size(); ++v) {
    TrainingViseme t;
    t.name = session.visemes[v];
    t.image = fs::absolute(folder.images[v]);
    t.missing_points = triangulated.missing[v];
    try {
      t.inversion =
          InvertShapeModel(model, triangulated.world_points[v], nullptr, options.inversion);
    } catch (const core::InputError& e) {
      throw core::InputError("viseme '" + t.name + "': " + e.what());
    }
    set.visemes.push_back(std::move(t));
    progress.Update(static_cast<std::int64_t>(v + 1));
  }
  progress.Finish();

  // The reference viseme, then the held-out 20 % (section 4.2.1).
  const int n = static_cast<int>(set.visemes.size());
  const std::string wanted = options.reference_viseme.empty() ? "rest" : options.reference_viseme;
  for (int v = 0; v < n; ++v) {
    if (set.visemes[v].name == wanted) set.reference = v;
  }
  if (set.reference < 0 && !options.reference_viseme.empty()) {
    throw core::InputError("--reference: no viseme '" + options.reference_viseme +
                           "' in the session");
  }
  if (set.reference < 0) {
    double best = INFINITY;
    for (int v = 0; v < n; ++v) {
      const double norm = set.visemes[v].inversion.alpha.norm();
      if (norm < best) best = norm, set.reference = v;
    }
  }
  const std::vector<bool> test = HeldOutVisemes(n, set.reference, options);
  for (int v = 0; v < n; ++v) {
    set.visemes[v].test = test[v];
    (test[v] ? set.test : set.train).push_back(v);
  }
  return set;
}

std::string TrainingTsv(const TrainingSet& set, const ShapeModel& model) {
  std::string out = "viseme\tsplit";
  for (const auto& name : model.parameter_names()) out += "\t" + name;
  out += "\ttx\tty\ttz\trx\try\trz\trms_mm\n";
  constexpr double kDegrees = 180 / std::numbers::pi;
  for (const TrainingViseme& v : set.visemes) {
    out += v.name + (v.test ? "\ttest" : "\ttrain");
    for (Eigen::Index k = 0; k < v.inversion.alpha.size(); ++k)
      out += "\t" + core::FormatNumber(v.inversion.alpha(k));
    for (int k = 0; k < 3; ++k) out += "\t" + core::FormatNumber(v.inversion.pose.t(k));
    for (int k = 0; k < 3; ++k) out += "\t" + core::FormatNumber(v.inversion.pose.r(k) * kDegrees);
    out += "\t" + core::FormatNumber(v.inversion.rms_mm) + "\n";
  }
  return out;
}

std::string CameraTsv(const TrainingSet& set) {
  std::string out = "camera\twidth\theight";
  for (int i = 1; i <= 3; ++i) {
    for (int j = 1; j <= 4; ++j) out += core::Format("\tP%d%d", i, j);
  }
  out += "\trms_px\n" + set.camera.name + "\t" + std::to_string(set.camera.width) + "\t" +
         std::to_string(set.camera.height);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 4; ++j) out += "\t" + core::FormatNumber(set.camera.P(i, j));
  }
  return out + "\t" + core::FormatNumber(set.calibration.rms_px) + "\n";
}

}  // namespace plavis::tracker
