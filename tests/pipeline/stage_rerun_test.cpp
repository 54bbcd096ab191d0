// The stages of reconstruct(), in-process on a small synthetic capture: a rerun reuses every
// stage, a changed setting reruns exactly the stages that read it and those downstream of them,
// a stage runs alone, and the dry run (plan_reconstruct) says beforehand what a run will rerun.
#include <algorithm>
#include <functional>
#include <memory>
#include <mutex>
#include <set>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/pipeline/reconstruct.hpp"
#include "core/pipeline/settings.hpp"
#include "core/pipeline/stage_plan.hpp"
#include "core/synth/synth.hpp"
#include "core/util/error.hpp"
#include "core/util/file_io.hpp"
#include "core/util/job.hpp"
#include "tests/test_support.hpp"

namespace pl = tt::pipeline;
using nlohmann::json;

namespace {

class StageRuns : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = std::make_unique<tt::test::TempDir>();
    tt::synth::SynthOptions o;
    o.frames = 6;
    o.step_deg = 60;
    o.width = 320;
    o.height = 240;
    tt::synth::generate(o, capture(), {});
  }
  static void TearDownTestSuite() { dir_.reset(); }
  static tt::test::fs::path capture() { return dir_->path() / "capture"; }

  /// A small, fast configuration of the method.
  static pl::ProjectSettings base() {
    pl::ProjectSettings s;
    s.iterations = 1;
    s.voxel_mm = 12;
    s.fit_cycles = 1;
    s.model_triangles = 6000;
    return s;
  }
  static json run(const std::string& project, const pl::ProjectSettings& s, const std::string& until = {}) {
    const pl::Project p = pl::create_project(dir_->path() / project, capture(), s);
    pl::ReconstructOptions o;
    o.settings = s;
    o.texture = false;
    if (!until.empty()) {
      o.until = until;
      o.force = {until};
    }
    return pl::reconstruct(p, o, {});
  }
  static std::set<std::string> ran(const json& r) {
    const auto v = r.contains("ran") ? r["ran"] : r["ran_steps"];
    return v.get<std::set<std::string>>();
  }
  /// The recorded stages that read the setting, and every stage downstream of them.
  static std::set<std::string> reading(const pl::ProjectSettings& s, const std::string& setting) {
    const pl::SettingDef* d = pl::find_setting(setting);
    std::set<std::string> out;
    for (const auto& stage : pl::stage_names(s)) {
      const std::string kind = stage.rfind("track_", 0) == 0 ? "track" : stage.rfind("refine_", 0) == 0 ? "refine" : stage;
      if (std::find(d->stages.begin(), d->stages.end(), kind) == d->stages.end()) continue;
      out.insert(stage);
      for (const auto& x : pl::downstream_stages(s, stage)) out.insert(x);
    }
    for (const char* always : {"silhouettes", "evaluate", "texture"}) out.erase(always);
    return out;
  }

  /// The project as the command line reopens it (project.json's settings), without a texture.
  static pl::ReconstructOptions reopened(const pl::Project& p) {
    pl::ReconstructOptions o;
    o.settings = p.settings;
    o.texture = false;
    return o;
  }
  /// The stages the dry run says a run of the reopened project would run.
  static std::set<std::string> planned(const std::string& project, const std::string& until = {}) {
    const pl::Project p = pl::open_project(dir_->path() / project);
    pl::ReconstructOptions o = reopened(p);
    if (!until.empty()) {
      o.until = until;
      o.force = {until};
    }
    std::set<std::string> out;
    for (const auto& st : pl::plan_reconstruct(p, o))
      if (st.action == pl::StagePlan::Action::kRun) out.insert(st.stage);
    return out;
  }
  /// Edits one setting in project.json by hand.
  static void edit_project_json(const std::string& project, const std::string& setting, const json& value) {
    const auto file = dir_->path() / project / "project.json";
    json j = tt::read_json(file);
    j["settings"][setting] = value;
    tt::write_json_atomic(file, j);
  }

  static std::unique_ptr<tt::test::TempDir> dir_;
};
std::unique_ptr<tt::test::TempDir> StageRuns::dir_;

