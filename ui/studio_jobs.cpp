#include "ui/studio_jobs.hpp"

#include <optional>

#include "core/body/default_skeleton.hpp"
#include "core/body/skeleton_fit.hpp"
#include "core/export/mesh_export.hpp"
#include "core/export/model_export.hpp"
#include "core/geometry/ply_io.hpp"
#include "core/pipeline/reconstruct.hpp"
#include "core/pipeline/stages.hpp"
#include "core/track/tracker.hpp"
#include "core/util/error.hpp"

namespace tt::ui {

namespace {

// Reads every image and mask of the capture (capture::Capture loaders: existence, decoding,
// sizes), one file at a time so that a stop is honoured within one decode.
void check_capture(const JobContext& ctx, const JobInputs& in, JobOutputs&) {
  if (!in.capture) input_error("no capture is open");
  const auto& cap = *in.capture;
  const int nc = static_cast<int>(cap.cameras.size()), nt = static_cast<int>(cap.frames.size());
  const int total = std::max(1, nc * nt);
  for (int c = 0; c < nc; ++c) {
    const bool masks = cap.has_masks(c);
    for (int t = 0; t < nt; ++t) {
      ctx.check_stop();
      const cv::Mat img = cap.load_image(c, t);
      if (img.cols != cap.cameras[c].width || img.rows != cap.cameras[c].height)
        input_error(cap.image_path(c, t).string() + ": size differs from camera " + cap.cameras[c].name);
      if (masks) {
        const cv::Mat m = cap.load_mask(c, t);
        if (m.size() != img.size()) input_error(cap.mask_path(c, t).string() + ": mask size differs from its image");
      }
      const int done = c * nt + t + 1;
      ctx.report(static_cast<double>(done) / total, "check",
                 "camera " + cap.cameras[c].name + " frame " + std::to_string(t));
    }
  }
}

std::function<void(const JobContext&, const JobInputs&, JobOutputs&)> stage_step(const std::string& stage, bool last_refine = false);

// The automatic guess (body room): the default skeleton fitted to the initial hull, which is
// made first when the project has none (a fresh capture).
void fit_step(const JobContext& ctx, const JobInputs& in, JobOutputs& out) {
  const auto hull_file = in.project.path("initial_hull.ply");
  if (!std::filesystem::exists(hull_file)) stage_step("initial_hull")(ctx, in, out);
  if (!std::filesystem::exists(hull_file)) input_error(hull_file.string() + ": missing (the initial hull failed)");
  ctx.report(0.05, "fit", "reading the initial hull");
  const geometry::Mesh hull = geometry::read_ply(hull_file);
  const body::FitResult r = body::fit_skeleton(body::default_skeleton(), hull, body::FitOptions{}, &ctx);
  out.skeleton.publish(std::make_shared<const pipeline::PlacedSkeleton>(pipeline::PlacedSkeleton{r.skeleton, r.theta, "auto"}));
  ctx.report(1.0, "fit", "mean joint error " + std::to_string(r.mean_error_m * 1000) + " mm");
}

// Tracking (track room) of the current skinned model; the poses replace the model's poses.json.
void track_step(const JobContext& ctx, const JobInputs& in, JobOutputs& out) {
  if (!in.capture) input_error("no capture is open");
  if (!in.model) input_error("no skinned model to track (run skin or the full loop first)");
  const track::TrackInput input = track::make_track_input(*in.capture);
  std::vector<Eigen::VectorXd> init;
  if (in.poses.size() == in.capture->frames.size()) init = in.poses;
  else if (in.skeleton && in.skeleton->pose.size() == in.model->skeleton.dof_count()) init = {in.skeleton->pose};
  else init = {in.model->skeleton.zero_pose()};
  track::TrackOptions opt;
  opt.optimizer = in.project.settings.optimizer;
  opt.backend = in.project.settings.backend;
  const track::TrackResult r = track::track(*in.model, input, init, opt, ctx);
  out.poses.publish(std::make_shared<const std::vector<Eigen::VectorXd>>(r.poses));
  if (!in.model_dir.empty()) {
    pipeline::save_poses(in.model_dir / "poses.json", in.model->skeleton, r.poses);
    out.project_changed = true;
  }
}

// The operator's placement, when skeleton.json holds one: an "auto" skeleton (the fit, or an
// edit undone back to it) leaves the pipeline's automatic fit in charge.
std::optional<std::filesystem::path> operator_skeleton(const pipeline::Project& project) {
  const auto skel = project.path("skeleton.json");
  if (std::filesystem::exists(skel) && pipeline::load_placed_skeleton(skel).source == "edited") return skel;
  return std::nullopt;
}

// The whole method (lead's pipeline), with the operator's skeleton only when it was edited;
// snapshots update the views.
void loop_step(const JobContext& ctx, const JobInputs& in, JobOutputs& out) {
  const pipeline::ReconstructOptions opt = loop_options(in.project);
  out.project_changed = true;  // finished steps are saved even when cancelled
  pipeline::reconstruct(in.project, opt, ctx, [&out](const pipeline::PipelineSnapshot& s) {
    if (s.model) out.model.publish(s.model);
    if (s.poses) out.poses.publish(s.poses);
  });
}

// The export dialog's request: the current model and poses to the chosen file and format
// (export_::export_model, as `turntable export`); a rigid mesh (before skinning) as OBJ/PLY.
void export_step(const JobContext& ctx, const JobInputs& in, JobOutputs& out) {
  const ExportRequest& req = in.export_request;
  if (req.path.has_parent_path()) std::filesystem::create_directories(req.path.parent_path());
  if (!in.model) {
    if (in.rigid.vertices.empty()) input_error("no model to export");
    if (req.path.extension() == ".glb") input_error(req.path.string() + ": glTF needs a skinned model (run skin first)");
    export_::export_mesh(in.rigid, req.path);
    out.written.publish(std::make_shared<const std::string>(req.path.string() + " (the initial hull, no texture)"));
    return;
  }
  std::vector<Eigen::VectorXd> poses = in.poses;
  if (poses.empty()) poses.push_back(in.skeleton && in.skeleton->pose.size() == in.model->skeleton.dof_count()
                                         ? in.skeleton->pose
                                         : in.model->skeleton.zero_pose());
  export_::ModelExportOptions opt;
  opt.texture_size = in.texture_size;
  opt.animation = req.animation;
  opt.mesh_frame = req.frame;
  const bool bake = req.texture && in.capture;
  const auto rep = export_::export_model(*in.model, poses, bake ? in.capture.get() : nullptr, req.path, opt, &ctx);
  // The final model's atlas and texture also feed the studio's textured view.
  if (!rep.texture.empty() && in.model_dir == in.project.path("final")) {
    pipeline::save_texture_atlas(in.model_dir, rep.atlas, rep.texture);
    out.project_changed = true;
  }
  std::string what = req.path.string();
  if (rep.gltf.bytes) what += ", " + std::to_string(rep.gltf.joints) + " joints, " + std::to_string(rep.gltf.frames) + " animation frames";
  what += bake ? ", texture " + std::to_string(opt.texture_size) + "^2 from " + std::to_string(rep.views) + " views" : ", no texture";
  out.written.publish(std::make_shared<const std::string>(what));
}

// One stage of the pipeline alone (pipeline::reconstruct with until = force = the stage): the
// stages before it are reused from the project folder (or run when stale), the ones after it are
// left as they are. `last_refine` names the last iteration's refinement, whatever the count.
std::function<void(const JobContext&, const JobInputs&, JobOutputs&)> stage_step(const std::string& stage, bool last_refine) {
  return [stage, last_refine](const JobContext& ctx, const JobInputs& in, JobOutputs& out) {
    pipeline::ReconstructOptions opt;
    opt.settings = in.project.settings;
    opt.settings.texture_size = in.texture_size;
    const std::string name = last_refine ? "refine_" + std::to_string(std::max(1, opt.settings.iterations)) : stage;
    if (last_refine && opt.settings.iterations < 1) input_error("refine needs at least one iteration (settings: iterations)");
    opt.until = name;
    opt.force = {name};
    opt.skeleton_file = operator_skeleton(in.project);
    out.project_changed = true;
    pipeline::reconstruct(in.project, opt, ctx, [&out](const pipeline::PipelineSnapshot& s) {
      if (s.model) out.model.publish(s.model);
      if (s.poses) out.poses.publish(s.poses);
    });
  };
}

std::vector<StepDef> make_steps() {
  std::vector<StepDef> s;
  s.push_back({"check", "Check capture images", "", check_capture, false});
  s.push_back({"segment", "Silhouettes (the capture's masks, or segmented)", "", stage_step("silhouettes"), false});
  s.push_back({"sfs", "Plain SFS (the evaluation's baseline)", "", stage_step("sfs"), false});
  s.push_back({"hull", "Initial hull (grown silhouettes over a window of frames)", "", stage_step("initial_hull"), false});
  s.push_back({"fit", "Fit skeleton to the initial hull (automatic guess; makes the hull first when missing)", "", fit_step, false});
  s.push_back({"skin", "Skin the initial hull (bone heat)", "", stage_step("skin"), true});
  s.push_back({"track", "Track the current model (Eq. 3)", "", track_step, true});
  s.push_back({"refine", "Refine: the last iteration's per-bone hulls (Eq. 7)", "", stage_step("", true), true});
  s.push_back({"final", "Final fits and tracking passes", "", stage_step("final"), true});
  s.push_back({"loop", "Full loop: hull, fit, skin, track and refine, texture, export, report", "", loop_step, true});
  s.push_back({"texture", "Texture and export model.glb of the final model", "", stage_step("texture"), true});
  s.push_back({"export", "Export the current model and poses (opens the export dialog)", "", export_step, true});
  s.push_back({"evaluate", "Evaluate: held-out Jaccard, ground truth, report.json", "", stage_step("evaluate"), true});
  return s;
}

}  // namespace

pipeline::ReconstructOptions loop_options(const pipeline::Project& project) {
  pipeline::ReconstructOptions opt;
  opt.settings = project.settings;
  opt.skeleton_file = operator_skeleton(project);
  return opt;
}

const std::vector<StepDef>& studio_steps() {
  static const std::vector<StepDef> s = make_steps();
  return s;
}

const StepDef* find_step(const std::string& name) {
  for (const auto& s : studio_steps())
    if (s.name == name) return &s;
  return nullptr;
}

}  // namespace tt::ui
