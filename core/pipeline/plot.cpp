#include "core/pipeline/plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/util/file_io.hpp"

namespace tt::pipeline {

namespace {
std::string fmt(double v) {
  char b[32];
  const double a = std::abs(v);
  if (a != 0 && (a < 1e-2 || a >= 1e4)) std::snprintf(b, sizeof b, "%.2e", v);
  else std::snprintf(b, sizeof b, "%.3g", v);
  return b;
}
}  // namespace

cv::Mat line_plot(const std::string& title, const std::string& x_label, const std::string& y_label,
                  const std::vector<PlotSeries>& series, int width, int height) {
  cv::Mat img(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  const int l = 80, r = 20, t = 40, b = 60;
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (const auto& s : series)
    for (size_t i = 0; i < s.y.size(); ++i) {
      if (!std::isfinite(s.y[i])) continue;
      const double x = s.x.empty() ? static_cast<double>(i) : s.x[i];
      x0 = std::min(x0, x); x1 = std::max(x1, x);
      y0 = std::min(y0, s.y[i]); y1 = std::max(y1, s.y[i]);
    }
  if (x0 > x1) { x0 = 0; x1 = 1; y0 = 0; y1 = 1; }
  if (x1 - x0 < 1e-12) { x0 -= 0.5; x1 += 0.5; }
  if (y1 - y0 < 1e-12) { y0 -= 0.5 * std::max(1e-3, std::abs(y0)); y1 += 0.5 * std::max(1e-3, std::abs(y1)); }
  const double pad = 0.05 * (y1 - y0);
  y0 -= pad; y1 += pad;
  auto px = [&](double x, double y) {
    return cv::Point(static_cast<int>(l + (x - x0) / (x1 - x0) * (width - l - r)),
                     static_cast<int>(height - b - (y - y0) / (y1 - y0) * (height - t - b)));
  };
  const cv::Scalar grey(200, 200, 200), black(0, 0, 0);
  for (int k = 0; k <= 5; ++k) {
    const double y = y0 + (y1 - y0) * k / 5.0;
    cv::line(img, px(x0, y), px(x1, y), grey, 1);
    cv::putText(img, fmt(y), cv::Point(5, px(x0, y).y + 4), cv::FONT_HERSHEY_SIMPLEX, 0.4, black, 1, cv::LINE_AA);
    const double x = x0 + (x1 - x0) * k / 5.0;
    cv::putText(img, fmt(x), cv::Point(px(x, y0).x - 10, height - b + 18), cv::FONT_HERSHEY_SIMPLEX, 0.4, black, 1, cv::LINE_AA);
  }
  cv::rectangle(img, px(x0, y1), px(x1, y0), black, 1);
  cv::putText(img, title, cv::Point(l, 25), cv::FONT_HERSHEY_SIMPLEX, 0.6, black, 1, cv::LINE_AA);
  cv::putText(img, x_label, cv::Point(width / 2 - 40, height - 15), cv::FONT_HERSHEY_SIMPLEX, 0.5, black, 1, cv::LINE_AA);
  cv::putText(img, y_label, cv::Point(5, t - 8), cv::FONT_HERSHEY_SIMPLEX, 0.45, black, 1, cv::LINE_AA);
  int legend_y = t + 18;
  for (const auto& s : series) {
    cv::Point prev(-1, -1);
    for (size_t i = 0; i < s.y.size(); ++i) {
      if (!std::isfinite(s.y[i])) { prev = {-1, -1}; continue; }
      const cv::Point p = px(s.x.empty() ? static_cast<double>(i) : s.x[i], s.y[i]);
      if (prev.x >= 0) cv::line(img, prev, p, s.color, 2, cv::LINE_AA);
      cv::circle(img, p, 3, s.color, cv::FILLED, cv::LINE_AA);
      prev = p;
    }
    cv::line(img, cv::Point(width - r - 150, legend_y - 4), cv::Point(width - r - 125, legend_y - 4), s.color, 2);
    cv::putText(img, s.label, cv::Point(width - r - 118, legend_y), cv::FONT_HERSHEY_SIMPLEX, 0.45, black, 1, cv::LINE_AA);
    legend_y += 18;
  }
  return img;
}

void write_png_atomic(const std::filesystem::path& path, const cv::Mat& image) {
  std::vector<uchar> buf;
  cv::imencode(".png", image, buf);
  write_file_atomic(path, std::string_view(reinterpret_cast<const char*>(buf.data()), buf.size()));
}

}  // namespace tt::pipeline
