#include "core/track/tracker.hpp"

#include <atomic>
#include <chrono>
#include <cstdio>

#include "core/track/powell.hpp"
#include "core/util/error.hpp"
#include "core/util/parallel.hpp"

namespace tt::track {

std::string optimizer_name(Optimizer o) { return o == Optimizer::kPowell ? "powell" : "fast"; }

Optimizer parse_optimizer(const std::string& name) {
  if (name == "fast") return Optimizer::kFast;
  if (name == "powell") return Optimizer::kPowell;
  input_error("track: unknown optimizer \"" + name + "\" (expected fast or powell)");
}

TrackResult track_powell(const TrackProblem& P, std::vector<Eigen::VectorXd> poses, const PowellTrackOptions& o,
                         const JobContext& ctx) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  auto seconds = [&] { return std::chrono::duration<double>(Clock::now() - t0).count(); };
  const int T = P.frame_count(), D = P.dof_count();
  for (auto& th : poses) th = P.clamp(th);
  // Per-frame cache: a change of θ_t re-renders frame t only.
  std::vector<Eigen::VectorXd> cached(T);
  std::vector<double> sil(T, 0.0);
  long renders = 0;
  auto split = [&](const Eigen::VectorXd& x) {
    std::vector<Eigen::VectorXd> th(T);
    for (int t = 0; t < T; ++t) th[t] = P.clamp(x.segment(static_cast<Eigen::Index>(t) * D, D));
    return th;
  };
  auto evaluate = [&](const Eigen::VectorXd& x) {
    ctx.check_stop();
    const auto th = split(x);
    std::vector<size_t> changed;
    for (int t = 0; t < T; ++t)
      if (cached[t].size() != D || cached[t] != th[t]) changed.push_back(static_cast<size_t>(t));
    std::atomic<bool> stop{false};
    tt::parallel_for(0, changed.size(), [&](size_t i) {
      if (stop || ctx.stop_requested()) {
        stop = true;
        return;
      }
      const int t = static_cast<int>(changed[i]);
      sil[t] = P.sil_energy(t, th[t]);
      cached[t] = th[t];
    });
    if (stop) {
      for (size_t t : changed) cached[t].resize(0);  // some frames may be stale
      throw Cancelled();
    }
    renders += static_cast<long>(changed.size());
    return P.combine(sil, th);
  };
  Eigen::VectorXd x(static_cast<Eigen::Index>(T) * D);
  for (int t = 0; t < T; ++t) x.segment(static_cast<Eigen::Index>(t) * D, D) = poses[t];
  TrackResult res;
  res.optimizer = "powell";
  res.initial = evaluate(x);
  res.curve.push_back({0, 1, res.initial, seconds(), renders});
  // Initial directions: the coordinate axes, scaled to a typical step of each freedom.
  std::vector<Eigen::VectorXd> dirs;
  const auto& skel = P.model().skeleton;
  for (int t = 0; t < T; ++t) {
    int i = 0;
    for (const auto& b : skel.bones)
      for (const auto& d : b.dofs) {
        Eigen::VectorXd u = Eigen::VectorXd::Zero(x.size());
        u[static_cast<Eigen::Index>(t) * D + i++] =
            d.type == body::DofType::kRotation ? o.rot_step_deg : o.trans_step_m;
        dirs.push_back(std::move(u));
      }
  }
  PowellOptions po;
  po.ftol = o.ftol;
  po.max_iterations = o.max_iterations;
  po.max_evaluations = o.max_evaluations;
  po.line_tol = o.line_tol;
  po.project = [&](const Eigen::VectorXd& v) {
    Eigen::VectorXd c = v;
    for (int t = 0; t < T; ++t) c.segment(static_cast<Eigen::Index>(t) * D, D) = P.clamp(v.segment(static_cast<Eigen::Index>(t) * D, D));
    return c;
  };
  const int lines_per_iteration = static_cast<int>(dirs.size()) + 1;
  po.on_step = [&](int iteration, int line, double f) {
    ctx.check_stop();
    if (line < 0) return;
    if (line % 25 == 0) {
      char msg[160];
      std::snprintf(msg, sizeof msg, "iteration %d line %d/%d E=%.5f", iteration + 1,
                    (line - 1) % lines_per_iteration + 1, lines_per_iteration, f);
      const double frac = std::min(1.0, (iteration + static_cast<double>((line - 1) % lines_per_iteration) / lines_per_iteration) /
                                            std::max(1, o.max_iterations));
      ctx.report(frac, "track", msg);
    }
  };
  // Record the curve per iteration: wrap the objective to remember the best point seen, which
  // is Powell's current point at the end of every line search.
  Eigen::VectorXd best_x = x;
  double best_f = res.initial.total;
  auto f = [&](const Eigen::VectorXd& v) {
    const double e = evaluate(v).total;
    if (e < best_f) best_f = e, best_x = v;
    return e;
  };
  int recorded = 0;
  auto inner_step = po.on_step;
  po.on_step = [&](int iteration, int line, double fv) {
    inner_step(iteration, line, fv);
    if (line < 0 && iteration + 1 > recorded) {
      recorded = iteration + 1;
      res.curve.push_back({recorded, 1, evaluate(best_x), seconds(), renders});
    }
  };
  const PowellResult pr = powell_minimize(f, x, std::move(dirs), po);
  const Eigen::VectorXd xf = best_f < pr.f ? best_x : pr.x;
  res.poses = split(xf);
  res.final = evaluate(xf);
  res.final_sil_per_frame = sil;  // the cache now holds the frames of xf
  if (recorded < pr.iterations) res.curve.push_back({pr.iterations, 1, res.final, seconds(), renders});
  res.evaluations = renders;
  res.seconds = seconds();
  return res;
}

