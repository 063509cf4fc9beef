#include "corpora/speaker/tracking_camera.h"

#include <Eigen/Geometry>
#include <cmath>
#include <sstream>

#include "core/atomic_output.h"
#include "core/error.h"
#include "core/progress.h"
#include "core/text.h"

namespace plavis::speaker {
namespace fs = std::filesystem;

namespace {

std::string Num(double v, int decimals) { return core::Format("%.*f", decimals, v); }

// The ellipsoid of MakeCalibrationObject (recording_session.cc).
const Eigen::Vector3d kObjectCentre(0, 20, -60);
const Eigen::Vector3d kObjectAxes(75, 100, 90);

}  // namespace

std::vector<NaturalOptions::Look> TrackingLooks() {
  return {NaturalOptions::Look::kBeads, NaturalOptions::Look::kTeleconference};
}

std::string LookName(NaturalOptions::Look look) {
  return look == NaturalOptions::Look::kBeads ? "beads" : "teleconference";
}

NaturalOptions::Look ParseLook(std::string_view name, std::string_view option) {
  for (const auto look : TrackingLooks())
    if (name == LookName(look)) return look;
  throw core::InputError(std::string(option) + ": expected beads or teleconference, got '" +
                         std::string(name) + "'");
}

stimuli::View TrackingView(NaturalOptions::Look look) {
  return look == NaturalOptions::Look::kBeads ? PresentationView() : TeleconferenceView();
}

tracker::Camera TrackingCamera(NaturalOptions::Look look) {
  return WorldCamera(TrackingView(look), "tracking_" + LookName(look));
}

tracker::Camera WorldCamera(const stimuli::View& view, const std::string& name) {
  tracker::Camera camera = stimuli::ViewCamera(view);
  camera.P /= camera.P(2, 3);  // P34 = 1 (> 0: the world origin is in front of the camera)
  camera.name = name;
  return camera;
}

Posture InWorld(const Posture& posture, const tracker::RigidMotion& world_from_skull) {
  const Eigen::Matrix3d r = world_from_skull.Rotation();
  Posture out;
  out.points = (r * posture.points).colwise() + world_from_skull.t;
  out.normals = r * posture.normals;
  out.mesh.vertices = (r * posture.mesh.vertices).colwise() + world_from_skull.t;
  out.mesh.triangles = posture.mesh.triangles;
  out.mesh.materials = posture.mesh.materials;
  return out;
}

stimuli::RenderMesh CalibrationObjectMesh() {
  // A latitude-longitude sphere mapped onto the ellipsoid; normals ∝ the gradient of the
  // ellipsoid's equation, (x/a², y/b², z/c²).
  constexpr int kRings = 48, kSegments = 96;
  stimuli::RenderMesh mesh;
  const int n = (kRings + 1) * kSegments;
  mesh.vertices.resize(3, n);
  mesh.normals.resize(3, n);
  mesh.colours.resize(3, n);
  for (int i = 0; i <= kRings; ++i) {
    const double polar = M_PI * i / kRings;  // from +y (top) to −y
    for (int j = 0; j < kSegments; ++j) {
      const double azimuth = 2 * M_PI * j / kSegments;
      const Eigen::Vector3d unit(std::sin(polar) * std::sin(azimuth), std::cos(polar),
                                 std::sin(polar) * std::cos(azimuth));
      const int k = i * kSegments + j;
      mesh.vertices.col(k) = (kObjectCentre + kObjectAxes.cwiseProduct(unit)).cast<float>();
      mesh.normals.col(k) = unit.cwiseQuotient(kObjectAxes).normalized().cast<float>();
      mesh.colours.col(k) = Eigen::Vector3f(0.86f, 0.85f, 0.80f);
    }
  }
  for (int i = 0; i < kRings; ++i) {
    for (int j = 0; j < kSegments; ++j) {
      const int a = i * kSegments + j, b = i * kSegments + (j + 1) % kSegments;
      const int c = a + kSegments, d = b + kSegments;
      // Seen from outside, going down a ring (c below a) and round (b after a, +azimuth is
      // towards +x seen from +z, i.e. to the right): a, c, b is counter-clockwise.
      if (i > 0) mesh.triangles.push_back({a, c, b});
      if (i < kRings - 1) mesh.triangles.push_back({b, c, d});
    }
  }
  mesh.closed = true;
  return mesh;
}

namespace {

// A flat round sticker of the bead colour on the object's surface at each bead (a fan of
// triangles in the tangent plane, 0.2 mm above the surface so that it wins the depth test):
// seen obliquely it is an ellipse whose centroid projects where its centre does, as a
// labeller expects (a sprite facing the camera would be partly hidden by the surface).
void AddBeadStickers(const CalibrationObject& object, const core::Rgb& colour,
                     stimuli::RenderMesh& mesh) {
  constexpr int kSides = 20;
  const Eigen::Vector3f rgb(colour.r / 255.0f, colour.g / 255.0f, colour.b / 255.0f);
  const auto old = mesh.vertices.cols();
  const auto added = object.beads.cols() * (kSides + 1);
  mesh.vertices.conservativeResize(3, old + added);
  mesh.normals.conservativeResize(3, old + added);
  mesh.colours.conservativeResize(3, old + added);
  for (int b = 0; b < object.beads.cols(); ++b) {
    const Eigen::Vector3d n = object.normals.col(b);
    const Eigen::Vector3d u = n.unitOrthogonal(), w = n.cross(u);
    const Eigen::Vector3d centre = object.beads.col(b) + 0.2 * n;
    const auto first = static_cast<int>(old + b * (kSides + 1));
    for (int k = 0; k <= kSides; ++k) {
      const double a = 2 * M_PI * (k - 1) / kSides;
      const Eigen::Vector3d p =
          k == 0 ? centre
                 : (centre + kCalibrationBeadRadiusMm * (std::cos(a) * u + std::sin(a) * w)).eval();
      mesh.vertices.col(first + k) = p.cast<float>();
      mesh.normals.col(first + k) = n.cast<float>();
      mesh.colours.col(first + k) = rgb;
    }
    for (int k = 1; k <= kSides; ++k) {
      // u, w, n right-handed: u → w is counter-clockwise seen from outside (along −n).
      mesh.triangles.push_back({first, first + k, first + k % kSides + 1});
    }
  }
}

}  // namespace

CalibrationShot FilmCalibration(NaturalFilm& film, const tracker::Camera& camera,
                                const CalibrationObject& object, double label_noise_px,
                                core::Rng& rng) {
  const Eigen::Vector3d centre = stimuli::ViewCameraPosition(film.view());
  CalibrationShot shot;
  for (int i = 0; i < object.beads.cols(); ++i) {
    const Eigen::Vector3d x = object.beads.col(i);
    // Labelled when it faces the camera squarely enough (kCalibrationMinFacing); the object
    // is convex, nothing else hides it.
    if (object.normals.col(i).dot((centre - x).normalized()) < kCalibrationMinFacing) continue;
    const auto uv = tracker::Project(camera.P, x);
    if (!uv) continue;
    Eigen::Vector2d noisy = *uv;
    noisy.x() += label_noise_px * core::Gaussian(rng);
    noisy.y() += label_noise_px * core::Gaussian(rng);
    // Inside the image (pixel centres from 0 to width − 1), with a bead's radius of margin.
    const double margin = 3;
    if (noisy.x() < margin || noisy.y() < margin || noisy.x() > camera.width - 1 - margin ||
        noisy.y() > camera.height - 1 - margin)
      continue;
    shot.labels.emplace_back(object.names[i], noisy);
  }
  stimuli::RenderMesh mesh = CalibrationObjectMesh();
  AddBeadStickers(object, film.options().bead_colour, mesh);
  shot.image = film.Shoot(mesh, {}, kCalibrationFrameIndex);
  return shot;
}

void WriteCalibrationFolder(const fs::path& dir, const CalibrationObject& object,
                            const CalibrationShot& shot) {
  fs::create_directories(dir);
  std::ostringstream object_tsv, labels_tsv;
  object_tsv << "bead\tx\ty\tz\n";
  for (int i = 0; i < object.beads.cols(); ++i) {
    object_tsv << object.names[i] << "\t" << Num(object.beads(0, i), 4) << "\t"
               << Num(object.beads(1, i), 4) << "\t" << Num(object.beads(2, i), 4) << "\n";
  }
  labels_tsv << "bead\tu\tv\n";
  for (const auto& [name, uv] : shot.labels)
    labels_tsv << name << "\t" << Num(uv.x(), 3) << "\t" << Num(uv.y(), 3) << "\n";
  core::WriteFileAtomically(dir / "object.tsv", object_tsv.str());
  core::WriteFileAtomically(dir / "labels.tsv", labels_tsv.str());
  core::WritePng(dir / "image.png", shot.image);
}

std::string CameraTable(const std::vector<tracker::Camera>& cameras) {
  std::ostringstream out;
  out << "camera\twidth\theight";
  for (int r = 1; r <= 3; ++r)
    for (int c = 1; c <= 4; ++c) out << "\tP" << r << c;
  out << "\n";
  for (const auto& camera : cameras) {
    out << camera.name << "\t" << camera.width << "\t" << camera.height;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) out << "\t" << core::FormatNumber(camera.P(r, c));
    out << "\n";
  }
  return out.str();
}

