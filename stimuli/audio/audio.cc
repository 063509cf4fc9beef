#include "stimuli/audio/audio.h"

#include <sndfile.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <string>

#include "core/atomic_output.h"
#include "core/error.h"

namespace plavis::stimuli {
namespace {

struct SndfileCloser {
  void operator()(SNDFILE* file) const { sf_close(file); }
};
using SndfilePtr = std::unique_ptr<SNDFILE, SndfileCloser>;

// libsndfile's error text for a file (or for the last failed sf_open when `file` is null).
std::string SfError(SNDFILE* file) { return sf_strerror(file); }

int Bits(SampleFormat format) { return format == SampleFormat::kPcm16 ? 16 : 24; }

// A growable in-memory file for sf_open_virtual: WriteWav encodes into it and then writes the
// bytes atomically.
struct MemoryFile {
  std::string bytes;
  sf_count_t position = 0;
};

sf_count_t MemLength(void* user) { return static_cast<MemoryFile*>(user)->bytes.size(); }
sf_count_t MemSeek(sf_count_t offset, int whence, void* user) {
  auto* file = static_cast<MemoryFile*>(user);
  const sf_count_t base = whence == SEEK_SET   ? 0
                          : whence == SEEK_CUR ? file->position
                                               : static_cast<sf_count_t>(file->bytes.size());
  file->position = std::max<sf_count_t>(0, base + offset);
  return file->position;
}
sf_count_t MemRead(void* data, sf_count_t count, void* user) {
  auto* file = static_cast<MemoryFile*>(user);
  const sf_count_t size = file->bytes.size();
  const sf_count_t n = std::clamp<sf_count_t>(size - file->position, 0, count);
  std::memcpy(data, file->bytes.data() + file->position, n);
  file->position += n;
  return n;
}
sf_count_t MemWrite(const void* data, sf_count_t count, void* user) {
  auto* file = static_cast<MemoryFile*>(user);
  const std::size_t end = file->position + count;
  if (end > file->bytes.size()) file->bytes.resize(end);
  std::memcpy(file->bytes.data() + file->position, data, count);
  file->position = end;
  return count;
}
sf_count_t MemTell(void* user) { return static_cast<MemoryFile*>(user)->position; }

}  // namespace

float QuantiseSample(float x, SampleFormat format) {
  if (format == SampleFormat::kFloat32) return x;
  const double scale = std::ldexp(1.0, Bits(format) - 1);
  return static_cast<float>(std::nearbyint(double(x) * scale) / scale);
}

bool WouldClip(float x, SampleFormat format) {
  if (!std::isfinite(x)) return true;
  if (format == SampleFormat::kFloat32) return std::abs(x) > 1.0f;
  const double scale = std::ldexp(1.0, Bits(format) - 1);
  const double q = std::nearbyint(double(x) * scale);
  return q > scale - 1 || q < -scale;
}

std::vector<float> Quantise(const std::vector<float>& samples, SampleFormat format) {
  std::vector<float> out(samples.size());
  std::transform(samples.begin(), samples.end(), out.begin(),
                 [format](float x) { return QuantiseSample(x, format); });
  return out;
}

double MeanPower(const std::vector<float>& samples, std::int64_t begin, std::int64_t end) {
  if (end <= begin) return 0;
  double sum = 0;
  for (std::int64_t i = begin; i < end; ++i) sum += double(samples[i]) * samples[i];
  return sum / double(end - begin);
}

double ToDbfs(double value) { return 20 * std::log10(value); }

Audio ReadWav(const std::filesystem::path& path) {
  const std::string name = path.string();
  SF_INFO info{};
  SndfilePtr file(sf_open(name.c_str(), SFM_READ, &info));
  if (!file) {
    throw core::InputError(name + ": cannot read as audio (" + SfError(nullptr) + ")");
  }
  if (info.channels != 1) {
    throw core::InputError(name + ": has " + std::to_string(info.channels) +
                           " channels; plavis reads mono audio only (mix it down to one channel "
                           "first, choosing the mix)");
  }
  if (info.frames <= 0) throw core::InputError(name + ": contains no samples");
  Audio audio;
  audio.sample_rate = info.samplerate;
  audio.samples.resize(info.frames);
  sf_command(file.get(), SFC_SET_NORM_FLOAT, nullptr, SF_TRUE);
  const sf_count_t read = sf_readf_float(file.get(), audio.samples.data(), info.frames);
  if (read != info.frames) {
    throw core::InputError(name + ": read " + std::to_string(read) + " of " +
                           std::to_string(info.frames) + " samples (" + SfError(file.get()) + ")");
  }
  return audio;
}

void WriteWav(const std::filesystem::path& path, const Audio& audio, SampleFormat format) {
  const std::string name = path.string();
  if (audio.sample_rate <= 0) {
    throw core::InputError(name + ": sample rate " + std::to_string(audio.sample_rate) +
                           " Hz, expected a positive rate");
  }
  for (std::size_t i = 0; i < audio.samples.size(); ++i) {
    if (WouldClip(audio.samples[i], format)) {
      throw core::InputError(name + ": sample " + std::to_string(i) + " = " +
                             std::to_string(audio.samples[i]) +
                             " would clip (full scale is ±1); lower the level");
    }
  }
  SF_INFO info{};
  info.samplerate = audio.sample_rate;
  info.channels = 1;
  info.format = SF_FORMAT_WAV | (format == SampleFormat::kPcm16   ? SF_FORMAT_PCM_16
                                 : format == SampleFormat::kPcm24 ? SF_FORMAT_PCM_24
                                                                  : SF_FORMAT_FLOAT);
  MemoryFile memory;
  SF_VIRTUAL_IO io{MemLength, MemSeek, MemRead, MemWrite, MemTell};
  {
    SndfilePtr file(sf_open_virtual(&io, SFM_WRITE, &info, &memory));
    if (!file) throw core::InputError(name + ": cannot encode WAV (" + SfError(nullptr) + ")");
    const sf_count_t n = audio.samples.size();
    sf_count_t written = 0;
    if (format == SampleFormat::kFloat32) {
      written = sf_writef_float(file.get(), audio.samples.data(), n);
    } else {
      // Integers are written as 32-bit values (libsndfile's int is full scale at 2^31), so the
      // rounding is ours (QuantiseSample) and not the library's float scaling.
      const int shift = 32 - Bits(format);
      const double scale = std::ldexp(1.0, Bits(format) - 1);
      std::vector<int> ints(n);
      for (sf_count_t i = 0; i < n; ++i) {
        const auto q = static_cast<std::int64_t>(std::nearbyint(double(audio.samples[i]) * scale));
        ints[i] = static_cast<int>(static_cast<std::uint32_t>(q) << shift);
      }
      written = sf_writef_int(file.get(), ints.data(), n);
    }
    if (written != n) {
      throw core::InputError(name + ": cannot encode WAV (" + SfError(file.get()) + ")");
    }
  }
  core::WriteFileAtomically(path, memory.bytes);
}

}  // namespace plavis::stimuli
