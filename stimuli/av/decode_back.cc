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
#include <limits>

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
  const double video_tick = av_q2d(video_stream.time_base);
  std::int64_t first_pts = 0, previous_pts = 0, step = 0, last_duration = 0;
  bool constant = true;
  libav::SwsPtr to_rgb;
  libav::FramePtr rgb;
  const auto on_video = [&](const AVFrame& frame) {
    const std::int64_t pts = frame.best_effort_timestamp;
    if (report.video_frames == 0) {
      first_pts = pts;
      report.width = frame.width;
      report.height = frame.height;
      const char* name = av_get_pix_fmt_name(static_cast<AVPixelFormat>(frame.format));
      report.pixel_format = name != nullptr ? name : "unknown";
    } else {
      const std::int64_t delta = pts - previous_pts;
      if (report.video_frames == 1) step = delta;
      if (delta != step || delta <= 0) constant = false;
    }
    previous_pts = pts;
    last_duration = frame.pkt_duration;
    ++report.video_frames;
    if (keep_frames) {
      if (!to_rgb) {
        to_rgb.reset(sws_getContext(
            frame.width, frame.height, static_cast<AVPixelFormat>(frame.format), frame.width,
            frame.height, AV_PIX_FMT_RGB24, SWS_BICUBIC | SWS_ACCURATE_RND | SWS_FULL_CHR_H_INT,
            nullptr, nullptr, nullptr));
        if (!to_rgb) throw core::Error(context + ": cannot convert the frames to RGB");
        const int* bt601 = sws_getCoefficients(SWS_CS_ITU601);
        sws_setColorspaceDetails(to_rgb.get(), bt601, /*srcRange=*/0, bt601, /*dstRange=*/1, 0,
                                 1 << 16, 1 << 16);
      }
      // Converted into a padded frame (libswscale's SIMD code may touch bytes past a row's
      // end), then copied row by row.
      if (!rgb || rgb->width != frame.width || rgb->height != frame.height) {
        rgb.reset(libav::CheckAlloc(av_frame_alloc(), "an RGB frame"));
        rgb->format = AV_PIX_FMT_RGB24;
        rgb->width = frame.width;
        rgb->height = frame.height;
        libav::Check(av_frame_get_buffer(rgb.get(), 64), context, "allocating an RGB frame");
      }
      sws_scale(to_rgb.get(), frame.data, frame.linesize, 0, frame.height, rgb->data,
                rgb->linesize);
      core::Image image(frame.width, frame.height);
      for (int y = 0; y < frame.height; ++y) {
        std::memcpy(image.pixels.data() + static_cast<std::size_t>(y) * frame.width,
                    rgb->data[0] + static_cast<std::ptrdiff_t>(y) * rgb->linesize[0],
                    3 * static_cast<std::size_t>(frame.width));
      }
      report.frames.push_back(std::move(image));
    }
  };

  std::int64_t audio_samples = 0;
  std::vector<float> decoded_mono;  // at the reference's rate
  libav::SwrPtr to_mono;
  const auto on_audio = [&](const AVFrame& frame) {
    if (audio_samples == 0) {
      report.audio_start_s =
          frame.best_effort_timestamp * av_q2d(input->streams[audio_index]->time_base);
      report.audio_sample_rate = frame.sample_rate;
    }
    audio_samples += frame.nb_samples;
    if (options.keep_audio) AppendMono(context, frame, report.audio);
    if (reference == nullptr) return;
    if (!to_mono) {
      SwrContext* swr = nullptr;
      AVChannelLayout mono = AV_CHANNEL_LAYOUT_MONO;  // FFmpeg 5.1 takes non-const layouts
      AVChannelLayout in_layout{};
      libav::Check(av_channel_layout_copy(&in_layout, &frame.ch_layout), context,
                   "reading the channel layout");
      ret = swr_alloc_set_opts2(&swr, &mono, AV_SAMPLE_FMT_FLT, reference->sample_rate, &in_layout,
                                static_cast<AVSampleFormat>(frame.format), frame.sample_rate, 0,
                                nullptr);
      av_channel_layout_uninit(&in_layout);
      libav::Check(ret, context, "setting up the resampler");
      to_mono.reset(swr);
      libav::Check(swr_init(to_mono.get()), context, "opening the resampler");
    }
    const int capacity = swr_get_out_samples(to_mono.get(), frame.nb_samples) + 64;
    const std::size_t old_size = decoded_mono.size();
    decoded_mono.resize(old_size + capacity);
    std::uint8_t* out[1] = {reinterpret_cast<std::uint8_t*>(decoded_mono.data() + old_size)};
    const int produced = libav::Check(
        swr_convert(to_mono.get(), out, capacity,
                    const_cast<const std::uint8_t**>(frame.extended_data), frame.nb_samples),
        context, "resampling");
    decoded_mono.resize(old_size + produced);
  };

  libav::PacketPtr packet(libav::CheckAlloc(av_packet_alloc(), "a packet"));
  libav::FramePtr frame(libav::CheckAlloc(av_frame_alloc(), "a frame"));
  while ((ret = av_read_frame(input.get(), packet.get())) >= 0) {
    if (packet->stream_index == video_index) {
      if (decode_video) {
        Decode(context, video_decoder.get(), packet.get(), frame.get(), on_video);
      } else {
        video_packets.emplace_back(packet->pts, packet->duration);
      }
    } else if (packet->stream_index == audio_index) {
      Decode(context, audio_decoder.get(), packet.get(), frame.get(), on_audio);
    }
    av_packet_unref(packet.get());
  }
  if (ret != AVERROR_EOF) libav::Check(ret, context, "reading a packet");
  if (decode_video) {
    Decode(context, video_decoder.get(), nullptr, frame.get(), on_video);
  } else {
    // The packets in presentation order stand for the frames they decode to.
    std::sort(video_packets.begin(), video_packets.end());
    for (std::size_t i = 0; i < video_packets.size(); ++i) {
      const auto [pts, duration] = video_packets[i];
      if (i == 0) {
        first_pts = pts;
        report.width = video_stream.codecpar->width;
        report.height = video_stream.codecpar->height;
        const char* name =
            av_get_pix_fmt_name(static_cast<AVPixelFormat>(video_stream.codecpar->format));
        report.pixel_format = name != nullptr ? name : "unknown";
      } else {
        const std::int64_t delta = pts - previous_pts;
        if (i == 1) step = delta;
        if (delta != step || delta <= 0) constant = false;
      }
      previous_pts = pts;
      last_duration = duration;
      ++report.video_frames;
    }
  }
  if (audio_decoder) Decode(context, audio_decoder.get(), nullptr, frame.get(), on_audio);
  if (to_mono) {
    const int capacity = 4096;
    const std::size_t old_size = decoded_mono.size();
    decoded_mono.resize(old_size + capacity);
    std::uint8_t* out[1] = {reinterpret_cast<std::uint8_t*>(decoded_mono.data() + old_size)};
    const int produced = libav::Check(swr_convert(to_mono.get(), out, capacity, nullptr, 0),
                                      context, "flushing the resampler");
    decoded_mono.resize(old_size + produced);
  }

  if (report.video_frames == 0) throw core::InputError(context + ": the video has no frames");
  report.constant_frame_rate = constant && (report.video_frames == 1 || last_duration == step);
  report.video_start_s = first_pts * video_tick;
  report.video_duration_s =
      (previous_pts + (last_duration > 0 ? last_duration : step) - first_pts) * video_tick;
  if (audio_decoder) {
    report.audio_codec = avcodec_get_name(input->streams[audio_index]->codecpar->codec_id);
    if (report.audio_sample_rate > 0) {
      report.audio_duration_s = static_cast<double>(audio_samples) / report.audio_sample_rate;
    }
  }
  if (reference != nullptr && !decoded_mono.empty() && reference->count > 0) {
    const std::vector<float> reference_samples(reference->samples,
                                               reference->samples + reference->count);
    const Lag lag = CrossCorrelationPeak(context, decoded_mono, reference_samples);
    report.av_offset_s = report.audio_start_s +
                         static_cast<double>(lag.lag) / reference->sample_rate -
                         report.video_start_s;
    report.av_offset_correlation = lag.normalised;
  }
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
