#include "gravel/sim/stop_signal.hpp"

#include <csignal>
#include <initializer_list>

namespace gravel::sim {
namespace {

volatile std::sig_atomic_t g_signal = 0;  // the only process-wide state: a signal handler needs it

extern "C" void on_stop_signal(int sig) {
  g_signal = sig;
}

}  // namespace

void install_stop_handlers() {
  for (int sig : {SIGTERM, SIGINT, SIGUSR1}) std::signal(sig, on_stop_signal);
}

int stop_requested() {
  return g_signal;
}

}  // namespace gravel::sim
