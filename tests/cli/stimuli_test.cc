// End-to-end tests of `plavis stimuli build`, `plavis render` and `plavis speaker record` on the
// embedded virtual speaker: what a researcher checks of a stimulus set (counts, exact SNRs,
// A/V sync, browser-playable encodings checked with ffprobe, reproducibility) and bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "core/image.h"
#include "tests/test_util.h"

namespace plavis {
namespace {

// The A/V offset's resolution: one sample of the 48 kHz decoding (0.0208 ms).
constexpr double kOneSampleAt48kHz_ms = 0.021;
// The SNR measured with ffmpeg on the decoded (lossy) audio against the design's label.
constexpr double kDecodedSnrVsLabelDb = 0.1;
// The same against the manifest's delivered_snr_db (measured: 1e-4 dB; see
// DeliveredSnrMeasuredWithFfmpegIsTheTarget).
constexpr double kDecodedSnrVsManifestDb = 0.005;
// The noise level over 0.18 s of a nil WAV's lead-in: sampling of the noise.
constexpr double kNoiseLevelDb = 0.5;

using nlohmann::json;
namespace fs = std::filesystem;

std::string Shell(const std::string& command) {
  std::string out;
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return out;
  std::array<char, 4096> buf;
  std::size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) out.append(buf.data(), n);
  pclose(pipe);
  return out;
}

/// ffprobe's view of a file (an independent decoder of what a browser gets).
json Probe(const fs::path& file) {
  const std::string out = Shell(
      "ffprobe -v error -count_frames -show_streams -show_format -of json '" + file.string() + "'");
  return json::parse(out);
}

/// Top-level MP4 boxes in file order.
std::vector<std::string> TopLevelBoxes(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::vector<std::string> boxes;
  while (in) {
    unsigned char head[8];
    if (!in.read(reinterpret_cast<char*>(head), 8)) break;
    std::uint64_t size =
        (std::uint64_t(head[0]) << 24) | (head[1] << 16) | (head[2] << 8) | head[3];
    boxes.emplace_back(reinterpret_cast<char*>(head + 4), 4);
    if (size == 1) {
      unsigned char big[8];
      in.read(reinterpret_cast<char*>(big), 8);
      size = 0;
      for (unsigned char c : big) size = (size << 8) | c;
      in.seekg(static_cast<std::streamoff>(size) - 16, std::ios::cur);
    } else {
      in.seekg(static_cast<std::streamoff>(size) - 8, std::ios::cur);
    }
  }
  return boxes;
}

/// Mono 16-bit PCM samples of a WAV written by plavis (canonical 44-byte header checked).
std::vector<double> ReadPcm16(const fs::path& file, int* rate) {
  std::ifstream in(file, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), {});
  EXPECT_EQ(bytes.substr(0, 4), "RIFF");
  EXPECT_EQ(bytes.substr(8, 4), "WAVE");
  std::size_t pos = 12;
  std::vector<double> out;
  while (pos + 8 <= bytes.size()) {
    const std::string id = bytes.substr(pos, 4);
    std::uint32_t size;
    std::memcpy(&size, bytes.data() + pos + 4, 4);
    if (id == "fmt ") {
      std::uint16_t channels, bits;
      std::memcpy(&channels, bytes.data() + pos + 10, 2);
      std::memcpy(rate, bytes.data() + pos + 12, 4);
      std::memcpy(&bits, bytes.data() + pos + 22, 2);
      EXPECT_EQ(channels, 1);
      EXPECT_EQ(bits, 16);
    } else if (id == "data") {
      for (std::uint32_t i = 0; i + 1 < size; i += 2) {
        std::int16_t v;
        std::memcpy(&v, bytes.data() + pos + 8 + i, 2);
        out.push_back(v / 32768.0);
      }
    }
    pos += 8 + size + (size & 1);
  }
  return out;
}

/// Writes mono 32-bit float samples as a WAV file (header by hand: format 3, IEEE float).
void WriteFloatWav(const fs::path& file, const std::vector<double>& samples, int rate) {
  std::string bytes = "RIFF....WAVEfmt ";
  const auto put32 = [&](std::uint32_t v) { bytes.append(reinterpret_cast<const char*>(&v), 4); };
  const auto put16 = [&](std::uint16_t v) { bytes.append(reinterpret_cast<const char*>(&v), 2); };
  put32(16);
  put16(3);  // IEEE float
  put16(1);
  put32(static_cast<std::uint32_t>(rate));
  put32(static_cast<std::uint32_t>(rate) * 4);
  put16(4);
  put16(32);
  bytes += "data";
  put32(static_cast<std::uint32_t>(samples.size() * 4));
  for (double x : samples) {
    const float f = static_cast<float>(x);
    bytes.append(reinterpret_cast<const char*>(&f), 4);
  }
  const std::uint32_t riff = static_cast<std::uint32_t>(bytes.size() - 8);
  std::memcpy(bytes.data() + 4, &riff, 4);
  std::ofstream(file, std::ios::binary) << bytes;
}

