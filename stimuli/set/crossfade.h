#pragma once
// The cross-fade from the natural face to the point-light face of one utterance, shown before
// the plf condition, and the set's preview picture (docs/STIMULI.md, "Cross-fade").

#include <vector>

#include "core/image.h"

namespace plavis::stimuli {

/// Frame `f` of the cross-fade, at the point-light video's rate (plf.size() frames, each of
/// `natural`'s frames held for `hold` of them): natural alone for the first quarter, a linear
/// fade w = (f / (n − 1) − ¼) / ½ clamped to [0, 1] over the middle half, point-light alone for
/// the last quarter; each channel round((1 − w) natural + w plf). The frames must have the
/// same size.
core::Image CrossfadeFrame(const std::vector<core::Image>& natural,
                           const std::vector<core::Image>& plf, int f, int hold);

/// A picture of the set for people: the middle frame of the utterance, natural on the left,
/// point-light on the right (`hold` as for CrossfadeFrame).
core::Image PreviewSheet(const std::vector<core::Image>& natural,
                         const std::vector<core::Image>& plf, int hold);

}  // namespace plavis::stimuli
