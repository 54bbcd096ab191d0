// `turntable segment` on a keyed capture with a dark strip along the bottom border and, in one
// frame, a separate blob: one line per camera names what was dropped and in which frames, and
// --json lists every dropped region.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "core/capture/capture.hpp"
#include "tests/fronto_capture.hpp"
#include "tests/test_support.hpp"

namespace {

namespace fs = std::filesystem;

fs::path strip_capture(const fs::path& root) {
  const tt::capture::Capture cap = tt::test::fronto_capture(root, {"L"}, 320, 240, 300, 3);
  for (int t = 0; t < 3; ++t) {
    cv::Mat img(240, 320, CV_8UC3, cv::Scalar(200, 95, 30));
    img(cv::Rect(0, 232, 320, 8)).setTo(cv::Scalar(30, 30, 30));                        // the strip
    cv::rectangle(img, cv::Rect(130, 40, 60, 192), cv::Scalar(40, 40, 170), cv::FILLED);  // stands on it
    if (t == 1) cv::circle(img, {280, 60}, 14, cv::Scalar(40, 40, 170), cv::FILLED);
    tt::capture::write_image(cap, 0, t, img);
  }
  return root;
}

TEST(SegmentCli, OneLinePerCameraSaysWhatWasDroppedAndJsonListsIt) {
  tt::test::TempDir dir;
  const fs::path cap = strip_capture(dir / "cap");
  const auto r = tt::test::run_cli("segment " + cap.string() + " --quiet");
  ASSERT_EQ(r.status, 0) << r.out;
  const size_t at = r.out.find("camera L: dropped 3 border strip (bottom) in frames 0000-0002, ");
  ASSERT_NE(at, std::string::npos) << r.out;
  const std::string line = r.out.substr(at, r.out.find('\n', at) - at);
  EXPECT_NE(line.find(" px per frame; 1 small/separate component in frame 0001, "), std::string::npos) << line;
  // The figure stays, give or take the clean-up's few pixels in its corners.
  const cv::Mat m = tt::capture::read_capture(cap).load_mask(0, 1);
  EXPECT_NEAR(cv::countNonZero(m), 60 * 192, 4);
  EXPECT_EQ(cv::countNonZero(m(cv::Rect(0, 232, 320, 8))), 0);
  const auto j = tt::test::run_cli("segment " + cap.string() + " --force --json --quiet");
  ASSERT_EQ(j.status, 0) << j.out;
  const auto doc = nlohmann::json::parse(j.out);
  const auto& dropped = doc["cameras"][0]["dropped"];
  ASSERT_EQ(dropped.size(), 4u) << j.out;
  EXPECT_EQ(dropped[0]["frame"], 0);
  EXPECT_EQ(dropped[0]["reason"], "border strip");
  EXPECT_EQ(dropped[0]["side"], "bottom");
  EXPECT_NEAR(dropped[0]["pixels"].get<int>(), 320 * 8, 8);
  const auto& box = dropped[0]["box"];  // x, y, w, h: the whole bottom, 8 px deep (the corners' fillets aside)
  EXPECT_EQ(box[0], 0);
  EXPECT_EQ(box[2], 320);
  EXPECT_EQ(box[1].get<int>() + box[3].get<int>(), 240);
  EXPECT_LE(box[3].get<int>(), 10);
  EXPECT_EQ(dropped[2]["frame"], 1);
  EXPECT_EQ(dropped[2]["reason"], "small/separate component");
  // Kept with --strip-depth 0: the strip is part of the silhouette again.
  const auto keep = tt::test::run_cli("segment " + cap.string() + " --force --strip-depth 0 --quiet");
  ASSERT_EQ(keep.status, 0) << keep.out;
  EXPECT_NEAR(cv::countNonZero(tt::capture::read_capture(cap).load_mask(0, 0)), 60 * 192 + 320 * 8, 8);
}

}  // namespace