/// A file's audio decoded by ffmpeg to mono float at 48 kHz.
std::vector<double> Decode48k(const fs::path& file) {
  const std::string raw =
      Shell("ffmpeg -v error -i '" + file.string() + "' -map 0:a:0 -f f32le -ac 1 -ar 48000 -");
  std::vector<double> out(raw.size() / 4);
  for (std::size_t i = 0; i < out.size(); ++i) {
    float f;
    std::memcpy(&f, raw.data() + 4 * i, 4);
    out[i] = f;
  }
  return out;
}

double MeanSquare(const std::vector<double>& x, std::size_t begin, std::size_t end) {
  double sum = 0;
  for (std::size_t i = begin; i < end; ++i) sum += x[i] * x[i];
  return sum / double(end - begin);
}

struct FfmpegSnr {
  double snr_db = 0, speech_change_db = 0, noise_change_db = 0;
  int lag = 0;  ///< samples at 48 kHz between the decoded stimulus and the decoded clean speech
};

/// The SNR a listener gets from the set's file `f`, measured with the ffmpeg command-line tool
/// and this test's own arithmetic: the clean speech c = speech_gain × `speech` (the take's
/// 22 050 Hz speech) from sample `start` of the WAV (FindSpeech) is taken out of the set's WAV,
/// which leaves the noise as written (wav − c); c is sent through the delivery path by ffmpeg (soxr
/// to 48 kHz with the cutoff and precision of AudioOptions' defaults, then the container's encoder
/// with its settings); the stimulus and c's file are decoded by ffmpeg and aligned (the lag of the
/// largest correlation within ±1 ms); delivered noise = decoded stimulus − decoded c. SNR = the
/// label + the change of the speech's power − the change of the noise's power, both over the whole
/// timeline.
FfmpegSnr MeasureWithFfmpeg(const fs::path& set, const json& f, const std::vector<double>& speech,
                            std::size_t start, const fs::path& work) {
  int rate = 0;
  const std::vector<double> wav = ReadPcm16(set / f["wav"].get<std::string>(), &rate);
  EXPECT_EQ(rate, 22050);
  const double gain = f["speech_gain"];
  std::vector<double> clean(wav.size(), 0.0), noise(wav.size());
  for (std::size_t i = 0; i < speech.size() && start + i < wav.size(); ++i)
    clean[start + i] = gain * speech[i];
  for (std::size_t i = 0; i < wav.size(); ++i) noise[i] = wav[i] - clean[i];
  const bool mp4 = f["container"] == "mp4";
  const fs::path clean_wav = work / "clean.wav", clean_file = work / (mp4 ? "c.mp4" : "c.webm");
  WriteFloatWav(clean_wav, clean, rate);
  Shell("ffmpeg -v error -y -i '" + clean_wav.string() +
        "' -af aresample=48000:resampler=soxr:cutoff=0.995:precision=20 " +
        (mp4 ? "-c:a aac -aac_coder fast -b:a 256k '" : "-c:a libopus -b:a 96k '") +
        clean_file.string() + "'");
  const std::vector<double> m = Decode48k(set / f["file"].get<std::string>());
  const std::vector<double> c = Decode48k(clean_file);
  const std::size_t n = static_cast<std::size_t>(std::lround(wav.size() * 48000.0 / rate));
  EXPECT_GE(m.size(), n);
  EXPECT_GE(c.size(), n);
  if (m.size() < n || c.size() < n) return {};
  FfmpegSnr r;
  double best = -1e300;
  for (int lag = -48; lag <= 48; ++lag) {
    double sum = 0;
    for (std::size_t i = 48; i + 48 < n; ++i) sum += m[i + lag] * c[i];
    if (sum > best) {
      best = sum;
      r.lag = lag;
    }
  }
  std::vector<double> delivered_noise(n);
  for (std::size_t i = 0; i < n; ++i) {
    const long long j = static_cast<long long>(i) + r.lag;
    delivered_noise[i] = (j >= 0 && j < static_cast<long long>(m.size()) ? m[j] : 0.0) - c[i];
  }
  r.speech_change_db = 10 * std::log10(MeanSquare(c, 0, n) / MeanSquare(clean, 0, clean.size()));
  r.noise_change_db =
      10 * std::log10(MeanSquare(delivered_noise, 0, n) / MeanSquare(noise, 0, noise.size()));
  r.snr_db = f["snr_db"].get<double>() + r.speech_change_db - r.noise_change_db;
  return r;
}

/// A take of the virtual speaker (`plavis speaker record TOKEN --no-video`): the clean speech
/// a set's stimuli of that token are mixed from (the same synthesis), and its labelled phones.
struct CleanTake {
  std::vector<double> speech;  ///< 22 050 Hz, from the take's speech.wav
  int rate = 0;
  /// [xmin, xmax) in s of the intervals of speech.TextGrid with a label (the phones V C V).
  std::vector<std::pair<double, double>> phones;
  double duration_s() const { return double(speech.size()) / rate; }
  double release_s() const { return phones.at(2).first; }  ///< onset of the second vowel
};

