// The virtual speaker's labelled points: the beads glued on the skin (rigid points of the upper
// face, anthropometric landmarks, rings around the lips, cheeks, chin, jaw line, throat), the
// 30 lip points and the two incisor points. Each records what drives it (PointSpec) for the
// articulation; the beads' placement jitter comes from the speaker's seed.

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "corpora/speaker/virtual_speaker_anatomy.h"
#include "tracker/model/point_groups.h"

namespace plavis::speaker::detail {
namespace {

using Eigen::Vector3d;
namespace grp = tracker::groups;

constexpr double kPi = std::numbers::pi;

/// Two-digit index of a point's name.
std::string Two(int k) {
  std::string s = std::to_string(k);
  return s.size() < 2 ? "0" + s : s;
}
/// Side suffix of a point's name (x is the speaker's left).
std::string Lr(double x) { return std::string(x > 0 ? "_l" : "_r"); }

std::vector<std::string> WithSide(std::vector<std::string> g, double x) {
  if (x > 0.5) g.emplace_back(grp::kLeft);
  if (x < -0.5) g.emplace_back(grp::kRight);
  return g;
}

class PointPlacer {
 public:
  PointPlacer(Anatomy& a, core::Rng& rng) : a_(a), rng_(rng) {}

  void PlaceUpperFace();
  void PlaceEyesNoseCheekbones();
  void PlaceAroundLips();
  void PlaceNasolabialFolds();
  void PlaceCheeks();
  void PlaceChin();
  void PlaceJawLine();
  void PlaceThroat();
  void PlaceLipPoints();
  void PlaceTeeth();

 private:
  double Jitter() { return 1.4 * (core::UniformUnit(rng_) - 0.5); }
  void AddBeadTheta(const std::string& name, std::vector<std::string> groups, double theta,
                    double y, bool jittered = true);
  void AddBead(const std::string& name, std::vector<std::string> groups, double x, double y,
               bool jittered = true);
  void AddLip(const std::string& name, PointSpec::Kind kind, int lip, double u, double t,
              std::vector<std::string> groups);

