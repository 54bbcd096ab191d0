// capture.json: tt::capture::read_capture on a folder holding only the input as its manifest.
#include "core/capture/capture.hpp"
#include "fuzz/readers.hpp"

namespace tt::fuzz {
void feed_capture_json(std::string_view in) {
  put("capture/capture.json", in);
  capture::read_capture(scratch() / "capture");
}
}  // namespace tt::fuzz

#ifndef TT_FUZZ_NO_MAIN
extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return tt::fuzz::run_one(data, size, tt::fuzz::feed_capture_json);
}
#endif
