#pragma once
// Quick pictures of shape-model postures without GL (the stimuli module renders the real
// ones): points and lip contours in a front and a profile view, for nomograms (thesis fig.
// 1.8) and reports.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "core/image.h"
#include "tracker/model/shape_model.h"

namespace plavis::tracker {

struct PreviewOptions {
  int view_width = 360;  ///< px per view (front | profile side by side), 16 .. 8192
  int view_height = 420;
  double mm_per_px = 0.45;  ///< orthographic scale; ≤ 0 in a nomogram: fit the mean posture
  bool labels = true;       ///< titles of the views, their orientation notes and scale bars
  /// The skull-frame point (mm) drawn at the centre of both views (its x, y in the front view,
  /// its z, y in the profile). Default: the middle of the bounding box of every layer's points.
  std::optional<Eigen::Vector3d> centre_mm;
};

/// Nomogram colours: −σ blue, neutral grey, +σ red.
inline constexpr core::Rgb kNomogramMinus = {0, 114, 178};
inline constexpr core::Rgb kNomogramNeutral = {150, 150, 150};
inline constexpr core::Rgb kNomogramPlus = {204, 37, 41};

/// One posture per entry, overlaid (e.g. −2σ in blue, neutral in grey, +2σ in red): points as
/// dots, the lip contours (points named lip_outer_NN / lip_inner_NN, in the order of NN) as
/// closed polylines, front view (x, y) left and profile view (z, y) right. Layers are drawn in
/// order, later ones on top, each clipped to its view.
///
/// Geometry (px, continuous coordinates: pixel (i, j) covers [i, i + 1) × [j, j + 1), y down):
/// the image is 2 W wide and H + top high (W = view_width, H = view_height, top = 36 px of title
/// band when `title` is not empty, else 0); the front view spans x ∈ [0, W), the profile view
/// [W, 2 W). With s = mm_per_px and c = centre_mm, a point P lands at
///   front:    u = W / 2 + (P.x − c.x) / s,      v = top + H / 2 − (P.y − c.y) / s
///   profile:  u = W + W / 2 + (P.z − c.z) / s,  the same v.
/// The front view is what a viewer facing the speaker sees: the speaker's left (+x) on the
/// image's right. The profile has z (out of the face) to the right, so the face looks right and
/// the speaker's right side is seen (orthographic: both sides overlap). Dots are discs of radius
/// 2.2 px, contours 1.5 px wide, anti-aliased; white background. With `labels`, each view gets
/// its name, an orientation note and a scale bar (5 to 100 mm) at its bottom left.
/// Throws InputError if a layer's point count differs from `points` or the options are invalid.
struct PreviewLayer {
  Eigen::Matrix3Xd points;
  core::Rgb colour;
};
core::Image RenderPreview(const std::vector<ModelPoint>& points,
                          const std::vector<PreviewLayer>& layers, const std::string& title,
                          const PreviewOptions& options = {});

/// The nomogram of one parameter (thesis fig. 1.8): the model at −sigma (kNomogramMinus),
/// +sigma (kNomogramPlus) and 0 (kNomogramNeutral, drawn last so that points that do not move
/// stay grey) of `parameter`, the others 0, titled e.g. "jaw1 ±2σ", with a 30 px legend band
/// under the views. Framed on the mean posture's bounding box unless options.centre_mm is set,
/// so that the nomograms of one model line up. The sign of `sigma` is ignored.
/// Throws InputError for an unknown parameter name (listing the known ones) or a non-finite
/// sigma.
core::Image RenderNomogram(const ShapeModel& model, const std::string& parameter, double sigma,
                           const PreviewOptions& options = {});

}  // namespace plavis::tracker