std::uint64_t TrackingLabelSeed(std::uint64_t seed, NaturalOptions::Look look) {
  return core::Fnv1a("tracking calibration " + LookName(look), core::kFnv1aBasis ^ seed);
}

void FilmTrackingCamera(const VirtualSpeaker& speaker, const StudioOptions& options,
                        const std::vector<FilmedViseme>& visemes, const fs::path& session_dir,
                        bool quiet) {
  const CalibrationObject object = MakeCalibrationObject(options.calibration_beads, options.seed);
  const auto looks = TrackingLooks();
  core::Progress progress("filming the tracking camera",
                          static_cast<std::int64_t>(looks.size() * visemes.size()), quiet);
  std::int64_t done = 0;
  for (const auto look : looks) {
    const std::string name = LookName(look);
    const fs::path dir = session_dir / "tracking" / name;
    fs::create_directories(dir / "images");
    NaturalOptions natural;
    natural.look = look;
    natural.seed = options.seed;
    natural.supersample = options.tracking_supersample;
    NaturalFilm film(speaker, natural);
    const tracker::Camera camera = TrackingCamera(look);
    core::Rng rng(TrackingLabelSeed(options.seed, look));
    WriteCalibrationFolder(dir / "calibration", object,
                           FilmCalibration(film, camera, object, options.label_noise_px, rng));
    std::ostringstream table;
    table << "viseme\timage\n";
    for (std::size_t v = 0; v < visemes.size(); ++v) {
      const std::string image = core::Format("images/%03zu-%s.png", v + 1, visemes[v].name.c_str());
      core::WritePng(dir / image,
                     film.Frame(InWorld(visemes[v].posture, visemes[v].world_from_skull),
                                static_cast<int>(v)));
      table << visemes[v].name << "\t" << image << "\n";
      progress.Update(++done);
    }
    core::WriteFileAtomically(dir / "visemes.tsv", table.str());
    fs::create_directories(session_dir / "truth" / "tracking" / name);
    core::WriteFileAtomically(session_dir / "truth" / "tracking" / name / "camera.tsv",
                              CameraTable({camera}));
  }
  progress.Finish();
}

}  // namespace plavis::speaker
