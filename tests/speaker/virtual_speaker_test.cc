// Tests of the virtual speaker (corpora/speaker): its anatomy against the anthropometric norms
// of docs/SPEAKER.md ("The speaker's targets"), its labelled points (groups of
// tracker/model/point_groups.h), its articulation (jaw, lips, contact, smile, larynx, token
// variability) and the linear-model check of the 68 thesis visemes (thesis section 1.6.1). Expected
// values come from the thesis and the targets of docs/SPEAKER.md, not from the code.

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <iostream>
#include <map>
#include <set>
#include <string>

#include "core/error.h"
#include "corpora/speaker/virtual_speaker.h"
#include "tracker/model/point_groups.h"

namespace plavis::speaker {
namespace {

// The adult norms of docs/SPEAKER.md ("The speaker's targets") are approximate ("about"): each
// measure may differ from its norm by about the spread of adults around it, a few mm.
constexpr double kMouthWidthTolerance_mm = 5;
constexpr double kFaceHeightTolerance_mm = 8;
constexpr double kNoseHeightTolerance_mm = 5;
constexpr double kNoseWidthTolerance_mm = 4;
constexpr double kInnerCanthiTolerance_mm = 3;
constexpr double kOuterCanthiTolerance_mm = 5;
constexpr double kBizygomaticTolerance_mm = 8;
constexpr double kUpperLipTolerance_mm = 3;
constexpr double kLowerFaceTolerance_mm = 4;
constexpr double kRedLipTolerance_mm = 1.5;
// Unit normals computed in double: rounding only.
constexpr double kDoubleRounding = 1e-9;
// LT turns with the jaw about the condyle; the condylar glide moves the pivot by a few mm.
constexpr double kCondylarGlide_mm = 3.5;
// A gesture's share of a control (97 % of a protrusion at LT, 85 % and 70 % of a lip raise at
// the vermilion borders, 100 % and 40 % of a lower-lip raise with the lips apart or in contact)
// holds up to what the soft tissue's falloff and the lips' contact add: 0.05 to 0.15 mm.
constexpr double kProtrusionShareTolerance_mm = 0.05;
constexpr double kLipRaiseShareTolerance_mm = 0.1;
constexpr double kContactTolerance_mm = 0.15;
// The narrowing by rounding follows W = 50 − 13ρ − 7ρ² mm up to the same effects.
constexpr double kRoundingRatioTolerance = 0.05;

namespace grp = tracker::groups;
using Eigen::Vector3d;

const VirtualSpeaker& Speaker() {
  static const VirtualSpeaker speaker;
  return speaker;
}

bool Has(const tracker::ModelPoint& p, std::string_view group) {
  return std::find(p.groups.begin(), p.groups.end(), group) != p.groups.end();
}

int Index(std::string_view name) {
  const auto& pts = Speaker().points();
  for (size_t i = 0; i < pts.size(); ++i) {
    if (pts[i].name == name) return static_cast<int>(i);
  }
  ADD_FAILURE() << "no point named " << name;
  return 0;
}

Vector3d At(const Posture& p, std::string_view name) { return p.points.col(Index(name)); }

Posture Pose(std::string_view viseme, std::uint64_t token = 0) {
  return Speaker().Articulate(TargetOf(viseme), token);
}

double MouthWidth(const Posture& p) {
  return (At(p, "lip_outer_08") - At(p, "lip_outer_00")).norm();
}
// Inner contour, middle of the mouth: upper (lip_inner_03) minus lower (lip_inner_09) height.
double Opening(const Posture& p) { return At(p, "lip_inner_03").y() - At(p, "lip_inner_09").y(); }

// Pairs of inner-contour points at the same place across the mouth (upper, lower).
const std::vector<std::pair<std::string, std::string>>& InnerPairs() {
  static const std::vector<std::pair<std::string, std::string>> pairs = {
      {"lip_inner_01", "lip_inner_11"},
      {"lip_inner_02", "lip_inner_10"},
      {"lip_inner_03", "lip_inner_09"},
      {"lip_inner_04", "lip_inner_08"},
      {"lip_inner_05", "lip_inner_07"}};
  return pairs;
}

Controls Vary(int which, double v) {
  Controls c;
  switch (which) {
    case 0:
      c.jaw_open_deg = v;
      break;
    case 1:
      c.jaw_protrusion_mm = v;
      break;
    case 2:
      c.lip_rounding = v;
      break;
    case 3:
      c.lip_protrusion_mm = v;
      break;
    case 4:
      c.lower_lip_raise_mm = v;
      break;
    case 5:
      c.upper_lip_raise_mm = v;
      break;
    case 6:
      c.smile = v;
      break;
    case 7:
      c.larynx_mm = v;
      break;
  }
  return c;
}

double PointTriangleDistance(const Vector3d& p, const Vector3d& a, const Vector3d& b,
                             const Vector3d& c) {
  // Ericson, Real-Time Collision Detection, 5.1.5.
  const Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return ap.norm();
  const Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return bp.norm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return (p - (a + d1 / (d1 - d3) * ab)).norm();
  const Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return cp.norm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return (p - (a + d2 / (d2 - d6) * ac)).norm();
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    return (p - (b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b))).norm();
  }
  const double denom = 1 / (va + vb + vc);
  return (p - (a + ab * vb * denom + ac * vc * denom)).norm();
}

