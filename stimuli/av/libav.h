#pragma once
// RAII around the libav* C objects used by stimuli/av (STYLE.md 5), and one checking helper that
// turns a negative libav return code into an exception naming the file, the step and the
// library's own message. Internal to stimuli/av: not part of the module's public API.

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/opt.h>
#include <libswresample/swresample.h>
#include <libswscale/swscale.h>
}

#include <memory>
#include <string>
#include <string_view>

namespace plavis::stimuli::libav {

struct CodecContextDeleter {
  void operator()(AVCodecContext* p) const { avcodec_free_context(&p); }
};
struct FrameDeleter {
  void operator()(AVFrame* p) const { av_frame_free(&p); }
};
struct PacketDeleter {
  void operator()(AVPacket* p) const { av_packet_free(&p); }
};
struct SwsDeleter {
  void operator()(SwsContext* p) const { sws_freeContext(p); }
};
struct SwrDeleter {
  void operator()(SwrContext* p) const { swr_free(&p); }
};
struct ParametersDeleter {
  void operator()(AVCodecParameters* p) const { avcodec_parameters_free(&p); }
};
struct DictionaryDeleter {
  void operator()(AVDictionary* p) const { av_dict_free(&p); }
};
/// An output context: closes its AVIOContext (if open) and frees the context.
struct OutputContextDeleter {
  void operator()(AVFormatContext* p) const {
    if (p->pb != nullptr && !(p->oformat->flags & AVFMT_NOFILE)) avio_closep(&p->pb);
    avformat_free_context(p);
  }
};
/// An input context opened by avformat_open_input.
struct InputContextDeleter {
  void operator()(AVFormatContext* p) const { avformat_close_input(&p); }
};

using CodecContextPtr = std::unique_ptr<AVCodecContext, CodecContextDeleter>;
using FramePtr = std::unique_ptr<AVFrame, FrameDeleter>;
using PacketPtr = std::unique_ptr<AVPacket, PacketDeleter>;
using SwsPtr = std::unique_ptr<SwsContext, SwsDeleter>;
using SwrPtr = std::unique_ptr<SwrContext, SwrDeleter>;
using ParametersPtr = std::unique_ptr<AVCodecParameters, ParametersDeleter>;
using OutputContextPtr = std::unique_ptr<AVFormatContext, OutputContextDeleter>;
using InputContextPtr = std::unique_ptr<AVFormatContext, InputContextDeleter>;

/// Lowers libav's log level from its default (info: x264's banner, encoder statistics on stderr)
/// to errors only, once per process, unless the program has set a level of its own. The
/// module's errors reach the user as exceptions instead.
void QuietLogs();

/// libav's message for an error code (av_strerror).
std::string ErrorString(int code);

/// Throws core::Error("<context>: <what> failed (<libav message>)") when `code` < 0; returns
/// `code` otherwise. `context` is the file or the object concerned.
int Check(int code, std::string_view context, std::string_view what);

/// Allocations that cannot fail in practice but are checked: throws core::Error on null.
AVFrame* CheckAlloc(AVFrame* p, std::string_view what);
AVPacket* CheckAlloc(AVPacket* p, std::string_view what);
AVCodecContext* CheckAlloc(AVCodecContext* p, std::string_view what);

/// Sets a private option of an encoder; throws core::Error naming the encoder and the option.
void SetOption(AVCodecContext* context, const char* name, const std::string& value);

}  // namespace plavis::stimuli::libav
