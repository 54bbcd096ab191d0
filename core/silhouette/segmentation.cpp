#include "core/silhouette/segmentation.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "core/util/error.hpp"

namespace tt::silhouette {

namespace {

double hue_distance(double a, double b) {
  const double d = std::fmod(std::abs(a - b), 360.0);
  return d > 180.0 ? 360.0 - d : d;
}

void check_bgr(const cv::Mat& bgr, const char* what) {
  if (bgr.empty() || bgr.type() != CV_8UC3) input_error(std::string(what) + ": expected a non-empty 8-bit BGR image");
}

cv::Mat ellipse_kernel(int radius) {
  return cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * radius + 1, 2 * radius + 1));
}

}  // namespace

std::string KeyColor::name() const {
  const double h = hue_deg;
  if (h < 20 || h >= 330) return "red";
  if (h < 70) return "yellow";
  if (h < 165) return "green";
  if (h < 195) return "cyan";
  if (h < 265) return "blue";
  return "magenta";
}

std::optional<KeyColor> learn_key_color(const cv::Mat& bgr) {
  check_bgr(bgr, "learn_key_color");
  cv::Mat hsv;
  bgr.convertTo(hsv, CV_32FC3, 1.0 / 255.0);
  cv::cvtColor(hsv, hsv, cv::COLOR_BGR2HSV);  // H 0..360, S and V 0..1
  const int band = std::max(2, static_cast<int>(std::lround(0.02 * std::min(bgr.cols, bgr.rows))));
  // The band along each side; a side mostly unsaturated (a dark strip along the border, the
  // table's edge) does not vote, but at least two sides must.
  const cv::Rect sides[] = {{0, 0, hsv.cols, band}, {0, hsv.rows - band, hsv.cols, band},
                            {0, band, band, hsv.rows - 2 * band}, {hsv.cols - band, band, band, hsv.rows - 2 * band}};
  std::vector<cv::Vec3f> px;
  int voting = 0;
  for (const cv::Rect& r : sides) {
    std::vector<cv::Vec3f> side;
    for (int y = r.y; y < r.y + r.height; ++y)
      for (int x = r.x; x < r.x + r.width; ++x) side.push_back(hsv.at<cv::Vec3f>(y, x));
    const auto saturated = std::count_if(side.begin(), side.end(), [](const cv::Vec3f& p) { return p[1] > 0.25f && p[2] > 0.08f; });
    if (side.empty() || static_cast<size_t>(saturated) < side.size() / 2) continue;
    px.insert(px.end(), side.begin(), side.end());
    ++voting;
  }
  if (voting < 2) return std::nullopt;
  if (px.empty()) return std::nullopt;
  // Saturated, not-too-dark pixels vote for the key hue (circular mean).
  std::vector<cv::Vec3f> sat;
  for (const auto& p : px)
    if (p[1] > 0.25f && p[2] > 0.08f) sat.push_back(p);
  if (sat.size() < px.size() / 2) return std::nullopt;
  double cs = 0, sn = 0;
  for (const auto& p : sat) {
    cs += std::cos(p[0] * M_PI / 180.0);
    sn += std::sin(p[0] * M_PI / 180.0);
  }
  double mean = std::atan2(sn, cs) * 180.0 / M_PI;
  if (mean < 0) mean += 360.0;
  // Refine on the pixels near the mean, then measure their spread.
  std::vector<cv::Vec3f> in;
  for (const auto& p : sat)
    if (hue_distance(p[0], mean) < 30.0) in.push_back(p);
  const double share = static_cast<double>(in.size()) / static_cast<double>(px.size());
  if (share < 0.6) return std::nullopt;
  double var = 0;
  std::vector<float> s, v;
  for (const auto& p : in) {
    const double d = hue_distance(p[0], mean);
    var += d * d;
    s.push_back(p[1]);
    v.push_back(p[2]);
  }
  var /= static_cast<double>(in.size());
  auto quantile = [](std::vector<float>& a, double q) {
    const size_t k = static_cast<size_t>(q * static_cast<double>(a.size() - 1));
    std::nth_element(a.begin(), a.begin() + static_cast<std::ptrdiff_t>(k), a.end());
    return static_cast<double>(a[k]);
  };
  KeyColor key;
  key.hue_deg = mean;
  key.hue_tol_deg = std::clamp(3.0 * std::sqrt(var), 12.0, 30.0);
  key.min_sat = std::max(0.15, 0.45 * quantile(s, 0.05));
  key.min_val = std::max(0.03, 0.3 * quantile(v, 0.05));
  key.border_fraction = share;
  return key;
}

