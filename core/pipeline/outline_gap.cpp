#include "core/pipeline/outline_gap.hpp"

#include <algorithm>

#include <opencv2/imgproc.hpp>

#include "core/pipeline/evaluate.hpp"

namespace tt::pipeline {

nlohmann::json OutlineGap::to_json() const {
  return {{"legs_mean_px", legs_mean}, {"legs_samples", legs_samples}, {"all_median_px", all_median}, {"hist", hist}};
}

double mask_noise_px(const nlohmann::json& outline_gap) {
  return std::max(0.0, outline_gap.value("legs_mean_px", kCleanGapPx) - kCleanGapPx);
}

namespace {

struct ViewGaps {
  std::vector<float> all;
  double legs_sum = 0;
  long long legs = 0;
};

/// The gaps of one view: the distance of each outline pixel of `sil` to the nearest pixel of
/// `rendered` (0 on it); those in the lowest kLegsShare of the silhouette's rows also summed.
void view_gaps(const cv::Mat& sil, const cv::Mat& rendered, ViewGaps& out) {
  const cv::Rect box = cv::boundingRect(sil);
  if (box.empty()) return;
  cv::Mat outside, dist, eroded;
  cv::compare(rendered, 0, outside, cv::CMP_EQ);
  cv::distanceTransform(outside, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  cv::erode(sil, eroded, cv::Mat());
  const int legs_from = box.y + static_cast<int>((1.0 - kLegsShare) * box.height);
  for (int y = box.y; y < box.y + box.height; ++y) {
    const uchar* s = sil.ptr<uchar>(y);
    const uchar* e = eroded.ptr<uchar>(y);
    const float* d = dist.ptr<float>(y);
    for (int x = box.x; x < box.x + box.width; ++x) {
      if (!s[x] || e[x]) continue;
      out.all.push_back(d[x]);
      if (y >= legs_from) {
        out.legs_sum += std::min(d[x], kGapClipPx);
        ++out.legs;
      }
    }
  }
}

}  // namespace

OutlineGap outline_gap(const capture::Capture& cap, const silhouette::SilhouetteSet& sils, const geometry::Mesh& hull) {
  OutlineGap g;
  const size_t F = sils.frames.size();
  std::vector<ViewGaps> per_view(sils.cameras.size() * F);  // camera-major, as sils.items
  render_views(cap, sils.cameras, sils.frames, hull, [&](int) { return hull.vertices; },
               [&](size_t k, size_t i, const cv::Mat& rendered) { view_gaps(sils.items[k * F + i]->mask(), rendered, per_view[k * F + i]); });
  std::vector<float> all;
  double legs_sum = 0;
  for (const auto& v : per_view) {
    all.insert(all.end(), v.all.begin(), v.all.end());
    legs_sum += v.legs_sum;
    g.legs_samples += v.legs;
  }
  g.legs_mean = g.legs_samples ? legs_sum / static_cast<double>(g.legs_samples) : 0.0;
  g.hist.assign(41, 0);
  for (float x : all) g.hist[std::min<size_t>(40, static_cast<size_t>(x * 4))]++;
  if (!all.empty()) {
    std::nth_element(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(all.size() / 2), all.end());
    g.all_median = all[all.size() / 2];
  }
  return g;
}

}  // namespace tt::pipeline
