// core: wall-clock timers for the step phases (gravity, contacts, output, ...).
#pragma once

#include <chrono>
#include <map>
#include <string>

namespace gravel {

/// Monotonic wall clock in seconds since construction or the last reset().
class Stopwatch {
 public:
  Stopwatch() : start_(std::chrono::steady_clock::now()) {}
  void reset() { start_ = std::chrono::steady_clock::now(); }
  [[nodiscard]] double seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

 private:
  std::chrono::steady_clock::time_point start_;
};

/// Accumulated seconds per named phase; `Scope` adds the time of a block to its phase.
class PhaseTimers {
 public:
  class Scope {
   public:
    Scope(PhaseTimers& timers, const char* phase) : timers_(timers), phase_(phase) {}
    ~Scope() { timers_.add(phase_, clock_.seconds()); }
    Scope(const Scope&) = delete;
    Scope& operator=(const Scope&) = delete;

   private:
    PhaseTimers& timers_;
    const char* phase_;
    Stopwatch clock_;
  };

  [[nodiscard]] Scope scope(const char* phase) { return Scope(*this, phase); }
  void add(const std::string& phase, double seconds) { totals_[phase] += seconds; }
  [[nodiscard]] const std::map<std::string, double>& totals() const { return totals_; }
  void clear() { totals_.clear(); }

 private:
  std::map<std::string, double> totals_;
};

/// Peak resident set size of this process in bytes (from /proc/self/status VmHWM), 0 if unknown.
[[nodiscard]] long long peak_rss_bytes();

}  // namespace gravel
