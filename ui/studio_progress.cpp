// The jobs panel's whole-job progress (issue 24, item 6): which stages a studio step computes.
#include <algorithm>
#include <filesystem>
#include <memory>

#include "core/pipeline/reconstruct.hpp"
#include "ui/loop_progress.hpp"
#include "ui/studio.hpp"

namespace tt::ui {

namespace {

// The pipeline stage a studio step runs alone ("" for steps that are not one stage).
std::string stage_of_step(const std::string& step, int iterations) {
  if (step == "segment") return "silhouettes";
  if (step == "hull") return "initial_hull";
  if (step == "refine") {
    std::string s("refine_");
    s += std::to_string(std::max(1, iterations));
    return s;
  }
  for (const char* s : {"sfs", "skin", "final", "texture", "evaluate"})
    if (step == s) return s;
  return "";
}

}  // namespace

ProgressMap Studio::job_progress(const std::string& step) const {
  if (!project_) return {};
  std::vector<std::string> stages;
  const std::vector<std::string> all = pipeline::stage_names(project_->settings);
  const std::vector<std::string>& planned = plan_run_.empty() ? all : plan_run_;
  const std::string target = stage_of_step(step, project_->settings.iterations);
  if (step == "loop") {
    stages = planned;
  } else if (step == "fit") {
    if (!std::filesystem::exists(project_->path("initial_hull.ply"))) stages.push_back("initial_hull");
    stages.push_back("fit");
  } else if (!target.empty()) {
    // The stale stages before it run first; the stage itself always runs (it is forced).
    const auto end = std::find(all.begin(), all.end(), target);
    for (auto it = all.begin(); it != end; ++it)
      if (std::find(planned.begin(), planned.end(), *it) != planned.end()) stages.push_back(*it);
    stages.push_back(target);
  } else {
    return {};
  }
  auto lp = std::make_shared<LoopProgress>(stage_weights(stages, report_));
  return [lp](const ProgressInfo& p, double elapsed_s) { return lp->update(p, elapsed_s); };
}

}  // namespace tt::ui
