// The skeleton's source (issue 24, item 1), headless: an edit marks it "edited", undo back to
// the fit is "auto" again, and the loop uses the operator's placement only when it was edited;
// an edit undone leaves the loop's result identical to an untouched run's.
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/test_support.hpp"
#include "tests/ui/demo_fixture.hpp"
#include "ui/host.hpp"
#include "ui/studio.hpp"

namespace {

namespace fs = std::filesystem;

nlohmann::json read(const fs::path& p) {
  std::ifstream f(p);
  return nlohmann::json::parse(f);
}

// The loop, quick: no tracking iterations or final fits on a coarse grid.
std::string quick_loop() {
  return "set_setting iterations 0\nset_setting fit_cycles 0\nset_setting voxel_mm 12\n"
         "start_job loop\nwait_job 600000\nassert_job_state done\n";
}

std::string drag_elbow() { return "move_mode lengths\nselect_joint radius_l\ndrag_joint_image L 12 -8\n"; }

TEST(StudioSkeletonSource, EditMarksEditedUndoIsAutoAndOnlyAnEditReachesTheLoop) {
  tt::test::TempDir dir;
  setenv("XDG_CONFIG_HOME", (dir / "config").c_str(), 1);
  const auto untouched = tt::test::make_demo(dir / "untouched");
  const auto undone = tt::test::make_demo(dir / "undone");
  auto host = tt::ui::create_headless_host(960, 640);
  tt::ui::Studio studio(*host);
  const auto r = tt::test::run_script(studio, *host,
                                      "open " + untouched.project.string() + "\n" + quick_loop() +
                                      "assert_source auto\n"
                                      "open " + undone.project.string() + "\n"
                                      "assert_source auto\n" + drag_elbow() +
                                      "assert_source edited\n"
                                      "undo\n"
                                      "assert_source auto\n" + quick_loop() +
                                      "assert_source auto\n");
  ASSERT_FALSE(r.failed) << r.error << "\n" << r.out;
  const auto a = read(untouched.project / "report.json"), b = read(undone.project / "report.json");
  EXPECT_EQ(a["skeleton_source"], "auto");
  EXPECT_EQ(b["skeleton_source"], "auto");
  EXPECT_EQ(read(untouched.project / "skeleton.json"), read(undone.project / "skeleton.json"));
  EXPECT_EQ(read(untouched.project / "final/skeleton.json"), read(undone.project / "final/skeleton.json"));
  ASSERT_TRUE(a["heldout_jaccard"]["refined"].is_number()) << a.dump().substr(0, 400);
  EXPECT_EQ(a["heldout_jaccard"].dump(), b["heldout_jaccard"].dump());

  // An edit that stays: the loop takes the placement, says so, and keeps the label. (The elbow's
  // drag changes the arm's lengths; the pelvis's moves the skeleton 15 px off the body in camera
  // L, so the loop asks first, and yes runs it.)
  std::string loop = quick_loop();
  loop.insert(loop.find("wait_job"), "confirm yes\n");
  const auto r2 = tt::test::run_script(studio, *host, drag_elbow() + "select_joint pelvis\ndrag_joint_image L 15 0\n"
                                                      "assert_source edited\n" + loop + "assert_source edited\n");
  ASSERT_FALSE(r2.failed) << r2.error << "\n" << r2.out;
  EXPECT_EQ(read(undone.project / "report.json")["skeleton_source"], "edited");
  EXPECT_NE(read(untouched.project / "final/skeleton.json"), read(undone.project / "final/skeleton.json"));
}

}  // namespace

// A fresh capture (no skeleton yet): opening it starts the initial hull and the automatic guess
// at once; the skeleton appears fitted, labelled "auto", and is saved as the project's.
TEST(StudioSkeletonSource, AFreshCaptureIsFittedAtOnce) {
  tt::test::TempDir dir;
  setenv("XDG_CONFIG_HOME", (dir / "config").c_str(), 1);
  const fs::path cap = dir / "cap";
  const auto s = tt::test::run_cli("synth --frames 6 --size 320x240 --quiet --out " + cap.string());
  ASSERT_EQ(s.status, 0) << s.out;
  auto host = tt::ui::create_headless_host(960, 640);
  tt::ui::Studio studio(*host);
  const auto r = tt::test::run_script(studio, *host, "open " + cap.string() + "\nassert_job_state running\n"
                                                     "wait_job 300000\nassert_job_state done\nassert_source auto\n");
  ASSERT_FALSE(r.failed) << r.error << "\n" << r.out;
  const fs::path project = cap.string() + ".project";
  EXPECT_TRUE(fs::exists(project / "initial_hull.ply"));
  ASSERT_TRUE(fs::exists(project / "skeleton.json"));
  const auto placed = read(project / "skeleton.json");
  EXPECT_EQ(placed["source"], "auto");
  // Fitted: posed to the subject, not the template's zero pose.
  const auto t = studio.editor().current();
  EXPECT_NE(t.pose, t.skeleton.zero_pose());

  // A placement dragged off the body: the loop asks first, and "no" starts nothing.
  const auto r2 = tt::test::run_script(studio, *host, "select_joint pelvis\ndrag_joint_image L 150 0\nassert_source edited\n"
                                                      "start_job loop\nwait_frames 2\n");
  ASSERT_FALSE(r2.failed) << r2.error << "\n" << r2.out;
  ASSERT_NE(studio.question(), nullptr);
  EXPECT_NE(studio.question()->find("outside the silhouettes"), std::string::npos) << *studio.question();
  EXPECT_TRUE(studio.answer(false));
  EXPECT_EQ(studio.jobs().status().name, "fit");  // the loop did not start
}
