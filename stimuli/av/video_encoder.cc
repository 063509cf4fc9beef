#include "stimuli/av/video_encoder.h"

#include <cmath>
#include <cstring>

#include "core/error.h"
#include "stimuli/av/libav.h"

namespace plavis::stimuli {

void VideoOptions::Check() const {
  if (crf != -1 && (crf < 0 || crf > 63)) {
    throw core::InputError("video option crf: expected -1 (codec default) or 0..63, got " +
                           std::to_string(crf));
  }
  if (x264_preset.empty()) throw core::InputError("video option x264_preset: expected a name");
  if (vp9_cpu_used < 0 || vp9_cpu_used > 8) {
    throw core::InputError("video option vp9_cpu_used: expected 0..8, got " +
                           std::to_string(vp9_cpu_used));
  }
  if (threads < 1) {
    throw core::InputError("video option threads: expected >= 1, got " + std::to_string(threads));
  }
  if (gop < 0)
    throw core::InputError("video option gop: expected >= 0, got " + std::to_string(gop));
}

void EncodedVideo::ParametersDeleter::operator()(AVCodecParameters* p) const {
  avcodec_parameters_free(&p);
}
EncodedVideo::EncodedVideo(EncodedVideo&&) noexcept = default;
EncodedVideo& EncodedVideo::operator=(EncodedVideo&&) noexcept = default;
EncodedVideo::~EncodedVideo() = default;

struct VideoEncoder::State {
  Container container;
  int width, height;
  Rational fps;
  libav::CodecContextPtr codec;
  libav::SwsPtr sws;
  libav::FramePtr frame;  // yuv420p, sent to the encoder
  libav::FramePtr rgb;    // padded RGB24 input of the converter
  libav::PacketPtr packet;
  std::vector<EncodedPacket> packets;
  int frames = 0;
  bool finished = false;

  std::string Name() const { return std::string("video encoder ") + codec->codec->name; }
  /// The encoder: libx264 (MP4) or libvpx-vp9 (WebM) at this size and frame rate, opened.
  void OpenCodec(const VideoOptions& options);
  /// The RGB to yuv420p converter and the frames and packet the encoder reuses.
  void AllocateFrames();

