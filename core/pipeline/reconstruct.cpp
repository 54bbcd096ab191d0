#include "core/pipeline/reconstruct.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <sstream>

#include "core/body/bone_heat.hpp"
#include "core/body/default_skeleton.hpp"
#include "core/body/skeleton_fit.hpp"
#include "core/capture/capture.hpp"
#include "core/geometry/ply_io.hpp"
#include "core/geometry/simplify.hpp"
#include "core/hull/visual_hull.hpp"
#include "core/pipeline/evaluate.hpp"
#include "core/pipeline/plot.hpp"
#include "core/pipeline/stages.hpp"
#include "core/refine/bone_pieces.hpp"
#include "core/refine/silhouette_fit.hpp"
#include "core/refine/skinned_carve.hpp"
#include "core/silhouette/capture_silhouettes.hpp"
#include "core/track/silhouette_renderer.hpp"
#include "core/track/tracker.hpp"
#include "core/util/error.hpp"
#include "core/util/file_io.hpp"
#include "core/util/parallel.hpp"

namespace tt::pipeline {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

namespace {

double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Stamps: a hash of everything a step's output depends on; a step whose stamp file matches is reused.
std::string hash_text(const std::string& s) {
  std::uint64_t h = 1469598103934665603ULL;  // FNV-1a
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ULL;
  char b[20];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(h));
  return b;
}

struct Stamps {
  fs::path file;
  json j = json::object();
  bool reuse = true;
  mutable std::vector<std::string> reused;
  std::string get(const std::string& step) const { return j.value(step, ""); }
  bool fresh(const std::string& step, const std::string& stamp, const std::vector<fs::path>& outputs) const {
    if (!reuse || get(step) != stamp) return false;
    for (const auto& p : outputs)
      if (!fs::exists(p)) return false;
    reused.push_back(step);
    return true;
  }
  void set(const std::string& step, const std::string& stamp) {
    j[step] = stamp;
    write_json_atomic(file, j);
  }
};

json terms_json(const track::EnergyTerms& e) {
  return {{"sil", e.sil}, {"kin", e.kin}, {"smooth", e.smooth}, {"total", e.total}};
}

json topology_json(const geometry::Mesh& m) {
  const auto t = geometry::analyse_topology(m);
  return {{"vertices", m.vertices.size()}, {"triangles", m.triangles.size()}, {"closed", t.closed},
          {"manifold", t.manifold}, {"components", t.components}};
}

/// Frames whose E_sil is more than twice the median of all frames (worst first, at most 3).
std::vector<int> outlier_frames(const std::vector<double>& sil) {
  if (sil.size() < 3) return {};
  std::vector<double> sorted = sil;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  const double med = sorted[sorted.size() / 2];
  std::vector<int> out;
  for (size_t t = 0; t < sil.size(); ++t)
    if (sil[t] > 2.0 * med) out.push_back(static_cast<int>(t));
  std::sort(out.begin(), out.end(), [&](int a, int b) { return sil[static_cast<size_t>(a)] > sil[static_cast<size_t>(b)]; });
  if (out.size() > 3) out.resize(3);
  return out;
}

json fit_json(const refine::SilhouetteFitResult& r, double seconds) {
  return {{"xor_px", r.xor_per_round}, {"rounds_kept", r.rounds_kept}, {"mean_move_mm", 1000.0 * r.mean_move_m},
          {"mean_weight_change", r.mean_weight_change}, {"max_joint_move_mm", 1000.0 * r.max_joint_move_m},
          {"seconds", seconds}};
}

}  // namespace

const char* step_name(Step s) {
  switch (s) {
    case Step::kSegment: return "segment";
    case Step::kInitialHull: return "initial_hull";
    case Step::kFit: return "fit";
    case Step::kSkin: return "skin";
    case Step::kTrack: return "track";
    case Step::kRefine: return "refine";
    case Step::kLoop: return "loop";
    case Step::kTexture: return "texture";
    case Step::kExport: return "export";
  }
  return "?";
}

/// Every silhouette of the set grown by px pixels.
static silhouette::SilhouetteSet grown_set(const silhouette::SilhouetteSet& sils, double px) {
  silhouette::SilhouetteSet g = sils;
  for (auto& s : g.items) s = std::make_shared<const silhouette::Silhouette>(s->grown(static_cast<float>(px)));
  return g;
}

