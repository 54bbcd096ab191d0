#pragma once
// The whole run's fraction for a studio job that runs pipeline stages (issue 24, item 6). The
// pipeline's reports carry fractions of their own phase ("hull" 0..1 for every hull it carves,
// "track" over one iteration, ...), which restart at every stage. This maps them onto one bar:
// each stage to run has a share of it (its typical seconds), each report names its stage
// (ProgressInfo::stage; the cursor only moves forward) and, where that stage's own fraction is
// known, how far it is; a stage without its own fraction advances with its typical time (scaled
// by how fast the finished stages went), up to 90% of its share.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/util/job.hpp"

namespace tt::ui {

struct StageWeight {
  std::string stage;  // the pipeline's stage name: silhouettes, sfs, initial_hull, fit, skin,
                      // track_K, refine_K, final, texture, evaluate
  double seconds = 1;  // its typical duration: its share of the bar
};

/// Typical durations of `stages`: this project's last report.json timings (`timing_s`) where it
/// has them, else the demo capture's proportions (30 frames, 2 views at 800x600).
std::vector<StageWeight> stage_weights(const std::vector<std::string>& stages, const nlohmann::json& report);

class LoopProgress {
 public:
  /// `stages`: those the run computes, in order (reused ones left out: they take no time).
  explicit LoopProgress(std::vector<StageWeight> stages);
  /// A report at `elapsed_s` since the job started (or the last one again, to advance a stage
  /// without reports of its own): the whole run's fraction, never decreasing, below 1 until "done".
  double update(const ProgressInfo& p, double elapsed_s);
  /// The stage the run is in ("" before the first report names one).
  std::string stage() const;

 private:
  int stage_of(const ProgressInfo& p) const;      // index >= cursor_ the report belongs to
  double own_fraction(const ProgressInfo& p) const;  // the stage's own fraction, -1 when unknown
  void enter(int index, double elapsed_s);
  std::vector<StageWeight> stages_;
  std::vector<double> start_;  // the share of the bar before each stage
  double total_ = 0;
  int cursor_ = -1;
  double entered_s_ = 0, local_ = 0, done_ = 0, best_ = 0;
  double finished_expected_s_ = 0, finished_actual_s_ = 0;
};

}  // namespace tt::ui