  Anatomy& a_;
  core::Rng& rng_;
};

/// A bead at (θ, y) on the head, with the four neighbours its normal is taken from.
void PointPlacer::AddBeadTheta(const std::string& name, std::vector<std::string> groups,
                               double theta, double y, bool jittered) {
  const HeadShape& head = a_.head;
  if (jittered) {
    theta += Jitter() / std::max(20.0, head.Radius(theta, y));
    y += Jitter();
  }
  PointSpec spec;
  spec.kind = PointSpec::kSkin;
  const double ht = 0.5 / std::max(20.0, head.Radius(theta, y)), hy = 0.5;
  spec.skin[0] = a_.AddSkinSample(head.Point(theta, y), head.Normal(theta, y));
  spec.skin[1] = a_.AddSkinSample(head.Point(theta + ht, y), head.Normal(theta + ht, y));
  spec.skin[2] = a_.AddSkinSample(head.Point(theta - ht, y), head.Normal(theta - ht, y));
  spec.skin[3] = a_.AddSkinSample(head.Point(theta, y + hy), head.Normal(theta, y + hy));
  spec.skin[4] = a_.AddSkinSample(head.Point(theta, y - hy), head.Normal(theta, y - hy));
  spec.rest = a_.skin[spec.skin[0]].p0;
  groups.insert(groups.begin(), std::string(grp::kBead));
  a_.points.push_back({name, WithSide(std::move(groups), spec.rest.x())});
  a_.point_spec.push_back(spec);
}

/// A bead at (x, y) seen from the front.
void PointPlacer::AddBead(const std::string& name, std::vector<std::string> groups, double x,
                          double y, bool jittered) {
  if (jittered) x += Jitter(), y += Jitter();
  AddBeadTheta(name, std::move(groups), a_.head.ThetaForX(x, y), y, false);
}

/// A lip point at (u, t) of lip `lip`; an inner corner is midway between the two lips.
void PointPlacer::AddLip(const std::string& name, PointSpec::Kind kind, int lip, double u, double t,
                         std::vector<std::string> groups) {
  PointSpec spec;
  spec.kind = kind;
  spec.lip = lip;
  spec.u = u;
  spec.t = t;
  const LipSection rest = a_.lips.Rest(u);
  spec.rest =
      kind == PointSpec::kInnerCorner ? 0.5 * (rest.inner[0] + rest.inner[1]) : rest.At(lip, t);
  groups.insert(groups.begin(), std::string(grp::kLips));
  a_.points.push_back({name, WithSide(std::move(groups), spec.rest.x())});
  a_.point_spec.push_back(spec);
}

/// Rigid points of the upper face (nasal bone, temples, forehead): head motion; and the brows.
void PointPlacer::PlaceUpperFace() {
  const std::string kRigid(grp::kRigid);
  AddBead("nasion", {kRigid, "nose"}, 0, 69);
  AddBead("nose_bridge", {kRigid, "nose"}, 0, 55);
  for (double s : {-1.0, 1.0}) AddBead("temple" + Lr(s), {kRigid, "temple"}, s * 62, 74);
  AddBead("forehead_c", {kRigid, "forehead"}, 0, 112);
  for (double s : {-1.0, 1.0}) AddBead("forehead" + Lr(s), {kRigid, "forehead"}, s * 28, 104);
  for (double s : {-1.0, 1.0}) AddBead("brow" + Lr(s), {"forehead"}, s * 38, 88);
  for (double s : {-1.0, 1.0}) AddBead("glabella" + Lr(s), {"forehead"}, s * 14, 90);
  AddBead("glabella", {"forehead"}, 0, 96);
}

/// Eyes, nose and cheekbones (anthropometric landmarks, placed exactly).
void PointPlacer::PlaceEyesNoseCheekbones() {
  const HeadShape& head = a_.head;
  for (double s : {-1.0, 1.0}) {
    const Vector3d e = head.EyeCenter(s > 0 ? 1 : -1);
    AddBead("endocanthion" + Lr(s), {"eye"}, s * 16, e.y() - 1.3, false);
    AddBead("exocanthion" + Lr(s), {"eye"}, s * 44, e.y() + 1.5, false);
    double best = 0, best_t = 1.2;
    for (double t = 0.9; t < 1.4; t += 0.002) {  // on the zygomatic arch, in front of the ear
      const double x = head.Radius(s * t, 44) * std::sin(t);
      if (x > best) best = x, best_t = t;
    }
    AddBeadTheta("zygion" + Lr(s), {"cheek"}, s * best_t, 44, false);
    AddBead("alare" + Lr(s), {"nose"}, s * 16 + head.asymmetry().nose_x, 24, false);
    AddBead("nose_side" + Lr(s), {"nose"}, s * 9.5 + head.asymmetry().nose_x, 42);
    AddBead("infraorbital" + Lr(s) + "_1", {"cheek"}, s * 20, 44);
    AddBead("infraorbital" + Lr(s) + "_2", {"cheek"}, s * 33, 46);
  }
  AddBead("pronasale", {"nose"}, head.asymmetry().nose_x, 29.5, false);
  AddBead("subnasale", {"nose"}, head.asymmetry().nose_x, 21, false);
}

/// Around the lips: three rings above the upper vermilion border, three below the lower, and
/// two beads beside each corner.
void PointPlacer::PlaceAroundLips() {
  const std::string kAL(grp::kAroundLips), kAU(grp::kAroundUpperLip), kALo(grp::kAroundLowerLip);
  const double us[] = {-0.9, -0.65, -0.4, -0.15, 0.0, 0.15, 0.4, 0.65, 0.9};
  const double du[] = {2.5, 6.0, 10.0};
  for (int r = 0; r < 3; ++r) {
    int n = 0;
    for (double u : us) {
      if (r == 2 && u == 0.0) continue;  // that is the subnasale
      const double x = kHalfWidth * u * (1 + 0.012 * du[r]);
      AddBead("upper_lip_ring" + std::to_string(r + 1) + "_" + Two(n++), {kAL, kAU}, x,
              kSlitY + LipModel::UpperHeight(u) + du[r]);
    }
  }
  const double dl[] = {2.5, 6.5, 11.0};
  for (int r = 0; r < 3; ++r) {
    int n = 0;
    for (double u : us) {
      const double x = kHalfWidth * u * (1 + 0.012 * dl[r]);
      AddBead("lower_lip_ring" + std::to_string(r + 1) + "_" + Two(n++), {kAL, kALo}, x,
              kSlitY - LipModel::LowerHeight(u) - dl[r]);
    }
  }
  for (double s : {-1.0, 1.0}) {
    AddBead("mouth_corner" + Lr(s) + "_1", {kAL}, s * 28.5, kSlitY + 0.5);
    AddBead("mouth_corner" + Lr(s) + "_2", {kAL}, s * 33, kSlitY - 0.5);
  }
}

void PointPlacer::PlaceNasolabialFolds() {
  for (double s : {-1.0, 1.0}) {
    for (int k = 0; k < 5; ++k) {
      const double tau = 0.1 + 0.2 * k;
      const double bow = 2.5 * std::sin(kPi * tau);
      const double ax = 16.5 + (31 - 16.5) * tau, ay = 23 + (-6 - 23) * tau;
      const double len = std::hypot(31 - 16.5, -6 - 23);
      const double nx = -(-6 - 23) / len, ny = (31 - 16.5) / len;  // lateral normal
      AddBead("nasolabial" + Lr(s) + "_" + Two(k), {"nasolabial", "cheek"}, s * (ax + bow * nx),
              ay + bow * ny);
    }
  }
}

/// The cheeks and the rami.
void PointPlacer::PlaceCheeks() {
  for (double s : {-1.0, 1.0}) {
    int n = 0;
    for (double y : {34.0, 24.0, 14.0, 4.0, -6.0, -16.0}) {
      for (double t : {0.38, 0.5, 0.63, 0.77, 0.92}) {
        AddBeadTheta("cheek" + Lr(s) + "_" + Two(n++), {"cheek"}, s * t, y);
      }
    }
    n = 0;
    for (double y : {-22.0, -8.0, 6.0}) {
      for (double t : {1.05, 1.2, 1.35}) {
        AddBeadTheta("ramus" + Lr(s) + "_" + Two(n++), {"ramus"}, s * t, y);
      }
    }
  }
}

void PointPlacer::PlaceChin() {
  int n = 0;
  for (double y : {-24.0, -31.0, -38.0}) {
    for (double x : {-16.0, -8.0, 0.0, 8.0, 16.0}) {
      if (x == 0 && y == -31) {
        AddBead("pogonion", {"chin"}, 0, -31, false);
      } else {
        AddBead("chin_" + Two(n++), {"chin"}, x, y);
      }
    }
  }
}

/// The jaw line, from the chin to the jaw angles.
void PointPlacer::PlaceJawLine() {
  const std::string kJL(grp::kJawLine);
  AddBead("menton", {kJL, "chin"}, 0, -43, false);
  for (double s : {-1.0, 1.0}) {
    int n = 0;
    for (double t : {0.12, 0.27, 0.42, 0.57, 0.72, 0.87, 1.02, 1.17}) {
      AddBeadTheta("jaw" + Lr(s) + "_" + Two(n++), {kJL}, s * t, a_.head.JawLineY(t) + 1.5);
    }
  }
}

/// Under the chin and on the throat.
void PointPlacer::PlaceThroat() {
  const std::string kTh(grp::kThroat);
  int n = 0;
  for (double y : {-48.0, -53.0, -58.0}) {
    for (double x : {-20.0, -10.0, 0.0, 10.0, 20.0}) {
      AddBead("under_chin_" + Two(n++), {kTh, "under_chin"}, x, y);
    }
  }
  for (double s : {-1.0, 1.0}) {
    for (double y : {-52.0, -58.0}) {
      for (double t : {0.55, 0.8}) {
        AddBeadTheta("under_chin_" + Two(n++), {kTh, "under_chin"}, s * t, y);
      }
    }
  }
  n = 0;
  for (double y : {-66.0, -74.0, -82.0, -90.0, -98.0}) {
    for (double x : {-18.0, -9.0, 0.0, 9.0, 18.0}) {
      AddBead("throat_" + Two(n++), {kTh}, x, y);
    }
  }
}

/// The 30 lip points: outer contour (16, in order from the right corner over the upper lip to
/// the left corner and back under the lower lip), inner contour (12, likewise), and the two
/// mid points of the red lips.
void PointPlacer::PlaceLipPoints() {
  const std::string kUL(grp::kUpperLip), kLL(grp::kLowerLip);
  const std::string kCorner(grp::kLipCorners);  // the sign of lips4 (the smile raises them)
  const double outer_u[] = {-0.72, -0.45, -0.2, 0.0, 0.2, 0.45, 0.72};
  int n = 0;
  AddLip("lip_outer_" + Two(n++), PointSpec::kLip, 0, -1, 0, {kUL, kLL, kCorner});
  for (double u : outer_u) AddLip("lip_outer_" + Two(n++), PointSpec::kLip, 0, u, 0, {kUL});
  AddLip("lip_outer_" + Two(n++), PointSpec::kLip, 0, 1, 0, {kUL, kLL, kCorner});
  for (int k = 6; k >= 0; --k) {
    AddLip("lip_outer_" + Two(n++), PointSpec::kLip, 1, outer_u[k], 0, {kLL});
  }
  const double inner_u[] = {-0.62, -0.3, 0.0, 0.3, 0.62};
  const double uc = 0.95;
  n = 0;
  AddLip("lip_inner_" + Two(n++), PointSpec::kInnerCorner, 0, -uc, 1, {kUL, kLL});
  for (double u : inner_u) AddLip("lip_inner_" + Two(n++), PointSpec::kLip, 0, u, 1, {kUL});
  AddLip("lip_inner_" + Two(n++), PointSpec::kInnerCorner, 0, uc, 1, {kUL, kLL});
  for (int k = 4; k >= 0; --k) {
    AddLip("lip_inner_" + Two(n++), PointSpec::kLip, 1, inner_u[k], 1, {kLL});
  }
  AddLip("lip_mid_00", PointSpec::kLip, 0, 0, 0.5, {kUL});
  AddLip("lip_mid_01", PointSpec::kLip, 1, 0, 0.5, {kLL});
}

void PointPlacer::PlaceTeeth() {
  PointSpec lt;
  lt.kind = PointSpec::kLowerIncisors;
  lt.rest = Vector3d(0, 2.0, -2.5);
  a_.points.push_back({"LT", {std::string(grp::kLowerIncisors)}});
  a_.point_spec.push_back(lt);
  PointSpec ui;
  ui.kind = PointSpec::kUpperIncisors;
  ui.rest = Vector3d::Zero();
  a_.points.push_back({"upper_incisors", {std::string(grp::kUpperIncisors)}});
  a_.point_spec.push_back(ui);
}

}  // namespace

void Anatomy::BuildPoints(core::Rng& rng) {
  PointPlacer placer(*this, rng);
  placer.PlaceUpperFace();
  placer.PlaceEyesNoseCheekbones();
  placer.PlaceAroundLips();
  placer.PlaceNasolabialFolds();
  placer.PlaceCheeks();
  placer.PlaceChin();
  placer.PlaceJawLine();
  placer.PlaceThroat();
  placer.PlaceLipPoints();
  placer.PlaceTeeth();
}

}  // namespace plavis::speaker::detail
