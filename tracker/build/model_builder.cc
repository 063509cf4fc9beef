#include "tracker/build/model_builder.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <unordered_map>

#include "core/atomic_output.h"
#include "core/error.h"
#include "core/progress.h"
#include "core/text.h"
#include "tracker/build/rigid_fit.h"
#include "tracker/build/triangulation.h"
#include "tracker/model/point_groups.h"

namespace plavis::tracker {
namespace fs = std::filesystem;
using core::Json;

namespace {

/// A TSV file with a required header, read row by row with named columns.
class Table {
 public:
  Table(const fs::path& path, const std::vector<std::string>& required) : name_(path.string()) {
    const std::string text = core::ReadFile(path);
    std::int64_t line_number = 0;
    for (std::string_view line : core::Split(text, '\n')) {
      ++line_number;
      if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
      if (core::Trim(line).empty() || line.front() == '#') continue;
      const auto fields = core::Split(line, '\t');
      if (header_.empty()) {
        for (const auto f : fields) header_.emplace_back(core::Trim(f));
        for (const auto& r : required) {
          if (std::find(header_.begin(), header_.end(), r) == header_.end()) {
            core::ThrowInput(name_, line_number, {}, "missing column '" + r + "'");
          }
        }
        continue;
      }
      if (fields.size() != header_.size()) {
        core::ThrowInput(name_, line_number, {},
                         "expected " + std::to_string(header_.size()) +
                             " tab-separated fields, got " + std::to_string(fields.size()));
      }
      rows_.emplace_back();
      for (const auto f : fields) rows_.back().emplace_back(core::Trim(f));
      lines_.push_back(line_number);
    }
    if (header_.empty()) core::ThrowInput(name_, 0, {}, "empty file (expected a header)");
  }

  std::size_t size() const { return rows_.size(); }
  int Column(const std::string& name) const {
    const auto it = std::find(header_.begin(), header_.end(), name);
    return it == header_.end() ? -1 : static_cast<int>(it - header_.begin());
  }
  const std::string& At(std::size_t row, const std::string& column) const {
    return rows_[row][Column(column)];
  }
  double Number(std::size_t row, const std::string& column) const {
    const auto v = core::ParseDouble(At(row, column));
    if (!v) Fail(row, column, "expected a finite number, got '" + At(row, column) + "'");
    return *v;
  }
  [[noreturn]] void Fail(std::size_t row, const std::string& column,
                         const std::string& what) const {
    core::ThrowInput(name_, lines_[row], column, what);
  }
  const std::vector<std::string>& header() const { return header_; }