// --- Points ----------------------------------------------------------------------------------

TEST(VirtualSpeaker, PointCountsAndGroups) {
  const auto& pts = Speaker().points();
  int beads = 0, lips = 0, lt = 0, ui = 0, rigid = 0, upper = 0, lower = 0;
  std::set<std::string> names;
  std::map<std::string, int> group_count;
  for (const auto& p : pts) {
    names.insert(p.name);
    for (const auto& g : p.groups) ++group_count[g];
    beads += Has(p, grp::kBead);
    lips += Has(p, grp::kLips);
    lt += Has(p, grp::kLowerIncisors);
    ui += Has(p, grp::kUpperIncisors);
    if (Has(p, grp::kRigid)) {
      ++rigid;
      EXPECT_TRUE(Has(p, grp::kBead)) << p.name;
    }
    if (Has(p, grp::kLips)) {
      EXPECT_FALSE(Has(p, grp::kBead)) << p.name;
      EXPECT_TRUE(Has(p, grp::kUpperLip) || Has(p, grp::kLowerLip)) << p.name;
      upper += Has(p, grp::kUpperLip);
      lower += Has(p, grp::kLowerLip);
    }
  }
  EXPECT_EQ(names.size(), pts.size()) << "point names must be unique";
  EXPECT_GE(beads, 240);
  EXPECT_EQ(lips, 30);
  EXPECT_EQ(lt, 1);
  EXPECT_EQ(ui, 1);
  EXPECT_GE(rigid, 6);
  // 7 + 5 + 1 on the upper lip plus the 4 corners, likewise below.
  EXPECT_EQ(upper, 17);
  EXPECT_EQ(lower, 17);
  for (int k = 0; k < 16; ++k)
    EXPECT_TRUE(names.count((k < 10 ? "lip_outer_0" : "lip_outer_") + std::to_string(k)));
  for (int k = 0; k < 12; ++k)
    EXPECT_TRUE(names.count((k < 10 ? "lip_inner_0" : "lip_inner_") + std::to_string(k)));
  EXPECT_TRUE(names.count("lip_mid_00") && names.count("lip_mid_01"));
  for (auto g : {grp::kJawLine, grp::kAroundLips, grp::kAroundUpperLip, grp::kAroundLowerLip,
                 grp::kThroat, grp::kLeft, grp::kRight}) {
    EXPECT_GE(group_count[std::string(g)], 10) << g;
  }
  EXPECT_GE(group_count[std::string(grp::kAroundLips)],
            group_count[std::string(grp::kAroundUpperLip)] +
                group_count[std::string(grp::kAroundLowerLip)]);
  // Rigid beads on the nose bridge, both temples and the forehead.
  EXPECT_TRUE(Has(pts[Index("temple_l")], grp::kRigid) && Has(pts[Index("temple_r")], grp::kRigid));
  EXPECT_TRUE(Has(pts[Index("nose_bridge")], grp::kRigid));
  EXPECT_TRUE(Has(pts[Index("forehead_c")], grp::kRigid));
}

