#pragma once

// Ctrl-C (or SIGTERM) during a long run of sceto-plan or sceto-monte-carlo: the first asks the
// run to stop at its next check, so that it can take back the directories it made for its
// output; a second ends the program at once, as the signal's default would. Once it has
// cleaned up, the run ends by the same signal (end_by_stop_request), so that a shell loop or
// script that started it stops too, as it would for a program the signal killed.

#include <csignal>
#include <cstdio>

namespace sceto_examples {

// The signal that asked to stop, or 0.
inline volatile std::sig_atomic_t stop_requested = 0;

extern "C" inline void request_stop(int signal_number) {
  stop_requested = signal_number;
  std::signal(signal_number, SIG_DFL);
}

// A signal ignored when the program started (a command run with nohup, say) stays ignored.
inline void install_stop_request_handlers() {
  for (const int signal_number : {SIGINT, SIGTERM}) {
    if (std::signal(signal_number, request_stop) == SIG_IGN) std::signal(signal_number, SIG_IGN);
  }
}

// Ends the program by signal_number, as the signal's default action would have, once what it
// printed is out; returns only if that signal is caught or ignored after all, with the exit code
// a shell reports for it.
inline int end_by_signal(int signal_number) {
  // A pipe whose reader is gone (a closed terminal's) would end the program by SIGPIPE instead.
  std::signal(SIGPIPE, SIG_IGN);
  std::fflush(nullptr);
  std::signal(signal_number, SIG_DFL);
  std::raise(signal_number);
  return 128 + signal_number;
}

// Ends the program by the signal that asked to stop (see end_by_signal).
inline int end_by_stop_request() { return end_by_signal(stop_requested); }

}  // namespace sceto_examples
