#include "corpora/speaker/speech_audio.h"

#include <espeak-ng/speak_lib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <utility>

#include "core/error.h"
#include "core/text.h"
#include "corpora/labels/sampa.h"

namespace plavis::speaker {
namespace {

// SAMPA (docs/STIMULI-AUDIO.md) → espeak-ng's French phoneme mnemonics, found by experiment: the
// phoneme events of "[[...]]" input give back the IPA of the second column for the mnemonic of the
// first ("Y" → ø, "W~" → œ̃, "r" → ʁ, "n^" → ɲ). A and H are absent: espeak-ng's French has
// no /ɑ/ and no /ɥ/ ("[[a'Ha]]" is silent, "huit" is read [yit]).
struct PhonemeName {
  std::string_view sampa;
  std::string_view espeak;
  std::string_view ipa;
};
constexpr std::array<PhonemeName, 40> kPhonemes = {{
    {"a", "a", "a"}, {"e", "e", "e"},   {"E", "E", "ɛ"},   {"i", "i", "i"},   {"o", "o", "o"},
    {"O", "O", "ɔ"}, {"u", "u", "u"},   {"y", "y", "y"},   {"2", "Y", "ø"},   {"9", "W", "œ"},
    {"@", "@", "ə"}, {"a~", "A~", "ɑ̃"}, {"e~", "E~", "ɛ̃"}, {"o~", "O~", "ɔ̃"}, {"9~", "W~", "œ̃"},
    {"p", "p", "p"}, {"b", "b", "b"},   {"t", "t", "t"},   {"d", "d", "d"},   {"k", "k", "k"},
    {"g", "g", "ɡ"}, {"f", "f", "f"},   {"v", "v", "v"},   {"s", "s", "s"},   {"z", "z", "z"},
    {"S", "S", "ʃ"}, {"Z", "Z", "ʒ"},   {"m", "m", "m"},   {"n", "n", "n"},   {"J", "n^", "ɲ"},
    {"N", "N", "ŋ"}, {"l", "l", "l"},   {"R", "r", "ʁ"},   {"j", "j", "j"},   {"w", "w", "w"},
    {"T", "T", "θ"}, {"D", "D", "ð"},   {"a", "a", "ɑ"},   {"g", "g", "g"},   {"H", "", "ɥ"},
}};
// (The last three rows only map IPA back: espeak-ng may spell /a/ as ɑ and ɡ as g in text mode;
// its French voice says [y] for /ɥ/ ("nuit" [nyi]) but another version or voice may not.)
constexpr std::size_t kForwardRows = 37;

// One espeak event, flattened so that it crosses the pipe from the synthesis process.
struct RawEvent {
  std::int32_t type = 0;
  std::int32_t sample = 0;
  std::int32_t text_position = 0;  // characters from the start of the text, 1-based
  std::int32_t length = 0;         // word length in characters (word events)
  std::array<char, 9> name{};      // phoneme name (IPA), zero-terminated
};

struct RawSynthesis {
  std::int32_t status = 0;  // 0 ok, else one of the Status codes below
  std::int32_t sample_rate = 0;
  std::vector<std::int16_t> samples;
  std::vector<RawEvent> events;
};

enum Status : std::int32_t { kOk = 0, kInitFailed = 1, kNoVoice = 2, kSynthFailed = 3 };

RawSynthesis* g_child_synthesis = nullptr;  // the synthesis process's only espeak client

int CollectCallback(short* wav, int count, espeak_EVENT* events) {
  if (wav != nullptr && count > 0)
    g_child_synthesis->samples.insert(g_child_synthesis->samples.end(), wav, wav + count);
  for (espeak_EVENT* e = events; e != nullptr && e->type != espeakEVENT_LIST_TERMINATED; ++e) {
    RawEvent raw;
    raw.type = e->type;
    raw.sample = e->sample;
    raw.text_position = e->text_position;
    raw.length = e->length;
    if (e->type == espeakEVENT_PHONEME) std::memcpy(raw.name.data(), e->id.string, 8);
    g_child_synthesis->events.push_back(raw);
  }
  return 0;
}

// Runs in the forked synthesis process: espeak-ng initialised once, for this one utterance.
RawSynthesis SynthesizeHere(const std::string& input, int flags, const SpeechOptions& options) {
  RawSynthesis out;
  g_child_synthesis = &out;
  out.sample_rate =
      espeak_Initialize(AUDIO_OUTPUT_SYNCHRONOUS, 0, nullptr,
                        espeakINITIALIZE_PHONEME_EVENTS | espeakINITIALIZE_PHONEME_IPA);
  if (out.sample_rate <= 0) {
    out.status = kInitFailed;
    return out;
  }
  if (espeak_SetVoiceByName(options.voice.c_str()) != EE_OK) {
    out.status = kNoVoice;
    return out;
  }
  espeak_SetParameter(espeakRATE, options.rate_wpm, 0);
  espeak_SetParameter(espeakPITCH, options.pitch, 0);
  espeak_SetParameter(espeakRANGE, options.pitch_range, 0);
  espeak_SetSynthCallback(CollectCallback);
  if (espeak_Synth(input.c_str(), input.size() + 1, 0, POS_CHARACTER, 0, espeakCHARS_UTF8 | flags,
                   nullptr, nullptr) != EE_OK ||
      espeak_Synchronize() != EE_OK) {
    out.status = kSynthFailed;
  }
  return out;
}

template <typename T>
void AppendPod(std::string& out, const T* data, std::size_t count) {
  out.append(reinterpret_cast<const char*>(data), sizeof(T) * count);
}

template <typename T>
void ReadPod(const std::string& in, std::size_t& pos, T* data, std::size_t count) {
  const std::size_t bytes = sizeof(T) * count;
  if (pos + bytes > in.size()) throw core::Error("speech synthesis: truncated result");
  if (bytes > 0) std::memcpy(data, in.data() + pos, bytes);  // data may be null when empty
  pos += bytes;
}

class FileDescriptor {
 public:
  explicit FileDescriptor(int fd = -1) : fd_(fd) {}
  ~FileDescriptor() { Reset(); }
  FileDescriptor(const FileDescriptor&) = delete;
  FileDescriptor& operator=(const FileDescriptor&) = delete;
  int get() const { return fd_; }
  void Reset() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }

