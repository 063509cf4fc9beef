#include "tracker/model/face_mesh.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <utility>

#include "core/atomic_output.h"
#include "core/error.h"
#include "core/line_reader.h"
#include "core/text.h"
#include "tracker/model/point_groups.h"

namespace plavis::tracker {
namespace fs = std::filesystem;

namespace {

using Edge = std::pair<int, int>;
Edge Key(int a, int b) { return a < b ? Edge{a, b} : Edge{b, a}; }

double Cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  return (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
}

/// A triangle of the Bowyer-Watson triangulation with its circumcircle.
struct Cell {
  std::array<int, 3> v;
  Eigen::Vector2d centre;
  double radius2;
};

Cell MakeCell(const std::vector<Eigen::Vector2d>& p, int a, int b, int c) {
  // Circumcentre from the perpendicular bisectors, relative to p[a] for accuracy.
  const Eigen::Vector2d ab = p[b] - p[a], ac = p[c] - p[a];
  const double d = 2 * (ab.x() * ac.y() - ab.y() * ac.x());
  const double ab2 = ab.squaredNorm(), ac2 = ac.squaredNorm();
  if (std::abs(d) <= 1e-12 * std::sqrt(ab2 * ac2)) {
    // Collinear (a point on the line of a hull edge): a circle through infinity, so that the
    // next point inserted removes the cell; one left at the end is dropped by the caller.
    return Cell{{a, b, c}, p[a], std::numeric_limits<double>::infinity()};
  }
  const Eigen::Vector2d rel((ac.y() * ab2 - ab.y() * ac2) / d, (ab.x() * ac2 - ac.x() * ab2) / d);
  return Cell{{a, b, c}, p[a] + rel, rel.squaredNorm()};
}

/// Delaunay triangulation of distinct 2D points by Bowyer-Watson (insert each point, remove
/// the triangles whose circumcircle contains it, re-triangulate the cavity from the point),
/// inside a super-triangle whose triangles are dropped at the end. O(n²), enough for the few
/// hundred points of a face. Triangles come out counter-clockwise.
std::vector<std::array<int, 3>> Delaunay(std::vector<Eigen::Vector2d> p) {
  const int n = static_cast<int>(p.size());
  Eigen::Vector2d lo = p[0], hi = p[0];
  for (const auto& q : p) lo = lo.cwiseMin(q), hi = hi.cwiseMax(q);
  const Eigen::Vector2d mid = (lo + hi) / 2;
  const double span = std::max((hi - lo).maxCoeff(), 1.0) * 100;
  p.emplace_back(mid.x() - span, mid.y() - span);
  p.emplace_back(mid.x() + span, mid.y() - span);
  p.emplace_back(mid.x(), mid.y() + span);
  std::vector<Cell> cells = {MakeCell(p, n, n + 1, n + 2)};
  for (int i = 0; i < n; ++i) {
    std::map<Edge, int> cavity;  // edge → times seen among the removed triangles
    std::map<Edge, Edge> directed;
    std::vector<Cell> kept;
    kept.reserve(cells.size() + 2);
    for (const Cell& c : cells) {
      if ((p[i] - c.centre).squaredNorm() < c.radius2) {
        for (int e = 0; e < 3; ++e) {
          const int a = c.v[e], b = c.v[(e + 1) % 3];
          ++cavity[Key(a, b)];
          directed[Key(a, b)] = {a, b};
        }
      } else {
        kept.push_back(c);
      }
    }
    for (const auto& [edge, count] : cavity) {
      if (count != 1) continue;
      const auto [a, b] = directed[edge];  // counter-clockwise around the cavity
      kept.push_back(MakeCell(p, a, b, i));
    }
    cells = std::move(kept);
  }
  std::vector<std::array<int, 3>> out;
  for (const Cell& c : cells) {
    if (c.v[0] < n && c.v[1] < n && c.v[2] < n && std::isfinite(c.radius2)) out.push_back(c.v);
  }
  return out;
}

bool Crosses(const std::vector<Eigen::Vector2d>& p, int a, int b, int c, int d) {
  return Cross(p[a], p[b], p[c]) * Cross(p[a], p[b], p[d]) < 0 &&
         Cross(p[c], p[d], p[a]) * Cross(p[c], p[d], p[b]) < 0;
}

/// Makes the segment a-b an edge of the triangulation by flipping the edges that cross it
/// (Sloan's constrained-edge recovery): a crossing edge shared by two triangles whose union
/// is a convex quadrilateral is replaced by the quadrilateral's other diagonal, until no
/// edge crosses a-b. Returns false if that fails within the iteration budget (it does not
/// for a simple polygon's edges; the caller then leaves the triangulation as it is).
bool RecoverEdge(const std::vector<Eigen::Vector2d>& p, std::vector<std::array<int, 3>>& cells,
                 int a, int b) {
  for (int iteration = 0; iteration < 10000; ++iteration) {
    std::map<Edge, std::vector<std::size_t>> owners;
    for (std::size_t t = 0; t < cells.size(); ++t) {
      for (int e = 0; e < 3; ++e) owners[Key(cells[t][e], cells[t][(e + 1) % 3])].push_back(t);
    }
    if (owners.count(Key(a, b))) return true;
    bool flipped = false;
    for (const auto& [edge, ts] : owners) {
      // Named copies, not a structured binding: lambdas may not capture bindings before
      // C++20 compilers that implement P1091 (Clang 16), and the fuzz build uses Clang 14.
      const int c = edge.first, d = edge.second;
      if (ts.size() != 2 || c == a || c == b || d == a || d == b || !Crosses(p, a, b, c, d)) {
        continue;
      }
      const auto apex = [&](const std::array<int, 3>& t) {
        for (const int v : t) {
          if (v != c && v != d) return v;
        }
        return -1;
      };
      const int e = apex(cells[ts[0]]), f = apex(cells[ts[1]]);
      if (!Crosses(p, c, d, e, f)) continue;  // not convex: another crossing edge first
      std::array<int, 3> t1 = {e, f, c}, t2 = {f, e, d};
      if (Cross(p[t1[0]], p[t1[1]], p[t1[2]]) < 0) std::swap(t1[1], t1[2]);
      if (Cross(p[t2[0]], p[t2[1]], p[t2[2]]) < 0) std::swap(t2[1], t2[2]);
      cells[ts[0]] = t1;
      cells[ts[1]] = t2;
      flipped = true;
      break;
    }
    if (!flipped) return false;
  }
  return false;
}

bool InsidePolygon(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& q) {
  bool inside = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    if ((poly[i].y() > q.y()) != (poly[j].y() > q.y()) &&
        q.x() < poly[j].x() + (poly[i].x() - poly[j].x()) * (q.y() - poly[j].y()) /
                                  (poly[i].y() - poly[j].y())) {
      inside = !inside;
    }
  }
  return inside;
}

}  // namespace