CleanTake RecordClean(const std::string& token, const fs::path& dir) {
  const auto r = testing::RunPlavis("speaker record " + token + " --no-video --quiet --out '" +
                                    dir.string() + "'");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  CleanTake take;
  take.speech = ReadPcm16(dir / "speech.wav", &take.rate);
  // The long TextGrid format: "xmin = ", "xmax = " then "text = " of each interval.
  std::ifstream in(dir / "speech.TextGrid");
  double xmin = 0, xmax = 0;
  for (std::string line; std::getline(in, line);) {
    const auto eq = line.find(" = ");
    if (eq == std::string::npos) continue;
    const std::string key =
        line.substr(line.find_first_not_of(' '), eq - line.find_first_not_of(' '));
    const std::string value = line.substr(eq + 3);
    if (key == "xmin") xmin = std::stod(value);
    if (key == "xmax") xmax = std::stod(value);
    if (key == "text" && value.find("\"\"") != 0) take.phones.push_back({xmin, xmax});
  }
  EXPECT_EQ(take.phones.size(), 3u) << token;
  return take;
}

/// The lag in [from, to] maximising sum_i x[lag + i] c[i] (over the i where both exist): where
/// `c` sits in `x`.
long BestLag(const std::vector<double>& x, const std::vector<double>& c, long from, long to) {
  long best_lag = from;
  double best = -1e300;
  for (long lag = from; lag <= to; ++lag) {
    double sum = 0;
    for (long i = std::max(0L, -lag); i < static_cast<long>(c.size()); ++i) {
      const long j = lag + i;
      if (j >= static_cast<long>(x.size())) break;
      sum += x[j] * c[i];
    }
    if (sum > best) {
      best = sum;
      best_lag = lag;
    }
  }
  return best_lag;
}

/// Where a WAV of the set holds the take's speech: the first sample of the speech.
std::size_t FindSpeech(const std::vector<double>& wav, const CleanTake& take) {
  return static_cast<std::size_t>(
      BestLag(wav, take.speech, 0, static_cast<long>(wav.size() - take.speech.size() / 2)));
}

class QuickSet : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::TempDir();
    result_ = new testing::CommandResult(testing::RunPlavis(
        "stimuli build --quick --quiet --out '" + (*dir_ / "set").string() + "'"));
    aba_ = new CleanTake(RecordClean("aba", *dir_ / "aba"));
    aga_ = new CleanTake(RecordClean("aga", *dir_ / "aga"));
  }
  static void TearDownTestSuite() {
    delete aga_;
    delete aba_;
    delete result_;
    delete dir_;
  }
  static const CleanTake& Take(const std::string& token) { return token == "aba" ? *aba_ : *aga_; }
  /// The frames of a file's video: its timeline (0.1 s of lead-in, the video token's speech,
  /// 0.1 s of lead-out) rounded up to whole natural frames, 2 at 50 Hz, 1 at 25 Hz (natural).
  static int ExpectedFrames(const json& f) {
    const int natural_frames =
        static_cast<int>(std::ceil((0.2 + Take(f["video_token"]).duration_s()) * 25 - 1e-9));
    return f["condition"] == "natural" ? natural_frames : 2 * natural_frames;
  }
  static fs::path Set() { return *dir_ / "set"; }
  static json Manifest() {
    std::ifstream in(Set() / "manifest.json");
    return json::parse(in);
  }
  static testing::TempDir* dir_;
  static testing::CommandResult* result_;
  static CleanTake *aba_, *aga_;
};
testing::TempDir* QuickSet::dir_ = nullptr;
testing::CommandResult* QuickSet::result_ = nullptr;
CleanTake* QuickSet::aba_ = nullptr;
CleanTake* QuickSet::aga_ = nullptr;

TEST_F(QuickSet, HasEveryFileOfTheDesign) {
  ASSERT_EQ(result_->exit_code, 0) << result_->err;
  const json m = Manifest();
  // 3 conditions × (a × {b, g} × 2 SNRs + the McGurk pair × 2 SNRs) = 3 × 6 files.
  ASSERT_EQ(m["files"].size(), 18u);
  std::map<std::string, int> per_condition;
  int mcgurk = 0;
  for (const auto& f : m["files"]) {
    ++per_condition[f["condition"].get<std::string>()];
    EXPECT_TRUE(fs::exists(Set() / f["file"].get<std::string>())) << f["file"];
    EXPECT_TRUE(fs::exists(Set() / f["wav"].get<std::string>())) << f["wav"];
    if (f["mcgurk"].get<bool>()) {
      ++mcgurk;
      EXPECT_EQ(f["audio_consonant"], "b");
      EXPECT_EQ(f["video_consonant"], "g");
    }
  }
  EXPECT_EQ(per_condition["nil"], 6);
  EXPECT_EQ(per_condition["natural"], 6);
  EXPECT_EQ(per_condition["plf"], 6);
  EXPECT_EQ(mcgurk, 6);
  // Six audio variants (2 tokens × 2 SNRs + McGurk × 2 SNRs), shared by the conditions.
  int wavs = 0;
  for (const auto& e : fs::directory_iterator(Set() / "audio"))
    wavs += e.path().extension() == ".wav";
  EXPECT_EQ(wavs, 6);
  EXPECT_TRUE(fs::exists(Set() / "manifest.tsv"));
  EXPECT_TRUE(fs::exists(Set() / "crossfade-natural-plf.mp4"));
}