  // Drains every packet the encoder has ready (EAGAIN: needs more input; EOF: flushed).
  void Drain() {
    for (;;) {
      const int ret = avcodec_receive_packet(codec.get(), packet.get());
      if (ret == AVERROR(EAGAIN) || ret == AVERROR_EOF) return;
      libav::Check(ret, Name(), "receiving a packet");
      EncodedPacket out;
      out.data.assign(packet->data, packet->data + packet->size);
      out.pts = packet->pts;
      out.dts = packet->dts;
      out.duration = packet->duration > 0 ? packet->duration : 1;
      out.key = (packet->flags & AV_PKT_FLAG_KEY) != 0;
      packets.push_back(std::move(out));
      av_packet_unref(packet.get());
    }
  }
};

void VideoEncoder::State::OpenCodec(const VideoOptions& options) {
  State& s = *this;
  const bool mp4 = s.container == Container::kMp4;
  const char* encoder_name = mp4 ? "libx264" : "libvpx-vp9";
  const AVCodec* encoder = avcodec_find_encoder_by_name(encoder_name);
  if (encoder == nullptr) {
    throw core::Error(std::string("the FFmpeg libraries have no ") + encoder_name + " encoder");
  }
  s.codec.reset(libav::CheckAlloc(avcodec_alloc_context3(encoder), "a video encoder"));
  AVCodecContext* c = s.codec.get();
  c->width = s.width;
  c->height = s.height;
  c->pix_fmt = AV_PIX_FMT_YUV420P;
  // Exact constant frame rate: one tick of the time base per frame (brief: pts = frame index).
  c->time_base = AVRational{s.fps.den, s.fps.num};
  c->framerate = AVRational{s.fps.num, s.fps.den};
  c->gop_size =
      options.gop > 0 ? options.gop : std::max(1, static_cast<int>(std::lround(s.fps.ToDouble())));
  c->thread_count = options.threads;
  c->color_range = AVCOL_RANGE_MPEG;
  c->colorspace = AVCOL_SPC_SMPTE170M;
  c->color_primaries = AVCOL_PRI_SMPTE170M;
  c->color_trc = AVCOL_TRC_SMPTE170M;
  // Both MP4 and WebM keep the codec's headers out of band (avcC / CodecPrivate).
  c->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
  const int crf = options.crf >= 0 ? options.crf : (mp4 ? kDefaultX264Crf : kDefaultVp9Crf);
  if (mp4) {
    libav::SetOption(c, "preset", options.x264_preset);
    libav::SetOption(c, "crf", std::to_string(crf));
    if (!options.x264_mbtree) libav::SetOption(c, "x264-params", "mbtree=0");
  } else {
    // Constant quality (crf with a zero target bitrate); the realtime deadline with cpu-used 8
    // and row multithreading keeps VP9 within a few times x264's speed.
    c->bit_rate = 0;
    libav::SetOption(c, "crf", std::to_string(crf));
    libav::SetOption(c, "deadline", "realtime");
    libav::SetOption(c, "cpu-used", std::to_string(options.vp9_cpu_used));
    libav::SetOption(c, "row-mt", "1");
    // No look-ahead: no hidden alt-ref frames, so one packet per frame and pts = dts.
    libav::SetOption(c, "lag-in-frames", "0");
  }
  libav::Check(avcodec_open2(c, encoder, nullptr), s.Name(), "opening");
}

void VideoEncoder::State::AllocateFrames() {
  State& s = *this;
  // RGB (full range) -> yuv420p BT.601 limited range (16-235 luma, 16-240 chroma).
  s.sws.reset(sws_getContext(
      s.width, s.height, AV_PIX_FMT_RGB24, s.width, s.height, AV_PIX_FMT_YUV420P,
      SWS_BICUBIC | SWS_ACCURATE_RND | SWS_FULL_CHR_H_INP, nullptr, nullptr, nullptr));
  if (!s.sws) throw core::Error("cannot create the RGB to yuv420p converter");
  const int* bt601 = sws_getCoefficients(SWS_CS_ITU601);
  sws_setColorspaceDetails(s.sws.get(), bt601, /*srcRange=*/1, bt601, /*dstRange=*/0, 0, 1 << 16,
                           1 << 16);

  s.frame.reset(libav::CheckAlloc(av_frame_alloc(), "a video frame"));
  s.frame->format = AV_PIX_FMT_YUV420P;
  s.frame->width = s.width;
  s.frame->height = s.height;
  s.frame->color_range = AVCOL_RANGE_MPEG;
  s.frame->colorspace = AVCOL_SPC_SMPTE170M;
  libav::Check(av_frame_get_buffer(s.frame.get(), 0), s.Name(), "allocating a frame");
  s.rgb.reset(libav::CheckAlloc(av_frame_alloc(), "an RGB frame"));
  s.rgb->format = AV_PIX_FMT_RGB24;
  s.rgb->width = s.width;
  s.rgb->height = s.height;
  libav::Check(av_frame_get_buffer(s.rgb.get(), 64), s.Name(), "allocating an RGB frame");
  // Zero the whole buffer once, padding included (av_frame_get_buffer leaves it undefined).
  std::memset(s.rgb->buf[0]->data, 0, s.rgb->buf[0]->size);
  s.packet.reset(libav::CheckAlloc(av_packet_alloc(), "a packet"));
}

VideoEncoder::VideoEncoder(Container container, int width, int height, Rational fps,
                           const VideoOptions& options)
    : state_(std::make_unique<State>()) {
  if (width <= 0 || height <= 0 || width % 2 != 0 || height % 2 != 0) {
    throw core::InputError("video size " + std::to_string(width) + "x" + std::to_string(height) +
                           ": expected positive even width and height (yuv420p)");
  }
  if (fps.num <= 0 || fps.den <= 0) {
    throw core::InputError("video frame rate " + std::to_string(fps.num) + "/" +
                           std::to_string(fps.den) + ": expected a positive fraction");
  }
  options.Check();
  libav::QuietLogs();
  State& s = *state_;
  s.container = container;
  s.width = width;
  s.height = height;
  s.fps = fps;

  s.OpenCodec(options);
  s.AllocateFrames();
}

VideoEncoder::~VideoEncoder() = default;

int VideoEncoder::frame_count() const { return state_->frames; }

void VideoEncoder::Add(const core::Image& rgb) {
  State& s = *state_;
  if (s.finished) throw core::Error("VideoEncoder::Add called after Finish");
  if (rgb.width != s.width || rgb.height != s.height ||
      rgb.pixels.size() != static_cast<std::size_t>(rgb.width) * rgb.height) {
    throw core::InputError("video frame " + std::to_string(s.frames) + ": size " +
                           std::to_string(rgb.width) + "x" + std::to_string(rgb.height) +
                           ", expected " + std::to_string(s.width) + "x" +
                           std::to_string(s.height));
  }
  // The encoder may still hold references to the previous frame's buffers.
  libav::Check(av_frame_make_writable(s.frame.get()), s.Name(), "making the frame writable");
  // libswscale's SIMD code reads up to 16 bytes past the end of its input rows, so the image
  // is copied into a padded, zero-initialised frame first (reading past core::Image's vector
  // made the output depend on the neighbouring heap bytes).
  static_assert(sizeof(core::Rgb) == 3, "core::Rgb must be packed RGB24");
  const std::size_t row_bytes = 3 * static_cast<std::size_t>(s.width);
  for (int y = 0; y < s.height; ++y) {
    std::memcpy(s.rgb->data[0] + static_cast<std::ptrdiff_t>(y) * s.rgb->linesize[0],
                rgb.pixels.data() + static_cast<std::size_t>(y) * s.width, row_bytes);
  }
  sws_scale(s.sws.get(), s.rgb->data, s.rgb->linesize, 0, s.height, s.frame->data,
            s.frame->linesize);
  s.frame->pts = s.frames;
  libav::Check(avcodec_send_frame(s.codec.get(), s.frame.get()), s.Name(), "sending a frame");
  ++s.frames;
  s.Drain();
}

EncodedVideo VideoEncoder::Finish() {
  State& s = *state_;
  if (s.finished) throw core::Error("VideoEncoder::Finish called twice");
  if (s.frames == 0) throw core::InputError("video: no frames were added");
  s.finished = true;
  libav::Check(avcodec_send_frame(s.codec.get(), nullptr), s.Name(), "flushing");
  s.Drain();
  if (static_cast<int>(s.packets.size()) != s.frames) {
    throw core::Error(s.Name() + ": " + std::to_string(s.frames) + " frames gave " +
                      std::to_string(s.packets.size()) + " packets");
  }
  EncodedVideo video;
  video.container_ = s.container;
  video.width_ = s.width;
  video.height_ = s.height;
  video.fps_ = s.fps;
  video.frame_count_ = s.frames;
  video.packets_ = std::move(s.packets);
  video.parameters_.reset(avcodec_parameters_alloc());
  if (!video.parameters_) throw core::Error("cannot allocate codec parameters");
  libav::Check(avcodec_parameters_from_context(video.parameters_.get(), s.codec.get()), s.Name(),
               "exporting the codec parameters");
  return video;
}

}  // namespace plavis::stimuli
