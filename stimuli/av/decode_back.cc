#include "stimuli/av/decode_back.h"

extern "C" {
#include <libavutil/mem.h>
#include <libavutil/pixdesc.h>
#include <libavutil/sha.h>
#include <libavutil/tx.h>
}

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>
#include <optional>

#include "core/error.h"
#include "stimuli/av/libav.h"

namespace plavis::stimuli {
namespace fs = std::filesystem;

namespace {

struct TxDeleter {
  void operator()(AVTXContext* p) const { av_tx_uninit(&p); }
};
using TxPtr = std::unique_ptr<AVTXContext, TxDeleter>;
struct AvFreeDeleter {
  void operator()(void* p) const { av_free(p); }
};

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

libav::CodecContextPtr OpenDecoder(const std::string& context, const AVStream& stream) {
  const AVCodec* decoder = avcodec_find_decoder(stream.codecpar->codec_id);
  if (decoder == nullptr) {
    throw core::InputError(context + ": no decoder for stream " + std::to_string(stream.index) +
                           " (" + avcodec_get_name(stream.codecpar->codec_id) + ")");
  }
  libav::CodecContextPtr codec(libav::CheckAlloc(avcodec_alloc_context3(decoder), "a decoder"));
  libav::Check(avcodec_parameters_to_context(codec.get(), stream.codecpar), context,
               "reading the decoder parameters");
  codec->thread_count = 1;  // the same frames on every run
  codec->pkt_timebase = stream.time_base;
  libav::Check(avcodec_open2(codec.get(), decoder, nullptr), context,
               std::string("opening the ") + decoder->name + " decoder");
  return codec;
}

// Sends one packet (null: flush) and hands every decoded frame to `on_frame`.
template <typename OnFrame>
void Decode(const std::string& context, AVCodecContext* codec, const AVPacket* packet,
            AVFrame* frame, OnFrame&& on_frame) {
  libav::Check(avcodec_send_packet(codec, packet), context, "sending a packet to the decoder");
  for (;;) {
    const int ret = avcodec_receive_frame(codec, frame);
    if (ret == AVERROR(EAGAIN) || ret == AVERROR_EOF) return;
    libav::Check(ret, context, "decoding");
    on_frame(*frame);
    av_frame_unref(frame);
  }
}

// Lag (in samples of `reference`) maximising sum_n decoded[n + lag] * reference[n], over every
// lag where the signals overlap, by FFT (libavutil's av_tx): c = IFFT(FFT(d) conj(FFT(r))).
struct Lag {
  long long lag = 0;
  double normalised = kNaN;
};
Lag CrossCorrelationPeak(const std::string& context, const std::vector<float>& decoded,
                         const std::vector<float>& reference) {
  const std::size_t total = decoded.size() + reference.size();
  int n = 1;
  while (static_cast<std::size_t>(n) < total) n <<= 1;
  // Single precision: libavutil has SIMD code for float transforms only, and the peak of a
  // correlation of audio signals is far above float rounding (relative 1e-6).
  const float scale = 1.0f;
  AVTXContext* raw = nullptr;
  av_tx_fn forward_fn = nullptr, inverse_fn = nullptr;
  libav::Check(av_tx_init(&raw, &forward_fn, AV_TX_FLOAT_FFT, 0, n, &scale, 0), context,
               "setting up the FFT");
  TxPtr forward(raw);
  libav::Check(av_tx_init(&raw, &inverse_fn, AV_TX_FLOAT_FFT, 1, n, &scale, 0), context,
               "setting up the inverse FFT");
  TxPtr inverse(raw);
  // The SIMD transforms need libavutil's aligned allocations (av_calloc), not std::vector's.
  using Buffer = std::unique_ptr<AVComplexFloat[], AvFreeDeleter>;
  const auto allocate = [&] {
    Buffer buffer(static_cast<AVComplexFloat*>(av_calloc(n, sizeof(AVComplexFloat))));
    if (!buffer) throw core::Error(context + ": cannot allocate the correlation buffers");
    return buffer;
  };
  Buffer d = allocate(), r = allocate(), d_hat = allocate(), r_hat = allocate();
  Buffer product = allocate(), c = allocate();
  double energy_d = 0, energy_r = 0;
  for (std::size_t i = 0; i < decoded.size(); ++i) {
    d[i].re = decoded[i];
    energy_d += static_cast<double>(decoded[i]) * decoded[i];
  }
  for (std::size_t i = 0; i < reference.size(); ++i) {
    r[i].re = reference[i];
    energy_r += static_cast<double>(reference[i]) * reference[i];
  }
  constexpr auto kStride = static_cast<ptrdiff_t>(sizeof(AVComplexFloat));
  forward_fn(forward.get(), d_hat.get(), d.get(), kStride);
  forward_fn(forward.get(), r_hat.get(), r.get(), kStride);
  for (int k = 0; k < n; ++k) {
    // d_hat * conj(r_hat)
    product[k].re = d_hat[k].re * r_hat[k].re + d_hat[k].im * r_hat[k].im;
    product[k].im = d_hat[k].im * r_hat[k].re - d_hat[k].re * r_hat[k].im;
  }
  inverse_fn(inverse.get(), c.get(), product.get(), kStride);
  Lag best;
  double best_value = -std::numeric_limits<double>::infinity();
  const long long lowest = -static_cast<long long>(reference.size()) + 1;
  const long long highest = static_cast<long long>(decoded.size()) - 1;
  for (long long lag = lowest; lag <= highest; ++lag) {
    const double value = c[static_cast<std::size_t>(lag >= 0 ? lag : n + lag)].re;
    if (value > best_value) {
      best_value = value;
      best.lag = lag;
    }
  }
  // The unscaled inverse transform multiplies by n.
  const double denominator = std::sqrt(energy_d * energy_r) * n;
  best.normalised = denominator > 0 ? best_value / denominator : kNaN;
  return best;
}

// Appends a decoded float frame (packed or planar, any channel count) mixed to mono: the mean
// of its channels.
void AppendMono(const std::string& context, const AVFrame& frame, std::vector<float>& out) {
  const auto format = static_cast<AVSampleFormat>(frame.format);
  const int channels = frame.ch_layout.nb_channels;
  if ((format != AV_SAMPLE_FMT_FLT && format != AV_SAMPLE_FMT_FLTP) || channels < 1) {
    const char* name = av_get_sample_fmt_name(format);
    throw core::Error(context + ": decoded audio in " + (name != nullptr ? name : "?") +
                      ", expected float samples");
  }
  const bool planar = format == AV_SAMPLE_FMT_FLTP;
  for (int i = 0; i < frame.nb_samples; ++i) {
    double sum = 0;
    for (int c = 0; c < channels; ++c) {
      sum += planar ? reinterpret_cast<const float*>(frame.extended_data[c])[i]
                    : reinterpret_cast<const float*>(frame.extended_data[0])[i * channels + c];
    }
    out.push_back(static_cast<float>(sum / channels));
  }
}

}  // namespace

DecodeReport DecodeBack(const fs::path& path, const AudioInput* reference, bool keep_frames,
                        bool decode_video) {
  DecodeOptions options;
  options.keep_frames = keep_frames;
  options.decode_video = decode_video;
  return DecodeBack(path, reference, options);
}

namespace {

/// The timing of the video's frames in presentation order: first and last pts, the step
/// between them and whether it stays the same.
struct FrameTiming {
  std::int64_t first_pts = 0, previous_pts = 0, step = 0, last_duration = 0;
  bool constant = true;
  /// Frame `index` (0 for the first) at `pts`, lasting `duration` ticks.
  void Add(std::int64_t index, std::int64_t pts, std::int64_t duration) {
    if (index == 0) {
      first_pts = pts;
    } else {
      const std::int64_t delta = pts - previous_pts;
      if (index == 1) step = delta;
      if (delta != step || delta <= 0) constant = false;
    }
    previous_pts = pts;
    last_duration = duration;
  }
};

std::string PixelFormatName(int format) {
  const char* name = av_get_pix_fmt_name(static_cast<AVPixelFormat>(format));
  return name != nullptr ? name : "unknown";
}

/// Decoded video frames to RGB images (BT.601, full range).
class RgbConverter {
 public:
  explicit RgbConverter(const std::string& context) : context_(context) {}

