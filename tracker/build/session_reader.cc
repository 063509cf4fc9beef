#include "tracker/build/session_reader.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string_view>
#include <unordered_map>

#include "core/atomic_output.h"
#include "core/error.h"
#include "core/json.h"
#include "core/text.h"
#include "tracker/build/tsv_table.h"

namespace plavis::tracker {
namespace fs = std::filesystem;
using core::Json;

namespace {

using Index = std::unordered_map<std::string, int>;

/// The index of each camera, point, calibration bead and viseme by name.
struct Indices {
  Index camera, point, bead, viseme;
};

int Lookup(const Index& map, const std::string& key, const TsvTable& table, std::size_t row,
           const std::string& column, const char* what) {
  const auto it = map.find(key);
  if (it == map.end()) table.Fail(row, column, std::string("unknown ") + what + " '" + key + "'");
  return it->second;
}

/// session.json: the cameras' names and sizes.
void ReadCameras(const fs::path& dir, SessionData* s, Indices* index) {
  const fs::path session_json = dir / "session.json";
  Json meta = core::ParseJson(core::ReadFile(session_json), session_json.string());
  if (!meta.contains("cameras") || !meta["cameras"].is_array() || meta["cameras"].empty()) {
    throw core::InputError(session_json.string() + ": field 'cameras': expected a non-empty array");
  }
  for (const auto& c : meta["cameras"]) {
    Camera camera;
    camera.name = c.value("name", std::string());
    camera.width = c.value("width", 0);
    camera.height = c.value("height", 0);
    if (camera.name.empty() || camera.width <= 0 || camera.height <= 0) {
      throw core::InputError(session_json.string() +
                             ": field 'cameras': each needs a name, width and height");
    }
    index->camera[camera.name] = static_cast<int>(s->cameras.size());
    s->cameras.push_back(camera);
  }
}

/// points.tsv: the labelled points and their groups.
void ReadPoints(const fs::path& dir, SessionData* s, Indices* index) {
  const TsvTable points(dir / "points.tsv", {"point", "groups"});
  for (std::size_t r = 0; r < points.size(); ++r) {
    ModelPoint p;
    p.name = points.At(r, "point");
    if (p.name.empty()) points.Fail(r, "point", "empty point name");
    for (const auto g : core::Split(points.At(r, "groups"), ',')) {
      if (!core::Trim(g).empty()) p.groups.emplace_back(core::Trim(g));
    }
    if (!index->point.emplace(p.name, static_cast<int>(s->points.size())).second) {
      points.Fail(r, "point", "duplicate point '" + p.name + "'");
    }
    s->points.push_back(std::move(p));
  }
}

/// calibration/object.tsv and calibration/labels.tsv: the calibration object's beads and
/// their labels in each view.
void ReadCalibration(const fs::path& dir, SessionData* s, Indices* index) {
  const TsvTable object(dir / "calibration" / "object.tsv", {"bead", "x", "y", "z"});
  s->object_positions.resize(3, static_cast<Eigen::Index>(object.size()));
  for (std::size_t r = 0; r < object.size(); ++r) {
    const std::string& bead = object.At(r, "bead");
    if (!index->bead.emplace(bead, static_cast<int>(r)).second)
      object.Fail(r, "bead", "duplicate bead '" + bead + "'");
    s->object_beads.push_back(bead);
    s->object_positions.col(r) =
        Eigen::Vector3d(object.Number(r, "x"), object.Number(r, "y"), object.Number(r, "z"));
  }
  const TsvTable calibration(dir / "calibration" / "labels.tsv", {"camera", "bead", "u", "v"});
  s->calibration_labels.resize(s->cameras.size());
  for (std::size_t r = 0; r < calibration.size(); ++r) {
    const int c =
        Lookup(index->camera, calibration.At(r, "camera"), calibration, r, "camera", "camera");
    const int b = Lookup(index->bead, calibration.At(r, "bead"), calibration, r, "bead", "bead");
    s->calibration_labels[c].emplace_back(
        b, Eigen::Vector2d(calibration.Number(r, "u"), calibration.Number(r, "v")));
  }
}

/// visemes.tsv and labels.tsv: the filmed postures and the points' labels in each view.
void ReadVisemeLabels(const fs::path& dir, SessionData* s, Indices* index) {
  const TsvTable visemes(dir / "visemes.tsv", {"viseme"});
  for (std::size_t r = 0; r < visemes.size(); ++r) {
    const std::string& v = visemes.At(r, "viseme");
    if (!index->viseme.emplace(v, static_cast<int>(r)).second)
      visemes.Fail(r, "viseme", "duplicate viseme '" + v + "'");
    s->visemes.push_back(v);
  }
  if (s->visemes.size() < 2)
    throw core::InputError((dir / "visemes.tsv").string() + ": needs at least 2 visemes");
  const TsvTable labels(dir / "labels.tsv", {"viseme", "camera", "point", "u", "v"});
  s->labels.resize(s->visemes.size());
  for (std::size_t r = 0; r < labels.size(); ++r) {
    const int v = Lookup(index->viseme, labels.At(r, "viseme"), labels, r, "viseme", "viseme");
    Label l;
    l.camera = Lookup(index->camera, labels.At(r, "camera"), labels, r, "camera", "camera");
    l.point = Lookup(index->point, labels.At(r, "point"), labels, r, "point", "point");
    l.uv = Eigen::Vector2d(labels.Number(r, "u"), labels.Number(r, "v"));
    s->labels[v].push_back(l);
  }
}

// ---------------------------------------------------------------------------------------------
// Ground truth (truth/).

void ReadTruthCameras(const fs::path& truth_dir, const SessionData& s, const Indices& index,
                      SessionData::Truth* truth) {
  const TsvTable cams(truth_dir / "cameras.tsv", {"camera"});
  truth->cameras.assign(s.cameras.size(), Matrix34::Zero());
  for (std::size_t r = 0; r < cams.size(); ++r) {
    const int c = Lookup(index.camera, cams.At(r, "camera"), cams, r, "camera", "camera");
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 4; ++j)
        truth->cameras[c](i, j) =
            cams.Number(r, "P" + std::to_string(i + 1) + std::to_string(j + 1));
    }
  }
}