void FaceMeshOptions::Check() const {
  if (!(max_border_edge_factor > 1) || !std::isfinite(max_border_edge_factor)) {
    throw core::InputError(
        core::Format("face mesh: max_border_edge_factor = %g, expected a finite number > 1",
                     max_border_edge_factor));
  }
}

namespace {

/// The model's surface points at the neutral posture: all but the incisors' (LT, upper
/// incisors).
struct Surface {
  Eigen::Matrix3Xd x0;       ///< every model point at α = 0
  std::vector<int> indices;  ///< model point index of each vertex
};

Surface SurfaceOf(const ShapeModel& model) {
  Surface s;
  s.x0 = model.SynthesizePoints(
      Eigen::VectorXd::Zero(static_cast<Eigen::Index>(model.parameter_names().size())));
  for (int i = 0; i < model.point_count(); ++i) {
    const ModelPoint& pt = model.points()[i];
    if (pt.InGroup(groups::kLowerIncisors) || pt.InGroup(groups::kUpperIncisors)) continue;
    s.indices.push_back(i);
  }
  const auto n = static_cast<Eigen::Index>(s.indices.size());
  if (n < 3) {
    throw core::InputError(core::Format(
        "face mesh: the model has %ld surface points (all but LT and upper_incisors), need 3",
        static_cast<long>(n)));
  }
  return s;
}

/// The surface unrolled onto the cylinder that fits it best: (ρ̄ θ, y) around the axis of
/// Kåsa's algebraic circle fit to (x, z), x² + z² + D x + E z + F = 0 in least squares.
std::vector<Eigen::Vector2d> Unroll(const Surface& s) {
  const auto n = static_cast<Eigen::Index>(s.indices.size());
  const Eigen::Matrix3Xd& x0 = s.x0;
  Eigen::MatrixXd a(n, 3);
  Eigen::VectorXd b(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const Eigen::Vector3d q = x0.col(s.indices[k]);
    a.row(k) << q.x(), q.z(), 1;
    b(k) = -(q.x() * q.x() + q.z() * q.z());
  }
  const Eigen::Vector3d def = a.colPivHouseholderQr().solve(b);
  const double xc = -def(0) / 2, zc = -def(1) / 2;
  double mean_radius = 0;
  for (const int i : s.indices) mean_radius += std::hypot(x0(0, i) - xc, x0(2, i) - zc);
  mean_radius /= static_cast<double>(n);
  std::vector<Eigen::Vector2d> flat(static_cast<std::size_t>(n));
  for (Eigen::Index k = 0; k < n; ++k) {
    const Eigen::Vector3d q = x0.col(s.indices[k]);
    flat[k] = {mean_radius * std::atan2(q.x() - xc, q.z() - zc), q.y()};
  }
  return flat;
}

/// The mouth: removes the triangles of lip points only whose centroid lies inside the inner lip
/// contour (the contour in the order of its names, its edges recovered in the triangulation).
/// This is the brief's rule (a vertex on the upper and one on the lower lip) extended to the
/// slivers made of a corner and two points of the same lip, which also lie in the opening; the
/// triangles on the red of the lips have a vertex on the outer contour and their centroid
/// outside the inner one.
void OpenMouth(const ShapeModel& model, const Surface& s, const std::vector<Eigen::Vector2d>& flat,
               const FaceMeshOptions& options, std::vector<std::array<int, 3>>& cells) {
  const auto n = static_cast<Eigen::Index>(s.indices.size());
  std::vector<std::pair<std::string, Eigen::Vector2d>> contour;
  for (Eigen::Index k = 0; k < n; ++k) {
    const std::string& name = model.points()[s.indices[k]].name;
    if (name.rfind(options.inner_lip_prefix, 0) == 0) contour.emplace_back(name, flat[k]);
  }
  std::sort(contour.begin(), contour.end(),
            [](const auto& l, const auto& r) { return l.first < r.first; });
  std::vector<Eigen::Vector2d> polygon;
  for (const auto& c : contour) polygon.push_back(c.second);
  if (polygon.size() < 3) return;
  // The contour's edges first, so that every triangle is wholly inside or outside it.
  std::vector<int> order;
  for (const auto& c : contour) {
    for (Eigen::Index k = 0; k < n; ++k) {
      if (model.points()[s.indices[k]].name == c.first) order.push_back(static_cast<int>(k));
    }
  }
  for (std::size_t k = 0; k < order.size(); ++k) {
    RecoverEdge(flat, cells, order[k], order[(k + 1) % order.size()]);
  }
  std::erase_if(cells, [&](const std::array<int, 3>& t) {
    for (const int k : t) {
      if (!model.points()[s.indices[k]].InGroup(groups::kLips)) return false;
    }
    const Eigen::Vector2d centroid = (flat[t[0]] + flat[t[1]] + flat[t[2]]) / 3;
    return InsidePolygon(polygon, centroid);
  });
}

/// Erodes the over-long border triangles: those with a border edge longer than
/// max_border_edge_factor × the median edge, until none is left.
void ErodeBorder(const Surface& s, double max_border_edge_factor,
                 std::vector<std::array<int, 3>>& cells) {
  const auto length = [&](int i, int j) {
    return (s.x0.col(s.indices[i]) - s.x0.col(s.indices[j])).norm();
  };
  std::vector<double> lengths;
  {
    std::map<Edge, double> unique;
    for (const auto& t : cells) {
      for (int e = 0; e < 3; ++e) unique[Key(t[e], t[(e + 1) % 3])] = length(t[e], t[(e + 1) % 3]);
    }
    for (const auto& [edge, l] : unique) lengths.push_back(l);
  }
  std::nth_element(lengths.begin(), lengths.begin() + lengths.size() / 2, lengths.end());
  const double limit = max_border_edge_factor * lengths[lengths.size() / 2];
  for (bool changed = true; changed;) {
    changed = false;
    std::map<Edge, int> uses;
    for (const auto& t : cells) {
      for (int e = 0; e < 3; ++e) ++uses[Key(t[e], t[(e + 1) % 3])];
    }
    const auto before = cells.size();
    std::erase_if(cells, [&](const std::array<int, 3>& t) {
      for (int e = 0; e < 3; ++e) {
        const int i = t[e], j = t[(e + 1) % 3];
        if (uses[Key(i, j)] == 1 && length(i, j) > limit) return true;
      }
      return false;
    });
    changed = cells.size() != before;
  }
}

}  // namespace

