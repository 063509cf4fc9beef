// `plavis stimuli ...`, `plavis render` and `plavis speaker record`: stimuli from the virtual
// speaker's recordings or from trajectory files (docs/STIMULI.md).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include "cli/command.h"
#include "core/atomic_output.h"
#include "core/error.h"
#include "core/json.h"
#include "core/text.h"
#include "corpora/speaker/speaker_model.h"
#include "corpora/speaker/speaker_recordings.h"
#include "corpora/speaker/speaker_take.h"
#include "corpora/speaker/tracking_camera.h"
#include "stimuli/audio/audio.h"
#include "stimuli/av/stimulus_writer.h"
#include "stimuli/set/builder.h"
#include "stimuli/set/model_video.h"
#include "stimuli/set/set_design.h"
#include "tracker/model/face_mesh.h"
#include "tracker/model/trajectory.h"

namespace plavis::cli {
namespace {

namespace fs = std::filesystem;

stimuli::PointLightOptions::Layout ParseLayout(const std::string& layout) {
  if (layout == "pixel") return stimuli::PointLightOptions::Layout::kPixel;
  if (layout == "classic") return stimuli::PointLightOptions::Layout::kClassic;
  throw core::InputError("--layout: expected pixel or classic, got '" + layout + "'");
}

struct BuildArgs {
  std::string design;
  std::string out;
  std::string model;
  std::string look = "beads";
  std::string layout = "pixel";
  int threads = 2;
  int supersample = 1;
  bool no_check = false;
  bool quick = false;
  bool quiet = false;
  bool json = false;
};

void RunBuild(const BuildArgs& args) {
  if (args.threads < 1 || args.threads > 64)
    throw core::InputError("--threads: expected 1 … 64, got " + std::to_string(args.threads));
  core::PrepareOutputParent(args.out);
  const auto& known = speaker::KnownPhonemes();
  stimuli::StimulusDesign design =
      args.design.empty()
          ? stimuli::ParseDesign(stimuli::ExperimentOneDesign(), "experiment I", known)
          : stimuli::ReadDesign(args.design, known);
  if (args.quick) design = stimuli::QuickDesign(std::move(design));
  const speaker::SpeakerModel m = speaker::LoadOrBuildSpeakerModel(args.model, args.quiet);
  speaker::RecordingOptions ro;
  ro.natural.look = speaker::ParseLook(args.look, "--look");
  ro.natural.supersample = args.supersample;
  ro.plf.point_light.layout = ParseLayout(args.layout);
  auto person = std::make_shared<const speaker::VirtualSpeaker>();
  speaker::VirtualRecordings source(person, m.model, m.mesh, ro);
  stimuli::SetBuildOptions options;
  options.threads = args.threads;
  options.quiet = args.quiet;
  options.check = !args.no_check;
  const stimuli::SetBuildSummary s = stimuli::BuildStimulusSet(design, source, args.out, options);
  // The manifest's rows first (the cross-fade is not a row of manifest.tsv).
  const std::string crossfade =
      s.crossfade_files > 0 ? " + " + std::to_string(s.crossfade_files) + " cross-fade" : "";
  const std::string checks =
      options.check
          ? core::Format(
                "max |SNR error| %.4f dB (WAV), %.3f dB (decoded MP4/WebM "
                "audio), max |A/V offset| %.2f ms",
                s.max_snr_error_db, s.max_delivered_snr_error_db, s.max_av_offset_error_ms)
          : core::Format("max |SNR error| %.4f dB (WAV); files not decoded back",
                         s.max_snr_error_db);
  std::fprintf(stderr,
               "wrote %s: %d A/V files (the rows of manifest.tsv)%s and %d WAV in %.1f s (%d "
               "videos encoded once, %d frames rendered); %s\n",
               args.out.c_str(), s.files, crossfade.c_str(), s.wav_files, s.seconds,
               s.videos_encoded, s.frames_rendered, checks.c_str());
  auto rate = [](double frames, double seconds) { return seconds > 0 ? frames / seconds : 0.0; };
  std::fprintf(stderr,
               "  per thread: render natural %.0f frames/s, plf %.0f frames/s; encode %.0f "
               "frames/s; mux %.1f ms/file, check %.1f ms/file\n",
               rate(s.natural_frames, s.natural_seconds), rate(s.plf_frames, s.plf_seconds),
               rate(s.encoded_frames, s.encode_seconds),
               s.files > 0 ? 1e3 * s.mux_seconds / s.files : 0.0,
               s.files > 0 ? 1e3 * s.check_seconds / s.files : 0.0);
  if (args.json) std::cout << stimuli::BuildSummaryJson(s).dump(2) << "\n";
}

struct DesignArgs {
  int experiment = 1;
  std::string out;
};

void RunDesign(const DesignArgs& args) {
  if (args.experiment != 1 && args.experiment != 2)
    throw core::InputError("--experiment: expected 1 or 2");
  const auto j =
      args.experiment == 1 ? stimuli::ExperimentOneDesign() : stimuli::ExperimentTwoDesign();
  if (args.out.empty() || args.out == "-") {
    std::cout << j.dump(2) << "\n";
  } else {
    core::PrepareOutputParent(args.out);
    core::WriteFileAtomically(args.out, j.dump(2) + "\n");
    std::fprintf(stderr, "wrote %s\n", args.out.c_str());
  }
}

struct RenderArgs {
  std::string trajectory;
  std::string model;
  std::string style = "plf";
  std::string layout = "pixel";
  std::string audio;
  std::string out;
  double yaw = -10;
  bool quiet = false;
};

void RunRender(const RenderArgs& args) {
  const fs::path out = args.out;
  stimuli::ContainerOfPath(out);
  core::PrepareOutputParent(out);
  const speaker::SpeakerModel m = speaker::LoadOrBuildSpeakerModel(args.model, args.quiet);
  const tracker::Trajectory t =
      tracker::ReadTrajectory(args.trajectory, m.model->parameter_names());
  stimuli::TrajectoryVideoOptions options;
  options.model.style = stimuli::ParseModelStyle(args.style, "--style");
  options.model.point_light.layout = ParseLayout(args.layout);
  options.model.view.yaw_deg = args.yaw;
  options.quiet = args.quiet;
  std::unique_ptr<stimuli::Audio> audio;
  if (!args.audio.empty()) audio = std::make_unique<stimuli::Audio>(stimuli::ReadWav(args.audio));
  stimuli::RenderTrajectoryVideo(*m.model, m.mesh, t, audio.get(), options, out);
  std::fprintf(stderr, "wrote %s: %zu frames at %.0f Hz, style %s\n", args.out.c_str(),
               t.frames.size(), t.FrameRate(), args.style.c_str());
}

struct RecordArgs {
  speaker::HeadMotionOptions head_motion;
  std::string model;
  std::string look = "beads";
  speaker::TakeOptions take;
  std::string out;
  bool no_video = false;
  bool quiet = false;
};

void RunRecord(const RecordArgs& args) {
  speaker::TakeOptions take = args.take;
  take.video = !args.no_video;
  speaker::RecordingOptions ro;
  ro.natural.look = speaker::ParseLook(args.look, "--look");
  ro.head_motion = args.head_motion;
  const speaker::RecordedTake recorded =
      speaker::RecordTake(take, ro, args.model, args.out, args.quiet);
  const speaker::TakeSummary& s = recorded.summary;
  std::fprintf(
      stderr,
      "wrote %s in %.1f s: \"%s\", speech.wav (%.2f s), speech.TextGrid, ground_truth.tsv and "
      "%s (%d frames at %.0f Hz, inversion RMS ≤ %.2f mm), calibration/ (%d beads "
      "labelled), look %s (simulated speaker)\n",
      args.out.c_str(), s.seconds, recorded.take.token.c_str(), s.duration_s,
      recorded.take.video ? "natural.mp4" : "no video", s.frames, recorded.take.fps,
      s.worst_inversion_rms_mm, s.calibration_labels, args.look.c_str());
}

}  // namespace

void AddStimuliCommands(CLI::App& app) {
  auto* stimuli = app.add_subcommand(
      "stimuli", "Build stimulus sets: speech in noise, point-light and natural videos, McGurk");
  stimuli->require_subcommand(1);

  auto build = std::make_shared<BuildArgs>();
  auto* b = stimuli->add_subcommand(
      "build", "Build a whole stimulus set from a design (default: the thesis's experiment I)");
  b->add_option("DESIGN", build->design,
                "Design JSON (docs/STIMULI.md); default: experiment I, 558 files")
      ->check(CLI::ExistingFile);
  b->add_option("--out", build->out, "Stimulus-set folder to write")->required();
  b->add_option("--model", build->model,
                "Speaker model folder (plavis model build); default: the virtual speaker's");
  b->add_option("--look", build->look, "Natural video: beads | teleconference")
      ->capture_default_str();
  b->add_option("--layout", build->layout, "Point-light layout: pixel | classic")
      ->capture_default_str();
  b->add_option("--threads", build->threads, "Worker threads")->capture_default_str();
  b->add_option("--supersample", build->supersample,
                "Natural video: render at N× the size and filter down (1-4; anti-aliasing)")
      ->capture_default_str();
  b->add_flag("--no-check", build->no_check, "Skip decoding every file back");
  b->add_flag("--quick", build->quick,
              "A small set (a × {b, g} × SNR {-6, +6} + McGurk), for tests");
  b->add_flag("--quiet", build->quiet, "No progress bar");
  b->add_flag("--json", build->json,
              "Print the build's figures (counts, timings) as JSON on stdout");
  b->callback([build] { RunBuild(*build); });

  auto design = std::make_shared<DesignArgs>();
  auto* d = stimuli->add_subcommand("design", "Write the shipped design of experiment I or II");
  d->add_option("--experiment", design->experiment, "1 or 2")->capture_default_str();
  d->add_option("--out", design->out, "File to write (default: stdout)");
  d->callback([design] { RunDesign(*design); });

  auto render = std::make_shared<RenderArgs>();
  auto* r = app.add_subcommand(
      "render", "Render a parameter trajectory as a video (point-light, Gouraud or textured)");
  r->add_option("TRAJECTORY", render->trajectory, "Trajectory TSV (docs/FORMATS.md)")
      ->required()
      ->check(CLI::ExistingFile);
  r->add_option("--model", render->model, "Speaker model folder; default: the virtual speaker's");
  r->add_option("--style", render->style, "plf | gouraud | textured")->capture_default_str();
  r->add_option("--layout", render->layout, "Point-light layout: pixel | classic")
      ->capture_default_str();
  r->add_option("--audio", render->audio,
                "WAV to mux, on the trajectory's clock (its first sample at time 0)")
      ->check(CLI::ExistingFile);
  r->add_option("--yaw", render->yaw, "Face rotation about the vertical axis (°)")
      ->capture_default_str();
  r->add_option("--out", render->out, "Video to write (.mp4 or .webm)")->required();
  r->add_flag("--quiet", render->quiet, "No progress bar");
  r->callback([render] { RunRender(*render); });
}

void AddSpeakerRecordCommand(CLI::App& speaker) {
  auto args = std::make_shared<RecordArgs>();
  auto* rec = speaker.add_subcommand(
      "record", "Record an utterance of the virtual speaker: speech, labels, ground truth, video");
  auto* token = rec->add_option("TOKEN", args->take.token,
                                "A VCV logatome in SAMPA (aba, uZu) or a French sentence")
                    ->capture_default_str();
  rec->add_option("--sentence", args->take.sentence,
                  "Record sentence N (1-77) of the thesis's appendix instead of TOKEN "
                  "(corpora/data/sentences-fr.tsv)")
      ->excludes(token);
  rec->add_option("--out", args->out, "Folder to write (docs/FORMATS.md, 'An utterance')")
      ->required();
  rec->add_option("--model", args->model, "Speaker model folder; default: the virtual speaker's");
  rec->add_option("--look", args->look,
                  "beads | teleconference: the look and the tracking camera that films it")
      ->capture_default_str();
  rec->add_option("--fps", args->take.fps,
                  "Frame rate of the take: ground_truth.tsv and natural.mp4 (Hz)")
      ->capture_default_str();
  rec->add_option("--lead", args->take.lead_s, "Silence before and after the speech (s)")
      ->capture_default_str();
  rec->add_option("--head-motion-mm", args->head_motion.translation_mm,
                  "Head motion over the take: σ of each translation (mm; 0 = head rest)")
      ->capture_default_str();
  rec->add_option("--head-motion-deg", args->head_motion.rotation_deg,
                  "Head motion over the take: σ of each rotation angle (°; 0 = head rest)")
      ->capture_default_str();
  rec->add_option("--head-motion-seed", args->head_motion.seed,
                  "Seed of the head motion (with the token)")
      ->capture_default_str();
  rec->add_flag("--no-video", args->no_video, "Skip natural.mp4 (everything else is written)");
  rec->add_flag("--quiet", args->quiet, "No progress messages");
  rec->callback([args] { RunRecord(*args); });
}

}  // namespace plavis::cli
