#include "corpora/speaker/recording_session.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/atomic_output.h"
#include "core/error.h"
#include "core/error_context.h"
#include "core/json.h"
#include "core/progress.h"
#include "core/random.h"
#include "core/text.h"
#include "corpora/speaker/tracking_camera.h"
#include "tracker/model/point_groups.h"

namespace plavis::speaker {
namespace fs = std::filesystem;

namespace {

constexpr double kDegree = M_PI / 180;

/// N(0, I) draws in a fixed order (function arguments would be evaluated in an unspecified one).
template <int N>
Eigen::Matrix<double, N, 1> GaussianVector(core::Rng& rng) {
  Eigen::Matrix<double, N, 1> v;
  for (int i = 0; i < N; ++i) v(i) = core::Gaussian(rng);
  return v;
}

/// The point all cameras look at: the middle of the face, a little behind the lips.
const Eigen::Vector3d kAim(0, 5, -25);
constexpr double kDistanceMm = 1000;
constexpr double kPixelsPerMm = 2.3;  // thesis 1.3.2.2: 2.3 px/mm in the mean coronal plane

tracker::Camera LookAt(const std::string& name, double azimuth_deg, double elevation_deg) {
  const double az = azimuth_deg * kDegree, el = elevation_deg * kDegree;
  const Eigen::Vector3d direction(std::sin(az) * std::cos(el), std::sin(el),
                                  std::cos(az) * std::cos(el));
  const Eigen::Vector3d centre = kAim + kDistanceMm * direction;
  // Camera axes in the world: z forward (to the aim), x to the image's right, y down.
  const Eigen::Vector3d z = (kAim - centre).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitY()).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d r;
  r.row(0) = x.transpose();
  r.row(1) = y.transpose();
  r.row(2) = z.transpose();
  tracker::Intrinsics k;
  k.alpha_u = k.alpha_v = kPixelsPerMm * kDistanceMm;
  k.u0 = 360;
  k.v0 = 288;
  tracker::Camera camera;
  camera.name = name;
  camera.P = tracker::ProjectionMatrix(k, r, centre);
  camera.P /= camera.P(2, 3);  // the thesis's scale, P34 = 1
  camera.width = 720;
  camera.height = 576;
  return camera;
}

Eigen::Vector3d CameraCentre(const tracker::Matrix34& p) {
  // The null vector of P: C = −M⁻¹ p4.
  return -p.leftCols<3>().inverse() * p.col(3);
}

[[maybe_unused]] bool Facing(const Eigen::Vector3d& point, const Eigen::Vector3d& normal,
                             const Eigen::Vector3d& centre, double min_facing) {
  return normal.dot((centre - point).normalized()) > min_facing;
}

std::string Num(double v, int decimals) { return core::Format("%.*f", decimals, v); }

}  // namespace

void StudioOptions::Check() const {
  if (!(label_noise_px >= 0 && label_noise_px <= 10))
    throw core::InputError("label_noise_px: expected 0 to 10 px");
  if (!(head_motion_mm >= 0 && head_motion_mm <= 50))
    throw core::InputError("head_motion_mm: expected 0 to 50 mm");
  if (!(head_motion_deg >= 0 && head_motion_deg <= 20))
    throw core::InputError("head_motion_deg: expected 0 to 20 degrees");
  if (!(articulation_variability >= 0 && articulation_variability <= 5))
    throw core::InputError("articulation_variability: expected 0 to 5");
  if (calibration_beads < 30)
    throw core::InputError("calibration_beads: expected at least 30, got " +
                           std::to_string(calibration_beads));
  if (!(min_facing > -1 && min_facing < 1))
    throw core::InputError("min_facing: expected a cosine in (-1, 1)");
  if (visemes.empty()) throw core::InputError("visemes: the list is empty");
  if (tracking_supersample < 1 || tracking_supersample > 4)
    throw core::InputError("tracking_supersample: expected 1 to 4, got " +
                           std::to_string(tracking_supersample));
}