TEST_F(QuickSet, PreviewShowsTheNaturalAndThePointLightFace) {
  ASSERT_EQ(result_->exit_code, 0) << result_->err;
  EXPECT_EQ(Manifest()["preview"], "preview.png");
  // Side by side at the stimuli's own size (ffprobe of a natural file: 384 × 576).
  const std::string size =
      Shell("ffprobe -v error -select_streams v:0 -show_entries stream=width,height -of csv=p=0 '" +
            (Set() / "natural" / "natural_aba_snr-06.mp4").string() + "'");
  ASSERT_EQ(size, "384,576\n");
  const core::Image p = core::ReadPng(Set() / "preview.png");
  ASSERT_EQ(p.width, 2 * 384);
  ASSERT_EQ(p.height, 576);
  // Left: the lit natural face on its backdrop (no black pixel); right: white points on black
  // (most pixels exactly black, a few hundred bright ones).
  int left_black = 0, right_black = 0, right_bright = 0;
  for (int y = 0; y < p.height; ++y)
    for (int x = 0; x < p.width; ++x) {
      const core::Rgb c = p.at(x, y);
      const bool black = c.r == 0 && c.g == 0 && c.b == 0;
      if (x < 384)
        left_black += black;
      else {
        right_black += black;
        right_bright += c.r > 128 && c.g > 128 && c.b > 128;
      }
    }
  EXPECT_EQ(left_black, 0);
  EXPECT_GT(right_black, 384 * 576 * 9 / 10);
  EXPECT_GT(right_bright, 200);
}

TEST_F(QuickSet, WavSnrRecomputedFromTheCleanSpeech) {
  // Each of the six WAVs taken apart with the clean speech c of its audio token (its own take):
  // c is found in the WAV by correlation, the speech part is s = g c with g the manifest's
  // speech_gain — checked against the least-squares gain <wav, c> / <c, c> within 4 σ, σ² =
  // P_noise / <c, c> — and the noise is wav − s. SNR = 10 log10(P_speech / P_noise): P_speech the
  // mean of s² over the labelled phones (round(t × 22 050)), P_noise the mean of the noise² over
  // the timeline without the design's 50 ms fades at its ends (the SNR is defined before the
  // fade). Leaving out the fades' 2R samples of N moves P_noise by a relative σ of
  // (2R / N) √(2 / 2R + 2 / (N − 2R)) for white noise (0.3 %, 0.013 dB): within 4 σ of the target.
  ASSERT_EQ(result_->exit_code, 0) << result_->err;
  const json manifest = Manifest();  // kept alive over the loop
  std::set<std::string> wavs;
  for (const auto& f : manifest["files"]) {
    if (!wavs.insert(f["wav"].get<std::string>()).second) continue;
    int rate = 0;
    const std::vector<double> wav = ReadPcm16(Set() / f["wav"].get<std::string>(), &rate);
    ASSERT_EQ(rate, 22050);
    const CleanTake& take = Take(f["audio_token"]);
    const std::size_t start = FindSpeech(wav, take);
    if (!f["mcgurk"].get<bool>()) {
      EXPECT_EQ(start, 2205u) << f["wav"];  // the 0.1 s lead-in
    }
    const double g = f["speech_gain"];
    std::vector<double> s(wav.size(), 0.0);
    double cc = 0, wc = 0;
    for (std::size_t i = 0; i < take.speech.size() && start + i < wav.size(); ++i) {
      s[start + i] = g * take.speech[i];
      cc += take.speech[i] * take.speech[i];
      wc += wav[start + i] * take.speech[i];
    }
    const long n = static_cast<long>(wav.size()), ramp = std::lround(0.05 * rate);
    double noise = 0;
    for (long i = ramp; i < n - ramp; ++i) noise += (wav[i] - s[i]) * (wav[i] - s[i]);
    noise /= double(n - 2 * ramp);
    EXPECT_NEAR(wc / cc, g, 4 * std::sqrt(noise / cc)) << f["wav"];
    double speech = 0;
    long active = 0;
    for (const auto& [x0, x1] : take.phones)
      for (long i = std::lround(x0 * rate); i < std::lround(x1 * rate); ++i, ++active)
        speech += s[start + i] * s[start + i];
    speech /= double(active);
    const double sigma = 2.0 * ramp / n * std::sqrt(1.0 / ramp + 2.0 / double(n - 2 * ramp));
    EXPECT_NEAR(10 * std::log10(speech / noise), f["snr_db"].get<double>(),
                10 * std::log10(1 + 4 * sigma))
        << f["wav"];
  }
  EXPECT_EQ(wavs.size(), 6u);
}

