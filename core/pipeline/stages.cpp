#include "core/pipeline/stages.hpp"

#include <optional>

#include "core/body/skeleton.hpp"
#include "core/geometry/ply_io.hpp"
#include "core/pipeline/evaluate.hpp"
#include "core/pipeline/plot.hpp"
#include "core/util/file_io.hpp"

namespace tt::pipeline {

using nlohmann::json;

namespace {
double mean_of(const std::vector<double>& v) {
  if (v.empty()) return 0;
  double s = 0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}
}  // namespace

json evaluate_models(const capture::Capture& cap, const geometry::Mesh& sfs, const geometry::Mesh& initial,
                     const body::SkinnedModel& refined, const std::vector<Eigen::VectorXd>& poses,
                     const std::filesystem::path& out_dir) {
  json out;
  const std::vector<int> hold = cap.holdout_cameras();
  const int T = static_cast<int>(cap.frames.size());
  if (hold.empty()) {
    out["heldout_jaccard"] = {{"sfs", nullptr}, {"initial", nullptr}, {"refined", nullptr},
                              {"per_frame", {{"sfs", nullptr}, {"initial", nullptr}, {"refined", nullptr}}},
                              {"reason", "the capture has no camera with role \"holdout\""}};
  } else {
    std::vector<cv::Mat> masks;
    for (int t = 0; t < T; ++t)
      for (int c : hold) masks.push_back(cap.load_mask(c, t));
    const auto stat = [&](const geometry::Mesh& m) {
      return heldout_jaccard_per_frame(cap, masks, m, [&](int) { return m.vertices; });
    };
    const std::vector<double> js = stat(sfs), ji = stat(initial);
    const auto H = [&](int t) {
      return body::skin_vertices(refined.rest.vertices, refined.weights,
                                 body::skinning_transforms(refined.skeleton,
                                                           body::forward_kinematics(refined.skeleton, poses[static_cast<size_t>(t)])));
    };
    const std::vector<double> jr = heldout_jaccard_per_frame(cap, masks, refined.rest, H);
    out["heldout_jaccard"] = {{"sfs", mean_of(js)}, {"initial", mean_of(ji)}, {"refined", mean_of(jr)},
                              {"per_frame", {{"sfs", js}, {"initial", ji}, {"refined", jr}}},
                              {"holdout_cameras", hold.size()}};
  }
  if (cap.has_ground_truth() && std::filesystem::exists(cap.root / "ground_truth/mesh_0000.ply")) {
    const geometry::Mesh gt = geometry::read_ply(cap.root / "ground_truth/mesh_0000.ply");
    const geometry::Mesh model0 = body::pose_mesh(refined, poses[0]);
    json g;
    // The truth's own skeleton and poses, when the capture has them (parts, joint errors).
    std::optional<body::Skeleton> gs;
    std::vector<Eigen::VectorXd> gp;
    const auto ja = cap.root / "ground_truth/joint_angles.json";
    if (std::filesystem::exists(ja)) {
      const json j = read_json(ja);
      if (j.contains("skeleton") && j.contains("frames")) {
        gs = body::skeleton_from_json(j["skeleton"], ja.string());
        for (const auto& f : j["frames"]) gp.push_back(body::pose_from_json(*gs, f.contains("pose") ? f["pose"] : f, ja.string()));
      }
    }
    const bool labelled = gs && !gp.empty();
    const body::Skeleton* gsk = labelled ? &*gs : nullptr;
    const Eigen::VectorXd* gp0 = labelled ? &gp[0] : nullptr;
    const GroundTruthSamples on_gt = ground_truth_samples(gt, gsk, gp0);
    const GroundTruthDistance ds = ground_truth_distance(on_gt, sfs);
    const GroundTruthDistance dr = ground_truth_distance(on_gt, model0);
    g["distance_mm"] = {{"sfs", distance_json_mm(ds)}, {"refined", distance_json_mm(dr)}};
    g["parts_mm"] = {{"sfs", parts_json_mm(ds)}, {"refined", parts_json_mm(dr)},
                     {"complete_within_mm", kCompleteWithinM * 1000.0}};
    if (!out_dir.empty()) {
      geometry::write_ply(out_dir / "distance_to_gt.ply", colour_by_distance(gt, dr.per_gt_vertex));
      geometry::write_ply(out_dir / "distance_to_gt_sfs.ply", colour_by_distance(gt, ds.per_gt_vertex));
    }
    if (labelled) {
      const auto e = joint_angle_error_deg(refined.skeleton, poses, *gs, gp);
      g["joint_angle_error_deg"] = e ? json(*e) : json(nullptr);
      if (const auto jp = joint_position_error(refined.skeleton, poses, *gs, gp)) {
        json per_bone = json::object();
        for (const auto& [name, mm] : jp->motion_per_bone_mm) per_bone[name] = mm;
        g["joint_position_error_mm"] = {{"mean", jp->mean_mm}, {"motion", jp->motion_mm},
                                        {"motion_per_bone", per_bone}, {"motion_per_frame", jp->motion_per_frame_mm}};
      }
    }
    out["ground_truth"] = g;
  }
  return out;
}

void write_report_plots(const Project& project, const json& report) {
  const auto dir = project.path("plots");
  std::filesystem::create_directories(dir);
  if (report.contains("energy")) {
    PlotSeries sil{"E_sil", {}, {}, {200, 60, 30}}, total{"E total", {}, {}, {30, 30, 200}};
    const json& e = report["energy"];
    if (e.contains("initial")) {
      sil.y.push_back(e["initial"]["sil"]);
      total.y.push_back(e["initial"]["total"]);
    }
    for (const auto& it : e["per_iteration"]) {
      sil.y.push_back(it["sil"]);
      total.y.push_back(it["total"]);
    }
    write_png_atomic(dir / "energy.png", line_plot("Energy after each tracking/refinement iteration (Fig. 8)",
                                                   "iteration (0 = initial)", "energy", {sil, total}));
  }
  const json& h = report.value("heldout_jaccard", json::object());
  if (h.contains("per_frame") && h["per_frame"]["sfs"].is_array()) {
    std::vector<PlotSeries> s = {{"SFS", h["per_frame"]["sfs"].get<std::vector<double>>(), {}, {40, 40, 200}},
                                 {"initial", h["per_frame"]["initial"].get<std::vector<double>>(), {}, {150, 150, 150}},
                                 {"refined", h["per_frame"]["refined"].get<std::vector<double>>(), {}, {40, 160, 40}}};
    write_png_atomic(dir / "heldout_jaccard.png",
                     line_plot("Held-out camera Jaccard per frame", "frame", "Jaccard", s));
  }
}

}  // namespace tt::pipeline