TEST(VirtualSpeaker, LeftRightTagsFollowTheSideOfTheFace) {
  const Posture p = Speaker().Articulate(Controls{});
  const auto& pts = Speaker().points();
  for (size_t i = 0; i < pts.size(); ++i) {
    const double x = p.points(0, static_cast<Eigen::Index>(i));
    if (Has(pts[i], grp::kLeft)) {
      EXPECT_GT(x, 0) << pts[i].name;  // x to the speaker's left
    }
    if (Has(pts[i], grp::kRight)) {
      EXPECT_LT(x, 0) << pts[i].name;
    }
    EXPECT_FALSE(Has(pts[i], grp::kLeft) && Has(pts[i], grp::kRight)) << pts[i].name;
  }
}

TEST(VirtualSpeaker, BeadsAreDensestOnTheLowerFace) {
  const Posture p = Speaker().Articulate(Controls{});
  const auto& pts = Speaker().points();
  int below_nose = 0, above = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    if (!Has(pts[i], grp::kBead)) continue;
    (p.points(1, static_cast<Eigen::Index>(i)) < 21 ? below_nose : above)++;
  }
  EXPECT_GT(below_nose, 3 * above);
}

// --- Anatomy ---------------------------------------------------------------------------------

TEST(VirtualSpeaker, UpperIncisorsAtTheOriginAndRigid) {
  for (const char* v : {"rest", "a", "u", "afa", "aSa"}) {
    const Posture p = Pose(v, 7);
    EXPECT_LT(At(p, "upper_incisors").norm(), 1e-12) << v;
  }
}

TEST(VirtualSpeaker, AnthropometryAtRestMatchesAdultNorms) {
  // docs/SPEAKER.md, "The speaker's targets" (Farkas-type norms).
  const Posture p = Pose("rest");
  EXPECT_NEAR(MouthWidth(p), 50, kMouthWidthTolerance_mm);
  EXPECT_NEAR(At(p, "nasion").y() - At(p, "menton").y(), 115, kFaceHeightTolerance_mm);
  EXPECT_NEAR(At(p, "nasion").y() - At(p, "subnasale").y(), 50, kNoseHeightTolerance_mm);
  EXPECT_NEAR((At(p, "alare_l") - At(p, "alare_r")).norm(), 32, kNoseWidthTolerance_mm);
  EXPECT_NEAR((At(p, "endocanthion_l") - At(p, "endocanthion_r")).norm(), 32,
              kInnerCanthiTolerance_mm);
  EXPECT_NEAR((At(p, "exocanthion_l") - At(p, "exocanthion_r")).norm(), 88,
              kOuterCanthiTolerance_mm);
  EXPECT_NEAR((At(p, "zygion_l") - At(p, "zygion_r")).norm(), 130, kBizygomaticTolerance_mm);
  const double stomion = 0.5 * (At(p, "lip_inner_03").y() + At(p, "lip_inner_09").y());
  EXPECT_NEAR(At(p, "subnasale").y() - stomion, 20, kUpperLipTolerance_mm);
  EXPECT_NEAR(stomion - At(p, "menton").y(), 44, kLowerFaceTolerance_mm);  // lower lip and chin
  // The red lip heights, upper and lower.
  EXPECT_NEAR(At(p, "lip_outer_04").y() - At(p, "lip_inner_03").y(), 8, kRedLipTolerance_mm);
  EXPECT_NEAR(At(p, "lip_inner_09").y() - At(p, "lip_outer_12").y(), 9, kRedLipTolerance_mm);
  // Profile: the nose tip well in front of the lips, the lips in front of the chin.
  EXPECT_GT(At(p, "pronasale").z() - At(p, "lip_mid_00").z(), 12);
  EXPECT_GT(At(p, "lip_mid_01").z(), At(p, "pogonion").z());
  // The rest posture is closed (thesis 1.2: rest = mouth closed).
  EXPECT_LE(Opening(p), 0.5);
}