TEST_F(QuickSet, AvOffsetAndDurationsMeasuredByFfmpeg) {
  // Every file decoded by ffprobe/ffmpeg. The A/V offset is where the WAV's audio is heard
  // relative to the first video frame: the streams' start times plus the lag (within ±2 ms)
  // that best correlates the decoded audio with the WAV resampled to 48 kHz by ffmpeg; a 48 kHz
  // sample is 0.021 ms. The decoded audio lasts as long as the video's frames (their number is
  // checked in FilesAreWhatTheBrowserNeeds) within one frame.
  ASSERT_EQ(result_->exit_code, 0) << result_->err;
  const json manifest = Manifest();                    // kept alive over the loop
  std::map<std::string, std::vector<double>> wav_48k;  // each WAV resampled once
  for (const auto& f : manifest["files"]) {
    const fs::path file = Set() / f["file"].get<std::string>();
    const json p =
        json::parse(Shell("ffprobe -v error -show_streams -of json '" + file.string() + "'"));
    ASSERT_EQ(p["streams"].size(), 2u) << file;
    const json& v = p["streams"][0]["codec_type"] == "video" ? p["streams"][0] : p["streams"][1];
    const json& a = p["streams"][0]["codec_type"] == "audio" ? p["streams"][0] : p["streams"][1];
    const std::vector<double> decoded = Decode48k(file);
    const std::string wav_name = f["wav"];
    if (!wav_48k.count(wav_name)) wav_48k[wav_name] = Decode48k(Set() / wav_name);
    const long lag = BestLag(decoded, wav_48k[wav_name], -96, 96);
    const double offset_ms = (std::stod(a["start_time"].get<std::string>()) -
                              std::stod(v["start_time"].get<std::string>())) *
                                 1e3 +
                             lag / 48.0;
    EXPECT_LE(std::abs(offset_ms), kOneSampleAt48kHz_ms) << file;
    EXPECT_NEAR(f["measured_av_offset_ms"].get<double>(), offset_ms, kOneSampleAt48kHz_ms) << file;
    const double fps = f["condition"] == "natural" ? 25 : 50;
    EXPECT_LE(std::abs(decoded.size() / 48000.0 - ExpectedFrames(f) / fps), 1 / fps) << file;
  }
}

TEST_F(QuickSet, DeliveredSnrMeasuredWithFfmpegIsTheTarget) {
  // Three MP4s of [aba] (the same audio variant per SNR in every condition, decoded from each
  // file), measured without plavis's decoder or arithmetic: within 0.1 dB of the label, and
  // within 0.005 dB of the manifest's delivered_snr_db (measured: 1e-4 dB; the two differ by
  // the clean path (ffmpeg's aresample filter and its own AAC encoder run) and by the speech's
  // power, taken over the whole timeline here and over the labelled phones in the build).
  ASSERT_EQ(result_->exit_code, 0) << result_->err;
  testing::TempDir work;
  const std::vector<double>& speech = Take("aba").speech;
  const json manifest = Manifest();
  int checked = 0;
  for (const auto& f : manifest["files"]) {
    const std::string file = f["file"];
    if (file != "nil/nil_aba_snr-06.mp4" && file != "natural/natural_aba_snr+06.mp4" &&
        file != "plf/plf_aba_snr-06.mp4")
      continue;
    const FfmpegSnr r = MeasureWithFfmpeg(Set(), f, speech, 2205, work.path());
    EXPECT_EQ(r.lag, 0) << file;
    EXPECT_NEAR(r.snr_db, f["snr_db"].get<double>(), kDecodedSnrVsLabelDb) << file;
    EXPECT_NEAR(r.snr_db, f["delivered_snr_db"].get<double>(), kDecodedSnrVsManifestDb) << file;
    EXPECT_NEAR(r.noise_change_db, f["delivered_noise_change_db"].get<double>(),
                kDecodedSnrVsManifestDb)
        << file;
    ++checked;
  }
  EXPECT_EQ(checked, 3);
}

TEST_F(QuickSet, FileCountAgreesWithTheManifest) {
  // The summary line counts the rows of manifest.tsv, the cross-fade apart (it printed 559
  // A/V files for the 558 rows of experiment I: the cross-fade was counted in).
  ASSERT_EQ(result_->exit_code, 0) << result_->err;
  std::ifstream in(Set() / "manifest.tsv");
  int rows = -1;  // the header
  for (std::string line; std::getline(in, line);) rows += !line.empty();
  EXPECT_EQ(rows, 18);
  EXPECT_NE(result_->err.find(": " + std::to_string(rows) +
                              " A/V files (the rows of manifest.tsv) + 1 cross-fade and 6 WAV"),
            std::string::npos)
      << result_->err;
}

