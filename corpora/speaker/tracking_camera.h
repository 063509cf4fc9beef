#pragma once
// The tracking camera of the virtual studio (thesis section 2.2.1; docs/SPEAKER.md): ONE camera
// fixed in the world frame (the calibration object's frame, that of the session's four views) that
// films the speaker as a lab's video camera would, in the thesis's two looks: the beads look of the
// recordings (384 × 576 px, PresentationView) and the bead-free, closer teleconference look
// (TeleconferenceView). The speaker's geometry lives in the skull frame; a head pose (t, r) maps it
// into the world, X_world = R(r) X_skull + t (eq. 1.2), and the camera films the world. It also
// films the calibration object, whose beads a "lab" labels in its image, so that the camera can be
// calibrated by DLT like the studio's. The folder formats are in docs/FORMATS.md
// ("SESSION/tracking/<look>/", "An utterance").

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/image.h"
#include "core/random.h"
#include "corpora/speaker/recording_session.h"
#include "corpora/speaker/speaker_video.h"
#include "corpora/speaker/virtual_speaker.h"
#include "tracker/model/camera.h"

namespace plavis::speaker {

/// Both looks, in the order of the session's folders: beads, teleconference.
std::vector<NaturalOptions::Look> TrackingLooks();
/// "beads" or "teleconference" (the folder names and the --look values).
std::string LookName(NaturalOptions::Look look);
/// The look named `name`; throws InputError naming `option` (e.g. "--look") otherwise.
NaturalOptions::Look ParseLook(std::string_view name, std::string_view option);

/// The camera of a look as a renderer's View whose frame is the WORLD frame: PresentationView()
/// for beads, TeleconferenceView() for teleconference (the world frame is the skull frame at
/// the head's rest pose, so at rest the face is framed exactly as in the stimuli).
stimuli::View TrackingView(NaturalOptions::Look look);
/// The true camera of a look, named "tracking_<look>", P scaled so that P34 = 1 (the thesis's
/// scale): tracker::Project(P, X_world) is where X_world is drawn, with the origin of (u, v) at
/// the centre of the top-left pixel (stimuli::ViewCamera's convention).
tracker::Camera TrackingCamera(NaturalOptions::Look look);
/// The same for any view whose frame is the world frame (P34 = 1).
tracker::Camera WorldCamera(const stimuli::View& view, const std::string& name);

/// A posture moved into the world frame by the head pose `world_from_skull`: points, normals
/// and mesh vertices (the mesh's topology and materials are unchanged).
Posture InWorld(const Posture& posture, const tracker::RigidMotion& world_from_skull);

/// The calibration object's surface: the ellipsoid of MakeCalibrationObject (semi-axes
/// 75 × 100 × 90 mm about (0, 20, −60)), matt off-white, triangles counter-clockwise from
/// outside, with its analytic normals.
stimuli::RenderMesh CalibrationObjectMesh();

/// One image of the calibration object and its labels.
struct CalibrationShot {
  core::Image image;
  /// (bead name, (u, v) px) of every bead the camera sees squarely (kCalibrationMinFacing)
  /// inside the image, in the object's order: the true projection plus N(0, σ²) per
  /// coordinate.
  std::vector<std::pair<std::string, Eigen::Vector2d>> labels;
};

/// Radius of the calibration object's round bead stickers (mm).
inline constexpr double kCalibrationBeadRadiusMm = 2.0;
/// A bead of the calibration object (a flat round sticker on its surface) is labelled when the
/// cosine between its normal and the direction to the camera exceeds this (about 70°): beyond,
/// its ellipse is too thin for a labeller to trust its centre (it is drawn, not labelled).
inline constexpr double kCalibrationMinFacing = 0.35;
/// The camera-noise frame index of the calibration image (distinct from the videos' frames).
inline constexpr int kCalibrationFrameIndex = 1 << 20;

/// Films `object` with `film`'s camera (`camera`, the same camera as a tracker::Camera) and
/// labels its beads with a noise of σ = `label_noise_px` per coordinate drawn from `rng`.
CalibrationShot FilmCalibration(NaturalFilm& film, const tracker::Camera& camera,
                                const CalibrationObject& object, double label_noise_px,
                                core::Rng& rng);

/// Writes `dir`/object.tsv (bead x y z), labels.tsv (bead u v) and image.png.
void WriteCalibrationFolder(const std::filesystem::path& dir, const CalibrationObject& object,
                            const CalibrationShot& shot);

/// A camera table: header `camera width height P11 … P34`, one row per camera.
std::string CameraTable(const std::vector<tracker::Camera>& cameras);

/// One filmed viseme of a session: its name, its posture (skull frame) and its head pose.
struct FilmedViseme {
  std::string name;
  Posture posture;
  tracker::RigidMotion world_from_skull;
};

/// Films a session's visemes with the tracking camera in both looks into `session_dir`
/// (tracking/<look>/{calibration/, visemes.tsv, images/NNN-<viseme>.png} and
/// truth/tracking/<look>/camera.tsv). Seeds: `options.seed` for the skin texture and camera
/// noise, a stream of its own for the calibration labels (the session's other files are the
/// same with or without the tracking camera). Shows progress on stderr unless quiet.
void FilmTrackingCamera(const VirtualSpeaker& speaker, const StudioOptions& options,
                        const std::vector<FilmedViseme>& visemes,
                        const std::filesystem::path& session_dir, bool quiet);

/// The seed of the calibration labels' stream of the tracking camera (look, seed).
std::uint64_t TrackingLabelSeed(std::uint64_t seed, NaturalOptions::Look look);

}  // namespace plavis::speaker
