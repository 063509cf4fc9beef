#pragma once
// The virtual speaker's recordings of speech, as a lab would make them (issue "stimuli"): the
// audio of an utterance (libespeak-ng) with its phone labels; the speaker's own articulation
// timed on those labels (its coarticulation model, never the learned shape model); its
// `natural` video; and the ground truth in model parameters, obtained as the thesis does
// (section 4.1.2.1) by inverting the learned shape model on the world's 3D bead positions of
// every frame, then smoothing lightly. The point-light face of the plf condition is rendered
// from that ground truth. This is the stimulus set's default RecordingSource.

#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "core/random.h"
#include "corpora/speaker/head_motion.h"
#include "corpora/speaker/speaker_video.h"
#include "corpora/speaker/speech_audio.h"
#include "corpora/speaker/utterance.h"
#include "corpora/speaker/virtual_speaker.h"
#include "stimuli/set/builder.h"
#include "stimuli/set/model_video.h"
#include "tracker/fit/ground_truth.h"
#include "tracker/model/face_mesh.h"
#include "tracker/model/shape_model.h"
#include "tracker/model/trajectory.h"

namespace plavis::speaker {

struct RecordingOptions {
  SpeechOptions speech;                 ///< the voice (espeak-ng, French)
  NaturalOptions natural;               ///< the natural video's look (beads or teleconference)
  stimuli::ModelVideoOptions plf;       ///< the point-light face (dense points, thesis view)
  ArticulationOptions articulation;     ///< the world's timing of targets
  tracker::SmoothingOptions smoothing;  ///< of the ground truth (binomial [1 2 1] / 4)
  /// The head's motion over each take (none by default: the head rest). Each token draws its
  /// own motion from (head_motion.seed, token).
  HeadMotionOptions head_motion;
  /// Token-to-token variability of the world (the same utterance is never articulated twice
  /// alike); each token draws its own from (seed, token).
  std::uint64_t seed = core::kDefaultSeed;
};

/// One take of an utterance on a timeline: frame k at speech time t0 + k / fps.
struct Take {
  std::vector<Controls> controls;  ///< the world's controls per frame
  std::vector<Posture> postures;   ///< the world's geometry per frame (skull frame)
  /// The head pose of every frame, X_world = R(r) X_skull + t (RecordingOptions::head_motion;
  /// identity with the head rest).
  std::vector<tracker::RigidMotion> head_poses;
  /// The model inverted on the postures' points in the WORLD frame (moved by head_poses),
  /// smoothed: its pose columns are the head pose in the world frame.
  tracker::Trajectory ground_truth;
};

class VirtualRecordings final : public stimuli::RecordingSource {
 public:
  VirtualRecordings(std::shared_ptr<const VirtualSpeaker> speaker,
                    std::shared_ptr<const tracker::ShapeModel> model, tracker::FaceMesh mesh,
                    RecordingOptions options = {});

  /// The speech of a VCV token ("aba") or, when it contains a space, a French sentence.
  stimuli::TokenSpeech Speech(const std::string& token) override;
  std::vector<core::Image> Video(const std::string& token, const stimuli::ConditionSpec& condition,
                                 double t0_s, int frames, double fps) override;
  std::pair<int, int> FrameSize() const override;
  void ReleaseThread() override;
  std::string Describe() const override;

  /// The world's take of `token` (its articulation timed on its labels) and, unless
  /// `with_ground_truth` is false (the natural video needs only the postures), its ground truth.
  Take Record(const std::string& token, double t0_s, int frames, double fps,
              bool with_ground_truth = true);

  /// This thread's natural camera (the look's tracking camera, tracking_camera.h): frame k of
  /// a take is Natural().Frame(InWorld(take.postures[k], take.head_poses[k]), k).
  NaturalFilm& Natural();
  const RecordingOptions& options() const { return options_; }

 private:
  std::shared_ptr<const VirtualSpeaker> speaker_;
  std::shared_ptr<const tracker::ShapeModel> model_;
  tracker::FaceMesh mesh_;
  RecordingOptions options_;
  std::vector<int> model_to_world_;  ///< world point index of each model point (by name)
  std::mutex mutex_;
  std::map<std::string, stimuli::TokenSpeech> speech_cache_;
  /// One renderer per thread and kind (GL contexts are per thread).
  std::map<std::thread::id, std::unique_ptr<NaturalFilm>> natural_;
  std::map<std::thread::id, std::unique_ptr<stimuli::ModelFrameRenderer>> plf_;
};

/// Phone intervals of a TextGrid's "phones" tier as the world's TimedPhones, shifted by
/// `shift_s` (silences keep an empty label).
std::vector<TimedPhone> PhonesOf(const corpora::TextGrid& labels, double shift_s);

}  // namespace plavis::speaker
