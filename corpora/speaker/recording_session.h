#pragma once
// The virtual recording studio (thesis section 1.3): four calibrated views (two front, two
// profile) film a calibration object and then the virtual speaker's visemes; every bead and lip
// point is "labelled" in the views where it is visible, with sub-pixel noise. The ground truth
// (cameras, 3D points, head poses, the world's controls) is written apart, for checking only.
// The format is documented in docs/FORMATS.md ("Recording session").

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "core/random.h"
#include "corpora/speaker/virtual_speaker.h"
#include "tracker/model/camera.h"

namespace plavis::speaker {

struct StudioOptions {
  std::uint64_t seed = core::kDefaultSeed;  ///< labelling noise, head motion, token variability
  double label_noise_px = 0.25;             ///< σ of the labelling noise, per image coordinate
  double head_motion_mm = 2.0;              ///< σ of the head's translation per viseme
  double head_motion_deg = 1.0;             ///< σ of the head's rotation per viseme, per axis
  /// Token-to-token variability of the articulation itself, as a multiple of the per-control
  /// σ of VaryControls (0 = every token exactly on its target).
  double articulation_variability = 1.0;
  int calibration_beads = 40;  ///< beads on the calibration object (≥ 30)
  /// A point is visible in a view when its outward normal makes an angle of less than
  /// acos(min_facing) with the direction to the camera (occlusion by other parts of the face
  /// is not modelled). Slightly negative: a bead is a small sphere standing on the skin, still
  /// seen a little past the grazing angle of the surface under it.
  double min_facing = -0.1;
  std::vector<std::string> visemes = ThesisVisemes();
  /// Also film every viseme with the tracking camera in both looks (tracking_camera.h;
  /// `plavis speaker synth --no-tracking` turns it off).
  bool tracking = true;
  /// The tracking camera's images are rendered at this multiple of their size and
  /// box-filtered down (NaturalOptions::supersample, 1 … 4).
  int tracking_supersample = 2;
  /// Throws core::InputError naming the field at fault and what is expected.
  void Check() const;
};

/// The four views of the thesis's set-up (two cameras and two mirrors: two front views at
/// ±20° and the two profiles), 720 × 576 px, about 2.3 px/mm in the face's mean coronal plane,
/// slightly from below (the thesis's "contre-plongée"), in the world frame of the calibration
/// object.
std::vector<tracker::Camera> StudioCameras();

/// The calibration object: a rigid head-shaped object ("Lazlo") with beads at known
/// positions (mm, world frame). Deterministic for a seed.
struct CalibrationObject {
  std::vector<std::string> names;
  Eigen::Matrix3Xd beads;
  Eigen::Matrix3Xd normals;
};
CalibrationObject MakeCalibrationObject(int beads, std::uint64_t seed);

/// A token of a target: each control drawn around its target (σ: jaw 1.5°, jaw protrusion
/// 2 mm, rounding 0.1, lip protrusion 0.3 mm, lower lip 2.5 mm, upper lip 2 mm, smile 0.3,
/// larynx 2 mm, times `scale`), within the controls' ranges. A real speaker never hits a
/// target twice the same way; this variability is also what keeps the world's controls
/// distinct from one another across the corpus.
Controls VaryControls(const Controls& target, core::Rng& rng, double scale);

/// Films a whole session into `dir` (atomically: nothing is left half-written). Shows
/// progress on stderr unless quiet. Throws InputError for bad options or an unwritable folder.
void RecordSession(const VirtualSpeaker& speaker, const StudioOptions& options,
                   const std::filesystem::path& dir, bool quiet = false);

}  // namespace plavis::speaker
