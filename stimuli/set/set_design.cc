#include "stimuli/set/set_design.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <set>

#include "core/atomic_output.h"
#include "core/error.h"
#include "core/json_fields.h"
#include "core/random.h"
#include "core/text.h"
#include "corpora/labels/sampa.h"

namespace plavis::stimuli {
namespace {

using Json = core::Json;

std::string SnrTag(double snr) {
  char buf[32];
  if (snr == std::floor(snr)) {
    std::snprintf(buf, sizeof buf, "%+03d", static_cast<int>(snr));
  } else {
    std::snprintf(buf, sizeof buf, "%+.1f", snr);
  }
  return buf;
}

bool Known(const std::vector<std::string>& known, std::string_view p) {
  return std::find(known.begin(), known.end(), p) != known.end();
}

std::vector<ConditionSpec> DefaultConditions() {
  return {{"nil", ConditionSpec::Kind::kNil, ""},
          {"natural", ConditionSpec::Kind::kNatural, ""},
          {"plf", ConditionSpec::Kind::kPointLight, ""}};
}

ConditionSpec ParseCondition(const Json& j, std::string_view source) {
  ConditionSpec c;
  std::string kind;
  if (j.is_string()) {
    c.name = j.get<std::string>();
  } else if (j.is_object()) {
    for (const auto& [k, v] : j.items()) {
      if (k == "name") {
        c.name = core::StringField(v, source, "conditions.name", /*allow_empty=*/true);
      } else if (k == "kind") {
        kind = core::StringField(v, source, "conditions.kind", /*allow_empty=*/true);
      } else if (k == "trajectories") {
        c.trajectories =
            core::StringField(v, source, "conditions.trajectories", /*allow_empty=*/true);
      } else {
        core::FieldError(source, "conditions." + k,
                         "unknown key (expected name, kind, trajectories)");
      }
    }
  } else {
    core::FieldError(source, "conditions",
                     "expected a condition name or an object, got " + j.dump());
  }
  if (c.name.empty()) core::FieldError(source, "conditions", "a condition needs a name");
  if (kind.empty()) {
    kind = c.name == "nil" ? "nil" : c.name == "natural" ? "natural" : "plf";
  }
  if (kind == "nil") {
    c.kind = ConditionSpec::Kind::kNil;
  } else if (kind == "natural") {
    c.kind = ConditionSpec::Kind::kNatural;
  } else if (kind == "plf") {
    c.kind = ConditionSpec::Kind::kPointLight;
  } else {
    core::FieldError(source, "conditions.kind", "expected nil, natural or plf, got '" + kind + "'");
  }
  if (c.kind != ConditionSpec::Kind::kPointLight && !c.trajectories.empty())
    core::FieldError(source, "conditions." + c.name,
                     "trajectories are only for point-light conditions");
  if (c.kind == ConditionSpec::Kind::kPointLight && c.trajectories.empty() && c.name != "plf" &&
      c.name != "ground_truth")
    core::FieldError(
        source, "conditions." + c.name,
        "a point-light condition other than plf/ground_truth needs 'trajectories' (a path "
        "pattern with {token})");
  if (!c.trajectories.empty() && c.trajectories.find("{token}") == std::string::npos)
    core::FieldError(source, "conditions." + c.name + ".trajectories",
                     "expected a pattern containing {token}");
  return c;
}

}  // namespace

VcvParts SplitVcv(std::string_view token, const std::vector<std::string>& known) {
  // corpora::SplitSampa: longest symbol first ("a~" before "a"); then each must be one of the
  // design's phonemes.
  const std::vector<std::string> phones = corpora::SplitSampa(token);
  for (const std::string& p : phones) {
    if (!Known(known, p))
      throw core::InputError("token '" + std::string(token) + "': the phoneme '" + p +
                             "' is not one of the known phonemes (French SAMPA)");
  }
  if (phones.size() != 3 || phones[0] != phones[2])
    throw core::InputError("token '" + std::string(token) +
                           "': expected a VCV logatome with the same vowel on both sides (e.g. "
                           "aba)");
  return {phones[0], phones[1]};
}

std::vector<std::string> StimulusDesign::Tokens() const {
  std::vector<std::string> out;
  for (const auto& v : vowels)
    for (const auto& c : consonants) out.push_back(v + c + v);
  return out;
}

std::vector<std::string> StimulusDesign::NeededTokens() const {
  std::vector<std::string> out = Tokens();
  auto add = [&](const std::string& t) {
    if (std::find(out.begin(), out.end(), t) == out.end()) out.push_back(t);
  };
  for (const auto& m : mcgurk) {
    add(m.audio_token);
    add(m.video_token);
  }
  if (crossfade) add(crossfade_token);
  return out;
}

namespace {

std::vector<McGurkPair> ParseMcGurkPairs(const Json& v, std::string_view source,
                                         const std::string& key) {
  if (!v.is_array()) core::FieldError(source, key, "expected an array of {audio, video}");
  std::vector<McGurkPair> pairs;
  for (const auto& m : v) {
    if (!m.is_object() || !m.contains("audio") || !m.contains("video") || m.size() != 2)
      core::FieldError(source, key, "expected objects {\"audio\": \"aba\", \"video\": \"aga\"}");
    pairs.push_back({core::StringField(m["audio"], source, "mcgurk.audio", /*allow_empty=*/true),
                     core::StringField(m["video"], source, "mcgurk.video", /*allow_empty=*/true),
                     {},
                     {}});
  }
  return pairs;
}

McGurkAlignment ParseMcGurkAlignment(const Json& v, std::string_view source,
                                     const std::string& key) {
  const std::string a = core::StringField(v, source, key, /*allow_empty=*/true);
  if (a == "release") return McGurkAlignment::kRelease;
  if (a == "vowel_onset") return McGurkAlignment::kVowelOnset;
  if (a == "envelope") return McGurkAlignment::kEnvelope;
  core::FieldError(source, key, "expected release, vowel_onset or envelope, got '" + a + "'");
}

// The "noise" object, over the defaults in `noise`.
void ParseNoise(const Json& v, std::string_view source, const std::string& key, NoiseSpec& noise) {
  if (!v.is_object()) core::FieldError(source, key, "expected an object");
  for (const auto& [k, x] : v.items()) {
    const std::string name = "noise." + k;
    if (k == "kind") {
      noise.kind = ParseNoiseKind(core::StringField(x, source, name, /*allow_empty=*/true),
                                  core::FieldLocation(source, name));
    } else if (k == "level_policy") {
      noise.level_policy =
          ParseLevelPolicy(core::StringField(x, source, name, /*allow_empty=*/true),
                           core::FieldLocation(source, name));
    } else if (k == "level_dbfs") {
      noise.level_dbfs = core::NumberField(x, source, name);
      if (!(noise.level_dbfs < 0)) core::FieldError(source, name, "expected a level below 0 dBFS");
    } else if (k == "lead_in_s") {
      noise.lead_in_s = core::NumberField(x, source, name);
    } else if (k == "lead_out_s") {
      noise.lead_out_s = core::NumberField(x, source, name);
    } else if (k == "ramp_s") {
      noise.ramp_s = core::NumberField(x, source, name);
    } else {
      core::FieldError(source, name,
                       "unknown key (expected kind, level_policy, level_dbfs, lead_in_s, "
                       "lead_out_s, ramp_s)");
    }
  }
  for (double s : {noise.lead_in_s, noise.lead_out_s, noise.ramp_s})
    if (!(s >= 0 && s <= 5))
      core::FieldError(source, key, "lead-in, lead-out and ramp must be in [0, 5] s");
}

// One top-level key of the design into `d` (the containers into `containers`, parsed later).
void ParseDesignField(const std::string& key, const Json& v, std::string_view source,
                      StimulusDesign& d, std::optional<std::vector<std::string>>& containers) {
  if (key == "name") {
    d.name = core::StringField(v, source, key, /*allow_empty=*/true);
  } else if (key == "description" || key == "comment") {
    // free text
  } else if (key == "seed") {
    if (!v.is_number_unsigned()) core::FieldError(source, key, "expected a non-negative integer");
    d.seed = v.get<std::uint64_t>();
  } else if (key == "vowels") {
    d.vowels = core::StringListField(v, source, key);
  } else if (key == "consonants") {
    d.consonants = core::StringListField(v, source, key);
  } else if (key == "snr_db") {
    d.snr_db = core::NumberListField(v, source, key);
  } else if (key == "conditions") {
    if (!v.is_array()) core::FieldError(source, key, "expected an array");
    d.conditions.clear();
    for (const auto& c : v) d.conditions.push_back(ParseCondition(c, source));
  } else if (key == "mcgurk") {
    d.mcgurk = ParseMcGurkPairs(v, source, key);
  } else if (key == "mcgurk_alignment") {
    d.mcgurk_alignment = ParseMcGurkAlignment(v, source, key);
  } else if (key == "mcgurk_asynchrony_ms") {
    d.mcgurk_asynchrony_ms = core::NumberListField(v, source, key);
  } else if (key == "noise") {
    ParseNoise(v, source, key, d.noise);
  } else if (key == "containers") {
    containers = core::StringListField(v, source, key);
  } else if (key == "fps") {
    d.fps = core::NumberField(v, source, key);
    if (!(d.fps >= 1 && d.fps <= 120 && d.fps == std::floor(d.fps)))
      core::FieldError(source, key, "expected an integer frame rate in [1, 120]");
  } else if (key == "natural_fps") {
    d.natural_fps = core::NumberField(v, source, key);
    if (!(d.natural_fps >= 1 && d.natural_fps == std::floor(d.natural_fps)))
      core::FieldError(source, key, "expected a whole number of frames per second");
  } else if (key == "crossfade") {
    if (!v.is_boolean()) core::FieldError(source, key, "expected true or false");
    d.crossfade = v.get<bool>();
  } else if (key == "crossfade_token") {
    d.crossfade_token = core::StringField(v, source, key, /*allow_empty=*/true);
  } else {
    core::FieldError(
        source, key,
        "unknown key (expected name, seed, vowels, consonants, snr_db, conditions, mcgurk, "
        "mcgurk_alignment, mcgurk_asynchrony_ms, noise, containers, fps, natural_fps, crossfade, "
        "crossfade_token)");
  }
}

// The checks across fields, once every key is read; then the containers and the McGurk tokens.
void ValidateDesignFields(StimulusDesign& d, std::string_view source,
                          const std::vector<std::string>& known,
                          const std::optional<std::vector<std::string>>& containers) {
  for (const auto& p : d.vowels)
    if (!Known(known, p)) core::FieldError(source, "vowels", "unknown vowel '" + p + "' (SAMPA)");
  for (const auto& p : d.consonants)
    if (!Known(known, p))
      core::FieldError(source, "consonants", "unknown consonant '" + p + "' (SAMPA)");
  if (std::fmod(d.fps, d.natural_fps) != 0)
    core::FieldError(source, "natural_fps",
                     "expected a divisor of fps (" + std::to_string(d.fps) + ")");
  if (d.snr_db.empty()) core::FieldError(source, "snr_db", "expected at least one SNR");
  for (double s : d.snr_db)
    if (!(s >= -60 && s <= 60))
      core::FieldError(source, "snr_db",
                       "SNR " + std::to_string(s) + " dB is outside [-60, +60] dB");
  std::set<std::string> names;
  for (const auto& c : d.conditions)
    if (!names.insert(c.name).second)
      core::FieldError(source, "conditions", "duplicate '" + c.name + "'");
  if (d.conditions.empty())
    core::FieldError(source, "conditions", "expected at least one condition");
  if (containers) {
    d.containers.clear();
    for (const auto& c : *containers)
      d.containers.push_back(ParseContainer(c, core::FieldLocation(source, "containers")));
  }
  if (d.containers.empty()) core::FieldError(source, "containers", "expected mp4 and/or webm");
  for (auto& m : d.mcgurk) {
    m.audio = SplitVcv(m.audio_token, known);
    m.video = SplitVcv(m.video_token, known);
  }
  for (double a : d.mcgurk_asynchrony_ms)
    if (!(std::abs(a) <= 500))
      core::FieldError(source, "mcgurk_asynchrony_ms", "expected values in ±500 ms");
  if (d.crossfade) SplitVcv(d.crossfade_token, known);
}

}  // namespace

StimulusDesign ParseDesign(const Json& json, std::string_view source,
                           const std::vector<std::string>& known) {
  if (!json.is_object()) throw core::InputError(std::string(source) + ": expected a JSON object");
  StimulusDesign d;
  d.conditions = DefaultConditions();
  // Parsed into d.containers after the other fields' checks (the order of the messages).
  std::optional<std::vector<std::string>> containers;
  for (const auto& [key, v] : json.items()) ParseDesignField(key, v, source, d, containers);
  ValidateDesignFields(d, source, known, containers);
  return d;
}

StimulusDesign ReadDesign(const std::filesystem::path& path,
                          const std::vector<std::string>& known) {
  const std::string text = core::ReadFile(path);
  const Json json = core::ParseJson(text, path.string());
  StimulusDesign d = ParseDesign(json, path.string(), known);
  d.base_dir = path.parent_path();
  // Trajectory patterns are relative to the design file's folder.
  for (auto& c : d.conditions)
    if (!c.trajectories.empty() && std::filesystem::path(c.trajectories).is_relative())
      c.trajectories = (d.base_dir / c.trajectories).string();
  return d;
}

Json DesignToJson(const StimulusDesign& d) {
  Json j;
  j["name"] = d.name;
  j["seed"] = d.seed;
  j["vowels"] = d.vowels;
  j["consonants"] = d.consonants;
  j["snr_db"] = d.snr_db;
  Json conditions = Json::array();
  for (const auto& c : d.conditions) {
    Json cj;
    cj["name"] = c.name;
    cj["kind"] = c.kind == ConditionSpec::Kind::kNil       ? "nil"
                 : c.kind == ConditionSpec::Kind::kNatural ? "natural"
                                                           : "plf";
    if (!c.trajectories.empty()) cj["trajectories"] = c.trajectories;
    conditions.push_back(cj);
  }
  j["conditions"] = conditions;
  Json mc = Json::array();
  for (const auto& m : d.mcgurk) mc.push_back({{"audio", m.audio_token}, {"video", m.video_token}});
  j["mcgurk"] = mc;
  j["mcgurk_alignment"] = d.mcgurk_alignment == McGurkAlignment::kRelease      ? "release"
                          : d.mcgurk_alignment == McGurkAlignment::kVowelOnset ? "vowel_onset"
                                                                               : "envelope";
  j["mcgurk_asynchrony_ms"] = d.mcgurk_asynchrony_ms;
  j["noise"] = {{"kind", NoiseKindName(d.noise.kind)},
                {"level_policy", LevelPolicyName(d.noise.level_policy)},
                {"level_dbfs", d.noise.level_dbfs},
                {"lead_in_s", d.noise.lead_in_s},
                {"lead_out_s", d.noise.lead_out_s},
                {"ramp_s", d.noise.ramp_s}};
  Json containers = Json::array();
  for (Container c : d.containers) containers.push_back(ContainerName(c));
  j["containers"] = containers;
  j["fps"] = d.fps;
  j["natural_fps"] = d.natural_fps;
  j["crossfade"] = d.crossfade;
  j["crossfade_token"] = d.crossfade_token;
  return j;
}

Json ExperimentOneDesign() {
  StimulusDesign d;
  d.conditions = DefaultConditions();
  Json j = DesignToJson(d);
  j["description"] =
      "Experiment I of Odisio (2005), section 5.4.1.1: VCV in a/i/u context with the ten voiced "
      "consonants, white noise at six SNRs, McGurk audio [aba] on video [aga]; conditions nil, "
      "natural, plf (point-light face animated from the ground truth).";
  return j;
}

Json ExperimentTwoDesign() {
  StimulusDesign d;
  d.name = "experiment-II";
  d.snr_db = {-24, -18, 0};
  d.conditions = {{"ground_truth", ConditionSpec::Kind::kPointLight, ""}};
  d.mcgurk.clear();
  d.crossfade = false;
  Json j = DesignToJson(d);
  j["description"] =
      "Experiment II of Odisio (2005), section 5.5: point-light faces animated from the ground "
      "truth and from the tracker's trajectories, SNR -24/-18/0 dB. Add one condition per "
      "tracker as {\"name\": \"tex_lin\", \"kind\": \"plf\", \"trajectories\": "
      "\"tracks/tex_lin/{token}.tsv\"}.";
  return j;
}

namespace {

// Two stimuli with the same id would write the same file (and share one audio variant).
void RefuseDuplicateIds(const std::vector<PlannedStimulus>& plan) {
  std::map<std::string, const PlannedStimulus*> seen;
  for (const auto& s : plan) {
    const auto [it, inserted] = seen.emplace(s.id, &s);
    if (inserted) continue;
    const PlannedStimulus& other = *it->second;
    throw core::InputError(
        "design: two stimuli get the same file name '" + s.id + "' (SNR " +
        core::FormatNumber(other.snr_db) + " and " + core::FormatNumber(s.snr_db) +
        " dB, asynchrony " + core::FormatNumber(other.asynchrony_ms) + " and " +
        core::FormatNumber(s.asynchrony_ms) +
        " ms): names keep SNRs to 0.1 dB and asynchronies to 1 ms, so use values that differ "
        "there");
  }
}

}  // namespace

StimulusDesign QuickDesign(StimulusDesign design) {
  design.name += " (quick)";
  design.vowels = {"a"};
  design.consonants = {"b", "g"};
  design.snr_db = {-6, 6};
  return design;
}

std::vector<PlannedStimulus> PlanStimuli(const StimulusDesign& d) {
  std::vector<PlannedStimulus> out;
  for (const auto& c : d.conditions) {
    for (const auto& v : d.vowels) {
      for (const auto& k : d.consonants) {
        const std::string token = v + k + v;
        for (double snr : d.snr_db) {
          PlannedStimulus s;
          s.condition = c.name;
          s.audio_token = s.video_token = token;
          s.vowel = v;
          s.audio_consonant = s.video_consonant = k;
          s.snr_db = snr;
          s.id = c.name + "_" + token + "_snr" + SnrTag(snr);
          s.noise_seed = core::Fnv1a(token + "@" + SnrTag(snr), d.seed);
          out.push_back(s);
        }
      }
    }
    for (const auto& m : d.mcgurk) {
      for (double async : d.mcgurk_asynchrony_ms) {
        for (double snr : d.snr_db) {
          PlannedStimulus s;
          s.condition = c.name;
          s.audio_token = m.audio_token;
          s.video_token = m.video_token;
          s.mcgurk = true;
          s.asynchrony_ms = async;
          if (m.audio.vowel.empty() || m.video.vowel.empty())
            throw core::Error("PlanStimuli: the design was not parsed (McGurk parts missing)");
          s.vowel = m.audio.vowel;
          s.audio_consonant = m.audio.consonant;
          s.video_consonant = m.video.consonant;
          s.snr_db = snr;
          char asy[32] = "";
          if (d.mcgurk_asynchrony_ms.size() > 1 || async != 0)
            std::snprintf(asy, sizeof asy, "_async%+04.0f", async);
          s.id = c.name + "_mcgurk-A" + m.audio_token + "-V" + m.video_token + asy + "_snr" +
                 SnrTag(snr);
          s.noise_seed = core::Fnv1a(
              "mcgurk:" + m.audio_token + "/" + m.video_token + asy + "@" + SnrTag(snr), d.seed);
          out.push_back(s);
        }
      }
    }
  }
  RefuseDuplicateIds(out);
  return out;
}

}  // namespace plavis::stimuli
