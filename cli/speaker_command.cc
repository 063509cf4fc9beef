// `plavis speaker ...`: the embedded virtual speaker and its recording studio.
#include <cstdio>
#include <memory>

#include "cli/command.h"
#include "core/atomic_output.h"
#include "core/error.h"
#include "core/random.h"
#include "corpora/speaker/recording_session.h"

namespace plavis::cli {
namespace {

struct SynthArgs {
  std::string out;
  speaker::StudioOptions studio;
  std::uint64_t speaker_seed = core::kDefaultSeed;
  bool quiet = false;
};

void RunSynth(const SynthArgs& args) {
  core::PrepareOutputParent(args.out);
  const speaker::VirtualSpeaker person(args.speaker_seed);
  speaker::RecordSession(person, args.studio, args.out, args.quiet);
  std::fprintf(stderr,
               "wrote %s: %zu visemes filmed by %zu views, %zu labelled points%s (simulated)\n",
               args.out.c_str(), args.studio.visemes.size(), speaker::StudioCameras().size(),
               person.points().size(),
               args.studio.tracking ? ", and by the tracking camera in both looks" : "");
}

}  // namespace

void AddSpeakerCommands(CLI::App& app) {
  auto* speaker =
      app.add_subcommand("speaker", "The embedded virtual speaker and its recording studio");
  speaker->require_subcommand(1);
  auto args = std::make_shared<SynthArgs>();
  auto* synth =
      speaker->add_subcommand("synth",
                              "Film a recording session of the virtual speaker: "
                              "calibration object and the 68 visemes in 4 views and by the "
                              "tracking camera (beads, teleconference)");
  synth->add_option("--out", args->out, "Session folder to write (docs/FORMATS.md)")->required();
  synth
      ->add_option("--seed", args->studio.seed,
                   "Seed of the labelling noise, head motion and token variability")
      ->capture_default_str();
  synth->add_option("--speaker-seed", args->speaker_seed, "Seed of the speaker's anatomy")
      ->capture_default_str();
  synth
      ->add_option("--noise-px", args->studio.label_noise_px,
                   "Labelling noise, σ per image coordinate (px)")
      ->capture_default_str();
  synth
      ->add_option("--head-motion-mm", args->studio.head_motion_mm,
                   "Head translation per viseme, σ (mm)")
      ->capture_default_str();
  synth
      ->add_option("--head-motion-deg", args->studio.head_motion_deg,
                   "Head rotation per viseme, σ per axis (°)")
      ->capture_default_str();
  synth->add_flag(
      "--no-tracking", [args](std::int64_t) { args->studio.tracking = false; },
      "Do not film the visemes with the tracking camera (SESSION/tracking/)");
  synth
      ->add_option("--tracking-supersample", args->studio.tracking_supersample,
                   "Tracking camera: render at N× the size and filter down (1-4; anti-aliasing)")
      ->capture_default_str();
  synth->add_flag("--quiet", args->quiet, "No progress bar");
  synth->callback([args] { RunSynth(*args); });
  AddSpeakerRecordCommand(*speaker);
}

}  // namespace plavis::cli
