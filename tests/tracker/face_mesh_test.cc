// Tests of the model's face mesh (tracker/model/face_mesh.h): the Delaunay triangulation of
// the unwrapped points, the mouth opening, the border erosion, orientation and the mesh.tsv
// file.

#include "tracker/model/face_mesh.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <fstream>
#include <map>
#include <numbers>
#include <set>

#include "core/error.h"
#include "tests/test_util.h"

namespace plavis::tracker {
namespace {

constexpr double kRadius = 80;  // mm, the synthetic head's cylinder, axis at x = 0, z = -80

/// A point on the cylinder at arc length u (mm) from the front and height y.
Eigen::Vector3d OnCylinder(double u, double y) {
  const double theta = u / kRadius;
  return {kRadius * std::sin(theta), y, kRadius * std::cos(theta) - kRadius};
}

/// A model with no parameters whose mean is the given points (the mesh only needs X0).
ShapeModel ModelOf(const std::vector<std::pair<ModelPoint, Eigen::Vector3d>>& points) {
  std::vector<ModelPoint> pts;
  Eigen::VectorXd mean(3 * static_cast<Eigen::Index>(points.size()));
  for (std::size_t i = 0; i < points.size(); ++i) {
    pts.push_back(points[i].first);
    mean.segment<3>(3 * static_cast<Eigen::Index>(i)) = points[i].second;
  }
  return ShapeModel(pts, mean, Eigen::MatrixXd::Zero(mean.size(), 1), {"p"});
}

/// A 7 × 7 grid, 10 mm apart on the cylinder: interior points jittered by up to 0.3 mm so that
/// no four points are cocircular, border points bowed outwards by up to 0.3 mm so that all 24
/// are vertices of a strictly convex hull; plus LT and the upper incisors inside it.
std::vector<std::pair<ModelPoint, Eigen::Vector3d>> Grid() {
  std::vector<std::pair<ModelPoint, Eigen::Vector3d>> out;
  const auto bow = [](int s) { return 0.3 * (9.0 - s * s) / 9.0; };
  for (int r = 0; r < 7; ++r) {
    for (int c = 0; c < 7; ++c) {
      double u = 10.0 * (c - 3), y = 10.0 * (r - 3);
      if (r > 0 && r < 6 && c > 0 && c < 6) {
        u += 0.3 * std::sin(1.7 * r + 2.3 * c);
        y += 0.3 * std::cos(2.9 * r + 1.1 * c);
      }
      if (r == 0) y -= bow(c - 3);
      if (r == 6) y += bow(c - 3);
      if (c == 0) u -= bow(r - 3);
      if (c == 6) u += bow(r - 3);
      out.push_back({{"g" + std::to_string(r) + std::to_string(c), {"bead"}}, OnCylinder(u, y)});
    }
  }
  out.push_back({{"LT", {"LT"}}, {0, -2, -5}});
  out.push_back({{"upper_incisors", {"upper_incisors"}}, {0, 2, -5}});
  return out;
}

std::map<std::pair<int, int>, int> EdgeUses(const FaceMesh& mesh) {
  std::map<std::pair<int, int>, int> uses;
  for (const auto& t : mesh.triangles) {
    for (int e = 0; e < 3; ++e) {
      const int a = t[e], b = t[(e + 1) % 3];
      ++uses[{std::min(a, b), std::max(a, b)}];
    }
  }
  return uses;
}

/// Every triangle's normal (b − a) × (c − a) points away from the cylinder's axis.
void ExpectOutward(const ShapeModel& model, const FaceMesh& mesh) {
  const Eigen::Matrix3Xd x = model.SynthesizePoints(Eigen::VectorXd::Zero(1));
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d a = x.col(t[0]), b = x.col(t[1]), c = x.col(t[2]);
    const Eigen::Vector3d normal = (b - a).cross(c - a);
    Eigen::Vector3d radial = (a + b + c) / 3 - Eigen::Vector3d(0, 0, -kRadius);
    radial.y() = 0;
    EXPECT_GT(normal.dot(radial), 0) << t[0] << " " << t[1] << " " << t[2];
  }
}

TEST(FaceMesh, GridGivesTwoTrianglesPerCellOutwardAndSkipsTheIncisors) {
  const ShapeModel model = ModelOf(Grid());
  const FaceMesh mesh = BuildFaceMesh(model);
  // Any triangulation of n points, h of them on a strictly convex hull, has 2n − 2 − h
  // triangles: 98 − 2 − 24 = 72 (the grid's 6 × 6 cells cut in two), and E = (3F + h) / 2 =
  // 120 edges, the h = 24 hull edges on the border.
  EXPECT_EQ(mesh.triangles.size(), 72u);
  const auto uses = EdgeUses(mesh);
  EXPECT_EQ(uses.size(), 120u);
  int border = 0;
  for (const auto& [edge, n] : uses) {
    EXPECT_LE(n, 2);
    border += n == 1;
  }
  EXPECT_EQ(border, 24);
  for (const auto& t : mesh.triangles) {
    for (const int v : t) EXPECT_LT(v, 49) << "LT or the upper incisors in the mesh";
  }
  ExpectOutward(model, mesh);
}

TEST(FaceMesh, ExactGridWithCollinearBordersAndCocircularCells) {
  // The degenerate case of Delaunay: rows and columns exactly collinear, every cell's four
  // corners on one circle. Still a triangulation of the 6 × 6 cells (2 per cell, whichever
  // diagonal), with no zero-area triangle.
  std::vector<std::pair<ModelPoint, Eigen::Vector3d>> points;
  for (int r = 0; r < 7; ++r) {
    for (int c = 0; c < 7; ++c) {
      points.push_back({{"g" + std::to_string(r) + std::to_string(c), {"bead"}},
                        OnCylinder(10.0 * (c - 3), 10.0 * (r - 3))});
    }
  }
  const ShapeModel model = ModelOf(points);
  const FaceMesh mesh = BuildFaceMesh(model);
  EXPECT_EQ(mesh.triangles.size(), 72u);
  for (const auto& [edge, n] : EdgeUses(mesh)) EXPECT_LE(n, 2);
  ExpectOutward(model, mesh);
}

TEST(FaceMesh, FarPointOnTheBorderIsErodedAway) {
  auto points = Grid();
  // 60 mm beyond the grid's corner: its triangles have border edges of ≥ 60 mm, far above
  // 2.5 × the median edge (10 mm).
  points.push_back({{"far", {"bead"}}, OnCylinder(30 + 45, 30 + 40)});
  const ShapeModel model = ModelOf(points);
  const FaceMesh mesh = BuildFaceMesh(model);
  EXPECT_EQ(mesh.triangles.size(), 72u);
  const int far = model.PointIndex("far");
  for (const auto& t : mesh.triangles) {
    for (const int v : t) EXPECT_NE(v, far);
  }
  FaceMeshOptions loose;
  loose.max_border_edge_factor = 20;  // 200 mm: keeps them
  EXPECT_GT(BuildFaceMesh(model, loose).triangles.size(), 72u);
  FaceMeshOptions bad;
  bad.max_border_edge_factor = 1;
  EXPECT_THROW(BuildFaceMesh(model, bad), core::InputError);
}

/// A mouth: an outer and an inner lip contour (ellipses of 8 points, 40 × 20 and 30 × 8 mm)
/// inside a ring of 16 skin beads; the corners (u = ±15 on the inner, ±20 on the outer
/// contour) belong to both lips.
std::vector<std::pair<ModelPoint, Eigen::Vector3d>> Mouth() {
  std::vector<std::pair<ModelPoint, Eigen::Vector3d>> out;
  const auto ring = [&](const std::string& prefix, int n, double a, double b, bool lips) {
    for (int k = 0; k < n; ++k) {
      // From the right corner (u = −a) over the top (upper lip) and back along the bottom.
      const double phi = std::numbers::pi - 2 * std::numbers::pi * k / n;
      const double u = a * std::cos(phi), y = b * std::sin(phi);
      std::vector<std::string> groups = {"bead"};
      if (lips) {
        groups = {"lips"};
        if (k == 0 || 2 * k == n) {
          groups.insert(groups.end(), {"upper_lip", "lower_lip"});
        } else {
          groups.push_back(2 * k < n ? "upper_lip" : "lower_lip");
        }
      }
      const std::string name = prefix + (k < 10 ? "0" : "") + std::to_string(k);
      out.push_back({{name, groups}, OnCylinder(u, y)});
    }
  };
  ring("lip_inner_", 8, 15, 4, true);
  ring("lip_outer_", 8, 20, 10, true);
  ring("skin_", 16, 32, 22, false);
  return out;
}

TEST(FaceMesh, MouthOpeningHasNoTriangleAndTheLipsAreKept) {
  const ShapeModel model = ModelOf(Mouth());
  const FaceMesh mesh = BuildFaceMesh(model);
  // 32 vertices; Delaunay covers the convex hull (the skin ring, 16 border edges):
  // F = 2V − 2 − B = 62 − 16 = 46; the inner contour, a convex octagon with no point inside,
  // is covered by 8 − 2 = 6 of them, removed: 40 triangles, the mouth a hole of 8 edges.
  EXPECT_EQ(mesh.triangles.size(), 40u);
  int border = 0;
  for (const auto& [edge, n] : EdgeUses(mesh)) border += n == 1;
  EXPECT_EQ(border, 16 + 8);
  ExpectOutward(model, mesh);
  FaceMeshOptions no_cut;
  no_cut.inner_lip_prefix = "none_";
  EXPECT_EQ(BuildFaceMesh(model, no_cut).triangles.size(), 46u);
}

TEST(FaceMesh, SavedFileReadsBackAndMissingFileIsBuilt) {
  testing::TempDir dir;
  const ShapeModel model = ModelOf(Grid());
  const FaceMesh mesh = BuildFaceMesh(model);
  EXPECT_EQ(LoadFaceMesh(dir.path(), model).triangles, mesh.triangles);  // no mesh.tsv yet
  FaceMesh one;
  one.triangles = {{0, 1, 7}, {1, 8, 7}};
  SaveFaceMesh(one, model, dir / "mesh.tsv");
  std::ifstream in(dir / "mesh.tsv");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text, "i\tj\tk\n0\t1\t7\n1\t8\t7\n");
  EXPECT_EQ(LoadFaceMesh(dir.path(), model).triangles, one.triangles);
}

TEST(FaceMesh, BadFilesNameFileLineAndColumn) {
  testing::TempDir dir;
  const ShapeModel model = ModelOf(Grid());  // 51 points
  const auto message = [&](const std::string& text) {
    testing::WriteText(dir / "mesh.tsv", text);
    try {
      ReadFaceMesh(dir / "mesh.tsv", model);
    } catch (const core::InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string file = (dir / "mesh.tsv").string();
  EXPECT_EQ(message("i\tj\tk\n0\t1\t51\n"),
            file + ":2: column 'k': '51' is not a point index in [0, 51)");
  EXPECT_EQ(message("i\tj\tk\n0\t1\n"), file + ":2: 2 fields, expected 3 (i, j, k)");
  EXPECT_EQ(message("a\tj\tk\n"), file + ":1: column 'a': unknown header column; expected i, j, k");
  EXPECT_EQ(message("i\tj\tk\n3\t3\t4\n"), file + ":2: a triangle needs three different points");
  FaceMesh bad;
  bad.triangles = {{0, 1, 99}};
  EXPECT_THROW(SaveFaceMesh(bad, model, dir / "out.tsv"), core::InputError);
}

}  // namespace
}  // namespace plavis::tracker
