#pragma once
// A hand-made shape model for the tests of tracker/eval: 8 points (the lip landmarks and a
// chin bead) and 2 parameters whose displacements are chosen so that every error has a closed
// form (derived in the comments below and used by eval_*_test.cc).
//
// Mean X0 (mm, skull frame):            jaw1 per σ        lips1 per σ
//  0 lip_outer_00 (−25, 0, 5) corner     0                 (−1, 0, 0)
//  1 lip_outer_08 ( 25, 0, 5) corner     0                 (+1, 0, 0)
//  2 lip_inner_03 (  0, 3, 10) upper     0                 0
//  3 lip_inner_02 ( −8, 2.5, 9) upper    0                 0
//  4 lip_inner_09 (  0, −4, 9) lower     (0, −2, 0)        0
//  5 lip_mid_00   (  0, 6, 14) upper     0                 (0, 0, 2)
//  6 lip_mid_01   (  0, −8, 12) lower    (0, −2, 1)        (0, 0, 2)
//  7 chin         (  0, −40, 5) bead     (0, −4, 0)        0
// At α = (a, b): A' = 50 + 2b, B' = 3 − (−4 − 2a) = 7 + 2a, Pi = 12 + a + 2b, Ps = 14 + 2b.
// Between α and α + (da, db) the squared displacements sum to
//   2db² (corners) + 4da² (4) + 4db² (5) + 4da² + (da + 2db)² (6) + 16da² (7)
//   = 24da² + 6db² + (da + 2db)², so RMS = sqrt(that / 8).

#include "tracker/model/shape_model.h"

namespace plavis::tracker::eval_testing {

inline ShapeModel HandModel() {
  const std::vector<std::string> lips_corner = {"lips", "upper_lip", "lower_lip", "lip_corners"};
  std::vector<ModelPoint> points = {
      {"lip_outer_00", lips_corner},           {"lip_outer_08", lips_corner},
      {"lip_inner_03", {"lips", "upper_lip"}}, {"lip_inner_02", {"lips", "upper_lip"}},
      {"lip_inner_09", {"lips", "lower_lip"}}, {"lip_mid_00", {"lips", "upper_lip"}},
      {"lip_mid_01", {"lips", "lower_lip"}},   {"chin", {"bead"}}};
  Eigen::VectorXd mean(24);
  mean << -25, 0, 5, 25, 0, 5, 0, 3, 10, -8, 2.5, 9, 0, -4, 9, 0, 6, 14, 0, -8, 12, 0, -40, 5;
  Eigen::MatrixXd modes = Eigen::MatrixXd::Zero(24, 2);
  modes(3 * 4 + 1, 0) = -2;
  modes(3 * 6 + 1, 0) = -2;
  modes(3 * 6 + 2, 0) = 1;
  modes(3 * 7 + 1, 0) = -4;
  modes(3 * 0 + 0, 1) = -1;
  modes(3 * 1 + 0, 1) = 1;
  modes(3 * 5 + 2, 1) = 2;
  modes(3 * 6 + 2, 1) = 2;
  return ShapeModel(points, mean, modes, {"jaw1", "lips1"});
}

/// sqrt((24da² + 6db² + (da + 2db)²) / 8): the closed-form RMS of the comment above.
inline double HandRms(double da, double db) {
  return std::sqrt((24 * da * da + 6 * db * db + (da + 2 * db) * (da + 2 * db)) / 8);
}

}  // namespace plavis::tracker::eval_testing
