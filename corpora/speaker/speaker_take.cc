#include "corpora/speaker/speaker_take.h"

#include <chrono>
#include <cmath>
#include <memory>

#include "core/atomic_output.h"
#include "core/error.h"
#include "core/json.h"
#include "core/progress.h"
#include "corpora/labels/textgrid.h"
#include "corpora/speaker/sentences.h"
#include "corpora/speaker/speaker_model.h"
#include "corpora/speaker/tracking_camera.h"
#include "stimuli/audio/audio.h"
#include "stimuli/av/stimulus_writer.h"
#include "stimuli/av/video_encoder.h"

namespace plavis::speaker {
namespace fs = std::filesystem;

void TakeOptions::Check() const {
  if (!(fps >= 1 && fps <= 120 && fps == std::floor(fps)))
    throw core::InputError("--fps: expected a whole number of frames per second in [1, 120], got " +
                           std::to_string(fps));
  if (!(lead_s >= 0 && lead_s <= 5))
    throw core::InputError("--lead: expected 0 … 5 s, got " + std::to_string(lead_s));
  if (calibration_beads < 30)
    throw core::InputError("calibration_beads: expected at least 30, got " +
                           std::to_string(calibration_beads));
  if (!(label_noise_px >= 0 && label_noise_px <= 10))
    throw core::InputError("label_noise_px: expected 0 to 10 px");
  if (token.empty()) throw core::InputError("TOKEN: empty (a logatome or a French sentence)");
}

namespace {

/// The natural video of a take, frame k at speech time t0 + k / fps, with the clean speech.
void WriteNaturalVideo(NaturalFilm& film, const Take& take, const stimuli::TokenSpeech& speech,
                       const TakeOptions& options, const fs::path& path, bool quiet) {
  const int frames = static_cast<int>(take.postures.size());
  const stimuli::View& view = film.view();
  stimuli::VideoEncoder encoder(stimuli::Container::kMp4, view.width, view.height,
                                {static_cast<int>(options.fps), 1});
  core::Progress progress("filming the take", frames, quiet);
  for (int k = 0; k < frames; ++k) {
    encoder.Add(film.Frame(InWorld(take.postures[k], take.head_poses[k]), k));
    progress.Update(k + 1);
  }
  progress.Finish();
  const stimuli::AudioInput input{speech.audio.samples.data(), speech.audio.samples.size(),
                                  speech.audio.sample_rate, options.lead_s};
  stimuli::WriteStimulus(path, encoder.Finish(), &input);
}

core::Json TakeJson(const VirtualRecordings& source, const TakeOptions& options,
                    const tracker::Camera& camera, const TakeSummary& summary) {
  const RecordingOptions& ro = source.options();
  core::Json j;
  j["format"] = "plavis-take-1";
  j["simulated"] = true;
  j["token"] = options.token;
  j["kind"] = options.token.find(' ') != std::string::npos ? "sentence" : "logatome";
  if (options.sentence > 0) j["sentence"] = options.sentence;
  j["look"] = LookName(ro.natural.look);
  j["fps"] = options.fps;
  j["frames"] = summary.frames;
  j["t0_s"] = -options.lead_s;
  j["lead_s"] = options.lead_s;
  j["speech_duration_s"] = summary.duration_s;
  j["video"] = options.video;
  j["camera"] = {{"name", camera.name}, {"width", camera.width}, {"height", camera.height}};
  const HeadMotionOptions& motion = ro.head_motion;
  j["head_motion"] = {
      {"translation_sd_mm", motion.translation_mm},
      {"rotation_sd_deg", motion.rotation_deg},
      {"band_hz", {motion.min_hz, motion.max_hz}},
      {"components", motion.components},
      {"pivot_mm", {motion.pivot.x(), motion.pivot.y(), motion.pivot.z()}},
      {"seed", motion.seed},
      {"model",
       "per coordinate: σ √(2/K) Σ cos(2π f_k t + φ_k), f_k uniform in the band, about "
       "the rest pose; rotations about the pivot (skull frame); docs/SPEAKER.md"}};
  j["seeds"] = {{"articulation", ro.seed},
                {"camera_noise_and_skin", ro.natural.seed},
                {"calibration_object", options.calibration_seed}};
  j["label_noise_px"] = options.label_noise_px;
  j["supersample"] = ro.natural.supersample;
  j["camera_noise"] = ro.natural.camera_noise;
  j["files"] = {
      {"speech.wav", "the speech (espeak-ng, French), 22 050 Hz mono"},
      {"speech.TextGrid", "tiers phones (SAMPA) and, for sentences, words"},
      {"ground_truth.tsv",
       "the model inverted on the world's 3D points (world frame), one row per video frame"},
      {"natural.mp4", "the natural video filmed by the take's camera, frame k = row k"},
      {"calibration/", "object.tsv, labels.tsv, image.png: the take's camera's calibration"},
      {"truth/camera.tsv", "the true camera (checking only)"}};
  return j;
}

}  // namespace

TakeSummary WriteTake(VirtualRecordings& source, const TakeOptions& options, const fs::path& dir,
                      bool quiet) {
  const auto start = std::chrono::steady_clock::now();
  options.Check();
  const stimuli::TokenSpeech speech = source.Speech(options.token);
  // The take covers the speech and `lead` of silence on both sides; the trajectory's times
  // are speech times (0 = the audio's first sample), so it starts at −lead.
  TakeSummary summary;
  summary.duration_s = speech.audio.duration_s();
  summary.frames =
      static_cast<int>(std::ceil((summary.duration_s + 2 * options.lead_s) * options.fps - 1e-9));
  const Take take = source.Record(options.token, -options.lead_s, summary.frames, options.fps);
  for (const auto& f : take.ground_truth.frames)
    summary.worst_inversion_rms_mm = std::max(summary.worst_inversion_rms_mm, f.cost);

  core::AtomicDirectory out(dir);
  const fs::path& root = out.staging();
  stimuli::WriteWav(root / "speech.wav", speech.audio);
  corpora::WriteTextGrid(root / "speech.TextGrid", speech.labels);
  tracker::WriteTrajectory(take.ground_truth, root / "ground_truth.tsv");

  NaturalFilm& film = source.Natural();
  const tracker::Camera camera =
      WorldCamera(film.view(), "tracking_" + LookName(source.options().natural.look));
  const CalibrationObject object =
      MakeCalibrationObject(options.calibration_beads, options.calibration_seed);
  core::Rng rng(TrackingLabelSeed(source.options().seed ^ core::Fnv1a(options.token),
                                  source.options().natural.look));
  const CalibrationShot shot = FilmCalibration(film, camera, object, options.label_noise_px, rng);
  summary.calibration_labels = static_cast<int>(shot.labels.size());
  WriteCalibrationFolder(root / "calibration", object, shot);
  fs::create_directories(root / "truth");
  core::WriteFileAtomically(root / "truth" / "camera.tsv", CameraTable({camera}));
  if (options.video) WriteNaturalVideo(film, take, speech, options, root / "natural.mp4", quiet);
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  core::WriteFileAtomically(root / "take.json",
                            TakeJson(source, options, camera, summary).dump(2) + "\n");
  out.Commit();
  return summary;
}

RecordedTake RecordTake(TakeOptions take, const RecordingOptions& recording,
                        const fs::path& model_dir, const fs::path& dir, bool quiet) {
  if (take.sentence != 0) take.token = ThesisSentence(take.sentence, "--sentence").text;
  take.Check();
  recording.head_motion.Check();
  core::PrepareOutputParent(dir);
  const SpeakerModel m = LoadOrBuildSpeakerModel(model_dir, quiet);
  auto person = std::make_shared<const VirtualSpeaker>();
  VirtualRecordings source(person, m.model, m.mesh, recording);
  RecordedTake recorded{take, {}};
  recorded.summary = WriteTake(source, take, dir, quiet);
  return recorded;
}

}  // namespace plavis::speaker
