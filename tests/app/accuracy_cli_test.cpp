// End-to-end test of `turntable bench --accuracy`: one still case of the matrix, shortened by
// --reconstruct-args, writes accuracy.json and accuracy.md with the row's figures; a filter
// that matches no case exits 2.
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/util/file_io.hpp"
#include "tests/test_support.hpp"

namespace {

TEST(AccuracyCli, OneCaseWritesItsRowWithCeilingPartsAndVerdict) {
  tt::test::TempDir dir;
  const auto r = tt::test::run_cli("bench --accuracy --cases mannequin-a-still-standard --out " + dir.path().string() +
                                   " --reconstruct-args \"--iterations 1 --fit-cycles 0 --photo-weight 0\"");
  ASSERT_EQ(r.status, 0) << r.out;
  const nlohmann::json j = tt::read_json(dir / "accuracy.json");
  ASSERT_EQ(j["rows"].size(), 1u);
  const nlohmann::json& row = j["rows"][0];
  EXPECT_EQ(row["case"], "mannequin-a-still-standard-s1");
  for (const char* k : {"sfs", "refined", "ceiling", "gt_mean_mm", "gt_p90_mm", "seconds", "peak_mb"})
    ASSERT_TRUE(row[k].is_number()) << k << ": " << row.dump();
  // A still case is its own ceiling: the plain SFS of the same subject standing still.
  EXPECT_DOUBLE_EQ(row["ceiling"].get<double>(), row["sfs"].get<double>());
  EXPECT_GT(row["sfs"].get<double>(), 0.9);
  ASSERT_TRUE(row["parts"].is_object());
  for (const char* part : {"hands", "forearms", "upper_arms", "head", "trunk", "legs"})
    EXPECT_TRUE(row["parts"].contains(part)) << part;
  EXPECT_TRUE(row["pass"].is_boolean());
  EXPECT_TRUE(row["fails"].is_array());
  EXPECT_NE(tt::read_file(dir / "accuracy.md").find("mannequin-a-still-standard-s1"), std::string::npos);
  EXPECT_NE(r.out.find("cases pass"), std::string::npos) << r.out;
}

TEST(AccuracyCli, AFilterMatchingNoCaseExitsTwo) {
  tt::test::TempDir dir;
  const auto r = tt::test::run_cli("bench --accuracy --cases no-such-case --out " + dir.path().string());
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("--cases"), std::string::npos) << r.out;
}

}  // namespace