FaceMesh BuildFaceMesh(const ShapeModel& model, const FaceMeshOptions& options) {
  options.Check();
  const Surface surface = SurfaceOf(model);
  const std::vector<Eigen::Vector2d> flat = Unroll(surface);
  std::vector<std::array<int, 3>> cells = Delaunay(flat);
  OpenMouth(model, surface, flat, options, cells);
  ErodeBorder(surface, options.max_border_edge_factor, cells);

  // Counter-clockwise in (ρ̄ θ, y) is counter-clockwise seen from outside the cylinder:
  // θ grows towards +x on the face, so (θ, y) is (x, y) as seen from +z.
  FaceMesh mesh;
  for (auto t : cells) {
    if (Cross(flat[t[0]], flat[t[1]], flat[t[2]]) < 0) std::swap(t[1], t[2]);
    mesh.triangles.push_back({surface.indices[t[0]], surface.indices[t[1]], surface.indices[t[2]]});
  }
  std::sort(mesh.triangles.begin(), mesh.triangles.end());
  return mesh;
}

void SaveFaceMesh(const FaceMesh& mesh, const ShapeModel& model, const fs::path& path) {
  std::string text = "i\tj\tk\n";
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    for (int e = 0; e < 3; ++e) {
      const int v = mesh.triangles[t][e];
      if (v < 0 || v >= model.point_count()) {
        throw core::InputError(core::Format("%s: triangle %zu: point index %d out of [0, %d)",
                                            path.string().c_str(), t + 1, v, model.point_count()));
      }
      text += std::to_string(v) + (e < 2 ? "\t" : "\n");
    }
  }
  core::WriteFileAtomically(path, text);
}

