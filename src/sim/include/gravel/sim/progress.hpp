// sim: the log line of a diagnostics report and the terminal progress bar.
#pragma once

#include <cstdint>
#include <string>

namespace gravel::sim {

/// Formats seconds as "1:02:03" (or "42 s" below a minute).
[[nodiscard]] std::string format_duration(double seconds);

/// A one-line progress bar redrawn in place on a terminal (rank 0 only). clear() before printing a log
/// line so the two never mix.
class ProgressBar {
 public:
  explicit ProgressBar(bool enabled) : enabled_(enabled) {}
  /// Redraws at most ~5 times a second.
  void update(double fraction, const std::string& label);
  void clear();
  [[nodiscard]] bool enabled() const { return enabled_; }

 private:
  bool enabled_;
  bool visible_ = false;
  double last_draw_ = -1.0;
};

/// True when standard output is a terminal.
[[nodiscard]] bool stdout_is_terminal();

}  // namespace gravel::sim
