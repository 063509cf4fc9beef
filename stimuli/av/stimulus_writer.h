#pragma once
// Muxing an encoded video with an audio track (encoded here: AAC for MP4, Opus for WebM) into one
// browser-playable stimulus file, written atomically.

#include <cstddef>
#include <filesystem>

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

/// Audio encoder settings.
struct AudioOptions {
  int aac_bitrate = 128000;  ///< bit/s, MP4 (FFmpeg's native AAC-LC encoder)
  int opus_bitrate = 96000;  ///< bit/s, WebM (libopus)
  /// Output rate in Hz (resampled with libswresample). Opus runs at 48 kHz only in WebM players,
  /// so WebM requires 48000; AAC accepts the MPEG-4 rates 8000 ... 96000.
  int sample_rate = 48000;

  /// Throws core::InputError naming the field when a value does not suit `container`.
  void Check(Container container) const;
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

}  // namespace plavis::stimuli