FaceMesh ReadFaceMesh(const fs::path& path, const ShapeModel& model) {
  const std::string file = path.string();
  core::LineReader reader(file);
  core::FieldSplitter splitter(core::Delimiter::kTab);
  std::vector<std::string_view> fields;
  std::string error;
  static constexpr const char* kColumns[3] = {"i", "j", "k"};
  FaceMesh mesh;
  bool header = false;
  std::string_view line;
  while (reader.Next(line)) {
    const std::int64_t n = reader.line_number();
    if (core::Trim(line).empty() || line.front() == '#') continue;
    splitter.Split(line, fields, &error);
    if (fields.size() != 3) {
      core::ThrowInput(file, n, {},
                       core::Format("%zu fields, expected 3 (i, j, k)", fields.size()));
    }
    if (!header) {
      for (int c = 0; c < 3; ++c) {
        if (fields[c] != kColumns[c]) {
          core::ThrowInput(file, n, fields[c], "unknown header column; expected i, j, k");
        }
      }
      header = true;
      continue;
    }
    std::array<int, 3> t{};
    for (int c = 0; c < 3; ++c) {
      const auto v = core::ParseInt(core::Trim(fields[c]));
      if (!v || *v < 0 || *v >= model.point_count()) {
        core::ThrowInput(file, n, kColumns[c],
                         "'" + std::string(fields[c]) + "' is not a point index in [0, " +
                             std::to_string(model.point_count()) + ")");
      }
      t[c] = static_cast<int>(*v);
    }
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) {
      core::ThrowInput(file, n, {}, "a triangle needs three different points");
    }
    mesh.triangles.push_back(t);
  }
  if (!header) core::ThrowInput(file, 0, {}, "empty mesh file (no header i, j, k)");
  return mesh;
}

FaceMesh LoadFaceMesh(const fs::path& dir, const ShapeModel& model) {
  const fs::path path = dir / "mesh.tsv";
  if (fs::exists(path)) return ReadFaceMesh(path, model);
  return BuildFaceMesh(model);
}

}  // namespace plavis::tracker
