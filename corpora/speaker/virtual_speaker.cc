#include "corpora/speaker/virtual_speaker.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "core/random.h"
#include "corpora/speaker/head_shape.h"
#include "corpora/speaker/lip_model.h"
#include "tracker/model/point_groups.h"

namespace plavis::speaker {
namespace {

using detail::HeadShape;
using detail::Jaw;
using detail::Landmarks;
using detail::LipDrive;
using detail::LipModel;
using detail::LipSection;
using detail::SmoothStep;
using Eigen::Vector3d;
namespace grp = tracker::groups;

constexpr double kPi = std::numbers::pi;
constexpr double kSlitY = Landmarks::kSlitY;
constexpr double kHalfWidth = Landmarks::kMouthHalfWidth;
constexpr int kContourSamples = 201;  // u samples of the outer contours driving the skin
constexpr double kLipFalloffMm = 30;  // reach of the lips' pull on the surrounding skin

double Sq(double x) { return x * x; }
double Gauss(double dx, double sx, double dy, double sy) {
  return std::exp(-0.5 * (Sq(dx / sx) + Sq(dy / sy)));
}
double ContourU(int k) { return -1 + 2.0 * k / (kContourSamples - 1); }

// ---------------------------------------------------------------------------------------------
// Soft tissue: how each rest skin point follows the jaw, the lips, the smile and the larynx.

/// Weight with which skin at rest position p follows the jaw. Across the mouth slit it jumps
/// from 0 (upper lip) to 1 (lower lip): the signed angle under which the slit is seen from p is
/// harmonic, continuous everywhere but on the slit; far from the mouth a vertical ramp takes
/// over. Below the mandible the weight decays into the neck; behind the ramus it vanishes.
double JawWeight(const HeadShape& head, const Vector3d& p) {
  // The field is singular at the ends of the slit; they are put inside the red lips (which
  // follow the lip model, not this field) so that the skin beside the corners stays smooth.
  constexpr double kSlitHalf = kHalfWidth - 3;
  const double dx_r = -kSlitHalf - p.x(), dx_l = kSlitHalf - p.x(), dy = kSlitY - p.y();
  const double nr = std::hypot(dx_r, dy), nl = std::hypot(dx_l, dy);
  double s = 0;
  if (nr > 1e-9 && nl > 1e-9) {
    const double c = std::clamp((dx_r * dx_l + dy * dy) / (nr * nl), -1.0, 1.0);
    s = std::acos(c) / kPi * (p.y() >= kSlitY ? 1.0 : -1.0);
  }
  double w = std::clamp(0.5 - 0.5 * s + 0.5 * std::tanh((kSlitY - p.y()) / 16), 0.0, 1.0);
  const double theta = std::atan2(p.x(), p.z() - Landmarks::kAxisZ);
  const double below = std::max(0.0, head.JawLineY(theta) - p.y());
  w *= std::exp(-below / 22) * SmoothStep(90, 50, below);
  w *= SmoothStep(-100, -75, p.z()) * SmoothStep(40, 28, p.y());
  return w;
}

/// Wendland C2 falloff, 1 at d = 0, 0 from d = r on.
double Falloff(double d, double r) {
  if (d >= r) return 0;
  const double q = 1 - d / r;
  return q * q * q * q * (4 * d / r + 1);
}

struct SkinSample {
  Vector3d p0, n0;
  double w_jaw = 0;
  // Pull of the outer lip contours: nearest point of each and its falloff; beside the mouth
  // (beyond the corners) both contours pull, blended across the slit line.
  std::array<double, 2> u_near = {0, 0};
  std::array<double, 2> lip_pull = {0, 0};
  double w_smile = 0, side = 0;
  double w_larynx = 0, w_underchin = 0;
  double mobile = 0;  // where token variability acts
};

// ---------------------------------------------------------------------------------------------
// Token-to-token variability: a few smooth random bumps of the soft tissue plus small
// deviations of the articulation itself, all drawn from the token seed.

struct Token {
  struct Bump {
    double x, y, sigma;
    Vector3d a;
  };
  std::vector<Bump> bumps;
  double d_jaw_deg = 0, d_jaw_prot = 0, d_width = 0, d_prot = 0, d_lower = 0, d_upper = 0;
  double d_corner[2] = {0, 0};
  double d_larynx = 0, d_smile = 0;

