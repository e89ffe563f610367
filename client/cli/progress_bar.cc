#include "client/cli/progress_bar.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>

#include "client/cli/output.h"

namespace orchard::cli {
namespace {

constexpr int kBarWidth = 30;
constexpr auto kRedrawInterval = std::chrono::milliseconds(100);

}  // namespace

bool StderrIsTerminal() { return isatty(STDERR_FILENO) == 1; }

void ProgressBar::Start(std::string label, int64_t total_bytes, int64_t already_done) {
  label_ = std::move(label);
  total_ = total_bytes;
  start_offset_ = already_done;
  done_ = already_done;
  start_ = std::chrono::steady_clock::now();
  last_draw_ = start_ - kRedrawInterval;
  drawn_ = false;
  Draw(true);
}

void ProgressBar::Update(int64_t done_bytes) {
  done_ = done_bytes;
  Draw(false);
}

double ProgressBar::Seconds() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

double ProgressBar::MegabytesPerSecond() const {
  const double seconds = Seconds();
  if (seconds <= 0) return 0;
  return static_cast<double>(done_ - start_offset_) / 1e6 / seconds;
}

void ProgressBar::Draw(bool force) {
  if (!interactive_) return;
  const auto now = std::chrono::steady_clock::now();
  if (!force && now - last_draw_ < kRedrawInterval) return;
  last_draw_ = now;
  const double fraction =
      total_ > 0 ? std::clamp(static_cast<double>(done_) / static_cast<double>(total_), 0.0, 1.0)
                 : 1.0;
  const int filled = static_cast<int>(fraction * kBarWidth);
  char line[256];
  std::snprintf(line, sizeof(line), "\r%s [%s%s] %3d%% %s / %s  %.1f MB/s ", label_.c_str(),
                std::string(filled, '#').c_str(), std::string(kBarWidth - filled, '.').c_str(),
                static_cast<int>(fraction * 100), FormatBytes(done_).c_str(),
                FormatBytes(total_).c_str(), MegabytesPerSecond());
  out_ << line << std::flush;
  drawn_ = true;
}

void ProgressBar::Clear() {
  if (interactive_ && drawn_) out_ << "\r\033[K";
  drawn_ = false;
}

void ProgressBar::Note(const std::string& line) {
  Clear();
  out_ << line << "\n";
  Draw(true);
}

void ProgressBar::Finish(const std::string& summary) {
  Draw(true);
  Clear();
  if (!summary.empty()) {
    out_ << summary << "\n";
    return;
  }
  char line[256];
  std::snprintf(line, sizeof(line), "%s: %s in %.2f s (%.1f MB/s)", label_.c_str(),
                FormatBytes(done_ - start_offset_).c_str(), Seconds(), MegabytesPerSecond());
  out_ << line << "\n" << std::flush;
}

}  // namespace orchard::cli