 private:
  std::string name_;
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> rows_;
  std::vector<std::int64_t> lines_;
};

template <typename Map>
int Lookup(const Map& map, const std::string& key, const Table& table, std::size_t row,
           const std::string& column, const char* what) {
  const auto it = map.find(key);
  if (it == map.end()) table.Fail(row, column, std::string("unknown ") + what + " '" + key + "'");
  return it->second;
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double Correlation(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  const Eigen::VectorXd x = a.array() - a.mean();
  const Eigen::VectorXd y = b.array() - b.mean();
  const double d = std::sqrt(x.squaredNorm() * y.squaredNorm());
  return d > 0 ? x.dot(y) / d : 0.0;
}

std::vector<int> PointsIn(const std::vector<ModelPoint>& points, std::string_view group) {
  std::vector<int> out;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (points[i].InGroup(group)) out.push_back(static_cast<int>(i));
  }
  return out;
}

}  // namespace

SessionData ReadSession(const fs::path& dir) {
  SessionData s;
  s.dir = dir;
  if (!fs::is_directory(dir)) throw core::InputError(dir.string() + ": not a session folder");
  const fs::path session_json = dir / "session.json";
  Json meta = core::ParseJson(core::ReadFile(session_json), session_json.string());
  if (!meta.contains("cameras") || !meta["cameras"].is_array() || meta["cameras"].empty()) {
    throw core::InputError(session_json.string() + ": field 'cameras': expected a non-empty array");
  }
  std::unordered_map<std::string, int> camera_index, point_index, bead_index, viseme_index;
  for (const auto& c : meta["cameras"]) {
    Camera camera;
    camera.name = c.value("name", std::string());
    camera.width = c.value("width", 0);
    camera.height = c.value("height", 0);
    if (camera.name.empty() || camera.width <= 0 || camera.height <= 0) {
      throw core::InputError(session_json.string() +
                             ": field 'cameras': each needs a name, width and height");
    }
    camera_index[camera.name] = static_cast<int>(s.cameras.size());
    s.cameras.push_back(camera);
  }

  const Table points(dir / "points.tsv", {"point", "groups"});
  for (std::size_t r = 0; r < points.size(); ++r) {
    ModelPoint p;
    p.name = points.At(r, "point");
    if (p.name.empty()) points.Fail(r, "point", "empty point name");
    for (const auto g : core::Split(points.At(r, "groups"), ',')) {
      if (!core::Trim(g).empty()) p.groups.emplace_back(core::Trim(g));
    }
    if (!point_index.emplace(p.name, static_cast<int>(s.points.size())).second) {
      points.Fail(r, "point", "duplicate point '" + p.name + "'");
    }
    s.points.push_back(std::move(p));
  }

  const Table object(dir / "calibration" / "object.tsv", {"bead", "x", "y", "z"});
  s.object_positions.resize(3, static_cast<Eigen::Index>(object.size()));
  for (std::size_t r = 0; r < object.size(); ++r) {
    const std::string& bead = object.At(r, "bead");
    if (!bead_index.emplace(bead, static_cast<int>(r)).second)
      object.Fail(r, "bead", "duplicate bead '" + bead + "'");
    s.object_beads.push_back(bead);
    s.object_positions.col(r) =
        Eigen::Vector3d(object.Number(r, "x"), object.Number(r, "y"), object.Number(r, "z"));
  }
  const Table calibration(dir / "calibration" / "labels.tsv", {"camera", "bead", "u", "v"});
  s.calibration_labels.resize(s.cameras.size());
  for (std::size_t r = 0; r < calibration.size(); ++r) {
    const int c =
        Lookup(camera_index, calibration.At(r, "camera"), calibration, r, "camera", "camera");
    const int b = Lookup(bead_index, calibration.At(r, "bead"), calibration, r, "bead", "bead");
    s.calibration_labels[c].emplace_back(
        b, Eigen::Vector2d(calibration.Number(r, "u"), calibration.Number(r, "v")));
  }

  const Table visemes(dir / "visemes.tsv", {"viseme"});
  for (std::size_t r = 0; r < visemes.size(); ++r) {
    const std::string& v = visemes.At(r, "viseme");
    if (!viseme_index.emplace(v, static_cast<int>(r)).second)
      visemes.Fail(r, "viseme", "duplicate viseme '" + v + "'");
    s.visemes.push_back(v);
  }
  if (s.visemes.size() < 2)
    throw core::InputError((dir / "visemes.tsv").string() + ": needs at least 2 visemes");
  const Table labels(dir / "labels.tsv", {"viseme", "camera", "point", "u", "v"});
  s.labels.resize(s.visemes.size());
  for (std::size_t r = 0; r < labels.size(); ++r) {
    const int v = Lookup(viseme_index, labels.At(r, "viseme"), labels, r, "viseme", "viseme");
    Label l;
    l.camera = Lookup(camera_index, labels.At(r, "camera"), labels, r, "camera", "camera");
    l.point = Lookup(point_index, labels.At(r, "point"), labels, r, "point", "point");
    l.uv = Eigen::Vector2d(labels.Number(r, "u"), labels.Number(r, "v"));
    s.labels[v].push_back(l);
  }

  // Ground truth, when present.
  if (fs::exists(dir / "truth" / "points3d.tsv")) {
    SessionData::Truth truth;
    const Table cams(dir / "truth" / "cameras.tsv", {"camera"});
    truth.cameras.assign(s.cameras.size(), Matrix34::Zero());
    for (std::size_t r = 0; r < cams.size(); ++r) {
      const int c = Lookup(camera_index, cams.At(r, "camera"), cams, r, "camera", "camera");
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 4; ++j)
          truth.cameras[c](i, j) =
              cams.Number(r, "P" + std::to_string(i + 1) + std::to_string(j + 1));
      }
    }
    truth.points_in_skull.assign(s.visemes.size(),
                                 Eigen::Matrix3Xd::Constant(3, s.points.size(), NAN));
    const Table pts(dir / "truth" / "points3d.tsv", {"viseme", "point", "x", "y", "z"});
    for (std::size_t r = 0; r < pts.size(); ++r) {
      const int v = Lookup(viseme_index, pts.At(r, "viseme"), pts, r, "viseme", "viseme");
      const int p = Lookup(point_index, pts.At(r, "point"), pts, r, "point", "point");
      truth.points_in_skull[v].col(p) =
          Eigen::Vector3d(pts.Number(r, "x"), pts.Number(r, "y"), pts.Number(r, "z"));
    }
    truth.world_from_skull.resize(s.visemes.size());
    const Table poses(dir / "truth" / "head_poses.tsv",
                      {"viseme", "tx", "ty", "tz", "rx", "ry", "rz"});
    for (std::size_t r = 0; r < poses.size(); ++r) {
      const int v = Lookup(viseme_index, poses.At(r, "viseme"), poses, r, "viseme", "viseme");
      truth.world_from_skull[v].t =
          Eigen::Vector3d(poses.Number(r, "tx"), poses.Number(r, "ty"), poses.Number(r, "tz"));
      truth.world_from_skull[v].r =
          Eigen::Vector3d(poses.Number(r, "rx"), poses.Number(r, "ry"), poses.Number(r, "rz"));
    }
    const Table controls(dir / "truth" / "controls.tsv", {"viseme"});
    for (const auto& h : controls.header()) {
      if (h != "viseme") truth.control_names.push_back(h);
    }
    truth.controls = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(s.visemes.size()),
                                           static_cast<Eigen::Index>(truth.control_names.size()));
    for (std::size_t r = 0; r < controls.size(); ++r) {
      const int v = Lookup(viseme_index, controls.At(r, "viseme"), controls, r, "viseme", "viseme");
      for (std::size_t k = 0; k < truth.control_names.size(); ++k)
        truth.controls(v, k) = controls.Number(r, truth.control_names[k]);
    }
    s.truth = std::move(truth);
  }
  return s;
}

