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
/// to the nearest pixel of the other kind. border_is_background: the pixels just outside the
/// image count as background (a subject cut by the border has a boundary there); else they are
/// ignored. mask: CV_8UC1, >= 128 is the subject. CV_32FC1. The one signed distance of a mask
/// in the project (silhouettes, the tracker's levels, the generator's mask noise).
cv::Mat signed_distance(const cv::Mat& mask, bool border_is_background = true);

class Silhouette {
 public:
  Silhouette() = default;
  /// From a mask (CV_8UC1, >= 128 inside).
  static Silhouette from_mask(const cv::Mat& mask);
  /// From an existing signed distance field (CV_32FC1, negative inside; best computed with the
  /// image border as background, as signed_distance does). The outside frame gets
  /// max(edge + 1, 0.5).
  static Silhouette from_sdf(cv::Mat sdf);

  /// The same silhouette dilated by px pixels (sdf - px); shares the field. Negative px erodes.
  Silhouette grown(float px) const;

  int width() const { return w_; }
  int height() const { return h_; }
  bool empty() const { return !padded_; }
  float grow_px() const { return grow_; }
  /// The stored part of the field without growth (the whole image for from_sdf; for from_mask
  /// the silhouette's bounding box grown by kCropMarginPx, within the image) and where it sits.
  const cv::Mat& sdf() const { return sdf_; }
  cv::Rect crop() const { return {ox_, oy_, sdf_.cols, sdf_.rows}; }
  static constexpr int kCropMarginPx = 48;
  /// The (grown) silhouette as a mask: 255 where the grown field is negative at a pixel centre.
  cv::Mat mask() const;
  /// Area in pixels of the (grown) silhouette.
  int area_px() const;

  /// Signed distance in pixels at (u, v) (pixel centres at integers), grown; bilinear.
  /// Outside the image counts as outside: the field treats the pixels around the image as
  /// background, and beyond that frame the value is max(value at the nearest frame point,
  /// distance to the frame): positive, never larger than the true distance to the silhouette,
  /// and Lipschitz (<= sqrt 2 for bilinear sampling), so bounds derived from it stay valid
  /// across the image border.
  float sample(double u, double v) const {
    // The field is stored with a one-pixel frame of "outside" around the image (pixel centres
    // at -1 and w, h), so the value crosses zero at the image edge when the subject touches it.
    // Only a crop around the silhouette is stored (it is background beyond, as the image's
    // surroundings are), which keeps many views' fields in cache; values inside the crop are
    // those of the whole image.
    const double cu_ = u - ox_, cv_ = v - oy_;
    const double pu = std::clamp(cu_ + 1.0, 0.0, static_cast<double>(pw_ - 1));
    const double pv = std::clamp(cv_ + 1.0, 0.0, static_cast<double>(ph_ - 1));
    const int x0 = std::min(static_cast<int>(pu), pw_ - 2);
    const int y0 = std::min(static_cast<int>(pv), ph_ - 2);
    const float fx = static_cast<float>(pu - x0), fy = static_cast<float>(pv - y0);
    const float* r0 = data_ + static_cast<std::ptrdiff_t>(y0) * stride_;
    const float* r1 = r0 + stride_;
    const float top = r0[x0] + fx * (r0[x0 + 1] - r0[x0]);
    const float bot = r1[x0] + fx * (r1[x0 + 1] - r1[x0]);
    float value = top + fy * (bot - top) - grow_;
    const double ex = std::max({-1.0 - cu_, cu_ - (pw_ - 2), 0.0});
    const double ey = std::max({-1.0 - cv_, cv_ - (ph_ - 2), 0.0});
    if (ex > 0 || ey > 0) value = std::max(value, static_cast<float>(std::hypot(ex, ey)));
    return value;
  }
  bool inside(double u, double v) const { return sample(u, v) < 0.f; }

 private:
  std::shared_ptr<const cv::Mat> padded_;  // (w+2) x (h+2), one-pixel outside frame
  cv::Mat sdf_;                            // the image part of padded_
  const float* data_ = nullptr;
  std::ptrdiff_t stride_ = 0;  // floats per row
  int w_ = 0, h_ = 0, pw_ = 0, ph_ = 0;
  int ox_ = 0, oy_ = 0;  // crop origin in the image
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
