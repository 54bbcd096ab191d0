#pragma once
// The medial axis of a silhouette (issue 24, item 2: the studio's snap-to-silhouette): a limb's
// joints lie near the middle line of its silhouette, so a joint dropped near a limb can be put on
// that line.
#include <optional>

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace tt::silhouette {

/// The one-pixel-wide medial axis of a mask (CV_8UC1, >= 128 inside): Zhang-Suen thinning
/// (OpenCV's ximgproc) of the mask opened by a 3x3 square (so that single noisy pixels make no
/// spurs). CV_8UC1, 255 on the axis.
cv::Mat medial_axis(const cv::Mat& mask);

/// The medial-axis pixel nearest to uv (pixel coordinates, x right, y down), at most max_px away;
/// nullopt when there is none.
std::optional<Eigen::Vector2d> nearest_axis_point(const cv::Mat& axis, const Eigen::Vector2d& uv, double max_px);

}  // namespace tt::silhouette
