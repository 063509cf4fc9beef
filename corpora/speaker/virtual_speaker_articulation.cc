// The virtual speaker's soft tissue and articulation: how each rest skin point follows the jaw,
// the lips, the smile and the larynx (skinning), the token-to-token variability, and the
// posture of the mesh and of the labelled points for a set of controls.

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "corpora/speaker/virtual_speaker.h"
#include "corpora/speaker/virtual_speaker_anatomy.h"

namespace plavis::speaker {
namespace detail {
namespace {

using Eigen::Vector3d;

constexpr double kPi = std::numbers::pi;

/// Wendland C2 falloff, 1 at d = 0, 0 from d = r on.
double Falloff(double d, double r) {
  if (d >= r) return 0;
  const double q = 1 - d / r;
  return q * q * q * q * (4 * d / r + 1);
}

// Amplitudes of the token variability (tuned so that a linear 7-parameter model of the 68
// visemes leaves a median residual of about 0.4 mm, as for the thesis's speakers).
constexpr int kTokenBumps = 16;
constexpr double kBumpMm = 0.7;

}  // namespace

// ---------------------------------------------------------------------------------------------
// Soft tissue: how each rest skin point follows the jaw, the lips, the smile and the larynx.

/// Across the mouth slit the jaw weight jumps from 0 (upper lip) to 1 (lower lip): the signed
/// angle under which the slit is seen from p is harmonic, continuous everywhere but on the
/// slit; far from the mouth a vertical ramp takes over. Below the mandible the weight decays
/// into the neck; behind the ramus it vanishes.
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

int Anatomy::AddSkinSample(const Vector3d& p0, const Vector3d& n0) {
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

Vector3d Anatomy::SkinPosition(const SkinSample& s, const LipDrive& drive,
                               const std::array<std::vector<Vector3d>, 2>& pull, const Token& token,
                               double smile, double larynx) const {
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
// Token-to-token variability.

Vector3d Token::At(const Vector3d& p0, double mobile) const {
  Vector3d d = Vector3d::Zero();
  if (mobile <= 0) return d;
  for (const Bump& b : bumps) {
    d += b.a * std::exp(-0.5 * (Sq(p0.x() - b.x) + Sq(p0.y() - b.y)) / Sq(b.sigma));
  }
  return d * mobile;
}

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

}  // namespace detail

// ---------------------------------------------------------------------------------------------
// Articulation: the controls and the token drive the lips and the jaw, which move the skin.

namespace {

using detail::Anatomy;
using detail::kContourSamples;
using detail::LipDrive;
using detail::LipSection;
using detail::PointSpec;
using detail::SmoothStep;
using detail::Token;
using detail::VertexSpec;
using Eigen::Vector3d;
using ContourPull = std::array<std::vector<Vector3d>, 2>;

constexpr double kPi = std::numbers::pi;

/// The drive of the lip model and the jaw for the controls, deviated by the token.
LipDrive DriveOf(const Controls& c, const Token& token) {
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
  return drive;
}

/// How the outer contours move beyond what the jaw alone does to the skin there: the lips'
/// pull on the surrounding skin.
ContourPull LipPull(const Anatomy& a, const LipDrive& drive) {
  ContourPull pull;
  for (int lip = 0; lip < 2; ++lip) pull[lip].resize(kContourSamples);
  for (int k = 0; k < kContourSamples; ++k) {
    const LipSection s = a.lips.Section(drive, detail::ContourU(k));
    for (int lip = 0; lip < 2; ++lip) {
      pull[lip][k] = s.outer[lip] - drive.jaw.Move(a.contour0[lip][k], a.contour_w[lip][k]);
    }
  }
  return pull;
}

/// One posture being computed: the anatomy moved by a drive, the lips' pull, a token and the
/// larynx.
class Poser {
 public:
  Poser(const Anatomy& a, const LipDrive& drive, const ContourPull& pull, const Token& token,
        double larynx)
      : a_(a), drive_(drive), pull_(pull), token_(token), larynx_(larynx) {}

  Mesh PoseMesh() const;
  /// Position and outward (not yet unit) normal of labelled point s.
  void PosePoint(const PointSpec& s, Vector3d* p, Vector3d* nrm) const;

 private:
  Vector3d SkinAt(int i) const {
    return a_.SkinPosition(a_.skin[i], drive_, pull_, token_, drive_.smile, larynx_);
  }
  Vector3d VertexAt(const VertexSpec& v, const Vector3d& p0, double mobile,
                    const std::vector<LipSection>& sections) const;
  Vector3d LipSurface(int lip, double u, double t) const;
  Vector3d LipNormal(int lip, double u, double t) const;

  const Anatomy& a_;
  const LipDrive& drive_;
  const ContourPull& pull_;
  const Token& token_;
  double larynx_;
};

Vector3d Poser::VertexAt(const VertexSpec& v, const Vector3d& p0, double mobile,
                         const std::vector<LipSection>& sections) const {
  switch (v.kind) {
    case VertexSpec::kSkin:
      return SkinAt(v.skin);
    case VertexSpec::kLip:
      return sections[v.section].At(v.lip, v.t) + token_.At(p0, mobile);
    case VertexSpec::kLipOffset:
      return sections[v.section].inner[v.lip] + v.offset + token_.At(p0, mobile);
    case VertexSpec::kRigid:
      return p0;
    case VertexSpec::kJawRigid:
      return drive_.jaw.Move(p0, 1.0);
    // The back of the mouth cavity: fixed to the skull (upper) or carried by the jaw (lower);
    // it does not yet follow the width of the lips' inner contour.
    case VertexSpec::kCavityUpper:
      return p0;
    case VertexSpec::kCavityLower:
      return drive_.jaw.Move(p0, 1.0);
  }
  return p0;
}

Mesh Poser::PoseMesh() const {
  std::vector<LipSection> sections;
  sections.reserve(a_.lip_column_u.size());
  for (double u : a_.lip_column_u) sections.push_back(a_.lips.Section(drive_, u));
  const Mesh& rest = a_.rest_mesh;
  Mesh mesh;
  mesh.triangles = rest.triangles;
  mesh.materials = rest.materials;
  mesh.vertices.resize(3, rest.vertices.cols());
  for (Eigen::Index i = 0; i < rest.vertices.cols(); ++i) {
    const Vector3d p0 = rest.vertices.col(i);
    mesh.vertices.col(i) = VertexAt(a_.vertex_spec[i], p0, a_.vertex_mobile[i], sections);
  }
  return mesh;
}

Vector3d Poser::LipSurface(int lip, double u, double t) const {
  const Vector3d q = a_.lips.Section(drive_, u).At(lip, t);
  const Vector3d q0 = a_.lips.Rest(u).At(lip, t);
  return Vector3d(q + token_.At(q0, SmoothStep(45, 30, q0.y())));
}

Vector3d Poser::LipNormal(int lip, double u, double t) const {
  constexpr double h = 0.01;
  u = std::clamp(u, -0.97, 0.97);  // the lips vanish at the corners
  const double t0 = std::max(0.0, t - h), t1 = std::min(1.0, t + h);
  const double u0 = std::max(-1.0, u - h), u1 = std::min(1.0, u + h);
  const Vector3d du = LipSurface(lip, u1, t) - LipSurface(lip, u0, t);
  const Vector3d dt = LipSurface(lip, u, t1) - LipSurface(lip, u, t0);
  return Vector3d(lip == 0 ? dt.cross(du) : du.cross(dt));
}

void Poser::PosePoint(const PointSpec& s, Vector3d* p, Vector3d* nrm) const {
  switch (s.kind) {
    case PointSpec::kSkin:
      *p = SkinAt(s.skin[0]);
      *nrm = (SkinAt(s.skin[1]) - SkinAt(s.skin[2])).cross(SkinAt(s.skin[3]) - SkinAt(s.skin[4]));
      return;
    case PointSpec::kLip:
      *p = LipSurface(s.lip, s.u, s.t);
      *nrm = LipNormal(s.lip, s.u, s.t);
      return;
    case PointSpec::kInnerCorner:
      *p = 0.5 * (LipSurface(0, s.u, 1) + LipSurface(1, s.u, 1));
      *nrm = LipNormal(0, s.u, 1).normalized() + LipNormal(1, s.u, 1).normalized();
      return;
    case PointSpec::kLowerIncisors:
      *p = drive_.jaw.Move(s.rest, 1.0);
      *nrm = drive_.jaw.Move(s.rest + Vector3d::UnitZ(), 1.0) - *p;
      return;
    case PointSpec::kUpperIncisors:
      *p = s.rest;
      *nrm = Vector3d::UnitZ();
      return;
  }
}

}  // namespace

Posture VirtualSpeaker::Articulate(const Controls& c, std::uint64_t token_seed) const {
  const Anatomy& a = *anatomy_;
  const Token token = detail::MakeToken(token_seed);
  const LipDrive drive = DriveOf(c, token);
  const double larynx = c.larynx_mm + token.d_larynx;
  const ContourPull pull = LipPull(a, drive);
  const Poser poser(a, drive, pull, token, larynx);

  Posture out;
  out.mesh = poser.PoseMesh();
  const Eigen::Index n = static_cast<Eigen::Index>(a.points.size());
  out.points.resize(3, n);
  out.normals.resize(3, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    Vector3d p = Vector3d::Zero(), nrm = Vector3d::UnitZ();
    poser.PosePoint(a.point_spec[i], &p, &nrm);
    out.points.col(i) = p;
    out.normals.col(i) = nrm.normalized();
  }
  return out;
}

}  // namespace plavis::speaker