TEST_F(QuickSet, NoiseLevelFollowsTheLevelPolicy) {
  // Level policy "speech" at −40 dBFS: the noise RMS is −40 − SNR dBFS. The first 0.3 s (the
  // set's 0.1 s lead-in and the recording's own 0.2 s of silence) hold noise only; between the
  // 50 ms ramp and the speech, 0.06-0.24 s = 3969 samples at
  // 22 050 Hz, the measured power has a relative σ of √(2/3969) = 2.2 % (0.1 dB): ±0.5 dB.
  ASSERT_EQ(result_->exit_code, 0) << result_->err;
  int checked = 0;
  const json manifest = Manifest();  // kept alive over the loop
  for (const auto& f : manifest["files"]) {
    if (f["condition"] != "nil") continue;
    int rate = 0;
    const std::vector<double> x = ReadPcm16(Set() / f["wav"].get<std::string>(), &rate);
    ASSERT_EQ(rate, 22050);
    double p = 0;
    const int a = static_cast<int>(0.06 * rate), b = static_cast<int>(0.24 * rate);
    for (int i = a; i < b; ++i) p += x[i] * x[i];
    const double dbfs = 10 * std::log10(p / (b - a));
    EXPECT_NEAR(dbfs, -40.0 - f["snr_db"].get<double>(), kNoiseLevelDb) << f["wav"];
    ++checked;
  }
  EXPECT_EQ(checked, 6);
}

TEST_F(QuickSet, FilesAreWhatTheBrowserNeeds) {
  ASSERT_EQ(result_->exit_code, 0) << result_->err;
  const json m = Manifest();
  for (const auto& f : m["files"]) {
    const fs::path file = Set() / f["file"].get<std::string>();
    const json p = Probe(file);
    ASSERT_EQ(p["streams"].size(), 2u) << file;
    const json& v = p["streams"][0]["codec_type"] == "video" ? p["streams"][0] : p["streams"][1];
    const json& a = p["streams"][0]["codec_type"] == "audio" ? p["streams"][0] : p["streams"][1];
    EXPECT_EQ(v["codec_name"], "h264");
    EXPECT_EQ(v["pix_fmt"], "yuv420p");
    EXPECT_EQ(v["width"], 384);
    EXPECT_EQ(v["height"], 576);
    // The natural video at the thesis's 25 Hz, the others at the trajectories' 50 Hz.
    EXPECT_EQ(v["avg_frame_rate"], f["condition"] == "natural" ? "25/1" : "50/1");
    EXPECT_EQ(std::stoi(v["nb_read_frames"].get<std::string>()), ExpectedFrames(f)) << file;
    EXPECT_EQ(f["frames"].get<int>(), ExpectedFrames(f)) << file;
    EXPECT_EQ(a["codec_name"], "aac");
    const auto boxes = TopLevelBoxes(file);
    const auto moov = std::find(boxes.begin(), boxes.end(), "moov");
    const auto mdat = std::find(boxes.begin(), boxes.end(), "mdat");
    ASSERT_NE(moov, boxes.end());
    ASSERT_NE(mdat, boxes.end());
    EXPECT_LT(moov - boxes.begin(), mdat - boxes.begin()) << "faststart: " << file;
  }
}

TEST_F(QuickSet, McGurkAudioIsAlignedOnTheRelease) {
  // The McGurk WAVs hold [aba]'s speech placed so that its release (the onset of its second
  // vowel, from its take's labels) falls on [aga]'s release in [aga]'s video, whose speech starts
  // after the 0.1 s lead-in (2205 samples): found by correlation in the WAV, to the sample. At
  // +6 dB the correlation's peak stands about 10 σ of the noise above its neighbours; at −6 dB
  // about 2.5 σ, so there within one sample.
  ASSERT_EQ(result_->exit_code, 0) << result_->err;
  const double rate = 22050;
  const double expected = 2205 + (Take("aga").release_s() - Take("aba").release_s()) * rate;
  std::set<std::string> wavs;
  const json manifest = Manifest();  // kept alive over the loop
  for (const auto& f : manifest["files"]) {
    if (!f["mcgurk"].get<bool>() || !wavs.insert(f["wav"].get<std::string>()).second) continue;
    int wav_rate = 0;
    const std::vector<double> wav = ReadPcm16(Set() / f["wav"].get<std::string>(), &wav_rate);
    const double start = static_cast<double>(FindSpeech(wav, Take("aba")));
    EXPECT_LE(std::abs(start - expected), f["snr_db"].get<double>() > 0 ? 0.5 : 1.5) << f["wav"];
    // The manifest says where it put it.
    EXPECT_NEAR(f["audio_shift_ms"].get<double>(), (start - 2205) / rate * 1e3,
                f["snr_db"].get<double>() > 0 ? 1e-9 : 1e3 / rate + 1e-9)
        << f["wav"];
  }
  EXPECT_EQ(wavs.size(), 2u);
}