/// The silhouettes of the frames from 0 on while the table has turned at most span_deg from
/// frame 0 (at least two frames; every frame when span_deg >= 360). `all` holds every frame of
/// the capture, in order; steps_deg are the capture's turntable steps (TurntableMotion).
static silhouette::SilhouetteSet frame_window(const std::vector<double>& steps, const silhouette::SilhouetteSet& all, double span_deg) {
  if (span_deg >= 360 || all.frames.size() < 3) return all;
  std::vector<size_t> keep = {0};
  double turned = 0;
  for (size_t i = 1; i < all.frames.size(); ++i) {
    turned += std::abs(steps.at(i - 1));
    if (turned > span_deg && keep.size() >= 2) break;
    keep.push_back(i);
  }
  silhouette::SilhouetteSet out;
  out.cameras = all.cameras;
  out.sources = all.sources;
  for (size_t i : keep) out.frames.push_back(all.frames[i]);
  const size_t F = all.frames.size();
  for (size_t c = 0; c < all.cameras.size(); ++c)
    for (size_t i : keep) out.items.push_back(all.items[c * F + i]);
  return out;
}

/// Share of the silhouette pixels of `frames_of` (every camera of `sils`) that the mesh, held
/// rigid in the table frame, covers: 1 for a still subject, lower where it moved.
static double rigid_coverage(const capture::Capture& cap, const silhouette::SilhouetteSet& sils,
                             const silhouette::SilhouetteSet& frames_of, const geometry::Mesh& mesh) {
  const auto renderer = track::make_silhouette_renderer(track::RenderBackend::kCpu, mesh);
  double inside = 0, total = 0;
  track::MaskBuffer buf;
  for (int c : frames_of.cameras)
    for (int t : frames_of.frames) {
      const capture::Camera& cam = cap.cameras[static_cast<size_t>(c)];
      renderer->render(mesh.vertices, cam, cap.camera_from_table(c, t), buf, nullptr);
      const cv::Mat sil = sils.at(c, t)->mask();
      cv::Mat both;
      cv::bitwise_and(sil, buf.mask, both);
      inside += cv::countNonZero(both);
      total += cv::countNonZero(sil);
    }
  return total > 0 ? inside / total : 0.0;
}

