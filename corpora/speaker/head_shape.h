#pragma once
// The virtual speaker's rest skin surface (internal to corpora/speaker): a head and neck built as
// a generalised cylinder around a vertical axis, with superelliptic cross-sections whose sizes
// follow adult anthropometric profiles (docs/SPEAKER.md, "The speaker's targets"), plus sculpted
// features (nose, eye sockets and lids, brows, cheekbones, nasolabial folds, philtrum, chin, jaw
// line, larynx, ears). Millimetres, skull frame (origin at the lower junction of the upper
// incisors, x to the speaker's left, y up, z out of the face).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

namespace plavis::speaker::detail {

/// Smooth Hermite step: 0 for x ≤ a, 1 for x ≥ b (a > b gives the mirrored step).
double SmoothStep(double a, double b, double x);
/// x².
inline double Sq(double x) { return x * x; }
/// Gaussian bump of standard deviations sx, sy at offset (dx, dy): 1 at its centre.
double Gauss(double dx, double sx, double dy, double sy);

/// A monotone piecewise-cubic (Fritsch–Carlson) profile through (x, y) knots, constant
/// outside them.
class Profile {
 public:
  Profile(std::vector<double> xs, std::vector<double> ys);
  double operator()(double x) const;

 private:
  std::vector<double> xs_, ys_, slopes_;
};

/// A profile smoothed by a Gaussian of standard deviation `sigma` (sampled every `step`, read
/// back by cubic Hermite interpolation), so that the sculpt's curvature varies smoothly.
class SmoothProfile {
 public:
  SmoothProfile(const Profile& profile, double lo, double hi, double sigma, double step = 0.25);
  double operator()(double x) const;

 private:
  double lo_, step_;
  std::vector<double> v_;
};

/// Fixed landmarks of the sculpt (rest posture), in mm.
struct Landmarks {
  static constexpr double kSlitY = 1.0;          ///< stomion (rest lip contact line)
  static constexpr double kMouthHalfWidth = 25;  ///< corner x at rest (mouth width 50 mm)
  static constexpr double kAxisZ = -85;          ///< z of the cylinder axis
  static constexpr double kTopY = 186;           ///< vertex of the head
  static constexpr double kBottomY = -140;       ///< neck cut
  static constexpr double kEyeRadius = 12;       ///< eyeball radius
};

/// The speaker's individual deviations (slight asymmetry), drawn from the anatomy seed.
struct Asymmetry {
  double width = 0;      ///< relative extra width of the left half (x > 0)
  double nose_x = 0;     ///< lateral shift of the nose, mm
  double eye_dy = 0;     ///< left eye higher than the right by this much, mm
  double cheek_dy = 0;   ///< left cheekbone higher than the right, mm
  double jaw_width = 0;  ///< relative extra width of the left jaw
};

/// The rest skin surface. A surface point is addressed by its chart coordinates (θ, y): θ the
/// azimuth around the axis (0 = straight ahead, > 0 toward the speaker's left), y the height.
class HeadShape {
 public:
  explicit HeadShape(const Asymmetry& asymmetry);

  /// Distance of the skin from the axis point (0, y, kAxisZ) in direction (sin θ, 0, cos θ).
  double Radius(double theta, double y) const;
  /// The skin point at chart coordinates (θ, y).
  Eigen::Vector3d Point(double theta, double y) const;
  /// Outward unit normal at (θ, y) (finite differences of Point).
  Eigen::Vector3d Normal(double theta, double y) const;
  /// θ of the front skin point at height y whose x equals `x` (|x| below the half-width).
  double ThetaForX(double x, double y) const;
  /// The front skin point at (x, y) (via ThetaForX).
  Eigen::Vector3d FrontPoint(double x, double y) const;

  /// Eyeball centre (side = +1 left, −1 right).
  Eigen::Vector3d EyeCenter(int side) const;
  /// Height of the lower border of the mandible at azimuth θ (chin to jaw angle).
  double JawLineY(double theta) const;
  /// Whether a rest point is within a nostril opening (for materials).
  bool InNostril(const Eigen::Vector3d& p) const;
  /// Whether a rest point is on an eyebrow.
  bool InBrow(const Eigen::Vector3d& p) const;
  /// Whether a rest point is under the hair (scalp).
  bool InHair(const Eigen::Vector3d& p) const;

  const Asymmetry& asymmetry() const { return asym_; }

 private:
  double BaseRadius(double theta, double y) const;
  double FeatureOffset(double xb, double y, double theta) const;
  double EyeAdjust(double theta, double y, double r) const;

  Asymmetry asym_;
  SmoothProfile wx_, zf_, zb_, nf_;
};

}  // namespace plavis::speaker::detail
