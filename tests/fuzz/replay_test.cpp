// Every input the fuzz targets keep (their seed corpus in fuzz/corpus/NAME/ and each finding in
// tests/fuzz/NAME/) replayed through the same reader: it succeeds or throws tt::InputError.
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/util/file_io.hpp"
#include "fuzz/readers.hpp"

namespace fs = std::filesystem;

namespace {

struct Target {
  const char* name;
  void (*feed)(std::string_view);
};

const Target kTargets[] = {
    {"capture_json", tt::fuzz::feed_capture_json}, {"asf", tt::fuzz::feed_asf},
    {"amc", tt::fuzz::feed_amc},                   {"ply", tt::fuzz::feed_ply},
    {"obj", tt::fuzz::feed_obj},                   {"project", tt::fuzz::feed_project},
    {"import_views", tt::fuzz::feed_import_views}, {"opencv_views", tt::fuzz::feed_opencv_views},
};

std::vector<fs::path> inputs_of(const std::string& name) {
  std::vector<fs::path> v;
  for (const fs::path& dir : {fs::path(TT_SOURCE_DIR) / "fuzz/corpus" / name, fs::path(TT_SOURCE_DIR) / "tests/fuzz" / name})
    if (fs::is_directory(dir))
      for (const auto& e : fs::directory_iterator(dir))
        if (e.is_regular_file()) v.push_back(e.path());
  return v;
}

}  // namespace

class FuzzReplay : public ::testing::TestWithParam<Target> {};

TEST_P(FuzzReplay, EveryKeptInputIsReadOrAnInputError) {
  const auto inputs = inputs_of(GetParam().name);
  EXPECT_FALSE(inputs.empty()) << "no seed corpus for " << GetParam().name;
  for (const auto& p : inputs) {
    const std::string bytes = tt::read_file(p);
    try {
      GetParam().feed(bytes);
    } catch (const tt::InputError&) {
    } catch (const std::exception& e) {
      ADD_FAILURE() << p << ": " << e.what();
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Readers, FuzzReplay, ::testing::ValuesIn(kTargets),
                         [](const auto& info) { return std::string(info.param.name); });
