#include "stimuli/audio/audio.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <string>

#include "core/error.h"
#include "tests/test_util.h"

namespace plavis::stimuli {
namespace {

void Put16(std::string& out, std::uint16_t v) {
  out.push_back(char(v & 0xFF));
  out.push_back(char(v >> 8));
}
void Put32(std::string& out, std::uint32_t v) {
  Put16(out, v & 0xFFFF);
  Put16(out, v >> 16);
}

// A canonical 44-byte WAV header + 16-bit samples, built by hand from the RIFF definition.
std::string HandWav(int channels, int rate, const std::vector<std::int16_t>& samples) {
  std::string out = "RIFF";
  Put32(out, 36 + 2 * samples.size());
  out += "WAVEfmt ";
  Put32(out, 16);
  Put16(out, 1);  // PCM
  Put16(out, channels);
  Put32(out, rate);
  Put32(out, rate * channels * 2);
  Put16(out, channels * 2);
  Put16(out, 16);
  out += "data";
  Put32(out, 2 * samples.size());
  for (std::int16_t s : samples) Put16(out, static_cast<std::uint16_t>(s));
  return out;
}

TEST(Wav, ReadsAHandMadeFile) {
  testing::TempDir dir;
  testing::WriteText(dir / "hand.wav", HandWav(1, 8000, {0, 16384, -32768, 32767, -1}));
  const Audio audio = ReadWav(dir / "hand.wav");
  EXPECT_EQ(audio.sample_rate, 8000);
  ASSERT_EQ(audio.samples.size(), 5u);
  EXPECT_EQ(audio.samples[0], 0.0f);
  EXPECT_EQ(audio.samples[1], 0.5f);
  EXPECT_EQ(audio.samples[2], -1.0f);
  EXPECT_EQ(audio.samples[3], 32767.0f / 32768.0f);
  EXPECT_EQ(audio.samples[4], -1.0f / 32768.0f);
  EXPECT_DOUBLE_EQ(audio.duration_s(), 5.0 / 8000);
}

TEST(Wav, RefusesStereoAndGarbage) {
  testing::TempDir dir;
  testing::WriteText(dir / "stereo.wav", HandWav(2, 8000, {1, 2, 3, 4}));
  try {
    ReadWav(dir / "stereo.wav");
    FAIL() << "no error";
  } catch (const core::InputError& error) {
    EXPECT_NE(std::string(error.what()).find("stereo.wav: has 2 channels"), std::string::npos);
  }
  testing::WriteText(dir / "text.wav", "not a sound file");
  EXPECT_THROW(ReadWav(dir / "text.wav"), core::InputError);
}

TEST(Wav, WritesPcm16ExactlyAsQuantised) {
  testing::TempDir dir;
  const Audio audio{16000, {0.0f, 1.0f / 3.0f, -0.25f, -1.0f, 0.99995f}};
  WriteWav(dir / "a.wav", audio);
  // A plain 16-bit WAV is the 44-byte header and 2 bytes per sample.
  EXPECT_EQ(std::filesystem::file_size(dir / "a.wav"), 44u + 2 * 5);
  const Audio back = ReadWav(dir / "a.wav");
  EXPECT_EQ(back.sample_rate, 16000);
  ASSERT_EQ(back.samples.size(), 5u);
  // round(32768/3) = 10923; round(0.99995 * 32768) = 32766.
  EXPECT_EQ(back.samples[1], 10923.0f / 32768.0f);
  EXPECT_EQ(back.samples[2], -0.25f);
  EXPECT_EQ(back.samples[3], -1.0f);
  EXPECT_EQ(back.samples[4], 32766.0f / 32768.0f);
  EXPECT_EQ(back.samples, Quantise(audio.samples, SampleFormat::kPcm16));
}

TEST(Wav, WritesPcm24AndFloat) {
  testing::TempDir dir;
  const Audio audio{22050, {1.0f / 3.0f, -0.7f, 1e-7f}};
  WriteWav(dir / "b.wav", audio, SampleFormat::kPcm24);
  // 9 data bytes + the RIFF pad byte that keeps chunks at even sizes.
  EXPECT_EQ(std::filesystem::file_size(dir / "b.wav"), 44u + 3 * 3 + 1);
  const Audio back = ReadWav(dir / "b.wav");
  // round(2^23 / 3) = 2796203.
  EXPECT_EQ(back.samples[0], 2796203.0f / 8388608.0f);
  EXPECT_EQ(back.samples, Quantise(audio.samples, SampleFormat::kPcm24));
  WriteWav(dir / "c.wav", audio, SampleFormat::kFloat32);
  EXPECT_EQ(ReadWav(dir / "c.wav").samples, audio.samples);
}

TEST(Wav, RefusesToClip) {
  testing::TempDir dir;
  // +1.0 is 32768 in 16 bits, one step above the largest positive value 32767.
  EXPECT_TRUE(WouldClip(1.0f, SampleFormat::kPcm16));
  EXPECT_FALSE(WouldClip(-1.0f, SampleFormat::kPcm16));
  EXPECT_FALSE(WouldClip(32767.4f / 32768, SampleFormat::kPcm16));
  EXPECT_TRUE(WouldClip(32767.6f / 32768, SampleFormat::kPcm16));
  EXPECT_FALSE(WouldClip(1.0f, SampleFormat::kFloat32));
  EXPECT_TRUE(WouldClip(1.0001f, SampleFormat::kFloat32));
  try {
    WriteWav(dir / "clip.wav", Audio{8000, {0.0f, 1.0f}});
    FAIL() << "no error";
  } catch (const core::InputError& error) {
    EXPECT_NE(std::string(error.what()).find("clip.wav: sample 1 = 1.000000 would clip"),
              std::string::npos);
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "clip.wav"));
}

TEST(Wav, MeanPowerAndDbfs) {
  EXPECT_DOUBLE_EQ(MeanPower({1.0f, -1.0f, 0.5f, 0.5f}, 0, 4), (1 + 1 + 0.25 + 0.25) / 4);
  EXPECT_DOUBLE_EQ(MeanPower({1.0f, -1.0f, 0.5f, 0.5f}, 2, 4), 0.25);
  EXPECT_EQ(MeanPower({1.0f}, 1, 1), 0.0);
  EXPECT_DOUBLE_EQ(ToDbfs(0.1), -20);
}

}  // namespace
}  // namespace plavis::stimuli