  core::Image Convert(const AVFrame& frame) {
    if (!to_rgb_) {
      to_rgb_.reset(sws_getContext(
          frame.width, frame.height, static_cast<AVPixelFormat>(frame.format), frame.width,
          frame.height, AV_PIX_FMT_RGB24, SWS_BICUBIC | SWS_ACCURATE_RND | SWS_FULL_CHR_H_INT,
          nullptr, nullptr, nullptr));
      if (!to_rgb_) throw core::Error(context_ + ": cannot convert the frames to RGB");
      const int* bt601 = sws_getCoefficients(SWS_CS_ITU601);
      sws_setColorspaceDetails(to_rgb_.get(), bt601, /*srcRange=*/0, bt601, /*dstRange=*/1, 0,
                               1 << 16, 1 << 16);
    }
    // Converted into a padded frame (libswscale's SIMD code may touch bytes past a row's
    // end), then copied row by row.
    if (!rgb_ || rgb_->width != frame.width || rgb_->height != frame.height) {
      rgb_.reset(libav::CheckAlloc(av_frame_alloc(), "an RGB frame"));
      rgb_->format = AV_PIX_FMT_RGB24;
      rgb_->width = frame.width;
      rgb_->height = frame.height;
      libav::Check(av_frame_get_buffer(rgb_.get(), 64), context_, "allocating an RGB frame");
    }
    sws_scale(to_rgb_.get(), frame.data, frame.linesize, 0, frame.height, rgb_->data,
              rgb_->linesize);
    core::Image image(frame.width, frame.height);
    for (int y = 0; y < frame.height; ++y) {
      std::memcpy(image.pixels.data() + static_cast<std::size_t>(y) * frame.width,
                  rgb_->data[0] + static_cast<std::ptrdiff_t>(y) * rgb_->linesize[0],
                  3 * static_cast<std::size_t>(frame.width));
    }
    return image;
  }

