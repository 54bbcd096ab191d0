#include "core/pipeline/quality_gate.hpp"

#include <algorithm>
#include <cstdio>

#include "core/pipeline/evaluate.hpp"

namespace tt::pipeline {

using nlohmann::json;

namespace {

struct View {
  int camera = 0, frame = 0;
  double jaccard = 1;
};

std::string fixed3(double x) {
  char b[16];
  std::snprintf(b, sizeof b, "%.3f", x);
  return b;
}

/// The warning line: the cameras below the mean threshold and the worst views.
std::string warning_line(const capture::Capture& cap, const std::vector<std::pair<int, double>>& poor_cameras,
                         const std::vector<View>& worst) {
  std::string w = "quality poor: the model explains its own silhouettes badly (view Jaccard against the input";
  for (const auto& [c, m] : poor_cameras)
    w += "; camera " + cap.cameras[static_cast<size_t>(c)].name + " mean " + fixed3(m) + " < " + fixed3(kPoorCameraJaccard);
  w += "); worst views:";
  for (size_t i = 0; i < worst.size(); ++i)
    w += std::string(i ? "," : "") + " camera " + cap.cameras[static_cast<size_t>(worst[i].camera)].name + " frame " +
         std::to_string(worst[i].frame) + " " + fixed3(worst[i].jaccard);
  return w;
}

}  // namespace

QualityGate quality_gate(const capture::Capture& cap, const silhouette::SilhouetteSet& sils,
                         const body::SkinnedModel& model, const std::vector<Eigen::VectorXd>& poses) {
  const auto per_view = view_jaccard(cap, sils.cameras, [&](int c, int t) { return sils.at(c, t)->mask(); }, model.rest,
                                     [&](int t) { return body::pose_mesh(model, poses[static_cast<size_t>(t)]).vertices; });
  QualityGate g;
  json views = json::object(), means = json::object();
  std::vector<View> all;
  std::vector<std::pair<int, double>> poor_cameras;
  for (size_t k = 0; k < sils.cameras.size(); ++k) {
    const int c = sils.cameras[k];
    std::vector<double> v;
    for (size_t t = 0; t < per_view.size(); ++t) {
      v.push_back(per_view[t][k]);
      all.push_back({c, static_cast<int>(t), per_view[t][k]});
    }
    double mean = 0;
    for (double x : v) mean += x / static_cast<double>(v.size());
    views[cap.cameras[static_cast<size_t>(c)].name] = v;
    means[cap.cameras[static_cast<size_t>(c)].name] = mean;
    if (mean < kPoorCameraJaccard) poor_cameras.push_back({c, mean});
  }
  std::stable_sort(all.begin(), all.end(), [](const View& a, const View& b) { return a.jaccard < b.jaccard; });
  if (all.size() > 3) all.resize(3);
  json worst = json::array();
  for (const View& v : all)
    worst.push_back({{"camera", cap.cameras[static_cast<size_t>(v.camera)].name}, {"frame", v.frame}, {"jaccard", v.jaccard}});
  g.poor = !poor_cameras.empty() || (!all.empty() && all.front().jaccard < kPoorViewJaccard);
  if (g.poor) g.warning = warning_line(cap, poor_cameras, all);
  g.figures = {{"view_jaccard", views}, {"camera_mean", means}, {"worst_views", worst},
               {"thresholds", {{"camera_mean", kPoorCameraJaccard}, {"view", kPoorViewJaccard}}}};
  return g;
}

}  // namespace tt::pipeline
