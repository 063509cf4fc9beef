#include "corpora/speaker/head_shape.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace plavis::speaker::detail {
namespace {

using Eigen::Vector3d;
constexpr double kPi = std::numbers::pi;

/// Compact quartic bump: (1 − r²)² inside the unit ellipse, 0 outside.
double Bump(double dx, double sx, double dy, double sy) {
  const double r2 = Sq(dx / sx) + Sq(dy / sy);
  return r2 >= 1 ? 0.0 : Sq(1 - r2);
}
double SmoothMax(double a, double b, double k) {
  const double h = std::clamp(0.5 + 0.5 * (a - b) / k, 0.0, 1.0);
  return b + (a - b) * h + k * h * (1 - h);
}

// Lateral profile of the head at height y: half-width Wx, front and back depth of the midline
// (without nose, muzzle and chin, which are features), front superellipse exponent.
// Cranium dome above y = 105 is an ellipse; the tables cover the rest.
constexpr double kDomeY = 105, kDomeH = Landmarks::kTopY - kDomeY;

Profile MakeWx() {
  return Profile({-165, -130, -100, -80, -65, -52, -42, -30, -15, 0, 15, 30, 45, 60, 75, 90, 105},
                 {60, 55, 53, 53, 52, 51, 52, 54, 56, 58, 61, 63, 64, 67, 70, 74, 76});
}
Profile MakeZf() {
  return Profile({-165, -120, -95, -80, -68, -60, -54, -48, -43, -38, -31, -24, -17, -12,
                  -8,   1,    9,   15,  21,  30,  40,  50,  60,  71,  80,  90,  105},
                 {-30, -32, -33, -33, -34, -33, -27, -16, -5, 1.5, 4,  3,   1.8, 0.3,
                  2.5, 1,   5,   6,   8.1, 9,   7,   5,   4,  5,   10, 8.5, 4});
}
Profile MakeZb() {
  return Profile({-165, -130, -100, -70, -50, -30, -10, 10, 30, 60, 90, 105},
                 {-130, -137, -140, -142, -143, -147, -160, -172, -180, -184, -184, -183});
}
Profile MakeNf() {
  return Profile({-165, -70, -50, -30, 0, 40, 70, 100}, {2.0, 2.0, 2.1, 2.3, 2.35, 2.3, 2.2, 2.0});
}

// Nose: height over the base along the dorsum and half-width, by height.
const Profile& NoseHeight() {
  static const Profile p({19, 21, 23, 25.5, 28, 30, 32, 35, 40, 50, 60, 67, 72, 76},
                         {0, 0.5, 8, 17, 21.5, 23, 23, 21.5, 18.5, 13, 8.5, 4.5, 1.5, 0});
  return p;
}
const Profile& NoseHalfWidth() {
  static const Profile p({19, 22, 25, 28, 32, 40, 50, 60, 72},
                         {13, 15.5, 16.5, 16, 15.5, 15, 14, 13.5, 13});
  return p;
}

// Jaw-line warp: at the sides the lower border of the mandible is higher than at the chin.
double JawShift(double theta) { return 10 * SmoothStep(0.0, 1.3, std::abs(theta)); }

}  // namespace

double Gauss(double dx, double sx, double dy, double sy) {
  return std::exp(-0.5 * (Sq(dx / sx) + Sq(dy / sy)));
}

double SmoothStep(double a, double b, double x) {
  double t = (x - a) / (b - a);
  t = std::clamp(t, 0.0, 1.0);
  return t * t * (3 - 2 * t);
}

Profile::Profile(std::vector<double> xs, std::vector<double> ys)
    : xs_(std::move(xs)), ys_(std::move(ys)), slopes_(xs_.size(), 0.0) {
  const size_t n = xs_.size();
  std::vector<double> d(n - 1);
  for (size_t i = 0; i + 1 < n; ++i) d[i] = (ys_[i + 1] - ys_[i]) / (xs_[i + 1] - xs_[i]);
  slopes_[0] = d[0];
  slopes_[n - 1] = d[n - 2];
  for (size_t i = 1; i + 1 < n; ++i) {
    if (d[i - 1] * d[i] <= 0) {
      slopes_[i] = 0;
    } else {
      const double h0 = xs_[i] - xs_[i - 1], h1 = xs_[i + 1] - xs_[i];
      const double w1 = 2 * h1 + h0, w2 = h1 + 2 * h0;
      slopes_[i] = (w1 + w2) / (w1 / d[i - 1] + w2 / d[i]);
    }
  }
}

