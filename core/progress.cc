#include "core/progress.h"

#include <unistd.h>

#include <cstdio>

namespace plavis::core {

Progress::Progress(std::string label, std::int64_t total, bool quiet)
    : label_(std::move(label)),
      total_(total),
      quiet_(quiet),
      tty_(::isatty(STDERR_FILENO) != 0),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {}

Progress::~Progress() {
  if (!finished_) Finish();
}

void Progress::Update(std::int64_t done) {
  done_ = done;
  if (quiet_) return;
  const auto now = std::chrono::steady_clock::now();
  if (tty_) {
    if (now - last_draw_ > std::chrono::milliseconds(100)) {
      last_draw_ = now;
      Draw(false);
    }
  } else if (total_ > 0) {
    const int decile = static_cast<int>(10 * done_ / total_);
    if (decile != last_decile_) {
      last_decile_ = decile;
      Draw(false);
    }
  }
}

void Progress::Finish() {
  if (finished_) return;
  finished_ = true;
  if (total_ > 0) done_ = total_;
  // Off a terminal, the 100 % line may already be out (Update at the last item).
  if (!quiet_ && (tty_ || last_decile_ != 10)) Draw(true);
}

void Progress::Draw(bool final) {
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double fraction = total_ > 0 ? static_cast<double>(done_) / total_ : 0.0;
  constexpr int kWidth = 30;
  const int filled = static_cast<int>(fraction * kWidth + 0.5);
  std::string bar(filled, '#');
  bar.resize(kWidth, '.');
  std::fprintf(stderr, "%s%s [%s] %3.0f%% %lld/%lld %.1fs%s", tty_ ? "\r" : "", label_.c_str(),
               bar.c_str(), 100 * fraction, static_cast<long long>(done_),
               static_cast<long long>(total_), seconds, (final || !tty_) ? "\n" : "");
  std::fflush(stderr);
}

}  // namespace plavis::core
