// The whole run's fraction for pipeline jobs (ui/loop_progress.hpp), fed reports shaped like the
// pipeline's: each stage's phase restarts its own fraction, the bar does not.
#include <gtest/gtest.h>

#include "ui/loop_progress.hpp"

namespace {

using tt::ProgressInfo;
using tt::ui::LoopProgress;
using tt::ui::StageWeight;

std::vector<StageWeight> two_iterations() {
  return {{"silhouettes", 1}, {"sfs", 1},      {"initial_hull", 2}, {"fit", 1},    {"skin", 2},
          {"track_1", 3},     {"refine_1", 4}, {"track_2", 3},      {"refine_2", 4}, {"final", 10},
          {"texture", 4},     {"evaluate", 2}};  // 37 s in all
}

struct Step {
  double t;
  ProgressInfo p;
  const char* stage;  // where the report must put the cursor
};

TEST(LoopProgress, ReportsOfEveryStageMakeOneRisingBar) {
  LoopProgress lp(two_iterations());
  // Reports as reconstruct() sends them: each names its stage; a phase such as "hull" recurs in
  // several stages (plain SFS, the initial hull's windows, every refinement's pieces).
  const Step steps[] = {
      {0.0, {0.0, "segment", "silhouettes", "silhouettes"}, "silhouettes"},
      {0.5, {0.5, "silhouettes", "camera L", "silhouettes"}, "silhouettes"},
      {1.0, {0.0, "hull", "working volume", "sfs"}, "sfs"},
      {1.5, {1.0, "hull", "12000 vertices", "sfs"}, "sfs"},
      {2.0, {0.0, "hull", "working volume", "initial_hull"}, "initial_hull"},
      {2.5, {1.0, "hull", "8000 vertices", "initial_hull"}, "initial_hull"},
      {3.0, {0.0, "hull", "working volume", "initial_hull"}, "initial_hull"},
      {4.0, {0.0, "fit", "guessing joints", "fit"}, "fit"},
      {5.0, {0.3, "skin", "factorising", "skin"}, "skin"},
      {7.0, {0.0, "track", "iteration 1: fast", "track_1"}, "track_1"},
      {9.0, {0.2, "track", "iteration 1: level 1", "track_1"}, "track_1"},
      {10.0, {0.2, "refine", "iteration 1", "refine_1"}, "refine_1"},
      {11.0, {0.5, "hull", "surface cells", "refine_1"}, "refine_1"},
      {12.0, {0.6, "refine", "silhouette fit round 2", "refine_1"}, "refine_1"},
      {14.0, {0.5, "track", "iteration 2, grown silhouettes: x", "track_2"}, "track_2"},
      {17.0, {0.7, "refine", "iteration 2", "refine_2"}, "refine_2"},
      {21.0, {0.9, "refine", "silhouette fit 1/2", "final"}, "final"},
      {25.0, {0.92, "track", "final model: level 1", "final"}, "final"},
      {31.0, {0.95, "texture", "baking", "texture"}, "texture"},
      {33.0, {0.5, "export", "texture: view 2", "texture"}, "texture"},
      {35.0, {0.98, "eval", "held-out Jaccard", "evaluate"}, "evaluate"},
  };
  double last = 0;
  for (const Step& s : steps) {
    const double f = lp.update(s.p, s.t);
    EXPECT_EQ(lp.stage(), s.stage) << s.t << " " << s.p.phase << " " << s.p.message;
    EXPECT_GE(f, last) << s.t;
    EXPECT_LT(f, 1.0) << s.t;
    last = f;
  }
  // On a run that goes at the typical speed the bar is about the time's share.
  EXPECT_NEAR(lp.update({0.98, "eval", "", "evaluate"}, 35.0), 35.0 / 37.0, 0.05);
  EXPECT_DOUBLE_EQ(lp.update({1.0, "done", ""}, 36.0), 1.0);
}

TEST(LoopProgress, AStageStartsAtItsShareAndItsOwnFractionMovesWithinIt) {
  LoopProgress lp(two_iterations());
  lp.update({0.0, "segment", "", "silhouettes"}, 0);
  lp.update({0.0, "hull", "", "sfs"}, 1);
  EXPECT_NEAR(lp.update({0.5, "hull", "surface cells", "sfs"}, 1.0), 1.5 / 37, 1e-9);  // half of plain SFS
  // A report of a stage further on jumps over what was not reported (reused in the project).
  EXPECT_NEAR(lp.update({0.0, "track", "iteration 1: fast", "track_1"}, 1.2), 7.0 / 37, 1e-9);
}

TEST(LoopProgress, AQuietStageAdvancesWithItsTypicalTimeUpTo90Percent) {
  LoopProgress lp(two_iterations());
  // The stages before the final step take 2 s instead of their typical 21 s: a fast machine,
  // whose quiet stages advance 5 times faster than typical (the limit of the speed-up).
  lp.update({0.0, "segment", "", "silhouettes"}, 0);
  lp.update({0.0, "track", "iteration 1: fast", "track_1"}, 1.0);
  const ProgressInfo final_fit{0.9, "refine", "silhouette fit 1/2", "final"};
  const double at_start = lp.update(final_fit, 2.0);
  EXPECT_EQ(lp.stage(), "final");
  EXPECT_NEAR(at_start, 21.0 / 37, 1e-9);
  // The same report again later (the jobs panel asks every frame): the stage moves on by time.
  EXPECT_NEAR(lp.update(final_fit, 3.0), (21.0 + 0.5 * 10) / 37, 1e-9);  // 1 s of 10 / 5
  const double much_later = lp.update(final_fit, 500.0);
  EXPECT_NEAR(much_later, (21.0 + 0.9 * 10) / 37, 1e-9);  // never past 90% of the stage's share
  EXPECT_EQ(lp.update({0.0, "made-up phase", "x"}, 501.0), much_later);  // unknown reports keep it
}

TEST(LoopProgress, TheCursorNeverGoesBack) {
  LoopProgress lp(two_iterations());
  lp.update({0.0, "track", "iteration 2: fast", "track_2"}, 0);
  const double f = lp.update({0.0, "segment", "silhouettes", "silhouettes"}, 1);  // an earlier stage
  EXPECT_EQ(lp.stage(), "track_2");
  EXPECT_NEAR(f, (14.0 + 1) / 37, 1e-9);  // track_2's start, and one of its 3 typical seconds
}

TEST(LoopProgress, AReportWithoutAStageNamesItByItsPhase) {
  // The studio's automatic guess: the initial hull through the pipeline, then the fit's own reports.
  LoopProgress lp({{"initial_hull", 2}, {"fit", 2}});
  lp.update({0.5, "hull", "surface cells", "initial_hull"}, 0.5);
  EXPECT_EQ(lp.stage(), "initial_hull");
  EXPECT_NEAR(lp.update({0.5, "fit", "inverse kinematics"}, 2.0), (2 + 0.5 * 2) / 4.0, 1e-9);
  EXPECT_EQ(lp.stage(), "fit");
}

TEST(StageWeights, FromTheProjectsLastReportElseTypicalTimesScaledToIt) {
  const auto report = nlohmann::json::parse(R"({"timing_s": {"segment": 2.0, "sfs_hull": 1.0, "skin": 10.0,
      "final_track": 40.0, "texture": 6.0, "export": 1.0, "iterations": [{"track": 8.0, "refine": 9.0}]}})");
  const auto w = tt::ui::stage_weights({"silhouettes", "skin", "track_1", "refine_1", "track_2", "final", "texture", "evaluate"}, report);
  ASSERT_EQ(w.size(), 8u);
  EXPECT_DOUBLE_EQ(w[0].seconds, 2.0);
  EXPECT_DOUBLE_EQ(w[1].seconds, 10.0);
  EXPECT_DOUBLE_EQ(w[2].seconds, 8.0);
  EXPECT_DOUBLE_EQ(w[3].seconds, 9.0);
  EXPECT_DOUBLE_EQ(w[5].seconds, 40.0);
  EXPECT_DOUBLE_EQ(w[6].seconds, 7.0);  // texture and export
  // track_2 and evaluate are not in the report: typical times, as much slower as the report is.
  const auto typical = tt::ui::stage_weights({"track_2", "evaluate"}, nlohmann::json());
  const auto known = tt::ui::stage_weights({"silhouettes", "skin", "track_1", "refine_1", "final", "texture"}, nlohmann::json());
  double typical_known = 0;
  for (const auto& k : known) typical_known += k.seconds;
  const double slower = (2.0 + 10.0 + 8.0 + 9.0 + 40.0 + 7.0) / typical_known;
  EXPECT_NEAR(w[4].seconds, typical[0].seconds * slower, 1e-9);
  EXPECT_NEAR(w[7].seconds, typical[1].seconds * slower, 1e-9);
}

}  // namespace