TEST_F(StageRuns, ARerunReusesEveryStage) {
  const json first = run("same", base());
  EXPECT_EQ(ran(first), std::set<std::string>({"sfs", "initial_hull", "fit", "skin", "track_1", "refine_1", "final"}));
  const json again = run("same", base());
  EXPECT_TRUE(ran(again).empty()) << again["ran_steps"].dump();
  EXPECT_EQ(again["heldout_jaccard"]["refined"], first["heldout_jaccard"]["refined"]);
}

// Every report of a run names the stage it comes from, in the run's order (what the studio's
// whole-job bar follows, ui/loop_progress.hpp).
TEST_F(StageRuns, EveryReportNamesItsStage) {
  const pl::ProjectSettings s = base();
  const pl::Project p = pl::create_project(dir_->path() / "reports", capture(), s);
  pl::ReconstructOptions o;
  o.settings = s;
  o.texture = false;
  std::mutex m;
  std::vector<std::string> order;
  int unnamed = 0;
  tt::JobContext ctx;
  ctx.on_progress = [&](const tt::ProgressInfo& r) {
    std::lock_guard<std::mutex> g(m);
    if (r.phase == "done") return;
    if (r.stage.empty()) ++unnamed;
    else if (order.empty() || order.back() != r.stage) order.push_back(r.stage);
  };
  pl::reconstruct(p, o, ctx);
  EXPECT_EQ(unnamed, 0);
  const std::vector<std::string> names = pl::stage_names(s);
  size_t at = 0;
  for (const auto& st : order) {
    const auto it = std::find(names.begin() + static_cast<long>(at), names.end(), st);
    ASSERT_NE(it, names.end()) << st << " out of order or unknown";
    at = static_cast<size_t>(it - names.begin());
  }
  for (const char* st : {"sfs", "initial_hull", "track_1", "refine_1", "final", "evaluate"})
    EXPECT_NE(std::find(order.begin(), order.end(), st), order.end()) << st << " did not report";
}

TEST_F(StageRuns, AChangedSettingRerunsExactlyTheStagesThatReadIt) {
  run("changed", base());
  struct Change {
    const char* setting;
    std::function<void(pl::ProjectSettings&)> apply;
  };
  const std::vector<Change> changes = {
      {"photo_weight", [](pl::ProjectSettings& s) { s.photo_weight = 0; }},
      {"outlier_views", [](pl::ProjectSettings& s) { s.outlier_views = 1; }},
      {"first_track_grown", [](pl::ProjectSettings& s) { s.first_track_grown = false; }},
      {"init_coverage", [](pl::ProjectSettings& s) { s.init_coverage = 0.5; }},
  };
  for (const auto& c : changes) {
    pl::ProjectSettings s = base();
    c.apply(s);
    const json r = run("changed", s);
    EXPECT_EQ(ran(r), reading(s, c.setting)) << c.setting << ": ran " << r["ran_steps"].dump();
    run("changed", base());  // back to the base results (all stages reran here are rerun again)
  }
  // The reading sets are what the table says: a tracking setting leaves the hulls alone.
  EXPECT_EQ(reading(base(), "photo_weight"), std::set<std::string>({"final"}));
  EXPECT_EQ(reading(base(), "outlier_views"), std::set<std::string>({"refine_1", "final"}));
}

