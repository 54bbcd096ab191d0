#pragma once
// `turntable bench --studio`: the studio's figures of issue 24's acceptance, each run as child
// processes of this executable on the demo capture: the loop as `turntable reconstruct` (wall
// time) against the same loop started in the headless studio by a script (the job's time and the
// frame times while it ran), and the idle studio's CPU share (the finished project open, the
// host waiting for events as a window does). Writes studio_bench.json and studio_bench.md.
#include <filesystem>

#include <nlohmann/json.hpp>

namespace tt::app {

struct StudioBenchArgs {
  std::filesystem::path out;      // folder for the projects, scripts and results
  std::filesystem::path capture;  // the demo capture (30 frames, 800x600)
  int runs = 3;                   // CLI and studio runs, interleaved; the figures are medians
  double idle_s = 10;             // how long the idle studio is measured, per run
  bool json = false;              // print studio_bench.json instead of the table
  nlohmann::json machine;         // what the bench knows of the machine
};

/// Runs the measurements; 0 when they ran (whatever the figures), 1 when a run failed.
int run_studio_bench(const StudioBenchArgs& a);

}  // namespace tt::app