 private:
  int fd_;
};

// Waits for the synthesis process even if the parent leaves by an exception.
class ChildProcess {
 public:
  explicit ChildProcess(pid_t pid) : pid_(pid) {}
  ~ChildProcess() {
    if (pid_ > 0) Wait();
  }
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;
  int Wait() {
    int status = 0;
    while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
    }
    pid_ = -1;
    return status;
  }

 private:
  pid_t pid_;
};

// Synthesises in a forked process. espeak-ng is not reproducible from one call to the next
// within a process: its wave generator keeps function-static state (the pitch-flutter index,
// the phase of the glottal cycle) across utterances, and the same "[[a'Sa]]" gave 7500, 7517,
// 7513 and 7508 samples in four successive calls. espeak_Terminate() followed by a second
// espeak_Initialize() hangs in espeak-ng 1.51. A fresh process for every utterance gives the
// same samples every time, and keeps espeak's global state out of the caller's process (so
// no mutex is needed and calls may run concurrently).
// The synthesis process's result as bytes for the pipe: status, rate, samples, events.
std::string EncodeSynthesis(const RawSynthesis& result) {
  std::string bytes;
  const std::uint64_t n_samples = result.samples.size();
  const std::uint64_t n_events = result.events.size();
  AppendPod(bytes, &result.status, 1);
  AppendPod(bytes, &result.sample_rate, 1);
  AppendPod(bytes, &n_samples, 1);
  AppendPod(bytes, result.samples.data(), n_samples);
  AppendPod(bytes, &n_events, 1);
  AppendPod(bytes, result.events.data(), n_events);
  return bytes;
}

// The inverse of EncodeSynthesis (throws on a truncated result).
RawSynthesis DecodeSynthesis(const std::string& bytes) {
  RawSynthesis result;
  std::size_t pos = 0;
  std::uint64_t n_samples = 0, n_events = 0;
  ReadPod(bytes, pos, &result.status, 1);
  ReadPod(bytes, pos, &result.sample_rate, 1);
  ReadPod(bytes, pos, &n_samples, 1);
  result.samples.resize(n_samples);
  ReadPod(bytes, pos, result.samples.data(), n_samples);
  ReadPod(bytes, pos, &n_events, 1);
  result.events.resize(n_events);
  ReadPod(bytes, pos, result.events.data(), n_events);
  return result;
}

// Writes all of `bytes` to `fd`; false on an error (no exception: runs in the forked process).
bool WriteAll(int fd, const std::string& bytes) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t w = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) return false;
    done += static_cast<std::size_t>(w);
  }
  return true;
}