TEST_F(StageRuns, AnEditedMaskRerunsEverythingFromTheSilhouettesOn) {
  tt::test::TempDir copy;
  const tt::test::fs::path cap = copy / "capture";
  tt::test::fs::copy(capture(), cap, tt::test::fs::copy_options::recursive);
  auto run_on = [&](const pl::ProjectSettings& s) {
    pl::ReconstructOptions o;
    o.settings = s;
    o.texture = false;
    return pl::reconstruct(pl::create_project(copy / "proj", cap, s), o, {});
  };
  run_on(base());
  // Paint part of one mask out, as an operator correcting a segmentation would.
  const auto mask = cap / "masks" / "L" / "0002.png";
  cv::Mat m = cv::imread(mask.string(), cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(m.empty());
  cv::rectangle(m, {0, 0, m.cols, m.rows / 3}, cv::Scalar(0), cv::FILLED);
  ASSERT_TRUE(cv::imwrite(mask.string(), m));
  const json r = run_on(base());
  EXPECT_EQ(ran(r), std::set<std::string>({"sfs", "initial_hull", "fit", "skin", "track_1", "refine_1", "final"})) << r["ran_steps"].dump();
}

TEST_F(StageRuns, TheIterationCountIsInEveryRefinementsKey) {
  pl::ProjectSettings two = base();
  two.iterations = 2;
  run("iterations", two);
  // One iteration after two: the first tracking is the same, the first refinement (whose growth
  // and skinned carving depend on how many iterations there are) is not.
  const json one = run("iterations", base());
  const auto r = ran(one);
  EXPECT_EQ(r.count("track_1"), 0u) << one["ran_steps"].dump();
  EXPECT_EQ(r.count("refine_1"), 1u) << one["ran_steps"].dump();
  EXPECT_EQ(r.count("final"), 1u);
}

// The dry run computes every key as the run would and runs nothing: after project.json is
// edited by hand (or an output removed, or the skeleton edited), it names exactly the stages the
// next run of the reopened project reruns.
TEST_F(StageRuns, TheDryRunSaysWhatTheNextRunReruns) {
  pl::create_project(dir_->path() / "dry", capture(), base());
  EXPECT_EQ(planned("dry").size(), 7u);  // nothing ran yet: every keyed stage would run
  run("dry", base());
  EXPECT_TRUE(planned("dry").empty());
  const auto rerun = [&] {
    const pl::Project p = pl::open_project(dir_->path() / "dry");
    return ran(pl::reconstruct(p, reopened(p), {}));
  };
  struct Edit {
    const char* what;
    std::function<void()> apply;
    std::set<std::string> expected;
  };
  const std::vector<Edit> edits = {
      {"outlier_views", [] { edit_project_json("dry", "outlier_views", 1); }, {"refine_1", "final"}},
      {"photo_weight", [] { edit_project_json("dry", "photo_weight", 0.0); }, {"final"}},
      {"an output removed", [] { tt::test::fs::remove(dir_->path() / "dry/iter_01/refine.json"); }, {"refine_1"}},
      {"the skeleton edited", [] {
         const auto file = dir_->path() / "dry/skeleton.json";
         pl::PlacedSkeleton placed = pl::load_placed_skeleton(file);
         placed.pose[0] += 0.01;
         placed.source = "edited";
         pl::save_placed_skeleton(file, placed);
       }, {"skin", "track_1", "refine_1", "final"}},
  };
  for (const auto& e : edits) {
    e.apply();
    const std::set<std::string> want = planned("dry");
    EXPECT_EQ(want, e.expected) << e.what;
    EXPECT_EQ(rerun(), want) << e.what;
    EXPECT_TRUE(planned("dry").empty()) << e.what << ": after the run";
  }
  // The plan writes nothing.
  const auto before = tt::read_file(dir_->path() / "dry/steps.json");
  edit_project_json("dry", "outlier_views", 2);
  planned("dry");
  EXPECT_EQ(tt::read_file(dir_->path() / "dry/steps.json"), before);
}

TEST_F(StageRuns, AStageRunsAlone) {
  run("alone", base());
  EXPECT_EQ(planned("alone", "skin"), std::set<std::string>({"skin"}));
  const json r = run("alone", base(), "skin");
  EXPECT_EQ(r["stage"], "skin");
  EXPECT_EQ(ran(r), std::set<std::string>({"skin"}));
  EXPECT_EQ(r["reused"].get<std::set<std::string>>(), std::set<std::string>({"sfs", "initial_hull", "fit"}));
  // Unknown stage names and invalid settings are input errors.
  EXPECT_THROW(run("alone", base(), "skinning"), tt::InputError);
  pl::ProjectSettings bad = base();
  bad.voxel_mm = 0;
  EXPECT_THROW(run("alone", bad), tt::InputError);
}

}  // namespace
