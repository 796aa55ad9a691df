#pragma once

// The exit codes the example programs share, as README.md documents them. A run stopped by
// Ctrl-C, SIGTERM or (sceto-crazyflie) a hang-up ends by that signal (stop_request.hpp).
namespace sceto_examples {

constexpr int exit_success = 0;        // converged and certified
constexpr int exit_write_failure = 1;  // an output file could not be written
constexpr int exit_bad_input = 2;      // nothing written
constexpr int exit_not_certified = 3;  // files written, labelled as not converged or not certified
constexpr int exit_link_lost = 4;      // sceto-crazyflie: the link failed, at the handshake or in flight

}  // namespace sceto_examples
