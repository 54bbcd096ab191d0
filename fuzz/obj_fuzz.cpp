// OBJ: tt::body::read_obj_group (MakeHuman base meshes) on the input, every group and one named.
#include "core/body/rigged_body.hpp"
#include "fuzz/readers.hpp"

namespace tt::fuzz {
void feed_obj(std::string_view in) {
  const fs::path p = put("in.obj", in);
  std::vector<int> source;
  std::vector<geometry::Vec3f> all;
  (void)body::read_obj_group(p, "", &source, &all);
  (void)body::read_obj_group(p, "body", &source, &all);
}
}  // namespace tt::fuzz

#ifndef TT_FUZZ_NO_MAIN
extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return tt::fuzz::run_one(data, size, tt::fuzz::feed_obj);
}
#endif
