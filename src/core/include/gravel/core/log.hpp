// core: the run log. Rank 0 writes to stdout and, once the output folder exists, to a log file.
#pragma once

#include <fstream>
#include <string>
#include <string_view>

namespace gravel {

enum class LogLevel { quiet = 0, info = 1, debug = 2 };

/// One logger per process; only the process with `is_root` prints (others keep quiet unless debugging),
/// so an mpirun job writes each line once. Not a global: the Simulation owns it and passes it down.
class Log {
 public:
  explicit Log(bool is_root = true, LogLevel level = LogLevel::info) : root_(is_root), level_(level) {}

  void info(std::string_view line);
  void debug(std::string_view line);
  /// Printed on stderr by the root with a "warning: " prefix, and into the log file.
  void warn(std::string_view line);
  /// Also write every line to `path` (appending).
  void tee_to(const std::string& path);

  [[nodiscard]] bool is_root() const { return root_; }
  [[nodiscard]] LogLevel level() const { return level_; }
  void set_level(LogLevel level) { level_ = level; }
  /// Info lines on stderr instead of stdout (a command whose stdout is JSON still shows its progress).
  void info_to_stderr(bool on) { info_to_stderr_ = on; }

 private:
  void write(std::string_view line, bool to_stderr);
  bool root_;
  LogLevel level_;
  bool info_to_stderr_ = false;
  std::ofstream file_;
};

}  // namespace gravel