void ReadTruthPoints(const fs::path& truth_dir, const SessionData& s, const Indices& index,
                     SessionData::Truth* truth) {
  truth->points_in_skull.assign(s.visemes.size(),
                                Eigen::Matrix3Xd::Constant(3, s.points.size(), NAN));
  const TsvTable pts(truth_dir / "points3d.tsv", {"viseme", "point", "x", "y", "z"});
  for (std::size_t r = 0; r < pts.size(); ++r) {
    const int v = Lookup(index.viseme, pts.At(r, "viseme"), pts, r, "viseme", "viseme");
    const int p = Lookup(index.point, pts.At(r, "point"), pts, r, "point", "point");
    truth->points_in_skull[v].col(p) =
        Eigen::Vector3d(pts.Number(r, "x"), pts.Number(r, "y"), pts.Number(r, "z"));
  }
}

void ReadTruthHeadPoses(const fs::path& truth_dir, const SessionData& s, const Indices& index,
                        SessionData::Truth* truth) {
  truth->world_from_skull.resize(s.visemes.size());
  const TsvTable poses(truth_dir / "head_poses.tsv",
                       {"viseme", "tx", "ty", "tz", "rx", "ry", "rz"});
  for (std::size_t r = 0; r < poses.size(); ++r) {
    const int v = Lookup(index.viseme, poses.At(r, "viseme"), poses, r, "viseme", "viseme");
    truth->world_from_skull[v].t =
        Eigen::Vector3d(poses.Number(r, "tx"), poses.Number(r, "ty"), poses.Number(r, "tz"));
    truth->world_from_skull[v].r =
        Eigen::Vector3d(poses.Number(r, "rx"), poses.Number(r, "ry"), poses.Number(r, "rz"));
  }
}

void ReadTruthControls(const fs::path& truth_dir, const SessionData& s, const Indices& index,
                       SessionData::Truth* truth) {
  const TsvTable controls(truth_dir / "controls.tsv", {"viseme"});
  for (const auto& h : controls.header()) {
    if (h != "viseme") truth->control_names.push_back(h);
  }
  truth->controls = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(s.visemes.size()),
                                          static_cast<Eigen::Index>(truth->control_names.size()));
  for (std::size_t r = 0; r < controls.size(); ++r) {
    const int v = Lookup(index.viseme, controls.At(r, "viseme"), controls, r, "viseme", "viseme");
    for (std::size_t k = 0; k < truth->control_names.size(); ++k)
      truth->controls(v, k) = controls.Number(r, truth->control_names[k]);
  }
}

/// The ground truth, when the folder has truth/points3d.tsv.
std::optional<SessionData::Truth> ReadTruth(const fs::path& dir, const SessionData& s,
                                            const Indices& index) {
  const fs::path truth_dir = dir / "truth";
  if (!fs::exists(truth_dir / "points3d.tsv")) return std::nullopt;
  SessionData::Truth truth;
  ReadTruthCameras(truth_dir, s, index, &truth);
  ReadTruthPoints(truth_dir, s, index, &truth);
  ReadTruthHeadPoses(truth_dir, s, index, &truth);
  ReadTruthControls(truth_dir, s, index, &truth);
  return truth;
}

}  // namespace

SessionData ReadSession(const fs::path& dir) {
  SessionData s;
  s.dir = dir;
  if (!fs::is_directory(dir)) throw core::InputError(dir.string() + ": not a session folder");
  Indices index;
  ReadCameras(dir, &s, &index);
  ReadPoints(dir, &s, &index);
  ReadCalibration(dir, &s, &index);
  ReadVisemeLabels(dir, &s, &index);
  s.truth = ReadTruth(dir, s, index);
  return s;
}

}  // namespace plavis::tracker
