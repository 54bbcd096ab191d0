#include "ui/loop_progress.hpp"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <map>

namespace tt::ui {

namespace {

// The kind of a stage name ("track_2" -> "track").
std::string kind_of(const std::string& stage) {
  const auto u = stage.rfind('_');
  if (u != std::string::npos && u + 1 < stage.size() && std::isdigit(static_cast<unsigned char>(stage[u + 1])))
    return stage.substr(0, u);
  return stage;
}

// Typical seconds per stage kind: the demo capture's report.json timings (`turntable bench
// --studio`, 2 cores), scaled to a 50 s run; only their proportions matter.
double default_seconds(const std::string& kind) {
  static const std::map<std::string, double> s = {{"silhouettes", 0.3}, {"sfs", 0.5},    {"initial_hull", 1.0},
                                                  {"fit", 0.1},         {"skin", 1.1},   {"track", 3.5},
                                                  {"refine", 3.5},      {"final", 16.1}, {"texture", 1.4},
                                                  {"evaluate", 1.7}};
  const auto it = s.find(kind);
  return it == s.end() ? 1.0 : it->second;
}

double number_or(const nlohmann::json& j, const char* key, double fallback) {
  return j.is_object() && j.contains(key) && j[key].is_number() ? j[key].get<double>() : fallback;
}

// A stage's seconds in report.json's timing_s, -1 when it has none.
double reported_seconds(const std::string& stage, const nlohmann::json& timing) {
  const std::string kind = kind_of(stage);
  if (kind == "track" || kind == "refine") {
    const int k = std::atoi(stage.c_str() + kind.size() + 1);
    const nlohmann::json it = timing.value("iterations", nlohmann::json::array());
    return k >= 1 && k <= static_cast<int>(it.size()) ? number_or(it[static_cast<size_t>(k - 1)], kind.c_str(), -1) : -1;
  }
  if (kind == "texture") {
    const double t = number_or(timing, "texture", -1);
    return t < 0 ? -1 : t + number_or(timing, "export", 0);
  }
  static const std::map<std::string, std::string> key = {
      {"silhouettes", "segment"}, {"sfs", "sfs_hull"}, {"initial_hull", "initial_hull"}, {"fit", "fit"},
      {"skin", "skin"},           {"final", "final_track"}};
  const auto it = key.find(kind);
  return it == key.end() ? -1 : number_or(timing, it->second.c_str(), -1);
}

// The stage a report names: the pipeline's, else (a studio step's own work, such as the automatic
// guess) its phase.
const std::string& named_stage(const ProgressInfo& p) { return p.stage.empty() ? p.phase : p.stage; }

}  // namespace

std::vector<StageWeight> stage_weights(const std::vector<std::string>& stages, const nlohmann::json& report) {
  const nlohmann::json timing = report.is_object() ? report.value("timing_s", nlohmann::json::object()) : nlohmann::json::object();
  std::vector<StageWeight> out;
  double reported = 0, typical = 0;  // over the stages the report times: how fast this machine is
  for (const auto& s : stages) {
    const double r = reported_seconds(s, timing);
    out.push_back({s, r});
    if (r >= 0) reported += r, typical += default_seconds(kind_of(s));
  }
  const double speed = typical > 0 && reported > 0 ? reported / typical : 1.0;
  for (auto& w : out)
    w.seconds = std::max(0.05, w.seconds >= 0 ? w.seconds : speed * default_seconds(kind_of(w.stage)));
  return out;
}

LoopProgress::LoopProgress(std::vector<StageWeight> stages) : stages_(std::move(stages)) {
  for (const auto& s : stages_) {
    start_.push_back(total_);
    total_ += s.seconds;
  }
}

std::string LoopProgress::stage() const { return cursor_ >= 0 ? stages_[static_cast<size_t>(cursor_)].stage : ""; }

int LoopProgress::stage_of(const ProgressInfo& p) const {
  const std::string& name = named_stage(p);
  for (int i = std::max(0, cursor_); i < static_cast<int>(stages_.size()); ++i)
    if (stages_[static_cast<size_t>(i)].stage == name) return i;
  return cursor_;
}

double LoopProgress::own_fraction(const ProgressInfo& p) const {
  // These stages report a fraction of their own work; the others report shares of the whole run.
  const std::string cur = stage();
  const bool own = named_stage(p) == cur &&
                   (cur == "silhouettes" || cur == "sfs" || cur == "fit" || cur == "skin");
  return own ? std::clamp(p.fraction, 0.0, 1.0) : -1;
}

void LoopProgress::enter(int index, double elapsed_s) {
  if (cursor_ >= 0) {
    for (int i = cursor_; i < index; ++i) finished_expected_s_ += stages_[static_cast<size_t>(i)].seconds;
    finished_actual_s_ += elapsed_s - entered_s_;
  }
  cursor_ = index;
  entered_s_ = elapsed_s;
  local_ = 0;
}

double LoopProgress::update(const ProgressInfo& p, double elapsed_s) {
  if (p.phase == "done") return best_ = 1.0;
  if (const int i = stage_of(p); i > cursor_) enter(i, elapsed_s);
  if (cursor_ < 0 || total_ <= 0) return best_;
  // How fast the finished stages went against their typical times scales the time-based advance.
  const double speed = finished_expected_s_ > 0 ? std::clamp(finished_actual_s_ / finished_expected_s_, 0.2, 20.0) : 1.0;
  const StageWeight& s = stages_[static_cast<size_t>(cursor_)];
  const double by_time = std::min(0.9, (elapsed_s - entered_s_) / (speed * s.seconds));
  local_ = std::max({local_, by_time, own_fraction(p)});
  const double f = (start_[static_cast<size_t>(cursor_)] + local_ * s.seconds) / total_;
  best_ = std::max(best_, std::min(f, 0.995));
  return best_;
}

}  // namespace tt::ui