TEST(VirtualSpeaker, HeadIsSlightlyAsymmetric) {
  // Mirror images of left points are near, not on, their right counterparts.
  const Posture p = Pose("rest");
  const Eigen::Vector3d mirror(-1, 1, 1);
  for (const char* base : {"zygion", "exocanthion", "cheek_%_13", "jaw_%_05", "alare"}) {
    std::string l = base, r = base;
    if (l.find('%') == std::string::npos) {
      l += "_l";
      r += "_r";
    } else {
      l.replace(l.find('%'), 1, "l");
      r.replace(r.find('%'), 1, "r");
    }
    const double d = (At(p, l).cwiseProduct(mirror) - At(p, r)).norm();
    EXPECT_LT(d, 3.0) << base;
  }
  double total = 0;
  for (const char* b : {"zygion", "exocanthion", "alare"}) {
    total +=
        (At(p, std::string(b) + "_l").cwiseProduct(mirror) - At(p, std::string(b) + "_r")).norm();
  }
  EXPECT_GT(total, 0.1);
}

TEST(VirtualSpeaker, MeshIsAClosedOutwardSurfaceWithMaterials) {
  const Mesh& m = Speaker().rest_mesh();
  ASSERT_EQ(m.materials.size(), m.triangles.size());
  EXPECT_GT(m.vertices.cols(), 3000);
  std::map<std::pair<int, int>, int> directed;
  for (const auto& t : m.triangles) {
    for (int k = 0; k < 3; ++k) {
      ASSERT_GE(t[k], 0);
      ASSERT_LT(t[k], m.vertices.cols());
      ++directed[{t[k], t[(k + 1) % 3]}];
    }
  }
  // Counter-clockwise seen from outside: every edge of the skin, lips, mouth and eyes is used
  // once in each direction (only the teeth are open surfaces).
  std::set<int> teeth_vertices;
  for (size_t i = 0; i < m.triangles.size(); ++i) {
    if (m.materials[i] == Material::kTeeth)
      for (int v : m.triangles[i]) teeth_vertices.insert(v);
  }
  for (const auto& [edge, n] : directed) {
    EXPECT_EQ(n, 1);
    if (!directed.count({edge.second, edge.first})) {
      EXPECT_TRUE(teeth_vertices.count(edge.first));
    }
  }
  double volume = 0;
  std::set<Material> used;
  for (size_t i = 0; i < m.triangles.size(); ++i) {
    const auto& t = m.triangles[i];
    used.insert(m.materials[i]);
    if (m.materials[i] == Material::kTeeth) continue;
    volume += m.vertices.col(t[0]).dot(m.vertices.col(t[1]).cross(m.vertices.col(t[2]))) / 6;
  }
  // A head and neck of a few litres, positive when the triangles face outward.
  EXPECT_GT(volume, 3.0e6);
  EXPECT_LT(volume, 7.0e6);
  for (Material mat :
       {Material::kSkin, Material::kLip, Material::kMouth, Material::kTeeth, Material::kSclera,
        Material::kIris, Material::kPupil, Material::kNostril, Material::kBrow, Material::kHair}) {
    EXPECT_TRUE(used.count(mat)) << static_cast<int>(mat);
  }
}

TEST(VirtualSpeaker, BeadsLieOnTheSkinInEveryPosture) {
  const auto& pts = Speaker().points();
  for (const char* v : {"rest", "a", "u"}) {
    const Posture p = Pose(v, 3);
    double worst = 0;
    std::string worst_name;
    for (size_t i = 0; i < pts.size(); ++i) {
      if (!Has(pts[i], grp::kBead)) continue;
      const Vector3d q = p.points.col(static_cast<Eigen::Index>(i));
      double best = 1e30;
      for (size_t t = 0; t < p.mesh.triangles.size(); ++t) {
        const auto& tr = p.mesh.triangles[t];
        const Vector3d a = p.mesh.vertices.col(tr[0]);
        if ((a - q).squaredNorm() > 400) continue;
        best = std::min(best, PointTriangleDistance(q, a, p.mesh.vertices.col(tr[1]),
                                                    p.mesh.vertices.col(tr[2])));
      }
      if (best > worst) worst = best, worst_name = pts[i].name;
    }
    EXPECT_LT(worst, 0.5) << v << ": " << worst_name;
  }
}

