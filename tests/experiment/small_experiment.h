#pragma once
// The small experiment folder of the server's tests and of its fuzz harness
// (tests/fuzz/server_request_fuzz.cc): header-only, without gtest, so that the libFuzzer build
// can use it too.

#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <stdexcept>
#include <string>

#include "core/json.h"
#include "experiment/design/experiment_design.h"

namespace plavis::testing {

/// The bytes of a fake stimulus: byte k = 'A' + k mod 26, so that any range is known by hand.
inline std::string FakeStimulusBytes(int n) {
  std::string s(static_cast<std::size_t>(n), ' ');
  for (int k = 0; k < n; ++k) s[static_cast<std::size_t>(k)] = static_cast<char>('A' + k % 26);
  return s;
}

/// Writes `text` to `path`; throws std::runtime_error naming the file when it cannot.
inline void WriteSmallExperimentFile(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out.flush()) throw std::runtime_error(path.string() + ": cannot write");
}

/// Writes the stimuli "<condition>/<condition>_a<c>a.mp4" (`bytes` each) of every condition and
/// consonant c into the set folder `set`, and returns their manifest.json entries, in that order
/// (mp4, vowel a, the same consonant heard and seen, at `snr_db`).
inline core::Json WriteSmallSetFiles(const std::filesystem::path& set,
                                     std::initializer_list<const char*> conditions,
                                     std::initializer_list<const char*> consonants, int snr_db,
                                     const std::string& bytes) {
  core::Json files = core::Json::array();
  for (const char* cond : conditions) {
    std::filesystem::create_directories(set / cond);
    for (const char* c : consonants) {
      const std::string file = std::string(cond) + "/" + cond + "_a" + c + "a.mp4";
      WriteSmallExperimentFile(set / file, bytes);
      files.push_back({{"file", file},
                       {"id", std::string(cond) + "_a" + c + "a"},
                       {"condition", cond},
                       {"container", "mp4"},
                       {"vowel", "a"},
                       {"audio_consonant", c},
                       {"video_consonant", c},
                       {"snr_db", snr_db}});
    }
  }
  return files;
}

/// Writes an experiment folder into `dir`:
///   - stimuli/: 3 nil and 3 natural stimuli ("nil/nil_aba.mp4" … "natural/natural_aga.mp4",
///     [aba] [ada] [aga] at 0 dB) of 1000 FakeStimulusBytes each, crossfade.mp4 (100 bytes),
///     and nil/link.mp4, a symbolic link to ../secret.txt outside the set;
///   - experiment.json: experiment I's buttons, sessions nil (2 practice, instructions
///     "instructions_nil") and natural (pre-video crossfade.mp4, warning "warning_plf"), fixed
///     order, a break every 4 trials, French overrides of those two strings ("Écoutez",
///     "Attention").
/// A participant's plan: 2 practice + 3 nil trials, then 3 natural ones (8 in all).
inline void WriteSmallExperiment(const std::filesystem::path& dir) {
  using core::Json;
  const std::filesystem::path set = dir / "stimuli";
  const Json files =
      WriteSmallSetFiles(set, {"nil", "natural"}, {"b", "d", "g"}, 0, FakeStimulusBytes(1000));
  WriteSmallExperimentFile(set / "manifest.json", Json{{"files", files}}.dump());
  WriteSmallExperimentFile(set / "crossfade.mp4", FakeStimulusBytes(100));
  WriteSmallExperimentFile(dir / "secret.txt", "outside the set");
  std::filesystem::create_symlink(dir / "secret.txt", set / "nil" / "link.mp4");
  Json d = experiment::ExperimentOneJson();
  d["sessions"] = Json::array({{{"name", "nil"},
                                {"condition", "nil"},
                                {"practice", 2},
                                {"instructions", "instructions_nil"}},
                               {{"name", "natural"},
                                {"condition", "natural"},
                                {"pre_video", "crossfade.mp4"},
                                {"warning", "warning_plf"}}});
  d["break_every"] = 4;
  d["strings"] = {{"fr", {{"instructions_nil", "Écoutez"}, {"warning_plf", "Attention"}}}};
  WriteSmallExperimentFile(dir / "experiment.json", d.dump(2));
}

}  // namespace plavis::testing
