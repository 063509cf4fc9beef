// The virtual speaker's rest mesh: rings of vertices at heights y (top to bottom) over columns
// θ, dense on the lower face, stitched ring to ring; the mouth slit is cut between the two lips
// and closed by the mouth cavity; eyeballs and teeth are separate closed/open surfaces. Each
// vertex records what drives it (VertexSpec) for the articulation.

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <utility>
#include <vector>

#include "corpora/speaker/virtual_speaker_anatomy.h"

namespace plavis::speaker::detail {
namespace {

using Eigen::Vector3d;

constexpr double kPi = std::numbers::pi;

struct Column {
  double theta;
  bool lip;  // within the mouth, corners included
  double u;  // lip columns: u of the lip model
};

/// The columns around the head and where the lip columns are among them.
struct Columns {
  std::vector<Column> cols;
  int first_lip_col = 0;
  int center_col = 0;  // the mid-sagittal lip column, origin of the decimation
};

enum class RowKind { kSkin, kUpperBand, kUpperLip, kSlit, kLowerLip, kLowerBand };
struct Row {
  double y;  // nominal height
  RowKind kind;
  double t = 0;  // lips: 0 outer … 1 inner; bands: 0 at the border … 1 at the band's far edge
};

bool IsLipRow(RowKind kind) {
  return kind == RowKind::kUpperLip || kind == RowKind::kSlit || kind == RowKind::kLowerLip;
}

/// Vertex classes, from which the triangles' materials follow.
enum VertexClass : int { kSkinClass, kLipClass, kMouthClass, kTeethClass, kEyeClass };

constexpr double kUpperBandTop = 14, kLowerBandBottom = 15;  // band extent from the slit, mm
constexpr int kLipRows = 6, kBandRows = 4, kLipIntervals = 28;

double RowSpacing(double y) {
  if (y > 130) return 7;
  if (y > 100) return 5;
  if (y > 72) return 3.2;
  if (y > 67) return 2.4;
  if (y > 49) return 1.7;
  if (y > 16) return 2.6;
  if (y > -42) return 2.4;
  if (y > -70) return 3.4;
  if (y > -100) return 4;
  return 7;
}

int Decimation(double theta, double y) {
  const double at = std::abs(theta);
  if (y > 168) return 8;
  if (at < 1.0) {
    if (y >= -75 && y <= 82) return 1;
    if (y >= -110 && y <= 118) return 2;
    return 4;
  }
  // The side columns are already coarse: decimating them where rows are dense would let the
  // chords sag below the surface by as much as a row spacing.
  if (y >= -110 && y <= 150) return 1;
  return 2;
}

Material RegionMaterial(const HeadShape& head, const Vector3d& c) {
  if (head.InNostril(c)) return Material::kNostril;
  if (head.InBrow(c)) return Material::kBrow;
  if (head.InHair(c)) return Material::kHair;
  return Material::kSkin;
}

// ---------------------------------------------------------------------------------------------
// Columns and rows.

/// The columns of one side, from a mouth corner at θ = `from` round to the back of the head,
/// at a graded spacing (finer in front); the back column itself only if `include_back`.
std::vector<double> SideColumns(const HeadShape& head, double from, double sign,
                                bool include_back) {
  auto spacing = [](double at) {
    return 2.2 + 8.8 * SmoothStep(0.3, 1.4, at) + 6.0 * SmoothStep(1.5, 2.8, at);
  };
  const int steps = 2000;
  const double a0 = std::abs(from), a1 = kPi;
  std::vector<double> cum(steps + 1, 0.0);
  for (int i = 1; i <= steps; ++i) {
    const double a = a0 + (a1 - a0) * (i - 0.5) / steps;
    cum[i] = cum[i - 1] + head.Radius(sign * a, 0.0) / spacing(a) * (a1 - a0) / steps;
  }
  const int n = std::max(1, static_cast<int>(std::lround(cum[steps])));
  std::vector<double> out;
  int i = 0;
  for (int k = 1; k <= n; ++k) {
    if (k == n && !include_back) break;
    const double target = cum[steps] * k / n;
    while (i < steps && cum[i + 1] < target) ++i;
    const double frac = (target - cum[i]) / std::max(1e-12, cum[i + 1] - cum[i]);
    out.push_back(sign * (a0 + (a1 - a0) * (i + frac) / steps));
  }
  return out;
}

/// The lip columns at equal steps of u between the corners (their u appended to
/// `lip_column_u`), then graded spacing around the head.
Columns LayOutColumns(const HeadShape& head, std::vector<double>* lip_column_u) {
  Columns out;
  const double theta_r = head.ThetaForX(-kHalfWidth, kSlitY);
  const double theta_l = head.ThetaForX(kHalfWidth, kSlitY);
  const std::vector<double> right = SideColumns(head, theta_r, -1, false);
  const std::vector<double> left = SideColumns(head, theta_l, +1, true);
  for (auto it = right.rbegin(); it != right.rend(); ++it) out.cols.push_back({*it, false, 0});
  out.first_lip_col = static_cast<int>(out.cols.size());
  for (int j = 0; j <= kLipIntervals; ++j) {
    const double u = -1 + 2.0 * j / kLipIntervals;
    const double th = j == 0               ? theta_r
                      : j == kLipIntervals ? theta_l
                                           : head.ThetaForX(kHalfWidth * u, kSlitY);
    out.cols.push_back({th, true, u});
    lip_column_u->push_back(u);
  }
  for (double th : left) out.cols.push_back({th, false, 0});
  out.center_col = out.first_lip_col + kLipIntervals / 2;
  return out;
}

/// The next row's height from y in direction dir (±1): the row spacing at y as arc length
/// over a few meridians.
double StepTo(const HeadShape& head, double y, double dir) {
  const double want = RowSpacing(y);
  double dy = want;
  for (int it = 0; it < 12; ++it) {
    double move = 0;
    for (double th : {0.0, 0.5, 1.0, kPi / 2, 2.2, kPi}) {
      move = std::max(move, (head.Point(th, y + dir * dy) - head.Point(th, y)).norm());
    }
    if (move <= want * 1.05) break;
    dy *= 0.8;
  }
  return y + dir * dy;
}

/// The exact rows of the lip band: upper band, upper lip, slit, lower lip, lower band.
void AppendLipBandRows(std::vector<Row>* rows) {
  for (int k = kBandRows; k >= 1; --k) {
    const double b = static_cast<double>(k) / kBandRows;
    rows->push_back({kSlitY + 8 + (kUpperBandTop - 8) * b, RowKind::kUpperBand, b});
  }
  for (int k = 0; k < kLipRows; ++k) {
    const double t = static_cast<double>(k) / kLipRows;
    rows->push_back({kSlitY + 8 * (1 - t), RowKind::kUpperLip, t});
  }
  rows->push_back({kSlitY, RowKind::kSlit, 1});
  for (int k = kLipRows - 1; k >= 0; --k) {
    const double t = static_cast<double>(k) / kLipRows;
    rows->push_back({kSlitY - 9 * (1 - t), RowKind::kLowerLip, t});
  }
  for (int k = 1; k <= kBandRows; ++k) {
    const double b = static_cast<double>(k) / kBandRows;
    rows->push_back({kSlitY - 9 - (kLowerBandBottom - 9) * b, RowKind::kLowerBand, b});
  }
}

/// The rows, top to bottom: arc-length spacing above and below the lip band, exact rows
/// within it.
std::vector<Row> LayOutRows(const HeadShape& head) {
  std::vector<Row> rows;
  std::vector<double> up;
  double y = kSlitY + kUpperBandTop;
  while (true) {
    y = StepTo(head, y, +1);
    if (y >= Landmarks::kTopY - 0.4) break;
    up.push_back(y);
  }
  for (auto it = up.rbegin(); it != up.rend(); ++it) rows.push_back({*it, RowKind::kSkin});
  AppendLipBandRows(&rows);
  y = kSlitY - kLowerBandBottom;
  while (true) {
    y = StepTo(head, y, -1);
    if (y <= Landmarks::kBottomY + 0.4) {
      rows.push_back({Landmarks::kBottomY, RowKind::kSkin});
      break;
    }
    rows.push_back({y, RowKind::kSkin});
  }
  return rows;
}

// ---------------------------------------------------------------------------------------------
// Vertices and triangles.

/// One ring's (θ, vertex) pairs, sorted by θ over one turn.
using RingSide = std::vector<std::pair<double, int>>;
/// A ring lists its upper and lower side (they differ only on the slit, where the two lips
/// part).
struct Ring {
  RingSide upper, lower;
};

class MeshBuilder {
 public:
  explicit MeshBuilder(Anatomy& a) : a_(a) {}