// Reads `fd` to its end.
std::string ReadAll(int fd) {
  std::string bytes;
  std::array<char, 65536> buffer;
  while (true) {
    const ssize_t r = ::read(fd, buffer.data(), buffer.size());
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) throw core::Error(std::string("speech synthesis: read: ") + std::strerror(errno));
    if (r == 0) break;
    bytes.append(buffer.data(), static_cast<std::size_t>(r));
  }
  return bytes;
}

// The synthesis process's status as an exception; a result without audio is an error too.
void ThrowOnFailure(const RawSynthesis& result, const std::string& input,
                    const SpeechOptions& options) {
  switch (result.status) {
    case kOk:
      break;
    case kInitFailed:
      throw core::Error("speech synthesis: espeak_Initialize failed (is espeak-ng-data there?)");
    case kNoVoice:
      throw core::InputError("speech: espeak-ng has no voice '" + options.voice + "'");
    default:
      throw core::Error("speech synthesis: espeak_Synth failed for '" + input + "'");
  }
  if (result.samples.empty()) {
    throw core::Error("speech synthesis: espeak-ng produced no audio for '" + input + "'");
  }
}

// Synthesises in a forked process. espeak-ng is not reproducible from one call to the next
// within a process: its wave generator keeps function-static state (the pitch-flutter index,
// the phase of the glottal cycle) across utterances, and the same "[[a'Sa]]" gave 7500, 7517,
// 7513 and 7508 samples in four successive calls. espeak_Terminate() followed by a second
// espeak_Initialize() hangs in espeak-ng 1.51. A fresh process for every utterance gives the
// same samples every time, and keeps espeak's global state out of the caller's process (so
// no mutex is needed and calls may run concurrently).
RawSynthesis Synthesize(const std::string& input, int flags, const SpeechOptions& options) {
  int fds[2];
  if (::pipe(fds) != 0) {
    throw core::Error(std::string("speech synthesis: pipe: ") + std::strerror(errno));
  }
  FileDescriptor read_end(fds[0]);
  FileDescriptor write_end(fds[1]);
  const pid_t pid = ::fork();
  if (pid < 0) throw core::Error(std::string("speech synthesis: fork: ") + std::strerror(errno));
  if (pid == 0) {
    // The synthesis process: no exceptions, no destructors of the parent's objects (_exit).
    ::close(fds[0]);
    int code = 0;
    try {
      if (!WriteAll(fds[1], EncodeSynthesis(SynthesizeHere(input, flags, options)))) code = 1;
    } catch (...) {
      code = 1;
    }
    ::_exit(code);
  }
  ChildProcess child(pid);
  write_end.Reset();
  const std::string bytes = ReadAll(read_end.get());
  const int status = child.Wait();
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    throw core::Error("speech synthesis: the espeak-ng process failed (status " +
                      std::to_string(status) + ")");
  }
  RawSynthesis result = DecodeSynthesis(bytes);
  ThrowOnFailure(result, input, options);
  return result;
}

// Removes espeak's stress and length marks and its '-' (unstressed-syllable) marks.
std::string StripMarks(std::string_view ipa) {
  std::string out(ipa);
  for (std::string_view mark : {"ˈ", "ˌ", "ː", "ˑ", "-"}) {
    for (std::size_t at; (at = out.find(mark)) != std::string::npos;) out.erase(at, mark.size());
  }
  return out;
}

// Byte offset of each character of a UTF-8 string (and one past the end).
std::vector<std::size_t> CharacterOffsets(std::string_view text) {
  std::vector<std::size_t> offsets;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if ((static_cast<unsigned char>(text[i]) & 0xC0) != 0x80) offsets.push_back(i);
  }
  offsets.push_back(text.size());
  return offsets;
}

// Appends [xmin, xmax) to an interval tier, merging consecutive silences.
void Append(corpora::Tier& tier, double xmin, double xmax, const std::string& text) {
  if (xmax <= xmin) return;
  if (!tier.intervals.empty() && text.empty() && tier.intervals.back().text.empty()) {
    tier.intervals.back().xmax = xmax;
    return;
  }
  tier.intervals.push_back({xmin, xmax, text});
}

struct Phone {
  std::int64_t begin = 0;  // samples of the synthesised audio
  std::int64_t end = 0;
  std::string sampa;  // "" for a pause
  int word = -1;      // index into the words, -1 for none
};

