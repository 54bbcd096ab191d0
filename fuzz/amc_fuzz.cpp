// AMC: tt::body::parse_amc against a small fixed ASF, the ASF target's seed
// fuzz/corpus/asf/tiny.asf (TT_FUZZ_TINY_ASF: its path, set by the build).
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "core/body/asf_amc.hpp"
#include "fuzz/readers.hpp"

namespace tt::fuzz {
namespace {
const body::AsfSkeleton& tiny_asf() {
  static const body::AsfSkeleton asf = [] {
    std::ifstream is(TT_FUZZ_TINY_ASF);
    if (!is) throw std::runtime_error(std::string("cannot read ") + TT_FUZZ_TINY_ASF);
    return body::parse_asf(is, TT_FUZZ_TINY_ASF);
  }();
  return asf;
}
}  // namespace

void feed_amc(std::string_view in) {
  std::istringstream is{std::string(in)};
  (void)body::parse_amc(is, "fuzz.amc", tiny_asf());
}
}  // namespace tt::fuzz

#ifndef TT_FUZZ_NO_MAIN
extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return tt::fuzz::run_one(data, size, tt::fuzz::feed_amc);
}
#endif
