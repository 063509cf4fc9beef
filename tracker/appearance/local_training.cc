// The local appearance models of section 2.3 (la_lin, la_cst): descriptors of eq. 2.8 at the
// projections of the model's points, robust regression (eq. 2.9), point selection (2.3.2.1).
#include <opencv2/imgproc.hpp>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <chrono>
#include <cmath>

#include "analysis/plot.h"
#include "core/error.h"
#include "core/progress.h"
#include "tracker/appearance/appearance_figures.h"
#include "tracker/appearance/appearance_statistics.h"
#include "tracker/appearance/appearance_training.h"

namespace plavis::tracker {
using core::Json;

namespace {

bool Wants(const AppearanceBuildOptions& o, AppearanceKind k) {
  return std::find(o.kinds.begin(), o.kinds.end(), k) != o.kinds.end();
}

Eigen::Vector3d CameraCentre(const Matrix34& P) { return -P.leftCols<3>().inverse() * P.col(3); }

/// Descriptors of every model point in every image: n × 8N, presence per component.
struct DescriptorData {
  Eigen::MatrixXf d;
  PresenceMask present;
  double filter_ms = 0;  ///< mean time of one FilterFrame over the face
  int roi_pixels = 0;    ///< mean size of that region
};

/// Which model points face the camera in a posture: the area-weighted normal of the mesh
/// triangles around the point points towards the camera centre. Points on no triangle (LT,
/// the upper incisors: inside the mouth) never do.
std::vector<std::uint8_t> FacingPoints(const Eigen::Matrix3Xd& points, const FaceMesh& mesh,
                                       const Eigen::Vector3d& centre_in_skull) {
  Eigen::Matrix3Xd normals = Eigen::Matrix3Xd::Zero(3, points.cols());
  for (const auto& [i, j, k] : mesh.triangles) {
    const Eigen::Vector3d n = (points.col(j) - points.col(i)).cross(points.col(k) - points.col(i));
    normals.col(i) += n, normals.col(j) += n, normals.col(k) += n;
  }
  std::vector<std::uint8_t> facing(points.cols(), 0);
  for (Eigen::Index p = 0; p < points.cols(); ++p) {
    facing[p] =
        normals.col(p).squaredNorm() > 0 && normals.col(p).dot(centre_in_skull - points.col(p)) > 0;
  }
  return facing;
}

DescriptorData DescribeAll(const TrainingSet& set, const std::vector<cv::Mat>& images,
                           const ShapeModel& shape, const FaceMesh& mesh, const LocalFilter& filter,
                           bool quiet) {
  const int n = static_cast<int>(set.visemes.size()), points = shape.point_count();
  DescriptorData out{Eigen::MatrixXf(n, kDescriptorSize * points),
                     PresenceMask::Zero(n, kDescriptorSize * points), 0, 0};
  DescriptorPlanes planes;
  std::vector<float> uv(2 * static_cast<std::size_t>(points));
  std::vector<float> values(kDescriptorSize * static_cast<std::size_t>(points));
  const Eigen::Vector3d centre = CameraCentre(set.camera.P);
  core::Progress progress("local descriptors", n, quiet);
  double seconds = 0, pixels = 0;
  for (int v = 0; v < n; ++v) {
    const Inversion& inv = set.visemes[v].inversion;
    const Eigen::Matrix3Xd skull = shape.SynthesizePoints(inv.alpha);
    const std::vector<std::uint8_t> facing =
        FacingPoints(skull, mesh, inv.pose.ApplyInverse(centre));
    cv::Rect box;
    std::vector<std::uint8_t> seen(points, 0);
    for (int p = 0; p < points; ++p) {
      const auto x = Project(set.camera.P, inv.pose.Apply(skull.col(p)));
      uv[2 * p] = x ? static_cast<float>(x->x()) : NAN;
      uv[2 * p + 1] = x ? static_cast<float>(x->y()) : NAN;
      seen[p] = facing[p] && x && x->x() >= 0 && x->x() <= images[v].cols - 1 && x->y() >= 0 &&
                x->y() <= images[v].rows - 1;
      if (seen[p]) {
        const cv::Rect pixel(static_cast<int>(std::floor(x->x())) - 1,
                             static_cast<int>(std::floor(x->y())) - 1, 4, 4);
        box = box.empty() ? pixel : (box | pixel);
      }
    }
    const auto start = std::chrono::steady_clock::now();
    filter.FilterFrame(images[v], box, &planes);
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    pixels += planes.roi.area();
    SampleDescriptors(planes, uv.data(), points, values.data());
    out.d.row(v) = Eigen::Map<const Eigen::RowVectorXf>(values.data(), values.size());
    for (int p = 0; p < points; ++p) {
      for (int c = 0; c < kDescriptorSize; ++c) out.present(v, kDescriptorSize * p + c) = seen[p];
    }
    progress.Update(v + 1);
  }
  progress.Finish();
  out.filter_ms = 1e3 * seconds / n;
  out.roi_pixels = static_cast<int>(pixels / n);
  return out;
}

/// The responses (8 per point) of the given points.
std::vector<int> Components(const std::vector<int>& points) {
  std::vector<int> out;
  for (const int p : points) {
    for (int c = 0; c < kDescriptorSize; ++c) out.push_back(kDescriptorSize * p + c);
  }
  return out;
}

/// Fig. 2.11: the reference image (twice its size) with every point seen there as a small
/// dot and the selected points as large discs, orange (the thesis's selection) or blue (the
/// rigid points among them).
core::Image SelectionFigure(const TrainingSet& set, const cv::Mat& image, const ShapeModel& shape,
                            const DescriptorData& data, const std::vector<int>& selected,
                            const std::vector<int>& rigid) {
  constexpr int kScale = 2;
  cv::Mat big;
  cv::resize(image, big, cv::Size(), kScale, kScale, cv::INTER_LINEAR);
  const Inversion& inv = set.visemes[set.reference].inversion;
  const Eigen::Matrix3Xd skull = shape.SynthesizePoints(inv.alpha);
  const auto at = [&](int p) {
    const auto x = Project(set.camera.P, inv.pose.Apply(skull.col(p)));
    return cv::Point2f(static_cast<float>(kScale * (x->x() + 0.5) - 0.5),
                       static_cast<float>(kScale * (x->y() + 0.5) - 0.5));
  };
  constexpr int kShift = 4, kOne = 1 << kShift;  // sub-pixel centres for cv::circle
  const auto fixed = [&](cv::Point2f p) {
    return cv::Point(cvRound(p.x * kOne), cvRound(p.y * kOne));
  };
  for (int p = 0; p < shape.point_count(); ++p) {
    if (data.present(set.reference, kDescriptorSize * p))
      cv::circle(big, fixed(at(p)), 2 * kOne, cv::Scalar(255, 255, 255), cv::FILLED, cv::LINE_AA,
                 kShift);
  }
  for (const int p : selected) {
    const bool is_rigid = std::find(rigid.begin(), rigid.end(), p) != rigid.end();
    const cv::Scalar colour = is_rigid ? cv::Scalar(230, 120, 20) : cv::Scalar(0, 140, 255);
    cv::circle(big, fixed(at(p)), 6 * kOne, cv::Scalar(255, 255, 255), cv::FILLED, cv::LINE_AA,
               kShift);
    cv::circle(big, fixed(at(p)), 5 * kOne, colour, cv::FILLED, cv::LINE_AA, kShift);
  }
  return FromBgr(big);
}

/// LA(α) of every viseme (n × 8l).
Eigen::MatrixXf PredictAll(const TrainingSet& set, const LocalAppearanceModel& model) {
  Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> out(
      static_cast<Eigen::Index>(set.visemes.size()), model.la0.size());
  for (std::size_t v = 0; v < set.visemes.size(); ++v)
    model.Predict(set.visemes[v].inversion.alpha, out.row(static_cast<Eigen::Index>(v)).data());
  return out;
}

Json VarianceJson(const VarianceTable& t, const std::vector<std::string>& names) {
  Json j = Json::object();
  for (std::size_t k = 0; k < names.size(); ++k) j[names[k]] = t.per_parameter_percent[k];
  j["cumulative"] = t.cumulative_percent;
  return j;
}

/// The model points of `indices` into `candidates`.
std::vector<int> Points(const std::vector<int>& candidates, const std::vector<int>& indices) {
  std::vector<int> out;
  for (const int s : indices) out.push_back(candidates[s]);
  return out;
}

/// The largest displacement (mm) of model point `p` that any one parameter gives at ±3σ:
/// 3 max_k ‖M_X[p, k]‖ (α is in units of σ).
double ArticulatoryReachMm(const ShapeModel& shape, int p) {
  return 3 * shape.modes().middleRows(3 * p, 3).colwise().norm().maxCoeff();
}

/// The rigid points added to the selection (not in the thesis: docs/APPEARANCE.md, "Rigid
/// points"): among the candidates not selected, those no parameter moves by more than
/// `max_mm` at ±3σ, the `count` of highest contrast (the mean over the training images where
/// it is seen of the squared gradient descriptors, Y Cb Cr × Gx Gy), as indices into
/// `candidates`, in increasing order.
std::vector<int> SelectRigidPoints(const ShapeModel& shape, const std::vector<int>& candidates,
                                   const std::vector<int>& selected, const DescriptorData& data,
                                   const std::vector<int>& train, int count, double max_mm) {
  if (count <= 0) return {};
  constexpr int kGradients[] = {0, 1, 3, 4, 6, 7};  // Y*Gx Y*Gy Cb*Gx Cb*Gy Cr*Gx Cr*Gy
  std::vector<std::pair<double, int>> ranked;       // (−contrast, index into candidates)
  for (int s = 0; s < static_cast<int>(candidates.size()); ++s) {
    if (std::binary_search(selected.begin(), selected.end(), s)) continue;
    const int p = candidates[s];
    if (ArticulatoryReachMm(shape, p) > max_mm) continue;
    double sum = 0;
    int seen = 0;
    for (const int v : train) {
      if (!data.present(v, kDescriptorSize * p)) continue;
      for (const int c : kGradients) sum += Eigen::numext::abs2(data.d(v, kDescriptorSize * p + c));
      ++seen;
    }
    if (seen > 0) ranked.emplace_back(-sum / seen, s);
  }
  std::sort(ranked.begin(), ranked.end());
  if (static_cast<int>(ranked.size()) > count) ranked.resize(count);
  std::vector<int> out;
  for (const auto& [contrast, s] : ranked) out.push_back(s);
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

double ScaleAtPoints(const Matrix34& P, const Eigen::Matrix3Xd& world_points) {
  const Eigen::Vector3d c = world_points.rowwise().mean();
  const Eigen::Vector3d sight = (c - CameraCentre(P)).normalized();
  const Eigen::Vector3d e1 = sight.unitOrthogonal(), e2 = sight.cross(e1);
  const auto p0 = Project(P, c), p1 = Project(P, c + e1), p2 = Project(P, c + e2);
  if (!p0 || !p1 || !p2) throw core::InputError("the face is behind the tracking camera");
  return 0.5 * ((*p1 - *p0).norm() + (*p2 - *p0).norm());
}

namespace {

LocalFilterOptions LocalFilterFor(const AppearanceBuildOptions& options, double px_per_mm) {
  LocalFilterOptions filter_options;
  filter_options.sigma_px =
      options.sigma_px > 0 ? options.sigma_px : LocalAppearanceSigma(px_per_mm);
  filter_options.truncation_error = options.truncation_error;
  filter_options.truncation = options.truncation;
  filter_options.colour = options.colour;
  return filter_options;
}

/// Candidates: the model points seen in enough training images and in the reference image.
std::vector<int> CandidatePoints(const TrainingSet& set, const DescriptorData& data, int points,
                                 const AppearanceBuildOptions& options) {
  const int needed =
      std::max(1, static_cast<int>(std::ceil(options.min_present_fraction * set.train.size())));
  std::vector<int> candidates;
  for (int p = 0; p < points; ++p) {
    int seen = 0;
    for (const int v : set.train) seen += data.present(v, kDescriptorSize * p);
    if (seen >= needed && data.present(set.reference, kDescriptorSize * p)) candidates.push_back(p);
  }
  if (candidates.empty())
    throw core::InputError("local appearance: no model point is seen in the training images");
  return candidates;
}

/// Eq. 2.9 for every candidate by IRLS, then the selection on the training data; indices into
/// the candidates.
struct LocalSelection {
  RobustRegressionResult fit;  ///< columns: the components of every candidate
  PointSelection selection;    ///< the thesis's selection
  std::vector<int> rigid;      ///< the rigid points added to it
  std::vector<int> chosen;     ///< both, in increasing order
};

LocalSelection SelectLocalPoints(const TrainingSet& set, const ShapeModel& shape,
                                 const DescriptorData& data, const std::vector<int>& candidates,
                                 const Eigen::MatrixXd& a_train,
                                 const AppearanceBuildOptions& options) {
  const std::vector<int> all = Components(candidates);
  const Eigen::MatrixXf d_train = data.d(set.train, all);
  const PresenceMask p_train = data.present(set.train, all);
  LocalSelection out;
  out.fit = FitRobustRegression(RegressionDesign(a_train), d_train, p_train, options.regression);
  const ExplainedVariance explained = ExplainedByEachParameter(a_train, d_train, p_train);
  out.selection =
      SelectPoints(explained, kDescriptorSize, std::vector<std::uint8_t>(candidates.size(), 1),
                   options.points_per_parameter);
  out.rigid = SelectRigidPoints(shape, candidates, out.selection.points, data, set.train,
                                options.rigid_points, options.rigid_max_mm);
  out.chosen = out.selection.points;
  out.chosen.insert(out.chosen.end(), out.rigid.begin(), out.rigid.end());
  std::sort(out.chosen.begin(), out.chosen.end());
  return out;
}

/// la_lin: LA0 and M_LA of the chosen points from the regression (eq. 2.9).
LocalAppearanceModel LinearLocalModel(const TrainingSet& set, const ShapeModel& shape,
                                      const std::vector<int>& candidates, const LocalSelection& sel,
                                      const LocalFilterOptions& filter_options, double px_per_mm) {
  LocalAppearanceModel lin;
  lin.kind = AppearanceKind::kLaLin;
  lin.look = set.look;
  lin.parameters = shape.parameter_names();
  lin.reference_viseme = set.visemes[set.reference].name;
  lin.filter = filter_options;
  lin.px_per_mm = px_per_mm;
  for (const int s : sel.chosen) {
    lin.points.push_back(candidates[s]);
    lin.point_names.push_back(shape.points()[candidates[s]].name);
  }
  // fit's columns are `all`'s, the components of the candidates: those of candidate s are
  // Components({s}).
  const Eigen::MatrixXd beta = sel.fit.beta(Eigen::all, Components(sel.chosen));
  lin.la0 = beta.row(0).transpose().cast<float>();
  lin.mla = beta.bottomRows(beta.rows() - 1).transpose().cast<float>();
  return lin;
}

/// la_cst: la_lin's points, LA0 the reference image's descriptors, no M_LA.
LocalAppearanceModel ConstantLocalModel(const LocalAppearanceModel& lin, const TrainingSet& set,
                                        const DescriptorData& data) {
  LocalAppearanceModel cst = lin;
  cst.kind = AppearanceKind::kLaCst;
  cst.mla.resize(lin.la0.size(), 0);
  cst.la0 = data.d(set.reference, Components(lin.points)).transpose();
  return cst;
}

/// The report's figures of the selection, and table 2.2 (LA) over the thesis's selection (the
/// rigid points, which the articulation does not move, would only dilute it).
Json SelectionReport(const TrainingSet& set, const ShapeModel& shape, const DescriptorData& data,
                     const std::vector<int>& candidates, const LocalSelection& sel,
                     const LocalAppearanceModel& lin, const LocalFilter& filter,
                     const Eigen::MatrixXd& a_train, const AppearanceBuildOptions& options) {
  const auto& names = shape.parameter_names();
  const std::vector<int> thesis_columns = Components(Points(candidates, sel.selection.points));
  const Eigen::MatrixXd thesis_beta = sel.fit.beta(Eigen::all, Components(sel.selection.points));
  Json report;
  report["px_per_mm"] = lin.px_per_mm;
  report["sigma_px"] = lin.filter.sigma_px;
  report["filter_size"] = filter.taps().size();
  report["truncation"] = options.truncation == TruncationRule::kThesis ? "thesis" : "gaussian_mass";
  report["filter_frame_ms"] = data.filter_ms;
  report["filter_roi_pixels"] = data.roi_pixels;
  report["candidates"] = candidates.size();
  report["selected_count"] = lin.points.size();
  report["selected"] = lin.point_names;
  Json rigid_names = Json::array();
  for (const int s : sel.rigid) rigid_names.push_back(shape.points()[candidates[s]].name);
  report["rigid_points"] = rigid_names;
  report["rigid_max_mm"] = options.rigid_max_mm;
  Json per = Json::object();
  for (std::size_t k = 0; k < names.size(); ++k) {
    Json list = Json::array();
    for (const int s : sel.selection.per_parameter[k])
      list.push_back(shape.points()[candidates[s]].name);
    per[names[k]] = list;
  }
  report["selected_per_parameter"] = per;
  report["variance_explained"]["train"] =
      VarianceJson(VarianceExplained(a_train, data.d(set.train, thesis_columns),
                                     data.present(set.train, thesis_columns), thesis_beta),
                   names);
  if (!set.test.empty()) {
    report["variance_explained"]["test"] = VarianceJson(
        VarianceExplained(TrainingAlphas(set, set.test), data.d(set.test, thesis_columns),
                          data.present(set.test, thesis_columns), thesis_beta),
        names);
  }
  return report;
}

}  // namespace

void TrainLocalModels(const TrainingSet& set, const std::vector<cv::Mat>& images,
                      const ShapeModel& shape, const FaceMesh& mesh,
                      const AppearanceBuildOptions& options, AppearanceBuild* out) {
  const bool want_lin = Wants(options, AppearanceKind::kLaLin);
  const bool want_cst = Wants(options, AppearanceKind::kLaCst);
  if (!want_lin && !want_cst) return;
  const Inversion& ref = set.visemes[set.reference].inversion;
  const double px_per_mm = ScaleAtPoints(set.camera.P, PosedPoints(shape, ref.alpha, ref.pose));
  const LocalFilterOptions filter_options = LocalFilterFor(options, px_per_mm);
  const LocalFilter filter(filter_options);
  const DescriptorData data = DescribeAll(set, images, shape, mesh, filter, options.quiet);
  const std::vector<int> candidates = CandidatePoints(set, data, shape.point_count(), options);
  const Eigen::MatrixXd a_train = TrainingAlphas(set, set.train);
  const LocalSelection sel = SelectLocalPoints(set, shape, data, candidates, a_train, options);
  LocalAppearanceModel lin =
      LinearLocalModel(set, shape, candidates, sel, filter_options, px_per_mm);
  LocalAppearanceModel cst = ConstantLocalModel(lin, set, data);

  // Diagnostics: the selection, and the RMS per viseme over every point.
  Json report = SelectionReport(set, shape, data, candidates, sel, lin, filter, a_train, options);
  const std::vector<int> selected_columns = Components(lin.points);
  const Eigen::MatrixXf d_selected = data.d(Eigen::all, selected_columns);
  report["residual_rms"] =
      ResidualRmsReport(set, d_selected, data.present(Eigen::all, selected_columns),
                        PredictAll(set, lin), PredictAll(set, cst), {},
                        {"la_lin", "la_cst", "RMS of the descriptors per viseme",
                         "RMS over the selected points' descriptors", "local-rms.svg"},
                        out);
  out->png.emplace_back("fig2.11-selected-points.png",
                        SelectionFigure(set, images[set.reference], shape, data, lin.points,
                                        Points(candidates, sel.rigid)));
  out->report["local"] = std::move(report);
  if (want_lin) out->la_lin = std::move(lin);
  if (want_cst) out->la_cst = std::move(cst);
}

}  // namespace plavis::tracker
