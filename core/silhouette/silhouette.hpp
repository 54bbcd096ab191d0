#pragma once
// A silhouette as a signed distance field in pixels (paper Sec. 3: the input silhouettes S_i,t).
// NEGATIVE INSIDE the subject, positive outside; the zero level runs half-way between the
// centres of an inside and an outside pixel. "Grown" silhouettes (the paper's initial hull uses
// silhouettes extended by 5-6 px) are the same field minus N, sharing the pixels.
#include <algorithm>
#include <cmath>
#include <memory>

#include <opencv2/core.hpp>

namespace tt::silhouette {

/// Signed distance (pixels) of every pixel centre to the mask boundary: -(d - 0.5) inside,
/// +(d - 0.5) outside, d the exact Euclidean distance (cv::distanceTransform, DIST_MASK_PRECISE)
/// to the nearest pixel of the other kind. mask: CV_8UC1, >= 128 is the subject. CV_32FC1.
cv::Mat signed_distance(const cv::Mat& mask);

class Silhouette {
 public:
  Silhouette() = default;
  /// From a mask (CV_8UC1, >= 128 inside).
  static Silhouette from_mask(const cv::Mat& mask);
  /// From an existing signed distance field (CV_32FC1, negative inside).
  static Silhouette from_sdf(cv::Mat sdf);

  /// The same silhouette dilated by px pixels (sdf - px); shares the field. Negative px erodes.
  Silhouette grown(float px) const;

  int width() const { return w_; }
  int height() const { return h_; }
  bool empty() const { return !sdf_; }
  float grow_px() const { return grow_; }
  /// The field without growth.
  const cv::Mat& sdf() const { return *sdf_; }
  /// The (grown) silhouette as a mask: 255 where the grown field is negative at a pixel centre.
  cv::Mat mask() const;
  /// Area in pixels of the (grown) silhouette.
  int area_px() const;

  /// Signed distance in pixels at (u, v) (pixel centres at integers), grown; bilinear.
  /// Outside the image rectangle [-0.5, w-0.5] x [-0.5, h-0.5] the value is
  /// max(value at the nearest image point, distance to the rectangle): positive (outside the
  /// image counts as outside), never larger than the true distance to the silhouette, and
  /// 1-Lipschitz, so bounds derived from it stay valid across the image border.
  float sample(double u, double v) const {
    const double cu = std::clamp(u, 0.0, static_cast<double>(w_ - 1));
    const double cv = std::clamp(v, 0.0, static_cast<double>(h_ - 1));
    const int x0 = std::min(static_cast<int>(cu), w_ - 2 < 0 ? 0 : w_ - 2);
    const int y0 = std::min(static_cast<int>(cv), h_ - 2 < 0 ? 0 : h_ - 2);
    const float fx = static_cast<float>(cu - x0), fy = static_cast<float>(cv - y0);
    const float* r0 = data_ + static_cast<std::ptrdiff_t>(y0) * stride_;
    const float* r1 = h_ > 1 ? r0 + stride_ : r0;
    const int dx = w_ > 1 ? 1 : 0;
    const float top = r0[x0] + fx * (r0[x0 + dx] - r0[x0]);
    const float bot = r1[x0] + fx * (r1[x0 + dx] - r1[x0]);
    float value = top + fy * (bot - top) - grow_;
    const double ex = std::max({-0.5 - u, u - (w_ - 0.5), 0.0});
    const double ey = std::max({-0.5 - v, v - (h_ - 0.5), 0.0});
    if (ex > 0 || ey > 0) value = std::max(value, static_cast<float>(std::hypot(ex, ey)));
    return value;
  }
  bool inside(double u, double v) const { return sample(u, v) < 0.f; }

 private:
  std::shared_ptr<const cv::Mat> sdf_;
  const float* data_ = nullptr;
  std::ptrdiff_t stride_ = 0;  // floats per row
  int w_ = 0, h_ = 0;
  float grow_ = 0.f;
};

/// Fraction of pixels where two masks (CV_8UC1, >= 128 set) differ: the silhouette XOR of the
/// paper's Eq. 4 normalised by the image area. Sizes must match.
double xor_fraction(const cv::Mat& a, const cv::Mat& b);
/// Number of differing pixels (the un-normalised XOR).
long long xor_count(const cv::Mat& a, const cv::Mat& b);
/// Intersection over union of two masks (1 when both are empty).
double iou(const cv::Mat& a, const cv::Mat& b);

}  // namespace tt::silhouette
