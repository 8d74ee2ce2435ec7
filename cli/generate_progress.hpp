// thrustlut generate's progress on stderr (cli/generate_command.cpp): the estimate made before
// solving, the measured rate, and for a failure set the configuration being built.
#pragma once

#include <unistd.h>

#include <chrono>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <string>

namespace thrustlut::cli {

// An estimate in seconds as text: below 10 s two significant digits, so that a short estimate is
// not shown as a flat "0".
inline std::string EstimateText(double seconds) {
  std::ostringstream s;
  if (seconds < 10.0) {
    s << std::setprecision(2) << seconds;
  } else {
    s << std::fixed << std::setprecision(0) << seconds;
  }
  return s.str();
}

// Progress on stderr: a bar when it is a terminal, a plain line every few seconds otherwise.
class Progress {
 public:
  explicit Progress(bool quiet) : quiet_(quiet), tty_(isatty(STDERR_FILENO) == 1) {}
  /// The estimate made before solving (s, memory text), shown beside the measured rate.
  void SetEstimate(double seconds, const std::string& memory) {
    estimate_seconds_ = seconds;
    memory_ = memory;
  }
  /// A new table (a failure set's next configuration): its rate and ETA start again, and its lines
  /// begin with `label`.
  void Begin(const std::string& label) {
    label_ = label;
    start_ = Clock::now();
    last_print_ = 0.0;
  }
  void operator()(long done, long total) {
    if (quiet_) return;
    const double t = std::chrono::duration<double>(Clock::now() - start_).count();
    const bool last = done == total;
    if (!tty_ && !last && t - last_print_ < 5.0) return;
    if (tty_ && !last && t - last_print_ < 0.2) return;
    last_print_ = t;
    const double rate = t > 0 ? done / t : 0.0;
    const double eta = rate > 0 ? (total - done) / rate : 0.0;
    std::ostringstream s;
    s << std::fixed << std::setprecision(0);
    if (tty_) {
      const int width = 30;
      const int filled = total > 0 ? static_cast<int>(width * done / total) : width;
      s << "\r[" << std::string(static_cast<size_t>(filled), '#') << std::string(static_cast<size_t>(width - filled), '.')
        << "] " << label_ << done << "/" << total << " nodes  " << rate << "/s  ETA " << eta << " s";
      // Combination sets are not estimated before they start: no estimate to show.
      if (!memory_.empty()) {
        s << " (est. " << EstimateText(estimate_seconds_) << " s, " << memory_ << ")";
      }
      s << "  ";
      if (last) s << "\n";
    } else {
      s << "generate: " << label_ << done << "/" << total << " nodes, " << rate << " nodes/s, ETA " << eta << " s";
      if (!memory_.empty()) {
        s << " (estimated before start: " << EstimateText(estimate_seconds_) << " s in total, memory " << memory_ << ")";
      }
      s << "\n";
    }
    std::cerr << s.str() << std::flush;
  }

 private:
  using Clock = std::chrono::steady_clock;
  bool quiet_;
  bool tty_;
  Clock::time_point start_ = Clock::now();
  double last_print_ = 0.0;
  double estimate_seconds_ = 0.0;
  std::string memory_;
  std::string label_;
};

}  // namespace thrustlut::cli
