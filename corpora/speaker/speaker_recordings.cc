#include "corpora/speaker/speaker_recordings.h"

#include <cmath>
#include <cstdio>

#include "core/error.h"
#include "core/random.h"
#include "corpora/speaker/tracking_camera.h"
#include "stimuli/audio/activity.h"

namespace plavis::speaker {
namespace {

std::uint64_t TokenSeed(std::uint64_t seed, const std::string& token) {
  // Never 0 (0 = the canonical posture without variability).
  return core::Fnv1a(token, core::kFnv1aBasis ^ seed) | 1;
}

}  // namespace

std::vector<TimedPhone> PhonesOf(const corpora::TextGrid& labels, double shift_s) {
  const corpora::Tier* tier = labels.Find("phones");
  if (!tier) throw core::InputError("labels: no tier 'phones'");
  std::vector<TimedPhone> out;
  for (const auto& iv : tier->intervals)
    out.push_back({iv.xmin + shift_s, iv.xmax + shift_s,
                   stimuli::IsSilenceLabel(iv.text) ? std::string() : iv.text});
  return out;
}

VirtualRecordings::VirtualRecordings(std::shared_ptr<const VirtualSpeaker> speaker,
                                     std::shared_ptr<const tracker::ShapeModel> model,
                                     tracker::FaceMesh mesh, RecordingOptions options)
    : speaker_(std::move(speaker)),
      model_(std::move(model)),
      mesh_(std::move(mesh)),
      options_(std::move(options)) {
  options_.head_motion.Check();
  const auto& world = speaker_->points();
  for (const auto& p : model_->points()) {
    int found = -1;
    for (int i = 0; i < static_cast<int>(world.size()); ++i)
      if (world[i].name == p.name) found = i;
    model_to_world_.push_back(found);  // -1: a point the world does not have (missing)
  }
}

stimuli::TokenSpeech VirtualRecordings::Speech(const std::string& token) {
  {
    std::lock_guard lock(mutex_);
    auto it = speech_cache_.find(token);
    if (it != speech_cache_.end()) return it->second;
  }
  const Utterance u = token.find(' ') != std::string::npos ? SpeakText(token, options_.speech)
                                                           : SpeakLogatome(token, options_.speech);
  stimuli::TokenSpeech s{u.audio, u.labels};
  std::lock_guard lock(mutex_);
  speech_cache_.emplace(token, s);
  return s;
}

Take VirtualRecordings::Record(const std::string& token, double t0_s, int frames, double fps,
                               bool with_ground_truth) {
  const stimuli::TokenSpeech speech = Speech(token);
  ArticulationOptions art = options_.articulation;
  art.fps = fps;
  // The world's timeline starts at t0: shift the labels so that frame k is at k / fps.
  const std::vector<TimedPhone> phones = PhonesOf(speech.labels, -t0_s);
  Take take;
  take.controls = ControlTrack(phones, frames / fps, art);
  take.controls.resize(frames, take.controls.empty() ? TargetOf("rest") : take.controls.back());
  take.postures = ArticulateTrack(*speaker_, take.controls, TokenSeed(options_.seed, token));
  std::vector<double> times(frames);
  for (int k = 0; k < frames; ++k) times[k] = t0_s + k / fps;  // speech time
  HeadMotionOptions motion = options_.head_motion;
  motion.seed = TokenSeed(motion.seed, token);
  take.head_poses = HeadMotion(motion, times);
  if (!with_ground_truth) return take;
  // The world's 3D points in the world frame (as a lab triangulates them).
  std::vector<Eigen::Matrix3Xd> observed;
  observed.reserve(frames);
  for (int k = 0; k < frames; ++k) {
    const Eigen::Matrix3d r = take.head_poses[k].Rotation();
    const Eigen::Vector3d& t = take.head_poses[k].t;
    Eigen::Matrix3Xd o(3, model_->point_count());
    for (int i = 0; i < model_->point_count(); ++i)
      o.col(i) = model_to_world_[i] >= 0
                     ? (r * take.postures[k].points.col(model_to_world_[i]) + t).eval()
                     : Eigen::Vector3d::Constant(std::nan(""));
    observed.push_back(std::move(o));
  }
  take.ground_truth = tracker::GroundTruthTrajectory(*model_, observed, fps, options_.smoothing);
  for (auto& f : take.ground_truth.frames) f.time_s += t0_s;  // speech time
  return take;
}

std::vector<core::Image> VirtualRecordings::Video(const std::string& token,
                                                  const stimuli::ConditionSpec& condition,
                                                  double t0_s, int frames, double fps) {
  const auto id = std::this_thread::get_id();
  if (condition.kind == stimuli::ConditionSpec::Kind::kNatural) {
    const Take take = Record(token, t0_s, frames, fps, /*with_ground_truth=*/false);
    NaturalFilm& film = Natural();
    std::vector<core::Image> out;
    out.reserve(frames);
    for (int k = 0; k < frames; ++k)
      out.push_back(film.Frame(InWorld(take.postures[k], take.head_poses[k]), k));
    return out;
  }
  if (condition.kind != stimuli::ConditionSpec::Kind::kPointLight)
    throw core::Error("VirtualRecordings::Video: the nil condition has no video");
  stimuli::ModelFrameRenderer* renderer;
  {
    std::lock_guard lock(mutex_);
    auto& slot = plf_[id];
    if (!slot) slot = std::make_unique<stimuli::ModelFrameRenderer>(*model_, mesh_, options_.plf);
    renderer = slot.get();
  }
  tracker::Trajectory trajectory;
  if (condition.trajectories.empty()) {
    trajectory = Record(token, t0_s, frames, fps).ground_truth;
  } else {
    std::string path = condition.trajectories;
    path.replace(path.find("{token}"), 7, token);
    trajectory = tracker::ReadTrajectory(path, model_->parameter_names());
    const stimuli::TokenSpeech speech = Speech(token);
    const double end = trajectory.frames.back().time_s + 1.0 / trajectory.FrameRate();
    if (end + 1.0 / fps < speech.audio.duration_s())
      throw core::InputError(path + ": the trajectory ends at " + std::to_string(end) +
                             " s, before its audio (" + std::to_string(speech.audio.duration_s()) +
                             " s)");
  }
  return stimuli::RenderTrajectoryFrames(*renderer, trajectory, t0_s, frames, fps);
}

NaturalFilm& VirtualRecordings::Natural() {
  std::lock_guard lock(mutex_);
  auto& slot = natural_[std::this_thread::get_id()];
  if (!slot) slot = std::make_unique<NaturalFilm>(*speaker_, options_.natural);
  return *slot;
}

void VirtualRecordings::ReleaseThread() {
  std::unique_ptr<NaturalFilm> film;
  std::unique_ptr<stimuli::ModelFrameRenderer> plf;
  {
    std::lock_guard lock(mutex_);
    const auto id = std::this_thread::get_id();
    if (auto it = natural_.find(id); it != natural_.end()) {
      film = std::move(it->second);
      natural_.erase(it);
    }
    if (auto it = plf_.find(id); it != plf_.end()) {
      plf = std::move(it->second);
      plf_.erase(it);
    }
  }
  // Destroyed here, on the thread whose GL contexts they hold.
}

std::pair<int, int> VirtualRecordings::FrameSize() const {
  return {options_.plf.view.width, options_.plf.view.height};
}

std::string VirtualRecordings::Describe() const {
  return "the embedded virtual speaker (corpora/speaker): espeak-ng voice '" +
         options_.speech.voice +
         "', natural video and ground truth of the learned model "
         "(inverted on the world's 3D points, section 4.1.2.1); simulated, not a recording";
}

}  // namespace plavis::speaker
