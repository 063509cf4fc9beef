#pragma once
// The names of the point groups that tie a speaker's recordings (corpora/speaker, or a real
// lab's labelling) to the guided factor analysis of the thesis, section 1.5. A point may
// belong to several groups.

#include <string_view>

namespace plavis::tracker::groups {

inline constexpr std::string_view kJawLine = "jaw_line";              ///< beads on the mandible arc
inline constexpr std::string_view kLowerIncisors = "LT";              ///< the LT point
inline constexpr std::string_view kUpperIncisors = "upper_incisors";  ///< origin of the skull frame
inline constexpr std::string_view kLips = "lips";                     ///< the 30 lip points
inline constexpr std::string_view kUpperLip = "upper_lip";      ///< lip points of the upper lip
inline constexpr std::string_view kLowerLip = "lower_lip";      ///< lip points of the lower lip
inline constexpr std::string_view kLipCorners = "lip_corners";  ///< the 2 mouth-corner lip points
inline constexpr std::string_view kAroundLips =
    "around_lips";  ///< beads of the contour around the lips
inline constexpr std::string_view kAroundUpperLip = "around_upper_lip";
inline constexpr std::string_view kAroundLowerLip = "around_lower_lip";
inline constexpr std::string_view kThroat = "throat";  ///< beads under the chin and on the throat
inline constexpr std::string_view kRigid =
    "rigid";                                       ///< nose bridge, temples, forehead: head motion
inline constexpr std::string_view kBead = "bead";  ///< every flesh point marked by a bead
inline constexpr std::string_view kLeft = "left";  ///< on the speaker's left (x > 0)
inline constexpr std::string_view kRight = "right";  ///< on the speaker's right

}  // namespace plavis::tracker::groups