double Profile::operator()(double x) const {
  if (x <= xs_.front()) return ys_.front();
  if (x >= xs_.back()) return ys_.back();
  const size_t i = std::upper_bound(xs_.begin(), xs_.end(), x) - xs_.begin() - 1;
  const double h = xs_[i + 1] - xs_[i], t = (x - xs_[i]) / h;
  const double t2 = t * t, t3 = t2 * t;
  return (2 * t3 - 3 * t2 + 1) * ys_[i] + (t3 - 2 * t2 + t) * h * slopes_[i] +
         (-2 * t3 + 3 * t2) * ys_[i + 1] + (t3 - t2) * h * slopes_[i + 1];
}

SmoothProfile::SmoothProfile(const Profile& profile, double lo, double hi, double sigma,
                             double step)
    : lo_(lo), step_(step) {
  const int n = static_cast<int>(std::ceil((hi - lo) / step)) + 1;
  const int k = static_cast<int>(std::ceil(3 * sigma / step));
  std::vector<double> raw(n + 2 * k);
  for (int i = 0; i < n + 2 * k; ++i) raw[i] = profile(lo + (i - k) * step);
  std::vector<double> w(2 * k + 1);
  double sum = 0;
  for (int i = -k; i <= k; ++i) sum += w[i + k] = std::exp(-0.5 * Sq(i * step / sigma));
  v_.assign(n, 0.0);
  for (int i = 0; i < n; ++i) {
    double acc = 0;
    for (int j = -k; j <= k; ++j) acc += w[j + k] * raw[i + k + j];
    v_[i] = acc / sum;
  }
}

double SmoothProfile::operator()(double x) const {
  const int n = static_cast<int>(v_.size());
  double f = (x - lo_) / step_;
  f = std::clamp(f, 0.0, n - 1.000001);
  const int i = static_cast<int>(f);
  const double t = f - i;
  const double p0 = v_[std::max(i - 1, 0)], p1 = v_[i], p2 = v_[std::min(i + 1, n - 1)],
               p3 = v_[std::min(i + 2, n - 1)];
  const double m1 = 0.5 * (p2 - p0), m2 = 0.5 * (p3 - p1);
  const double t2 = t * t, t3 = t2 * t;
  return (2 * t3 - 3 * t2 + 1) * p1 + (t3 - 2 * t2 + t) * m1 + (-2 * t3 + 3 * t2) * p2 +
         (t3 - t2) * m2;
}

HeadShape::HeadShape(const Asymmetry& asymmetry)
    : asym_(asymmetry),
      wx_(MakeWx(), -180, 120, 3.0),
      zf_(MakeZf(), -180, 120, 2.2),
      zb_(MakeZb(), -180, 120, 4.0),
      nf_(MakeNf(), -180, 120, 6.0) {}

double HeadShape::BaseRadius(double theta, double y) const {
  const double zc = Landmarks::kAxisZ;
  double wx, af, ab;
  if (y > kDomeY) {
    const double e = std::sqrt(std::max(0.0, 1 - Sq((y - kDomeY) / kDomeH)));
    wx = wx_(kDomeY) * e;
    af = (zf_(kDomeY) - zc) * e;
    ab = (zc - zb_(kDomeY)) * e;
  } else {
    wx = wx_(y);
    // Below the mouth the front profile is read higher at the sides, so that the lower border
    // of the mandible rises from the chin to the jaw angle.
    const double shift = JawShift(theta) * SmoothStep(-18, -32, y);
    af = zf_(y - shift) - zc;
    ab = zc - zb_(y);
  }
  wx = std::max(wx, 1e-3);
  af = std::max(af, 1e-3);
  ab = std::max(ab, 1e-3);
  const double s = std::sin(theta), c = std::cos(theta);
  const double n = c > 0 ? nf_(y) : 2.0;
  const double a = c > 0 ? af : ab;
  double r = std::pow(std::pow(std::abs(s) / wx, n) + std::pow(std::abs(c) / a, n), -1.0 / n);
  const double side_width = s > 0 ? asym_.width : 0.0;
  const double jaw = s > 0 ? asym_.jaw_width * SmoothStep(-5, -35, y) : 0.0;
  return r * (1 + (side_width + jaw) * s * s);
}

