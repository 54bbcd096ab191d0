#include "core/pipeline/outline_gap.hpp"

#include <algorithm>

#include <opencv2/imgproc.hpp>

#include "core/pipeline/evaluate.hpp"
#include "core/util/parallel.hpp"

namespace tt::pipeline {

nlohmann::json OutlineGap::to_json() const {
  return {{"legs_mean_px", legs_mean}, {"legs_samples", legs_samples}, {"all_median_px", all_median}, {"hist", hist}};
}

double mask_noise_px(const nlohmann::json& outline_gap) {
  return std::max(0.0, outline_gap.value("legs_mean_px", kCleanGapPx) - kCleanGapPx);
}

namespace {

/// Distances beyond this need not be exact (the histogram's last bin starts at 10 px, the legs'
/// gaps are clipped at 8 px): the distance transform runs over the outline's box grown by it.
constexpr int kExactReachPx = 16;

struct ViewGaps {
  std::vector<float> all;
  double legs_sum = 0;
  long long legs = 0;
};

}  // namespace

Outlines::Outlines(const silhouette::SilhouetteSet& sils) : sils_(sils), views_(sils.items.size()) {
  tt::parallel_for(0, sils.items.size(), [&](size_t v) {
    const cv::Mat sil = sils.items[v]->mask();
    View& out = views_[v];
    out.box = cv::boundingRect(sil);
    if (out.box.empty()) return;
    cv::Mat eroded;
    cv::erode(sil, eroded, cv::Mat());
    const int legs_from = out.box.y + static_cast<int>((1.0 - kLegsShare) * out.box.height);
    out.legs_from = std::string::npos;
    for (int y = out.box.y; y < out.box.y + out.box.height; ++y) {
      if (y == legs_from) out.legs_from = out.pixels.size();
      const uchar* s = sil.ptr<uchar>(y);
      const uchar* e = eroded.ptr<uchar>(y);
      for (int x = out.box.x; x < out.box.x + out.box.width; ++x)
        if (s[x] && !e[x]) out.pixels.emplace_back(x, y);
    }
    if (out.legs_from == std::string::npos) out.legs_from = out.pixels.size();
  });
}

OutlineGap Outlines::gap(const capture::Capture& cap, const geometry::Mesh& hull) const {
  OutlineGap g;
  const size_t F = sils_.frames.size();
  std::vector<ViewGaps> per_view(views_.size());  // camera-major, as sils.items
  render_views(cap, sils_.cameras, sils_.frames, hull, [&](int) { return hull.vertices; },
               [&](size_t k, size_t i, const cv::Mat& rendered) {
                 const View& v = views_[k * F + i];
                 if (v.pixels.empty()) return;
                 const cv::Rect roi = (v.box + cv::Size(2 * kExactReachPx, 2 * kExactReachPx) -
                                       cv::Point(kExactReachPx, kExactReachPx)) & cv::Rect(0, 0, rendered.cols, rendered.rows);
                 cv::Mat outside, dist;
                 cv::compare(rendered(roi), 0, outside, cv::CMP_EQ);
                 cv::distanceTransform(outside, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE);
                 ViewGaps& out = per_view[k * F + i];
                 out.all.reserve(v.pixels.size());
                 for (size_t j = 0; j < v.pixels.size(); ++j) {
                   const float d = dist.at<float>(v.pixels[j].y - roi.y, v.pixels[j].x - roi.x);
                   out.all.push_back(d);
                   if (j >= v.legs_from) {
                     out.legs_sum += std::min(d, kGapClipPx);
                     ++out.legs;
                   }
                 }
               });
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

OutlineGap outline_gap(const capture::Capture& cap, const silhouette::SilhouetteSet& sils, const geometry::Mesh& hull) {
  return Outlines(sils).gap(cap, hull);
}

}  // namespace tt::pipeline
