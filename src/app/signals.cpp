#include "sphero/app/signals.hpp"

#include <signal.h>

#include <csignal>
#include <initializer_list>

namespace sphero {
namespace {
volatile std::sig_atomic_t g_signal = 0;
extern "C" void on_stop_signal(int sig) {
  g_signal = sig;
}
}  // namespace

void install_stop_signal_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;
  sigset_t ours;
  sigemptyset(&ours);
  for (const int s : {SIGTERM, SIGUSR1, SIGINT}) {
    sigaction(s, &sa, nullptr);
    sigaddset(&ours, s);
  }
  struct sigaction ignore {};
  ignore.sa_handler = SIG_IGN;
  sigemptyset(&ignore.sa_mask);
  sigaction(SIGXFSZ, &ignore, nullptr);
  sigprocmask(SIG_UNBLOCK, &ours, nullptr);
}

bool stop_requested() {
  return g_signal != 0;
}
int stop_signal() {
  return int(g_signal);
}

}  // namespace sphero
