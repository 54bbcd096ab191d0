// turntable track CAPTURE: recover the joint angles of every frame (paper Sec. 3.2).
//   --model DIR --init POSES   a skinned model folder (rest.ply, weights.json, skeleton.json) and
//                              its starting pose(s) (poses.json: one pose = the paper's start)
//   --truth                    a synthetic mannequin capture: track with the true rest shape and
//                              weights from frame 0's true pose, and score against the truth
#include <cstdio>
#include <iostream>

#include "app/command.hpp"
#include "core/capture/capture.hpp"
#include "core/pipeline/project.hpp"
#include "core/synth/subject.hpp"
#include "core/track/tracker.hpp"
#include "core/util/error.hpp"
#include "core/util/file_io.hpp"

namespace {

struct TrackArgs {
  std::string capture, model, init, out, optimizer = "fast", renderer = "cpu";
  bool truth = false, json = false, quiet = false;
  int powell_iterations = 20;
};

double mean_abs_rotation_error(const tt::body::Skeleton& s, const std::vector<Eigen::VectorXd>& a,
                               const std::vector<Eigen::VectorXd>& b) {
  double sum = 0;
  int n = 0;
  for (size_t t = 0; t < a.size(); ++t) {
    int i = 0;
    for (const auto& bone : s.bones)
      for (const auto& d : bone.dofs) {
        if (d.type == tt::body::DofType::kRotation) sum += std::abs(a[t][i] - b[t][i]), ++n;
        ++i;
      }
  }
  return sum / std::max(n, 1);
}

int run(const TrackArgs& a) {
  using namespace tt;
  const capture::Capture cap = capture::read_capture(a.capture);
  const track::TrackInput input = track::make_track_input(cap);
  body::SkinnedModel model;
  std::vector<Eigen::VectorXd> init, truth;
  if (a.truth) {
    const fs::path gt = cap.root / "ground_truth" / "joint_angles.json";
    if (!fs::exists(gt)) input_error(gt.string() + ": --truth needs a synthetic capture with ground truth");
    const nlohmann::json j = read_json(gt);
    if (j.value("subject", std::string()) != "mannequin")
      input_error(gt.string() + ": subject \"" + j.value("subject", std::string()) +
                  "\": --truth knows the true model of the mannequin only (use --model)");
    model = synth::mannequin().model;
    truth = track::poses_from_json(model.skeleton, j, gt.string());
    if (static_cast<int>(truth.size()) != input.frame_count())
      input_error(gt.string() + ": " + std::to_string(truth.size()) + " poses for " +
                  std::to_string(input.frame_count()) + " frames");
    init = {truth[0]};
  } else {
    if (a.model.empty() || a.init.empty()) input_error("track: give --model DIR and --init POSES, or --truth");
    model = pipeline::load_skinned_model(a.model);
    init = track::poses_from_json(model.skeleton, read_json(a.init), a.init);
  }
  track::TrackOptions o;
  o.optimizer = track::parse_optimizer(a.optimizer);
  o.backend = track::parse_backend(a.renderer);
  o.powell.max_iterations = a.powell_iterations;
  const track::TrackResult r = track::track(model, input, init, o, app::cli_job(a.quiet));
  app::end_progress();
  nlohmann::json j = track::track_result_to_json(model.skeleton, r);
  if (!truth.empty()) {
    const track::TrackProblem p(model, input, o.weights);
    double drift = 0;
    for (size_t t = 0; t < r.poses.size(); ++t) {
      const auto x = p.foot_points(r.poses[t]), y = p.foot_points(truth[t]);
      for (size_t i = 0; i < x.size(); ++i) drift = std::max(drift, (x[i] - y[i]).norm());
    }
    j["truth"] = {{"mean_abs_joint_error_deg", mean_abs_rotation_error(model.skeleton, r.poses, truth)},
                  {"initial_mean_abs_joint_error_deg",
                   mean_abs_rotation_error(model.skeleton, std::vector<Eigen::VectorXd>(truth.size(), truth[0]), truth)},
                  {"max_foot_drift_m", drift},
                  {"energy", track::energy_to_json(p.energy(truth))}};
  }
  if (!a.out.empty()) write_json_atomic(a.out, j);
  if (a.json) {
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::printf("%s: %d frames x %d cameras, %.2f s, %ld frame renders\n", r.optimizer.c_str(), input.frame_count(),
              input.view_count(), r.seconds, r.evaluations);
  for (const auto& c : r.curve)
    std::printf("  iteration %3d  1/%d res  E_sil %.5f  E_kin %.3e  E_smooth %.3e  E %.5f  %.2f s\n", c.iteration,
                c.level_factor, c.energy.sil, c.energy.kin, c.energy.smooth, c.energy.total, c.seconds);
  std::printf("E: %.5f -> %.5f (E_sil %.5f -> %.5f)\n", r.initial.total, r.final.total, r.initial.sil, r.final.sil);
  if (j.contains("truth"))
    std::printf("truth: mean |joint-angle error| %.2f deg (start %.2f), max foot drift %.2f cm, E at truth %.5f\n",
                j["truth"]["mean_abs_joint_error_deg"].get<double>(),
                j["truth"]["initial_mean_abs_joint_error_deg"].get<double>(),
                100 * j["truth"]["max_foot_drift_m"].get<double>(), j["truth"]["energy"]["total"].get<double>());
  return 0;
}

tt::app::Registrar reg("track", "Track the joint angles of a skinned model through a capture (fast LM or the paper's Powell)",
                       [](CLI::App& sub) -> tt::app::RunFn {
                         auto a = std::make_shared<TrackArgs>();
                         sub.add_option("capture", a->capture, "Capture folder (with masks/)")->required();
                         sub.add_option("--model", a->model, "Skinned model folder (rest.ply, weights.json, skeleton.json)");
                         sub.add_option("--init", a->init, "Starting pose(s): poses.json (one pose, or one per frame)");
                         sub.add_flag("--truth", a->truth, "Synthetic mannequin capture: true model, start at frame 0's true pose, score");
                         sub.add_option("--optimizer", a->optimizer, "fast | powell")->capture_default_str();
                         sub.add_option("--renderer", a->renderer, "cpu | gl")->capture_default_str();
                         sub.add_option("--powell-iterations", a->powell_iterations, "Powell: passes over all directions")
                             ->capture_default_str();
                         sub.add_option("--out", a->out, "Write the result (poses, energy curve) as JSON");
                         sub.add_flag("--json", a->json, "Print the result as JSON");
                         sub.add_flag("--quiet", a->quiet, "No progress output");
                         return [a] { return run(*a); };
                       });

}  // namespace