bool BuildOptions::Check(std::string* error) const { return calibration.Check(error); }

BuildResult BuildModel(const SessionData& session, const BuildOptions& options) {
  std::string error;
  if (!options.Check(&error)) throw core::InputError(error);
  const auto start = std::chrono::steady_clock::now();
  struct Partial {
    std::vector<CalibrationResult> calibration;
    Eigen::MatrixXd data;
    std::vector<RigidMotion> world_from_skull;
    std::vector<Eigen::Matrix3Xd> world_points;
  } result;
  const std::size_t n_points = session.points.size();
  const std::size_t n_visemes = session.visemes.size();

  // 1. Calibration of every view (1.3.2.2).
  std::vector<Camera> cameras = session.cameras;
  for (std::size_t c = 0; c < cameras.size(); ++c) {
    std::vector<Correspondence> correspondences;
    for (const auto& [bead, uv] : session.calibration_labels[c]) {
      correspondences.push_back(
          {session.object_beads[bead], session.object_positions.col(bead), uv});
    }
    result.calibration.push_back(Calibrate(cameras[c].name, correspondences, options.calibration));
    cameras[c].P = result.calibration.back().P;
  }

  // 2. Triangulation of every point of every viseme (1.4.1.1, eq. 1.7).
  const auto triangulate_viseme = [&](std::size_t v) {
    std::vector<std::vector<Observation>> views(n_points);
    for (const Label& l : session.labels[v]) views[l.point].push_back({&cameras[l.camera].P, l.uv});
    Eigen::Matrix3Xd world(3, n_points);
    for (std::size_t p = 0; p < n_points; ++p) {
      try {
        world.col(p) = Triangulate(session.points[p].name, views[p]).point;
      } catch (const core::InputError& e) {
        throw core::InputError("viseme '" + session.visemes[v] + "': " + e.what());
      }
    }
    return world;
  };
  core::Progress progress("triangulating visemes", static_cast<std::int64_t>(n_visemes),
                          options.quiet);
  result.world_points.resize(n_visemes);
  for (std::size_t v = 0; v < n_visemes; ++v) {
    result.world_points[v] = triangulate_viseme(v);
    progress.Update(static_cast<std::int64_t>(v + 1));
  }
  progress.Finish();

  // 3. The skull frame of the reference posture (1.4.2): origin at the upper incisors, x from
  //    the right to the left rigid points, y towards the midline rigid points (nose bridge,
  //    forehead), z = x × y out of the face.
  std::size_t reference = 0;
  const std::string wanted = options.reference_viseme.empty() ? "rest" : options.reference_viseme;
  const auto found = std::find(session.visemes.begin(), session.visemes.end(), wanted);
  if (found != session.visemes.end()) {
    reference = static_cast<std::size_t>(found - session.visemes.begin());
  } else if (!options.reference_viseme.empty()) {
    throw core::InputError("--reference: no viseme '" + options.reference_viseme +
                           "' in the session");
  }
  const std::vector<int> incisors = PointsIn(session.points, groups::kUpperIncisors);
  const std::vector<int> rigid = PointsIn(session.points, groups::kRigid);
  if (incisors.size() != 1) {
    throw core::InputError(
        "points.tsv: expected exactly one point in group 'upper_incisors' (the skull frame's "
        "origin), got " +
        std::to_string(incisors.size()));
  }
  if (rigid.size() < 3) {
    throw core::InputError(
        "points.tsv: expected at least 3 points in group 'rigid' (head motion), got " +
        std::to_string(rigid.size()));
  }
  const Eigen::Matrix3Xd& ref = result.world_points[reference];
  Eigen::Vector3d left = Eigen::Vector3d::Zero(), right = Eigen::Vector3d::Zero(),
                  mid = Eigen::Vector3d::Zero();
  int n_left = 0, n_right = 0, n_mid = 0;
  for (const int p : rigid) {
    if (session.points[p].InGroup(groups::kLeft)) {
      left += ref.col(p), ++n_left;
    } else if (session.points[p].InGroup(groups::kRight)) {
      right += ref.col(p), ++n_right;
    } else {
      mid += ref.col(p), ++n_mid;
    }
  }
  if (n_left == 0 || n_right == 0 || n_mid == 0) {
    throw core::InputError(
        "points.tsv: the 'rigid' group needs points tagged 'left', 'right' and on the midline "
        "(neither)");
  }
  const Eigen::Vector3d origin = ref.col(incisors[0]);
  const Eigen::Vector3d x = (left / n_left - right / n_right).normalized();
  const Eigen::Vector3d y = (mid / n_mid - origin - (mid / n_mid - origin).dot(x) * x).normalized();
  const Eigen::Vector3d z = x.cross(y);
  Eigen::Matrix3d skull_from_world_rotation;
  skull_from_world_rotation.row(0) = x.transpose();
  skull_from_world_rotation.row(1) = y.transpose();
  skull_from_world_rotation.row(2) = z.transpose();
  RigidMotion reference_pose;  // world_from_skull of the reference posture
  reference_pose.r = EulerAngles(skull_from_world_rotation.transpose());
  reference_pose.t = origin;

  // 4. Head motion of every posture from the rigid points (eq. 1.8-1.9), then every point in the
  //    skull frame.
  std::vector<RigidPointLabels> rigid_template;
  for (const int p : rigid) {
    rigid_template.push_back({session.points[p].name, reference_pose.ApplyInverse(ref.col(p)), {}});
  }
  result.data.resize(static_cast<Eigen::Index>(n_visemes), static_cast<Eigen::Index>(3 * n_points));
  result.world_from_skull.resize(n_visemes);
  for (std::size_t v = 0; v < n_visemes; ++v) {
    std::vector<RigidPointLabels> labelled = rigid_template;
    for (const Label& l : session.labels[v]) {
      const auto it = std::find(rigid.begin(), rigid.end(), l.point);
      if (it != rigid.end())
        labelled[it - rigid.begin()].labels.emplace_back(&cameras[l.camera].P, l.uv);
    }
    const RigidFitResult fit = FitRigidMotion(session.visemes[v], labelled);
    result.world_from_skull[v] = fit.world_from_skull;
    for (std::size_t p = 0; p < n_points; ++p) {
      result.data.block<1, 3>(static_cast<Eigen::Index>(v), static_cast<Eigen::Index>(3 * p)) =
          fit.world_from_skull.ApplyInverse(result.world_points[v].col(p)).transpose();
    }
  }

  // 5. The guided factor analysis (1.5).
  GuidedPcaResult pca = RunGuidedPca(result.data, session.points);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  // 6. The measures of 1.6 (build-report.json).
  Json report;
  report["format"] = "plavis-build-report-1";
  report["session"] = session.dir.string();
  report["visemes"] = n_visemes;
  report["points"] = n_points;
  report["reference_viseme"] = session.visemes[reference];
  Json calibration_rms = Json::object();
  for (std::size_t c = 0; c < cameras.size(); ++c)
    calibration_rms[cameras[c].name] = result.calibration[c].rms_px;
  report["calibration_rms_px"] = calibration_rms;
  if (session.truth) {
    std::vector<double> errors;
    double sum2 = 0;
    for (std::size_t v = 0; v < n_visemes; ++v) {
      for (std::size_t p = 0; p < n_points; ++p) {
        const Eigen::Vector3d truth_world =
            session.truth->world_from_skull[v].Apply(session.truth->points_in_skull[v].col(p));
        const double e = (result.world_points[v].col(p) - truth_world).norm();
        errors.push_back(e);
        sum2 += e * e;
      }
    }
    report["triangulation_rms_mm"] = std::sqrt(sum2 / errors.size());
    report["triangulation_median_mm"] = Median(errors);
    report["triangulation_max_mm"] = *std::max_element(errors.begin(), errors.end());
  } else {
    report["triangulation_rms_mm"] = nullptr;
  }
  Json variance = Json::object();
  const auto& names = pca.model.parameter_names();
  for (std::size_t k = 0; k < names.size(); ++k)
    variance[names[k]] = pca.variance_explained_percent[k];
  variance["cumulative"] = pca.cumulative_percent;
  report["variance_explained"] = variance;
  Json viseme_rms = Json::object();
  Json viseme_deviation = Json::object();
  std::vector<double> rms_values;
  const Eigen::VectorXd mean = pca.model.mean();
  for (std::size_t v = 0; v < n_visemes; ++v) {
    double residual2 = 0, deviation2 = 0;
    for (std::size_t p = 0; p < n_points; ++p) {
      residual2 += pca.residual.block<1, 3>(v, 3 * p).squaredNorm();
      deviation2 +=
          (result.data.block<1, 3>(v, 3 * p) - mean.segment<3>(3 * p).transpose()).squaredNorm();
    }
    const double rms = std::sqrt(residual2 / n_points);
    viseme_rms[session.visemes[v]] = rms;
    viseme_deviation[session.visemes[v]] = std::sqrt(deviation2 / n_points);
    rms_values.push_back(rms);
  }
  report["viseme_rms_mm"] = viseme_rms;
  report["viseme_deviation_mm"] = viseme_deviation;
  report["modelling_error_median_mm"] = Median(rms_values);
  report["modelling_error_max_mm"] = *std::max_element(rms_values.begin(), rms_values.end());
  if (session.truth) {
    // The learned parameters against the world's controls they are named after.
    static const std::map<std::string, std::string> kMeaning = {{"jaw1", "jaw_open_deg"},
                                                                {"lips1", "lip_rounding"},
                                                                {"lips2", "lower_lip_raise_mm"},
                                                                {"lips3", "upper_lip_raise_mm"},
                                                                {"lips4", "smile"},
                                                                {"jaw2", "jaw_protrusion_mm"},
                                                                {"lar1", "larynx_mm"}};
    Json correlation = Json::object();
    Json table = Json::object();
    for (std::size_t k = 0; k < names.size(); ++k) {
      Json row = Json::object();
      for (std::size_t c = 0; c < session.truth->control_names.size(); ++c) {
        row[session.truth->control_names[c]] =
            Correlation(pca.factors.col(k), session.truth->controls.col(c));
      }
      table[names[k]] = row;
      const auto it = kMeaning.find(names[k]);
      if (it != kMeaning.end() && row.contains(it->second)) {
        correlation[names[k]] = {{"control", it->second}, {"r", row[it->second]}};
      }
    }
    report["parameter_control_correlation"] = correlation;
    report["parameter_control_correlation_table"] = table;
  }
  report["build_seconds"] = seconds;
  return BuildResult{std::move(pca),
                     std::move(result.calibration),
                     std::move(result.data),
                     std::move(result.world_from_skull),
                     std::move(result.world_points),
                     std::move(report)};
}

}  // namespace plavis::tracker