#include <chrono>

#include "core/export/model_export.hpp"

namespace tt::pipeline {

StageTiming texture_and_export(const Project& project, const capture::Capture& cap, const body::SkinnedModel& model,
                               const std::vector<Eigen::VectorXd>& poses, int texture_size, const JobContext& ctx) {
  export_::ModelExportOptions opt;
  opt.texture_size = texture_size;
  const export_::ModelExportReport r = export_::export_model(model, poses, &cap, project.path("model.glb"), opt, &ctx);
  // The atlas and texture next to the final model, for the studio's textured view.
  if (!r.texture.empty() && fs::exists(project.path("final"))) save_texture_atlas(project.path("final"), r.atlas, r.texture);
  StageTiming t;
  t.texture_s = r.atlas_seconds + r.bake_seconds;
  t.export_s = r.write_seconds;
  return t;
}

}  // namespace tt::pipeline

#include "core/pipeline/reconstruct.hpp"
#include "core/util/error.hpp"

namespace tt::pipeline {

json evaluate_path(const std::filesystem::path& dir_or_mesh, const std::filesystem::path& capture_dir,
                   const JobContext& ctx) {
  const capture::Capture cap = capture::read_capture(capture_dir);
  ctx.report(0.0, "eval", dir_or_mesh.string());
  if (is_project_dir(dir_or_mesh)) {
    const Project p = open_project(dir_or_mesh);
    const auto fm = load_final_model(p);
    if (!fm) input_error(dir_or_mesh.string() + ": the project has no final model yet (run reconstruct)");
    if (fm->poses.size() != cap.frames.size())
      input_error(dir_or_mesh.string() + ": the model was tracked over " + std::to_string(fm->poses.size()) +
                  " frames, the capture has " + std::to_string(cap.frames.size()));
    const auto load_or = [&](const char* f) {
      return std::filesystem::exists(p.path(f)) ? geometry::read_ply(p.path(f)) : body::pose_mesh(fm->model, fm->poses[0]);
    };
    json r = evaluate_models(cap, load_or("sfs_hull.ply"), load_or("initial_hull.ply"), fm->model, fm->poses, {});
    r["model"] = dir_or_mesh.string();
    return r;
  }
  if (!std::filesystem::exists(dir_or_mesh)) input_error(dir_or_mesh.string() + ": no such mesh or project folder");
  // A static mesh in the table frame at frame 0: scored as SFS would be (no motion).
  const geometry::Mesh mesh = geometry::read_ply(dir_or_mesh);
  body::SkinnedModel still;
  still.skeleton = body::Skeleton{{body::Bone{"root", -1, Eigen::Matrix4d::Identity(), {}, Eigen::Vector3d::Zero()}}};
  still.rest = mesh;
  still.weights.bone.assign(mesh.vertices.size(), {0, -1, -1, -1});
  still.weights.weight.assign(mesh.vertices.size(), {1.f, 0.f, 0.f, 0.f});
  const std::vector<Eigen::VectorXd> poses(cap.frames.size(), Eigen::VectorXd());
  json r = evaluate_models(cap, mesh, mesh, still, poses, {});
  // For a static mesh the three figures coincide; report it once as "mesh".
  json out;
  if (r["heldout_jaccard"]["refined"].is_number())
    out["heldout_jaccard"] = {{"mesh", r["heldout_jaccard"]["refined"]},
                              {"per_frame", r["heldout_jaccard"]["per_frame"]["refined"]}};
  else
    out["heldout_jaccard"] = r["heldout_jaccard"];
  if (r.contains("ground_truth"))
    out["ground_truth"] = {{"distance_mm", r["ground_truth"]["distance_mm"]["refined"]},
                           {"parts_mm", r["ground_truth"]["parts_mm"]["refined"]}};
  out["model"] = dir_or_mesh.string();
  return out;
}

}  // namespace tt::pipeline
