#pragma once
// A small demo capture and project for the studio tests: a box figure skinned rigidly to the
// default skeleton, three cameras (two reconstruct, one holdout) around a rotating turntable,
// rendered with the core renderer. The project holds the figure as its final model with poses
// that differ slightly from the captured ones, so every overlay colour appears.
#include <filesystem>
#include <string>

#include "core/body/skinning.hpp"

namespace tt::ui {
class Studio;
class Host;
}  // namespace tt::ui

namespace tt::test {

/// What a studio script printed, and whether (and why) it failed.
struct ScriptRun {
  std::string out;
  bool failed = false;
  std::string error;
};

/// Runs a script (ui/script.hpp) in `studio`, one step per frame, until it ends.
ScriptRun run_script(ui::Studio& studio, ui::Host& host, const std::string& script);

struct DemoPaths {
  std::filesystem::path capture, project;
};

/// The box figure on a skeleton (one box per bone longer than 2 cm; weight 1 to its bone).
body::SkinnedModel box_figure(const body::Skeleton& s);

/// Writes the capture into `dir`/capture and its project into `dir`/capture.project.
/// `optimizer`: the project's tracking optimiser ("powell", the paper's, runs for minutes: a
/// job that is still running when a test cancels it).
DemoPaths make_demo(const std::filesystem::path& dir, int frames = 6, int width = 320, int height = 240,
                    const std::string& optimizer = "fast");

}  // namespace tt::test
