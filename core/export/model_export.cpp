#include "core/export/model_export.hpp"

#include <algorithm>
#include <chrono>
#include <string>

#include "core/export/mesh_export.hpp"
#include "core/util/error.hpp"

namespace tt::export_ {

namespace {
double since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

ModelExportReport export_model(const body::SkinnedModel& model, const std::vector<Eigen::VectorXd>& poses,
                               const capture::Capture* cap, const fs::path& out, const ModelExportOptions& opt,
                               const JobContext* job) {
  std::string ext = out.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext != ".glb" && ext != ".obj" && ext != ".ply")
    input_error("export: " + out.string() + ": unknown extension (expected .glb, .obj or .ply)");
  ModelExportReport rep;
  if (job) job->report(0.0, "export", "uv atlas");
  auto t0 = std::chrono::steady_clock::now();
  texture::AtlasOptions aopt = opt.atlas;
  aopt.texture_size = opt.texture_size;
  const texture::UvAtlas atlas = texture::build_uv_atlas(model.rest, aopt);
  rep.charts = atlas.chart_count;
  rep.atlas_seconds = since(t0);

  cv::Mat tex;
  if (cap) {
    t0 = std::chrono::steady_clock::now();
    JobContext sub;
    if (job) {
      sub.stop = job->stop;
      sub.on_progress = [job](const ProgressInfo& p) { job->report(0.05 + 0.85 * p.fraction, "export", "texture: " + p.message); };
    }
    const auto baked = texture::bake_texture(model, atlas, poses, *cap, opt.bake, job ? &sub : nullptr);
    tex = baked.texture_bgr;
    rep.views = baked.views_used;
    rep.seen_fraction = baked.seen_fraction;
    rep.bake_seconds = since(t0);
  }
  if (job) {
    job->check_stop();
    job->report(0.9, "export", "writing " + out.filename().string());
  }
  t0 = std::chrono::steady_clock::now();
  if (ext == ".glb") {
    GltfOptions g;
    g.animation = opt.animation;
    g.fps = opt.fps;
    rep.gltf = export_glb(model, poses, atlas, tex, out, g);
  } else {
    const size_t t = std::min(static_cast<size_t>(std::max(0, opt.mesh_frame)), poses.empty() ? 0 : poses.size() - 1);
    const geometry::Mesh shape = poses.empty() ? model.rest : body::pose_mesh(model, poses[t]);
    export_mesh(texture::atlas_mesh(shape, atlas), out, tex);
  }
  rep.write_seconds = since(t0);
  rep.atlas = atlas;
  rep.texture = tex;
  if (job) job->report(1.0, "export", "wrote " + out.string());
  return rep;
}

}  // namespace tt::export_