TrackResult track(const body::SkinnedModel& model, const TrackInput& input,
                  const std::vector<Eigen::VectorXd>& initial_poses, const TrackOptions& options, const JobContext& ctx) {
  const TrackProblem problem(model, input, options.weights, options.backend);
  const int T = problem.frame_count(), D = problem.dof_count();
  if (initial_poses.size() != 1 && static_cast<int>(initial_poses.size()) != T)
    input_error("track: " + std::to_string(initial_poses.size()) + " initial poses for " + std::to_string(T) +
                " frames (give 1 or one per frame)");
  for (size_t t = 0; t < initial_poses.size(); ++t)
    if (initial_poses[t].size() != D)
      input_error("track: initial pose " + std::to_string(t) + " has " + std::to_string(initial_poses[t].size()) +
                  " values, the skeleton " + std::to_string(D) + " freedoms");
  std::vector<Eigen::VectorXd> poses(T);
  for (int t = 0; t < T; ++t) poses[t] = initial_poses.size() == 1 ? initial_poses[0] : initial_poses[t];
  ctx.report(0.0, "track", optimizer_name(options.optimizer));
  TrackResult r = options.optimizer == Optimizer::kPowell ? track_powell(problem, poses, options.powell, ctx)
                                                          : track_fast(problem, poses, options.fast, ctx);
  ctx.report(1.0, "track", "done");
  return r;
}

nlohmann::json energy_to_json(const EnergyTerms& e) {
  return {{"sil", e.sil}, {"kin", e.kin}, {"smooth", e.smooth}, {"total", e.total}};
}

nlohmann::json track_result_to_json(const body::Skeleton& s, const TrackResult& r) {
  nlohmann::json curve = nlohmann::json::array();
  for (const auto& c : r.curve)
    curve.push_back({{"iteration", c.iteration},
                     {"level_factor", c.level_factor},
                     {"seconds", c.seconds},
                     {"evaluations", c.evaluations},
                     {"energy", energy_to_json(c.energy)}});
  nlohmann::json poses = nlohmann::json::array();
  for (const auto& p : r.poses) poses.push_back(body::pose_to_json(s, p));
  return {{"optimizer", r.optimizer},
          {"seconds", r.seconds},
          {"evaluations", r.evaluations},
          {"units", "E_sil: XOR / (width*height) summed over images; E_kin: metres^2; E_smooth: radians^2 (metres^2 for translations)"},
          {"initial", energy_to_json(r.initial)},
          {"final", energy_to_json(r.final)},
          {"curve", curve},
          {"poses", poses}};
}

std::vector<Eigen::VectorXd> poses_from_json(const body::Skeleton& s, const nlohmann::json& j, const std::string& where) {
  std::vector<Eigen::VectorXd> out;
  const nlohmann::json& arr = j.is_object() && j.contains("poses")    ? j.at("poses")
                              : j.is_object() && j.contains("frames") ? j.at("frames")
                                                                      : j;
  if (!arr.is_array()) input_error(where + ": expected an array of poses (or an object with \"poses\" or \"frames\")");
  for (size_t t = 0; t < arr.size(); ++t) {
    // {dof: value} or {"index": t, "pose": {dof: value}} (ground_truth/joint_angles.json)
    const nlohmann::json& pj = arr[t].is_object() && arr[t].contains("pose") ? arr[t].at("pose") : arr[t];
    out.push_back(body::pose_from_json(s, pj, where + ": frame " + std::to_string(t)));
  }
  return out;
}

}  // namespace tt::track
