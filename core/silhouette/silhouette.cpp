#include "core/silhouette/silhouette.hpp"

#include <opencv2/imgproc.hpp>

#include "core/util/error.hpp"

namespace tt::silhouette {

namespace {

// Signed distance of a mask; framed (given a background frame) it has a boundary unless empty.
cv::Mat signed_distance_framed(const cv::Mat& framed) {
  cv::Mat inside, outside;
  cv::threshold(framed, inside, 127, 255, cv::THRESH_BINARY);
  cv::bitwise_not(inside, outside);
  cv::Mat sdf(framed.size(), CV_32FC1);
  if (cv::countNonZero(inside) == 0) {  // no subject at all: far outside everywhere
    sdf.setTo(static_cast<float>(framed.rows + framed.cols));
    return sdf;
  }
  cv::Mat d_out, d_in;  // distance of outside pixels to the nearest inside pixel, and vice versa
  cv::distanceTransform(outside, d_out, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  cv::distanceTransform(inside, d_in, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  for (int y = 0; y < framed.rows; ++y) {
    const std::uint8_t* m = inside.ptr<std::uint8_t>(y);
    const float* o = d_out.ptr<float>(y);
    const float* i = d_in.ptr<float>(y);
    float* s = sdf.ptr<float>(y);
    for (int x = 0; x < framed.cols; ++x) s[x] = m[x] ? 0.5f - i[x] : o[x] - 0.5f;
  }
  return sdf;
}

cv::Mat framed_mask(const cv::Mat& mask) {
  if (mask.empty() || mask.type() != CV_8UC1) input_error("signed_distance: mask must be a non-empty 8-bit single-channel image");
  cv::Mat framed;
  cv::copyMakeBorder(mask, framed, 1, 1, 1, 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  return framed;
}

}  // namespace

cv::Mat signed_distance(const cv::Mat& mask, bool border_is_background) {
  if (!border_is_background) {
    if (mask.empty() || mask.type() != CV_8UC1) input_error("signed_distance: mask must be a non-empty 8-bit single-channel image");
    return signed_distance_framed(mask);
  }
  return signed_distance_framed(framed_mask(mask))(cv::Rect(1, 1, mask.cols, mask.rows)).clone();
}

Silhouette Silhouette::from_mask(const cv::Mat& mask) {
  if (mask.empty() || mask.type() != CV_8UC1) input_error("Silhouette::from_mask: mask must be a non-empty 8-bit single-channel image");
  cv::Mat bin;
  cv::compare(mask, cv::Scalar(128), bin, cv::CMP_GE);
  cv::Rect roi = cv::boundingRect(bin);
  if (roi.area() == 0) roi = cv::Rect(0, 0, std::min(mask.cols, 2), std::min(mask.rows, 2));  // empty: a token crop
  roi.x -= kCropMarginPx;
  roi.y -= kCropMarginPx;
  roi.width += 2 * kCropMarginPx;
  roi.height += 2 * kCropMarginPx;
  roi &= cv::Rect(0, 0, mask.cols, mask.rows);
  Silhouette s;
  auto p = std::make_shared<const cv::Mat>(signed_distance_framed(framed_mask(bin(roi))));
  s.data_ = p->ptr<float>(0);
  s.stride_ = static_cast<std::ptrdiff_t>(p->step1());
  s.pw_ = p->cols;
  s.ph_ = p->rows;
  s.w_ = mask.cols;
  s.h_ = mask.rows;
  s.ox_ = roi.x;
  s.oy_ = roi.y;
  s.sdf_ = (*p)(cv::Rect(1, 1, roi.width, roi.height));
  s.padded_ = std::move(p);
  return s;
}

Silhouette Silhouette::from_sdf(cv::Mat sdf) {
  if (sdf.empty() || sdf.type() != CV_32FC1) input_error("Silhouette::from_sdf: field must be a non-empty CV_32FC1 image");
  cv::Mat framed;
  cv::copyMakeBorder(sdf, framed, 1, 1, 1, 1, cv::BORDER_REPLICATE);
  auto frame = [&](int y, int x) { framed.at<float>(y, x) = std::max(framed.at<float>(y, x) + 1.f, 0.5f); };
  for (int x = 0; x < framed.cols; ++x) {
    frame(0, x);
    frame(framed.rows - 1, x);
  }
  for (int y = 1; y + 1 < framed.rows; ++y) {
    frame(y, 0);
    frame(y, framed.cols - 1);
  }
  Silhouette s;
  auto p = std::make_shared<const cv::Mat>(std::move(framed));
  s.data_ = p->ptr<float>(0);
  s.stride_ = static_cast<std::ptrdiff_t>(p->step1());
  s.pw_ = p->cols;
  s.ph_ = p->rows;
  s.w_ = sdf.cols;
  s.h_ = sdf.rows;
  s.sdf_ = (*p)(cv::Rect(1, 1, s.w_, s.h_));
  s.padded_ = std::move(p);
  return s;
}

Silhouette Silhouette::grown(float px) const {
  Silhouette s = *this;
  s.grow_ = grow_ + px;
  return s;
}

cv::Mat Silhouette::mask() const {
  cv::Mat m;
  if (!padded_) return m;
  // Growth can reach beyond the stored crop: evaluate the field's pixel centres there too.
  m = cv::Mat::zeros(h_, w_, CV_8UC1);
  const int reach = static_cast<int>(std::ceil(std::max(0.f, grow_))) + 1;
  const cv::Rect r = cv::Rect(ox_ - reach, oy_ - reach, sdf_.cols + 2 * reach, sdf_.rows + 2 * reach) & cv::Rect(0, 0, w_, h_);
  for (int y = r.y; y < r.y + r.height; ++y) {
    std::uint8_t* row = m.ptr<std::uint8_t>(y);
    for (int x = r.x; x < r.x + r.width; ++x) row[x] = sample(x, y) < 0.f ? 255 : 0;
  }
  return m;
}

int Silhouette::area_px() const { return padded_ ? cv::countNonZero(mask()) : 0; }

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