cv::Mat key_foreground(const cv::Mat& bgr, const KeyColor& key, const SegmentOptions& opt) {
  check_bgr(bgr, "key_foreground");
  cv::Mat hsv;
  bgr.convertTo(hsv, CV_32FC3, 1.0 / 255.0);
  cv::cvtColor(hsv, hsv, cv::COLOR_BGR2HSV);
  cv::Mat fg(bgr.size(), CV_8UC1);
  const double tol = key.hue_tol_deg * opt.key_tolerance;
  for (int y = 0; y < hsv.rows; ++y) {
    const cv::Vec3f* row = hsv.ptr<cv::Vec3f>(y);
    std::uint8_t* out = fg.ptr<std::uint8_t>(y);
    for (int x = 0; x < hsv.cols; ++x) {
      const cv::Vec3f& p = row[x];
      const bool background = p[1] >= key.min_sat && p[2] >= key.min_val && hue_distance(p[0], key.hue_deg) <= tol;
      out[x] = background ? 0 : 255;
    }
  }
  return fg;
}

cv::Mat difference_foreground(const cv::Mat& bgr, const cv::Mat& background, const SegmentOptions& opt) {
  check_bgr(bgr, "difference_foreground");
  check_bgr(background, "difference_foreground (background)");
  if (bgr.size() != background.size()) input_error("difference_foreground: image and background sizes differ");
  cv::Mat a, b;
  bgr.convertTo(a, CV_32FC3, 1.0 / 255.0);
  background.convertTo(b, CV_32FC3, 1.0 / 255.0);
  cv::cvtColor(a, a, cv::COLOR_BGR2Lab);
  cv::cvtColor(b, b, cv::COLOR_BGR2Lab);
  cv::Mat d(bgr.size(), CV_32FC1);
  const float wl = static_cast<float>(opt.diff_luma_weight);
  for (int y = 0; y < a.rows; ++y) {
    const cv::Vec3f* pa = a.ptr<cv::Vec3f>(y);
    const cv::Vec3f* pb = b.ptr<cv::Vec3f>(y);
    float* pd = d.ptr<float>(y);
    for (int x = 0; x < a.cols; ++x) {
      const cv::Vec3f e = pa[x] - pb[x];
      pd[x] = std::sqrt(wl * wl * e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
    }
  }
  double thr = opt.diff_threshold;
  if (thr <= 0) {
    // Noise-adaptive: most pixels show the empty table, so the median difference measures the
    // sensor noise and small misregistration; the subject stands well above it.
    std::vector<int> hist(1001, 0);
    for (int y = 0; y < d.rows; ++y) {
      const float* pd = d.ptr<float>(y);
      for (int x = 0; x < d.cols; ++x) ++hist[static_cast<size_t>(std::min(1000.f, pd[x] * 10.f))];
    }
    const long long half = static_cast<long long>(d.total()) / 2;
    long long acc = 0;
    int med = 0;
    while (med < 1000 && (acc += hist[static_cast<size_t>(med)]) < half) ++med;
    thr = std::clamp(4.0 * med / 10.0, 5.0, 25.0);
  }
  cv::Mat fg;
  cv::compare(d, cv::Scalar(thr), fg, cv::CMP_GT);
  return fg;
}

cv::Mat keep_largest_components(const cv::Mat& mask, double min_fraction) {
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  cv::Mat out = cv::Mat::zeros(mask.size(), CV_8UC1);
  if (n <= 1) return out;
  int largest = 0;
  for (int l = 1; l < n; ++l) largest = std::max(largest, stats.at<int>(l, cv::CC_STAT_AREA));
  std::vector<std::uint8_t> keep(static_cast<size_t>(n), 0);
  for (int l = 1; l < n; ++l)
    keep[static_cast<size_t>(l)] = stats.at<int>(l, cv::CC_STAT_AREA) >= min_fraction * largest ? 255 : 0;
  for (int y = 0; y < mask.rows; ++y) {
    const int* lab = labels.ptr<int>(y);
    std::uint8_t* o = out.ptr<std::uint8_t>(y);
    for (int x = 0; x < mask.cols; ++x) o[x] = keep[static_cast<size_t>(lab[x])];
  }
  return out;
}

namespace {

// Foreground run length from the bottom row up, per column.
std::vector<int> bottom_runs(const cv::Mat& m) {
  std::vector<int> run(static_cast<size_t>(m.cols), 0);
  for (int x = 0; x < m.cols; ++x) {
    int y = m.rows - 1;
    while (y >= 0 && m.at<std::uint8_t>(y, x)) --y;
    run[static_cast<size_t>(x)] = m.rows - 1 - y;
  }
  return run;
}

constexpr size_t kDepthWindow = 15;

// Median of run[] over the columns shallow[from..to).
double median_run(const std::vector<int>& run, const std::vector<int>& shallow, size_t from, size_t to) {
  std::vector<int> d;
  for (size_t i = from; i < to; ++i) d.push_back(run[static_cast<size_t>(shallow[i])]);
  std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
  return d[d.size() / 2];
}

// Cuts the strips along the bottom row of m (in place) and returns what was cut. A strip is a
// stretch of touching columns where most runs from the border are shallow (<= max_depth) and
// about equally deep; columns where something stands on it (deeper runs between strip columns:
// the subject's feet, a toe over its edge) lose the strip's depth interpolated from its
// neighbours, so the subject keeps all but the strip.
cv::Mat cut_bottom_strips(cv::Mat& m, int max_depth, double min_extent_fraction) {
  const std::vector<int> run = bottom_runs(m);
  cv::Mat cut = cv::Mat::zeros(m.size(), CV_8UC1);
  const auto cut_column = [&](int x, int depth) {
    for (int y = m.rows - depth; y < m.rows; ++y) {
      m.at<std::uint8_t>(y, x) = 0;
      cut.at<std::uint8_t>(y, x) = 255;
    }
  };
  const double min_extent = min_extent_fraction * m.cols;
  for (int x = 0; x < m.cols;) {
    if (run[static_cast<size_t>(x)] == 0) {
      ++x;
      continue;
    }
    int end = x;
    std::vector<int> shallow, depths;
    for (; end < m.cols && run[static_cast<size_t>(end)] > 0; ++end)
      if (run[static_cast<size_t>(end)] <= max_depth) depths.push_back(run[static_cast<size_t>(end)]);
    if (static_cast<double>(depths.size()) >= min_extent) {
      // The strip's own columns: about its median depth (its edge is a little ragged).
      std::nth_element(depths.begin(), depths.begin() + static_cast<std::ptrdiff_t>(depths.size() / 2), depths.end());
      const int median = depths[depths.size() / 2], limit = median + 1 + median / 8;
      for (int c = x; c < end; ++c)
        if (run[static_cast<size_t>(c)] <= limit) shallow.push_back(c);
      for (size_t i = 0; i < shallow.size(); ++i) {
        const int a = shallow[i];
        cut_column(a, run[static_cast<size_t>(a)]);
        if (i + 1 == shallow.size() || shallow[i + 1] == a + 1) continue;
        // Under what stands on the strip: its depth on either side, the median over a few strip
        // columns (the closing's fillets in the corners are deeper than the strip).
        const int b = shallow[i + 1];
        const double da = median_run(run, shallow, i + 1 - std::min<size_t>(i + 1, kDepthWindow), i + 1);
        const double db = median_run(run, shallow, i + 1, std::min(shallow.size(), i + 1 + kDepthWindow));
        for (int c = a + 1; c < b; ++c)
          cut_column(c, static_cast<int>(std::lround(da + (db - da) * static_cast<double>(c - a) / (b - a))));
      }
    }
    x = end;
  }
  return cut;
}

}  // namespace

const char* to_string(DroppedRegion::Reason r) {
  return r == DroppedRegion::Reason::kBorderStrip ? "border strip" : "small/separate component";
}

cv::Mat remove_border_strips(const cv::Mat& mask, int max_depth_px, double min_extent_fraction,
                             std::vector<DroppedRegion>* dropped) {
  cv::Mat m;
  cv::compare(mask, cv::Scalar(128), m, cv::CMP_GE);
  if (max_depth_px <= 0) return m;
  // Each side is turned to the bottom, cut there and turned back. Two rounds: where two strips
  // meet in a corner, the second side's pass removes the corner the first one left.
  struct Side {
    const char* name;
    int to_bottom, back;  // cv::rotate codes (-1: none)
  };
  const Side sides[] = {{"bottom", -1, -1},
                        {"left", cv::ROTATE_90_COUNTERCLOCKWISE, cv::ROTATE_90_CLOCKWISE},
                        {"top", cv::ROTATE_180, cv::ROTATE_180},
                        {"right", cv::ROTATE_90_CLOCKWISE, cv::ROTATE_90_COUNTERCLOCKWISE}};
  std::vector<cv::Mat> cut(4);
  for (int round = 0; round < 2; ++round)
    for (size_t s = 0; s < 4; ++s) {
      cv::Mat r;
      if (sides[s].to_bottom >= 0) cv::rotate(m, r, sides[s].to_bottom);
      else r = m;  // cut in place
      cv::Mat c = cut_bottom_strips(r, max_depth_px, min_extent_fraction);
      if (sides[s].back >= 0) {
        cv::rotate(r, m, sides[s].back);
        cv::rotate(c, c, sides[s].back);
      }
      cut[s] = cut[s].empty() ? c : (cut[s] | c);
    }
  for (size_t s = 0; s < 4 && dropped; ++s) {
    const int px = cv::countNonZero(cut[s]);
    if (px > 0) dropped->push_back({DroppedRegion::Reason::kBorderStrip, sides[s].name, px, cv::boundingRect(cut[s])});
  }
  return m;
}

cv::Mat keep_subject_components(const cv::Mat& mask, double min_fraction, double max_gap_px,
                                std::vector<DroppedRegion>* dropped) {
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  cv::Mat out = cv::Mat::zeros(mask.size(), CV_8UC1);
  if (n <= 1) return out;
  int largest = 1;
  for (int l = 2; l < n; ++l)
    if (stats.at<int>(l, cv::CC_STAT_AREA) > stats.at<int>(largest, cv::CC_STAT_AREA)) largest = l;
  const double big_enough = min_fraction * stats.at<int>(largest, cv::CC_STAT_AREA);
  std::vector<std::uint8_t> keep(static_cast<size_t>(n), 0);
  keep[static_cast<size_t>(largest)] = 255;
  const auto paint = [&] {
    for (int y = 0; y < mask.rows; ++y) {
      const int* lab = labels.ptr<int>(y);
      std::uint8_t* o = out.ptr<std::uint8_t>(y);
      for (int x = 0; x < mask.cols; ++x) o[x] = keep[static_cast<size_t>(lab[x])];
    }
  };
  // A part of the subject cut off by a key-coloured crack lies next to it; a blob of clutter
  // anywhere else is not the subject however big. Grow the kept set until nothing near is left.
  for (bool changed = true; changed;) {
    changed = false;
    paint();
    std::vector<float> gap(static_cast<size_t>(n), 1e30f);
    if (max_gap_px >= 0) {
      cv::Mat dist;
      cv::distanceTransform(out == 0, dist, cv::DIST_L2, 3);
      for (int y = 0; y < mask.rows; ++y)
        for (int x = 0; x < mask.cols; ++x) {
          float& g = gap[static_cast<size_t>(labels.at<int>(y, x))];
          g = std::min(g, dist.at<float>(y, x));
        }
    }
    for (int l = 1; l < n; ++l)
      if (!keep[static_cast<size_t>(l)] && stats.at<int>(l, cv::CC_STAT_AREA) >= big_enough &&
          (max_gap_px < 0 || gap[static_cast<size_t>(l)] <= max_gap_px)) {
        keep[static_cast<size_t>(l)] = 255;
        changed = true;
      }
  }
  for (int l = 1; l < n && dropped; ++l)
    if (!keep[static_cast<size_t>(l)])
      dropped->push_back({DroppedRegion::Reason::kSeparateComponent, "", stats.at<int>(l, cv::CC_STAT_AREA),
                          cv::Rect(stats.at<int>(l, cv::CC_STAT_LEFT), stats.at<int>(l, cv::CC_STAT_TOP),
                                   stats.at<int>(l, cv::CC_STAT_WIDTH), stats.at<int>(l, cv::CC_STAT_HEIGHT))});
  return out;
}

cv::Mat fill_holes(const cv::Mat& mask, double max_area_px) {
  cv::Mat bg;
  cv::compare(mask, cv::Scalar(128), bg, cv::CMP_LT);
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(bg, labels, stats, centroids, 4, CV_32S);
  std::vector<std::uint8_t> fill(static_cast<size_t>(n), 0);
  for (int l = 1; l < n; ++l) {
    const int x = stats.at<int>(l, cv::CC_STAT_LEFT), y = stats.at<int>(l, cv::CC_STAT_TOP);
    const int w = stats.at<int>(l, cv::CC_STAT_WIDTH), h = stats.at<int>(l, cv::CC_STAT_HEIGHT);
    const bool touches_border = x == 0 || y == 0 || x + w == mask.cols || y + h == mask.rows;
    const double area = stats.at<int>(l, cv::CC_STAT_AREA);
    fill[static_cast<size_t>(l)] = !touches_border && (max_area_px < 0 || area <= max_area_px);
  }
  cv::Mat out;
  cv::compare(mask, cv::Scalar(128), out, cv::CMP_GE);
  for (int y = 0; y < mask.rows; ++y) {
    const int* lab = labels.ptr<int>(y);
    std::uint8_t* o = out.ptr<std::uint8_t>(y);
    for (int x = 0; x < mask.cols; ++x)
      if (fill[static_cast<size_t>(lab[x])]) o[x] = 255;
  }
  return out;
}

SegmentResult clean_mask_report(const cv::Mat& raw, const SegmentOptions& opt) {
  if (raw.empty() || raw.type() != CV_8UC1) input_error("clean_mask: expected an 8-bit single-channel mask");
  cv::Mat m;
  cv::compare(raw, cv::Scalar(128), m, cv::CMP_GE);
  if (opt.open_px > 0) cv::morphologyEx(m, m, cv::MORPH_OPEN, ellipse_kernel(opt.open_px));
  if (opt.close_px > 0) {
    // Close with a border of background so that the closing does not glue to the image edge.
    const int r = opt.close_px;
    cv::Mat padded;
    cv::copyMakeBorder(m, padded, r, r, r, r, cv::BORDER_CONSTANT, cv::Scalar(0));
    cv::morphologyEx(padded, padded, cv::MORPH_CLOSE, ellipse_kernel(r));
    m = padded(cv::Rect(r, r, m.cols, m.rows)).clone();
  }
  SegmentResult res;
  const double side = std::min(m.rows, m.cols);
  // Strips first: one touching the subject's feet would otherwise be part of the subject.
  if (opt.strip_max_depth_fraction > 0)
    m = remove_border_strips(m, static_cast<int>(std::lround(opt.strip_max_depth_fraction * side)),
                             opt.strip_min_extent_fraction, &res.dropped);
  const double gap = opt.max_component_gap_fraction < 0 ? -1.0 : opt.max_component_gap_fraction * side;
  m = keep_subject_components(m, opt.min_component_fraction, gap, &res.dropped);
  if (opt.max_hole_fraction != 0) {
    const double area = cv::countNonZero(m);
    m = fill_holes(m, opt.max_hole_fraction < 0 ? -1.0 : opt.max_hole_fraction * area);
  }
  res.mask = m;
  return res;
}

cv::Mat clean_mask(const cv::Mat& raw, const SegmentOptions& opt) { return clean_mask_report(raw, opt).mask; }

SegmentResult segment_image_report(const cv::Mat& bgr, const cv::Mat& background, const std::optional<KeyColor>& key,
                                   const SegmentOptions& opt) {
  if (!background.empty()) return clean_mask_report(difference_foreground(bgr, background, opt), opt);
  if (!key) input_error("segment_image: no background image and no key colour");
  return clean_mask_report(key_foreground(bgr, *key, opt), opt);
}

cv::Mat segment_image(const cv::Mat& bgr, const cv::Mat& background, const std::optional<KeyColor>& key,
                      const SegmentOptions& opt) {
  return segment_image_report(bgr, background, key, opt).mask;
}

}  // namespace tt::silhouette
