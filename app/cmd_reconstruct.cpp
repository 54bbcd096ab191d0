// turntable reconstruct CAPTURE --out DIR: the whole method, headless.
#include <iostream>

#include "app/command.hpp"
#include "core/pipeline/reconstruct.hpp"
#include "core/util/error.hpp"

namespace {
const tt::pipeline::ProjectSettings kDefaults;
struct Args {
  std::string capture, out, optimizer = kDefaults.optimizer, skeleton, backend = "cpu";
  int iterations = kDefaults.iterations, texture_size = kDefaults.texture_size, grow_px = kDefaults.grow_px,
      model_triangles = kDefaults.model_triangles, outlier_views = kDefaults.outlier_views,
      fit_cycles = kDefaults.fit_cycles;
  double init_span_deg = kDefaults.init_span_deg, refine_grow_px = kDefaults.refine_grow_px,
         skinned_carve_px = kDefaults.skinned_carve_px, photo_weight = kDefaults.photo_weight;
  double voxel_mm = kDefaults.voxel_mm;
  bool first_track_exact = false, no_fit_weights = false, no_fit_joints = false, no_texture = false, no_reuse = false, json = false, quiet = false;
};

tt::app::Registrar reg(
    "reconstruct", "Run the whole method on a capture: initial hull, skeleton fit, skinning, tracking and refinement iterations, texture, glTF; report.json",
    [](CLI::App& sub) -> tt::app::RunFn {
      auto a = std::make_shared<Args>();
      sub.add_option("capture", a->capture, "Capture folder")->required();
      sub.add_option("--out", a->out, "Project folder (default: <capture>.project next to the capture)");
      sub.add_option("--iterations", a->iterations, "Tracking/refinement iterations")->check(CLI::Range(0, 50))->capture_default_str();
      sub.add_option("--optimizer", a->optimizer, "Tracking optimiser: fast | powell (the paper's)")
          ->check(CLI::IsMember({"fast", "powell"}))->capture_default_str();
      sub.add_option("--skeleton", a->skeleton, "A placed skeleton (skeleton.json as the studio saves it) instead of the automatic fit");
      sub.add_option("--voxel-mm", a->voxel_mm, "Hull voxel size in millimetres")->check(CLI::Range(0.5, 50.0))->capture_default_str();
      sub.add_option("--grow-px", a->grow_px, "Growth of the silhouettes for the initial hull (paper: 5-6)")->check(CLI::Range(0, 50))->capture_default_str();
      sub.add_option("--init-span-deg", a->init_span_deg, "Initial hull: every frame when its rigid hull covers the silhouettes (a still subject), else 180 degrees of turn, else this many")->check(CLI::Range(1.0, 100000.0))->capture_default_str();
      sub.add_option("--refine-grow-px", a->refine_grow_px, "Where the subject moved: silhouette growth of the first refinement, shrinking to none at the last")->check(CLI::Range(0.0, 50.0))->capture_default_str();
      sub.add_flag("--first-track-exact", a->first_track_exact, "Track the first iteration's initial hull against the exact silhouettes (the paper's) instead of silhouettes grown like the hull's");
      sub.add_option("--outlier-views", a->outlier_views, "Refinement: views of a bone a point may fall outside of and still be kept (0: the exact hull)")->check(CLI::Range(0, 15))->capture_default_str();
      sub.add_option("--fit-cycles", a->fit_cycles, "Silhouette fit of the rest shape after each refinement, then this many cycles of (fit, tracking pass) at the end (0: neither, the paper's method)")->check(CLI::Range(0, 20))->capture_default_str();
      sub.add_flag("--no-fit-weights", a->no_fit_weights, "Final silhouette fits: the rest shape only, keeping the bone-heat skinning weights (default: the weights are fitted to the silhouettes too)");
      sub.add_flag("--no-fit-joints", a->no_fit_joints, "Final silhouette fits: keep the fitted skeleton's joints where the skeleton fit put them (default: they move to fit the silhouettes too)");
      sub.add_option("--skinned-carve-px", a->skinned_carve_px, "Last refinement: carve the points that, posed by the skinned model at the tracked poses, fall more than this many pixels outside a silhouette (0: off, the paper's union of bone hulls)")->check(CLI::Range(0.0, 50.0))->capture_default_str();
      sub.add_option("--photo-weight", a->photo_weight, "Final step: weight of the appearance term (the same surface point shows the same texture in consecutive frames of a camera; 0: silhouettes only, the paper's cue)")->check(CLI::Range(0.0, 1000.0))->capture_default_str();
      sub.add_option("--model-triangles", a->model_triangles, "Hull meshes are simplified to this many triangles before skinning (0: keep all)")->check(CLI::Range(0, 10000000))->capture_default_str();
      sub.add_option("--texture-size", a->texture_size, "Texture atlas size in pixels")->check(CLI::Range(64, 8192))->capture_default_str();
      sub.add_option("--backend", a->backend, "Silhouette renderer for tracking: cpu | gl")->check(CLI::IsMember({"cpu", "gl"}))->capture_default_str();
      sub.add_flag("--no-texture", a->no_texture, "Skip texture baking and glTF export");
      sub.add_flag("--no-reuse", a->no_reuse, "Recompute every step even when its inputs are unchanged");
      sub.add_flag("--json", a->json, "Print report.json on standard output");
      sub.add_flag("-q,--quiet", a->quiet, "No progress output");
      return [a] {
        tt::pipeline::ProjectSettings s;
        s.iterations = a->iterations;
        s.optimizer = a->optimizer;
        s.voxel_mm = a->voxel_mm;
        s.grow_px = a->grow_px;
        s.texture_size = a->texture_size;
        s.model_triangles = a->model_triangles;
        s.init_span_deg = a->init_span_deg;
        s.refine_grow_px = a->refine_grow_px;
        s.first_track_grown = !a->first_track_exact;
        s.outlier_views = a->outlier_views;
        s.fit_cycles = a->fit_cycles;
        s.fit_weights = !a->no_fit_weights;
        s.fit_joints = !a->no_fit_joints;
        s.skinned_carve_px = a->skinned_carve_px;
        s.photo_weight = a->photo_weight;
        const auto dir = a->out.empty() ? tt::pipeline::default_project_dir(a->capture) : std::filesystem::path(a->out);
        const auto project = tt::pipeline::create_project(dir, a->capture, s);
        tt::pipeline::ReconstructOptions o;
        o.settings = s;
        if (!a->skeleton.empty()) o.skeleton_file = a->skeleton;
        o.texture = !a->no_texture;
        o.reuse = !a->no_reuse;
        o.backend = a->backend;
        const auto report = tt::pipeline::reconstruct(project, o, tt::app::cli_job(a->quiet));
        tt::app::end_progress();
        if (a->json) {
          std::cout << report.dump(2) << "\n";
        } else {
          const auto& h = report["heldout_jaccard"];
          std::cout << "project " << project.root.string() << "\n";
          if (h["refined"].is_number())
            std::cout << "  held-out Jaccard: SFS " << h["sfs"].get<double>() << "  initial " << h["initial"].get<double>()
                      << "  refined " << h["refined"].get<double>() << "\n";
          else
            std::cout << "  held-out Jaccard: none (" << h.value("reason", "") << ")\n";
          if (report.contains("ground_truth")) {
            const auto& d = report["ground_truth"]["distance_mm"];
            std::cout << "  ground truth -> model mean distance (area-weighted): SFS " << d["sfs"]["gt_to_model"]["mean"].get<double>()
                      << " mm, refined " << d["refined"]["gt_to_model"]["mean"].get<double>() << " mm\n";
          }
          const auto& m = report["model"];
          std::cout << "  model: " << m["vertices"] << " vertices, " << m["triangles"] << " triangles, "
                    << (m["closed"].get<bool>() && m["manifold"].get<bool>() ? "closed 2-manifold" : "NOT closed/manifold")
                    << ", " << m["components"] << " component(s)\n";
          std::cout << "  total time: " << report["timing_s"]["total"].get<double>() << " s\n";
        }
        return 0;
      };
    });

tt::app::Registrar reg_eval(
    "eval", "Evaluate a project's final model or a mesh (table frame, frame 0) against a capture: held-out Jaccard, ground-truth distance (JSON)",
    [](CLI::App& sub) -> tt::app::RunFn {
      auto target = std::make_shared<std::string>();
      auto capture = std::make_shared<std::string>();
      sub.add_option("model", *target, "Project folder or mesh (.ply)")->required();
      sub.add_option("capture", *capture, "Capture folder")->required();
      return [target, capture] {
        std::cout << tt::pipeline::evaluate_path(*target, *capture, tt::app::cli_job(true)).dump(2) << "\n";
        return 0;
      };
    });
}  // namespace