  Vector3d At(const Vector3d& p0, double mobile) const {
    Vector3d d = Vector3d::Zero();
    if (mobile <= 0) return d;
    for (const Bump& b : bumps) {
      d += b.a * std::exp(-0.5 * (Sq(p0.x() - b.x) + Sq(p0.y() - b.y)) / Sq(b.sigma));
    }
    return d * mobile;
  }
};

// Amplitudes of the token variability (tuned so that a linear 7-parameter model of the 68
// visemes leaves a median residual of about 0.4 mm, as for the thesis's speakers).
constexpr int kTokenBumps = 16;
constexpr double kBumpMm = 0.7;

Token MakeToken(std::uint64_t seed) {
  Token t;
  if (seed == 0) return t;
  core::Rng rng(seed * 0x9E3779B97F4A7C15ull + 0x5EED);
  auto sym = [&rng](double a) { return a * (2 * core::UniformUnit(rng) - 1); };
  for (int k = 0; k < kTokenBumps; ++k) {
    Token::Bump b;
    b.x = sym(50);
    b.y = -22 + sym(50);
    b.sigma = 6 + 8 * core::UniformUnit(rng);
    Vector3d dir(sym(1), sym(1), sym(1));
    if (dir.norm() < 1e-6) dir = Vector3d::UnitZ();
    b.a = dir.normalized() * kBumpMm * (0.7 + 0.6 * core::UniformUnit(rng));
    t.bumps.push_back(b);
  }
  t.d_jaw_deg = sym(0.35);
  t.d_jaw_prot = sym(0.25);
  t.d_width = sym(0.6);
  t.d_prot = sym(0.4);
  t.d_lower = sym(0.4);
  t.d_upper = sym(0.3);
  t.d_corner[0] = sym(0.3);
  t.d_corner[1] = sym(0.3);
  t.d_larynx = sym(0.5);
  t.d_smile = sym(0.03);
  return t;
}

// ---------------------------------------------------------------------------------------------

struct VertexSpec {
  // kCavityUpper/kCavityLower: the back of the mouth cavity, fixed to the skull (upper) or
  // the jaw (lower).
  enum Kind : std::uint8_t {
    kSkin,
    kLip,
    kLipOffset,
    kRigid,
    kJawRigid,
    kCavityUpper,
    kCavityLower
  } kind = kSkin;
  int lip = 0;                         // kLip, kLipOffset
  int section = 0;                     // lip column (kLip, kLipOffset)
  double t = 0;                        // kLip
  int skin = -1;                       // kSkin
  Vector3d offset = Vector3d::Zero();  // kLipOffset
};

struct PointSpec {
  enum Kind : std::uint8_t { kSkin, kLip, kInnerCorner, kLowerIncisors, kUpperIncisors } kind;
  std::array<int, 5> skin = {-1, -1, -1, -1, -1};  // centre, θ+, θ−, y+, y−
  int lip = 0;
  double u = 0, t = 0;
  Vector3d rest = Vector3d::Zero();
};

}  // namespace

struct VirtualSpeaker::Anatomy {
  HeadShape head;
  LipModel lips;
  // Rest outer contours sampled for the skin coupling, and their own jaw weights.
  std::array<std::vector<Vector3d>, 2> contour0;
  std::array<std::vector<double>, 2> contour_w;

  std::vector<SkinSample> skin;
  Mesh rest_mesh;
  std::vector<VertexSpec> vertex_spec;
  std::vector<double> lip_column_u;
  std::vector<double> vertex_mobile;
  std::vector<tracker::ModelPoint> points;
  std::vector<PointSpec> point_spec;

  explicit Anatomy(const detail::Asymmetry& a) : head(a), lips(head) {}