double HeadShape::FeatureOffset(double xb, double y, double theta) const {
  const double front = SmoothStep(-0.15, 0.45, std::cos(theta));
  double off = 0;
  const double ax = std::abs(xb);
  const double side = xb >= 0 ? 1.0 : -1.0;

  // Muzzle: the dental arches push the perioral region forward.
  {
    const double m = SmoothStep(-20, -10, y) * SmoothStep(27, 18, y);
    off += 8 * m * std::exp(-0.5 * Sq(xb / 15));
  }
  // Nose.
  {
    const double dx = xb - asym_.nose_x;
    const double h = NoseHeight()(y), w = NoseHalfWidth()(y);
    const double u = dx / w;
    if (std::abs(u) < 1 && h > 0) off += h * std::pow(1 - u * u, 3);
    off += 2.5 * Gauss(dx, 6, y - 29, 4.5);  // tip lobule
    const double adx = std::abs(dx);
    off += 5.5 * Gauss(adx - 11.0, 3.6, y - 24.0, 3.0);  // alae
    // Alar crease: a shallow groove along the upper and outer rim of each ala.
    const double ra = std::hypot((adx - 10.5) / 1.0, (y - 24.0) / 0.85);
    off -= 0.9 * std::exp(-Sq((ra - 5.6) / 1.4)) * SmoothStep(9, 13, adx) * SmoothStep(21, 25, y);
    off -= 4.0 * Gauss(adx - 5.3, 1.9, y - 22.2, 1.0);  // nostrils
  }
  // Eye sockets and brows.
  for (int s : {-1, 1}) {
    const Vector3d e = EyeCenter(s);
    off -= 7.5 * Bump(xb - e.x(), 21, y - e.y() + 1, 16);
    const double bx = std::abs(xb);
    off += 3.2 * std::exp(-0.5 * Sq((y - 76.5 - 1.5 * std::sin(kPi * (bx - 10) / 44)) / 4.5)) *
           SmoothStep(6, 16, bx) * SmoothStep(58, 44, bx) * (xb * s > 0);
  }
  off -= 2.0 * Gauss(ax - 60, 7, y - 76, 9);  // temples
  // Cheekbones and cheeks.
  off += 4.5 * Gauss(ax - 47, 13, y - 43 - side * asym_.cheek_dy / 2, 9);
  // Nasolabial folds (line from the ala down and out, passing beside the mouth corner).
  {
    const double ax0 = 16.5, ay0 = 23, bx0 = 31, by0 = -6;
    const double lx = bx0 - ax0, ly = by0 - ay0, len = std::hypot(lx, ly);
    const double px = ax - ax0, py = y - ay0;
    const double tau = (px * lx + py * ly) / (len * len);
    const double d = (px * ly - py * lx) / len * -1;  // > 0 lateral (away from the mouth)
    const double env = SmoothStep(-0.1, 0.15, tau) * SmoothStep(1.15, 0.85, tau);
    // The fold bows outward in its middle.
    const double bow = 2.5 * std::sin(kPi * std::clamp(tau, 0.0, 1.0));
    const double db = d - bow;
    off -= 0.8 * std::exp(-Sq(db / 3.2)) * env;
    off += 1.6 * SmoothStep(-2, 8, db) * std::exp(-Sq(db / 24)) * env * SmoothStep(-16, 0, y) *
           SmoothStep(32, 18, y);
  }
  // Philtrum.
  {
    const double env = SmoothStep(9, 11.5, y) * SmoothStep(21, 18, y);
    off += env * (-0.5 * std::exp(-Sq(xb / 2.6)) + 0.3 * std::exp(-Sq((ax - 5.0) / 2.2)));
  }
  // Chin.
  off += 2.5 * Gauss(xb, 13, y + 31, 7);
  // Submandibular hollow below the jaw line, at the sides.
  {
    const double below = JawLineY(theta) - y;
    off -= 4.0 * SmoothStep(0, 9, below) * SmoothStep(0.25, 0.7, std::abs(theta)) *
           SmoothStep(-80, -60, y) * SmoothStep(1.9, 1.4, std::abs(theta));
  }
  // Larynx prominence.
  off += 2.5 * Gauss(xb, 7, y + 84, 9);
  off *= front;

  // Ears (behind the cheeks, on the sides of the head).
  {
    const double te = 1.62;
    const double dt = std::abs(theta) - te;
    const double ear = Bump(dt, 0.17, y - 38, 30);
    const double concha = Gauss(dt, 0.055, y - 33, 8);
    off += 11 * std::sqrt(ear) - 5 * concha * (ear > 0);
  }
  return off;
}

Vector3d HeadShape::EyeCenter(int side) const {
  const double x = side * 31.0, y = 59.5 + side * asym_.eye_dy / 2;
  return {x, y, -18.0};
}