TEST_F(QuickSet, SameInputsGiveTheSameFiles) {
  ASSERT_EQ(result_->exit_code, 0) << result_->err;
  testing::TempDir again;
  const auto r = testing::RunPlavis("stimuli build --quick --quiet --threads 1 --out '" +
                                    (again / "set").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream in(again / "set" / "manifest.json");
  const json b = json::parse(in);
  const json a = Manifest();
  ASSERT_EQ(a["files"].size(), b["files"].size());
  for (std::size_t i = 0; i < a["files"].size(); ++i)
    EXPECT_EQ(a["files"][i]["sha256"], b["files"][i]["sha256"]) << a["files"][i]["file"];
}

TEST(StimuliBuild, BadDesignIsRefusedAndNothingIsWritten) {
  testing::TempDir dir;
  testing::WriteText(dir / "d.json", R"({"snr_db": [-24, 75]})");
  auto r = testing::RunPlavis("stimuli build '" + (dir / "d.json").string() + "' --out '" +
                              (dir / "set").string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("d.json: 'snr_db': SNR 75"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("outside [-60, +60] dB"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "set"));

  testing::WriteText(dir / "d.json", R"({"consonants": ["b", "x"]})");
  r = testing::RunPlavis("stimuli build '" + (dir / "d.json").string() + "' --out '" +
                         (dir / "set").string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("unknown consonant 'x'"), std::string::npos) << r.err;

  r = testing::RunPlavis("stimuli build --quick --model '" + (dir / "no-model").string() +
                         "' --out '" + (dir / "set").string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("no-model"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "set"));

  // An error inside a worker thread (the natural video's options are checked when its
  // renderer is made) stops the build with the message, and leaves nothing.
  r = testing::RunPlavis("stimuli build --quick --quiet --supersample 9 --out '" +
                         (dir / "set").string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("supersample = 9"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("expected 1 to 4"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "set"));
  for (const auto& e : fs::directory_iterator(dir.path()))
    EXPECT_EQ(e.path().filename().string().find("set.partial"), std::string::npos) << e.path();

  r = testing::RunPlavis("stimuli build --quick --out /proc/plavis-set");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("/proc/plavis-set"), std::string::npos) << r.err;
}

TEST(StimuliBuild, AsynchronySweepAndWebm) {
  // McGurk at two asynchronies, audio only, in WebM: the audio placed 170 ms later than the
  // aligned position, i.e. round(0.170 × 22050) = 3749 samples = 170.0227 ms later.
  testing::TempDir dir;
  testing::WriteText(dir / "d.json", R"({"vowels": ["a"], "consonants": ["b"], "snr_db": [0],
    "conditions": ["nil"], "mcgurk_asynchrony_ms": [0, 170], "containers": ["webm"],
    "crossfade": false})");
  const auto r = testing::RunPlavis("stimuli build '" + (dir / "d.json").string() +
                                    "' --quiet --out '" + (dir / "set").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream in(dir / "set" / "manifest.json");
  const json m = json::parse(in);
  ASSERT_EQ(m["files"].size(), 3u);  // aba + McGurk at 0 and +170 ms
  ASSERT_EQ(m["files"][0]["file"], "nil/nil_aba_snr+00.webm");
  const CleanTake aba = RecordClean("aba", dir / "take");
  // Where each WAV holds [aba]'s speech (found by correlation; at 0 dB its peak stands about
  // 5 σ of the noise above its neighbours), and the SNR the Opus track delivers, measured with
  // ffmpeg from there.
  std::map<std::string, std::size_t> start;
  for (const auto& f : m["files"]) {
    EXPECT_EQ(f["container"], "webm");
    const json p = Probe(dir / "set" / f["file"].get<std::string>());
    for (const auto& st : p["streams"])
      EXPECT_EQ(st["codec_name"], st["codec_type"] == "video" ? "vp9" : "opus");
    int rate = 0;
    const std::vector<double> wav = ReadPcm16(dir / "set" / f["wav"].get<std::string>(), &rate);
    start[f["id"]] = FindSpeech(wav, aba);
    const FfmpegSnr by_ffmpeg =
        MeasureWithFfmpeg(dir / "set", f, aba.speech, start[f["id"]], dir.path());
    EXPECT_EQ(by_ffmpeg.lag, 0) << f["file"];
    EXPECT_NEAR(by_ffmpeg.snr_db, 0.0, kDecodedSnrVsLabelDb) << f["file"];
    EXPECT_NEAR(by_ffmpeg.snr_db, f["delivered_snr_db"].get<double>(), kDecodedSnrVsManifestDb)
        << f["file"];
  }
  ASSERT_EQ(start.size(), 3u);
  EXPECT_EQ(start["nil_aba_snr+00"], 2205u);  // the 0.1 s lead-in
  EXPECT_EQ(start["nil_mcgurk-Aaba-Vaga_async+170_snr+00"] -
                start["nil_mcgurk-Aaba-Vaga_async+000_snr+00"],
            3749u);
}

TEST(StimuliBuild, PointLightConditionFromTrajectoryFiles) {
  // Experiment II's conditions: point-light faces from trajectory files ("tex_lin"), here the
  // ground truth of a take of [aba] recorded by `speaker record` (on the same clock as the
  // speech: 0 = the audio's first sample).
  testing::TempDir dir;
  auto r = testing::RunPlavis("speaker record aba --quiet --out '" + (dir / "take").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  fs::create_directories(dir / "tracks");
  fs::copy_file(dir / "take" / "ground_truth.tsv", dir / "tracks" / "aba.tsv");
  testing::WriteText(dir / "d.json", R"({"vowels": ["a"], "consonants": ["b"], "snr_db": [-18],
    "conditions": [{"name": "tex_lin", "kind": "plf", "trajectories": "tracks/{token}.tsv"}],
    "mcgurk": [], "crossfade": false})");
  r = testing::RunPlavis("stimuli build '" + (dir / "d.json").string() + "' --quiet --out '" +
                         (dir / "set").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir / "set" / "tex_lin" / "tex_lin_aba_snr-18.mp4"));
  // The same with a trajectory that stops after 0.3 s: refused, naming the file.
  std::ifstream in(dir / "take" / "ground_truth.tsv");
  std::string text, line;
  for (int i = 0; i < 1 + 28 && std::getline(in, line); ++i) text += line + "\n";
  testing::WriteText(dir / "tracks" / "aba.tsv", text);
  r = testing::RunPlavis("stimuli build '" + (dir / "d.json").string() + "' --quiet --out '" +
                         (dir / "set2").string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("aba.tsv: the trajectory ends at"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "set2"));
}

TEST(SpeakerRecordAndRender, GroundTruthRendersAsAPointLightVideo) {
  testing::TempDir dir;
  auto r = testing::RunPlavis("speaker record aba --quiet --out '" + (dir / "take").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"speech.wav", "speech.TextGrid", "ground_truth.tsv", "natural.mp4"})
    EXPECT_TRUE(fs::exists(dir / "take" / f)) << f;
  // The TextGrid holds the phones a, b, a.
  std::ifstream tg(dir / "take" / "speech.TextGrid");
  const std::string text((std::istreambuf_iterator<char>(tg)), {});
  EXPECT_NE(text.find("text = \"b\""), std::string::npos);
  // One trajectory row per frame: header + frames.
  std::ifstream tsv(dir / "take" / "ground_truth.tsv");
  int lines = 0;
  std::string line, header;
  std::getline(tsv, header);
  EXPECT_EQ(header.rfind("time_s\tframe\tjaw1\tlips1", 0), 0u) << header;
  while (std::getline(tsv, line)) lines += !line.empty();
  r = testing::RunPlavis("render '" + (dir / "take" / "ground_truth.tsv").string() +
                         "' --style plf --quiet --audio '" +
                         (dir / "take" / "speech.wav").string() + "' --out '" +
                         (dir / "plf.mp4").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json p = Probe(dir / "plf.mp4");
  const json& v = p["streams"][0]["codec_type"] == "video" ? p["streams"][0] : p["streams"][1];
  EXPECT_EQ(std::stoi(v["nb_read_frames"].get<std::string>()), lines);

  // A frame of the point-light video: white points on black. About 250 flesh points of 2 × 2
  // px, most of them facing the camera: between 400 and 1600 bright pixels (H.264 smears a
  // point a little), and nothing else bright.
  Shell("ffmpeg -v error -y -i '" + (dir / "plf.mp4").string() +
        "' -vf 'select=eq(n\\,20)' -frames:v 1 -f rawvideo -pix_fmt gray '" +
        (dir / "f.gray").string() + "'");
  std::ifstream raw(dir / "f.gray", std::ios::binary);
  const std::string px((std::istreambuf_iterator<char>(raw)), {});
  ASSERT_EQ(px.size(), 384u * 576u);
  int bright = 0;
  for (unsigned char c : px) bright += c > 128;
  EXPECT_GT(bright, 400);
  EXPECT_LT(bright, 1600);
}

TEST(Render, BadTrajectoriesAreClearErrors) {
  testing::TempDir dir;
  auto r = testing::RunPlavis("speaker record ada --quiet --out '" + (dir / "take").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream in(dir / "take" / "ground_truth.tsv");
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  // A NaN in line 3, column jaw1.
  {
    std::string bad = lines[2];
    const auto t1 = bad.find('\t', bad.find('\t') + 1);
    const auto t2 = bad.find('\t', t1 + 1);
    bad = bad.substr(0, t1 + 1) + "nan" + bad.substr(t2);
    std::string text;
    for (std::size_t i = 0; i < lines.size(); ++i) text += (i == 2 ? bad : lines[i]) + "\n";
    testing::WriteText(dir / "nan.tsv", text);
    r = testing::RunPlavis("render '" + (dir / "nan.tsv").string() + "' --quiet --out '" +
                           (dir / "x.mp4").string() + "'");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("nan.tsv:3"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("jaw1"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "x.mp4"));
  }
  // Ten frames (0.2 s) under the whole audio (about 0.6 s).
  {
    std::string text;
    for (std::size_t i = 0; i < 11; ++i) text += lines[i] + "\n";
    testing::WriteText(dir / "short.tsv", text);
    r = testing::RunPlavis("render '" + (dir / "short.tsv").string() + "' --quiet --audio '" +
                           (dir / "take" / "speech.wav").string() + "' --out '" +
                           (dir / "x.mp4").string() + "'");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("shorter than its audio"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "x.mp4"));
  }
  r = testing::RunPlavis("render '" + (dir / "take" / "ground_truth.tsv").string() +
                         "' --style cartoon --out '" + (dir / "x.mp4").string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--style: expected plf, gouraud or textured"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace plavis
