#pragma once
// Helpers shared by the test folders: paths to shared data, temporary folders, output folder.
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>

#include <gtest/gtest.h>

namespace tt::test {

namespace fs = std::filesystem;

/// The one path setting for real data from outside the project: $TT_SHARED_DATA, else the
/// CMake cache entry TT_SHARED_DATA (default ../shared/data next to the source tree).
inline fs::path shared_data() {
  if (const char* e = std::getenv("TT_SHARED_DATA"); e && *e) return e;
  return TT_SHARED_DATA_DEFAULT;
}

/// Skips the current test with a clear message when a shared data file is absent.
#define TT_REQUIRE_SHARED(rel)                                                             \
  do {                                                                                     \
    if (!std::filesystem::exists(::tt::test::shared_data() / (rel)))                       \
      GTEST_SKIP() << "shared data absent: " << (::tt::test::shared_data() / (rel)).string() \
                   << " (set TT_SHARED_DATA)";                                             \
  } while (0)

/// A fresh temporary folder removed at scope exit.
class TempDir {
 public:
  TempDir() {
    std::random_device rd;
    path_ = fs::temp_directory_path() / ("tt_test_" + std::to_string(rd()) + std::to_string(rd()));
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }
  fs::path operator/(const std::string& s) const { return path_ / s; }

 private:
  fs::path path_;
};

/// Folder for artefacts a person may look at after the tests (contact sheets, plots).
inline fs::path output_dir() {
  fs::path p = TT_TEST_OUTPUT_DIR;
  fs::create_directories(p);
  return p;
}

inline fs::path source_dir() { return TT_SOURCE_DIR; }

/// A run of the built `turntable` executable: exit status and stdout and stderr together.
struct CliRun {
  int status = -1;
  std::string out;
};
/// A shell command line, stdout and stderr together.
inline CliRun run_shell(const std::string& cmd_line) {
  const std::string cmd = cmd_line + " 2>&1";
  CliRun r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}
inline CliRun run_cli(const std::string& args) { return run_shell(std::string(TT_TURNTABLE_EXE) + " " + args); }

}  // namespace tt::test
