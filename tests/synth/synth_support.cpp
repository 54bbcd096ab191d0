#include "tests/synth/synth_support.hpp"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

#include "core/geometry/ply_io.hpp"
#include "core/render/gl_context.hpp"
#include "core/render/renderer.hpp"
#include "tests/synth/test_skeleton.hpp"
#include "tests/test_support.hpp"

namespace tt::test {

double mask_iou(const cv::Mat& a, const cv::Mat& b) {
  CV_Assert(a.size() == b.size());
  const cv::Mat A = a >= 128, B = b >= 128;
  const double inter = cv::countNonZero(A & B), uni = cv::countNonZero(A | B);
  return uni > 0 ? inter / uni : 1.0;
}

const synth::Subject& test_subject() {
  static const synth::Subject s = synth::build_mannequin(small_human_skeleton());
  return s;
}

std::vector<synth::Subject> subjects_at_hand() {
  std::vector<synth::Subject> out = {synth::mannequin()};
  if (fs::exists(shared_data() / "makehuman" / "base.obj"))
    out.push_back(synth::load_subject(synth::SubjectKind::kMakeHuman, shared_data()));
  else
    std::printf("shared data absent: makehuman skipped (set TT_SHARED_DATA)\n");
  if (fs::exists(shared_data() / "gltf_samples" / "CesiumMan.glb"))
    out.push_back(synth::load_subject(synth::SubjectKind::kCesiumMan, shared_data()));
  else
    std::printf("shared data absent: cesiumman skipped (set TT_SHARED_DATA)\n");
  return out;
}

synth::SynthOptions small_options(int frames, int w, int h, synth::MotionKind motion, std::uint64_t seed) {
  synth::SynthOptions o;
  o.frames = frames;
  o.width = w;
  o.height = h;
  o.motion.kind = motion;
  o.seed = seed;
  return o;
}

double worst_reprojection_iou(const capture::Capture& cap, const std::vector<capture::Camera>* cameras) {
  auto ctx = render::create_headless_context();
  const auto& cams = cameras ? *cameras : cap.cameras;
  double worst = 1.0;
  for (size_t t = 0; t < cap.frames.size(); ++t) {
    char name[32];
    std::snprintf(name, sizeof name, "mesh_%04zu.ply", t);
    const geometry::Mesh gt = geometry::read_ply(cap.root / "ground_truth" / name);
    for (size_t c = 0; c < cams.size(); ++c) {
      const Eigen::Matrix4d cam_from_table = cams[c].world_to_camera * cap.frames[t].table_to_world;
      const cv::Mat rendered = render::render_silhouette(gt, cams[c], cam_from_table);
      worst = std::min(worst, mask_iou(rendered, cap.load_mask(static_cast<int>(c), static_cast<int>(t))));
    }
  }
  return worst;
}

std::map<std::string, std::string> read_tree(const std::filesystem::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    std::ifstream in(e.path(), std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    out[std::filesystem::relative(e.path(), dir).string()] = ss.str();
  }
  return out;
}

}  // namespace tt::test
