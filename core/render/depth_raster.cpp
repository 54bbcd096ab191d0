#include "core/render/depth_raster.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "core/util/parallel.hpp"

namespace tt::render {

cv::Mat render_depth(const std::vector<geometry::Vec3f>& vertices, const std::vector<geometry::Tri>& triangles,
                     const capture::Projector& proj) {
  const int W = proj.width, H = proj.height;
  cv::Mat inv_z(H, W, CV_32F, cv::Scalar(0));  // 1/z, larger is nearer; 0 = empty
  struct P {
    float u, v, iz;
    bool ok;
  };
  std::vector<P> pv(vertices.size());
  parallel_for(0, (vertices.size() + 1023) / 1024, [&](size_t blk) {
    const size_t e = std::min(vertices.size(), (blk + 1) * 1024);
    for (size_t i = blk * 1024; i < e; ++i) {
      Eigen::Vector2d uv;
      const Eigen::Vector3d X = vertices[i].cast<double>();
      const bool ok = proj.project(X, uv);
      const double z = proj.depth(X);
      pv[i] = P{static_cast<float>(uv.x()), static_cast<float>(uv.y()), ok ? static_cast<float>(1.0 / z) : 0.f, ok};
    }
  });
  // Bands of rows, each drawn by one task over all triangles that touch it.
  const int band = 32;
  const int nb = (H + band - 1) / band;
  parallel_for(0, static_cast<size_t>(nb), [&](size_t bi) {
    const int r0 = static_cast<int>(bi) * band, r1 = std::min(H, r0 + band) - 1;
    for (const auto& t : triangles) {
      const P &a = pv[t[0]], &b = pv[t[1]], &c = pv[t[2]];
      if (!a.ok || !b.ok || !c.ok) continue;
      const float lo_y = std::min({a.v, b.v, c.v}), hi_y = std::max({a.v, b.v, c.v});
      const int y0 = std::max(r0, static_cast<int>(std::ceil(lo_y))), y1 = std::min(r1, static_cast<int>(std::floor(hi_y)));
      if (y0 > y1) continue;
      const float lo_x = std::min({a.u, b.u, c.u}), hi_x = std::max({a.u, b.u, c.u});
      const int x0 = std::max(0, static_cast<int>(std::ceil(lo_x))), x1 = std::min(W - 1, static_cast<int>(std::floor(hi_x)));
      if (x0 > x1) continue;
      const float area = (b.u - a.u) * (c.v - a.v) - (b.v - a.v) * (c.u - a.u);
      if (std::abs(area) < 1e-12f) continue;
      const float ia = 1.f / area;
      for (int y = y0; y <= y1; ++y) {
        float* row = inv_z.ptr<float>(y);
        for (int x = x0; x <= x1; ++x) {
          // Barycentrics of the pixel centre (x, y); both windings are drawn (no culling).
          const float w0 = ((b.u - x) * (c.v - y) - (b.v - y) * (c.u - x)) * ia;
          const float w1 = ((c.u - x) * (a.v - y) - (c.v - y) * (a.u - x)) * ia;
          const float w2 = 1.f - w0 - w1;
          if (w0 < 0 || w1 < 0 || w2 < 0) continue;
          const float iz = w0 * a.iz + w1 * b.iz + w2 * c.iz;  // 1/z is affine in screen space
          if (iz > row[x]) row[x] = iz;
        }
      }
    }
  });
  cv::Mat depth(H, W, CV_32F, cv::Scalar(0));
  for (int y = 0; y < H; ++y) {
    const float* s = inv_z.ptr<float>(y);
    float* d = depth.ptr<float>(y);
    for (int x = 0; x < W; ++x) d[x] = s[x] > 0 ? 1.f / s[x] : 0.f;
  }
  return depth;
}

cv::Mat edge_distance(const cv::Mat& depth, double jump_m, const cv::Mat& mask) {
  const int W = depth.cols, H = depth.rows;
  cv::Mat not_edge(H, W, CV_8U, cv::Scalar(255));
  const float jump = static_cast<float>(jump_m);
  for (int y = 0; y < H; ++y) {
    const float* d = depth.ptr<float>(y);
    const uchar* m = mask.empty() ? nullptr : mask.ptr<uchar>(y);
    uchar* out = not_edge.ptr<uchar>(y);
    for (int x = 0; x < W; ++x) {
      const float z = d[x];
      const bool in_m = m ? m[x] >= 128 : false;
      bool edge = false;
      const int nx[4] = {x - 1, x + 1, x, x};
      const int ny[4] = {y, y, y - 1, y + 1};
      for (int k = 0; k < 4 && !edge; ++k) {
        if (nx[k] < 0 || ny[k] < 0 || nx[k] >= W || ny[k] >= H) continue;
        const float zn = depth.at<float>(ny[k], nx[k]);
        if ((z > 0) != (zn > 0)) edge = true;
        else if (z > 0 && std::abs(z - zn) > jump) edge = true;
        if (m && ((mask.at<uchar>(ny[k], nx[k]) >= 128) != in_m)) edge = true;
      }
      if (edge) out[x] = 0;
    }
  }
  cv::Mat dist;
  cv::distanceTransform(not_edge, dist, cv::DIST_L2, 3);
  return dist;
}

}  // namespace tt::render
