// Mask painting in the studio (issue 23, item 6), headless: a disc painted, undone, painted again
// and a stroke erased in a camera view are saved to masks/ exactly; a camera without masks gets
// its segmentation written first; the next reconstruct reruns from the silhouettes on.
#include <cmath>
#include <sstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/capture/capture.hpp"
#include "core/pipeline/reconstruct.hpp"
#include "core/silhouette/capture_silhouettes.hpp"
#include "tests/test_support.hpp"
#include "tests/fronto_capture.hpp"
#include "tests/ui/demo_fixture.hpp"
#include "ui/host.hpp"
#include "ui/mask_editor.hpp"
#include "ui/script.hpp"
#include "ui/studio.hpp"

namespace {

namespace fs = std::filesystem;
namespace pl = tt::pipeline;
using tt::test::run_script;

// Sets or clears every pixel whose centre lies within r of a-b (the points are the ones the
// studio painted through, printed in full, so that no pixel on the brush's edge is in doubt).
void expect_capsule(cv::Mat& m, const Eigen::Vector2d& a, const Eigen::Vector2d& b, double r, bool erase) {
  const Eigen::Vector2d d = b - a;
  for (int y = 0; y < m.rows; ++y)
    for (int x = 0; x < m.cols; ++x) {
      const Eigen::Vector2d p(x, y);
      const double s = d.squaredNorm() > 0 ? std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0.0;
      if ((p - (a + s * d)).squaredNorm() <= r * r) m.at<std::uint8_t>(y, x) = erase ? 0 : 255;
    }
}

// A stroke as the script printed it: "stroke CAM paint|erase radius R through U V U V ...".
struct Stroke {
  bool erase = false;
  double radius = 0;
  std::vector<Eigen::Vector2d> points;
};
std::vector<Stroke> strokes(const std::string& out) {
  std::vector<Stroke> v;
  std::istringstream in(out);
  for (std::string line; std::getline(in, line);) {
    std::istringstream w(line);
    std::string word, cam, kind, through;
    Stroke s;
    if (!(w >> word >> cam >> kind >> through >> s.radius >> through) || word != "stroke") continue;
    s.erase = kind == "erase";
    for (double u, vv; w >> u >> vv;) s.points.emplace_back(u, vv);
    v.push_back(s);
  }
  return v;
}

// Applies a printed stroke to an expected mask: the capsules between its points.
void apply(cv::Mat& m, const Stroke& s) {
  for (size_t i = 0; i < s.points.size(); ++i) expect_capsule(m, s.points[i ? i - 1 : 0], s.points[i], s.radius, s.erase);
}

// The line of `turntable reconstruct PROJECT --plan` for a stage ("  reuse   silhouettes ..."),
// or everything it printed when there is none.
std::string plan_line(const fs::path& project, const std::string& stage) {
  const auto r = tt::test::run_cli("reconstruct " + project.string() + " --plan --quiet");
  std::istringstream in(r.out);
  for (std::string line; std::getline(in, line);) {
    std::istringstream words(line);
    std::string action, name;
    if (words >> action >> name && name == stage) return line;
  }
  return r.out;
}

TEST(MaskEditor, StrokesUndoRedoAndDirty) {
  tt::ui::MaskEditor e(cv::Mat::zeros(40, 50, CV_8UC1));
  EXPECT_FALSE(e.dirty());
  e.begin_stroke(false, 3);
  e.stroke_to({10, 10});
  e.stroke_to({30, 10});
  e.end_stroke();
  EXPECT_TRUE(e.dirty());
  EXPECT_EQ(e.mask().at<std::uint8_t>(13, 20), 255);  // 3 px below the segment's middle
  EXPECT_EQ(e.mask().at<std::uint8_t>(14, 20), 0);
  EXPECT_EQ(e.mask().at<std::uint8_t>(10, 33), 255);  // the round cap
  EXPECT_EQ(e.mask().at<std::uint8_t>(10, 34), 0);
  const int painted = cv::countNonZero(e.mask());
  e.begin_stroke(true, 2);
  e.stroke_to({20, 10});
  e.end_stroke();
  EXPECT_EQ(e.mask().at<std::uint8_t>(10, 20), 0);
  ASSERT_TRUE(e.undo());
  EXPECT_EQ(cv::countNonZero(e.mask()), painted);
  ASSERT_TRUE(e.undo());
  EXPECT_EQ(cv::countNonZero(e.mask()), 0);
  EXPECT_FALSE(e.dirty());  // back to the loaded mask
  EXPECT_FALSE(e.undo());
  ASSERT_TRUE(e.redo());
  ASSERT_TRUE(e.redo());
  EXPECT_FALSE(e.redo());
  EXPECT_EQ(e.mask().at<std::uint8_t>(10, 20), 0);
  e.mark_saved();
  EXPECT_FALSE(e.dirty());
  e.undo();
  EXPECT_TRUE(e.dirty());
}

TEST(StudioMasks, PaintUndoPaintEraseSaveWritesTheMaskExactly) {
  tt::test::TempDir dir;
  setenv("XDG_CONFIG_HOME", (dir / "config").c_str(), 1);
  const auto demo = tt::test::make_demo(dir.path());
  // The silhouettes (always read afresh) and the plain hull once, so that a plan can reuse the hull.
  pl::ReconstructOptions o;
  o.settings = pl::open_project(demo.project).settings;
  o.until = "sfs";
  pl::reconstruct(pl::open_project(demo.project), o, {});
  EXPECT_NE(plan_line(demo.project, "sfs").find("reuse"), std::string::npos) << plan_line(demo.project, "sfs");
  const fs::path png = demo.capture / "masks" / "L" / "0001.png";
  cv::Mat expected = cv::imread(png.string(), cv::IMREAD_GRAYSCALE) >= 128;
  ASSERT_FALSE(expected.empty());
  std::vector<Stroke> made;
  const fs::path shot = tt::test::output_dir() / "ui_mask_paint.png";
  {
    auto host = tt::ui::create_headless_host(1280, 800);
    tt::ui::Studio studio(*host);
    const auto r = run_script(studio, *host,
                              "open " + demo.capture.string() + "\n"
                              "frame 1\n"
                              "mask_mode L\n"
                              "brush 9.5\n"
                              "paint L 40.37 30.61\n"
                              "print_mask L\n"
                              "mask_undo\n"
                              "print_mask L\n"
                              "paint L 250.37 40.61\n"
                              "key ]\n"
                              "erase L 150.3 110.2 175.6 118.9\n"
                              "print_mask L\n"
                              "close_window\n"  // unsaved edits: it asks, and No keeps them
                              "confirm no\n"
                              "screenshot " + shot.string() + "\n"
                              "mask_save\n"
                              "print_mask L\n"
                              "print_stale\n");
    ASSERT_FALSE(r.failed) << r.error << "\n" << r.out;
    EXPECT_NE(r.out.find("asked: 1 edited mask(s) are not saved"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("undo no, redo yes"), std::string::npos) << r.out;       // after the undo
    EXPECT_NE(r.out.find("unsaved, undo yes, redo no, brush 12 px"), std::string::npos) << r.out;  // ] grew 9.5 to 12
    EXPECT_NE(r.out.find("saved 1 edited mask(s)"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("px, saved, undo yes, redo no, brush 12 px"), std::string::npos) << r.out;
    made = strokes(r.out);
    EXPECT_NE(r.out.find("stale"), std::string::npos);
    EXPECT_NE(r.out.substr(r.out.find("stale")).find("loop"), std::string::npos) << r.out;
    EXPECT_EQ(studio.unsaved_masks(), 0);
  }
  // The first disc was undone; the second painted with radius 9.5, the stroke erased with radius
  // 12, each where the mouse went (within a screen pixel of the script's points).
  ASSERT_EQ(made.size(), 3u);
  EXPECT_LT((made[1].points.front() - Eigen::Vector2d(250.37, 40.61)).norm(), 1.5);
  EXPECT_LT((made[2].points.back() - Eigen::Vector2d(175.6, 118.9)).norm(), 1.5);
  EXPECT_EQ(made[1].radius, 9.5);
  EXPECT_EQ(made[2].radius, 12);
  EXPECT_TRUE(made[2].erase);
  cv::Mat undone = expected.clone();
  apply(undone, made[0]);
  apply(expected, made[1]);
  apply(expected, made[2]);
  const cv::Mat saved = cv::imread(png.string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(saved.type(), CV_8UC1);
  ASSERT_EQ(saved.size(), expected.size());
  EXPECT_EQ(cv::countNonZero(saved != expected), 0);
  EXPECT_GT(cv::countNonZero(undone & ~saved), 200);  // the undone disc is not in the file
  for (const auto& f : fs::directory_iterator(png.parent_path())) EXPECT_EQ(f.path().extension(), ".png") << f.path();
  // The silhouettes stage's key hashes every mask: the next run starts from the silhouettes on.
  const std::string line = plan_line(demo.project, "sfs");
  EXPECT_NE(line.find("run"), std::string::npos) << line;
  EXPECT_EQ(line.find("reuse"), std::string::npos) << line;
}

// A keyed capture without masks: two cameras, three frames, a dark figure on blue.
tt::capture::Capture keyed_capture(const fs::path& root) {
  const tt::capture::Capture cap = tt::test::fronto_capture(root, {"L", "R"}, 320, 240, 300, 3);
  for (int c = 0; c < 2; ++c)
    for (int t = 0; t < 3; ++t) {
      cv::Mat img(240, 320, CV_8UC3, cv::Scalar(200, 95, 30));
      cv::rectangle(img, cv::Rect(130 + 5 * t, 40, 60, 150), cv::Scalar(40, 40, 170), cv::FILLED);
      cv::circle(img, {160 + 5 * t, 28}, 16, cv::Scalar(90, 120, 200), cv::FILLED);
      tt::capture::write_image(cap, c, t, img);
    }
  return tt::capture::read_capture(root);
}

TEST(StudioMasks, ACameraWithoutMasksGetsItsSegmentationWrittenFirst) {
  tt::test::TempDir dir;
  setenv("XDG_CONFIG_HOME", (dir / "config").c_str(), 1);
  const tt::capture::Capture cap = keyed_capture(dir / "cap");
  std::vector<cv::Mat> seg;
  for (int t = 0; t < 3; ++t) seg.push_back(tt::silhouette::camera_mask(cap, 0, t));
  auto host = tt::ui::create_headless_host(1024, 700);
  tt::ui::Studio studio(*host);
  const auto r = run_script(studio, *host,
                            "open " + cap.root.string() + "\n"
                            "frame 1\n"
                            "mask_mode L\n"
                            "brush 6\n"
                            "paint L 40.5 200.5 60.5 200.5\n"
                            "mask_save\n");
  ASSERT_FALSE(r.failed) << r.error << "\n" << r.out;
  ASSERT_TRUE(cap.has_masks(0));
  EXPECT_FALSE(fs::exists(cap.root / "masks" / "R"));  // the other camera is untouched
  cv::Mat painted = seg[1].clone();
  const auto made = strokes(r.out);
  ASSERT_EQ(made.size(), 1u) << r.out;
  apply(painted, made[0]);
  for (int t = 0; t < 3; ++t) {
    const cv::Mat m = cap.load_mask(0, t);
    EXPECT_EQ(cv::countNonZero(m != (t == 1 ? painted : seg[static_cast<size_t>(t)])), 0) << "frame " << t;
  }
  EXPECT_NE(studio.messages().size(), 0u);
  bool said = false;
  for (const auto& m : studio.messages()) said = said || m.find("segmentation of 3 frame(s) of camera L") != std::string::npos;
  EXPECT_TRUE(said);
}

}  // namespace

// Stopped by a signal with an unsaved edit (SIGTERM at logout calls Studio::terminate): the edit
// is kept in the project, the next open offers it back unsaved (undo returns to the file's mask),
// Save writes it; a second stop and No discard the kept edit.
TEST(StudioMasks, UnsavedEditsSurviveASignalAndComeBackOnTheNextOpen) {
  tt::test::TempDir dir;
  setenv("XDG_CONFIG_HOME", (dir / "config").c_str(), 1);
  const auto demo = tt::test::make_demo(dir.path());
  const fs::path png = demo.capture / "masks" / "L" / "0001.png";
  const cv::Mat before = cv::imread(png.string(), cv::IMREAD_GRAYSCALE);
  cv::Mat painted;
  const std::string paint = "open " + demo.project.string() + "\nframe 1\nmask_mode L\nbrush 9.5\npaint L 40.37 30.61\n";
  {
    auto host = tt::ui::create_headless_host(1280, 800);
    tt::ui::Studio studio(*host);
    const auto r = run_script(studio, *host, paint);
    ASSERT_FALSE(r.failed) << r.error << "\n" << r.out;
    studio.set_frame(1);
    painted = studio.find_mask_edit(0, 1)->mask().clone();
    studio.terminate();
  }
  const fs::path kept = demo.project / "recovery" / "masks" / "L" / "0001.png";
  ASSERT_TRUE(fs::exists(kept));
  EXPECT_EQ(cv::countNonZero(cv::imread(png.string(), cv::IMREAD_GRAYSCALE) != before), 0) << "masks/ untouched";
  {
    auto host = tt::ui::create_headless_host(1280, 800);
    tt::ui::Studio studio(*host);
    const auto r = run_script(studio, *host, "open " + demo.project.string() + "\nconfirm yes\nframe 1\nprint_mask L\n");
    ASSERT_FALSE(r.failed) << r.error << "\n" << r.out;
    EXPECT_NE(r.out.find("asked: 1 edited mask(s) were not saved when the studio was stopped"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("unsaved, undo yes"), std::string::npos) << r.out;
    EXPECT_EQ(studio.unsaved_masks(), 1);
    EXPECT_EQ(cv::countNonZero(studio.find_mask_edit(0, 1)->mask() != painted), 0);
    EXPECT_FALSE(fs::exists(kept)) << "restored: no longer kept";
    ASSERT_TRUE(studio.save_masks());
  }
  EXPECT_EQ(cv::countNonZero((cv::imread(png.string(), cv::IMREAD_GRAYSCALE) >= 128) != painted), 0);
  // Kept once more, then discarded.
  {
    auto host = tt::ui::create_headless_host(1280, 800);
    tt::ui::Studio studio(*host);
    const auto r = run_script(studio, *host, paint);
    ASSERT_FALSE(r.failed) << r.error << "\n" << r.out;
    studio.terminate();
  }
  ASSERT_TRUE(fs::exists(kept));
  auto host = tt::ui::create_headless_host(1280, 800);
  tt::ui::Studio studio(*host);
  const auto r = run_script(studio, *host, "open " + demo.project.string() + "\nconfirm no\n");
  ASSERT_FALSE(r.failed) << r.error << "\n" << r.out;
  EXPECT_EQ(studio.unsaved_masks(), 0);
  EXPECT_FALSE(fs::exists(demo.project / "recovery"));
}
