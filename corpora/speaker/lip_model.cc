#include "corpora/speaker/lip_model.h"

#include <algorithm>
#include <cmath>

namespace plavis::speaker::detail {
namespace {

using Eigen::Vector3d;

double Sq(double x) { return x * x; }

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
  const double rho = std::clamp(d.rounding, -1.0, 1.0);
  const double rp = std::max(rho, 0.0), rm = std::max(-rho, 0.0);
  const double jaw_deg = d.jaw.angle_rad * 180 / 3.14159265358979323846;

  // Mouth width: spreading widens, rounding narrows it (faster and faster), the smile widens
  // it, a wide jaw opening draws the corners in a little.
  double w = kHalfWidth - 6.5 * rho - 3.5 * rho * rho + 3.0 * d.smile - 0.10 * jaw_deg + d.d_width;
  w = std::max(w, 10.0);
  const double kx = w / kHalfWidth;
  // Volume conservation: a narrower mouth has taller lips.
  const double vol = std::pow(kHalfWidth / w, 0.45);
  // Protrusion: rounding protrudes (up to ~7 mm, 8 with the everted red lip), spreading retracts a
  // little.
  const double prot = 7.0 * std::pow(rp, 1.25) + d.extra_protrusion - 1.0 * rm + d.d_protrusion;

  const int side = u < 0 ? 0 : 1;
  const Vector3d corner0 = outer_u0_(side == 0 ? -1.0 : 1.0);
  const Vector3d corner_jaw = d.jaw.Move(corner0, 0.45) - corner0;
  const Vector3d corner_own(
      0, 4.0 * d.smile + 0.25 * d.upper_raise + 0.2 * d.lower_raise + d.d_corner_y[side],
      -2.5 * d.smile);
  const Vector3d corner = corner_jaw + corner_own;

  const double phi = MiddleWeight(u), f = InnerProfile(u);
  const double x0 = kHalfWidth * u, x = kx * x0;
  const double dz_arch = kArch * x0 * x0 * (1 - kx * kx);  // corners slide along the arch
  const double pz = prot * (1 - 0.55 * u * u);

  LipSection s;
  // Upper lip: hangs from the skin of the upper face; raised by its own muscles.
  const Vector3d ou0 = outer_u0_(u), i0 = inner0_(u), ol0 = outer_l0_(u);
  const double dyb = (1 - phi) * corner.y() + phi * (0.85 * d.upper_raise + 1.2 * rho + d.d_upper);
  const double dzb = (1 - phi) * corner.z() + dz_arch + pz;
  const double hvu = UpperHeight(u) * (vol - 1);
  Vector3d ou(x, ou0.y() + dyb + 0.5 * hvu, ou0.z() + dzb);
  Vector3d iu(x,
              i0.y() + dyb - 1.2 * rho * phi - 0.5 * hvu - kUpperShare * kRestOverlap * f +
                  kAperture * rp * f + 0.15 * d.upper_raise * f,
              i0.z() + dzb);

  // Lower lip: carried by the jaw (more toward the middle), raised (and drawn back) by its own
  // muscles, everted by rounding.
  const double wl = 0.45 + 0.5 * phi;
  Vector3d ol = d.jaw.Move(ol0, wl);
  Vector3d il = d.jaw.Move(i0 + Vector3d(0, (1 - kUpperShare) * kRestOverlap * f, 0), wl);
  const double hvl = LowerHeight(u) * (vol - 1);
  const Vector3d own = (1 - phi) * corner_own;
  ol.x() = x;
  il.x() = x;
  ol.y() += own.y() + phi * (0.7 * d.lower_raise - 1.0 * rho + 0.5 * d.d_lower) - 0.5 * hvl;
  ol.z() += own.z() + dz_arch + (1 - 0.1 * phi) * pz - 0.56 * d.lower_raise * phi;
  il.y() += own.y() + phi * (d.lower_raise + d.d_lower) - kAperture * rp * f + 0.5 * hvl;
  il.z() += own.z() + dz_arch + (1 - 0.1 * phi) * pz - 0.8 * d.lower_raise * phi;

  // Contact: where the free edges would overlap, they meet (never cross) and both lips are
  // compressed; compressed lips bulge forward and push their borders outward.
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
  const double dcu = cu - kUpperShare * kRestOverlap * f;
  const double dcl = cl - (1 - kUpperShare) * kRestOverlap * f;
  ou.y() += 0.2 * dcu;
  ou.z() += 0.25 * dcu;
  ol.y() -= 0.2 * dcl;
  ol.z() += 0.25 * dcl;

  const double g = std::sqrt(std::max(0.0, 1 - u * u));
  const double pout = 1 + 0.35 * rp - 0.3 * rm;
  const double bu = 3.0 * g * pout + 0.45 * dcu, bl = 3.4 * g * pout + 0.45 * dcl;
  s.outer[0] = ou;
  s.inner[0] = iu;
  s.mid[0] = 0.5 * (ou + iu) + Vector3d(0, 0, bu);
  s.outer[1] = ol;
  s.inner[1] = il;
  s.mid[1] = 0.5 * (ol + il) + Vector3d(0, 0, bl);
  return s;
}

}  // namespace plavis::speaker::detail