Controls VaryControls(const Controls& target, core::Rng& rng, double scale) {
  Controls c = target;
  c.jaw_open_deg = std::max(0.0, c.jaw_open_deg + scale * 1.5 * core::Gaussian(rng));
  c.jaw_protrusion_mm += scale * 2.0 * core::Gaussian(rng);
  c.lip_rounding = std::clamp(c.lip_rounding + scale * 0.1 * core::Gaussian(rng), -1.0, 1.0);
  c.lip_protrusion_mm = std::max(0.0, c.lip_protrusion_mm + scale * 0.3 * core::Gaussian(rng));
  c.lower_lip_raise_mm += scale * 2.5 * core::Gaussian(rng);
  c.upper_lip_raise_mm += scale * 2.0 * core::Gaussian(rng);
  c.smile = std::clamp(c.smile + scale * 0.3 * core::Gaussian(rng), 0.0, 1.0);
  c.larynx_mm += scale * 2.0 * core::Gaussian(rng);
  return c;
}

std::vector<tracker::Camera> StudioCameras() {
  // Two front views at ±20° and the two profiles, all 8° from below.
  return {LookAt("front_left", 20, -8), LookAt("front_right", -20, -8),
          LookAt("profile_left", 90, -8), LookAt("profile_right", -90, -8)};
}

CalibrationObject MakeCalibrationObject(int beads, std::uint64_t seed) {
  // A head-sized ellipsoid (semi-axes 75 × 100 × 90 mm) where the head will be, beads spread by
  // a golden-angle spiral over its front and sides, with a seeded jitter: non-coplanar, seen
  // by every view.
  const Eigen::Vector3d centre(0, 20, -60), axes(75, 100, 90);
  core::Rng rng(seed ^ 0xCA11B7A7EULL);
  CalibrationObject object;
  object.beads.resize(3, beads);
  object.normals.resize(3, beads);
  const double golden = M_PI * (3 - std::sqrt(5.0));
  for (int i = 0; i < beads; ++i) {
    const double h = -0.85 + 1.7 * (i + 0.5) / beads;  // height on the unit sphere
    const double ring = std::sqrt(1 - h * h);
    // Azimuth within ±115° of the front (+z), so that each bead faces two views or more.
    double azimuth = std::fmod(i * golden, 2 * M_PI) - M_PI;
    azimuth *= 115.0 / 180.0;
    azimuth += 0.05 * (core::UniformUnit(rng) - 0.5);
    const Eigen::Vector3d unit(ring * std::sin(azimuth), h, ring * std::cos(azimuth));
    object.beads.col(i) = centre + axes.cwiseProduct(unit);
    object.normals.col(i) = unit.cwiseQuotient(axes).normalized();
    object.names.push_back(core::Format("lazlo_%02d", i + 1));
  }
  return object;
}

