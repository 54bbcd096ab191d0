// `turntable calibrate` end to end: OpenCV's sample photos give an intrinsics file that a
// capture can name, the stereo pair list gives the baseline, and bad input exits 2 naming it.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "core/capture/intrinsics_file.hpp"
#include "tests/test_support.hpp"

namespace {
std::string sample(const std::string& name) { return (tt::test::shared_data() / "opencv_calib" / name).string(); }
/// The words joined by spaces (a command line).
std::string words(const std::vector<std::string>& w) {
  std::string s;
  for (const auto& x : w) {
    if (!s.empty()) s.push_back(' ');
    s.append(x);
  }
  return s;
}
}  // namespace

TEST(CalibrateCli, IntrinsicsAndStereoOfTheOpenCvSample) {
  TT_REQUIRE_SHARED("opencv_calib/stereo_calib.xml");
  tt::test::TempDir tmp;
  std::vector<std::string> args = {"calibrate", "intrinsics"};
  for (int i : {1, 2, 3, 4, 5, 6, 7, 8, 9, 11, 12, 13, 14})
    args.push_back(sample((i < 10 ? "left0" : "left") + std::to_string(i) + ".jpg"));
  for (const char* a : {"--board", "9x6", "--square", "0.025", "--json", "--quiet", "--out"}) args.push_back(a);
  args.push_back((tmp / "left.yml").string());
  const auto r = tt::test::run_cli(words(args));
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_LT(j.at("rms_px").get<double>(), 0.5);
  EXPECT_EQ(j.at("views").size(), 13u);
  EXPECT_NEAR(j.at("K")[0][0].get<double>(), 536.0, 5.4);
  tt::capture::Camera cam;
  tt::capture::read_intrinsics_file(tmp / "left.yml", cam);
  EXPECT_NEAR(cam.K(0, 0), j.at("K")[0][0].get<double>(), 1e-6);

  const std::string left = (tmp / "left.yml").string();
  const auto s = tt::test::run_cli(words({"calibrate", "stereo", "--pairs", sample("stereo_calib.xml"), "--left-intrinsics",
                                          left, "--right-intrinsics", left, "--json", "--quiet", "--out",
                                          (tmp / "stereo.yml").string()}));
  ASSERT_EQ(s.status, 0) << s.out;
  const auto js = nlohmann::json::parse(s.out);
  EXPECT_NEAR(js.at("baseline_m").get<double>(), 0.084, 0.005);
  EXPECT_TRUE(std::filesystem::exists(tmp / "stereo.yml"));
}

TEST(CalibrateCli, BadInputExitsTwoNamingIt) {
  tt::test::TempDir tmp;
  const std::string shot = (tt::test::source_dir() / "docs/screenshots/studio.png").string();
  const auto none = tt::test::run_cli(words({"calibrate", "intrinsics", shot, "--quiet", "--out", (tmp / "x.yml").string()}));
  EXPECT_EQ(none.status, 2) << none.out;
  EXPECT_NE(none.out.find("studio.png: no 9x6 chessboard found"), std::string::npos) << none.out;
  EXPECT_FALSE(std::filesystem::exists(tmp / "x.yml"));
  const auto size = tt::test::run_cli(words({"calibrate", "intrinsics", "--board", "9by6", "--out", "x.yml", shot}));
  EXPECT_EQ(size.status, 2);
  EXPECT_NE(size.out.find("9by6"), std::string::npos) << size.out;
  const auto sub = tt::test::run_cli("calibrate");
  EXPECT_EQ(sub.status, 2) << sub.out;
}
