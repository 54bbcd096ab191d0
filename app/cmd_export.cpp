// turntable export DIR [--out model.glb] [--no-animation] [--texture-size N]: the project's final
// skinned model and tracked poses, textured from the capture's registered views, written as a
// glTF binary (or OBJ / PLY of the mesh alone, chosen by the extension).
#include <cstdio>
#include <iostream>

#include "app/command.hpp"
#include "core/export/model_export.hpp"
#include "core/pipeline/calibration_fit.hpp"
#include "core/pipeline/project.hpp"
#include "core/util/error.hpp"

namespace {
struct ExportArgs {
  std::string dir, out;
  bool no_animation = false, no_texture = false, quiet = false;
  int texture_size = 0;
  double fps = 10.0;
};

tt::app::Registrar reg(
    "export", "Write the project's final model as a textured, skinned, animated glTF (.glb), or .obj / .ply",
    [](CLI::App& sub) -> tt::app::RunFn {
      auto a = std::make_shared<ExportArgs>();
      sub.add_option("project", a->dir, "Project folder (holds final/rest.ply, weights.json, skeleton.json, poses.json)")->required();
      sub.add_option("--out,-o", a->out, "Output file: .glb, .obj or .ply (default <project>/model.glb)");
      sub.add_flag("--no-animation", a->no_animation, "glTF in rest pose only, without the tracked motion");
      sub.add_option("--texture-size", a->texture_size, "Texture atlas size in texels (default: the project's setting)")
          ->check(CLI::Range(64, 8192));
      sub.add_option("--fps", a->fps, "Animation frame rate (one keyframe per capture frame)")->check(CLI::PositiveNumber);
      sub.add_flag("--no-texture", a->no_texture, "Do not bake a texture (grey material; the capture is not needed)");
      sub.add_flag("--quiet,-q", a->quiet, "No progress output");
      return [a] {
        namespace fs = std::filesystem;
        const auto project = tt::pipeline::open_project(a->dir);
        const auto final_model = tt::pipeline::load_final_model(project);
        if (!final_model)
          tt::input_error(a->dir + ": the project has no final model (final/rest.ply and final/poses.json); run reconstruct first");
        tt::capture::Capture cap;
        if (!a->no_texture) {
          if (project.capture.empty() || !fs::exists(project.capture / "capture.json"))
            tt::input_error(a->dir + "/project.json: capture '" + project.capture.string() +
                            "' not found (needed to bake the texture; --no-texture exports without one)");
          cap = tt::pipeline::project_capture(project);  // the cameras the model was made with
        }
        tt::export_::ModelExportOptions opt;
        opt.texture_size = a->texture_size > 0 ? a->texture_size : project.settings.texture_size;
        opt.animation = !a->no_animation;
        opt.fps = a->fps;
        const fs::path out = a->out.empty() ? project.path("model.glb") : fs::path(a->out);
        const tt::JobContext job = tt::app::cli_job(a->quiet);
        const auto rep = tt::export_::export_model(final_model->model, final_model->poses, a->no_texture ? nullptr : &cap,
                                                   out, opt, &job);
        tt::app::end_progress();
        std::printf("wrote %s: %zu triangles, %d charts in a %d^2 atlas", out.string().c_str(),
                    final_model->model.rest.triangles.size(), rep.charts, opt.texture_size);
        if (rep.views) std::printf(", texture from %d views (%.1f%% of the surface seen)", rep.views, 100 * rep.seen_fraction);
        else std::printf(", no texture");
        if (rep.gltf.bytes) std::printf(", %d joints, %d frames, %.1f MB", rep.gltf.joints, rep.gltf.frames, rep.gltf.bytes / 1e6);
        std::printf("; atlas %.2f s, bake %.2f s, write %.2f s\n", rep.atlas_seconds, rep.bake_seconds, rep.write_seconds);
        return 0;
      };
    });
}  // namespace
