#pragma once
// Muxing an encoded video with an audio track (encoded here: AAC for MP4, Opus for WebM) into one
// browser-playable stimulus file, written atomically.

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "stimuli/av/video_encoder.h"

namespace plavis::stimuli {

/// A mono audio signal to put under a video.
struct AudioInput {
  const float* samples = nullptr;  ///< `count` samples in [-1, 1]
  std::size_t count = 0;
  int sample_rate = 0;  ///< Hz, e.g. 22050 (espeak-ng) or 48000
  /// When the audio's first sample is heard, relative to the first video frame, in seconds
  /// (0 = together; McGurk and asynchrony sweeps move it). Positive: that much silence is put
  /// before the audio. Negative: the first -start_s seconds of the audio are dropped. Rounded
  /// to the nearest sample at the output rate; |start_s| may not exceed the video's duration.
  double start_s = 0;
};

/// The resampler from the input rate to AudioOptions::sample_rate (both through libswresample).
enum class Resampler {
  /// libswresample's own windowed sinc (Kaiser β 9) of `swr_filter_size` taps per phase.
  kSwr,
  /// libsoxr (Debian's libswresample is linked with it): passband flat to `soxr_cutoff` of the
  /// lower Nyquist frequency.
  kSoxr,
};

/// Audio encoder settings.
struct AudioOptions {
  /// bit/s, MP4 (FFmpeg's native AAC-LC encoder). At 128 kbit/s its quantisation takes
  /// 0.07-0.2 dB off the power of white noise; at 256 kbit/s with the "fast" coder, 0.01-0.03 dB
  /// (docs/STIMULI-AV.md, measured).
  int aac_bitrate = 256000;
  /// The AAC encoder's quantisation search (its option `aac_coder`): "fast" (a constant
  /// quantiser) or "twoloop" (FFmpeg's default, which spends fewer bits on quiet noise than it
  /// is allowed and so loses 0.09 dB of white noise at −46 dBFS even at 256 kbit/s).
  std::string aac_coder = "fast";
  int opus_bitrate = 96000;  ///< bit/s, WebM (libopus)
  /// Output rate in Hz. Opus runs at 48 kHz only in WebM players, so WebM requires 48000; AAC
  /// accepts the MPEG-4 rates 8000 ... 96000.
  int sample_rate = 48000;
  /// kSoxr by default: white noise at 22 050 Hz keeps its power within 0.015 dB at 48 kHz for
  /// no more time than libswresample's default filter (docs/STIMULI-AV.md, measured).
  Resampler resampler = Resampler::kSoxr;
  /// kSwr: filter length, 8 ... 1024. 32 (libswresample's default) takes 0.15 dB off white
  /// noise at 22 050 Hz (its passband ends below 11 kHz); 256, 0.017 dB.
  int swr_filter_size = 32;
  /// kSoxr: end of the flat passband as a fraction of the lower of the two Nyquist frequencies,
  /// 0.8 ... 0.995 (libsoxr's limits).
  double soxr_cutoff = 0.995;
  /// kSoxr: precision in bits, 15 ... 33 (libsoxr's default 20).
  int soxr_precision = 20;

  /// Throws core::InputError naming the field when a value does not suit `container`.
  void Check(Container container) const;
};

/// What WriteStimulus takes from the video to place and pad an audio track: the container and
/// the video's length.
struct TrackTiming {
  Container container = Container::kMp4;
  Rational fps;
  int frames = 0;
  double duration_s() const { return fps.num > 0 ? frames / fps.ToDouble() : 0; }
  static TrackTiming Of(const EncodedVideo& video) {
    return {video.container(), video.fps(), video.frame_count()};
  }
};

/// Writes `video` (and `audio`, unless null) to `path` as an MP4 (faststart: moov before mdat)
/// or a WebM according to video.container().
///
/// Timing: the video keeps its exact constant frame rate (MP4 track timescale a multiple of the
/// frame rate; WebM timestamps in ms, as Matroska stores them). The audio encoder's priming
/// samples are compensated so that the first sample of the audio is heard with the first frame
/// (+ start_s): AAC's 1024 priming samples by an MP4 edit list (the first audio packet has
/// pts = -1024), Opus's pre-skip by the WebM CodecDelay. The audio is then padded with silence
/// to the video's duration (MP4: to the nearest multiple of the 1024-sample AAC frame, since
/// the decoder outputs whole frames) so that both durations agree within one video frame.
///
/// The file is written as "<path>.tmp-<pid>" in the same folder and renamed into place when
/// complete; on any failure the temporary file is removed and `path` is left as it was.
/// Throws core::InputError naming the path when the folder cannot be written, when the audio is
/// invalid or ends more than one video frame after the video; core::Error naming the path when
/// a library call fails.
void WriteStimulus(const std::filesystem::path& path, const EncodedVideo& video,
                   const AudioInput* audio, const AudioOptions& options = {});

/// The audio a player decodes from the file that WriteStimulus(path, video, &audio, options)
/// writes, when `timing` is TrackTiming::Of(video): mono at options.sample_rate, sample 0 heard
/// with the first video frame. The same resampling, shift, padding and encoder, then the
/// packets decoded in memory by libavcodec's decoder, the samples before time 0 (AAC's 1024
/// priming samples, Opus's pre-skip) dropped by their timestamps as the MP4 edit list and the
/// WebM CodecDelay make a player drop them. Ends with the decoder's last whole frame. Used to
/// send one component of a mixture (the clean speech) through the path the mixture takes, so
/// that the delivered SNR can be measured (stimuli/audio/delivered_snr.h). Throws as
/// WriteStimulus does.
std::vector<float> DeliveredAudio(const TrackTiming& timing, const AudioInput& audio,
                                  const AudioOptions& options = {});

}  // namespace plavis::stimuli
