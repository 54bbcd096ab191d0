#include "core/track/raster.hpp"

#include <algorithm>
#include <cmath>

namespace tt::track {

namespace {
constexpr int kSubBits = 8;                  // 1/256 pixel fixed point, as GPUs snap vertices
constexpr std::int64_t kSub = 1 << kSubBits;
constexpr float kGuard = 1 << 20;            // vertices clamped to +-2^20 px (guard band)

inline int to_fixed(double v) {
  v = std::min(std::max(v, -static_cast<double>(kGuard)), static_cast<double>(kGuard));
  return static_cast<int>(std::lrint(v * kSub));  // round to nearest (default rounding mode)
}
// Edge a->b owns the pixel centres lying exactly on it when it points "down" (dy > 0) or,
// horizontal, to the right; the reverse edge of a neighbour then does not: shared edges are
// counted exactly once.
inline std::int64_t edge_bias(std::int64_t dx, std::int64_t dy) { return (dy > 0 || (dy == 0 && dx > 0)) ? 0 : 1; }
}  // namespace

PixelBox PixelBox::united(const PixelBox& o) const {
  if (empty()) return o;
  if (o.empty()) return *this;
  return {std::min(x0, o.x0), std::min(y0, o.y0), std::max(x1, o.x1), std::max(y1, o.y1)};
}

PixelBox PixelBox::clipped(int width, int height) const {
  PixelBox b{std::max(x0, 0), std::max(y0, 0), std::min(x1, width), std::min(y1, height)};
  if (b.empty()) return {};
  return b;
}

void project_vertices(const capture::Projector& proj, const std::vector<geometry::Vec3f>& points, ProjectedMesh& out) {
  const size_t n = points.size();
  out.uv.resize(n);
  out.ok.resize(n);
  out.fixed.resize(n);
  const Eigen::Matrix3d R = proj.P.leftCols<3>();
  const Eigen::Vector3d t = proj.P.col(3);
  // The common k1 k2 p1 p2 [k3] model inline (capture::distort_normalized otherwise).
  const bool simple = proj.distorted && proj.dist.size() <= 5;
  const auto c = [&](size_t i) { return i < proj.dist.size() ? proj.dist[i] : 0.0; };
  const double k1 = c(0), k2 = c(1), p1 = c(2), p2 = c(3), k3 = c(4);
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d X = R * points[i].cast<double>() + t;
    if (X.z() <= 1e-6) {
      out.ok[i] = 0;
      out.uv[i].setZero();
      out.fixed[i].setZero();
      continue;
    }
    double x = X.x() / X.z(), y = X.y() / X.z();
    if (simple) {
      const double r2 = x * x + y * y, radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
      const double xd = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x);
      const double yd = y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y;
      x = xd, y = yd;
    } else if (proj.distorted) {
      const Eigen::Vector2d d = capture::distort_normalized(proj.dist, {x, y});
      x = d.x(), y = d.y();
    }
    const double u = proj.fx * x + proj.skew * y + proj.cx, v = proj.fy * y + proj.cy;
    out.ok[i] = 1;
    out.uv[i] = Eigen::Vector2f(static_cast<float>(u), static_cast<float>(v));
    out.fixed[i] = Eigen::Vector2i(to_fixed(u), to_fixed(v));
  }
}

void MaskBuffer::reset(int width, int height) {
  if (mask.cols != width || mask.rows != height || mask.type() != CV_8UC1) {
    mask = cv::Mat::zeros(height, width, CV_8UC1);
  } else if (!box.empty()) {
    mask(cv::Rect(box.x0, box.y0, box.x1 - box.x0, box.y1 - box.y0)).setTo(0);
  }
  box = {};
}

