#include "core/pipeline/reconstruct.hpp"

#include <algorithm>
#include <chrono>
#include <functional>

#include "core/pipeline/method_stages.hpp"
#include "core/pipeline/settings.hpp"
#include "core/pipeline/stage_plan.hpp"
#include "core/pipeline/stages.hpp"
#include "core/util/file_io.hpp"

namespace tt::pipeline {

using nlohmann::json;

std::vector<std::string> stage_names(const ProjectSettings& s) {
  std::vector<std::string> v = {"silhouettes", "sfs", "initial_hull", "fit", "skin"};
  for (int k = 1; k <= s.iterations; ++k) {
    v.push_back("track_" + std::to_string(k));
    v.push_back("refine_" + std::to_string(k));
  }
  for (const char* n : {"final", "texture", "evaluate"}) v.push_back(n);
  return v;
}

std::vector<std::string> downstream_stages(const ProjectSettings& s, const std::string& stage) {
  const std::vector<std::string> all = stage_names(s);
  const auto it = std::find(all.begin(), all.end(), stage);
  if (it == all.end()) return {};
  if (stage == "texture") return {};         // nothing reads the glTF
  return {it + 1, all.end()};
}

std::string stage_kind(const std::string& stage) {
  for (const char* k : {"track", "refine"})
    if (stage.rfind(std::string(k) + "_", 0) == 0) return k;
  return stage;
}

json reconstruct(const Project& project, const ReconstructOptions& options, const JobContext& ctx,
                 const SnapshotFn& on_snapshot) {
  const auto t0 = std::chrono::steady_clock::now();
  check_reconstruct_options(project, options);
  remove_stale_temporaries(project.root);  // what a killed run was writing
  // Every report of a stage names it (ProgressInfo::stage), so that a caller can map the stages'
  // own fractions onto the whole run without reading their phases and messages.
  std::string running;
  JobContext staged = ctx;
  if (ctx.on_progress)
    staged.on_progress = [&ctx, &running](const ProgressInfo& p) {
      ProgressInfo q = p;
      if (q.stage.empty()) q.stage = running;
      ctx.on_progress(q);
    };
  RunState r(project, options, staged, on_snapshot);
  r.report["capture"] = project.capture.string();
  r.report["settings"] = settings_to_json(r.S);
  std::vector<std::pair<std::string, std::function<void()>>> plan = {
      {"silhouettes", [&] { stage_silhouettes(r); }}, {"sfs", [&] { stage_sfs(r); }},
      {"initial_hull", [&] { stage_initial_hull(r); }}, {"fit", [&] { stage_fit(r); }}, {"skin", [&] { stage_skin(r); }}};
  for (int k = 1; k <= r.S.iterations; ++k) {
    plan.push_back({"track_" + std::to_string(k), [&r, k] { stage_track(r, k); }});
    plan.push_back({"refine_" + std::to_string(k), [&r, k] { stage_refine(r, k); }});
  }
  plan.push_back({"final", [&] { stage_final(r); }});
  plan.push_back({"texture", [&] { stage_texture(r); }});
  plan.push_back({"evaluate", [&] { stage_evaluate(r); }});
  for (const auto& [name, run] : plan) {
    ctx.check_stop();
    running = name;
    run();
    if (name == options.until && name != "evaluate") {
      ctx.report(1.0, "done", "");
      return {{"stage", name}, {"ran", r.log.ran()}, {"reused", r.log.reused()},
              {"warnings", r.report.value("warnings", json::array())}};
    }
  }
  r.timing["iterations"] = r.iteration_timing;
  r.timing["total"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.report["timing_s"] = r.timing;
  r.report["reused_steps"] = r.log.reused();
  r.report["ran_steps"] = r.log.ran();
  write_json_atomic(project.path("report.json"), r.report);
  write_report_plots(project, r.report);
  ctx.report(1.0, "done", "");
  return r.report;
}

}  // namespace tt::pipeline
