// Multi-view sets: the first byte picks the P-matrix text ('0') or Middlebury's par file ('1').
#include "core/calib/import_views.hpp"
#include "fuzz/readers.hpp"

namespace tt::fuzz {
void feed_import_views(std::string_view in) {
  if (mode_of(in, 2) == 0) (void)calib::read_projection_matrices(put("views.txt", in));
  else (void)calib::read_middlebury_par(put("set_par.txt", in));
}
}  // namespace tt::fuzz

#ifndef TT_FUZZ_NO_MAIN
extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return tt::fuzz::run_one(data, size, tt::fuzz::feed_import_views);
}
#endif
