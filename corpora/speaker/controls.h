#pragma once
// The virtual speaker's articulatory controls (virtual_speaker.h), what its phoneme targets
// (phoneme_targets.h) and its articulation in time (utterance.h) are expressed in.

namespace plavis::speaker {

/// The world's articulatory controls. They are NOT the model's parameters (jaw1 ... lar1): the
/// model is learned from the recordings, and its parameters are checked against these.
struct Controls {
  double jaw_open_deg = 0;  ///< jaw rotation about the condylar axis, degrees (0 = teeth together)
  double jaw_protrusion_mm = 0;  ///< jaw forward (+) / retracted (−)
  double lip_rounding = 0;  ///< −1 spread ([i]) … 0 neutral … +1 rounded ([u]); also protrudes
  double lip_protrusion_mm = 0;   ///< protrusion on top of the rounding's own ([S Z])
  double lower_lip_raise_mm = 0;  ///< lower lip up (+), e.g. against the upper incisors for [f v]
  double upper_lip_raise_mm = 0;  ///< upper lip up (+)
  double smile = 0;               ///< 0 … 1: corners and cheeks up and back
  double larynx_mm = 0;           ///< larynx up (+) / down (−)
};

}  // namespace plavis::speaker
