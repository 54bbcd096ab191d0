// turntable: the command-line front end (one executable, subcommands registered in app/cmd_*.cpp).
#include <atomic>
#include <csignal>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <unistd.h>
#include <vector>

#include <opencv2/core/utils/logger.hpp>

#include "app/command.hpp"
#include "core/util/error.hpp"

namespace tt::app {

namespace {
struct Entry {
  std::string name, description;
  SetupFn setup;
};
std::vector<Entry>& registry() {
  static std::vector<Entry> r;
  return r;
}

std::stop_source& interrupt_source() {
  static std::stop_source s;
  return s;
}
std::atomic<int> g_interrupts{0};
void on_signal(int sig) {
  if (++g_interrupts > 1) {
    std::signal(sig, SIG_DFL);
    std::raise(sig);
    return;
  }
  interrupt_source().request_stop();
}

std::mutex g_progress_mutex;
bool g_progress_line_open = false;
}  // namespace

Registrar::Registrar(const std::string& name, const std::string& description, SetupFn setup) {
  registry().push_back({name, description, std::move(setup)});
}

std::stop_token interrupt_token() { return interrupt_source().get_token(); }

void end_progress() {
  std::lock_guard<std::mutex> lock(g_progress_mutex);
  if (g_progress_line_open) {
    std::fputs("\r\033[K", stderr);
    g_progress_line_open = false;
  }
}

JobContext cli_job(bool quiet) {
  JobContext ctx;
  ctx.stop = interrupt_token();
  if (quiet) return ctx;
  const bool tty = isatty(fileno(stderr));
  auto last = std::make_shared<std::map<std::string, std::chrono::steady_clock::time_point>>();
  ctx.on_progress = [tty, last](const ProgressInfo& p) {
    std::lock_guard<std::mutex> lock(g_progress_mutex);
    const auto now = std::chrono::steady_clock::now();
    auto it = last->find(p.phase);
    const bool done = p.fraction >= 1.0;
    if (!tty && !done && it != last->end() && now - it->second < std::chrono::seconds(1)) return;
    (*last)[p.phase] = now;
    char pct[16];
    std::snprintf(pct, sizeof pct, "%5.1f%%", 100.0 * p.fraction);
    if (tty) {
      std::fprintf(stderr, "\r\033[K[%s] %s %s", p.phase.c_str(), pct, p.message.c_str());
      g_progress_line_open = true;
    } else {
      std::fprintf(stderr, "[%s] %s %s\n", p.phase.c_str(), pct, p.message.c_str());
    }
    std::fflush(stderr);
  };
  return ctx;
}

}  // namespace tt::app

int main(int argc, char** argv) {
  using namespace tt::app;
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  // A file OpenCV cannot read becomes one InputError line naming it; OpenCV's own warnings would add more.
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_ERROR);
  CLI::App app{"Turntable Studio: human body scans from a two-camera turntable rig.\n"
               "Tracks the subject's small joint motion with a skinned skeleton and fuses every\n"
               "silhouette into one textured, rigged model (glTF)."};
  app.require_subcommand(1);
  app.set_version_flag("--version", "turntable 0.1.0");
  RunFn selected;
  for (auto& e : registry()) {
    CLI::App* sub = app.add_subcommand(e.name, e.description);
    auto run = std::make_shared<RunFn>();
    *run = e.setup(*sub);
    sub->callback([run, &selected] { selected = *run; });
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  }
  try {
    const int rc = selected ? selected() : 2;
    end_progress();
    return rc;
  } catch (const tt::Cancelled&) {
    end_progress();
    std::fprintf(stderr, "turntable: interrupted\n");
    return 130;
  } catch (const tt::InputError& e) {
    end_progress();
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  } catch (const std::filesystem::filesystem_error& e) {
    // A folder that cannot be made or written (a bad path, a read-only or full disk).
    end_progress();
    std::fprintf(stderr, "error: %s: %s\n", e.path1().string().c_str(), e.code().message().c_str());
    return 2;
  } catch (const std::exception& e) {
    end_progress();
    std::fprintf(stderr, "internal error: %s\n", e.what());
    return 1;
  }
}
