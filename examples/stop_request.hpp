#pragma once

// Ctrl-C (or SIGTERM) during a long run of sceto-plan or sceto-monte-carlo: the first asks the
// run to stop at its next check, so that it can take back the directories it made for its
// output; a second ends the program at once, as the signal's default would.

#include <csignal>

namespace sceto_examples {

inline volatile std::sig_atomic_t stop_requested = 0;

extern "C" inline void request_stop(int signal_number) {
  stop_requested = 1;
  std::signal(signal_number, SIG_DFL);
}

inline void install_stop_request_handlers() {
  std::signal(SIGINT, request_stop);
  std::signal(SIGTERM, request_stop);
}

}  // namespace sceto_examples
