#pragma once
// One function per fuzzed reader (defined in fuzz/NAME_fuzz.cpp): the input written where the
// reader expects a file, then read. The libFuzzer targets and their replay test (tests/fuzz/)
// share them, so a kept input meets exactly the reader that found it. Each may throw only
// tt::InputError; anything else escaping is a finding.
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <string_view>

#include <unistd.h>

#include "core/util/error.hpp"

namespace tt::fuzz {

namespace fs = std::filesystem;

/// A private folder for this process's inputs, removed at exit.
class ScratchDir {
 public:
  ScratchDir() : path_(fs::temp_directory_path() / ("tt_fuzz_" + std::to_string(getpid()))) {
    fs::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

inline const fs::path& scratch() {
  static const ScratchDir dir;
  return dir.path();
}

/// Writes the input as scratch()/rel and returns its path.
inline fs::path put(const std::string& rel, std::string_view bytes) {
  const fs::path p = scratch() / rel;
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary | std::ios::trunc).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  return p;
}

/// The input's first byte picks one of n modes ('0' is mode 0); the rest is the file.
inline unsigned mode_of(std::string_view& in, unsigned n) {
  if (in.empty()) return 0;
  const unsigned m = static_cast<unsigned char>(in[0] - '0') % n;
  in.remove_prefix(1);
  return m;
}

/// libFuzzer's entry: runs feed(input) and lets tt::InputError (bad input, reported) pass.
template <class F>
int run_one(const uint8_t* data, size_t size, F&& feed) {
  try {
    feed(std::string_view(reinterpret_cast<const char*>(data), size));
  } catch (const tt::InputError&) {
  }
  return 0;
}

void feed_capture_json(std::string_view in);
void feed_asf(std::string_view in);
void feed_amc(std::string_view in);
void feed_ply(std::string_view in);
void feed_obj(std::string_view in);
void feed_project(std::string_view in);
void feed_import_views(std::string_view in);
void feed_opencv_views(std::string_view in);

}  // namespace tt::fuzz