 private:
  std::string context_;
  libav::SwsPtr to_rgb_;
  libav::FramePtr rgb_;
};

/// Decoded audio frames resampled to mono float at the reference's rate.
class MonoResampler {
 public:
  MonoResampler(const std::string& context, int rate) : context_(context), rate_(rate) {}

  void Add(const AVFrame& frame) {
    if (!to_mono_) Open(frame);
    const int capacity = swr_get_out_samples(to_mono_.get(), frame.nb_samples) + 64;
    const std::size_t old_size = samples_.size();
    samples_.resize(old_size + capacity);
    std::uint8_t* out[1] = {reinterpret_cast<std::uint8_t*>(samples_.data() + old_size)};
    const int produced = libav::Check(
        swr_convert(to_mono_.get(), out, capacity,
                    const_cast<const std::uint8_t**>(frame.extended_data), frame.nb_samples),
        context_, "resampling");
    samples_.resize(old_size + produced);
  }

  /// The samples still in the resampler.
  void Flush() {
    if (!to_mono_) return;
    const int capacity = 4096;
    const std::size_t old_size = samples_.size();
    samples_.resize(old_size + capacity);
    std::uint8_t* out[1] = {reinterpret_cast<std::uint8_t*>(samples_.data() + old_size)};
    const int produced = libav::Check(swr_convert(to_mono_.get(), out, capacity, nullptr, 0),
                                      context_, "flushing the resampler");
    samples_.resize(old_size + produced);
  }

  const std::vector<float>& samples() const { return samples_; }

 private:
  void Open(const AVFrame& frame) {
    SwrContext* swr = nullptr;
    AVChannelLayout mono = AV_CHANNEL_LAYOUT_MONO;  // FFmpeg 5.1 takes non-const layouts
    AVChannelLayout in_layout{};
    libav::Check(av_channel_layout_copy(&in_layout, &frame.ch_layout), context_,
                 "reading the channel layout");
    const int ret = swr_alloc_set_opts2(&swr, &mono, AV_SAMPLE_FMT_FLT, rate_, &in_layout,
                                        static_cast<AVSampleFormat>(frame.format),
                                        frame.sample_rate, 0, nullptr);
    av_channel_layout_uninit(&in_layout);
    libav::Check(ret, context_, "setting up the resampler");
    to_mono_.reset(swr);
    libav::Check(swr_init(to_mono_.get()), context_, "opening the resampler");
  }