// The phones of a synthesis from its phoneme events: each event starts a phone that ends at
// the next event (or at the end of the audio); events with no name are pauses.
std::vector<Phone> PhonesOf(const RawSynthesis& raw, std::string_view text_for_errors,
                            std::vector<std::pair<int, int>>* word_spans) {
  std::vector<Phone> phones;
  int word = -1;
  for (const RawEvent& event : raw.events) {
    if (event.type == espeakEVENT_WORD && event.length > 0) {
      if (word_spans != nullptr) {
        word_spans->push_back({event.text_position, event.length});
        word = static_cast<int>(word_spans->size()) - 1;
      }
    } else if (event.type == espeakEVENT_PHONEME) {
      const std::string ipa = StripMarks(event.name.data());
      Phone phone{event.sample, 0, "", -1};
      if (!ipa.empty()) {
        const std::optional<std::string> sampa = IpaToSampa(ipa);
        if (!sampa) {
          throw core::InputError("speech: espeak-ng pronounces '" + std::string(text_for_errors) +
                                 "' with the phoneme [" + ipa +
                                 "], which has no French SAMPA label");
        }
        phone.sampa = *sampa;
        phone.word = word;
      }
      // A pause belongs to no word but does not end the current one: before a word with an
      // h aspiré ("de hachis") espeak-ng puts a zero-length pause after the word's event and
      // before its first phoneme.
      phones.push_back(phone);
    }
  }
  const auto total = static_cast<std::int64_t>(raw.samples.size());
  for (std::size_t i = 0; i < phones.size(); ++i) {
    phones[i].end = i + 1 < phones.size() ? phones[i + 1].begin : total;
    phones[i].begin = std::min(phones[i].begin, total);
    phones[i].end = std::clamp(phones[i].end, phones[i].begin, total);
  }
  return phones;
}

// Audio with the lead and trail silences, and the phones (and words) tiers.
Utterance Assemble(const RawSynthesis& raw, const std::vector<Phone>& phones,
                   const std::vector<std::string>* words, const SpeechOptions& options) {
  const int rate = raw.sample_rate;
  const std::int64_t lead = std::llround(options.lead_silence_s * rate);
  const std::int64_t trail = std::llround(options.trail_silence_s * rate);
  const auto n = static_cast<std::int64_t>(raw.samples.size());
  Utterance utterance;
  utterance.audio.sample_rate = rate;
  utterance.audio.samples.assign(lead + n + trail, 0.0f);
  for (std::int64_t i = 0; i < n; ++i) {
    utterance.audio.samples[lead + i] = static_cast<float>(raw.samples[i] / 32768.0);
  }
  const double duration = double(lead + n + trail) / rate;
  const auto time = [&](std::int64_t sample) { return double(lead + sample) / rate; };
  corpora::TextGrid& grid = utterance.labels;
  grid.xmax = duration;
  corpora::Tier phone_tier{"phones", true, 0, duration, {}};
  Append(phone_tier, 0, time(0), "");
  std::int64_t covered = 0;
  for (const Phone& phone : phones) {
    Append(phone_tier, time(covered), time(phone.begin), "");  // audio before the first event
    Append(phone_tier, time(phone.begin), time(phone.end), phone.sampa);
    covered = std::max(covered, phone.end);
  }
  Append(phone_tier, time(covered), duration, "");
  grid.tiers.push_back(std::move(phone_tier));
  if (words != nullptr) {
    corpora::Tier word_tier{"words", true, 0, duration, {}};
    double last = 0;
    for (std::size_t i = 0; i < phones.size();) {
      if (phones[i].word < 0 || phones[i].end <= phones[i].begin) {
        ++i;
        continue;
      }
      std::size_t j = i;
      while (j + 1 < phones.size() && phones[j + 1].word == phones[i].word) ++j;
      Append(word_tier, last, time(phones[i].begin), "");
      Append(word_tier, time(phones[i].begin), time(phones[j].end), (*words)[phones[i].word]);
      last = time(phones[j].end);
      i = j + 1;
    }
    Append(word_tier, last, duration, "");
    grid.tiers.push_back(std::move(word_tier));
  }
  return utterance;
}

}  // namespace

void SpeechOptions::Check() const {
  if (voice.empty()) throw core::InputError("speech: voice is empty, expected e.g. \"fr\"");
  if (rate_wpm < 80 || rate_wpm > 450) {
    throw core::InputError("speech: rate_wpm " + std::to_string(rate_wpm) +
                           ", expected 80 to 450 words per minute");
  }
  if (pitch < 0 || pitch > 100) {
    throw core::InputError("speech: pitch " + std::to_string(pitch) + ", expected 0 to 100");
  }
  if (pitch_range < 0 || pitch_range > 100) {
    throw core::InputError("speech: pitch_range " + std::to_string(pitch_range) +
                           ", expected 0 to 100");
  }
  if (!(lead_silence_s >= 0 && lead_silence_s <= 10) ||
      !(trail_silence_s >= 0 && trail_silence_s <= 10)) {
    throw core::InputError("speech: lead_silence_s " + core::FormatNumber(lead_silence_s) +
                           ", trail_silence_s " + core::FormatNumber(trail_silence_s) +
                           ", expected durations in [0, 10] s");
  }
}