TEST(VirtualSpeaker, MeshLipsFollowTheLipPoints) {
  // The lip points of the middle of the mouth and the corners are mesh vertices; the others
  // lie between mesh columns.
  for (const char* v : {"a", "u", "ibi"}) {
    const Posture p = Pose(v, 5);
    for (const char* name : {"lip_outer_00", "lip_outer_04", "lip_outer_08", "lip_outer_12",
                             "lip_inner_03", "lip_inner_09", "lip_mid_00", "lip_mid_01"}) {
      const Vector3d q = At(p, name);
      const double d = (p.mesh.vertices.colwise() - q).colwise().norm().minCoeff();
      EXPECT_LT(d, 1e-6) << v << " " << name;
    }
    for (int k = 0; k < 16; ++k) {
      const std::string name = (k < 10 ? "lip_outer_0" : "lip_outer_") + std::to_string(k);
      const double d = (p.mesh.vertices.colwise() - At(p, name)).colwise().norm().minCoeff();
      EXPECT_LT(d, 1.5) << v << " " << name;
    }
  }
}

TEST(VirtualSpeaker, NormalsAreUnitAndOutward) {
  const Posture p = Pose("rest");
  for (Eigen::Index i = 0; i < p.normals.cols(); ++i) {
    EXPECT_NEAR(p.normals.col(i).norm(), 1.0, kDoubleRounding);
  }
  EXPECT_GT(At(p, "pronasale").z(), 0);
  const auto n = [&](std::string_view name) { return Vector3d(p.normals.col(Index(name))); };
  EXPECT_GT(n("forehead_c").z(), 0.8);
  EXPECT_GT(n("lip_mid_00").z(), 0.7);
  EXPECT_GT(n("pogonion").z(), 0.7);
  EXPECT_LT(n("under_chin_07").y(), -0.5);  // under the chin the skin faces down
  EXPECT_GT(n("temple_l").x(), 0.5);
  EXPECT_LT(n("temple_r").x(), -0.5);
  EXPECT_GT(n("throat_12").z(), 0.7);
}

// --- Articulation ----------------------------------------------------------------------------

TEST(VirtualSpeaker, JawOpeningLowersTheLowerIncisors) {
  const double rest = At(Pose("rest"), "LT").y();
  const auto drop = [&](const char* v) { return rest - At(Pose(v), "LT").y(); };
  EXPECT_GE(drop("a"), 12);  // docs/SPEAKER.md: LT lowering up to 15 mm for [a]
  EXPECT_LE(drop("a"), 16);
  for (const char* v : {"i", "u", "y"}) EXPECT_LE(drop(v), 4) << v;
  // Vowel heights: close < close-mid < open-mid < open.
  EXPECT_LT(drop("i"), drop("e"));
  EXPECT_LT(drop("e"), drop("E"));
  EXPECT_LT(drop("E"), drop("a"));
  EXPECT_LT(drop("u"), drop("o"));
  EXPECT_LT(drop("o"), drop("O"));
  // LT moves rigidly with the jaw: its distance to the condyle does not change.
  const Vector3d pivot(0, 20, -85);
  const auto radius = [&](const char* v) {
    const Vector3d q = At(Pose(v), "LT");
    return std::hypot(q.y() - pivot.y(), q.z() - pivot.z());
  };
  EXPECT_NEAR(radius("a"), radius("rest"), kCondylarGlide_mm);  // the condylar glide adds a few mm
}

