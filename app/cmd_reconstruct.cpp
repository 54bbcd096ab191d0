// turntable reconstruct CAPTURE|PROJECT: the whole method, headless (or, with --plan, which
// of its stages a run would reuse and which it would run).
#include <cstdio>
#include <iostream>
#include <map>
#include <string>

#include "app/command.hpp"
#include "core/pipeline/reconstruct.hpp"
#include "core/pipeline/settings.hpp"
#include "core/pipeline/stage_plan.hpp"
#include "core/util/error.hpp"

namespace {
namespace pl = tt::pipeline;

struct Args {
  std::string capture, out, skeleton, stage;
  std::map<std::string, std::string> values;  // settings given as options (by setting name)
  std::map<std::string, bool> flags;          // settings given as flags
  bool no_texture = false, no_reuse = false, json = false, quiet = false, plan = false;
};

/// One option or flag per setting of the table (settings.hpp), with its help, range and default.
void add_setting_options(CLI::App& sub, Args& a) {
  const pl::ProjectSettings defaults;
  for (const auto& d : pl::setting_defs()) {
    if (d.kind == pl::SettingDef::Kind::kBool) {
      sub.add_flag("--" + d.flag, a.flags[d.name], d.help);
      continue;
    }
    std::string help = d.help;
    if (d.kind == pl::SettingDef::Kind::kChoice) {
      help += " (";
      for (size_t i = 0; i < d.choices.size(); ++i) help += (i ? " | " : "") + d.choices[i];
      help += ")";
    }
    const std::string def = d.get(defaults).is_string() ? d.get(defaults).get<std::string>() : d.get(defaults).dump();
    sub.add_option("--" + d.flag, a.values[d.name], help)
        ->type_name(d.kind == pl::SettingDef::Kind::kInt ? "INT" : d.kind == pl::SettingDef::Kind::kReal ? "FLOAT" : "TEXT")
        ->default_str(def);
  }
}

/// The settings: `s` (an existing project's, or the defaults) overridden by what was given
/// (validated against the table: exit 2).
pl::ProjectSettings settings_of(const CLI::App& sub, const Args& a, pl::ProjectSettings s) {
  const pl::ProjectSettings defaults;
  for (const auto& d : pl::setting_defs()) {
    if (sub.count("--" + d.flag) == 0) continue;
    if (d.kind == pl::SettingDef::Kind::kBool) pl::set_setting(s, d, !d.get(defaults).get<bool>(), "--" + d.flag);
    else pl::set_setting_text(s, d, a.values.at(d.name), "--" + d.flag);
  }
  return s;
}

/// --plan: one line a stage (what a run would do with it, and why), then the stages that would run.
int print_plan(const pl::Project& project, const pl::ReconstructOptions& o, bool as_json, bool quiet) {
  const auto plan = pl::plan_reconstruct(project, o, tt::app::cli_job(quiet));
  tt::app::end_progress();
  const nlohmann::json j = pl::plan_json(project, plan);
  if (as_json) {
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::cout << "project " << project.root.string() << (pl::is_project_dir(project.root) ? "" : " (not made yet)") << "\n";
  for (const auto& s : plan) {
    char line[64];
    std::snprintf(line, sizeof line, "  %-7s %-13s", pl::action_name(s.action), s.stage.c_str());
    std::string text = line + (s.reason.empty() ? "" : "  " + s.reason);
    text.erase(text.find_last_not_of(' ') + 1);
    std::cout << text << "\n";
  }
  std::cout << j["reuse"].size() << " stage(s) reused, " << j["run"].size() << " would run:";
  for (const auto& n : j["run"]) std::cout << " " << n.get<std::string>();
  std::cout << "\n";
  return 0;
}

tt::app::Registrar reg(
    "reconstruct", "Run the whole method on a capture: initial hull, skeleton fit, skinning, tracking and refinement iterations, texture, glTF; report.json",
    [](CLI::App& sub) -> tt::app::RunFn {
      auto a = std::make_shared<Args>();
      sub.add_option("capture", a->capture, "Capture folder, or a project folder (its capture)")->required();
      sub.add_option("--out", a->out, "Project folder (default: <capture>.project next to the capture, or the project given); an existing project keeps its settings except those given here");
      sub.add_option("--skeleton", a->skeleton, "A placed skeleton (skeleton.json as the studio saves it) instead of the automatic fit");
      add_setting_options(sub, *a);
      sub.add_option("--stage", a->stage,
                     "Run this stage alone: the stages before it are reused (or run when stale), it is recomputed, "
                     "the ones after it are left stale. Stages: silhouettes sfs initial_hull fit skin track_K "
                     "refine_K (K = 1..iterations) final texture evaluate");
      sub.add_flag("--no-texture", a->no_texture, "Skip texture baking and glTF export");
      sub.add_flag("--no-reuse", a->no_reuse, "Recompute every stage even when its inputs are unchanged");
      sub.add_flag("--plan", a->plan,
                   "Run nothing and write nothing: print which stages a run with these options would reuse and "
                   "which it would run, and why (each stage's key against steps.json)");
      sub.add_flag("--json", a->json, "Print report.json (with --plan: the plan) on standard output");
      sub.add_flag("-q,--quiet", a->quiet, "No progress output");
      return [a, &sub] {
        namespace fs = std::filesystem;
        // A project folder given in the capture's place stands for its capture and itself.
        const bool given_project = pl::is_project_dir(a->capture);
        const fs::path capture = given_project ? pl::open_project(a->capture).capture : fs::path(a->capture);
        const fs::path dir = !a->out.empty() ? fs::path(a->out) : given_project ? fs::path(a->capture) : pl::default_project_dir(capture);
        const pl::ProjectSettings s = settings_of(sub, *a, pl::is_project_dir(dir) ? pl::open_project(dir).settings : pl::ProjectSettings{});
        // The plan writes nothing, not even project.json.
        const auto project = a->plan ? pl::Project{fs::absolute(dir), fs::weakly_canonical(fs::absolute(capture)), s}
                                     : pl::create_project(dir, capture, s);
        tt::pipeline::ReconstructOptions o;
        o.settings = s;
        if (!a->skeleton.empty()) o.skeleton_file = a->skeleton;
        o.texture = !a->no_texture;
        o.reuse = !a->no_reuse;
        if (!a->stage.empty()) {
          o.until = a->stage;
          o.force = {a->stage};
        }
        if (a->plan) return print_plan(project, o, a->json, a->quiet);
        const auto report = tt::pipeline::reconstruct(project, o, tt::app::cli_job(a->quiet));
        tt::app::end_progress();
        if (a->json || report.contains("stage")) {
          for (const auto& w : report.value("warnings", nlohmann::json::array())) std::cerr << "warning: " << w.get<std::string>() << "\n";
          std::cout << report.dump(2) << "\n";
        } else {
          const auto& h = report["heldout_jaccard"];
          std::cout << "project " << project.root.string() << "\n";
          for (const auto& w : report.value("warnings", nlohmann::json::array())) std::cout << "warning: " << w.get<std::string>() << "\n";
          std::cout << "  quality: " << report.value("quality", std::string("unknown"))
                    << (report["quality"] == "poor" ? " (the model does not explain its own silhouettes; see the warning)" : "")
                    << "\n";
          if (h["refined"].is_number())
            std::cout << "  held-out Jaccard: SFS " << h["sfs"].get<double>() << "  initial " << h["initial"].get<double>()
                      << "  refined " << h["refined"].get<double>() << "\n";
          else
            std::cout << "  held-out Jaccard: none (" << h.value("reason", "") << ")\n";
          if (report.contains("ground_truth")) {
            const auto& d = report["ground_truth"]["distance_mm"];
            std::cout << "  ground truth -> model mean distance (area-weighted): SFS " << d["sfs"]["gt_to_model"]["mean"].get<double>()
                      << " mm, refined " << d["refined"]["gt_to_model"]["mean"].get<double>() << " mm\n";
          }
          if (const auto c = report.value("calibration", nlohmann::json::object()); c.value("applied", false))
            std::cout << "  calibration: the reconstruct cameras turned to fit the silhouettes (the legs' outline gap "
                      << c.value("gap_before_px", 0.0) << " -> " << c.value("gap_after_px", 0.0) << " px; calibration.json)\n";
          const auto& m = report["model"];
          std::cout << "  model: " << m["vertices"] << " vertices, " << m["triangles"] << " triangles, "
                    << (m["closed"].get<bool>() && m["manifold"].get<bool>() ? "closed 2-manifold" : "NOT closed/manifold")
                    << ", " << m["components"] << " component(s)\n";
          std::cout << "  total time: " << report["timing_s"]["total"].get<double>() << " s\n";
        }
        return 0;
      };
    });

tt::app::Registrar reg_eval(
    "eval", "Evaluate a project's final model or a mesh (table frame, frame 0) against a capture: held-out Jaccard, ground-truth distance (JSON)",
    [](CLI::App& sub) -> tt::app::RunFn {
      auto target = std::make_shared<std::string>();
      auto capture = std::make_shared<std::string>();
      sub.add_option("model", *target, "Project folder or mesh (.ply)")->required();
      sub.add_option("capture", *capture, "Capture folder")->required();
      return [target, capture] {
        std::cout << tt::pipeline::evaluate_path(*target, *capture, tt::app::cli_job(true)).dump(2) << "\n";
        return 0;
      };
    });
}  // namespace
