#pragma once
// Decoding a stimulus file back, as a player would (edit lists and codec delay applied by the
// demuxer and decoder), to measure what a participant is shown: durations, frame rate and the
// audio-video offset. The stimulus builder writes this report to the manifest for every file.

#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "core/image.h"
#include "stimuli/av/stimulus_writer.h"

namespace plavis::stimuli {

/// What DecodeBack measured.
struct DecodeReport {
  std::string video_codec;   ///< libavcodec's name, "h264" or "vp9"
  std::string audio_codec;   ///< "aac", "opus"; empty without an audio stream
  std::string pixel_format;  ///< "yuv420p"
  int width = 0, height = 0;
  int video_frames = 0;              ///< decoded frames
  double fps = 0;                    ///< the stream's average frame rate from the container
  bool constant_frame_rate = false;  ///< every decoded frame lasts the same number of ticks
  double video_start_s = 0;          ///< pts of the first decoded frame
  /// Last frame's pts + its duration - video_start_s.
  double video_duration_s = 0;
  double audio_start_s = 0;     ///< pts of the first decoded audio sample (after priming skip)
  double audio_duration_s = 0;  ///< decoded samples / their rate; 0 without audio
  int audio_sample_rate = 0;    ///< the decoder's output rate
  /// When the reference audio's first sample is heard relative to the first video frame, in
  /// seconds: audio_start_s + lag / reference rate - video_start_s, the lag (whole samples at
  /// the reference's rate) maximising the cross-correlation of the decoded audio (mixed to mono,
  /// resampled to the reference's rate) with the reference. NaN without a reference or audio.
  double av_offset_s = std::numeric_limits<double>::quiet_NaN();
  /// The correlation at that lag normalised by both signals' energies (1 = identical shape);
  /// NaN when av_offset_s is.
  double av_offset_correlation = std::numeric_limits<double>::quiet_NaN();
  /// The decoded frames as RGB (BT.601 limited range to full range), if asked for.
  std::vector<core::Image> frames;
  /// The decoded audio mixed to mono at audio_sample_rate, every decoded sample from the first
  /// (at audio_start_s), if asked for (DecodeOptions::keep_audio).
  std::vector<float> audio;
};

/// What DecodeBack keeps and decodes.
struct DecodeOptions {
  bool keep_frames = false;  ///< DecodeReport::frames; needs decode_video
  /// false: the video packets are demuxed but not decoded — frame count, timestamps and
  /// durations then come from the packets (as the demuxer presents them, edit lists applied),
  /// the audio is still decoded whole. The stimulus builder uses it for the files that share an
  /// already decoded video stream.
  bool decode_video = true;
  bool keep_audio = false;  ///< DecodeReport::audio
};

/// Decodes the whole of `path` (video and first audio stream). `reference` (may be null) is the
/// audio signal that was muxed; its start_s is ignored (it is what av_offset_s measures).
/// Throws core::InputError naming the path when it cannot be opened or has no video stream;
/// core::Error naming the path when decoding fails.
DecodeReport DecodeBack(const std::filesystem::path& path, const AudioInput* reference,
                        const DecodeOptions& options);
/// The same with DecodeOptions{keep_frames, decode_video}.
DecodeReport DecodeBack(const std::filesystem::path& path, const AudioInput* reference,
                        bool keep_frames = false, bool decode_video = true);

/// The SHA-256 of a file's bytes as 64 lowercase hex digits (libavutil's av_sha), for the
/// manifest's content hashes. Throws core::InputError naming the file when it cannot be read.
std::string Sha256Hex(const std::filesystem::path& path);

}  // namespace plavis::stimuli
