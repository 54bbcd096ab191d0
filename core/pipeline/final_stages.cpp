// The stages after the iterations: the final model's fits and tracking passes, texture and
// export, evaluation (method_stages.hpp).
#include <algorithm>
#include <chrono>

#include "core/geometry/ply_io.hpp"
#include "core/pipeline/evaluate.hpp"
#include "core/pipeline/method_stages.hpp"
#include "core/pipeline/quality_gate.hpp"
#include "core/pipeline/stages.hpp"
#include "core/refine/silhouette_fit.hpp"
#include "core/util/file_io.hpp"
#include "core/util/parallel.hpp"

namespace tt::pipeline {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

namespace {

double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }


json topology_json(const geometry::Mesh& m) {
  const auto t = geometry::analyse_topology(m);
  return {{"vertices", m.vertices.size()}, {"triangles", m.triangles.size()}, {"closed", t.closed},
          {"manifold", t.manifold}, {"components", t.components}};
}

/// Frames whose E_sil is more than kOutlierSilFactor times the median of all frames (worst
/// first, at most kMaxOutlierFrames).
std::vector<int> outlier_frames(const std::vector<double>& sil) {
  if (sil.size() < 3) return {};
  std::vector<double> sorted = sil;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  const double med = sorted[sorted.size() / 2];
  std::vector<int> out;
  for (size_t t = 0; t < sil.size(); ++t)
    if (sil[t] > kOutlierSilFactor * med) out.push_back(static_cast<int>(t));
  std::sort(out.begin(), out.end(), [&](int a, int b) { return sil[static_cast<size_t>(a)] > sil[static_cast<size_t>(b)]; });
  if (out.size() > static_cast<size_t>(kMaxOutlierFrames)) out.resize(kMaxOutlierFrames);
  return out;
}

/// The appearance term's images (band-passed colour of every reconstruct view) into r.tin.photo,
/// when the capture has them; the report's "appearance" entry.
json load_photo_images(RunState& r, double weight) {
  json appearance = {{"weight", weight}};
  if (weight <= 0) return appearance;
  const auto t0 = Clock::now();
  bool have = true;
  for (int c : r.recon)
    for (int t = 0; t < r.T && have; ++t) have = fs::exists(r.cap.image_path(c, t));
  if (have) {
    const size_t V = r.recon.size();
    r.tin.photo.assign(static_cast<size_t>(r.T), std::vector<cv::Mat>(V));
    tt::parallel_for(0, static_cast<size_t>(r.T) * V, [&](size_t i) {
      r.tin.photo[i / V][i % V] = track::photometric_image(r.cap.load_image(r.recon[i % V], static_cast<int>(i / V)));
    });
  } else {
    appearance["weight"] = 0.0;
    appearance["note"] = "the capture has no colour image for every reconstruct view: silhouettes only";
  }
  appearance["load_seconds"] = since(t0);
  return appearance;
}

/// One tracking pass of the final step: full resolution only (the poses are close already), at
/// most lm LM iterations (fast) or powell passes (Powell) when given.
track::TrackResult final_pass(const RunState& r, const std::vector<Eigen::VectorXd>& init, int lm, int powell,
                              const std::string& label, double fraction0, double span, double photo_w) {
  JobContext sub = r.ctx;
  sub.on_progress = [&](const ProgressInfo& p) { r.ctx.report(fraction0 + span * p.fraction, "track", label + p.message); };
  track::TrackOptions fopt = r.topt;
  fopt.fast.pyramid = {1};
  fopt.fast.photo_weight = r.tin.photo.empty() ? 0.0 : photo_w;
  if (lm > 0) fopt.fast.iterations = lm;
  if (powell > 0) fopt.powell.max_iterations = powell;
  return track::track(r.model, r.tin, init, fopt, sub);
}

/// Cycles of (silhouette fit of the rest shape, weights and joints; short tracking pass), the
/// last pass running to convergence. The final fits move the shape more smoothly than the
/// iterations' (kFinalFitSmooth) and fit the weights and joints too (docs/method.md).
track::TrackResult fit_cycles(RunState& r, json& appearance, double photo_w) {
  refine::SilhouetteFitOptions fit;
  fit.smooth = kFinalFitSmooth;
  fit.fit_weights = r.S.fit_weights;
  fit.fit_joints = r.S.fit_joints;
  track::TrackResult tr;
  const int passes = std::max(r.S.fit_cycles, 1);
  for (int c = 1; c <= passes; ++c) {
    const bool last = c == passes;
    if (r.S.fit_cycles > 0) {
      r.ctx.check_stop();
      const auto t0 = Clock::now();
      r.ctx.report(0.9, "refine", "silhouette fit " + std::to_string(c) + "/" + std::to_string(r.S.fit_cycles));
      const refine::SilhouetteFitResult fr = refine::fit_to_silhouettes(r.model, r.poses, r.cap, r.sils, fit, r.ctx);
      r.model = fr.model;
      r.fit_cycles.push_back(fit_json(fr, since(t0)));
    }
    const auto tq = Clock::now();
    const int lm = last ? (r.tin.photo.empty() ? 0 : kLastPassPhotoLm) : kCyclePassLm;
    tr = final_pass(r, r.poses, lm, last ? 0 : kCyclePassPowell, "final model: ", 0.9, 0.05, photo_w);
    hold_still(r, r.model, tr);
    r.poses = tr.poses;
    if (last && tr.photo_pairs > 0)
      appearance.update({{"samples", tr.photo_samples}, {"pairs", tr.photo_pairs}, {"gradient_scale", tr.photo_scale}});
    if (!r.fit_cycles.empty()) r.fit_cycles.back()["track_seconds"] = since(tq);
  }
  return tr;
}

/// A frame whose E_sil stands far above the others' is usually a local minimum (a limb tracked
/// in a wrong place in front of the body): such frames start once more from their previous
/// neighbour's pose, then from their next one's; a restart is kept when Eq. 3's total falls.
void restart_outliers(RunState& r, track::TrackResult& tr, double photo_w) {
  for (int side : {-1, +1}) {
    const std::vector<int> bad = outlier_frames(tr.final_sil_per_frame);
    if (bad.empty()) break;
    std::vector<Eigen::VectorXd> init = r.poses;
    json tried = json::array();
    for (int t : bad) {
      const int n = t + side;
      if (n < 0 || n >= r.T || std::find(bad.begin(), bad.end(), n) != bad.end()) continue;
      init[static_cast<size_t>(t)] = r.poses[static_cast<size_t>(n)];
      tried.push_back(t);
    }
    if (tried.empty()) continue;
    r.ctx.check_stop();
    const auto t0 = Clock::now();
    const track::TrackResult rt = final_pass(r, init, kRestartIterations, kRestartIterations,
                                             "restart of " + std::to_string(tried.size()) + " outlier frame(s): ", 0.95, 0.0, photo_w);
    const bool kept = rt.final.total < tr.final.total;
    r.restarts.push_back({{"frames", tried}, {"from", side < 0 ? "previous" : "next"}, {"total_before", tr.final.total},
                          {"total_after", rt.final.total}, {"kept", kept}, {"seconds", since(t0)}});
    if (kept) {
      tr = rt;
      r.poses = rt.poses;
    }
  }
}

}  // namespace

