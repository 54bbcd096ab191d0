#pragma once
// Subcommands register themselves (one app/cmd_*.cpp each): the setup function adds the
// subcommand's options to its CLI11 app and returns the function that runs it.
// Exit status: 0 success, 2 bad input (tt::InputError or a usage error), 1 internal failure.
#include <functional>
#include <stop_token>
#include <string>

#include <CLI/CLI.hpp>

#include "core/util/job.hpp"

namespace tt::app {

using RunFn = std::function<int()>;
using SetupFn = std::function<RunFn(CLI::App& sub)>;

struct Registrar {
  Registrar(const std::string& name, const std::string& description, SetupFn setup);
};

/// Stop token that Ctrl-C (SIGINT/SIGTERM) requests; a second Ctrl-C ends the process at once.
std::stop_token interrupt_token();

/// A JobContext for the command line: Ctrl-C stops, progress is one updating line on a
/// terminal (stderr), plain lines otherwise (at most one per second per phase), none with quiet.
JobContext cli_job(bool quiet = false);

/// Clears the progress line (call before printing results).
void end_progress();

}  // namespace tt::app
