#pragma once
// Internal to the virtual speaker (virtual_speaker*.cc): the anatomy built once per speaker —
// the soft tissue's skin samples, the rest mesh with what drives each vertex, the labelled
// points with what drives each — and the token variability. The anatomy is assembled in
// virtual_speaker.cc, its mesh in virtual_speaker_mesh.cc, its points in
// virtual_speaker_points.cc; virtual_speaker_articulation.cc moves all of it for a posture.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

#include "core/random.h"
#include "corpora/speaker/head_shape.h"
#include "corpora/speaker/lip_model.h"
#include "corpora/speaker/virtual_speaker.h"

namespace plavis::speaker::detail {

inline constexpr double kSlitY = Landmarks::kSlitY;
inline constexpr double kHalfWidth = Landmarks::kMouthHalfWidth;
inline constexpr int kContourSamples = 201;  // u samples of the outer contours driving the skin
inline constexpr double kLipFalloffMm = 30;  // reach of the lips' pull on the surrounding skin

/// The lip model's u of the k-th sample of the outer contours (−1 right corner … +1 left).
inline double ContourU(int k) { return -1 + 2.0 * k / (kContourSamples - 1); }

/// Weight with which skin at rest position p follows the jaw (virtual_speaker_articulation.cc).
double JawWeight(const HeadShape& head, const Eigen::Vector3d& p);

/// A rest skin point and how it follows the jaw, the lips, the smile and the larynx.
struct SkinSample {
  Eigen::Vector3d p0, n0;
  double w_jaw = 0;
  // Pull of the outer lip contours: nearest point of each and its falloff; beside the mouth
  // (beyond the corners) both contours pull, blended across the slit line.
  std::array<double, 2> u_near = {0, 0};
  std::array<double, 2> lip_pull = {0, 0};
  double w_smile = 0, side = 0;
  double w_larynx = 0, w_underchin = 0;
  double mobile = 0;  // where token variability acts
};

/// Token-to-token variability: a few smooth random bumps of the soft tissue plus small
/// deviations of the articulation itself, all drawn from the token seed.
struct Token {
  struct Bump {
    double x, y, sigma;
    Eigen::Vector3d a;
  };
  std::vector<Bump> bumps;
  double d_jaw_deg = 0, d_jaw_prot = 0, d_width = 0, d_prot = 0, d_lower = 0, d_upper = 0;
  double d_corner[2] = {0, 0};
  double d_larynx = 0, d_smile = 0;

  /// The bumps' displacement of rest point p0, scaled by its mobility.
  Eigen::Vector3d At(const Eigen::Vector3d& p0, double mobile) const;
};

/// The token of a seed (0: no variability).
Token MakeToken(std::uint64_t seed);

/// What drives a mesh vertex.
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
  int lip = 0;                                       // kLip, kLipOffset
  int section = 0;                                   // lip column (kLip, kLipOffset)
  double t = 0;                                      // kLip
  int skin = -1;                                     // kSkin
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  // kLipOffset
};

/// What drives a labelled point.
struct PointSpec {
  enum Kind : std::uint8_t { kSkin, kLip, kInnerCorner, kLowerIncisors, kUpperIncisors } kind;
  std::array<int, 5> skin = {-1, -1, -1, -1, -1};  // centre, θ+, θ−, y+, y−
  int lip = 0;
  double u = 0, t = 0;
  Eigen::Vector3d rest = Eigen::Vector3d::Zero();
};

struct Anatomy {
  HeadShape head;
  LipModel lips;
  // Rest outer contours sampled for the skin coupling, and their own jaw weights.
  std::array<std::vector<Eigen::Vector3d>, 2> contour0;
  std::array<std::vector<double>, 2> contour_w;

  std::vector<SkinSample> skin;
  Mesh rest_mesh;
  std::vector<VertexSpec> vertex_spec;
  std::vector<double> lip_column_u;
  std::vector<double> vertex_mobile;
  std::vector<tracker::ModelPoint> points;
  std::vector<PointSpec> point_spec;

  explicit Anatomy(const Asymmetry& a) : head(a), lips(head) {}

  /// Adds the skin sample at rest position p0 with normal n0; returns its index in `skin`.
  int AddSkinSample(const Eigen::Vector3d& p0, const Eigen::Vector3d& n0);
  /// Where skin sample s goes for a drive, the lips' pull on the outer contours, a token, the
  /// smile and the larynx.
  Eigen::Vector3d SkinPosition(const SkinSample& s, const LipDrive& drive,
                               const std::array<std::vector<Eigen::Vector3d>, 2>& pull,
                               const Token& token, double smile, double larynx) const;
  /// The rest mesh and what drives each vertex (virtual_speaker_mesh.cc).
  void BuildMesh();
  /// The labelled points and what drives each (virtual_speaker_points.cc); the beads' jitter
  /// is drawn from rng.
  void BuildPoints(core::Rng& rng);
};

}  // namespace plavis::speaker::detail