  /// The skin and the red lips, ring by ring, stitched and closed at the top and bottom.
  void BuildSurface(const Columns& columns, const std::vector<Row>& rows);
  /// From the upper lip's free edge up behind the lip, back to the pharynx wall, down and
  /// forward under the tongue tip to the lower lip's free edge.
  void BuildMouthCavity();
  /// Labial faces of the upper (rigid) or lower (jaw) incisors and canines, with a back face.
  void AddTeeth(bool upper);
  /// An eyeball (rigid), iris and pupil looking straight ahead.
  void AddEyeball(int side);
  /// Moves the vertices and triangles into the anatomy's rest mesh.
  void Finish();

 private:
  int AddVertex(const Vector3d& p, const VertexSpec& spec, int cls);
  int AddSkinVertex(double theta, double y);
  int AddSkinVertexAt(const Vector3d& p, const Vector3d& n);
  int LipVertex(int lip, int lip_col, double t);
  void AddTri(int a, int b, int c);
  void Stitch(const RingSide& top, const RingSide& bot);
  void LipRowVertices(const Row& row, int lc, int* vu, int* vl);
  int SkinRowVertex(const Row& row, const Column& col);
  void CloseTop();
  void CloseBottom();

  Anatomy& a_;
  std::vector<Vector3d> verts_;
  std::vector<int> vclass_;  // VertexClass of each vertex
  std::vector<std::array<int, 3>> tris_;
  std::vector<Material> mats_;
  std::vector<Ring> rings_;
  int corner_vertex_[2] = {-1, -1};
  std::vector<int> slit_upper_, slit_lower_;
};

int MeshBuilder::AddVertex(const Vector3d& p, const VertexSpec& spec, int cls) {
  verts_.push_back(p);
  a_.vertex_spec.push_back(spec);
  vclass_.push_back(cls);
  return static_cast<int>(verts_.size()) - 1;
}

int MeshBuilder::AddSkinVertexAt(const Vector3d& p, const Vector3d& n) {
  VertexSpec spec;
  spec.kind = VertexSpec::kSkin;
  spec.skin = a_.AddSkinSample(p, n);
  return AddVertex(a_.skin[spec.skin].p0, spec, kSkinClass);
}

int MeshBuilder::AddSkinVertex(double theta, double y) {
  return AddSkinVertexAt(a_.head.Point(theta, y), a_.head.Normal(theta, y));
}

int MeshBuilder::LipVertex(int lip, int lip_col, double t) {
  const double u = a_.lip_column_u[lip_col];
  VertexSpec spec;
  spec.kind = VertexSpec::kLip;
  spec.lip = lip;
  spec.section = lip_col;
  spec.t = t;
  return AddVertex(a_.lips.Rest(u).At(lip, t), spec, kLipClass);
}

void MeshBuilder::AddTri(int a, int b, int c) {
  if (a == b || b == c || a == c) return;
  tris_.push_back({a, b, c});
  const Vector3d centroid = (verts_[a] + verts_[b] + verts_[c]) / 3;
  Material m = Material::kSkin;
  const int ca = vclass_[a], cb = vclass_[b], cc = vclass_[c];
  if (ca == kLipClass && cb == kLipClass && cc == kLipClass) {
    m = Material::kLip;
  } else if (ca == kMouthClass || cb == kMouthClass || cc == kMouthClass) {
    m = Material::kMouth;
  } else if (ca == kTeethClass) {
    m = Material::kTeeth;
  } else if (ca == kSkinClass || cb == kSkinClass || cc == kSkinClass) {
    m = RegionMaterial(a_.head, centroid);
  }
  mats_.push_back(m);
}

/// Stitches two rings (top above bottom), both sorted by θ over one turn.
void MeshBuilder::Stitch(const RingSide& top, const RingSide& bot) {
  const size_t na = top.size(), nb = bot.size();
  size_t ia = 0, ib = 0;
  auto theta_at = [](const RingSide& r, size_t i) {
    return i < r.size() ? r[i].first : r[i - r.size()].first + 2 * kPi;
  };
  while (ia < na || ib < nb) {
    const int a = top[ia % na].second, b = bot[ib % nb].second;
    const bool advance_top =
        ib >= nb || (ia < na && theta_at(top, ia + 1) <= theta_at(bot, ib + 1));
    if (advance_top) {
      AddTri(a, b, top[(ia + 1) % na].second);
      ++ia;
    } else {
      AddTri(a, b, bot[(ib + 1) % nb].second);
      ++ib;
    }
  }
}

/// The upper and lower vertex of lip column lc on a lip row: the corners are shared by every
/// lip row, the slit has one vertex per lip.
void MeshBuilder::LipRowVertices(const Row& row, int lc, int* vu, int* vl) {
  if (lc == 0 || lc == kLipIntervals) {
    int& cv = corner_vertex_[lc == 0 ? 0 : 1];
    if (cv < 0) cv = LipVertex(0, lc, 0);
    *vu = *vl = cv;
    if (row.kind == RowKind::kSlit) slit_upper_[lc] = slit_lower_[lc] = cv;
  } else if (row.kind == RowKind::kUpperLip) {
    *vu = *vl = LipVertex(0, lc, row.t);
  } else if (row.kind == RowKind::kLowerLip) {
    *vu = *vl = LipVertex(1, lc, row.t);
  } else {
    *vu = LipVertex(0, lc, 1);
    *vl = LipVertex(1, lc, 1);
    slit_upper_[lc] = *vu;
    slit_lower_[lc] = *vl;
  }
}

/// The skin vertex of a row in a column; in the lip band its height follows the lips' own.
int MeshBuilder::SkinRowVertex(const Row& row, const Column& col) {
  double y = row.y;
  const double ax = std::abs(a_.head.Point(col.theta, kSlitY).x());
  // Beyond the corners the lip rows open up again (the commissure is a fan).
  const double open = SmoothStep(-3, 10, ax - kHalfWidth);
  const double hu = col.lip ? LipModel::UpperHeight(col.u) : 8 * open;
  const double hl = col.lip ? LipModel::LowerHeight(col.u) : 9 * open;
  switch (row.kind) {
    case RowKind::kUpperBand:
      y = kSlitY + hu + (kUpperBandTop - hu) * row.t;
      break;
    case RowKind::kUpperLip:
      y = kSlitY + hu * (1 - row.t);
      break;
    case RowKind::kLowerLip:
      y = kSlitY - hl * (1 - row.t);
      break;
    case RowKind::kLowerBand:
      y = kSlitY - hl - (kLowerBandBottom - hl) * row.t;
      break;
    default:
      break;
  }
  return AddSkinVertex(col.theta, y);
}

void MeshBuilder::CloseTop() {
  const int pole =
      AddSkinVertexAt(Vector3d(0, Landmarks::kTopY, Landmarks::kAxisZ), Vector3d::UnitY());
  const RingSide& r0 = rings_.front().upper;
  for (size_t k = 0; k < r0.size(); ++k) AddTri(pole, r0[k].second, r0[(k + 1) % r0.size()].second);
}

void MeshBuilder::CloseBottom() {
  const RingSide& rl = rings_.back().lower;
  Vector3d c = Vector3d::Zero();
  for (const auto& e : rl) c += verts_[e.second];
  c /= static_cast<double>(rl.size());
  VertexSpec spec;
  spec.kind = VertexSpec::kSkin;
  spec.skin = a_.AddSkinSample(c, -Vector3d::UnitY());
  const int bottom = AddVertex(c, spec, kSkinClass);
  for (size_t k = 0; k < rl.size(); ++k)
    AddTri(rl[k].second, bottom, rl[(k + 1) % rl.size()].second);
}

void MeshBuilder::BuildSurface(const Columns& columns, const std::vector<Row>& rows) {
  rings_.assign(rows.size(), Ring{});
  slit_upper_.assign(kLipIntervals + 1, -1);
  slit_lower_.assign(kLipIntervals + 1, -1);
  const int ncols = static_cast<int>(columns.cols.size());
  for (size_t i = 0; i < rows.size(); ++i) {
    const Row& row = rows[i];
    for (int j = 0; j < ncols; ++j) {
      const Column& col = columns.cols[j];
      const int dec = Decimation(col.theta, row.y);
      if (((j - columns.center_col) % dec + dec) % dec != 0) continue;
      int vu = -1, vl = -1;
      if (col.lip && IsLipRow(row.kind)) {
        LipRowVertices(row, j - columns.first_lip_col, &vu, &vl);
      } else {
        vu = vl = SkinRowVertex(row, col);
      }
      rings_[i].upper.push_back({col.theta, vu});
      rings_[i].lower.push_back({col.theta, vl});
    }
  }
  CloseTop();
  for (size_t i = 0; i + 1 < rings_.size(); ++i) Stitch(rings_[i].lower, rings_[i + 1].upper);
  CloseBottom();
}

void MeshBuilder::BuildMouthCavity() {
  std::vector<std::array<int, 6>> chain(kLipIntervals + 1);
  for (int lc = 0; lc <= kLipIntervals; ++lc) {
    if (lc == 0 || lc == kLipIntervals) {
      chain[lc].fill(corner_vertex_[lc == 0 ? 0 : 1]);
      continue;
    }
    const double u = a_.lip_column_u[lc];
    const double g = std::sqrt(1 - u * u);
    const Vector3d i0 = a_.lips.Rest(u).inner[0];
    const Vector3d c1(i0.x() * 0.97, kSlitY + 3.5 * g, i0.z() - 5 * g);
    const Vector3d c2(i0.x() * 0.8, kSlitY + 6 * g, i0.z() - 26 * g);
    const Vector3d c3(i0.x() * 0.8, kSlitY - 7 * g, i0.z() - 26 * g);
    const Vector3d c4(i0.x() * 0.97, kSlitY - 3.5 * g, i0.z() - 5 * g);
    VertexSpec s1, s2, s3, s4;
    s1.kind = VertexSpec::kLipOffset, s1.lip = 0, s1.section = lc, s1.offset = c1 - i0;
    s2.kind = VertexSpec::kCavityUpper, s2.lip = 0, s2.section = lc;
    s3.kind = VertexSpec::kCavityLower, s3.lip = 1, s3.section = lc;
    s4.kind = VertexSpec::kLipOffset, s4.lip = 1, s4.section = lc, s4.offset = c4 - i0;
    chain[lc] = {slit_upper_[lc],
                 AddVertex(c1, s1, kMouthClass),
                 AddVertex(c2, s2, kMouthClass),
                 AddVertex(c3, s3, kMouthClass),
                 AddVertex(c4, s4, kMouthClass),
                 slit_lower_[lc]};
  }
  for (int lc = 0; lc < kLipIntervals; ++lc) {
    for (int k = 0; k < 5; ++k) {
      AddTri(chain[lc][k], chain[lc][k + 1], chain[lc + 1][k]);
      AddTri(chain[lc + 1][k], chain[lc][k + 1], chain[lc + 1][k + 1]);
    }
  }
}

void MeshBuilder::AddTeeth(bool upper) {
  const int nx = 15, ny = 4;
  std::vector<int> front(nx * ny), back(nx * ny);
  for (int r = 0; r < ny; ++r) {
    for (int c = 0; c < nx; ++c) {
      const double x = -20 + 40.0 * c / (nx - 1);
      const double arch = -0.021 * x * x;
      Vector3d p;
      if (upper) {
        const double y = 9.0 * (1 - static_cast<double>(r) / (ny - 1));  // top to bottom
        p = Vector3d(x, y, arch - 0.22 * y);
      } else {
        const double y = 2.0 - 9.0 * r / (ny - 1);
        p = Vector3d(x, y, -2.5 + arch - 0.12 * (2.0 - y));
      }
      VertexSpec spec;
      spec.kind = upper ? VertexSpec::kRigid : VertexSpec::kJawRigid;
      front[r * nx + c] = AddVertex(p, spec, kTeethClass);
      back[r * nx + c] = AddVertex(p + Vector3d(0, 0, -5.5), spec, kTeethClass);
    }
  }
  for (int r = 0; r + 1 < ny; ++r) {
    for (int c = 0; c + 1 < nx; ++c) {
      const int a = r * nx + c, b = (r + 1) * nx + c, d = a + 1, e = b + 1;
      AddTri(front[a], front[b], front[d]);
      AddTri(front[d], front[b], front[e]);
      AddTri(back[a], back[d], back[b]);
      AddTri(back[d], back[e], back[b]);
    }
  }
}

void MeshBuilder::AddEyeball(int side) {
  const Vector3d e = a_.head.EyeCenter(side);
  const int nr = 14, nc = 24;
  VertexSpec spec;
  spec.kind = VertexSpec::kRigid;
  const double r = Landmarks::kEyeRadius;
  const int top = AddVertex(e + Vector3d(0, r, 0), spec, kEyeClass);
  std::vector<std::vector<int>> ringsv;
  for (int k = 1; k < nr; ++k) {
    const double ph = kPi * k / nr;
    std::vector<int> ring;
    for (int c = 0; c < nc; ++c) {
      const double az = -kPi + 2 * kPi * c / nc;
      ring.push_back(AddVertex(
          e + r * Vector3d(std::sin(ph) * std::sin(az), std::cos(ph), std::sin(ph) * std::cos(az)),
          spec, kEyeClass));
    }
    ringsv.push_back(ring);
  }
  const int bottom = AddVertex(e - Vector3d(0, r, 0), spec, kEyeClass);
  auto eye_tri = [&](int a, int b, int c) {
    tris_.push_back({a, b, c});
    const Vector3d m = ((verts_[a] + verts_[b] + verts_[c]) / 3 - e).normalized();
    const double ang = std::acos(std::clamp(m.z(), -1.0, 1.0));
    mats_.push_back(ang < 0.19  ? Material::kPupil
                    : ang < 0.5 ? Material::kIris
                                : Material::kSclera);
  };
  for (int c = 0; c < nc; ++c) eye_tri(top, ringsv[0][c], ringsv[0][(c + 1) % nc]);
  for (size_t k = 0; k + 1 < ringsv.size(); ++k) {
    for (int c = 0; c < nc; ++c) {
      const int a = ringsv[k][c], b = ringsv[k + 1][c], d = ringsv[k][(c + 1) % nc],
                f = ringsv[k + 1][(c + 1) % nc];
      eye_tri(a, b, d);
      eye_tri(d, b, f);
    }
  }
  for (int c = 0; c < nc; ++c) eye_tri(ringsv.back()[c], bottom, ringsv.back()[(c + 1) % nc]);
}

void MeshBuilder::Finish() {
  Mesh& mesh = a_.rest_mesh;
  mesh.vertices.resize(3, static_cast<Eigen::Index>(verts_.size()));
  for (size_t i = 0; i < verts_.size(); ++i)
    mesh.vertices.col(static_cast<Eigen::Index>(i)) = verts_[i];
  mesh.triangles = std::move(tris_);
  mesh.materials = std::move(mats_);
  a_.vertex_mobile.resize(verts_.size());
  for (size_t i = 0; i < verts_.size(); ++i) {
    const Vector3d& p = verts_[i];
    a_.vertex_mobile[i] = SmoothStep(45, 30, p.y()) * SmoothStep(-100, -80, p.z());
  }
}

}  // namespace

void Anatomy::BuildMesh() {
  const Columns columns = LayOutColumns(head, &lip_column_u);
  const std::vector<Row> rows = LayOutRows(head);
  MeshBuilder builder(*this);
  builder.BuildSurface(columns, rows);
  builder.BuildMouthCavity();
  builder.AddTeeth(true);
  builder.AddTeeth(false);
  for (int side : {-1, 1}) builder.AddEyeball(side);
  builder.Finish();
}

}  // namespace plavis::speaker::detail
