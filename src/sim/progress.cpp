#include "gravel/sim/progress.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

namespace gravel::sim {

std::string format_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  if (seconds < 60) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.0f s", seconds);
    return buf;
  }
  const long long s = std::llround(seconds);
  char buf[48];
  std::snprintf(buf, sizeof buf, "%lld:%02lld:%02lld", s / 3600, (s / 60) % 60, s % 60);
  return buf;
}

bool stdout_is_terminal() {
  return isatty(STDOUT_FILENO) == 1;
}

void ProgressBar::update(double fraction, const std::string& label) {
  if (!enabled_) return;
  const double now =
      std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
  if (visible_ && now - last_draw_ < 0.2 && fraction < 1.0) return;
  last_draw_ = now;
  constexpr int width = 30;
  const int filled = static_cast<int>(std::clamp(fraction, 0.0, 1.0) * width);
  std::string bar(static_cast<std::size_t>(filled), '#');
  bar.append(static_cast<std::size_t>(width - filled), '.');
  std::printf("\r\033[K[%s] %5.1f%% %s", bar.c_str(), 100.0 * std::clamp(fraction, 0.0, 1.0), label.c_str());
  std::fflush(stdout);
  visible_ = true;
}

void ProgressBar::clear() {
  if (!enabled_ || !visible_) return;
  std::printf("\r\033[K");
  std::fflush(stdout);
  visible_ = false;
}

}  // namespace gravel::sim