TEST(VirtualSpeaker, SpreadingAndRoundingSetTheLipWidth) {
  EXPECT_GT(MouthWidth(Pose("i")), 50);  // docs/SPEAKER.md: 55 spread, 30 rounded
  EXPECT_LT(MouthWidth(Pose("u")), 35);
  EXPECT_LT(MouthWidth(Pose("y")), 35);
  // Rounding protrudes the lips by up to about 8 mm.
  const double protrusion = At(Pose("u"), "lip_mid_00").z() - At(Pose("rest"), "lip_mid_00").z();
  EXPECT_GT(protrusion, 5);
  EXPECT_LT(protrusion, 9.5);
  // [a] opens the lips by 15-20 mm, [i] a little.
  EXPECT_GT(Opening(Pose("a")), 14);
  EXPECT_LT(Opening(Pose("a")), 22);
  EXPECT_GT(Opening(Pose("i")), 2);
}

TEST(VirtualSpeaker, BilabialsCloseTheLipsWithoutInterpenetration) {
  for (const char* v : {"aba", "apa", "ama", "ibi", "ipi", "imi", "ubu", "upu", "umu"}) {
    for (std::uint64_t token : {0u, 1u, 2u, 3u}) {
      const Posture p = Pose(v, token);
      EXPECT_LE(Opening(p), 0.5) << v << " token " << token;
      for (const auto& [up, lo] : InnerPairs()) {
        EXPECT_GE(At(p, up).y() - At(p, lo).y(), -1e-9) << v << " " << up;
      }
    }
  }
}

TEST(VirtualSpeaker, LipsNeverCrossInAnyViseme) {
  const auto visemes = ThesisVisemes();
  for (size_t k = 0; k < visemes.size(); ++k) {
    const Posture p = Pose(visemes[k], k + 1);
    for (const auto& [up, lo] : InnerPairs()) {
      EXPECT_GE(At(p, up).y() - At(p, lo).y(), -1e-9) << visemes[k] << " " << up;
    }
  }
}

TEST(VirtualSpeaker, LabiodentalsTuckTheLowerLipUnderTheUpperIncisors) {
  // [f v]: the lower lip's inner edge comes to the upper incisors' edge (the origin).
  for (const char* v : {"afa", "ava", "ifi", "ufu"}) {
    const Vector3d q = At(Pose(v), "lip_inner_09");
    EXPECT_LT(q.norm(), 6) << v;
    EXPECT_GT(q.y(), -1.5) << v;
  }
  EXPECT_GT(At(Pose("a"), "lip_inner_09").norm(), 12);
  // With the jaw slightly retracted (docs/SPEAKER.md, "The speaker's targets").
  EXPECT_LT(TargetOf("afa").jaw_protrusion_mm, 0);
}

TEST(VirtualSpeaker, RigidPointsDoNotMoveWithAnyControl) {
  const Posture rest = Speaker().Articulate(Controls{});
  const auto& pts = Speaker().points();
  const double extremes[8][2] = {{0, 15}, {-3, 3}, {-1, 1}, {0, 5},
                                 {-5, 8}, {-3, 3}, {0, 1},  {-6, 6}};
  for (int which = 0; which < 8; ++which) {
    for (double v : extremes[which]) {
      for (std::uint64_t token : {0u, 11u}) {
        const Posture p = Speaker().Articulate(Vary(which, v), token);
        for (size_t i = 0; i < pts.size(); ++i) {
          if (!Has(pts[i], grp::kRigid) && !Has(pts[i], grp::kUpperIncisors)) continue;
          const auto c = static_cast<Eigen::Index>(i);
          EXPECT_LT((p.points.col(c) - rest.points.col(c)).norm(), 1e-12)
              << pts[i].name << " control " << which << " = " << v;
        }
      }
    }
  }
}

