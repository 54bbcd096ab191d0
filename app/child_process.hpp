#pragma once
// Runs this executable as a child process (benchmarks): each run gets its own peak resident
// memory from wait4's rusage, and a crash of one run does not end the suite.
#include <string>
#include <vector>

namespace tt::app {

struct Child {
  int status = -1;  // exit status, or 128 + signal
  double wall_s = 0, peak_mb = 0;
  double cpu_s = 0;  // user + system CPU seconds of the child (all its threads)
  std::string out;  // standard output (standard error is inherited)
};

/// Runs /proc/self/exe with args and waits for it. Ctrl-C reaches the child too (same process
/// group), so an interrupted suite stops with its running child.
Child run_self(const std::vector<std::string>& args);

}  // namespace tt::app