namespace {

/// A labeller's click on x in `camera`: the projection plus the label noise, none outside the
/// image.
std::optional<Eigen::Vector2d> Label(const tracker::Camera& camera, const Eigen::Vector3d& x,
                                     double noise_px, core::Rng& rng) {
  const auto uv = tracker::Project(camera.P, x);
  if (!uv) return std::nullopt;
  const Eigen::Vector2d noisy = *uv + noise_px * GaussianVector<2>(rng);
  if (noisy.x() < 0 || noisy.y() < 0 || noisy.x() >= camera.width || noisy.y() >= camera.height) {
    return std::nullopt;
  }
  return noisy;
}

/// calibration/object.tsv and calibration/labels.tsv: the beads and their labels in the views
/// they face.
void WriteCalibration(const StudioOptions& options, const std::vector<tracker::Camera>& cameras,
                      const std::vector<Eigen::Vector3d>& centres, core::Rng& rng,
                      const fs::path& stage) {
  const CalibrationObject object = MakeCalibrationObject(options.calibration_beads, options.seed);
  std::ostringstream object_tsv, calibration_labels;
  object_tsv << "bead\tx\ty\tz\n";
  calibration_labels << "camera\tbead\tu\tv\n";
  for (int i = 0; i < object.beads.cols(); ++i) {
    object_tsv << object.names[i] << "\t" << Num(object.beads(0, i), 4) << "\t"
               << Num(object.beads(1, i), 4) << "\t" << Num(object.beads(2, i), 4) << "\n";
  }
  for (std::size_t c = 0; c < cameras.size(); ++c) {
    for (int i = 0; i < object.beads.cols(); ++i) {
      if (!Facing(object.beads.col(i), object.normals.col(i), centres[c], options.min_facing))
        continue;
      if (const auto uv = Label(cameras[c], object.beads.col(i), options.label_noise_px, rng)) {
        calibration_labels << cameras[c].name << "\t" << object.names[i] << "\t" << Num(uv->x(), 3)
                           << "\t" << Num(uv->y(), 3) << "\n";
      }
    }
  }
  core::WriteFileAtomically(stage / "calibration" / "object.tsv", object_tsv.str());
  core::WriteFileAtomically(stage / "calibration" / "labels.tsv", calibration_labels.str());
}

/// points.tsv: the labelling protocol, which points exist and their groups.
void WritePointList(const std::vector<tracker::ModelPoint>& points, const fs::path& stage) {
  std::ostringstream points_tsv;
  points_tsv << "point\tgroups\n";
  for (const auto& p : points) {
    std::string groups;
    for (const auto& g : p.groups) groups += (groups.empty() ? "" : ",") + g;
    points_tsv << p.name << "\t" << groups << "\n";
  }
  core::WriteFileAtomically(stage / "points.tsv", points_tsv.str());
}

/// The tables written while filming the visemes, one row (or more) per viseme.
struct VisemeTables {
  std::ostringstream visemes, labels, truth_points, truth_poses, truth_controls;
  VisemeTables() {
    visemes << "viseme\n";
    labels << "viseme\tcamera\tpoint\tu\tv\n";
    truth_points << "viseme\tpoint\tx\ty\tz\n";
    truth_poses << "viseme\ttx\tty\ttz\trx\try\trz\n";
    truth_controls << "viseme\tjaw_open_deg\tjaw_protrusion_mm\tlip_rounding\tlip_protrusion_mm\t"
                      "lower_lip_raise_mm\tupper_lip_raise_mm\tsmile\tlarynx_mm\n";
  }
  void Write(const fs::path& stage) const {
    core::WriteFileAtomically(stage / "visemes.tsv", visemes.str());
    core::WriteFileAtomically(stage / "labels.tsv", labels.str());
    core::WriteFileAtomically(stage / "truth" / "points3d.tsv", truth_points.str());
    core::WriteFileAtomically(stage / "truth" / "head_poses.tsv", truth_poses.str());
    core::WriteFileAtomically(stage / "truth" / "controls.tsv", truth_controls.str());
  }
};

/// The truth rows of one viseme: its head pose and its controls.
void AddVisemeTruth(const std::string& name, const tracker::RigidMotion& pose,
                    const Controls& controls, VisemeTables& tables) {
  tables.visemes << name << "\n";
  tables.truth_poses << name;
  for (int k = 0; k < 3; ++k) tables.truth_poses << "\t" << Num(pose.t[k], 6);
  for (int k = 0; k < 3; ++k) tables.truth_poses << "\t" << Num(pose.r[k], 8);
  tables.truth_poses << "\n";
  tables.truth_controls << name << "\t" << controls.jaw_open_deg << "\t"
                        << controls.jaw_protrusion_mm << "\t" << controls.lip_rounding << "\t"
                        << controls.lip_protrusion_mm << "\t" << controls.lower_lip_raise_mm << "\t"
                        << controls.upper_lip_raise_mm << "\t" << controls.smile << "\t"
                        << controls.larynx_mm << "\n";
}

/// The labels of point `point` (at `world`, with `normal`) of viseme `name` in the views that
/// see it.
void LabelPoint(const std::string& name, const tracker::ModelPoint& point,
                const Eigen::Vector3d& world, const Eigen::Vector3d& normal,
                const std::vector<tracker::Camera>& cameras,
                const std::vector<Eigen::Vector3d>& centres, const StudioOptions& options,
                core::Rng& rng, std::ostringstream& labels_tsv) {
  // LT and the upper incisors are tracked through small rigid splints that show in front of
  // the lips: they are labelled in the two front views whatever the posture.
  const bool splint = point.InGroup(tracker::groups::kLowerIncisors) ||
                      point.InGroup(tracker::groups::kUpperIncisors);
  // Which views see the point: those it faces; when that is a single view, the labeller,
  // guided by the epipolar line of the labelling software (thesis 1.4.1.1, note 23),
  // also labels it in the next best view it does not turn its back to.
  std::vector<std::pair<double, std::size_t>> facing;
  for (std::size_t c = 0; c < cameras.size(); ++c) {
    const bool front = cameras[c].name.rfind("front", 0) == 0;
    const double cosine =
        splint ? (front ? 1.0 : -1.0) : normal.dot((centres[c] - world).normalized());
    facing.emplace_back(cosine, c);
  }
  std::sort(facing.begin(), facing.end(),
            [](const auto& a, const auto& b) { return a.first > b.first; });
  for (std::size_t k = 0; k < facing.size(); ++k) {
    const auto [cosine, c] = facing[k];
    const bool seen = cosine > options.min_facing || (k < 2 && !splint);
    if (!seen) continue;
    if (const auto uv = Label(cameras[c], world, options.label_noise_px, rng)) {
      labels_tsv << name << "\t" << cameras[c].name << "\t" << point.name << "\t" << Num(uv->x(), 3)
                 << "\t" << Num(uv->y(), 3) << "\n";
    }
  }
}

/// Films every viseme of the options: its varied controls, posture and head pose, its truth and
/// its labels into `tables`; returns what the tracking camera films next.
std::vector<FilmedViseme> FilmVisemes(const VirtualSpeaker& speaker, const StudioOptions& options,
                                      const std::vector<tracker::Camera>& cameras,
                                      const std::vector<Eigen::Vector3d>& centres, core::Rng& rng,
                                      bool quiet, VisemeTables& tables) {
  const auto& points = speaker.points();
  std::vector<FilmedViseme> filmed;  // for the tracking camera
  core::Progress progress("filming visemes", static_cast<std::int64_t>(options.visemes.size()),
                          quiet);
  for (std::size_t v = 0; v < options.visemes.size(); ++v) {
    const std::string& name = options.visemes[v];
    const Controls controls = VaryControls(TargetOf(name), rng, options.articulation_variability);
    const std::uint64_t token_seed = options.seed * 1000003ULL + v + 1;
    const Posture posture = speaker.Articulate(controls, token_seed);
    tracker::RigidMotion pose;
    pose.t = options.head_motion_mm * GaussianVector<3>(rng);
    pose.r = options.head_motion_deg * kDegree * GaussianVector<3>(rng);
    const Eigen::Matrix3d rotation = pose.Rotation();
    AddVisemeTruth(name, pose, controls, tables);
    for (std::size_t i = 0; i < points.size(); ++i) {
      const Eigen::Vector3d in_skull = posture.points.col(i);
      tables.truth_points << name << "\t" << points[i].name << "\t" << Num(in_skull.x(), 6) << "\t"
                          << Num(in_skull.y(), 6) << "\t" << Num(in_skull.z(), 6) << "\n";
      LabelPoint(name, points[i], pose.Apply(in_skull), rotation * posture.normals.col(i), cameras,
                 centres, options, rng, tables.labels);
    }
    if (options.tracking) filmed.push_back({name, posture, pose});
    progress.Update(static_cast<std::int64_t>(v + 1));
  }
  progress.Finish();
  return filmed;
}

/// session.json: what the session is and what each file holds.
core::Json SessionJson(const StudioOptions& options, const std::vector<tracker::Camera>& cameras) {
  core::Json session;
  session["format"] = "plavis-session-1";
  session["simulated"] = true;
  session["speaker"] = "plavis virtual speaker";
  session["seed"] = options.seed;
  session["units"] = {{"3d", "mm"}, {"image", "px, origin at the top-left pixel corner, v down"}};
  session["label_noise_px"] = options.label_noise_px;
  session["head_motion"] = {{"translation_sd_mm", options.head_motion_mm},
                            {"rotation_sd_deg", options.head_motion_deg}};
  core::Json camera_list = core::Json::array();
  for (const auto& camera : cameras) {
    camera_list.push_back(
        {{"name", camera.name}, {"width", camera.width}, {"height", camera.height}});
  }
  session["cameras"] = camera_list;
  if (options.tracking) {
    core::Json tracking = core::Json::object();
    for (const auto look : TrackingLooks()) {
      const tracker::Camera camera = TrackingCamera(look);
      tracking[LookName(look)] = {{"name", camera.name},
                                  {"width", camera.width},
                                  {"height", camera.height},
                                  {"folder", "tracking/" + LookName(look)}};
    }
    session["tracking_cameras"] = tracking;
  }
  session["files"] = {
      {"points.tsv", "the labelled points and their groups"},
      {"calibration/object.tsv",
       "3D positions of the calibration object's beads (mm, world frame)"},
      {"calibration/labels.tsv", "their labels in each view (px)"},
      {"visemes.tsv", "the filmed visemes, in order"},
      {"labels.tsv", "every point's labels in the views where it is visible (px)"},
      {"truth/",
       "ground truth for checking only: cameras, 3D points (skull frame), head poses, controls"}};
  if (options.tracking) {
    session["files"]["tracking/<look>/"] =
        "the tracking camera (one camera fixed in the world frame), look beads or "
        "teleconference: calibration/ (object.tsv, labels.tsv, image.png), visemes.tsv, "
        "images/ (every viseme filmed at its posture and head pose)";
    session["files"]["truth/tracking/<look>/camera.tsv"] = "the true tracking camera";
  }
  return session;
}

}  // namespace

