#include "core/silhouette/medial_axis.hpp"

#include <limits>
#include <vector>

#include <opencv2/imgproc.hpp>
#include <opencv2/ximgproc.hpp>

namespace tt::silhouette {

cv::Mat medial_axis(const cv::Mat& mask) {
  CV_Assert(mask.type() == CV_8UC1);
  cv::Mat bin = mask >= 128, opened, axis;
  cv::morphologyEx(bin, opened, cv::MORPH_OPEN, cv::getStructuringElement(cv::MORPH_RECT, {3, 3}));
  cv::ximgproc::thinning(opened, axis, cv::ximgproc::THINNING_ZHANGSUEN);
  return axis;
}

std::optional<Eigen::Vector2d> nearest_axis_point(const cv::Mat& axis, const Eigen::Vector2d& uv, double max_px) {
  if (axis.empty()) return std::nullopt;
  std::vector<cv::Point> pts;
  cv::findNonZero(axis, pts);
  double best = max_px * max_px;
  std::optional<Eigen::Vector2d> out;
  for (const auto& p : pts) {
    const double d2 = (Eigen::Vector2d(p.x, p.y) - uv).squaredNorm();
    if (d2 <= best) {
      best = d2;
      out = Eigen::Vector2d(p.x, p.y);
    }
  }
  return out;
}

}  // namespace tt::silhouette