TEST(VirtualSpeaker, EachControlMovesItsRegion) {
  const Posture rest = Speaker().Articulate(Controls{});
  const auto moved = [&](const Controls& c, const char* name) {
    return Vector3d(At(Speaker().Articulate(c), name) - At(rest, name));
  };
  // Smile: corners and cheeks up and back.
  Controls smile;
  smile.smile = 1;
  EXPECT_GT(moved(smile, "lip_outer_08").y(), 2.5);
  EXPECT_LT(moved(smile, "lip_outer_08").z(), -1);
  EXPECT_GT(moved(smile, "cheek_l_13").y(), 1.5);
  EXPECT_LT(moved(smile, "lip_mid_01").norm(), 1.5);
  // Larynx: the throat beads follow it, the lips do not.
  Controls larynx;
  larynx.larynx_mm = 5;
  EXPECT_GT(moved(larynx, "throat_12").y(), 3.5);
  EXPECT_LT(moved(larynx, "lip_mid_00").norm(), 1e-9);
  // Jaw protrusion: LT and the chin forward.
  Controls prot;
  prot.jaw_protrusion_mm = 2;
  EXPECT_NEAR(moved(prot, "LT").z(), 2 * 0.97, kProtrusionShareTolerance_mm);
  EXPECT_GT(moved(prot, "pogonion").z(), 1.7);
  EXPECT_LT(moved(prot, "nasion").norm(), 1e-12);
  // Upper and lower lip raising.
  // Upper and lower lip raising move the vermilion borders by 85 % and 70 % of the raise, less
  // the relief of the rest compression of the closed lips (0.8 and 1.2 mm, a fifth of which
  // shows at the border) once they part.
  Controls up;
  up.upper_lip_raise_mm = 2;
  EXPECT_NEAR(moved(up, "lip_outer_04").y(), 2 * 0.85 - 0.2 * 0.8, kLipRaiseShareTolerance_mm);
  Controls down;
  down.lower_lip_raise_mm = -3;
  EXPECT_NEAR(moved(down, "lip_outer_12").y(), -3 * 0.7 + 0.2 * 1.2, kLipRaiseShareTolerance_mm);
}

TEST(VirtualSpeaker, ArticulationIsNonlinear) {
  // Lip contact saturates the lower-lip raise: once the lips touch, the contact line moves by
  // the upper lip's share (40 %) of any further raise; apart, the inner edge follows it fully.
  Controls c;
  c.jaw_open_deg = 5;
  const auto inner_lower = [&](double raise) {
    c.lower_lip_raise_mm = raise;
    return At(Speaker().Articulate(c), "lip_inner_09").y();
  };
  EXPECT_NEAR(inner_lower(2) - inner_lower(0), 2.0, kContactTolerance_mm);   // open: free
  EXPECT_NEAR(inner_lower(10) - inner_lower(8), 0.8, kContactTolerance_mm);  // closed: compressed
  // Rounding narrows the mouth faster and faster (W = 50 − 13ρ − 7ρ² mm).
  const double w0 = MouthWidth(Speaker().Articulate(Vary(2, 0)));
  const double half = w0 - MouthWidth(Speaker().Articulate(Vary(2, 0.5)));
  const double full = w0 - MouthWidth(Speaker().Articulate(Vary(2, 1)));
  EXPECT_NEAR(half / full, (6.5 + 1.75) / 20, kRoundingRatioTolerance);
  // Superposition fails. From an open jaw (8°, lips apart), closing the jaw to 2° raises the
  // lower lip's free edge by about 1.6 mm/° × 6° ≈ 9.6 mm and a 10 mm lower-lip raise by
  // 10 mm, neither closing the lips; together they would overlap by about 9 mm, so the lips
  // meet and the contact line rises only by the upper lip's share of it: 5 mm less than the
  // sum.
  Controls open, jaw_up, lip_up, both;
  open.jaw_open_deg = 8;
  jaw_up.jaw_open_deg = 2;
  lip_up.jaw_open_deg = 8;
  lip_up.lower_lip_raise_mm = 10;
  both.jaw_open_deg = 2;
  both.lower_lip_raise_mm = 10;
  const auto lower_edge = [](const Controls& k) {
    return At(Speaker().Articulate(k), "lip_inner_09").y();
  };
  const double base = lower_edge(open);
  const double sum = (lower_edge(jaw_up) - base) + (lower_edge(lip_up) - base);
  EXPECT_LT(lower_edge(both) - base, sum - 3);
}