void RecordSession(const VirtualSpeaker& speaker, const StudioOptions& options, const fs::path& dir,
                   bool quiet) {
  core::WithContext("speaker synth: ", [&] { options.Check(); });
  for (const auto& v : options.visemes) TargetOf(v);  // unknown labels fail before any work

  core::AtomicDirectory out(dir);
  const fs::path& stage = out.staging();
  fs::create_directories(stage / "calibration");
  fs::create_directories(stage / "truth");
  core::Rng rng(options.seed);
  const std::vector<tracker::Camera> cameras = StudioCameras();
  std::vector<Eigen::Vector3d> centres;
  for (const auto& c : cameras) centres.push_back(CameraCentre(c.P));

  WriteCalibration(options, cameras, centres, rng, stage);
  WritePointList(speaker.points(), stage);
  VisemeTables tables;
  const std::vector<FilmedViseme> filmed =
      FilmVisemes(speaker, options, cameras, centres, rng, quiet, tables);
  tables.Write(stage);
  core::WriteFileAtomically(stage / "truth" / "cameras.tsv", CameraTable(cameras));
  core::WriteFileAtomically(stage / "session.json", SessionJson(options, cameras).dump(2) + "\n");
  if (options.tracking) FilmTrackingCamera(speaker, options, filmed, stage, quiet);
  out.Commit();
}

}  // namespace plavis::speaker
