// OpenCV FileStorage view lists: the first byte picks YAML ('0'), XML ('1') or JSON ('2').
#include "core/calib/opencv_views.hpp"
#include "fuzz/readers.hpp"

namespace tt::fuzz {
void feed_opencv_views(std::string_view in) {
  static const char* const kNames[] = {"views.yml", "views.xml", "views.json"};
  (void)calib::read_opencv_views(put(kNames[mode_of(in, 3)], in));
}
}  // namespace tt::fuzz

#ifndef TT_FUZZ_NO_MAIN
extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return tt::fuzz::run_one(data, size, tt::fuzz::feed_opencv_views);
}
#endif
