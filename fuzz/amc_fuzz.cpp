// AMC: tt::body::parse_amc against a small fixed ASF (tests/body/asf_amc_test.cpp's kTinyAsf).
#include <sstream>

#include "core/body/asf_amc.hpp"
#include "fuzz/readers.hpp"

namespace tt::fuzz {
namespace {
const char* kTinyAsf = R"(:version 1.10
:name tiny
:units
  mass 1.0
  length 0.45
  angle deg
:documentation
  free text, ignored
:root
   order TX TY TZ RX RY RZ
   axis XYZ
   position 0 0 0
   orientation 0 0 0
:bonedata
  begin
     id 1
     name upper
     direction 1 0 0
     length 10
     axis 0 0 -90 XYZ
    dof rx ry rz
    limits (-90 90)
           (-80 80)
           (-70 70)
  end
  begin
     id 2
     name lower
     direction 1 0 0
     length 5
     axis 0 0 -90 XYZ
    dof rx
    limits (0 170)
  end
:hierarchy
  begin
    root upper
    upper lower
  end
)";

const body::AsfSkeleton& tiny_asf() {
  static const body::AsfSkeleton asf = [] {
    std::istringstream is(kTinyAsf);
    return body::parse_asf(is, "tiny.asf");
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
