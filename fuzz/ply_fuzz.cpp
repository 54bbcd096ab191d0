// PLY: tt::geometry::read_ply on the input as a .ply file (ASCII or binary).
#include "core/geometry/ply_io.hpp"
#include "fuzz/readers.hpp"

namespace tt::fuzz {
void feed_ply(std::string_view in) {
  (void)geometry::read_ply(put("in.ply", in));
}
}  // namespace tt::fuzz

#ifndef TT_FUZZ_NO_MAIN
extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return tt::fuzz::run_one(data, size, tt::fuzz::feed_ply);
}
#endif