  std::string context_;
  int rate_;
  libav::SwrPtr to_mono_;
  std::vector<float> samples_;  // at the reference's rate
};

libav::InputContextPtr OpenInput(const fs::path& path, const std::string& context) {
  AVFormatContext* raw = nullptr;
  int ret = avformat_open_input(&raw, path.c_str(), nullptr, nullptr);
  if (ret < 0) {
    throw core::InputError(context + ": cannot open as a media file (" + libav::ErrorString(ret) +
                           ")");
  }
  libav::InputContextPtr input(raw);
  ret = avformat_find_stream_info(input.get(), nullptr);
  if (ret < 0) {
    throw core::InputError(context + ": cannot read the streams (" + libav::ErrorString(ret) + ")");
  }
  return input;
}

/// Without decoding the video: its packets in presentation order stand for the frames they
/// decode to.
void TimeVideoPackets(std::vector<std::pair<std::int64_t, std::int64_t>> packets,
                      const AVStream& video_stream, FrameTiming& timing, DecodeReport& report) {
  std::sort(packets.begin(), packets.end());
  for (std::size_t i = 0; i < packets.size(); ++i) {
    const auto [pts, duration] = packets[i];
    if (i == 0) {
      report.width = video_stream.codecpar->width;
      report.height = video_stream.codecpar->height;
      report.pixel_format = PixelFormatName(video_stream.codecpar->format);
    }
    timing.Add(static_cast<std::int64_t>(i), pts, duration);
    ++report.video_frames;
  }
}

/// A stream to decode: its index (< 0: none), its decoder (null: demuxed only) and what to do
/// with each decoded frame.
struct DecodedStream {
  int index = -1;
  AVCodecContext* decoder = nullptr;
  std::function<void(const AVFrame&)> on_frame;
};

/// Reads every packet: decodes those of the two streams (flushing the decoders at the end), or,
/// for a video without a decoder, keeps its packets' (pts, duration).
void Demux(const std::string& context, AVFormatContext* input, const DecodedStream& video,
           const DecodedStream& audio,
           std::vector<std::pair<std::int64_t, std::int64_t>>& packets) {
  libav::PacketPtr packet(libav::CheckAlloc(av_packet_alloc(), "a packet"));
  libav::FramePtr frame(libav::CheckAlloc(av_frame_alloc(), "a frame"));
  int ret = 0;
  while ((ret = av_read_frame(input, packet.get())) >= 0) {
    if (packet->stream_index == video.index) {
      if (video.decoder != nullptr) {
        Decode(context, video.decoder, packet.get(), frame.get(), video.on_frame);
      } else {
        packets.emplace_back(packet->pts, packet->duration);
      }
    } else if (packet->stream_index == audio.index) {
      Decode(context, audio.decoder, packet.get(), frame.get(), audio.on_frame);
    }
    av_packet_unref(packet.get());
  }
  if (ret != AVERROR_EOF) libav::Check(ret, context, "reading a packet");
  if (video.decoder != nullptr)
    Decode(context, video.decoder, nullptr, frame.get(), video.on_frame);
  if (audio.decoder != nullptr)
    Decode(context, audio.decoder, nullptr, frame.get(), audio.on_frame);
}

/// The video's start, duration and constancy of its frame rate from its frames' timing.
void FillVideoTiming(const FrameTiming& timing, double video_tick, DecodeReport& report) {
  const std::int64_t step = timing.step;
  report.constant_frame_rate =
      timing.constant && (report.video_frames == 1 || timing.last_duration == step);
  report.video_start_s = timing.first_pts * video_tick;
  report.video_duration_s =
      (timing.previous_pts + (timing.last_duration > 0 ? timing.last_duration : step) -
       timing.first_pts) *
      video_tick;
}

/// The A/V offset: where the reference speech lies in the decoded audio, against the video's
/// start.
void MeasureAvOffset(const std::string& context, const std::vector<float>& decoded,
                     const AudioInput& reference, DecodeReport& report) {
  const std::vector<float> reference_samples(reference.samples,
                                             reference.samples + reference.count);
  const Lag lag = CrossCorrelationPeak(context, decoded, reference_samples);
  report.av_offset_s = report.audio_start_s + static_cast<double>(lag.lag) / reference.sample_rate -
                       report.video_start_s;
  report.av_offset_correlation = lag.normalised;
}

}  // namespace

DecodeReport DecodeBack(const fs::path& path, const AudioInput* reference,
                        const DecodeOptions& options) {
  const bool keep_frames = options.keep_frames;
  const bool decode_video = options.decode_video;
  const std::string context = path.string();
  if (keep_frames && !decode_video)
    throw core::InputError(context + ": keep_frames needs the video to be decoded");
  if (reference != nullptr &&
      (reference->sample_rate <= 0 || (reference->count > 0 && reference->samples == nullptr))) {
    throw core::InputError(context + ": reference audio: expected samples and a positive rate");
  }
  libav::QuietLogs();
  libav::InputContextPtr input = OpenInput(path, context);
  const int video_index = av_find_best_stream(input.get(), AVMEDIA_TYPE_VIDEO, -1, -1, nullptr, 0);
  if (video_index < 0) throw core::InputError(context + ": no video stream");
  const int audio_index = av_find_best_stream(input.get(), AVMEDIA_TYPE_AUDIO, -1, -1, nullptr, 0);

  const AVStream& video_stream = *input->streams[video_index];
  libav::CodecContextPtr video_decoder;
  if (decode_video) video_decoder = OpenDecoder(context, video_stream);
  std::vector<std::pair<std::int64_t, std::int64_t>> video_packets;  // (pts, duration), demuxed
  libav::CodecContextPtr audio_decoder;
  if (audio_index >= 0) audio_decoder = OpenDecoder(context, *input->streams[audio_index]);

  DecodeReport report;
  report.video_codec = avcodec_get_name(video_stream.codecpar->codec_id);
  report.fps = av_q2d(video_stream.avg_frame_rate);
  FrameTiming timing;
  RgbConverter to_rgb(context);
  const auto on_video = [&](const AVFrame& frame) {
    if (report.video_frames == 0) {
      report.width = frame.width;
      report.height = frame.height;
      report.pixel_format = PixelFormatName(frame.format);
    }
    timing.Add(report.video_frames, frame.best_effort_timestamp, frame.pkt_duration);
    ++report.video_frames;
    if (keep_frames) report.frames.push_back(to_rgb.Convert(frame));
  };

  std::int64_t audio_samples = 0;
  std::optional<MonoResampler> to_mono;
  if (reference != nullptr) to_mono.emplace(context, reference->sample_rate);
  const auto on_audio = [&](const AVFrame& frame) {
    if (audio_samples == 0) {
      report.audio_start_s =
          frame.best_effort_timestamp * av_q2d(input->streams[audio_index]->time_base);
      report.audio_sample_rate = frame.sample_rate;
    }
    audio_samples += frame.nb_samples;
    if (options.keep_audio) AppendMono(context, frame, report.audio);
    if (to_mono) to_mono->Add(frame);
  };

  Demux(context, input.get(), {video_index, decode_video ? video_decoder.get() : nullptr, on_video},
        {audio_index, audio_decoder.get(), on_audio}, video_packets);
  if (!decode_video) TimeVideoPackets(std::move(video_packets), video_stream, timing, report);
  if (to_mono) to_mono->Flush();

  if (report.video_frames == 0) throw core::InputError(context + ": the video has no frames");
  FillVideoTiming(timing, av_q2d(video_stream.time_base), report);
  if (audio_decoder) {
    report.audio_codec = avcodec_get_name(input->streams[audio_index]->codecpar->codec_id);
    if (report.audio_sample_rate > 0) {
      report.audio_duration_s = static_cast<double>(audio_samples) / report.audio_sample_rate;
    }
  }
  if (to_mono && !to_mono->samples().empty() && reference->count > 0)
    MeasureAvOffset(context, to_mono->samples(), *reference, report);
  return report;
}

std::string Sha256Hex(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw core::InputError(path.string() + ": cannot open the file to hash it");
  std::unique_ptr<AVSHA, AvFreeDeleter> sha(av_sha_alloc());
  if (!sha) throw core::Error("cannot allocate a SHA-256 context");
  av_sha_init(sha.get(), 256);
  std::vector<char> buffer(1 << 16);
  while (in) {
    in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    const std::streamsize n = in.gcount();
    if (n > 0) {
      av_sha_update(sha.get(), reinterpret_cast<const std::uint8_t*>(buffer.data()),
                    static_cast<std::size_t>(n));
    }
  }
  if (in.bad()) throw core::InputError(path.string() + ": read error while hashing");
  std::uint8_t digest[32];
  av_sha_final(sha.get(), digest);
  static constexpr char kHex[] = "0123456789abcdef";
  std::string hex;
  hex.reserve(64);
  for (const std::uint8_t byte : digest) {
    hex.push_back(kHex[byte >> 4]);
    hex.push_back(kHex[byte & 15]);
  }
  return hex;
}

}  // namespace plavis::stimuli
