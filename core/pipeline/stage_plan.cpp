#include "core/pipeline/stage_plan.hpp"

#include <algorithm>
#include <cstdint>

#include "core/pipeline/settings.hpp"
#include "core/pipeline/stage_log.hpp"
#include "core/util/error.hpp"
#include "core/util/file_io.hpp"

namespace tt::pipeline {

using nlohmann::json;

StageSpec stage_spec(const Project& p, const ProjectSettings& s, const std::string& stage, bool subject_moved) {
  const std::string kind = stage_kind(stage);
  if (kind == "track" || kind == "refine") {
    const int k = std::stoi(stage.substr(kind.size() + 1));
    const fs::path dir = p.iteration_dir(k);
    if (kind == "track")
      return {kind, {{"iteration", k}}, {k == 1 ? "skin" : "refine_" + std::to_string(k - 1), "silhouettes"},
              {dir / "poses.json", dir / "energy.json"}};
    return {kind, {{"iteration", k}, {"subject_moved", subject_moved}}, {"track_" + std::to_string(k)},
            {dir / "rest.ply", dir / "weights.json", dir / "refine.json"}};
  }
  const fs::path fin = p.path("final"), iter0 = p.iteration_dir(0);
  // The sfs stage first refines the reconstruct cameras' rotations (calibration_fit.hpp).
  if (stage == "sfs") return {kind, {}, {"silhouettes"}, {p.path("sfs_hull.ply"), p.path("calibration.json")}};
  // The initial hull stage also measures the masks' noise against plain SFS (outline_gap.hpp).
  if (stage == "initial_hull") return {kind, {}, {"silhouettes", "sfs"}, {p.path("initial_hull.ply"), p.path("initial_hull.json")}};
  if (stage == "fit") return {kind, {{"subject_moved", subject_moved}}, {"initial_hull"}, {p.path("skeleton.json")}};
  if (stage == "skin") return {kind, {}, {"fit", "initial_hull"}, {iter0 / "rest.ply", iter0 / "weights.json"}};
  if (stage == "final")
    return {kind, {}, {"refine_" + std::to_string(s.iterations)},
            {fin / "poses.json", fin / "energy.json", fin / "rest.ply", fin / "weights.json"}};
  if (stage == "texture") return {kind, {}, {"final"}, {p.path("model.glb")}};
  throw std::logic_error("stage_spec: " + stage + " is not a keyed stage");
}

std::string spec_key(const StageSpec& spec, const ProjectSettings& s, const std::map<std::string, std::string>& keys) {
  std::vector<std::string> in;
  for (const auto& i : spec.inputs) in.push_back(keys.at(i));
  json o = stage_settings(s, spec.kind);
  if (spec.options.is_object()) o.update(spec.options);
  return stage_key(spec.kind, o, in);
}

CheckedSilhouettes checked_silhouettes(const Project& p, const capture::Capture& cap, const JobContext& ctx) {
  CheckedSilhouettes c;
  std::vector<int> frames(cap.frames.size());
  for (size_t t = 0; t < frames.size(); ++t) frames[t] = static_cast<int>(t);
  c.sils = silhouette::load_silhouettes(cap, cap.reconstruct_cameras(), frames, 0.f, {}, ctx);
  c.found = silhouette::check_silhouette_set(cap, c.sils);
  std::string key_text = read_file(p.capture / "capture.json");
  for (int cam : c.found.excluded) key_text += "\nexcluded camera " + cap.cameras[static_cast<size_t>(cam)].name;
  // The silhouettes themselves (a mask painted over, a new clean plate): each one's distance
  // field and crop, FNV-1a over the bytes.
  for (const auto& s : c.sils.items) {
    std::uint64_t h = 1469598103934665603ull;
    const cv::Mat& f = s->sdf();
    for (int y = 0; y < f.rows; ++y) {
      const auto* row = f.ptr<unsigned char>(y);
      for (size_t i = 0; i < f.cols * f.elemSize(); ++i) h = (h ^ row[i]) * 1099511628211ull;
    }
    const cv::Rect r = s->crop();
    key_text += "\n" + std::to_string(h) + " " + std::to_string(r.x) + " " + std::to_string(r.y) + " " +
                std::to_string(r.width) + " " + std::to_string(r.height);
  }
  c.key = hash_text(key_text);
  return c;
}

bool subject_moved(const json& info, double init_coverage) {
  const json& tried = info.at("tried");
  return !tried.empty() && tried[0].value("coverage", 1.0) < init_coverage;
}

std::optional<OperatorSkeleton> operator_skeleton(const Project& p, const ReconstructOptions& o) {
  if (o.skeleton_file) {
    OperatorSkeleton op{load_placed_skeleton(*o.skeleton_file), {}};
    op.placed.source = "edited";
    op.text = placed_skeleton_text(op.placed);
    return op;
  }
  const fs::path file = p.path("skeleton.json");
  if (!fs::exists(file)) return std::nullopt;
  OperatorSkeleton op{load_placed_skeleton(file), read_file(file)};
  if (op.placed.source != "edited") return std::nullopt;
  return op;
}

void check_reconstruct_options(const Project& p, const ReconstructOptions& o) {
  validate_settings(o.settings, p.path("project.json").string());
  const std::vector<std::string> names = stage_names(o.settings);
  for (const auto& n : o.force)
    if (std::find(names.begin(), names.end(), n) == names.end()) input_error("no stage named \"" + n + "\"");
  if (!o.until.empty() && std::find(names.begin(), names.end(), o.until) == names.end()) {
    std::string list;
    for (const auto& n : names) list += " " + n;
    input_error("no stage named \"" + o.until + "\" (the stages:" + list + ")");
  }
}

const char* action_name(StagePlan::Action a) {
  switch (a) {
    case StagePlan::Action::kReuse: return "reuse";
    case StagePlan::Action::kRun: return "run";
    case StagePlan::Action::kAlways: return "always";
    case StagePlan::Action::kGiven: return "given";
    case StagePlan::Action::kSkip: return "skip";
  }
  return "?";
}

namespace {

using Action = StagePlan::Action;

/// A keyed stage's plan: reused only when the run would reuse it (StageLog::fresh).
StagePlan plan_keyed(const Project& p, const ReconstructOptions& o, const json& steps, const std::string& name,
                     const StageSpec& spec, const std::map<std::string, std::string>& keys) {
  StagePlan sp{name, Action::kRun, "", "", steps.value(name, "")};
  for (const auto& i : spec.inputs)
    if (!keys.count(i)) {
      sp.reason = "its input " + i + " must run first (its key depends on what that run finds)";
      return sp;
    }
  sp.key = spec_key(spec, o.settings, keys);
  const auto missing = std::find_if(spec.outputs.begin(), spec.outputs.end(), [](const fs::path& f) { return !fs::exists(f); });
  if (!o.reuse) sp.reason = "--no-reuse";
  else if (o.force.count(name)) sp.reason = "run alone (--stage)";
  else if (sp.recorded_key.empty()) sp.reason = "never ran";
  else if (sp.recorded_key != sp.key) {
    const auto changed = std::find_if(spec.inputs.begin(), spec.inputs.end(), [&](const std::string& i) {
      return steps.contains(i) && steps.value(i, "") != keys.at(i);
    });
    const bool unrecorded = std::any_of(spec.inputs.begin(), spec.inputs.end(), [&](const std::string& i) { return !steps.contains(i); });
    sp.reason = changed != spec.inputs.end() ? "its input " + *changed + " changed"
                : unrecorded            ? "a setting it reads or the capture changed"
                                        : "a setting it reads changed";
  } else if (missing != spec.outputs.end()) {
    sp.reason = "missing " + fs::relative(*missing, p.root).string();
  } else {
    sp.action = Action::kReuse;
  }
  return sp;
}

}  // namespace

std::vector<StagePlan> plan_reconstruct(const Project& p, const ReconstructOptions& o, const JobContext& ctx,
                                        const std::string* silhouettes_key) {
  check_reconstruct_options(p, o);
  const ProjectSettings& S = o.settings;
  const fs::path steps_file = p.path("steps.json");
  json steps = fs::exists(steps_file) ? read_json(steps_file) : json::object();
  if (!steps.is_object()) steps = json::object();
  std::map<std::string, std::string> keys;
  std::optional<bool> moved;  // known once the initial hull is known to be reused
  const std::optional<OperatorSkeleton> op = operator_skeleton(p, o);
  std::vector<StagePlan> plan;
  bool past_until = false;
  for (const auto& name : stage_names(S)) {
    StagePlan sp{name, Action::kAlways, "", "", recorded_key(steps, name)};
    if (past_until) {
      sp.action = Action::kSkip;
      sp.reason = "after --stage " + o.until;
    } else if (name == "silhouettes") {
      sp.key = silhouettes_key ? *silhouettes_key : checked_silhouettes(p, capture::read_capture(p.capture), ctx).key;
      sp.reason = "not recorded: the capture's masks are read every run";
    } else if (name == "evaluate") {
      sp.reason = "not recorded: report.json is written every run";
    } else if (name == "fit" && op) {
      sp.action = Action::kGiven;
      sp.key = hash_text(op->text);
      sp.reason = "the operator's skeleton (source \"edited\") stands for the fit";
    } else if (name == "final" && S.iterations == 0) {
      sp.key = keys.at("skin");
      sp.reason = "no iterations: the skinned model is the final one";
    } else if (name == "texture" && !o.texture) {
      sp.action = Action::kSkip;
      sp.reason = "--no-texture";
    } else if ((stage_kind(name) == "refine" || name == "fit") && !moved) {
      sp = plan_keyed(p, o, steps, name, stage_spec(p, S, name, false), {});
      sp.reason = "its key reads initial_hull's finding (whether the subject moved), known once initial_hull has run";
    } else {
      sp = plan_keyed(p, o, steps, name, stage_spec(p, S, name, moved.value_or(false)), keys);
      if (name == "initial_hull" && sp.action == Action::kReuse)
        moved = subject_moved(read_json(p.path("initial_hull.json")), S.init_coverage);
    }
    if (!sp.key.empty()) keys[name] = sp.key;
    if (name == o.until) past_until = true;
    plan.push_back(sp);
  }
  return plan;
}

json plan_json(const Project& p, const std::vector<StagePlan>& plan) {
  json stages = json::array(), run = json::array(), reuse = json::array();
  for (const auto& s : plan) {
    stages.push_back({{"stage", s.stage}, {"action", action_name(s.action)}, {"reason", s.reason},
                      {"key", s.key.empty() ? json(nullptr) : json(s.key)},
                      {"recorded_key", s.recorded_key.empty() ? json(nullptr) : json(s.recorded_key)}});
    if (s.action == StagePlan::Action::kRun) run.push_back(s.stage);
    if (s.action == StagePlan::Action::kReuse) reuse.push_back(s.stage);
  }
  return {{"project", p.root.string()}, {"capture", p.capture.string()}, {"stages", stages}, {"run", run}, {"reuse", reuse}};
}

}  // namespace tt::pipeline
