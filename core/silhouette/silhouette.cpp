#include "core/silhouette/silhouette.hpp"

#include <opencv2/imgproc.hpp>

#include "core/util/error.hpp"

namespace tt::silhouette {

cv::Mat signed_distance(const cv::Mat& mask) {
  if (mask.empty() || mask.type() != CV_8UC1) input_error("signed_distance: mask must be a non-empty 8-bit single-channel image");
  cv::Mat inside, outside;
  cv::threshold(mask, inside, 127, 255, cv::THRESH_BINARY);
  cv::bitwise_not(inside, outside);
  const int n_in = cv::countNonZero(inside);
  const int n_total = mask.rows * mask.cols;
  cv::Mat sdf(mask.size(), CV_32FC1);
  // Degenerate masks: no boundary at all. Use a large constant of the right sign.
  const float kFar = static_cast<float>(mask.rows + mask.cols);
  if (n_in == 0) {
    sdf.setTo(kFar);
    return sdf;
  }
  if (n_in == n_total) {
    sdf.setTo(-kFar);
    return sdf;
  }
  cv::Mat d_out, d_in;  // distance of outside pixels to the nearest inside pixel, and vice versa
  cv::distanceTransform(outside, d_out, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  cv::distanceTransform(inside, d_in, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  for (int y = 0; y < mask.rows; ++y) {
    const std::uint8_t* m = inside.ptr<std::uint8_t>(y);
    const float* o = d_out.ptr<float>(y);
    const float* i = d_in.ptr<float>(y);
    float* s = sdf.ptr<float>(y);
    for (int x = 0; x < mask.cols; ++x) s[x] = m[x] ? 0.5f - i[x] : o[x] - 0.5f;
  }
  return sdf;
}

Silhouette Silhouette::from_mask(const cv::Mat& mask) { return from_sdf(signed_distance(mask)); }

Silhouette Silhouette::from_sdf(cv::Mat sdf) {
  if (sdf.empty() || sdf.type() != CV_32FC1) input_error("Silhouette::from_sdf: field must be a non-empty CV_32FC1 image");
  if (!sdf.isContinuous()) sdf = sdf.clone();
  Silhouette s;
  auto p = std::make_shared<const cv::Mat>(std::move(sdf));
  s.data_ = p->ptr<float>(0);
  s.stride_ = static_cast<std::ptrdiff_t>(p->step1());
  s.w_ = p->cols;
  s.h_ = p->rows;
  s.sdf_ = std::move(p);
  return s;
}

Silhouette Silhouette::grown(float px) const {
  Silhouette s = *this;
  s.grow_ = grow_ + px;
  return s;
}

cv::Mat Silhouette::mask() const {
  cv::Mat m;
  if (!sdf_) return m;
  cv::compare(*sdf_, cv::Scalar(grow_), m, cv::CMP_LT);
  return m;
}

int Silhouette::area_px() const { return sdf_ ? cv::countNonZero(mask()) : 0; }

namespace {
void check_pair(const cv::Mat& a, const cv::Mat& b, const char* what) {
  if (a.size() != b.size() || a.type() != CV_8UC1 || b.type() != CV_8UC1)
    input_error(std::string(what) + ": masks must be 8-bit single-channel images of the same size");
}
}  // namespace

long long xor_count(const cv::Mat& a, const cv::Mat& b) {
  check_pair(a, b, "xor_count");
  long long n = 0;
  for (int y = 0; y < a.rows; ++y) {
    const std::uint8_t* pa = a.ptr<std::uint8_t>(y);
    const std::uint8_t* pb = b.ptr<std::uint8_t>(y);
    for (int x = 0; x < a.cols; ++x) n += ((pa[x] >= 128) != (pb[x] >= 128));
  }
  return n;
}

double xor_fraction(const cv::Mat& a, const cv::Mat& b) {
  const long long n = xor_count(a, b);
  return a.empty() ? 0.0 : static_cast<double>(n) / (static_cast<double>(a.rows) * a.cols);
}

double iou(const cv::Mat& a, const cv::Mat& b) {
  check_pair(a, b, "iou");
  long long inter = 0, uni = 0;
  for (int y = 0; y < a.rows; ++y) {
    const std::uint8_t* pa = a.ptr<std::uint8_t>(y);
    const std::uint8_t* pb = b.ptr<std::uint8_t>(y);
    for (int x = 0; x < a.cols; ++x) {
      const bool ia = pa[x] >= 128, ib = pb[x] >= 128;
      inter += ia && ib;
      uni += ia || ib;
    }
  }
  return uni == 0 ? 1.0 : static_cast<double>(inter) / static_cast<double>(uni);
}

}  // namespace tt::silhouette