  int AddSkinSample(const Vector3d& p0, const Vector3d& n0);
  Vector3d SkinPosition(const SkinSample& s, const LipDrive& drive,
                        const std::array<std::vector<Vector3d>, 2>& pull, const Token& token,
                        double smile, double larynx) const;
  void BuildMesh();
  void BuildPoints(core::Rng& rng);
};

int VirtualSpeaker::Anatomy::AddSkinSample(const Vector3d& p0, const Vector3d& n0) {
  SkinSample s;
  s.p0 = p0;
  s.n0 = n0;
  s.w_jaw = JawWeight(head, p0);
  const double upper = SmoothStep(kSlitY - 3, kSlitY + 3, p0.y());
  for (int lip = 0; lip < 2; ++lip) {
    double best = 1e30;
    int kbest = 0;
    for (int k = 0; k < kContourSamples; ++k) {
      const double d2 = (contour0[lip][k] - p0).squaredNorm();
      if (d2 < best) best = d2, kbest = k;
    }
    s.u_near[lip] = ContourU(kbest);
    s.lip_pull[lip] = Falloff(std::sqrt(best), kLipFalloffMm) * (lip == 0 ? upper : 1 - upper);
  }
  // Everything but the jaw acts only below the eyes and in front of the ears (exactly zero on
  // the rigid points of the upper face).
  s.mobile = SmoothStep(45, 30, p0.y()) * SmoothStep(-100, -80, p0.z());
  const double front = SmoothStep(-75, -50, p0.z()) * s.mobile;
  s.w_smile = Gauss(std::abs(p0.x()) - 44, 13, p0.y() - 14, 14) * front;
  s.side = p0.x() >= 0 ? 1.0 : -1.0;
  s.w_larynx = Gauss(p0.x(), 22, p0.y() + 84, 16) * front;
  s.w_underchin = Gauss(p0.x(), 20, p0.y() + 57, 6) * front;
  skin.push_back(s);
  return static_cast<int>(skin.size()) - 1;
}

Vector3d VirtualSpeaker::Anatomy::SkinPosition(const SkinSample& s, const LipDrive& drive,
                                               const std::array<std::vector<Vector3d>, 2>& pull,
                                               const Token& token, double smile,
                                               double larynx) const {
  Vector3d p = drive.jaw.Move(s.p0, s.w_jaw);
  for (int lip = 0; lip < 2; ++lip) {
    if (s.lip_pull[lip] <= 0) continue;
    const double f = std::clamp((s.u_near[lip] + 1) / 2 * (kContourSamples - 1), 0.0,
                                kContourSamples - 1.000001);
    const int k = static_cast<int>(f);
    const double t = f - k;
    p += s.lip_pull[lip] * ((1 - t) * pull[lip][k] + t * pull[lip][k + 1]);
  }
  if (s.w_smile > 1e-6) p += smile * s.w_smile * Vector3d(2.0 * s.side, 4.0, -2.0);
  if (s.w_larynx > 1e-6) p += s.w_larynx * larynx * Vector3d(0, 1, 0.1);
  if (s.w_underchin > 1e-6) {
    // Raising the larynx bunches the tissue under the chin (it swells); lowering stretches it.
    p += s.w_underchin *
         (Vector3d(0, 0.3 * larynx, -0.15 * larynx) + 0.035 * larynx * larynx * s.n0);
  }
  p += token.At(s.p0, s.mobile);
  return p;
}

// ---------------------------------------------------------------------------------------------
// The mesh: rings of vertices at heights y (top to bottom) over columns θ, dense on the lower
// face, stitched ring to ring; the mouth slit is cut between the two lips and closed by the
// mouth cavity; eyeballs and teeth are separate closed/open surfaces.

namespace {

struct Column {
  double theta;
  bool lip;  // within the mouth, corners included
  double u;  // lip columns: u of the lip model
};

enum class RowKind { kSkin, kUpperBand, kUpperLip, kSlit, kLowerLip, kLowerBand };
struct Row {
  double y;  // nominal height
  RowKind kind;
  double t = 0;  // lips: 0 outer … 1 inner; bands: 0 at the border … 1 at the band's far edge
};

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

}  // namespace

void VirtualSpeaker::Anatomy::BuildMesh() {
  Mesh& mesh = rest_mesh;
  std::vector<Vector3d> verts;
  std::vector<int> vclass;  // 0 skin, 1 lip, 2 mouth, 3 teeth, 4 eye
  auto add_vertex = [&](const Vector3d& p, const VertexSpec& spec, int cls) {
    verts.push_back(p);
    vertex_spec.push_back(spec);
    vclass.push_back(cls);
    return static_cast<int>(verts.size()) - 1;
  };
  auto add_skin_vertex = [&](double theta, double y) {
    VertexSpec spec;
    spec.kind = VertexSpec::kSkin;
    spec.skin = AddSkinSample(head.Point(theta, y), head.Normal(theta, y));
    return add_vertex(skin[spec.skin].p0, spec, 0);
  };

  // Columns: the lip columns at equal steps of u between the corners, then graded spacing
  // around the head (finer in front).
  std::vector<Column> cols;
  const double theta_r = head.ThetaForX(-kHalfWidth, kSlitY);
  const double theta_l = head.ThetaForX(kHalfWidth, kSlitY);
  auto side_columns = [&](double from, double sign, bool include_back) {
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
  };
  const std::vector<double> right = side_columns(theta_r, -1, false);
  const std::vector<double> left = side_columns(theta_l, +1, true);
  for (auto it = right.rbegin(); it != right.rend(); ++it) cols.push_back({*it, false, 0});
  const int first_lip_col = static_cast<int>(cols.size());
  for (int j = 0; j <= kLipIntervals; ++j) {
    const double u = -1 + 2.0 * j / kLipIntervals;
    const double th = j == 0               ? theta_r
                      : j == kLipIntervals ? theta_l
                                           : head.ThetaForX(kHalfWidth * u, kSlitY);
    cols.push_back({th, true, u});
    lip_column_u.push_back(u);
  }
  for (double th : left) cols.push_back({th, false, 0});
  const int ncols = static_cast<int>(cols.size());
  const int center_col = first_lip_col + kLipIntervals / 2;

  // Rows: arc-length spacing above and below the lip band, exact rows within it.
  auto step_to = [&](double y, double dir) {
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
  };
  std::vector<Row> rows;
  {
    std::vector<double> up;
    double y = kSlitY + kUpperBandTop;
    while (true) {
      y = step_to(y, +1);
      if (y >= Landmarks::kTopY - 0.4) break;
      up.push_back(y);
    }
    for (auto it = up.rbegin(); it != up.rend(); ++it) rows.push_back({*it, RowKind::kSkin});
    for (int k = kBandRows; k >= 1; --k) {
      const double b = static_cast<double>(k) / kBandRows;
      rows.push_back({kSlitY + 8 + (kUpperBandTop - 8) * b, RowKind::kUpperBand, b});
    }
    for (int k = 0; k < kLipRows; ++k) {
      const double t = static_cast<double>(k) / kLipRows;
      rows.push_back({kSlitY + 8 * (1 - t), RowKind::kUpperLip, t});
    }
    rows.push_back({kSlitY, RowKind::kSlit, 1});
    for (int k = kLipRows - 1; k >= 0; --k) {
      const double t = static_cast<double>(k) / kLipRows;
      rows.push_back({kSlitY - 9 * (1 - t), RowKind::kLowerLip, t});
    }
    for (int k = 1; k <= kBandRows; ++k) {
      const double b = static_cast<double>(k) / kBandRows;
      rows.push_back({kSlitY - 9 - (kLowerBandBottom - 9) * b, RowKind::kLowerBand, b});
    }
    y = kSlitY - kLowerBandBottom;
    while (true) {
      y = step_to(y, -1);
      if (y <= Landmarks::kBottomY + 0.4) {
        rows.push_back({Landmarks::kBottomY, RowKind::kSkin});
        break;
      }
      rows.push_back({y, RowKind::kSkin});
    }
  }

  // Vertices, ring by ring. Each ring lists (θ, vertex) for its upper and lower side (they
  // differ only on the slit, where the two lips part).
  struct Ring {
    std::vector<std::pair<double, int>> upper, lower;
  };
  std::vector<Ring> rings(rows.size());
  int corner_vertex[2] = {-1, -1};
  std::vector<int> slit_upper(kLipIntervals + 1, -1), slit_lower(kLipIntervals + 1, -1);
  auto lip_vertex = [&](int lip, int lip_col, double t) {
    const double u = lip_column_u[lip_col];
    VertexSpec spec;
    spec.kind = VertexSpec::kLip;
    spec.lip = lip;
    spec.section = lip_col;
    spec.t = t;
    return add_vertex(lips.Rest(u).At(lip, t), spec, 1);
  };
  for (size_t i = 0; i < rows.size(); ++i) {
    const Row& row = rows[i];
    for (int j = 0; j < ncols; ++j) {
      const Column& col = cols[j];
      const bool lip_row = row.kind == RowKind::kUpperLip || row.kind == RowKind::kSlit ||
                           row.kind == RowKind::kLowerLip;
      const int dec = Decimation(col.theta, row.y);
      if (((j - center_col) % dec + dec) % dec != 0) continue;
      int vu = -1, vl = -1;
      if (col.lip && lip_row) {
        const int lc = j - first_lip_col;
        if (lc == 0 || lc == kLipIntervals) {
          int& cv = corner_vertex[lc == 0 ? 0 : 1];
          if (cv < 0) cv = lip_vertex(0, lc, 0);
          vu = vl = cv;
          if (row.kind == RowKind::kSlit) slit_upper[lc] = slit_lower[lc] = cv;
        } else if (row.kind == RowKind::kUpperLip) {
          vu = vl = lip_vertex(0, lc, row.t);
        } else if (row.kind == RowKind::kLowerLip) {
          vu = vl = lip_vertex(1, lc, row.t);
        } else {
          vu = lip_vertex(0, lc, 1);
          vl = lip_vertex(1, lc, 1);
          slit_upper[lc] = vu;
          slit_lower[lc] = vl;
        }
      } else {
        double y = row.y;
        const double ax = std::abs(head.Point(col.theta, kSlitY).x());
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
        vu = vl = add_skin_vertex(col.theta, y);
      }
      rings[i].upper.push_back({col.theta, vu});
      rings[i].lower.push_back({col.theta, vl});
    }
  }

  std::vector<std::array<int, 3>> tris;
  std::vector<Material> mats;
  auto add_tri = [&](int a, int b, int c) {
    if (a == b || b == c || a == c) return;
    tris.push_back({a, b, c});
    const Vector3d centroid = (verts[a] + verts[b] + verts[c]) / 3;
    Material m = Material::kSkin;
    const int ca = vclass[a], cb = vclass[b], cc = vclass[c];
    if (ca == 1 && cb == 1 && cc == 1) {
      m = Material::kLip;
    } else if (ca == 2 || cb == 2 || cc == 2) {
      m = Material::kMouth;
    } else if (ca == 3) {
      m = Material::kTeeth;
    } else if (ca == 0 || cb == 0 || cc == 0) {
      m = RegionMaterial(head, centroid);
    }
    mats.push_back(m);
  };
  // Stitch two rings (top above bottom), both sorted by θ over one turn.
  auto stitch = [&](const std::vector<std::pair<double, int>>& top,
                    const std::vector<std::pair<double, int>>& bot) {
    const size_t na = top.size(), nb = bot.size();
    size_t ia = 0, ib = 0;
    auto theta_at = [](const std::vector<std::pair<double, int>>& r, size_t i) {
      return i < r.size() ? r[i].first : r[i - r.size()].first + 2 * kPi;
    };
    while (ia < na || ib < nb) {
      const int a = top[ia % na].second, b = bot[ib % nb].second;
      const bool advance_top =
          ib >= nb || (ia < na && theta_at(top, ia + 1) <= theta_at(bot, ib + 1));
      if (advance_top) {
        add_tri(a, b, top[(ia + 1) % na].second);
        ++ia;
      } else {
        add_tri(a, b, bot[(ib + 1) % nb].second);
        ++ib;
      }
    }
  };
  {
    VertexSpec spec;
    spec.kind = VertexSpec::kSkin;
    spec.skin = AddSkinSample(Vector3d(0, Landmarks::kTopY, Landmarks::kAxisZ), Vector3d::UnitY());
    const int pole = add_vertex(skin[spec.skin].p0, spec, 0);
    const auto& r0 = rings.front().upper;
    for (size_t k = 0; k < r0.size(); ++k)
      add_tri(pole, r0[k].second, r0[(k + 1) % r0.size()].second);
  }
  for (size_t i = 0; i + 1 < rings.size(); ++i) stitch(rings[i].lower, rings[i + 1].upper);
  {
    const auto& rl = rings.back().lower;
    Vector3d c = Vector3d::Zero();
    for (const auto& e : rl) c += verts[e.second];
    c /= static_cast<double>(rl.size());
    VertexSpec spec;
    spec.kind = VertexSpec::kSkin;
    spec.skin = AddSkinSample(c, -Vector3d::UnitY());
    const int bottom = add_vertex(c, spec, 0);
    for (size_t k = 0; k < rl.size(); ++k)
      add_tri(rl[k].second, bottom, rl[(k + 1) % rl.size()].second);
  }

  // Mouth cavity: from the upper lip's free edge up behind the lip, back to the pharynx wall,
  // down and forward under the tongue tip to the lower lip's free edge.
  {
    std::vector<std::array<int, 6>> chain(kLipIntervals + 1);
    for (int lc = 0; lc <= kLipIntervals; ++lc) {
      if (lc == 0 || lc == kLipIntervals) {
        chain[lc].fill(corner_vertex[lc == 0 ? 0 : 1]);
        continue;
      }
      const double u = lip_column_u[lc];
      const double g = std::sqrt(1 - u * u);
      const Vector3d i0 = lips.Rest(u).inner[0];
      const Vector3d c1(i0.x() * 0.97, kSlitY + 3.5 * g, i0.z() - 5 * g);
      const Vector3d c2(i0.x() * 0.8, kSlitY + 6 * g, i0.z() - 26 * g);
      const Vector3d c3(i0.x() * 0.8, kSlitY - 7 * g, i0.z() - 26 * g);
      const Vector3d c4(i0.x() * 0.97, kSlitY - 3.5 * g, i0.z() - 5 * g);
      VertexSpec s1, s2, s3, s4;
      s1.kind = VertexSpec::kLipOffset, s1.lip = 0, s1.section = lc, s1.offset = c1 - i0;
      s2.kind = VertexSpec::kCavityUpper, s2.lip = 0, s2.section = lc;
      s3.kind = VertexSpec::kCavityLower, s3.lip = 1, s3.section = lc;
      s4.kind = VertexSpec::kLipOffset, s4.lip = 1, s4.section = lc, s4.offset = c4 - i0;
      chain[lc] = {slit_upper[lc],        add_vertex(c1, s1, 2), add_vertex(c2, s2, 2),
                   add_vertex(c3, s3, 2), add_vertex(c4, s4, 2), slit_lower[lc]};
    }
    for (int lc = 0; lc < kLipIntervals; ++lc) {
      for (int k = 0; k < 5; ++k) {
        add_tri(chain[lc][k], chain[lc][k + 1], chain[lc + 1][k]);
        add_tri(chain[lc + 1][k], chain[lc][k + 1], chain[lc + 1][k + 1]);
      }
    }
  }

  // Teeth: labial faces of the upper (rigid) and lower (jaw) incisors and canines, with a back
  // face each.
  auto add_teeth = [&](bool upper) {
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
        front[r * nx + c] = add_vertex(p, spec, 3);
        back[r * nx + c] = add_vertex(p + Vector3d(0, 0, -5.5), spec, 3);
      }
    }
    for (int r = 0; r + 1 < ny; ++r) {
      for (int c = 0; c + 1 < nx; ++c) {
        const int a = r * nx + c, b = (r + 1) * nx + c, d = a + 1, e = b + 1;
        add_tri(front[a], front[b], front[d]);
        add_tri(front[d], front[b], front[e]);
        add_tri(back[a], back[d], back[b]);
        add_tri(back[d], back[e], back[b]);
      }
    }
  };
  add_teeth(true);
  add_teeth(false);

  // Eyeballs (rigid), iris and pupil looking straight ahead.
  for (int side : {-1, 1}) {
    const Vector3d e = head.EyeCenter(side);
    const int nr = 14, nc = 24;
    VertexSpec spec;
    spec.kind = VertexSpec::kRigid;
    const double r = Landmarks::kEyeRadius;
    const int top = add_vertex(e + Vector3d(0, r, 0), spec, 4);
    std::vector<int> ring_prev;
    std::vector<std::vector<int>> ringsv;
    for (int k = 1; k < nr; ++k) {
      const double ph = kPi * k / nr;
      std::vector<int> ring;
      for (int c = 0; c < nc; ++c) {
        const double az = -kPi + 2 * kPi * c / nc;
        ring.push_back(add_vertex(e + r * Vector3d(std::sin(ph) * std::sin(az), std::cos(ph),
                                                   std::sin(ph) * std::cos(az)),
                                  spec, 4));
      }
      ringsv.push_back(ring);
    }
    const int bottom = add_vertex(e - Vector3d(0, r, 0), spec, 4);
    auto eye_tri = [&](int a, int b, int c) {
      tris.push_back({a, b, c});
      const Vector3d m = ((verts[a] + verts[b] + verts[c]) / 3 - e).normalized();
      const double ang = std::acos(std::clamp(m.z(), -1.0, 1.0));
      mats.push_back(ang < 0.19  ? Material::kPupil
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

  mesh.vertices.resize(3, static_cast<Eigen::Index>(verts.size()));
  for (size_t i = 0; i < verts.size(); ++i)
    mesh.vertices.col(static_cast<Eigen::Index>(i)) = verts[i];
  mesh.triangles = std::move(tris);
  mesh.materials = std::move(mats);
  vertex_mobile.resize(verts.size());
  for (size_t i = 0; i < verts.size(); ++i) {
    const Vector3d& p = verts[i];
    vertex_mobile[i] = SmoothStep(45, 30, p.y()) * SmoothStep(-100, -80, p.z());
  }
}

// ---------------------------------------------------------------------------------------------
// The labelled points.

void VirtualSpeaker::Anatomy::BuildPoints(core::Rng& rng) {
  auto jitter = [&rng]() { return 1.4 * (core::UniformUnit(rng) - 0.5); };
  auto with_side = [](std::vector<std::string> g, double x) {
    if (x > 0.5) g.emplace_back(grp::kLeft);
    if (x < -0.5) g.emplace_back(grp::kRight);
    return g;
  };
  auto add_bead_theta = [&](const std::string& name, std::vector<std::string> groups, double theta,
                            double y, bool jittered = true) {
    if (jittered) {
      theta += jitter() / std::max(20.0, head.Radius(theta, y));
      y += jitter();
    }
    PointSpec spec;
    spec.kind = PointSpec::kSkin;
    const double ht = 0.5 / std::max(20.0, head.Radius(theta, y)), hy = 0.5;
    spec.skin[0] = AddSkinSample(head.Point(theta, y), head.Normal(theta, y));
    spec.skin[1] = AddSkinSample(head.Point(theta + ht, y), head.Normal(theta + ht, y));
    spec.skin[2] = AddSkinSample(head.Point(theta - ht, y), head.Normal(theta - ht, y));
    spec.skin[3] = AddSkinSample(head.Point(theta, y + hy), head.Normal(theta, y + hy));
    spec.skin[4] = AddSkinSample(head.Point(theta, y - hy), head.Normal(theta, y - hy));
    spec.rest = skin[spec.skin[0]].p0;
    groups.insert(groups.begin(), std::string(grp::kBead));
    points.push_back({name, with_side(std::move(groups), spec.rest.x())});
    point_spec.push_back(spec);
  };
  auto add_bead = [&](const std::string& name, std::vector<std::string> groups, double x, double y,
                      bool jittered = true) {
    if (jittered) x += jitter(), y += jitter();
    add_bead_theta(name, std::move(groups), head.ThetaForX(x, y), y, false);
  };
  auto two = [](int k) {
    std::string s = std::to_string(k);
    return s.size() < 2 ? "0" + s : s;
  };
  auto lr = [](double x) { return std::string(x > 0 ? "_l" : "_r"); };
  const std::string kRigid(grp::kRigid);

  // Rigid points of the upper face (nasal bone, temples, forehead): head motion.
  add_bead("nasion", {kRigid, "nose"}, 0, 69);
  add_bead("nose_bridge", {kRigid, "nose"}, 0, 55);
  for (double s : {-1.0, 1.0}) add_bead("temple" + lr(s), {kRigid, "temple"}, s * 62, 74);
  add_bead("forehead_c", {kRigid, "forehead"}, 0, 112);
  for (double s : {-1.0, 1.0}) add_bead("forehead" + lr(s), {kRigid, "forehead"}, s * 28, 104);
  for (double s : {-1.0, 1.0}) add_bead("brow" + lr(s), {"forehead"}, s * 38, 88);
  for (double s : {-1.0, 1.0}) add_bead("glabella" + lr(s), {"forehead"}, s * 14, 90);
  add_bead("glabella", {"forehead"}, 0, 96);

  // Eyes, nose and cheekbones (anthropometric landmarks, placed exactly).
  for (double s : {-1.0, 1.0}) {
    const Vector3d e = head.EyeCenter(s > 0 ? 1 : -1);
    add_bead("endocanthion" + lr(s), {"eye"}, s * 16, e.y() - 1.3, false);
    add_bead("exocanthion" + lr(s), {"eye"}, s * 44, e.y() + 1.5, false);
    double best = 0, best_t = 1.2;
    for (double t = 0.9; t < 1.4; t += 0.002) {  // on the zygomatic arch, in front of the ear
      const double x = head.Radius(s * t, 44) * std::sin(t);
      if (x > best) best = x, best_t = t;
    }
    add_bead_theta("zygion" + lr(s), {"cheek"}, s * best_t, 44, false);
    add_bead("alare" + lr(s), {"nose"}, s * 16 + head.asymmetry().nose_x, 24, false);
    add_bead("nose_side" + lr(s), {"nose"}, s * 9.5 + head.asymmetry().nose_x, 42);
    add_bead("infraorbital" + lr(s) + "_1", {"cheek"}, s * 20, 44);
    add_bead("infraorbital" + lr(s) + "_2", {"cheek"}, s * 33, 46);
  }
  add_bead("pronasale", {"nose"}, head.asymmetry().nose_x, 29.5, false);
  add_bead("subnasale", {"nose"}, head.asymmetry().nose_x, 21, false);

  // Around the lips: three rings above the upper vermilion border, three below the lower.
  const std::string kAL(grp::kAroundLips), kAU(grp::kAroundUpperLip), kALo(grp::kAroundLowerLip);
  {
    const double us[] = {-0.9, -0.65, -0.4, -0.15, 0.0, 0.15, 0.4, 0.65, 0.9};
    const double du[] = {2.5, 6.0, 10.0};
    for (int r = 0; r < 3; ++r) {
      int n = 0;
      for (double u : us) {
        if (r == 2 && u == 0.0) continue;  // that is the subnasale
        const double x = kHalfWidth * u * (1 + 0.012 * du[r]);
        add_bead("upper_lip_ring" + std::to_string(r + 1) + "_" + two(n++), {kAL, kAU}, x,
                 kSlitY + LipModel::UpperHeight(u) + du[r]);
      }
    }
    const double dl[] = {2.5, 6.5, 11.0};
    for (int r = 0; r < 3; ++r) {
      int n = 0;
      for (double u : us) {
        const double x = kHalfWidth * u * (1 + 0.012 * dl[r]);
        add_bead("lower_lip_ring" + std::to_string(r + 1) + "_" + two(n++), {kAL, kALo}, x,
                 kSlitY - LipModel::LowerHeight(u) - dl[r]);
      }
    }
    for (double s : {-1.0, 1.0}) {
      add_bead("mouth_corner" + lr(s) + "_1", {kAL}, s * 28.5, kSlitY + 0.5);
      add_bead("mouth_corner" + lr(s) + "_2", {kAL}, s * 33, kSlitY - 0.5);
    }
  }
  // Nasolabial folds.
  for (double s : {-1.0, 1.0}) {
    for (int k = 0; k < 5; ++k) {
      const double tau = 0.1 + 0.2 * k;
      const double bow = 2.5 * std::sin(kPi * tau);
      const double ax = 16.5 + (31 - 16.5) * tau, ay = 23 + (-6 - 23) * tau;
      const double len = std::hypot(31 - 16.5, -6 - 23);
      const double nx = -(-6 - 23) / len, ny = (31 - 16.5) / len;  // lateral normal
      add_bead("nasolabial" + lr(s) + "_" + two(k), {"nasolabial", "cheek"}, s * (ax + bow * nx),
               ay + bow * ny);
    }
  }
  // Cheeks.
  for (double s : {-1.0, 1.0}) {
    int n = 0;
    for (double y : {34.0, 24.0, 14.0, 4.0, -6.0, -16.0}) {
      for (double t : {0.38, 0.5, 0.63, 0.77, 0.92}) {
        add_bead_theta("cheek" + lr(s) + "_" + two(n++), {"cheek"}, s * t, y);
      }
    }
    n = 0;
    for (double y : {-22.0, -8.0, 6.0}) {
      for (double t : {1.05, 1.2, 1.35}) {
        add_bead_theta("ramus" + lr(s) + "_" + two(n++), {"ramus"}, s * t, y);
      }
    }
  }
  // Chin.
  {
    int n = 0;
    for (double y : {-24.0, -31.0, -38.0}) {
      for (double x : {-16.0, -8.0, 0.0, 8.0, 16.0}) {
        if (x == 0 && y == -31) {
          add_bead("pogonion", {"chin"}, 0, -31, false);
        } else {
          add_bead("chin_" + two(n++), {"chin"}, x, y);
        }
      }
    }
  }
  // Jaw line, from the chin to the jaw angles.
  const std::string kJL(grp::kJawLine), kTh(grp::kThroat);
  add_bead("menton", {kJL, "chin"}, 0, -43, false);
  for (double s : {-1.0, 1.0}) {
    int n = 0;
    for (double t : {0.12, 0.27, 0.42, 0.57, 0.72, 0.87, 1.02, 1.17}) {
      add_bead_theta("jaw" + lr(s) + "_" + two(n++), {kJL}, s * t, head.JawLineY(t) + 1.5);
    }
  }
  // Under the chin and on the throat.
  {
    int n = 0;
    for (double y : {-48.0, -53.0, -58.0}) {
      for (double x : {-20.0, -10.0, 0.0, 10.0, 20.0}) {
        add_bead("under_chin_" + two(n++), {kTh, "under_chin"}, x, y);
      }
    }
    for (double s : {-1.0, 1.0}) {
      for (double y : {-52.0, -58.0}) {
        for (double t : {0.55, 0.8}) {
          add_bead_theta("under_chin_" + two(n++), {kTh, "under_chin"}, s * t, y);
        }
      }
    }
    n = 0;
    for (double y : {-66.0, -74.0, -82.0, -90.0, -98.0}) {
      for (double x : {-18.0, -9.0, 0.0, 9.0, 18.0}) {
        add_bead("throat_" + two(n++), {kTh}, x, y);
      }
    }
  }

  // The 30 lip points: outer contour (16, in order from the right corner over the upper lip
  // to the left corner and back under the lower lip), inner contour (12, likewise), and the
  // two mid points of the red lips.
  const std::string kLips(grp::kLips), kUL(grp::kUpperLip), kLL(grp::kLowerLip);
  const std::string kCorner(grp::kLipCorners);  // the sign of lips4 (the smile raises them)
  auto add_lip = [&](const std::string& name, PointSpec::Kind kind, int lip, double u, double t,
                     std::vector<std::string> groups) {
    PointSpec spec;
    spec.kind = kind;
    spec.lip = lip;
    spec.u = u;
    spec.t = t;
    const LipSection rest = lips.Rest(u);
    spec.rest =
        kind == PointSpec::kInnerCorner ? 0.5 * (rest.inner[0] + rest.inner[1]) : rest.At(lip, t);
    groups.insert(groups.begin(), kLips);
    points.push_back({name, with_side(std::move(groups), spec.rest.x())});
    point_spec.push_back(spec);
  };
  {
    const double outer_u[] = {-0.72, -0.45, -0.2, 0.0, 0.2, 0.45, 0.72};
    int n = 0;
    add_lip("lip_outer_" + two(n++), PointSpec::kLip, 0, -1, 0, {kUL, kLL, kCorner});
    for (double u : outer_u) add_lip("lip_outer_" + two(n++), PointSpec::kLip, 0, u, 0, {kUL});
    add_lip("lip_outer_" + two(n++), PointSpec::kLip, 0, 1, 0, {kUL, kLL, kCorner});
    for (int k = 6; k >= 0; --k) {
      add_lip("lip_outer_" + two(n++), PointSpec::kLip, 1, outer_u[k], 0, {kLL});
    }
    const double inner_u[] = {-0.62, -0.3, 0.0, 0.3, 0.62};
    const double uc = 0.95;
    n = 0;
    add_lip("lip_inner_" + two(n++), PointSpec::kInnerCorner, 0, -uc, 1, {kUL, kLL});
    for (double u : inner_u) add_lip("lip_inner_" + two(n++), PointSpec::kLip, 0, u, 1, {kUL});
    add_lip("lip_inner_" + two(n++), PointSpec::kInnerCorner, 0, uc, 1, {kUL, kLL});
    for (int k = 4; k >= 0; --k) {
      add_lip("lip_inner_" + two(n++), PointSpec::kLip, 1, inner_u[k], 1, {kLL});
    }
    add_lip("lip_mid_00", PointSpec::kLip, 0, 0, 0.5, {kUL});
    add_lip("lip_mid_01", PointSpec::kLip, 1, 0, 0.5, {kLL});
  }

  // Teeth.
  {
    PointSpec lt;
    lt.kind = PointSpec::kLowerIncisors;
    lt.rest = Vector3d(0, 2.0, -2.5);
    points.push_back({"LT", {std::string(grp::kLowerIncisors)}});
    point_spec.push_back(lt);
    PointSpec ui;
    ui.kind = PointSpec::kUpperIncisors;
    ui.rest = Vector3d::Zero();
    points.push_back({"upper_incisors", {std::string(grp::kUpperIncisors)}});
    point_spec.push_back(ui);
  }
}

// ---------------------------------------------------------------------------------------------

VirtualSpeaker::VirtualSpeaker(std::uint64_t seed) {
  core::Rng rng(seed);
  auto sym = [&rng](double a) { return a * (2 * core::UniformUnit(rng) - 1); };
  detail::Asymmetry asym;
  asym.width = sym(0.015);
  asym.nose_x = sym(0.8);
  asym.eye_dy = sym(1.0);
  asym.cheek_dy = sym(1.0);
  asym.jaw_width = sym(0.015);
  auto a = std::make_shared<Anatomy>(asym);
  for (int lip = 0; lip < 2; ++lip) {
    a->contour0[lip].resize(kContourSamples);
    a->contour_w[lip].resize(kContourSamples);
    for (int k = 0; k < kContourSamples; ++k) {
      const double u = ContourU(k);
      a->contour0[lip][k] = a->lips.Rest(u).outer[lip];
      // The jaw weight is singular at the corners (it takes every value between the lips'
      // there): along each contour take its limit, so that the lips' pull stays continuous.
      const double uc = std::clamp(u, -0.99, 0.99);
      a->contour_w[lip][k] = JawWeight(a->head, a->lips.Rest(uc).outer[lip]);
    }
  }
  a->BuildMesh();
  a->BuildPoints(rng);
  anatomy_ = std::move(a);
}

const std::vector<tracker::ModelPoint>& VirtualSpeaker::points() const { return anatomy_->points; }

const Mesh& VirtualSpeaker::rest_mesh() const { return anatomy_->rest_mesh; }

Posture VirtualSpeaker::Articulate(const Controls& c, std::uint64_t token_seed) const {
  const Anatomy& a = *anatomy_;
  const Token token = MakeToken(token_seed);

  LipDrive drive;
  drive.jaw.angle_rad = (c.jaw_open_deg + token.d_jaw_deg) * kPi / 180;
  drive.jaw.protrusion_mm = c.jaw_protrusion_mm + token.d_jaw_prot;
  drive.rounding = c.lip_rounding;
  drive.extra_protrusion = c.lip_protrusion_mm;
  drive.lower_raise = c.lower_lip_raise_mm;
  drive.upper_raise = c.upper_lip_raise_mm;
  drive.smile = std::max(0.0, c.smile + token.d_smile);
  drive.d_width = token.d_width;
  drive.d_protrusion = token.d_prot;
  drive.d_lower = token.d_lower;
  drive.d_upper = token.d_upper;
  drive.d_corner_y = {token.d_corner[0], token.d_corner[1]};
  const double larynx = c.larynx_mm + token.d_larynx;

  // How the outer contours move beyond what the jaw alone does to the skin there: the lips'
  // pull on the surrounding skin.
  std::array<std::vector<Vector3d>, 2> pull;
  for (int lip = 0; lip < 2; ++lip) pull[lip].resize(kContourSamples);
  for (int k = 0; k < kContourSamples; ++k) {
    const LipSection s = a.lips.Section(drive, ContourU(k));
    for (int lip = 0; lip < 2; ++lip) {
      pull[lip][k] = s.outer[lip] - drive.jaw.Move(a.contour0[lip][k], a.contour_w[lip][k]);
    }
  }
  auto skin_at = [&](int i) {
    return a.SkinPosition(a.skin[i], drive, pull, token, drive.smile, larynx);
  };

  Posture out;
  // Mesh.
  std::vector<LipSection> sections;
  sections.reserve(a.lip_column_u.size());
  for (double u : a.lip_column_u) sections.push_back(a.lips.Section(drive, u));
  const Mesh& rest = a.rest_mesh;
  out.mesh.triangles = rest.triangles;
  out.mesh.materials = rest.materials;
  out.mesh.vertices.resize(3, rest.vertices.cols());
  for (Eigen::Index i = 0; i < rest.vertices.cols(); ++i) {
    const VertexSpec& v = a.vertex_spec[i];
    const Vector3d p0 = rest.vertices.col(i);
    Vector3d p = p0;
    switch (v.kind) {
      case VertexSpec::kSkin:
        p = skin_at(v.skin);
        break;
      case VertexSpec::kLip:
        p = sections[v.section].At(v.lip, v.t) + token.At(p0, a.vertex_mobile[i]);
        break;
      case VertexSpec::kLipOffset:
        p = sections[v.section].inner[v.lip] + v.offset + token.At(p0, a.vertex_mobile[i]);
        break;
      case VertexSpec::kRigid:
        p = p0;
        break;
      case VertexSpec::kJawRigid:
        p = drive.jaw.Move(p0, 1.0);
        break;
      // The back of the mouth cavity: fixed to the skull (upper) or carried by the jaw (lower);
      // it does not yet follow the width of the lips' inner contour.
      case VertexSpec::kCavityUpper:
        p = p0;
        break;
      case VertexSpec::kCavityLower:
        p = drive.jaw.Move(p0, 1.0);
        break;
    }
    out.mesh.vertices.col(i) = p;
  }

  // Points and normals.
  const Eigen::Index n = static_cast<Eigen::Index>(a.points.size());
  out.points.resize(3, n);
  out.normals.resize(3, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const PointSpec& s = a.point_spec[i];
    Vector3d p = Vector3d::Zero(), nrm = Vector3d::UnitZ();
    switch (s.kind) {
      case PointSpec::kSkin: {
        p = skin_at(s.skin[0]);
        nrm = (skin_at(s.skin[1]) - skin_at(s.skin[2]))
                  .cross(skin_at(s.skin[3]) - skin_at(s.skin[4]));
        break;
      }
      case PointSpec::kLip:
      case PointSpec::kInnerCorner: {
        const double h = 0.01;
        auto surf = [&](int lip, double u, double t) {
          const Vector3d q = a.lips.Section(drive, u).At(lip, t);
          const Vector3d q0 = a.lips.Rest(u).At(lip, t);
          return Vector3d(q + token.At(q0, SmoothStep(45, 30, q0.y())));
        };
        auto lip_normal = [&](int lip, double u, double t) {
          u = std::clamp(u, -0.97, 0.97);  // the lips vanish at the corners
          const double t0 = std::max(0.0, t - h), t1 = std::min(1.0, t + h);
          const double u0 = std::max(-1.0, u - h), u1 = std::min(1.0, u + h);
          const Vector3d du = surf(lip, u1, t) - surf(lip, u0, t);
          const Vector3d dt = surf(lip, u, t1) - surf(lip, u, t0);
          return Vector3d(lip == 0 ? dt.cross(du) : du.cross(dt));
        };
        if (s.kind == PointSpec::kLip) {
          p = surf(s.lip, s.u, s.t);
          nrm = lip_normal(s.lip, s.u, s.t);
        } else {
          p = 0.5 * (surf(0, s.u, 1) + surf(1, s.u, 1));
          nrm = lip_normal(0, s.u, 1).normalized() + lip_normal(1, s.u, 1).normalized();
        }
        break;
      }
      case PointSpec::kLowerIncisors:
        p = drive.jaw.Move(s.rest, 1.0);
        nrm = drive.jaw.Move(s.rest + Vector3d::UnitZ(), 1.0) - p;
        break;
      case PointSpec::kUpperIncisors:
        p = s.rest;
        nrm = Vector3d::UnitZ();
        break;
    }
    out.points.col(i) = p;
    out.normals.col(i) = nrm.normalized();
  }
  return out;
}

}  // namespace plavis::speaker
