#include "stimuli/av/stimulus_writer.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <system_error>
#include <vector>

#include "core/atomic_output.h"
#include "core/error.h"
#include "stimuli/av/libav.h"

namespace plavis::stimuli {
namespace fs = std::filesystem;

void AudioOptions::Check(Container container) const {
  if (aac_bitrate < 8000 || aac_bitrate > 512000) {
    throw core::InputError("audio option aac_bitrate: expected 8000..512000 bit/s, got " +
                           std::to_string(aac_bitrate));
  }
  if (opus_bitrate < 6000 || opus_bitrate > 510000) {
    throw core::InputError("audio option opus_bitrate: expected 6000..510000 bit/s, got " +
                           std::to_string(opus_bitrate));
  }
  if (aac_coder != "twoloop" && aac_coder != "fast") {
    throw core::InputError("audio option aac_coder: expected twoloop or fast, got '" + aac_coder +
                           "'");
  }
  if (swr_filter_size < 8 || swr_filter_size > 1024) {
    throw core::InputError("audio option swr_filter_size: expected 8..1024 taps, got " +
                           std::to_string(swr_filter_size));
  }
  if (!(soxr_cutoff >= 0.8 && soxr_cutoff <= 0.995)) {
    throw core::InputError("audio option soxr_cutoff: expected 0.8..0.995 (libsoxr), got " +
                           std::to_string(soxr_cutoff));
  }
  if (soxr_precision < 15 || soxr_precision > 33) {
    throw core::InputError("audio option soxr_precision: expected 15..33 bits, got " +
                           std::to_string(soxr_precision));
  }
  if (container == Container::kWebm) {
    if (sample_rate != 48000) {
      throw core::InputError("audio option sample_rate: WebM (Opus) expects 48000 Hz, got " +
                             std::to_string(sample_rate));
    }
  } else {
    constexpr int kAacRates[] = {96000, 88200, 64000, 48000, 44100, 32000,
                                 24000, 22050, 16000, 12000, 11025, 8000};
    if (std::find(std::begin(kAacRates), std::end(kAacRates), sample_rate) == std::end(kAacRates)) {
      throw core::InputError(
          "audio option sample_rate: expected an AAC rate (8000, 11025, "
          "12000, 16000, 22050, 24000, 32000, 44100, 48000, 64000, 88200, "
          "96000 Hz), got " +
          std::to_string(sample_rate));
    }
  }
}

namespace {

// Removes the temporary file unless the rename into place happened.
class TemporaryFile {
 public:
  explicit TemporaryFile(fs::path path) : path_(std::move(path)) {}
  ~TemporaryFile() {
    if (!kept_) {
      std::error_code ec;
      fs::remove(path_, ec);
    }
  }
  TemporaryFile(const TemporaryFile&) = delete;
  TemporaryFile& operator=(const TemporaryFile&) = delete;
  const fs::path& path() const { return path_; }
  void MoveTo(const fs::path& destination) {
    std::error_code ec;
    fs::rename(path_, destination, ec);
    if (ec) {
      throw core::InputError(destination.string() +
                             ": cannot rename the temporary file into "
                             "place (" +
                             ec.message() + ")");
    }
    kept_ = true;
  }

