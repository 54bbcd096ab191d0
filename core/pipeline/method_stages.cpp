#include "core/pipeline/method_stages.hpp"

#include <algorithm>
#include <tuple>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "core/body/bone_heat.hpp"
#include "core/body/default_skeleton.hpp"
#include "core/body/limb_proxy.hpp"
#include "core/body/skeleton_fit.hpp"
#include "core/geometry/ply_io.hpp"
#include "core/geometry/simplify.hpp"
#include "core/pipeline/calibration_fit.hpp"
#include "core/pipeline/evaluate.hpp"
#include "core/pipeline/outline_gap.hpp"
#include "core/pipeline/plot.hpp"
#include "core/pipeline/settings.hpp"
#include "core/pipeline/stages.hpp"
#include "core/refine/bone_pieces.hpp"
#include "core/refine/silhouette_fit.hpp"
#include "core/refine/skinned_carve.hpp"
#include "core/silhouette/input_sanity.hpp"
#include "core/track/silhouette_renderer.hpp"
#include "core/util/error.hpp"
#include "core/util/file_io.hpp"
#include "core/util/parallel.hpp"

namespace tt::pipeline {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

namespace {

double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }


/// Refinement silhouettes are grown only by more than this (less is not worth a grown copy of
/// every silhouette; the record says 0 then).
constexpr double kMinGrowPx = 0.25;

/// Every silhouette of the set grown by px pixels.
silhouette::SilhouetteSet grown_set(const silhouette::SilhouetteSet& sils, double px) {
  silhouette::SilhouetteSet g = sils;
  for (auto& s : g.items) s = std::make_shared<const silhouette::Silhouette>(s->grown(static_cast<float>(px)));
  return g;
}

/// The silhouettes of the frames from 0 on while the table has turned at most span_deg from
/// frame 0 (at least two frames; every frame when span_deg >= 360). `all` holds every frame of
/// the capture, in order; steps_deg are the capture's turntable steps (TurntableMotion).
silhouette::SilhouetteSet frame_window(const std::vector<double>& steps, const silhouette::SilhouetteSet& all, double span_deg) {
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
double rigid_coverage(const capture::Capture& cap, const silhouette::SilhouetteSet& sils,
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

void set_masks(const RunState& r, track::TrackInput& in, const silhouette::SilhouetteSet& set) {
  in.masks.assign(static_cast<size_t>(r.T), {});
  for (int t = 0; t < r.T; ++t)
    for (int c : r.recon) in.masks[static_cast<size_t>(t)].push_back(set.at(c, t)->mask());
}

std::string iter_name(const char* kind, int k) { return std::string(kind) + "_" + std::to_string(k); }

/// The model tracked and refined: where the subject moved, r.model with capsules on the limb
/// bones it lost, tested at the pose it was skinned at (ProjectSettings::limb_proxies); their
/// bones' names into *bones. A still subject's hull of every frame has lost no limb, and a
/// bone the skeleton fit put beside its limb would get a capsule in empty space.
body::SkinnedModel with_proxies(const RunState& r, json* bones) {
  if (!r.S.limb_proxies || !r.moved) return r.model;
  const auto proxies = body::missing_limbs(r.model, r.skinned_at);
  if (bones) *bones = body::proxy_bone_names(r.model.skeleton, proxies);
  return body::with_limb_proxies(r.model, proxies);
}

}  // namespace

json terms_json(const track::EnergyTerms& e) {
  return {{"sil", e.sil}, {"kin", e.kin}, {"smooth", e.smooth}, {"total", e.total}};
}

json fit_json(const refine::SilhouetteFitResult& r, double seconds) {
  return {{"xor_px", r.xor_per_round}, {"rounds_kept", r.rounds_kept}, {"mean_move_mm", 1000.0 * r.mean_move_m},
          {"mean_weight_change", r.mean_weight_change}, {"max_joint_move_mm", 1000.0 * r.max_joint_move_m},
          {"seconds", seconds}};
}

void hold_still(const RunState& r, const body::SkinnedModel& model, track::TrackResult& tr) {
  if (!r.holds_still() || tr.poses.size() < 2) return;
  Eigen::VectorXd shared(tr.poses.front().size());
  std::vector<double> v(tr.poses.size());
  for (Eigen::Index d = 0; d < shared.size(); ++d) {
    for (size_t t = 0; t < v.size(); ++t) v[t] = tr.poses[t][d];
    std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
    shared[d] = v[v.size() / 2];
  }
  std::fill(tr.poses.begin(), tr.poses.end(), shared);
  tr.final = track::TrackProblem(model, r.tin, r.topt.weights, r.topt.backend).energy(tr.poses, &tr.final_sil_per_frame);
}

RunState::RunState(const Project& p, const ReconstructOptions& o, const JobContext& c, const SnapshotFn& s)
    : project(p), options(o), S(o.settings), ctx(c), on_snapshot(s),
      cap(capture::read_capture(p.capture)),
      log(p.path("steps.json"), o.reuse, o.force) {
  recon = cap.reconstruct_cameras();
  if (recon.empty()) input_error(p.capture.string() + ": no camera with role \"reconstruct\"");
  T = static_cast<int>(cap.frames.size());
  hopt.voxel_m = S.voxel_mm / 1000.0;
}

const silhouette::SilhouetteSet& RunState::grown() {
  if (!grown_) grown_ = grown_set(sils, S.grow_px);
  return *grown_;
}

void RunState::snapshot(const std::string& phase, int iteration) const {
  if (on_snapshot)
    on_snapshot({phase, iteration, std::make_shared<const body::SkinnedModel>(model),
                 std::make_shared<const std::vector<Eigen::VectorXd>>(poses)});
}

StageSpec RunState::spec(const std::string& name) const { return stage_spec(project, S, name, moved); }

void RunState::stage(const std::string& name, const std::function<void()>& load, const std::function<void()>& compute) {
  ctx.check_stop();
  const StageSpec sp = spec(name);
  const std::string key = spec_key(sp, S, keys);
  bool reuse = log.fresh(name, key, sp.outputs);
  if (reuse) {
    // A recorded stage whose saved output cannot be read (a file damaged or cut short since) is
    // computed again, with a warning, rather than ending the run.
    std::string why;
    try {
      load();
    } catch (const InputError& e) {
      why = e.what();
    } catch (const nlohmann::json::exception& e) {  // a step file of the right syntax but not its content
      why = e.what();
    }
    if (!why.empty()) {
      report["warnings"].push_back("stage " + name + ": its saved output cannot be read (" + why + "); computed again");
      reuse = false;
    } else {
      log.mark_reused(name);
    }
  }
  if (!reuse) {
    compute();
    log.done(name, key);
  }
  keys[name] = key;
}

body::SkinnedModel skin_posed_hull(const RunState& r, const geometry::Mesh& posed_hull, const Eigen::VectorXd& theta,
                                   json* warnings) {
  // Hull meshes (marching tetrahedra at the voxel size) have hundreds of thousands of small
  // triangles; the model is simplified (QEM, topology kept) before skinning so that bone heat,
  // tracking and export work on a body-sized mesh.
  geometry::Mesh posed = posed_hull;
  if (r.S.model_triangles > 0 && static_cast<int>(posed_hull.triangles.size()) > r.S.model_triangles) {
    geometry::SimplifyOptions so;
    so.target_triangles = r.S.model_triangles;
    so.max_error_m = 0.5 * r.S.voxel_mm / 1000.0;
    posed = geometry::simplify(posed_hull, so);
  }
  body::SkinnedModel m;
  m.skeleton = r.placed.skeleton;
  const body::BoneHeatResult heat = body::bone_heat_weights(posed, m.skeleton, theta, {}, &r.ctx);
  m.weights = heat.weights;
  m.rest = posed;
  m.rest.normals.clear();
  m.rest.vertices = body::unpose_vertices(m.skeleton, posed.vertices, m.weights, theta);
  if (warnings) {
    const auto& w = heat.report;
    *warnings = {{"vertices", w.vertices}, {"components", w.components}, {"islands_attached", w.islands_attached},
                 {"vertices_without_visible_bone", w.vertices_without_visible_bone},
                 {"zero_sum_vertices", w.zero_sum_vertices}, {"warnings", w.warnings}};
  }
  return m;
}

void stage_silhouettes(RunState& r) {
  const auto t0 = Clock::now();
  r.ctx.report(0.0, "segment", "silhouettes");
  // Input sanity (input_sanity.hpp): a camera whose silhouettes fill the image is left out, and
  // the key says so, so that results made with it are not reused.
  CheckedSilhouettes c = checked_silhouettes(r.project, r.cap, r.ctx);
  r.sils = std::move(c.sils);
  r.recon = r.sils.cameras;
  r.report["warnings"] = c.found.warnings;
  r.keys["silhouettes"] = c.key;
  r.timing["segment"] = since(t0);
}

void stage_sfs(RunState& r) {
  const auto t0 = Clock::now();
  const StageSpec spec = r.spec("sfs");
  const fs::path out = spec.outputs.at(0), calib = spec.outputs.at(1);
  CalibrationFit fit;
  r.stage("sfs", [&] {
    // Nothing is taken unless every output reads (else the stage computes afresh from r.cap).
    CalibrationFit saved = CalibrationFit::from_json(read_json(calib));
    capture::Capture refined = with_calibration(r.cap, saved);
    r.sfs = geometry::read_ply(out);
    fit = std::move(saved);
    r.cap = std::move(refined);
  }, [&] {
    if (r.S.calibration_fit) fit = fit_calibration(r.cap, r.sils, r.hopt, r.ctx);
    r.cap = with_calibration(r.cap, fit);
    r.sfs = hull::extract({hull::capture_piece(r.cap, r.sils)}, r.hopt, r.ctx);
    write_json_atomic(calib, fit.to_json());
    geometry::write_ply(out, r.sfs);
  });
  r.report["calibration"] = fit.to_json();
  r.timing["sfs_hull"] = since(t0);
}

namespace {

/// The masks' measured noise (the initial hull's outline gap): the refinements' tolerance, and a
/// warning where the silhouettes disagree a lot.
void note_mask_noise(RunState& r) {
  json& rec = r.report["initial_hull"];
  const double noise = mask_noise_px(rec.value("outline_gap", json::object()));
  r.noise_px = r.S.noise_tolerance ? std::min(noise, kMaxNoiseTolerancePx) : 0.0;
  rec["mask_noise_px"] = noise;
  rec["noise_tolerance_px"] = r.noise_px;
  if (noise > kNoisyMasksPx) {
    char w[256];
    std::snprintf(w, sizeof w, "the silhouettes disagree: the legs' outlines reach %.1f px beyond the plain SFS hull "
                  "(clean masks: under %.1f px); noisy masks or an inexact calibration make the model coarse",
                  noise + kCleanGapPx, kCleanGapPx);
    if (!r.report.contains("warnings")) r.report["warnings"] = json::array();
    r.report["warnings"].push_back(w);
  }
}

}  // namespace

void stage_initial_hull(RunState& r) {
  const auto t0 = Clock::now();
  const StageSpec spec = r.spec("initial_hull");
  const fs::path ply = spec.outputs.at(0), info = spec.outputs.at(1);
  r.stage("initial_hull", [&] { r.initial = geometry::read_ply(ply); }, [&] {
    // The widest window of frames (360, 180, 90 degrees of table rotation, down to
    // init_span_deg) whose rigid hull still explains the window's own silhouettes (covers >=
    // init_coverage of their pixels): every frame for a still subject (the paper's choice),
    // fewer where motion would carve limbs away.
    const silhouette::SilhouetteSet& grown = r.grown();
    const std::vector<double> steps = capture::estimate_turntable_motion(r.cap).steps_deg;
    hull::Options coarse = r.hopt;
    coarse.voxel_m = std::max(r.hopt.voxel_m, 0.01);
    std::vector<double> spans = {360.0, 180.0, 90.0};
    spans.erase(std::remove_if(spans.begin(), spans.end(), [&](double x) { return x <= r.S.init_span_deg; }), spans.end());
    spans.push_back(r.S.init_span_deg);
    double chosen = spans.back();
    json tried = json::array();
    // The last span is taken without a test, except when it is the only one: its coverage
    // still tells whether the subject moved.
    const size_t tests = spans.size() == 1 ? 1 : spans.size() - 1;
    for (size_t i = 0; i < tests; ++i) {
      const silhouette::SilhouetteSet w = frame_window(steps, grown, spans[i]);
      const geometry::Mesh h = hull::extract({hull::capture_piece(r.cap, w)}, coarse, r.ctx);
      const double cov = rigid_coverage(r.cap, r.sils, w, h);
      tried.push_back({{"span_deg", spans[i]}, {"frames", w.frames.size()}, {"coverage", cov}});
      if (cov >= r.S.init_coverage) {
        chosen = spans[i];
        break;
      }
    }
    const silhouette::SilhouetteSet window = frame_window(steps, grown, chosen);
    r.initial = hull::extract({hull::capture_piece(r.cap, window)}, r.hopt, r.ctx);
    write_json_atomic(info, {{"span_deg", chosen}, {"frames", window.frames}, {"tried", tried},
                             {"outline_gap", outline_gap(r.cap, r.sils, r.sfs).to_json()}});
    geometry::write_ply(ply, r.initial);
  });
  r.timing["initial_hull"] = since(t0);
  r.report["initial_hull"] = read_json(info);
  // Motion compensation is needed where the rigid hull of the widest window (every frame) did
  // not explain the silhouettes; only then do early refinements carve with grown silhouettes.
  r.moved = subject_moved(r.report["initial_hull"], r.S.init_coverage);
  r.report["initial_hull"]["subject_moved"] = r.moved;
  note_mask_noise(r);
}

void stage_fit(RunState& r) {
  const auto t0 = Clock::now();
  const fs::path file = r.spec("fit").outputs.at(0);
  // The operator's placement (given now, or saved in the project earlier) replaces the fit.
  if (const auto op = operator_skeleton(r.project, r.options)) {
    r.placed = op->placed;
    if (r.options.skeleton_file) write_file_atomic(file, op->text);
    r.keys["fit"] = hash_text(op->text);
  } else {
    r.stage("fit", [&] { r.placed = load_placed_skeleton(file); }, [&] {
      r.ctx.report(0.0, "fit", "automatic skeleton guess + IK");
      const body::FitResult fit = body::fit_skeleton(body::default_skeleton(), r.initial);
      r.placed = PlacedSkeleton{fit.skeleton, fit.theta, "auto"};
      // A still subject's tracking has no arm motion to follow, only drift to gain.
      if (r.S.arm_freedoms && r.moved) std::tie(r.placed.skeleton, r.placed.pose) = body::with_arm_freedoms(fit.skeleton, fit.theta);
      save_placed_skeleton(file, r.placed);
    });
  }
  r.timing["fit"] = since(t0);
  r.report["skeleton_source"] = r.placed.source;
}

void stage_skin(RunState& r) {
  const auto t0 = Clock::now();
  const fs::path dir = r.spec("skin").outputs.at(0).parent_path();
  r.stage("skin", [&] { r.model = load_skinned_model(dir); }, [&] {
    json warn;
    r.model = skin_posed_hull(r, r.initial, r.placed.pose, &warn);
    save_skinned_model(dir, r.model);
    r.report["skin_report"] = warn;
  });
  r.timing["skin"] = since(t0);
  r.poses.assign(static_cast<size_t>(r.T), r.placed.pose);
  r.skinned_at = r.placed.pose;
  r.snapshot("skin", 0);
  // What every tracking sees: the reconstruct views' exact silhouettes.
  r.tin.cameras = r.cap.cameras;
  r.tin.frames = r.cap.frames;
  r.tin.camera_indices = r.recon;
  set_masks(r, r.tin, r.sils);
  r.topt.optimizer = r.S.optimizer;
  r.topt.backend = r.S.backend;
}

void stage_track(RunState& r, int k) {
  const std::string name = iter_name("track", k);
  const StageSpec spec = r.spec(name);
  const fs::path &poses_file = spec.outputs.at(0), &energy_file = spec.outputs.at(1);
  // The first tracking is of the initial hull (of silhouettes grown by grow_px): against
  // silhouettes grown as much (ProjectSettings::first_track_grown), or the exact ones.
  const bool grown_pass = k == 1 && r.S.first_track_grown && r.S.grow_px > 0;
  json& timing = r.iteration_timing.emplace_back(json::object());
  r.stage(name, [&] {
    r.poses = load_poses(poses_file, r.placed.skeleton);
    const json e = read_json(energy_file);
    if (k == 1) r.initial_energy_cached = e.at("initial");
    timing = e.at("timing");
  }, [&] {
    const auto t0 = Clock::now();
    JobContext sub = r.ctx;
    const double base = static_cast<double>(k - 1) / r.S.iterations;
    sub.on_progress = [&](const ProgressInfo& p) {
      r.ctx.report(base + p.fraction * 0.8 / r.S.iterations, "track",
                   "iteration " + std::to_string(k) + (grown_pass ? ", grown silhouettes: " : ": ") + p.message);
    };
    track::TrackResult tr;
    json proxies = json::array();
    const body::SkinnedModel model = with_proxies(r, &proxies);
    timing["limb_proxies"] = proxies;
    if (grown_pass) {
      // The initial model is the hull of grown silhouettes, a few pixels fatter than the subject
      // everywhere; tracked against the exact silhouettes its fat outline pulls the poses
      // towards wherever it sticks out least. So the first tracking is against silhouettes
      // grown as much as the hull's. The report's energies are against the exact silhouettes.
      const track::TrackProblem exact(model, r.tin, r.topt.weights, r.topt.backend);
      r.initial_energy = exact.energy(r.poses);
      track::TrackInput tg = r.tin;
      set_masks(r, tg, r.grown());
      tr = track::track(model, tg, r.poses, r.topt, sub);
      tr.final = exact.energy(tr.poses, &tr.final_sil_per_frame);
    } else {
      tr = track::track(model, r.tin, r.poses, r.topt, sub);
    }
    hold_still(r, model, tr);
    r.poses = tr.poses;
    if (k == 1 && !r.initial_energy) r.initial_energy = tr.initial;
    timing["track"] = since(t0);
    timing["track_silhouettes"] = grown_pass ? "grown" : "exact";
    json curve = json::array();
    for (const auto& c : tr.curve)
      curve.push_back({{"iteration", c.iteration}, {"level", c.level_factor}, {"seconds", c.seconds}, {"energy", terms_json(c.energy)}});
    save_poses(poses_file, r.placed.skeleton, r.poses);
    write_json_atomic(energy_file, {{"initial", terms_json(k == 1 && r.initial_energy ? *r.initial_energy : tr.initial)},
                                            {"after_track", terms_json(tr.final)}, {"timing", timing}, {"curve", curve}});
  });
  r.per_iteration.push_back(read_json(energy_file).at("after_track"));
  r.snapshot("track", k);
}

void stage_refine(RunState& r, int k) {
  const std::string name = iter_name("refine", k);
  const fs::path info = r.spec(name).outputs.at(2), dir = info.parent_path();
  json& timing = r.iteration_timing.at(static_cast<size_t>(k - 1));
  r.stage(name, [&] {
    r.model = load_skinned_model(dir);
    timing.update(read_json(info));
  }, [&] {
    // Refine: union of per-bone hulls in each bone's frame (Eq. 7), meshed at frame 0.
    const auto t0 = Clock::now();
    json out = json::object();
    r.ctx.report(static_cast<double>(k - 1) / r.S.iterations + 0.8 / r.S.iterations, "refine", "iteration " + std::to_string(k));
    // Where the subject moved, early refinements carve with slightly grown silhouettes (from
    // refine_grow_px down to none at the last iteration): a limb carved away by a tracking error
    // could not be tracked (nor grown back) later. A still subject is carved exactly.
    // Every refinement also tolerates the masks' measured noise (0 for clean masks).
    const double grow = r.noise_px + (r.moved && r.S.iterations > 1
                                          ? r.S.refine_grow_px * static_cast<double>(r.S.iterations - k) / (r.S.iterations - 1)
                                          : 0.0);
    const bool grown = grow > kMinGrowPx;
    out["refine_grow_px"] = grown ? grow : 0.0;
    refine::RefineOptions ropt;
    ropt.outlier_views = r.S.outlier_views;
    const silhouette::SilhouetteSet carve_sils = grown ? grown_set(r.sils, grow) : r.sils;
    json proxies = json::array();
    const body::SkinnedModel carved_by = with_proxies(r, &proxies);
    out["limb_proxies"] = proxies;
    // The union's components: a limb carved apart by mis-tracked frames shows as many dropped.
    hull::Stats union_stats;
    geometry::Mesh refined =
        hull::extract(refine::bone_pieces(carved_by, r.poses, r.cap, carve_sils, ropt), r.hopt, r.ctx, &union_stats);
    out["union"] = {{"components", union_stats.components}, {"dropped_components", union_stats.dropped_components},
                    {"dropped_triangles", union_stats.dropped_triangles}};
    out["refine_hull"] = since(t0);
    if (k == r.S.iterations && r.S.skinned_carve_px > 0) {
      // The last union is carved by the skinned model itself at the poses just tracked with
      // it: what sticks out of a silhouette once posed by Eq. 2.
      r.ctx.check_stop();
      refine::SkinnedCarveOptions co;
      co.voxel_m = r.hopt.voxel_m;
      // Beyond carve_sils, already grown by the noise: 1 px + twice the noise from the exact outline.
      co.tol_px = r.S.skinned_carve_px + r.noise_px;
      const refine::SkinnedCarveResult cr = refine::skinned_carve(refined, carved_by, r.poses, r.cap, carve_sils, co, r.ctx);
      out["skinned_carve"] = {{"seconds", cr.seconds}, {"inside_voxels", cr.inside_voxels}, {"carved_voxels", cr.carved_voxels}};
      refined = cr.mesh;
    }
    r.model = skin_posed_hull(r, refined, r.poses[0], nullptr);
    if (r.S.fit_cycles > 0) {
      // The carved union is a few millimetres off wherever the tracked motion was: the rest
      // shape is fitted to every silhouette at the tracked poses before the next tracking, with
      // the outline's raw reading (the final fits read the corrected one; docs/method.md).
      const auto tf0 = Clock::now();
      refine::SilhouetteFitOptions fo;
      fo.rounds = kIterationFitRounds;
      fo.max_total_m = kIterationFitMaxTotalM;
      fo.outline_correction = kIterationFitOutlineCorrection;
      const refine::SilhouetteFitResult fr = refine::fit_to_silhouettes(r.model, r.poses, r.cap, r.sils, fo, r.ctx);
      r.model = fr.model;
      out["silhouette_fit"] = fit_json(fr, since(tf0));
    }
    out["refine"] = since(t0);
    geometry::write_ply(dir / "mesh.ply", refined);
    save_skinned_model(dir, r.model);
    write_json_atomic(info, out);
    timing.update(out);
  });
  r.skinned_at = r.poses.at(0);
  r.snapshot("refine", k);
}

}  // namespace tt::pipeline