void stage_final(RunState& r) {
  const auto t0 = Clock::now();
  const StageSpec spec = r.spec("final");
  const fs::path &poses_file = spec.outputs.at(0), &energy_file = spec.outputs.at(1), fin = poses_file.parent_path();
  if (r.S.iterations > 0) {
    r.stage("final", [&] {
      r.poses = load_poses(poses_file, r.placed.skeleton);
      r.model = load_skinned_model(fin);
      const json fe = read_json(energy_file);
      r.final_energy = fe.at("after_track");
      r.sil_per_frame = fe.value("sil_per_frame", std::vector<double>{});
      r.fit_cycles = fe.value("silhouette_fit", json::array());
      r.restarts = fe.value("restarts", json::array());
      r.appearance = fe.value("appearance", json());
    }, [&] {
      // The appearance term compares the band-passed colour images of the reconstruct cameras;
      // without images (a capture of masks only) the passes use the silhouettes alone.
      const double photo_w = r.S.optimizer == track::Optimizer::kFast ? r.S.photo_weight : 0.0;
      r.appearance = load_photo_images(r, photo_w);
      track::TrackResult tr = fit_cycles(r, r.appearance, photo_w);
      if (!r.holds_still()) restart_outliers(r, tr, photo_w);  // one pose: no frame to restart
      r.final_energy = terms_json(tr.final);
      r.sil_per_frame = tr.final_sil_per_frame;
      save_skinned_model(fin, r.model);
      save_poses(poses_file, r.model.skeleton, r.poses);
      write_json_atomic(energy_file, {{"initial", terms_json(tr.initial)}, {"after_track", r.final_energy},
                                      {"sil_per_frame", r.sil_per_frame}, {"silhouette_fit", r.fit_cycles},
                                      {"restarts", r.restarts}, {"appearance", r.appearance}});
    });
    r.snapshot("track", r.S.iterations + 1);
  } else {
    r.keys["final"] = r.keys.at("skin");
  }
  r.timing["final_track"] = since(t0);
  save_skinned_model(fin, r.model);
  save_poses(poses_file, r.model.skeleton, r.poses);
  geometry::write_ply(r.project.path("model.ply"), body::pose_mesh(r.model, r.poses[0]));
}

