#include "gravel/core/log.hpp"

#include <iostream>

namespace gravel {

void Log::info(std::string_view line) {
  if (level_ >= LogLevel::info) write(line, info_to_stderr_);
}

void Log::debug(std::string_view line) {
  if (level_ >= LogLevel::debug) write(line, false);
}

void Log::warn(std::string_view line) {
  if (!root_) return;
  std::cerr << "warning: " + std::string(line) + '\n';  // one write: not split by the stdout lines
  if (file_.is_open()) file_ << "warning: " << line << '\n' << std::flush;
}

void Log::tee_to(const std::string& path) {
  if (!root_) return;
  file_.open(path, std::ios::app);
}

void Log::write(std::string_view line, bool to_stderr) {
  if (!root_) return;
  (to_stderr ? std::cerr : std::cout) << line << '\n' << std::flush;
  if (file_.is_open()) file_ << line << '\n' << std::flush;
}

}  // namespace gravel
