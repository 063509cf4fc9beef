#include "tracker/build/model_builder.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>

#include "core/error.h"
#include "core/progress.h"
#include "tracker/build/rigid_fit.h"
#include "tracker/build/triangulation.h"
#include "tracker/model/point_groups.h"

namespace plavis::tracker {
using core::Json;

namespace {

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

/// What the phases before the factor analysis reconstruct from the session.
struct Reconstruction {
  std::vector<Camera> cameras;                 ///< the session's, P calibrated
  std::vector<CalibrationResult> calibration;  ///< per camera
  std::vector<Eigen::Matrix3Xd> world_points;  ///< per viseme, triangulated
  std::size_t reference = 0;                   ///< the viseme that defines the skull frame
  Eigen::MatrixXd data;                        ///< visemes × 3N, skull frame, mm
  std::vector<RigidMotion> world_from_skull;   ///< per viseme, estimated
};

/// The points that define the skull frame: its origin and the rigid points of head motion.
struct SkullPoints {
  int incisors = -1;
  std::vector<int> rigid;
};

// ---------------------------------------------------------------------------------------------
// Phases 1-4: from the labels to every posture in the skull frame.

/// 1. Calibration of every view (1.3.2.2): sets each camera's P.
std::vector<CalibrationResult> CalibrateViews(const SessionData& session,
                                              const CalibrationOptions& options,
                                              std::vector<Camera>* cameras) {
  std::vector<CalibrationResult> out;
  for (std::size_t c = 0; c < cameras->size(); ++c) {
    std::vector<Correspondence> correspondences;
    for (const auto& [bead, uv] : session.calibration_labels[c]) {
      correspondences.push_back(
          {session.object_beads[bead], session.object_positions.col(bead), uv});
    }
    out.push_back(Calibrate((*cameras)[c].name, correspondences, options));
    (*cameras)[c].P = out.back().P;
  }
  return out;
}

/// Every point of viseme v triangulated from its labels (1.4.1.1, eq. 1.7).
Eigen::Matrix3Xd TriangulateViseme(const SessionData& session, const std::vector<Camera>& cameras,
                                   std::size_t v) {
  const std::size_t n_points = session.points.size();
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
}

/// 2. Triangulation of every point of every viseme.
std::vector<Eigen::Matrix3Xd> TriangulateVisemes(const SessionData& session,
                                                 const std::vector<Camera>& cameras, bool quiet) {
  const std::size_t n_visemes = session.visemes.size();
  core::Progress progress("triangulating visemes", static_cast<std::int64_t>(n_visemes), quiet);
  std::vector<Eigen::Matrix3Xd> out(n_visemes);
  for (std::size_t v = 0; v < n_visemes; ++v) {
    out[v] = TriangulateViseme(session, cameras, v);
    progress.Update(static_cast<std::int64_t>(v + 1));
  }
  progress.Finish();
  return out;
}

/// The reference posture: the one asked for, else "rest" if filmed, else the first viseme.
std::size_t ReferenceViseme(const SessionData& session, const std::string& asked) {
  const std::string wanted = asked.empty() ? "rest" : asked;
  const auto found = std::find(session.visemes.begin(), session.visemes.end(), wanted);
  if (found != session.visemes.end()) {
    return static_cast<std::size_t>(found - session.visemes.begin());
  }
  if (!asked.empty()) {
    throw core::InputError("--reference: no viseme '" + asked + "' in the session");
  }
  return 0;
}

SkullPoints FindSkullPoints(const SessionData& session) {
  const std::vector<int> incisors = PointsIn(session.points, groups::kUpperIncisors);
  std::vector<int> rigid = PointsIn(session.points, groups::kRigid);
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
  return {incisors[0], std::move(rigid)};
}

/// 3. The skull frame of the reference posture (1.4.2), as its world_from_skull: origin at
///    the upper incisors, x from the right to the left rigid points, y towards the midline
///    rigid points (nose bridge, forehead), z = x × y out of the face.
RigidMotion ReferencePose(const SessionData& session, const SkullPoints& skull,
                          const Eigen::Matrix3Xd& ref) {
  Eigen::Vector3d left = Eigen::Vector3d::Zero(), right = Eigen::Vector3d::Zero(),
                  mid = Eigen::Vector3d::Zero();
  int n_left = 0, n_right = 0, n_mid = 0;
  for (const int p : skull.rigid) {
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
  const Eigen::Vector3d origin = ref.col(skull.incisors);
  const Eigen::Vector3d x = (left / n_left - right / n_right).normalized();
  const Eigen::Vector3d y = (mid / n_mid - origin - (mid / n_mid - origin).dot(x) * x).normalized();
  const Eigen::Vector3d z = x.cross(y);
  Eigen::Matrix3d skull_from_world_rotation;
  skull_from_world_rotation.row(0) = x.transpose();
  skull_from_world_rotation.row(1) = y.transpose();
  skull_from_world_rotation.row(2) = z.transpose();
  RigidMotion reference_pose;
  reference_pose.r = EulerAngles(skull_from_world_rotation.transpose());
  reference_pose.t = origin;
  return reference_pose;
}

/// 4. Head motion of every posture from the rigid points (eq. 1.8-1.9), then every point in
///    the skull frame (r->data, r->world_from_skull).
void RemoveHeadMotion(const SessionData& session, const std::vector<int>& rigid,
                      const RigidMotion& reference_pose, Reconstruction* r) {
  const std::size_t n_points = session.points.size();
  const std::size_t n_visemes = session.visemes.size();
  const Eigen::Matrix3Xd& ref = r->world_points[r->reference];
  std::vector<RigidPointLabels> rigid_template;
  for (const int p : rigid) {
    rigid_template.push_back({session.points[p].name, reference_pose.ApplyInverse(ref.col(p)), {}});
  }
  r->data.resize(static_cast<Eigen::Index>(n_visemes), static_cast<Eigen::Index>(3 * n_points));
  r->world_from_skull.resize(n_visemes);
  for (std::size_t v = 0; v < n_visemes; ++v) {
    std::vector<RigidPointLabels> labelled = rigid_template;
    for (const Label& l : session.labels[v]) {
      const auto it = std::find(rigid.begin(), rigid.end(), l.point);
      if (it != rigid.end())
        labelled[it - rigid.begin()].labels.emplace_back(&r->cameras[l.camera].P, l.uv);
    }
    const RigidFitResult fit = FitRigidMotion(session.visemes[v], labelled);
    r->world_from_skull[v] = fit.world_from_skull;
    for (std::size_t p = 0; p < n_points; ++p) {
      r->data.block<1, 3>(static_cast<Eigen::Index>(v), static_cast<Eigen::Index>(3 * p)) =
          fit.world_from_skull.ApplyInverse(r->world_points[v].col(p)).transpose();
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Phase 6: the measures of 1.6 (build-report.json).

/// The session, the reference and each camera's calibration residual.
void ReportSession(const SessionData& session, const Reconstruction& r, Json* report) {
  (*report)["format"] = "plavis-build-report-1";
  (*report)["session"] = session.dir.string();
  (*report)["visemes"] = session.visemes.size();
  (*report)["points"] = session.points.size();
  (*report)["reference_viseme"] = session.visemes[r.reference];
  Json calibration_rms = Json::object();
  for (std::size_t c = 0; c < r.cameras.size(); ++c)
    calibration_rms[r.cameras[c].name] = r.calibration[c].rms_px;
  (*report)["calibration_rms_px"] = calibration_rms;
}

/// The triangulation error against the ground truth, when the session has it.
void ReportTriangulation(const SessionData& session, const Reconstruction& r, Json* report) {
  if (!session.truth) {
    (*report)["triangulation_rms_mm"] = nullptr;
    return;
  }
  std::vector<double> errors;
  double sum2 = 0;
  for (std::size_t v = 0; v < session.visemes.size(); ++v) {
    for (std::size_t p = 0; p < session.points.size(); ++p) {
      const Eigen::Vector3d truth_world =
          session.truth->world_from_skull[v].Apply(session.truth->points_in_skull[v].col(p));
      const double e = (r.world_points[v].col(p) - truth_world).norm();
      errors.push_back(e);
      sum2 += e * e;
    }
  }
  (*report)["triangulation_rms_mm"] = std::sqrt(sum2 / errors.size());
  (*report)["triangulation_median_mm"] = Median(errors);
  (*report)["triangulation_max_mm"] = *std::max_element(errors.begin(), errors.end());
}

/// The variance each parameter explains (table 1.1).
void ReportVariance(const GuidedPcaResult& pca, Json* report) {
  Json variance = Json::object();
  const auto& names = pca.model.parameter_names();
  for (std::size_t k = 0; k < names.size(); ++k)
    variance[names[k]] = pca.variance_explained_percent[k];
  variance["cumulative"] = pca.cumulative_percent;
  (*report)["variance_explained"] = variance;
}

/// Each viseme's modelling residual and its deviation from the mean, and the modelling error.
void ReportVisemeResiduals(const SessionData& session, const Reconstruction& r,
                           const GuidedPcaResult& pca, Json* report) {
  const std::size_t n_points = session.points.size();
  Json viseme_rms = Json::object();
  Json viseme_deviation = Json::object();
  std::vector<double> rms_values;
  const Eigen::VectorXd mean = pca.model.mean();
  for (std::size_t v = 0; v < session.visemes.size(); ++v) {
    double residual2 = 0, deviation2 = 0;
    for (std::size_t p = 0; p < n_points; ++p) {
      residual2 += pca.residual.block<1, 3>(v, 3 * p).squaredNorm();
      deviation2 +=
          (r.data.block<1, 3>(v, 3 * p) - mean.segment<3>(3 * p).transpose()).squaredNorm();
    }
    const double rms = std::sqrt(residual2 / n_points);
    viseme_rms[session.visemes[v]] = rms;
    viseme_deviation[session.visemes[v]] = std::sqrt(deviation2 / n_points);
    rms_values.push_back(rms);
  }
  (*report)["viseme_rms_mm"] = viseme_rms;
  (*report)["viseme_deviation_mm"] = viseme_deviation;
  (*report)["modelling_error_median_mm"] = Median(rms_values);
  (*report)["modelling_error_max_mm"] = *std::max_element(rms_values.begin(), rms_values.end());
}

/// The learned parameters against the world's controls they are named after, when the session
/// has the ground truth.
void ReportControlCorrelation(const SessionData& session, const GuidedPcaResult& pca,
                              Json* report) {
  if (!session.truth) return;
  static const std::map<std::string, std::string> kMeaning = {{"jaw1", "jaw_open_deg"},
                                                              {"lips1", "lip_rounding"},
                                                              {"lips2", "lower_lip_raise_mm"},
                                                              {"lips3", "upper_lip_raise_mm"},
                                                              {"lips4", "smile"},
                                                              {"jaw2", "jaw_protrusion_mm"},
                                                              {"lar1", "larynx_mm"}};
  const auto& names = pca.model.parameter_names();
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
  (*report)["parameter_control_correlation"] = correlation;
  (*report)["parameter_control_correlation_table"] = table;
}

Json MeasureBuild(const SessionData& session, const Reconstruction& r, const GuidedPcaResult& pca) {
  Json report;
  ReportSession(session, r, &report);
  ReportTriangulation(session, r, &report);
  ReportVariance(pca, &report);
  ReportVisemeResiduals(session, r, pca, &report);
  ReportControlCorrelation(session, pca, &report);
  return report;
}

}  // namespace

void BuildOptions::Check() const { calibration.Check(); }

BuildResult BuildModel(const SessionData& session, const BuildOptions& options) {
  options.Check();
  const auto start = std::chrono::steady_clock::now();
  Reconstruction r;
  r.cameras = session.cameras;
  r.calibration = CalibrateViews(session, options.calibration, &r.cameras);
  r.world_points = TriangulateVisemes(session, r.cameras, options.quiet);
  r.reference = ReferenceViseme(session, options.reference_viseme);
  const SkullPoints skull = FindSkullPoints(session);
  const RigidMotion reference_pose = ReferencePose(session, skull, r.world_points[r.reference]);
  RemoveHeadMotion(session, skull.rigid, reference_pose, &r);

  // 5. The guided factor analysis (1.5).
  GuidedPcaResult pca = RunGuidedPca(r.data, session.points);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  Json report = MeasureBuild(session, r, pca);
  report["build_seconds"] = seconds;
  return BuildResult{std::move(pca),
                     std::move(r.calibration),
                     std::move(r.data),
                     std::move(r.world_from_skull),
                     std::move(r.world_points),
                     std::move(report)};
}

}  // namespace plavis::tracker