void rasterise_silhouette(const ProjectedMesh& p, const std::vector<geometry::Tri>& triangles, int width, int height,
                          bool front_only, MaskBuffer& out) {
  out.reset(width, height);
  if (p.fixed.size() != p.uv.size()) {  // filled by hand (tests): derive the fixed-point copy
    ProjectedMesh q = p;
    q.fixed.resize(q.uv.size());
    for (size_t i = 0; i < q.uv.size(); ++i) q.fixed[i] = Eigen::Vector2i(to_fixed(q.uv[i].x()), to_fixed(q.uv[i].y()));
    rasterise_silhouette(q, triangles, width, height, front_only, out);
    return;
  }
  int bx0 = width, by0 = height, bx1 = 0, by1 = 0;
  for (const auto& t : triangles) {
    if (!p.ok[t[0]] || !p.ok[t[1]] || !p.ok[t[2]]) continue;
    std::int64_t ax = p.fixed[t[0]].x(), ay = p.fixed[t[0]].y();
    std::int64_t bx = p.fixed[t[1]].x(), by = p.fixed[t[1]].y();
    std::int64_t cx = p.fixed[t[2]].x(), cy = p.fixed[t[2]].y();
    const std::int64_t area = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax);
    if (area == 0) continue;
    if (area > 0) {
      if (front_only) continue;  // faces away (see projected_area2)
    } else {
      std::swap(bx, cx);
      std::swap(by, cy);  // make the interior positive for all three edge functions
    }
    // Pixel range whose centres can be inside.
    const std::int64_t minx = std::min({ax, bx, cx}), maxx = std::max({ax, bx, cx});
    const std::int64_t miny = std::min({ay, by, cy}), maxy = std::max({ay, by, cy});
    int x0 = static_cast<int>((minx + kSub - 1) >> kSubBits), x1 = static_cast<int>(maxx >> kSubBits);
    int y0 = static_cast<int>((miny + kSub - 1) >> kSubBits), y1 = static_cast<int>(maxy >> kSubBits);
    x0 = std::max(x0, 0);
    y0 = std::max(y0, 0);
    x1 = std::min(x1, width - 1);
    y1 = std::min(y1, height - 1);
    if (x0 > x1 || y0 > y1) continue;
    // Edge functions E(p) = (b - a) x (p - a), evaluated at pixel centres in fixed point.
    const std::int64_t e0dx = bx - ax, e0dy = by - ay, e1dx = cx - bx, e1dy = cy - by, e2dx = ax - cx, e2dy = ay - cy;
    const std::int64_t px0 = static_cast<std::int64_t>(x0) << kSubBits, py0 = static_cast<std::int64_t>(y0) << kSubBits;
    std::int64_t r0 = e0dx * (py0 - ay) - e0dy * (px0 - ax) - edge_bias(e0dx, e0dy);
    std::int64_t r1 = e1dx * (py0 - by) - e1dy * (px0 - bx) - edge_bias(e1dx, e1dy);
    std::int64_t r2 = e2dx * (py0 - cy) - e2dy * (px0 - cx) - edge_bias(e2dx, e2dy);
    const std::int64_t sx0 = -e0dy * kSub, sx1 = -e1dy * kSub, sx2 = -e2dy * kSub;
    const std::int64_t sy0 = e0dx * kSub, sy1 = e1dx * kSub, sy2 = e2dx * kSub;
    // Branch-free inner loop (the triangles cover a few pixels each): every pixel of the box
    // is or-ed with 255 where the three edge functions are >= 0.
    std::uint8_t any = 0;
    for (int y = y0; y <= y1; ++y) {
      std::int64_t w0 = r0, w1 = r1, w2 = r2;
      std::uint8_t* row = out.mask.ptr<std::uint8_t>(y);
      for (int x = x0; x <= x1; ++x) {
        const std::uint8_t in = static_cast<std::uint8_t>(~static_cast<std::uint64_t>(w0 | w1 | w2) >> 63);
        row[x] |= static_cast<std::uint8_t>(-in);
        any |= in;
        w0 += sx0;
        w1 += sx1;
        w2 += sx2;
      }
      r0 += sy0;
      r1 += sy1;
      r2 += sy2;
    }
    if (any) {
      bx0 = std::min(bx0, x0);
      by0 = std::min(by0, y0);
      bx1 = std::max(bx1, x1 + 1);
      by1 = std::max(by1, y1 + 1);
    }
  }
  out.box = PixelBox{bx0, by0, bx1, by1};
  if (out.box.empty()) out.box = {};
}

PixelBox nonzero_box(const cv::Mat& mask) {
  int x0 = mask.cols, y0 = mask.rows, x1 = 0, y1 = 0;
  for (int y = 0; y < mask.rows; ++y) {
    const std::uint8_t* r = mask.ptr<std::uint8_t>(y);
    int first = -1, last = -1;
    for (int x = 0; x < mask.cols; ++x)
      if (r[x]) {
        if (first < 0) first = x;
        last = x;
      }
    if (first >= 0) {
      x0 = std::min(x0, first);
      x1 = std::max(x1, last + 1);
      y0 = std::min(y0, y);
      y1 = y + 1;
    }
  }
  PixelBox b{x0, y0, x1, y1};
  return b.empty() ? PixelBox{} : b;
}

InputMask prepare_input_mask(const cv::Mat& mask8) {
  InputMask in;
  in.mask = cv::Mat(mask8.rows, mask8.cols, CV_8UC1);
  for (int y = 0; y < mask8.rows; ++y) {
    const std::uint8_t* s = mask8.ptr<std::uint8_t>(y);
    std::uint8_t* d = in.mask.ptr<std::uint8_t>(y);
    for (int x = 0; x < mask8.cols; ++x) {
      d[x] = s[x] >= 128 ? 255 : 0;
      in.count += d[x] ? 1 : 0;
    }
  }
  in.box = nonzero_box(in.mask);
  return in;
}

long long xor_count(const MaskBuffer& model, const InputMask& input) {
  // XOR = |input| + |model| - 2 |model AND input|; model pixels exist only inside model.box.
  long long model_count = 0, both = 0;
  const PixelBox& b = model.box;
  for (int y = b.y0; y < b.y1; ++y) {
    const std::uint8_t* m = model.mask.ptr<std::uint8_t>(y);
    const std::uint8_t* s = input.mask.ptr<std::uint8_t>(y);
    int mc = 0, bc = 0;
    for (int x = b.x0; x < b.x1; ++x) {
      mc += m[x] >> 7;
      bc += (m[x] & s[x]) >> 7;
    }
    model_count += mc;
    both += bc;
  }
  return input.count + model_count - 2 * both;
}

}  // namespace tt::track
