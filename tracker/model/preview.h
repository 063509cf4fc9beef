#pragma once
// Quick pictures of shape-model postures without GL (the stimuli module renders the real
// ones): points and lip contours in a front and a profile view, for nomograms (thesis fig.
// 1.8) and reports.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/image.h"
#include "tracker/model/shape_model.h"

namespace plavis::tracker {

struct PreviewOptions {
  int view_width = 360;     ///< px per view (front | profile side by side)
  int view_height = 420;
  double mm_per_px = 0.45;  ///< orthographic scale
  bool labels = true;       ///< titles of the views
};

/// One posture per entry, overlaid (e.g. −2σ in blue, neutral in grey, +2σ in red): points as
/// dots, the lip contours (points named lip_outer_NN / lip_inner_NN, in index order) as closed
/// polylines, front view (x, y) left and profile view (z, y) right.
struct PreviewLayer {
  Eigen::Matrix3Xd points;
  core::Rgb colour;
};
core::Image RenderPreview(const std::vector<ModelPoint>& points, const std::vector<PreviewLayer>& layers,
                          const std::string& title, const PreviewOptions& options = {});

/// The nomogram of one parameter: the model at −sigma, 0 and +sigma of `parameter`, others 0.
/// Throws InputError for an unknown parameter name (listing the known ones).
core::Image RenderNomogram(const ShapeModel& model, const std::string& parameter, double sigma,
                           const PreviewOptions& options = {});

}  // namespace plavis::tracker
