#pragma once

#include <chrono>
#include <cstdint>
#include <ostream>
#include <string>

namespace orchard::cli {

// A one-line progress bar with throughput, drawn on a terminal (stderr).
// When the stream is not a terminal it stays quiet until Finish(), which
// prints one summary line either way.
class ProgressBar {
 public:
  ProgressBar(std::ostream& out, bool interactive) : out_(out), interactive_(interactive) {}

  void Start(std::string label, int64_t total_bytes, int64_t already_done = 0);
  void Update(int64_t done_bytes);
  // `summary` replaces the default "<label>: N MB in T s (R MB/s)" ending.
  void Finish(const std::string& summary = "");
  // A note on its own line (e.g. "resuming at offset N"), not disturbing the bar.
  void Note(const std::string& line);

  double MegabytesPerSecond() const;
  double Seconds() const;

 private:
  void Draw(bool force);
  void Clear();

  std::ostream& out_;
  bool interactive_;
  std::string label_;
  int64_t total_ = 0;
  int64_t start_offset_ = 0;
  int64_t done_ = 0;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_;
};

// True when file descriptor 2 is a terminal.
bool StderrIsTerminal();

}  // namespace orchard::cli