 private:
  fs::path path_;
  bool kept_ = false;
};

// Mono float resampling with libswresample, by its own filter or libsoxr (both compensate the
// filter's delay, so output sample 0 is input time 0).
std::vector<float> Resample(const std::string& context, const float* samples, std::size_t count,
                            int in_rate, const AudioOptions& options) {
  const int out_rate = options.sample_rate;
  if (in_rate == out_rate) return std::vector<float>(samples, samples + count);
  SwrContext* raw = nullptr;
  AVChannelLayout mono = AV_CHANNEL_LAYOUT_MONO;  // FFmpeg 5.1 takes non-const layouts
  libav::Check(swr_alloc_set_opts2(&raw, &mono, AV_SAMPLE_FMT_FLT, out_rate, &mono,
                                   AV_SAMPLE_FMT_FLT, in_rate, 0, nullptr),
               context, "setting up the resampler");
  libav::SwrPtr swr(raw);
  if (options.resampler == Resampler::kSoxr) {
    libav::Check(av_opt_set(swr.get(), "resampler", "soxr", 0), context,
                 "choosing the soxr resampler (libswresample built without libsoxr?)");
    libav::Check(av_opt_set_double(swr.get(), "cutoff", options.soxr_cutoff, 0), context,
                 "setting the resampler's cutoff");
    libav::Check(av_opt_set_double(swr.get(), "precision", options.soxr_precision, 0), context,
                 "setting the resampler's precision");
  } else {
    libav::Check(av_opt_set_int(swr.get(), "filter_size", options.swr_filter_size, 0), context,
                 "setting the resampler's filter size");
  }
  libav::Check(swr_init(swr.get()), context, "opening the resampler");
  const int capacity = libav::Check(swr_get_out_samples(swr.get(), static_cast<int>(count)),
                                    context, "sizing the resampler's output") +
                       64;
  std::vector<float> out(static_cast<std::size_t>(capacity));
  const std::uint8_t* in_planes[1] = {reinterpret_cast<const std::uint8_t*>(samples)};
  std::uint8_t* out_planes[1] = {reinterpret_cast<std::uint8_t*>(out.data())};
  int produced =
      libav::Check(swr_convert(swr.get(), out_planes, capacity, in_planes, static_cast<int>(count)),
                   context, "resampling");
  // Flushed until empty: soxr holds back more of its (longer) filter than one call returns.
  for (;;) {
    if (out.size() - static_cast<std::size_t>(produced) < 4096) out.resize(out.size() + 4096);
    out_planes[0] = reinterpret_cast<std::uint8_t*>(out.data() + produced);
    const int flushed = libav::Check(
        swr_convert(swr.get(), out_planes, static_cast<int>(out.size()) - produced, nullptr, 0),
        context, "flushing the resampler");
    if (flushed == 0) break;
    produced += flushed;
  }
  out.resize(static_cast<std::size_t>(produced));
  return out;
}

// The audio as it is to be encoded: resampled, shifted by start_s and padded to the video.
std::vector<float> PrepareAudio(const std::string& context, const TrackTiming& video,
                                const AudioInput& audio, const AudioOptions& options) {
  if (audio.sample_rate <= 0) {
    throw core::InputError(context + ": audio sample_rate: expected a positive rate, got " +
                           std::to_string(audio.sample_rate));
  }
  if (audio.count > 0 && audio.samples == nullptr) {
    throw core::InputError(context + ": audio: " + std::to_string(audio.count) +
                           " samples announced but no data");
  }
  if (!std::isfinite(audio.start_s) || std::abs(audio.start_s) > video.duration_s()) {
    throw core::InputError(context + ": audio start_s " + std::to_string(audio.start_s) +
                           ": expected at most the video's duration (" +
                           std::to_string(video.duration_s()) + " s) either way");
  }
  for (std::size_t i = 0; i < audio.count; ++i) {
    if (!std::isfinite(audio.samples[i])) {
      throw core::InputError(context + ": audio sample " + std::to_string(i) +
                             ": expected a finite value");
    }
  }
  const int rate = options.sample_rate;
  std::vector<float> resampled =
      Resample(context, audio.samples, audio.count, audio.sample_rate, options);
  // start_s > 0: leading silence; start_s < 0: the leading samples are dropped.
  const long long shift = std::llround(audio.start_s * rate);
  std::vector<float> shifted;
  if (shift >= 0) {
    shifted.assign(static_cast<std::size_t>(shift), 0.0f);
    shifted.insert(shifted.end(), resampled.begin(), resampled.end());
  } else if (static_cast<std::size_t>(-shift) < resampled.size()) {
    shifted.assign(resampled.begin() + static_cast<std::ptrdiff_t>(-shift), resampled.end());
  }
  const Rational fps = video.fps;
  const std::int64_t video_samples =
      av_rescale(video.frames, static_cast<std::int64_t>(rate) * fps.den, fps.num);
  const std::int64_t frame_samples =
      av_rescale(1, static_cast<std::int64_t>(rate) * fps.den, fps.num);
  if (static_cast<std::int64_t>(shifted.size()) > video_samples + frame_samples) {
    throw core::InputError(context + ": the audio ends at " +
                           std::to_string(shifted.size() / double(rate)) + " s (start_s " +
                           std::to_string(audio.start_s) + " s included), more than one frame " +
                           "after the video's end at " + std::to_string(video.duration_s()) +
                           " s: render more frames or shorten the audio");
  }
  std::int64_t target = video_samples;
  if (video.container == Container::kMp4) {
    // The AAC decoder outputs whole 1024-sample frames and MP4 players do not trim the last one.
    constexpr std::int64_t kAacFrame = 1024;
    target =
        std::max<std::int64_t>(kAacFrame, (video_samples + kAacFrame / 2) / kAacFrame * kAacFrame);
  }
  if (static_cast<std::int64_t>(shifted.size()) < target) {
    shifted.resize(static_cast<std::size_t>(target), 0.0f);
  }
  return shifted;
}

struct EncodedAudio {
  libav::CodecContextPtr codec;
  std::vector<libav::PacketPtr> packets;
};

// Encodes mono samples with AAC (MP4) or libopus (WebM). Frame pts = sample index; the audio
// frame queue of both encoders returns packets with pts = sample index - initial_padding
// (AAC 1024, libopus 312 samples at 48 kHz), so the first packet's pts is negative.
EncodedAudio EncodeAudio(const std::string& context, Container container,
                         const std::vector<float>& samples, const AudioOptions& options) {
  const bool mp4 = container == Container::kMp4;
  const char* name = mp4 ? "aac" : "libopus";
  const AVCodec* encoder = avcodec_find_encoder_by_name(name);
  if (encoder == nullptr) {
    throw core::Error(std::string("the FFmpeg libraries have no ") + name + " encoder");
  }
  EncodedAudio out;
  out.codec.reset(libav::CheckAlloc(avcodec_alloc_context3(encoder), "an audio encoder"));
  AVCodecContext* c = out.codec.get();
  const std::string encoder_context = context + ": audio encoder " + name;
  c->sample_fmt = mp4 ? AV_SAMPLE_FMT_FLTP : AV_SAMPLE_FMT_FLT;
  const AVChannelLayout mono = AV_CHANNEL_LAYOUT_MONO;
  libav::Check(av_channel_layout_copy(&c->ch_layout, &mono), encoder_context, "channel layout");
  c->sample_rate = options.sample_rate;
  c->bit_rate = mp4 ? options.aac_bitrate : options.opus_bitrate;
  c->time_base = AVRational{1, options.sample_rate};
  c->flags |= AV_CODEC_FLAG_GLOBAL_HEADER | AV_CODEC_FLAG_BITEXACT;
  if (mp4) libav::SetOption(c, "aac_coder", options.aac_coder);
  libav::Check(avcodec_open2(c, encoder, nullptr), encoder_context, "opening");

  libav::FramePtr frame(libav::CheckAlloc(av_frame_alloc(), "an audio frame"));
  libav::PacketPtr packet(libav::CheckAlloc(av_packet_alloc(), "a packet"));
  const auto drain = [&] {
    for (;;) {
      const int ret = avcodec_receive_packet(c, packet.get());
      if (ret == AVERROR(EAGAIN) || ret == AVERROR_EOF) return;
      libav::Check(ret, encoder_context, "receiving a packet");
      libav::PacketPtr kept(libav::CheckAlloc(av_packet_alloc(), "a packet"));
      av_packet_move_ref(kept.get(), packet.get());
      out.packets.push_back(std::move(kept));
    }
  };
  const std::size_t frame_size = c->frame_size > 0 ? static_cast<std::size_t>(c->frame_size) : 1024;
  for (std::size_t start = 0; start < samples.size(); start += frame_size) {
    const std::size_t n = std::min(frame_size, samples.size() - start);
    av_frame_unref(frame.get());
    frame->nb_samples = static_cast<int>(n);
    frame->format = c->sample_fmt;
    frame->sample_rate = c->sample_rate;
    libav::Check(av_channel_layout_copy(&frame->ch_layout, &c->ch_layout), encoder_context,
                 "frame layout");
    libav::Check(av_frame_get_buffer(frame.get(), 0), encoder_context, "allocating a frame");
    // One channel: packed and planar float have the same layout.
    std::memcpy(frame->data[0], samples.data() + start, n * sizeof(float));
    frame->pts = static_cast<std::int64_t>(start);
    libav::Check(avcodec_send_frame(c, frame.get()), encoder_context, "sending a frame");
    drain();
  }
  libav::Check(avcodec_send_frame(c, nullptr), encoder_context, "flushing");
  drain();
  return out;
}

// Decodes the packets of EncodeAudio as a player decodes the file's track: every sample placed
// by its frame's timestamp (1/rate), the samples before time 0 (the priming, whether the decoder
// or this loop drops them) left out.
std::vector<float> DecodeAudioPackets(const std::string& context, const EncodedAudio& encoded) {
  const AVCodecContext& encoder = *encoded.codec;
  const AVCodec* decoder = avcodec_find_decoder(encoder.codec_id);
  if (decoder == nullptr) {
    throw core::Error(std::string("the FFmpeg libraries have no ") +
                      avcodec_get_name(encoder.codec_id) + " decoder");
  }
  const std::string decoder_context = context + ": audio decoder " + decoder->name;
  libav::ParametersPtr parameters(avcodec_parameters_alloc());
  if (!parameters) throw core::Error("cannot allocate codec parameters");
  libav::Check(avcodec_parameters_from_context(parameters.get(), &encoder), decoder_context,
               "reading the encoder's parameters");
  libav::CodecContextPtr codec(libav::CheckAlloc(avcodec_alloc_context3(decoder), "a decoder"));
  libav::Check(avcodec_parameters_to_context(codec.get(), parameters.get()), decoder_context,
               "setting the parameters");
  codec->thread_count = 1;
  codec->pkt_timebase = encoder.time_base;  // 1 / sample rate: pts in samples
  libav::Check(avcodec_open2(codec.get(), decoder, nullptr), decoder_context, "opening");

  std::vector<float> out;
  libav::FramePtr frame(libav::CheckAlloc(av_frame_alloc(), "an audio frame"));
  const auto receive = [&] {
    for (;;) {
      const int ret = avcodec_receive_frame(codec.get(), frame.get());
      if (ret == AVERROR(EAGAIN) || ret == AVERROR_EOF) return;
      libav::Check(ret, decoder_context, "decoding");
      const auto format = static_cast<AVSampleFormat>(frame->format);
      if (frame->ch_layout.nb_channels != 1 ||
          (format != AV_SAMPLE_FMT_FLT && format != AV_SAMPLE_FMT_FLTP)) {
        throw core::Error(decoder_context + ": expected mono float frames");
      }
      if (frame->pts == AV_NOPTS_VALUE) throw core::Error(decoder_context + ": a frame has no pts");
      const auto* samples = reinterpret_cast<const float*>(frame->data[0]);
      for (int i = 0; i < frame->nb_samples; ++i) {
        const std::int64_t t = frame->pts + i;
        if (t < 0) continue;
        if (t != static_cast<std::int64_t>(out.size())) {
          throw core::Error(decoder_context + ": decoded sample " + std::to_string(t) +
                            " does not follow sample " + std::to_string(out.size()) + " - 1");
        }
        out.push_back(samples[i]);
      }
      av_frame_unref(frame.get());
    }
  };
  for (const libav::PacketPtr& packet : encoded.packets) {
    libav::Check(avcodec_send_packet(codec.get(), packet.get()), decoder_context,
                 "sending a packet");
    receive();
  }
  libav::Check(avcodec_send_packet(codec.get(), nullptr), decoder_context, "flushing");
  receive();
  return out;
}

}  // namespace

namespace {

/// The video stream of the muxer: the encoder's parameters, at the video's frame rate.
AVStream* AddVideoStream(AVFormatContext* muxer, const EncodedVideo& video,
                         const std::string& context) {
  const Rational fps = video.fps();
  AVStream* video_stream = avformat_new_stream(muxer, nullptr);
  if (video_stream == nullptr) throw core::Error(context + ": cannot add the video stream");
  libav::Check(avcodec_parameters_copy(video_stream->codecpar, &video.codec_parameters()), context,
               "copying the video parameters");
  video_stream->codecpar->codec_tag = 0;
  video_stream->time_base = AVRational{fps.den, fps.num};
  video_stream->avg_frame_rate = AVRational{fps.num, fps.den};
  video_stream->r_frame_rate = video_stream->avg_frame_rate;
  return video_stream;
}

/// Opens the output file and writes the container's header (MP4: moov first, +faststart).
void WriteHeader(AVFormatContext* muxer, const fs::path& file, Container container,
                 const std::string& format, const std::string& context) {
  int ret = avio_open(&muxer->pb, file.c_str(), AVIO_FLAG_WRITE);
  if (ret < 0) {
    throw core::InputError(context + ": cannot create the output file (" + libav::ErrorString(ret) +
                           ")");
  }
  AVDictionary* raw_options = nullptr;
  if (container == Container::kMp4) av_dict_set(&raw_options, "movflags", "+faststart", 0);
  std::unique_ptr<AVDictionary, libav::DictionaryDeleter> muxer_options;
  ret = avformat_write_header(muxer, &raw_options);
  muxer_options.reset(raw_options);
  libav::Check(ret, context, "writing the " + format + " header");
  if (av_dict_count(muxer_options.get()) > 0) {
    throw core::Error(context + ": the " + format + " muxer ignored its options");
  }
}

/// The two streams' packets, interleaved by decoding time (so that the muxer's own queue stays
/// short).
void WriteInterleaved(AVFormatContext* muxer, const EncodedVideo& video, AVStream* video_stream,
                      const EncodedAudio& encoded_audio, AVStream* audio_stream,
                      AVRational audio_time_base, Container container, const std::string& context) {
  const Rational fps = video.fps();
  const AVRational video_time_base{fps.den, fps.num};
  // MP4 keeps the encoder's pts (first packet at -initial_padding): the mov muxer turns the
  // negative start into an edit list that skips the priming samples. WebM stores Opus blocks
  // from 0 with the pre-skip in CodecDelay (the libwebm layout; Matroska has no negative
  // timestamps): the demuxer subtracts CodecDelay and the decoder drops the pre-skip samples.
  const std::int64_t audio_pts_shift = container == Container::kWebm && encoded_audio.codec
                                           ? encoded_audio.codec->initial_padding
                                           : 0;
  const auto audio_dts = [&](std::size_t i) {
    return encoded_audio.packets[i]->dts + audio_pts_shift;
  };
  libav::PacketPtr packet(libav::CheckAlloc(av_packet_alloc(), "a packet"));
  const std::vector<EncodedPacket>& video_packets = video.packets();
  std::size_t v = 0, a = 0;
  while (v < video_packets.size() || a < encoded_audio.packets.size()) {
    const bool take_video =
        a == encoded_audio.packets.size() ||
        (v < video_packets.size() &&
         av_compare_ts(video_packets[v].dts, video_time_base, audio_dts(a), audio_time_base) <= 0);
    if (take_video) {
      const EncodedPacket& source = video_packets[v++];
      libav::Check(av_new_packet(packet.get(), static_cast<int>(source.data.size())), context,
                   "allocating a packet");
      std::memcpy(packet->data, source.data.data(), source.data.size());
      packet->pts = source.pts;
      packet->dts = source.dts;
      packet->duration = source.duration;
      if (source.key) packet->flags |= AV_PKT_FLAG_KEY;
      packet->stream_index = video_stream->index;
      av_packet_rescale_ts(packet.get(), video_time_base, video_stream->time_base);
    } else {
      libav::Check(av_packet_ref(packet.get(), encoded_audio.packets[a++].get()), context,
                   "referencing an audio packet");
      packet->stream_index = audio_stream->index;
      packet->pts += audio_pts_shift;
      packet->dts += audio_pts_shift;
      av_packet_rescale_ts(packet.get(), audio_time_base, audio_stream->time_base);
    }
    libav::Check(av_interleaved_write_frame(muxer, packet.get()), context, "writing a packet");
  }
}

}  // namespace

void WriteStimulus(const fs::path& path, const EncodedVideo& video, const AudioInput* audio,
                   const AudioOptions& options) {
  const std::string context = path.string();
  const Container container = video.container();
  options.Check(container);
  core::PrepareOutputParent(path);
  libav::QuietLogs();

  EncodedAudio encoded_audio;
  if (audio != nullptr) {
    encoded_audio =
        EncodeAudio(context, container,
                    PrepareAudio(context, TrackTiming::Of(video), *audio, options), options);
  }

  fs::path temporary_path = path;
  temporary_path += ".tmp-" + std::to_string(::getpid());
  TemporaryFile temporary(temporary_path);
  const std::string format = std::string(ContainerName(container));
  AVFormatContext* raw = nullptr;
  libav::Check(
      avformat_alloc_output_context2(&raw, nullptr, format.c_str(), temporary.path().c_str()),
      context, "creating the " + format + " muxer");
  libav::OutputContextPtr muxer(raw);
  // No library version strings or dates: the same input gives the same bytes (content hash).
  muxer->flags |= AVFMT_FLAG_BITEXACT;

  AVStream* video_stream = AddVideoStream(muxer.get(), video, context);
  AVStream* audio_stream = nullptr;
  AVRational audio_time_base{1, options.sample_rate};
  if (encoded_audio.codec) {
    audio_stream = avformat_new_stream(muxer.get(), nullptr);
    if (audio_stream == nullptr) throw core::Error(context + ": cannot add the audio stream");
    libav::Check(avcodec_parameters_from_context(audio_stream->codecpar, encoded_audio.codec.get()),
                 context, "copying the audio parameters");
    audio_time_base = encoded_audio.codec->time_base;
    audio_stream->time_base = audio_time_base;
  }
  WriteHeader(muxer.get(), temporary.path(), container, format, context);
  WriteInterleaved(muxer.get(), video, video_stream, encoded_audio, audio_stream, audio_time_base,
                   container, context);
  libav::Check(av_write_trailer(muxer.get()), context, "finishing the " + format + " file");
  libav::Check(avio_closep(&muxer->pb), context, "closing the file");
  muxer.reset();
  temporary.MoveTo(path);
}

std::vector<float> DeliveredAudio(const TrackTiming& timing, const AudioInput& audio,
                                  const AudioOptions& options) {
  const std::string context = "the audio track to deliver";
  options.Check(timing.container);
  if (timing.frames <= 0 || timing.fps.num <= 0 || timing.fps.den <= 0) {
    throw core::InputError(context + ": expected a video of at least one frame at a positive rate");
  }
  libav::QuietLogs();
  const EncodedAudio encoded = EncodeAudio(context, timing.container,
                                           PrepareAudio(context, timing, audio, options), options);
  return DecodeAudioPackets(context, encoded);
}

}  // namespace plavis::stimuli
