// ASF: tt::body::parse_asf, then the skeleton's zero pose put through forward kinematics.
#include <sstream>

#include "core/body/asf_amc.hpp"
#include "fuzz/readers.hpp"

namespace tt::fuzz {
void feed_asf(std::string_view in) {
  std::istringstream is{std::string(in)};
  const body::AsfSkeleton asf = body::parse_asf(is, "fuzz.asf");
  (void)body::forward_kinematics(asf.skeleton, asf.skeleton.zero_pose());
}
}  // namespace tt::fuzz

#ifndef TT_FUZZ_NO_MAIN
extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return tt::fuzz::run_one(data, size, tt::fuzz::feed_asf);
}
#endif