double HeadShape::EyeAdjust(double theta, double y, double r) const {
  const double s = std::sin(theta), c = std::cos(theta);
  if (c < 0.3) return r;
  for (int side : {-1, 1}) {
    const Vector3d e = EyeCenter(side);
    const double dy = y - e.y();
    const double rad = Landmarks::kEyeRadius;
    if (std::abs(dy) >= rad) continue;
    const double rc = std::sqrt(rad * rad - dy * dy);
    // Ray from (0, kAxisZ) along (s, c) in the (x, z) plane against the circle (e.x, e.z), rc.
    const double ox = -e.x(), oz = Landmarks::kAxisZ - e.z();
    const double b = ox * s + oz * c;
    const double q = ox * ox + oz * oz - rc * rc;
    const double disc = b * b - q;
    if (disc <= 0) continue;
    const double r_eye = -b + std::sqrt(disc);
    // Fissure: almond between the inner and outer canthi.
    const double x = r * s;
    const double inner_x = side * 16.0, outer_x = side * 44.0;
    const double iy = e.y() - 1.3, oy = e.y() + 1.5;
    const double a = (x - inner_x) / (outer_x - inner_x);
    const double yc = iy + (oy - iy) * a;
    double hu, hl;
    if (a > 0 && a < 1) {
      const double sn = std::sin(kPi * a);
      hu = 5.0 * std::pow(sn, 0.7) * (1 + 0.25 * (0.5 - a));
      hl = 3.4 * std::pow(sn, 0.85);
    } else {
      const double out = std::min(std::abs(a), std::abs(a - 1)) * 28;
      hu = hl = -out;
    }
    const double inside = std::min(hu - (y - yc), (y - yc) + hl);
    const double fiss = SmoothStep(-0.4, 0.6, inside);
    const double lid = SmoothMax(r, r_eye + 1.3, 1.2);
    r = lid + (r_eye - 4 - lid) * fiss;
  }
  return r;
}

double HeadShape::Radius(double theta, double y) const {
  const double rb = BaseRadius(theta, y);
  const double r = rb + FeatureOffset(rb * std::sin(theta), y, theta);
  return EyeAdjust(theta, y, r);
}

Vector3d HeadShape::Point(double theta, double y) const {
  const double r = Radius(theta, y);
  return {r * std::sin(theta), y, Landmarks::kAxisZ + r * std::cos(theta)};
}

Vector3d HeadShape::Normal(double theta, double y) const {
  const double h = 1e-3, hy = 0.05;
  const Vector3d dt = Point(theta + h, y) - Point(theta - h, y);
  const Vector3d dy = Point(theta, y + hy) - Point(theta, y - hy);
  Vector3d n = dt.cross(dy);
  if (n.norm() < 1e-12) return Vector3d(std::sin(theta), 0, std::cos(theta));
  return n.normalized();
}

double HeadShape::ThetaForX(double x, double y) const {
  double lo = 0, hi = 1.45;
  const double ax = std::abs(x), sgn = x >= 0 ? 1.0 : -1.0;
  for (int it = 0; it < 50; ++it) {
    const double mid = 0.5 * (lo + hi);
    const double xm = Radius(sgn * mid, y) * std::sin(mid);
    (xm < ax ? lo : hi) = mid;
  }
  return sgn * 0.5 * (lo + hi);
}

Vector3d HeadShape::FrontPoint(double x, double y) const { return Point(ThetaForX(x, y), y); }

double HeadShape::JawLineY(double theta) const { return -44.0 + JawShift(theta); }

bool HeadShape::InNostril(const Vector3d& p) const {
  const double dx = std::abs(p.x() - asym_.nose_x) - 5.3;
  return p.z() > 4 && Sq(dx / 2.3) + Sq((p.y() - 22.2) / 1.2) < 1;
}

bool HeadShape::InBrow(const Vector3d& p) const {
  const double bx = std::abs(p.x());
  if (bx < 12 || bx > 52 || p.z() < -45) return false;
  const double yb = 77.5 + 2.5 * std::sin(kPi * (bx - 12) / 40) - 0.04 * (bx - 12);
  const double half = 2.6 * (1 - 0.5 * SmoothStep(30, 52, bx));
  return std::abs(p.y() - yb) < half;
}

bool HeadShape::InHair(const Vector3d& p) const {
  const double theta = std::atan2(p.x(), p.z() - Landmarks::kAxisZ);
  const double at = std::abs(theta);
  const double line = 126 - 36 * SmoothStep(0.55, 1.15, at) - 70 * SmoothStep(1.75, 2.1, at) -
                      55 * SmoothStep(2.3, 3.1, at);
  return p.y() > line;
}

}  // namespace plavis::speaker::detail