void stage_texture(RunState& r) {
  if (!r.options.texture) {
    r.timing["texture"] = 0.0;
    r.timing["export"] = 0.0;
    return;
  }
  r.stage("texture", [&] {
    r.timing["texture"] = 0.0;
    r.timing["export"] = 0.0;
  }, [&] {
    r.ctx.report(0.95, "texture", "baking");
    const StageTiming st = texture_and_export(r.project, r.cap, r.model, r.poses, r.S.texture_size, r.ctx);
    r.timing["texture"] = st.texture_s;
    r.timing["export"] = st.export_s;
  });
}

void stage_evaluate(RunState& r) {
  // The energy after refinement is re-evaluated by the tracker's own energy.
  json energy;
  if (r.initial_energy) energy["initial"] = terms_json(*r.initial_energy);
  else if (!r.initial_energy_cached.is_null()) energy["initial"] = r.initial_energy_cached;
  energy["per_iteration"] = r.per_iteration;
  if (!r.final_energy.is_null()) energy["final"] = r.final_energy;  // the final model tracked once more
  if (static_cast<int>(r.sil_per_frame.size()) != r.T)  // no final tracking pass (0 iterations): evaluate it
    track::TrackProblem(r.model, r.tin, r.topt.weights, r.topt.backend).energy(r.poses, &r.sil_per_frame);
  energy["sil_per_frame"] = r.sil_per_frame;
  energy["units"] = "sil: XOR pixels / image area summed over images (Eq. 4); kin: see track/track_problem.hpp; smooth: radians^2 (metres^2 for translations), Eq. 5";
  r.report["energy"] = energy;
  r.report["silhouette_fit"] = r.fit_cycles;
  r.report["restarts"] = r.restarts;
  if (!r.appearance.is_null()) r.report["appearance"] = r.appearance;

  r.ctx.report(0.98, "eval", "held-out Jaccard and ground truth");
  const json eval = evaluate_models(r.cap, r.sfs, r.initial, r.model, r.poses, r.project.path(""));
  for (auto& [k, v] : eval.items()) r.report[k] = v;
  r.report["model"] = topology_json(body::pose_mesh(r.model, r.poses[0]));
  // The quality gate: the model against its own (reconstruct views') silhouettes.
  const QualityGate gate = quality_gate(r.cap, r.sils, r.model, r.poses);
  r.report["quality"] = gate.poor ? "poor" : "good";
  r.report["quality_gate"] = gate.figures;
  if (!r.report.contains("warnings")) r.report["warnings"] = json::array();
  if (gate.poor) r.report["warnings"].push_back(gate.warning);
}

}  // namespace tt::pipeline
