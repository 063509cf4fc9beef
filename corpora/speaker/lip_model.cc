#include "corpora/speaker/lip_model.h"

#include <algorithm>
#include <cmath>

namespace plavis::speaker::detail {
namespace {

using Eigen::Vector3d;

constexpr int kTableSize = 401;
constexpr double kArch = 0.016;  // curvature of the dental arch seen by the corners, 1/mm
// Rest compression of the closed lips (teeth together, lips relaxed): the free edges would
// overlap by 2 mm; the upper lip takes 40 % of it, the lower lip (more compliant) 60 %.
constexpr double kRestOverlap = 2.0, kUpperShare = 0.4;
// Rounding everts the red lips (their borders move outward, linearly with the rounding) and
// opens a small aperture between their free edges (rounded side only).
constexpr double kAperture = 0.9;

/// Profile of the inner lens (mouth opening) along the mouth, 0 beyond the inner corners.
double InnerProfile(double u) {
  const double r = 1 - Sq(u / LipModel::kInnerCorner);
  return r <= 0 ? 0.0 : std::pow(r, 0.8);
}
/// Blend from the corner (0) to the middle of the lips (1).
double MiddleWeight(double u) { return std::pow(std::max(0.0, 1 - u * u), 0.7); }

/// The whole mouth's shape for a drive.
struct MouthShape {
  double rho = 0, rp = 0, rm = 0;  ///< rounding in [−1, 1]; its rounded and its spread part
  double kx = 1;                   ///< width scale of the mouth
  double vol = 1;                  ///< height scale of the lips (volume conservation)
  double prot = 0;                 ///< protrusion, mm
};

MouthShape MouthShapeOf(const LipDrive& d) {
  MouthShape m;
  m.rho = std::clamp(d.rounding, -1.0, 1.0);
  m.rp = std::max(m.rho, 0.0);
  m.rm = std::max(-m.rho, 0.0);
  const double jaw_deg = d.jaw.angle_rad * 180 / 3.14159265358979323846;
  constexpr double kHalfWidth = LipModel::kHalfWidth;
  // Mouth width: spreading widens, rounding narrows it (faster and faster), the smile widens
  // it, a wide jaw opening draws the corners in a little.
  double w =
      kHalfWidth - 6.5 * m.rho - 3.5 * m.rho * m.rho + 3.0 * d.smile - 0.10 * jaw_deg + d.d_width;
  w = std::max(w, 10.0);
  m.kx = w / kHalfWidth;
  // Volume conservation: a narrower mouth has taller lips.
  m.vol = std::pow(kHalfWidth / w, 0.45);
  // Protrusion: rounding protrudes (up to ~7 mm, 8 with the everted red lip), spreading retracts a
  // little.
  m.prot = 7.0 * std::pow(m.rp, 1.25) + d.extra_protrusion - 1.0 * m.rm + d.d_protrusion;
  return m;
}

/// The corner's own motion (smile, lip raising) on side `side` (0 right, 1 left).
Vector3d CornerOwnMotion(const LipDrive& d, int side) {
  return Vector3d(0,
                  4.0 * d.smile + 0.25 * d.upper_raise + 0.2 * d.lower_raise + d.d_corner_y[side],
                  -2.5 * d.smile);
}

/// Where the column at u goes across the mouth: its weights and its slide.
struct Column {
  double phi = 0, f = 0;  ///< MiddleWeight and InnerProfile at u
  double x = 0;           ///< x of the column, mm
  double dz_arch = 0;     ///< the corners slide along the arch, mm
  double pz = 0;          ///< protrusion at u, mm
};

Column ColumnAt(double u, const MouthShape& m) {
  Column c;
  c.phi = MiddleWeight(u);
  c.f = InnerProfile(u);
  const double x0 = LipModel::kHalfWidth * u;
  c.x = m.kx * x0;
  c.dz_arch = kArch * x0 * x0 * (1 - m.kx * m.kx);
  c.pz = m.prot * (1 - 0.55 * u * u);
  return c;
}

/// Upper lip (s.outer[0], s.inner[0]): hangs from the skin of the upper face; raised by its own
/// muscles.
void PlaceUpperLip(const Vector3d& ou0, const Vector3d& i0, double u, const LipDrive& d,
                   const MouthShape& m, const Column& c, const Vector3d& corner, LipSection& s) {
  const double phi = c.phi, f = c.f;
  const double dyb =
      (1 - phi) * corner.y() + phi * (0.85 * d.upper_raise + 1.2 * m.rho + d.d_upper);
  const double dzb = (1 - phi) * corner.z() + c.dz_arch + c.pz;
  const double hvu = LipModel::UpperHeight(u) * (m.vol - 1);
  s.outer[0] = Vector3d(c.x, ou0.y() + dyb + 0.5 * hvu, ou0.z() + dzb);
  s.inner[0] =
      Vector3d(c.x,
               i0.y() + dyb - 1.2 * m.rho * phi - 0.5 * hvu - kUpperShare * kRestOverlap * f +
                   kAperture * m.rp * f + 0.15 * d.upper_raise * f,
               i0.z() + dzb);
}

/// Lower lip (s.outer[1], s.inner[1]): carried by the jaw (more toward the middle), raised (and
/// drawn back) by its own muscles, everted by rounding.
void PlaceLowerLip(const Vector3d& ol0, const Vector3d& i0, double u, const LipDrive& d,
                   const MouthShape& m, const Column& c, const Vector3d& corner_own,
                   LipSection& s) {
  const double phi = c.phi, f = c.f;
  const double wl = 0.45 + 0.5 * phi;
  Vector3d ol = d.jaw.Move(ol0, wl);
  Vector3d il = d.jaw.Move(i0 + Vector3d(0, (1 - kUpperShare) * kRestOverlap * f, 0), wl);
  const double hvl = LipModel::LowerHeight(u) * (m.vol - 1);
  const Vector3d own = (1 - phi) * corner_own;
  ol.x() = c.x;
  il.x() = c.x;
  ol.y() += own.y() + phi * (0.7 * d.lower_raise - 1.0 * m.rho + 0.5 * d.d_lower) - 0.5 * hvl;
  ol.z() += own.z() + c.dz_arch + (1 - 0.1 * phi) * c.pz - 0.56 * d.lower_raise * phi;
  il.y() += own.y() + phi * (d.lower_raise + d.d_lower) - kAperture * m.rp * f + 0.5 * hvl;
  il.z() += own.z() + c.dz_arch + (1 - 0.1 * phi) * c.pz - 0.8 * d.lower_raise * phi;
  s.outer[1] = ol;
  s.inner[1] = il;
}

/// How much more (or less) than at rest each lip is compressed: dcu upper, dcl lower, mm.
struct Compression {
  double dcu = 0, dcl = 0;
};

/// Contact: where the free edges would overlap, they meet (never cross) and both lips are
/// compressed; compressed lips bulge forward and push their borders outward.
Compression PressLips(double f, LipSection& s) {
  Vector3d &iu = s.inner[0], &il = s.inner[1];
  const double overlap = il.y() - iu.y();
  double cu = 0, cl = 0;
  if (overlap > 0) {
    s.contact = true;
    const double yc = iu.y() + kUpperShare * overlap;
    cu = kUpperShare * overlap;
    cl = (1 - kUpperShare) * overlap;
    const double k = std::min(1.0, overlap / 1.0);
    const double zc = kUpperShare * iu.z() + (1 - kUpperShare) * il.z();
    iu.y() = il.y() = yc;
    iu.z() += k * (zc - iu.z());
    il.z() += k * (zc - il.z());
  }
  Compression c;
  c.dcu = cu - kUpperShare * kRestOverlap * f;
  c.dcl = cl - (1 - kUpperShare) * kRestOverlap * f;
  s.outer[0].y() += 0.2 * c.dcu;
  s.outer[0].z() += 0.25 * c.dcu;
  s.outer[1].y() -= 0.2 * c.dcl;
  s.outer[1].z() += 0.25 * c.dcl;
  return c;
}

/// The mid contours: the red lips bulge out between their borders (more when rounded or
/// compressed).
void PlaceMidContours(double u, const MouthShape& m, const Compression& c, LipSection& s) {
  const double g = std::sqrt(std::max(0.0, 1 - u * u));
  const double pout = 1 + 0.35 * m.rp - 0.3 * m.rm;
  const double bu = 3.0 * g * pout + 0.45 * c.dcu, bl = 3.4 * g * pout + 0.45 * c.dcl;
  s.mid[0] = 0.5 * (s.outer[0] + s.inner[0]) + Vector3d(0, 0, bu);
  s.mid[1] = 0.5 * (s.outer[1] + s.inner[1]) + Vector3d(0, 0, bl);
}

}  // namespace

Vector3d Jaw::Move(const Vector3d& p, double w) const {
  const double a = w * angle_rad;
  const double ca = std::cos(a), sa = std::sin(a);
  const double y = p.y() - kPivotY, z = p.z() - kPivotZ;
  Vector3d q(p.x(), kPivotY + y * ca - z * sa, kPivotZ + y * sa + z * ca);
  // The condyle glides forward and down the articular eminence: by the protrusion, and more
  // and more as the mouth opens wide (rotation first, translation later).
  const double deg = angle_rad * 180 / 3.14159265358979323846;
  const double glide = protrusion_mm + kGlidePerDeg2 * deg * std::abs(deg);
  q += w * glide * Vector3d(0, -0.25, 0.97);
  return q;
}

Vector3d LipSection::At(int lip, double t) const {
  const Vector3d& o = outer[lip];
  const Vector3d& i = inner[lip];
  const Vector3d c = 2 * mid[lip] - 0.5 * (o + i);
  return (1 - t) * (1 - t) * o + 2 * t * (1 - t) * c + t * t * i;
}

double LipModel::UpperHeight(double u) {
  const double au = std::abs(u);
  const double bow = 1 + 0.10 * std::exp(-Sq((au - 0.27) / 0.13)) - 0.09 * std::exp(-Sq(u / 0.09));
  return 8.0 * std::pow(std::max(0.0, 1 - u * u), 0.75) * bow;
}

double LipModel::LowerHeight(double u) { return 9.0 * std::pow(std::max(0.0, 1 - u * u), 0.65); }

Vector3d LipModel::Table::operator()(double u) const {
  const double f = std::clamp((u + 1) / 2 * (kTableSize - 1), 0.0, kTableSize - 1.000001);
  const int i = static_cast<int>(f);
  const double t = f - i;
  return (1 - t) * v[i] + t * v[i + 1];
}

LipModel::LipModel(const HeadShape& head) {
  const double ys = Landmarks::kSlitY;
  outer_u0_.v.resize(kTableSize);
  outer_l0_.v.resize(kTableSize);
  inner0_.v.resize(kTableSize);
  for (int k = 0; k < kTableSize; ++k) {
    const double u = -1 + 2.0 * k / (kTableSize - 1);
    const double x = kHalfWidth * u;
    const Vector3d pu = head.FrontPoint(x, ys + UpperHeight(u));
    const Vector3d pl = head.FrontPoint(x, ys - LowerHeight(u));
    outer_u0_.v[k] = Vector3d(x, pu.y(), pu.z());
    outer_l0_.v[k] = Vector3d(x, pl.y(), pl.z());
    const double g = std::sqrt(std::max(0.0, 1 - u * u));
    inner0_.v[k] = Vector3d(x, ys, 0.5 * (pu.z() + pl.z()) - 3.8 * std::pow(g, 1.2));
  }
}

LipSection LipModel::Section(const LipDrive& d, double u) const {
  const MouthShape m = MouthShapeOf(d);
  const int side = u < 0 ? 0 : 1;
  const Vector3d corner0 = outer_u0_(side == 0 ? -1.0 : 1.0);
  const Vector3d corner_jaw = d.jaw.Move(corner0, 0.45) - corner0;
  const Vector3d corner_own = CornerOwnMotion(d, side);
  const Vector3d corner = corner_jaw + corner_own;
  const Column c = ColumnAt(u, m);
  LipSection s;
  PlaceUpperLip(outer_u0_(u), inner0_(u), u, d, m, c, corner, s);
  PlaceLowerLip(outer_l0_(u), inner0_(u), u, d, m, c, corner_own, s);
  PlaceMidContours(u, m, PressLips(c.f, s), s);
  return s;
}

}  // namespace plavis::speaker::detail