TEST(VirtualSpeaker, IsDeterministicForASeed) {
  const VirtualSpeaker a(42), b(42), c(43);
  const Controls k = TargetOf("aSa");
  const Posture pa = a.Articulate(k, 9), pb = b.Articulate(k, 9);
  EXPECT_EQ(pa.points, pb.points);
  EXPECT_EQ(pa.normals, pb.normals);
  EXPECT_EQ(pa.mesh.vertices, pb.mesh.vertices);
  EXPECT_EQ(a.rest_mesh().triangles, b.rest_mesh().triangles);
  ASSERT_EQ(a.points().size(), c.points().size());
  const Posture pc = c.Articulate(k, 9);
  const double moved = (pa.points - pc.points).colwise().norm().maxCoeff();
  EXPECT_GT(moved, 0.1);  // another speaker: other jitter and asymmetry
  EXPECT_LT(moved, 5);
}

TEST(VirtualSpeaker, TokenVariabilityIsSmallAndSmooth) {
  const Posture canon = Pose("a");
  double near = 0, far = 0;
  for (std::uint64_t token = 1; token <= 8; ++token) {
    const Posture p = Pose("a", token);
    const Eigen::RowVectorXd d = (p.points - canon.points).colwise().norm();
    const double rms = std::sqrt(d.squaredNorm() / static_cast<double>(d.size()));
    EXPECT_GT(rms, 0.1) << token;
    EXPECT_LT(rms, 1.0) << token;
    EXPECT_LT(d.maxCoeff(), 3.0) << token;
    // Spatially smooth: beads 3.5 mm apart deviate much more alike than beads far apart.
    const auto dev = [&](const std::string& name) {
      return Vector3d(At(p, name) - At(canon, name));
    };
    for (int k = 0; k < 9; ++k) {
      const std::string kk = "0" + std::to_string(k);
      near += (dev("upper_lip_ring1_" + kk) - dev("upper_lip_ring2_" + kk)).norm();
      far += (dev("upper_lip_ring1_" + kk) - dev("throat_" + kk)).norm();
    }
  }
  EXPECT_LT(near, 0.6 * far);
  EXPECT_FALSE(Pose("a", 1).points.isApprox(Pose("a", 2).points));
}

// --- The linear-model check of the 68 visemes (thesis section 1.6.1) -------------------------

TEST(VirtualSpeaker, SevenComponentsExplainMostButNotAllOfTheVisemes) {
  const auto visemes = ThesisVisemes();
  ASSERT_EQ(visemes.size(), 68u);
  const Eigen::Index n = static_cast<Eigen::Index>(Speaker().points().size());
  Eigen::MatrixXd x(68, 3 * n);
  for (size_t k = 0; k < visemes.size(); ++k) {
    const Posture p = Pose(visemes[k], k + 1);
    x.row(static_cast<Eigen::Index>(k)) = p.points.reshaped().transpose();
  }
  const Eigen::MatrixXd centred = x.rowwise() - x.colwise().mean();
  const Eigen::BDCSVD<Eigen::MatrixXd> svd(centred, Eigen::ComputeThinV);
  const Eigen::VectorXd s2 = svd.singularValues().array().square();
  const double explained = s2.head(7).sum() / s2.sum();
  const Eigen::MatrixXd v7 = svd.matrixV().leftCols(7);
  const Eigen::MatrixXd residual = centred - centred * v7 * v7.transpose();
  std::vector<double> rms(68);
  for (int k = 0; k < 68; ++k)
    rms[k] = std::sqrt(residual.row(k).squaredNorm() / static_cast<double>(n));
  std::vector<double> sorted = rms;
  std::sort(sorted.begin(), sorted.end());
  const double median = 0.5 * (sorted[33] + sorted[34]);
  std::cout << "[ speaker ] 7 PCs explain " << 100 * explained << " %; per-viseme RMS residual "
            << "median " << median << " mm, max " << sorted.back() << " mm\n";
  EXPECT_GT(explained, 0.93);  // thesis table 1.1: 93-97 % for real speakers
  EXPECT_LT(explained, 0.99);  // ... but not a linear world
  EXPECT_GT(median, 0.2);      // thesis 1.6.1: median modelling error about 0.5 mm
  EXPECT_LT(median, 0.6);
  EXPECT_LT(sorted.back(), 1.0);  // every viseme below 1 mm
}

}  // namespace
}  // namespace plavis::speaker