std::optional<std::string> IpaToSampa(std::string_view ipa) {
  const std::string bare = StripMarks(ipa);
  for (const PhonemeName& name : kPhonemes) {
    if (name.ipa == bare) return std::string(name.sampa);
  }
  return std::nullopt;
}

std::string EspeakPhonemeInput(const std::vector<std::string>& sampa) {
  std::vector<std::string_view> mnemonics;
  for (const std::string& phone : sampa) {
    const PhonemeName* found = nullptr;
    for (std::size_t i = 0; i < kForwardRows; ++i) {
      if (kPhonemes[i].sampa == phone) found = &kPhonemes[i];
    }
    if (found == nullptr) {
      throw core::InputError("speech: the phoneme [" + phone +
                             "] cannot be synthesised by espeak-ng's French voice");
    }
    mnemonics.push_back(found->espeak);
  }
  // French stress: the last syllable, whose onset is the consonants before the last vowel.
  std::size_t stress = 0;
  for (std::size_t i = sampa.size(); i-- > 0;) {
    if (corpora::IsSampaVowel(sampa[i])) {
      stress = i;
      while (stress > 0 && !corpora::IsSampaVowel(sampa[stress - 1])) --stress;
      break;
    }
  }
  std::string input = "[[";
  for (std::size_t i = 0; i < mnemonics.size(); ++i) {
    if (i == stress) input += "'";
    input += mnemonics[i];
  }
  return input + "]]";
}

Utterance SpeakLogatome(std::string_view sampa, const SpeechOptions& options) {
  options.Check();
  const std::vector<std::string> requested = corpora::SplitSampa(sampa);
  if (requested.empty()) throw core::InputError("speech: empty logatome");
  const RawSynthesis raw = Synthesize(EspeakPhonemeInput(requested), espeakPHONEMES, options);
  const std::vector<Phone> phones = PhonesOf(raw, sampa, nullptr);
  std::vector<std::string> produced;
  for (const Phone& phone : phones) {
    if (!phone.sampa.empty()) produced.push_back(phone.sampa);
  }
  if (produced != requested) {
    std::string got;
    for (const std::string& p : produced) got += (got.empty() ? "" : " ") + p;
    throw core::Error("speech: espeak-ng synthesised [" + got + "] for the logatome [" +
                      std::string(sampa) + "]");
  }
  return Assemble(raw, phones, nullptr, options);
}

Utterance SpeakText(std::string_view french_text, const SpeechOptions& options) {
  options.Check();
  if (core::Trim(french_text).empty()) throw core::InputError("speech: empty text");
  const std::string text(french_text);
  const RawSynthesis raw = Synthesize(text, 0, options);
  std::vector<std::pair<int, int>> spans;
  const std::vector<Phone> phones = PhonesOf(raw, text, &spans);
  const std::vector<std::size_t> offsets = CharacterOffsets(text);
  const auto characters = static_cast<int>(offsets.size()) - 1;
  // A word runs to the start of the next word event: espeak-ng reads some phrases from its
  // dictionary as one word ("tout le monde") and signals only their first word.
  std::vector<std::string> words;
  for (std::size_t w = 0; w < spans.size(); ++w) {
    const int first = std::clamp(spans[w].first - 1, 0, characters);
    const int next = w + 1 < spans.size() ? spans[w + 1].first - 1 : characters;
    const int last = std::clamp(std::max(next, first + spans[w].second), first, characters);
    std::string_view word =
        std::string_view(text).substr(offsets[first], offsets[last] - offsets[first]);
    constexpr std::string_view kNotWord = " \t\r\n.,;:!?\"()'";
    while (!word.empty() && kNotWord.find(word.back()) != std::string_view::npos) {
      word.remove_suffix(1);
    }
    while (!word.empty() && kNotWord.find(word.front()) != std::string_view::npos) {
      word.remove_prefix(1);
    }
    words.emplace_back(word);
  }
  return Assemble(raw, phones, &words, options);
}

}  // namespace plavis::speaker
