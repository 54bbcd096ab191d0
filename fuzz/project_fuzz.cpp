// The project folder's files; the first byte picks project.json ('0', open_project),
// skeleton.json ('1', the placed skeleton), steps.json ('2', the stage log), poses.json ('3')
// or a saved model's weights.json ('4', next to a fixed rest.ply and skeleton.json).
#include "core/body/default_skeleton.hpp"
#include "core/geometry/ply_io.hpp"
#include "core/pipeline/project.hpp"
#include "core/pipeline/stage_log.hpp"
#include "core/util/file_io.hpp"
#include "fuzz/readers.hpp"

namespace tt::fuzz {
namespace {
const body::Skeleton& skeleton() {
  static const body::Skeleton s = body::default_skeleton();
  return s;
}

/// A saved skinned model's folder, once: a triangle's rest.ply and the default skeleton.
const fs::path& model_dir() {
  static const fs::path dir = [] {
    const fs::path d = scratch() / "project/final";
    geometry::Mesh m;
    m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    m.triangles = {{0, 1, 2}};
    geometry::write_ply(d / "rest.ply", m);
    write_json_atomic(d / "skeleton.json", body::skeleton_to_json(skeleton()));
    return d;
  }();
  return dir;
}

void read_steps(const fs::path& file) {
  pipeline::StageLog log(file, true);
  for (const char* s : {"silhouettes", "sfs", "initial_hull", "fit", "skin", "track_1", "refine_1", "final", "texture"})
    (void)log.fresh(s, "0123456789abcdef", {});
}
}  // namespace

void feed_project(std::string_view in) {
  const fs::path dir = scratch() / "project";
  switch (mode_of(in, 5)) {
    case 0:
      put("project/project.json", in);
      (void)pipeline::open_project(dir);
      break;
    case 1: (void)pipeline::load_placed_skeleton(put("project/skeleton.json", in)); break;
    case 2: read_steps(put("project/steps.json", in)); break;
    case 3: (void)pipeline::load_poses(put("project/poses.json", in), skeleton()); break;
    default:
      put("project/final/weights.json", in);
      (void)pipeline::load_skinned_model(model_dir());
      break;
  }
}
}  // namespace tt::fuzz

#ifndef TT_FUZZ_NO_MAIN
extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return tt::fuzz::run_one(data, size, tt::fuzz::feed_project);
}
#endif
