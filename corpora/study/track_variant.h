#pragma once
// What the studies track a take or an image with: an appearance model and an optimiser
// (tracker/track), and the name its trajectory, its evaluation track and its row carry.

#include <string>
#include <vector>

#include "tracker/appearance/appearance_model.h"
#include "tracker/track/track_video.h"

namespace plavis::study {

struct TrackVariant {
  std::string name;  ///< "la_lin", or "la_lin-levenberg-marquardt" (see TrackVariants)
  tracker::AppearanceKind kind = tracker::AppearanceKind::kTexLin;
  tracker::Optimiser optimiser = tracker::Optimiser::kNelderMead;
};

/// Every kind with every optimiser that applies to it (tracker::OptimiserApplies), kinds outer,
/// in the orders given. Named by the kind alone when `optimisers` is {nelder-mead} (the tracking
/// study's files and tracks), else "<kind>-<optimiser>" (the optimiser study's).
std::vector<TrackVariant> TrackVariants(const std::vector<tracker::AppearanceKind>& kinds,
                                        const std::vector<tracker::Optimiser>& optimisers);

/// The names of `variants`, in order.
std::vector<std::string> VariantNames(const std::vector<TrackVariant>& variants);

}  // namespace plavis::study
