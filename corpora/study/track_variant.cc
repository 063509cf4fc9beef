#include "corpora/study/track_variant.h"

namespace plavis::study {

std::vector<TrackVariant> TrackVariants(const std::vector<tracker::AppearanceKind>& kinds,
                                        const std::vector<tracker::Optimiser>& optimisers) {
  const bool by_kind =
      optimisers.size() == 1 && optimisers.front() == tracker::Optimiser::kNelderMead;
  std::vector<TrackVariant> out;
  for (const tracker::AppearanceKind kind : kinds) {
    for (const tracker::Optimiser optimiser : optimisers) {
      if (!tracker::OptimiserApplies(optimiser, kind)) continue;
      std::string name = tracker::AppearanceKindName(kind);
      if (!by_kind) name += std::string("-") + tracker::OptimiserName(optimiser);
      out.push_back({name, kind, optimiser});
    }
  }
  return out;
}

std::vector<std::string> VariantNames(const std::vector<TrackVariant>& variants) {
  std::vector<std::string> names;
  for (const TrackVariant& v : variants) names.push_back(v.name);
  return names;
}

}  // namespace plavis::study
