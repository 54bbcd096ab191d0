// End-to-end test of `turntable bench --accuracy`: one still case of the matrix with the masks'
// noise, shortened by --reconstruct-args, writes accuracy.json and accuracy.md with the row's
// figures and the measured noise; a filter that matches no case exits 2.
#include <algorithm>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/util/file_io.hpp"
#include "tests/test_support.hpp"

namespace {

TEST(AccuracyCli, OneNoisyCaseWritesItsRowWithCeilingPartsNoiseAndVerdict) {
  tt::test::TempDir dir;
  const auto r = tt::test::run_cli("bench --accuracy --cases mannequin-a-still-standard --noise masks --out " +
                                   dir.path().string() + " --reconstruct-args \"--iterations 1 --fit-cycles 0 --photo-weight 0\"");
  ASSERT_EQ(r.status, 0) << r.out;
  const nlohmann::json j = tt::read_json(dir / "accuracy.json");
  ASSERT_EQ(j["rows"].size(), 1u);
  const nlohmann::json& row = j["rows"][0];
  EXPECT_EQ(row["case"], "mannequin-a-still-standard-s1-nmasks");
  EXPECT_EQ(row["noise"], "masks");
  EXPECT_EQ(j["noise"], "masks");
  // The capture has the masks' noise and no calibration error; the reconstruction measured it.
  const auto synth = tt::read_json(dir / "captures" / "mannequin-a-still-standard-s1-nmasks.stamp.json").get<std::vector<std::string>>();
  const auto flag = std::find(synth.begin(), synth.end(), "--calib-noise");
  ASSERT_TRUE(flag != synth.end() && flag + 1 != synth.end());
  EXPECT_EQ(flag[1], "0");
  EXPECT_NE(std::find(synth.begin(), synth.end(), "realistic"), synth.end());
  for (const char* k : {"sfs", "refined", "ceiling", "gt_mean_mm", "gt_p90_mm", "mask_noise_px", "seconds", "peak_mb"})
    ASSERT_TRUE(row[k].is_number()) << k << ": " << row.dump();
  // A still case is its own ceiling: the plain SFS of the same subject standing still.
  EXPECT_DOUBLE_EQ(row["ceiling"].get<double>(), row["sfs"].get<double>());
  EXPECT_GT(row["sfs"].get<double>(), 0.85);
  EXPECT_GT(row["mask_noise_px"].get<double>(), 0.3);
  ASSERT_TRUE(row["parts"].is_object());
  for (const char* part : {"hands", "forearms", "upper_arms", "head", "trunk", "legs"})
    EXPECT_TRUE(row["parts"].contains(part)) << part;
  EXPECT_TRUE(row["pass"].is_boolean());
  EXPECT_TRUE(row["fails"].is_array());
  EXPECT_NE(tt::read_file(dir / "accuracy.md").find("mannequin-a-still-standard-s1-nmasks"), std::string::npos);
  EXPECT_NE(r.out.find("cases pass"), std::string::npos) << r.out;
}

TEST(AccuracyCli, AFilterMatchingNoCaseExitsTwo) {
  tt::test::TempDir dir;
  const auto r = tt::test::run_cli("bench --accuracy --cases no-such-case --out " + dir.path().string());
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("--cases"), std::string::npos) << r.out;
}

}  // namespace