json reconstruct(const Project& project, const ReconstructOptions& options, const JobContext& ctx,
                 const SnapshotFn& on_snapshot) {
  const auto t_total = Clock::now();
  const ProjectSettings& S = options.settings;
  const capture::Capture cap = capture::read_capture(project.capture);
  const std::vector<int> recon = cap.reconstruct_cameras();
  if (recon.empty()) input_error(project.capture.string() + ": no camera with role \"reconstruct\"");
  std::vector<int> frames(cap.frames.size());
  for (size_t t = 0; t < frames.size(); ++t) frames[t] = static_cast<int>(t);
  const int T = static_cast<int>(frames.size());

  Stamps stamps;
  stamps.file = project.path("steps.json");
  stamps.reuse = options.reuse;
  if (options.reuse && fs::exists(stamps.file)) stamps.j = read_json(stamps.file);
  const std::string capture_stamp = hash_text(read_file(project.capture / "capture.json"));

  json report;
  json timing;
  report["capture"] = project.capture.string();
  report["settings"] = {{"iterations", S.iterations}, {"optimizer", S.optimizer}, {"voxel_mm", S.voxel_mm},
                        {"grow_px", S.grow_px}, {"backend", options.backend}};

  // ---- Silhouettes (segment when the capture has no masks) -------------------------------
  auto t0 = Clock::now();
  ctx.report(0.0, "segment", "silhouettes");
  const silhouette::SilhouetteSet sils = silhouette::load_silhouettes(cap, recon, frames, 0.f, {}, ctx);
  timing["segment"] = since(t0);

  hull::Options hopt;
  hopt.voxel_m = S.voxel_mm / 1000.0;
  // The silhouettes grown by grow_px (initial hull, grown first tracking), made once when needed.
  std::optional<silhouette::SilhouetteSet> grown_sils;
  auto grown_initial = [&]() -> const silhouette::SilhouetteSet& {
    if (!grown_sils) grown_sils = grown_set(sils, S.grow_px);
    return *grown_sils;
  };

  // ---- Plain SFS (evaluation baseline) and the initial hull of grown silhouettes ----------
  t0 = Clock::now();
  const std::string sfs_stamp = hash_text(capture_stamp + "sfs" + std::to_string(S.voxel_mm));
  geometry::Mesh sfs;
  if (stamps.fresh("sfs", sfs_stamp, {project.path("sfs_hull.ply")})) {
    sfs = geometry::read_ply(project.path("sfs_hull.ply"));
  } else {
    sfs = hull::extract({hull::capture_piece(cap, sils)}, hopt, ctx);
    geometry::write_ply(project.path("sfs_hull.ply"), sfs);
    stamps.set("sfs", sfs_stamp);
  }
  const double sfs_seconds = since(t0);
  t0 = Clock::now();
  const std::string init_stamp = hash_text(capture_stamp + "init" + std::to_string(S.voxel_mm) + std::to_string(S.grow_px) +
                                           std::to_string(S.init_span_deg) + std::to_string(S.init_coverage));
  geometry::Mesh initial;
  if (stamps.fresh("initial_hull", init_stamp, {project.path("initial_hull.ply"), project.path("initial_hull.json")})) {
    initial = geometry::read_ply(project.path("initial_hull.ply"));
  } else {
    // The widest window of frames (360, 180, 90 degrees of table rotation, down to init_span_deg) whose rigid
    // hull still explains the window's own silhouettes (covers >= init_coverage of their pixels):
    // every frame for a still subject (the paper's choice), fewer where motion would carve
    // limbs away.
    const silhouette::SilhouetteSet& grown = grown_initial();
    const std::vector<double> steps = capture::estimate_turntable_motion(cap).steps_deg;
    hull::Options coarse = hopt;
    coarse.voxel_m = std::max(hopt.voxel_m, 0.01);
    std::vector<double> spans = {360.0, 180.0, 90.0};
    spans.erase(std::remove_if(spans.begin(), spans.end(), [&](double x) { return x <= S.init_span_deg; }), spans.end());
    spans.push_back(S.init_span_deg);
    double chosen = spans.back();
    json tried = json::array();
    // The last span is taken without a test, except when it is the only one: its coverage
    // still tells whether the subject moved.
    const size_t tests = spans.size() == 1 ? 1 : spans.size() - 1;
    for (size_t i = 0; i < tests; ++i) {
      const silhouette::SilhouetteSet w = frame_window(steps, grown, spans[i]);
      const geometry::Mesh h = hull::extract({hull::capture_piece(cap, w)}, coarse, ctx);
      const double cov = rigid_coverage(cap, sils, w, h);
      tried.push_back({{"span_deg", spans[i]}, {"frames", w.frames.size()}, {"coverage", cov}});
      if (cov >= S.init_coverage) {
        chosen = spans[i];
        break;
      }
    }
    const silhouette::SilhouetteSet window = frame_window(steps, grown, chosen);
    initial = hull::extract({hull::capture_piece(cap, window)}, hopt, ctx);
    write_json_atomic(project.path("initial_hull.json"), {{"span_deg", chosen}, {"frames", window.frames}, {"tried", tried}});
    geometry::write_ply(project.path("initial_hull.ply"), initial);
    stamps.set("initial_hull", init_stamp);
  }
  timing["initial_hull"] = since(t0);
  report["initial_hull"] = read_json(project.path("initial_hull.json"));
  // Motion compensation is needed where the rigid hull of the widest window (every frame) did
  // not explain the silhouettes; only then do early refinements carve with grown silhouettes.
  const json& tried0 = report["initial_hull"]["tried"];
  const bool moved = !tried0.empty() && tried0[0].value("coverage", 1.0) < S.init_coverage;
  report["initial_hull"]["subject_moved"] = moved;
  timing["sfs_hull"] = sfs_seconds;

  // ---- Skeleton: the operator's placement, a given file, or the automatic fit -------------
  t0 = Clock::now();
  PlacedSkeleton placed;
  std::string fit_stamp;
  const fs::path skel_file = project.path("skeleton.json");
  if (options.skeleton_file) {
    placed = load_placed_skeleton(*options.skeleton_file);
    placed.source = "edited";
    save_placed_skeleton(skel_file, placed);
    fit_stamp = hash_text(read_file(skel_file));
  } else if (fs::exists(skel_file) && load_placed_skeleton(skel_file).source == "edited") {
    placed = load_placed_skeleton(skel_file);
    fit_stamp = hash_text(read_file(skel_file));
  } else if (stamps.fresh("fit", hash_text(init_stamp + "fit"), {skel_file})) {
    placed = load_placed_skeleton(skel_file);
    fit_stamp = hash_text(init_stamp + "fit");
  } else {
    ctx.report(0.0, "fit", "automatic skeleton guess + IK");
    const body::FitResult fit = body::fit_skeleton(body::default_skeleton(), initial);
    placed.skeleton = fit.skeleton;
    placed.pose = fit.theta;
    placed.source = "auto";
    save_placed_skeleton(skel_file, placed);
    fit_stamp = hash_text(init_stamp + "fit");
    stamps.set("fit", fit_stamp);
  }
  timing["fit"] = since(t0);
  report["skeleton_source"] = placed.source;

  // ---- Skin: bone heat in the fitted pose, rest vertices by the inverse of Eq. 2 ----------
  t0 = Clock::now();
  // Hull meshes (marching tetrahedra at the voxel size) have hundreds of thousands of small
  // triangles; the model is simplified (QEM, topology kept) before skinning so that bone heat,
  // tracking and export work on a body-sized mesh.
  auto simplified = [&](const geometry::Mesh& m) {
    if (S.model_triangles <= 0 || static_cast<int>(m.triangles.size()) <= S.model_triangles) return m;
    geometry::SimplifyOptions so;
    so.target_triangles = S.model_triangles;
    so.max_error_m = 0.5 * S.voxel_mm / 1000.0;
    return geometry::simplify(m, so);
  };
  auto skin = [&](const geometry::Mesh& posed_hull, const Eigen::VectorXd& theta, json* warnings) {
    const geometry::Mesh posed = simplified(posed_hull);
    body::SkinnedModel m;
    m.skeleton = placed.skeleton;
    const body::BoneHeatResult heat = body::bone_heat_weights(posed, m.skeleton, theta, {}, &ctx);
    m.weights = heat.weights;
    m.rest = posed;
    m.rest.normals.clear();
    m.rest.vertices = body::unpose_vertices(m.skeleton, posed.vertices, m.weights, theta);
    if (warnings) {
      const auto& r = heat.report;
      *warnings = {{"vertices", r.vertices}, {"components", r.components}, {"islands_attached", r.islands_attached},
                   {"vertices_without_visible_bone", r.vertices_without_visible_bone},
                   {"zero_sum_vertices", r.zero_sum_vertices}, {"warnings", r.warnings}};
    }
    return m;
  };
  body::SkinnedModel model;
  const std::string skin_stamp = hash_text(fit_stamp + init_stamp + "skin" + std::to_string(S.model_triangles));
  const fs::path iter0 = project.iteration_dir(0);
  if (stamps.fresh("skin", skin_stamp, {iter0 / "rest.ply", iter0 / "weights.json"})) {
    model = load_skinned_model(iter0);
  } else {
    json warn;
    model = skin(initial, placed.pose, &warn);
    save_skinned_model(iter0, model);
    stamps.set("skin", skin_stamp);
    report["skin_report"] = warn;
  }
  timing["skin"] = since(t0);
  std::vector<Eigen::VectorXd> poses(static_cast<size_t>(T), placed.pose);
  if (on_snapshot)
    on_snapshot({"skin", 0, std::make_shared<const body::SkinnedModel>(model),
                 std::make_shared<const std::vector<Eigen::VectorXd>>(poses)});

  // ---- Iterate: track, then refine --------------------------------------------------------
  track::TrackInput tin;
  tin.cameras = cap.cameras;
  tin.frames = cap.frames;
  tin.camera_indices = recon;
  auto set_masks = [&](track::TrackInput& in, const silhouette::SilhouetteSet& set) {
    in.masks.assign(static_cast<size_t>(T), {});
    for (int t = 0; t < T; ++t)
      for (int c : recon) in.masks[static_cast<size_t>(t)].push_back(set.at(c, t)->mask());
  };
  set_masks(tin, sils);
  track::TrackOptions topt;
  topt.optimizer = track::parse_optimizer(S.optimizer);
  topt.backend = track::parse_backend(options.backend);

  json per_iteration = json::array(), timing_iter = json::array(), refine_energy = json::array();
  std::optional<track::EnergyTerms> initial_energy;
  std::string prev_stamp = skin_stamp;
  for (int k = 1; k <= S.iterations; ++k) {
    ctx.check_stop();
    const fs::path dir = project.iteration_dir(k);
    // The first tracking is of the initial hull (of silhouettes grown by grow_px): against
    // silhouettes grown as much (ProjectSettings::first_track_grown), or the exact ones.
    const bool grown_pass = k == 1 && S.first_track_grown && S.grow_px > 0;
    const std::string stamp = hash_text(prev_stamp + "iter" + std::to_string(k) + S.optimizer + options.backend +
                                         std::to_string(S.refine_grow_px) + "/" + std::to_string(S.outlier_views) +
                                         (grown_pass ? "/grown_track_only" : "") +
                                         (S.fit_cycles > 0 ? "/fit" : "") +
                                         (k == S.iterations && S.skinned_carve_px > 0 ? "/carve" + std::to_string(S.skinned_carve_px) : ""));
    json it_timing;
    if (stamps.fresh("iter_" + std::to_string(k), stamp, {dir / "poses.json", dir / "rest.ply", dir / "energy.json"})) {
      poses = load_poses(dir / "poses.json", placed.skeleton);
      model = load_skinned_model(dir);
      const json e = read_json(dir / "energy.json");
      per_iteration.push_back(e.at("after_track"));
      if (!initial_energy && k == 1) report["energy_initial_cached"] = e.at("initial");
      it_timing = e.at("timing");
    } else {
      auto tt0 = Clock::now();
      JobContext sub = ctx;
      const double base = static_cast<double>(k - 1) / S.iterations;
      sub.on_progress = [&](const ProgressInfo& p) {
        ctx.report(base + p.fraction * 0.8 / S.iterations, "track",
                   "iteration " + std::to_string(k) + (grown_pass ? ", grown silhouettes: " : ": ") + p.message);
      };
      track::TrackResult tr;
      if (grown_pass) {
        // The initial model is the hull of grown silhouettes, a few pixels fatter than the
        // subject everywhere. Tracked against the exact silhouettes, its fat outline pulls the
        // poses towards wherever it sticks out least, and the first refinement carves those
        // poses in (with bound-constrained LM steps, the tracker follows that pull all the
        // way: still 0.986, wobble 0.966 held-out, against 0.991 / 0.982 this way). So the
        // first tracking is against silhouettes grown as much as the hull's only; the first
        // refinement then carves with refine_grow_px, the next ones tighter.
        // The report's energies are against the exact silhouettes, as everywhere else: the
        // placed poses' (energy.initial) and the tracked ones'.
        const track::TrackProblem exact(model, tin, topt.weights, topt.backend);
        initial_energy = exact.energy(poses);
        track::TrackInput tg = tin;
        set_masks(tg, grown_initial());
        tr = track::track(model, tg, poses, topt, sub);
        tr.final = exact.energy(tr.poses, &tr.final_sil_per_frame);
      } else {
        tr = track::track(model, tin, poses, topt, sub);
      }
      poses = tr.poses;
      if (k == 1 && !initial_energy) initial_energy = tr.initial;
      it_timing["track"] = since(tt0);
      it_timing["track_silhouettes"] = grown_pass ? "grown" : "exact";
      if (on_snapshot)
        on_snapshot({"track", k, std::make_shared<const body::SkinnedModel>(model),
                     std::make_shared<const std::vector<Eigen::VectorXd>>(poses)});
      // Refine: union of per-bone hulls in each bone's frame (Eq. 7), meshed at frame 0.
      tt0 = Clock::now();
      ctx.report(base + 0.8 / S.iterations, "refine", "iteration " + std::to_string(k));
      // Where the subject moved, early refinements carve with slightly grown silhouettes (from
      // refine_grow_px down to none at the last iteration): the motion is only roughly tracked
      // yet, and a limb carved away by a tracking error could not be tracked (nor grown back)
      // later. A still subject is carved exactly from the start (growth would only let the
      // tracker drift on a fat model).
      const double refine_grow = moved && S.iterations > 1 ? S.refine_grow_px * static_cast<double>(S.iterations - k) / (S.iterations - 1) : 0.0;
      it_timing["refine_grow_px"] = refine_grow;
      refine::RefineOptions ropt;
      ropt.outlier_views = S.outlier_views;
      const silhouette::SilhouetteSet& carve_sils = refine_grow > 0.25 ? grown_set(sils, refine_grow) : sils;
      const auto pieces = refine::bone_pieces(model, poses, cap, carve_sils, ropt);
      geometry::Mesh refined = hull::extract(pieces, hopt, ctx);
      it_timing["refine_hull"] = since(tt0);
      if (k == S.iterations && S.skinned_carve_px > 0) {
        // The last union is carved by the skinned model itself (the model being refined, at the
        // poses just tracked with it): what sticks out of a silhouette once posed by Eq. 2.
        ctx.check_stop();
        ctx.report(base + 0.85 / S.iterations, "refine", "iteration " + std::to_string(k) + ": skinned carving");
        refine::SkinnedCarveOptions co;
        co.voxel_m = hopt.voxel_m;
        co.tol_px = S.skinned_carve_px;
        const refine::SkinnedCarveResult cr = refine::skinned_carve(refined, model, poses, cap, carve_sils, co, ctx);
        it_timing["skinned_carve"] = {{"seconds", cr.seconds}, {"inside_voxels", cr.inside_voxels}, {"carved_voxels", cr.carved_voxels}};
        refined = cr.mesh;
      }
      model = skin(refined, poses[0], nullptr);
      if (S.fit_cycles > 0) {
        // The carved union is a few millimetres off wherever the tracked motion was: the rest
        // shape is fitted to every silhouette at the tracked poses before the next tracking.
        const auto tf0 = Clock::now();
        refine::SilhouetteFitOptions fo;
        fo.rounds = 4;
        fo.max_total_m = 0.012;
        // The outline vertices' raw reading (SilhouetteFitOptions::outline_correction off)
        // leaves these intermediate models a fraction of a pixel larger than the silhouettes;
        // they are only tracked against, and measured that way the iterations end better
        // (wobble 0.9765 held-out against 0.9745 with the corrected reading, plaid 0.955
        // against 0.951). The final model's fit below reads the corrected offset.
        fo.outline_correction = false;
        const refine::SilhouetteFitResult fr = refine::fit_to_silhouettes(model, poses, cap, sils, fo, ctx);
        model = fr.model;
        it_timing["silhouette_fit"] = fit_json(fr, since(tf0));
      }
      it_timing["refine"] = since(tt0);
      save_poses(dir / "poses.json", placed.skeleton, poses);
      geometry::write_ply(dir / "mesh.ply", refined);
      save_skinned_model(dir, model);
      const json after = terms_json(tr.final);
      per_iteration.push_back(after);
      json curve = json::array();
      for (const auto& r : tr.curve) curve.push_back({{"iteration", r.iteration}, {"level", r.level_factor},
                                                      {"seconds", r.seconds}, {"energy", terms_json(r.energy)}});
      write_json_atomic(dir / "energy.json", {{"initial", terms_json(k == 1 && initial_energy ? *initial_energy : tr.initial)}, {"after_track", after},
                                              {"timing", it_timing}, {"curve", curve}});
      stamps.set("iter_" + std::to_string(k), stamp);
      if (on_snapshot)
        on_snapshot({"refine", k, std::make_shared<const body::SkinnedModel>(model),
                     std::make_shared<const std::vector<Eigen::VectorXd>>(poses)});
    }
    timing_iter.push_back(it_timing);
    prev_stamp = stamp;
  }
  timing["iterations"] = timing_iter;
  // The last refinement changed the model after its poses were tracked: one more tracking pass
  // poses the final model itself (its poses are the ones exported and evaluated). With
  // fit_cycles, the rest shape and the poses are first fitted alternately to every silhouette:
  // cycles of (silhouette fit, short full-resolution tracking pass), the last pass being the
  // final one.
  json final_energy, fit_cycles = json::array(), restarts_report = json::array(), appearance_report;
  std::vector<double> sil_per_frame;  // E_sil of each frame, final model at its final poses
  if (S.iterations > 0) {
    ctx.check_stop();
    const auto tt0 = Clock::now();
    const std::string stamp = hash_text(prev_stamp + "final_track" + std::to_string(S.fit_cycles) + "/outline_corrected/smooth16" +
                                        (S.fit_weights ? "/weights" : "") + (S.fit_joints ? "/joints" : "") +
                                        (S.photo_weight > 0 && S.optimizer == "fast" ? "/photo_lcn" + std::to_string(S.photo_weight) : ""));
    const fs::path fin = project.path("final");
    if (stamps.fresh("final_track", stamp, {fin / "poses.json", fin / "energy.json", fin / "rest.ply", fin / "weights.json"})) {
      poses = load_poses(fin / "poses.json", placed.skeleton);
      model = load_skinned_model(fin);
      const json fe = read_json(fin / "energy.json");
      final_energy = fe.at("after_track");
      sil_per_frame = fe.value("sil_per_frame", std::vector<double>{});
      fit_cycles = fe.value("silhouette_fit", json::array());
      restarts_report = fe.value("restarts", json::array());
      appearance_report = fe.value("appearance", json());
    } else {
      // The appearance term (ProjectSettings::photo_weight) compares the band-passed colour
      // images of the reconstruct cameras; without images (a capture of masks only) the
      // passes use the silhouettes alone.
      const double photo_w = S.optimizer == "fast" ? S.photo_weight : 0.0;
      json appearance = {{"weight", photo_w}};
      if (photo_w > 0) {
        const auto tl = Clock::now();
        bool have = true;
        for (int c : recon)
          for (int t = 0; t < T && have; ++t) have = fs::exists(cap.image_path(c, t));
        if (have) {
          tin.photo.assign(static_cast<size_t>(T), std::vector<cv::Mat>(recon.size()));
          tt::parallel_for(0, static_cast<size_t>(T) * recon.size(), [&](size_t i) {
            const size_t t = i / recon.size(), k = i % recon.size();
            tin.photo[t][k] = track::photometric_image(cap.load_image(recon[k], static_cast<int>(t)));
          });
        } else {
          appearance["weight"] = 0.0;
          appearance["note"] = "the capture has no colour image for every reconstruct view: silhouettes only";
        }
        appearance["load_seconds"] = since(tl);
      }
      // Every pass of the final step: full resolution only (the poses are close already), with
      // at most lm LM iterations (fast) or powell passes (Powell) when given.
      auto final_pass = [&](const std::vector<Eigen::VectorXd>& init, int lm, int powell, const std::string& label,
                            double fraction0, double span) {
        JobContext sub = ctx;
        sub.on_progress = [&](const ProgressInfo& p) { ctx.report(fraction0 + span * p.fraction, "track", label + p.message); };
        track::TrackOptions fopt = topt;
        fopt.fast.pyramid = {1};
        fopt.fast.photo_weight = tin.photo.empty() ? 0.0 : photo_w;
        if (lm > 0) fopt.fast.iterations = lm;
        if (powell > 0) fopt.powell.max_iterations = powell;
        return track::track(model, tin, init, fopt, sub);
      };
      track::TrackResult tr;
      // The final fits: a smoother move than the iterations' fits (smooth 16 against 2: the
      // outline readings of one view are carried further over the surface; plaid held-out
      // +0.0008, wobble +0.0009, still +0.0007 on their own), and the skinning weights fitted
      // with the shape (fit_weights: plaid +0.0033 more, 31.3k -> 24.3k XOR pixels over the
      // reconstruct views). The iterations' fits keep bone heat's weights: every refinement
      // skins its new hull afresh, and weights fitted there only steered the next tracking
      // (measured: no gain). With fit_joints the skeleton's joints move too (with the 4th and
      // 5th cycle: plaid 0.9745 -> 0.9774, wobble 0.9823 -> 0.9840, still 0.9912 -> 0.9909), so
      // the final model's skeleton is the fitted one.
      refine::SilhouetteFitOptions final_fit;
      final_fit.smooth = 16;
      final_fit.fit_weights = S.fit_weights;
      final_fit.fit_joints = S.fit_joints;
      const int passes = std::max(S.fit_cycles, 1);
      for (int c = 1; c <= passes; ++c) {
        const bool last = c == passes;
        if (S.fit_cycles > 0) {
          ctx.check_stop();
          const auto tf0 = Clock::now();
          ctx.report(0.9, "refine", "silhouette fit " + std::to_string(c) + "/" + std::to_string(S.fit_cycles));
          const refine::SilhouetteFitResult fr = refine::fit_to_silhouettes(model, poses, cap, sils, final_fit, ctx);
          model = fr.model;
          fit_cycles.push_back(fit_json(fr, since(tf0)));
        }
        // Between fits a short pass (the poses move little); the last runs to convergence.
        const auto tq = Clock::now();
        // With the appearance term the last pass is held to 6 LM iterations (it needs fewer
        // rejected steps but each costs about twice as much; 10 gain < 0.0003 held-out).
        tr = final_pass(poses, last ? (tin.photo.empty() ? 0 : 6) : 3, last ? 0 : 2, "final model: ", 0.9, 0.05);
        poses = tr.poses;
        if (last && tr.photo_pairs > 0)
          appearance.update({{"samples", tr.photo_samples}, {"pairs", tr.photo_pairs}, {"gradient_scale", tr.photo_scale}});
        if (!fit_cycles.empty()) fit_cycles.back()["track_seconds"] = since(tq);
      }
      // Restarts: a frame whose E_sil stands far above the others' is usually a local minimum
      // (a limb tracked in a wrong place in front of the body). Such frames start once more from
      // their previous neighbour's pose, then from their next one's; a restart is kept when the
      // whole energy of Eq. 3 falls.
      for (int side : {-1, +1}) {
        const std::vector<int> bad = outlier_frames(tr.final_sil_per_frame);
        if (bad.empty()) break;
        std::vector<Eigen::VectorXd> init = poses;
        json tried = json::array();
        for (int t : bad) {
          const int n = t + side;
          if (n < 0 || n >= T || std::find(bad.begin(), bad.end(), n) != bad.end()) continue;
          init[static_cast<size_t>(t)] = poses[static_cast<size_t>(n)];
          tried.push_back(t);
        }
        if (tried.empty()) continue;
        ctx.check_stop();
        const auto tq = Clock::now();
        // 4 iterations: the other frames are converged already.
        const track::TrackResult rt =
            final_pass(init, 4, 4, "restart of " + std::to_string(tried.size()) + " outlier frame(s): ", 0.95, 0.0);
        const bool kept = rt.final.total < tr.final.total;
        restarts_report.push_back({{"frames", tried}, {"from", side < 0 ? "previous" : "next"}, {"total_before", tr.final.total},
                            {"total_after", rt.final.total}, {"kept", kept}, {"seconds", since(tq)}});
        if (kept) {
          tr = rt;
          poses = rt.poses;
        }
      }
      final_energy = terms_json(tr.final);
      sil_per_frame = tr.final_sil_per_frame;
      appearance_report = appearance;
      save_skinned_model(fin, model);
      save_poses(fin / "poses.json", model.skeleton, poses);
      write_json_atomic(fin / "energy.json", {{"initial", terms_json(tr.initial)}, {"after_track", final_energy},
                                              {"sil_per_frame", sil_per_frame}, {"silhouette_fit", fit_cycles},
                                              {"restarts", restarts_report}, {"appearance", appearance}});
      stamps.set("final_track", stamp);
    }
    timing["final_track"] = since(tt0);
    if (on_snapshot)
      on_snapshot({"track", S.iterations + 1, std::make_shared<const body::SkinnedModel>(model),
                   std::make_shared<const std::vector<Eigen::VectorXd>>(poses)});
  }
  report["silhouette_fit"] = fit_cycles;
  report["restarts"] = restarts_report;
  if (!appearance_report.is_null()) report["appearance"] = appearance_report;
  save_skinned_model(project.path("final"), model);
  save_poses(project.path("final/poses.json"), model.skeleton, poses);
  const geometry::Mesh final_mesh = body::pose_mesh(model, poses[0]);
  geometry::write_ply(project.path("model.ply"), final_mesh);

  // ---- Energy after refinement is re-evaluated by the tracker's own energy ----------------
  json energy;
  if (initial_energy) energy["initial"] = terms_json(*initial_energy);
  else if (report.contains("energy_initial_cached")) energy["initial"] = report["energy_initial_cached"];
  report.erase("energy_initial_cached");
  energy["per_iteration"] = per_iteration;
  if (!final_energy.is_null()) energy["final"] = final_energy;  // the final model tracked once more
  if (static_cast<int>(sil_per_frame.size()) != T)  // no final tracking pass (0 iterations): evaluate it
    track::TrackProblem(model, tin, topt.weights, topt.backend).energy(poses, &sil_per_frame);
  energy["sil_per_frame"] = sil_per_frame;
  energy["units"] = "sil: XOR pixels / image area summed over images (Eq. 4); kin: see track/track_problem.hpp; smooth: radians^2 (metres^2 for translations), Eq. 5";
  report["energy"] = energy;

  // ---- Texture and export ------------------------------------------------------------------
  t0 = Clock::now();
  if (options.texture) {
    ctx.report(0.95, "texture", "baking");
    const StageTiming st = texture_and_export(project, cap, model, poses, S.texture_size, ctx);
    timing["texture"] = st.texture_s;
    timing["export"] = st.export_s;
  } else {
    timing["texture"] = 0.0;
    timing["export"] = 0.0;
  }

  // ---- Evaluation ----------------------------------------------------------------------------
  ctx.report(0.98, "eval", "held-out Jaccard and ground truth");
  json eval = evaluate_models(cap, sfs, initial, model, poses, project.path(""));
  for (auto& [k, v] : eval.items()) report[k] = v;
  report["model"] = topology_json(final_mesh);
  timing["total"] = since(t_total);
  report["timing_s"] = timing;
  report["reused_steps"] = stamps.reused;
  write_json_atomic(project.path("report.json"), report);
  write_report_plots(project, report);
  ctx.report(1.0, "done", "");
  return report;
}

}  // namespace tt::pipeline
