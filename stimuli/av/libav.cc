#include "stimuli/av/libav.h"

#include <mutex>

#include "core/error.h"

namespace plavis::stimuli::libav {

void QuietLogs() {
  static std::once_flag once;
  std::call_once(once, [] {
    if (av_log_get_level() == AV_LOG_INFO) av_log_set_level(AV_LOG_ERROR);
  });
}

std::string ErrorString(int code) {
  char buffer[AV_ERROR_MAX_STRING_SIZE] = {};
  av_strerror(code, buffer, sizeof buffer);
  return buffer;
}

int Check(int code, std::string_view context, std::string_view what) {
  if (code < 0) {
    throw core::Error(std::string(context) + ": " + std::string(what) + " failed (" +
                      ErrorString(code) + ")");
  }
  return code;
}

namespace {
template <typename T>
T* CheckPointer(T* p, std::string_view what) {
  if (p == nullptr) throw core::Error("cannot allocate " + std::string(what));
  return p;
}
}  // namespace

AVFrame* CheckAlloc(AVFrame* p, std::string_view what) { return CheckPointer(p, what); }
AVPacket* CheckAlloc(AVPacket* p, std::string_view what) { return CheckPointer(p, what); }
AVCodecContext* CheckAlloc(AVCodecContext* p, std::string_view what) {
  return CheckPointer(p, what);
}

void SetOption(AVCodecContext* context, const char* name, const std::string& value) {
  Check(av_opt_set(context->priv_data, name, value.c_str(), 0),
        std::string("encoder ") + context->codec->name,
        std::string("option ") + name + "=" + value);
}

}  // namespace plavis::stimuli::libav
