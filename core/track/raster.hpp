#pragma once
// CPU silhouette rasteriser: vertices projected through an OpenCV camera (capture::Projector,
// distortion per vertex, exactly as the GL shader does), triangles filled with the pixel-centre
// rule (pixel (x, y) is inside when the point (x, y) is inside the projected triangle; ties on
// an edge are broken by a top-left-style rule in 1/256-pixel fixed point, so a pixel centre
// on an edge shared by two triangles is counted exactly once), and the XOR count of Eq. 4.
// Work is limited to the bounding box of the drawn silhouette.
#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "core/capture/camera.hpp"
#include "core/geometry/mesh.hpp"

namespace tt::track {

/// Half-open pixel rectangle [x0, x1) x [y0, y1).
struct PixelBox {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  bool empty() const { return x1 <= x0 || y1 <= y0; }
  long long area() const { return empty() ? 0 : static_cast<long long>(x1 - x0) * (y1 - y0); }
  PixelBox united(const PixelBox& o) const;
  PixelBox clipped(int width, int height) const;
};

/// Vertices in pixels (u right, v down, pixel centres at integers); ok = in front of the camera.
struct ProjectedMesh {
  std::vector<Eigen::Vector2f> uv;
  std::vector<std::uint8_t> ok;
  std::vector<Eigen::Vector2i> fixed;  // uv in 1/256 pixel, clamped to the +-2^20 px guard band
};

/// Projects points (in the frame that `proj` maps to the camera) into pixels.
void project_vertices(const capture::Projector& proj, const std::vector<geometry::Vec3f>& points, ProjectedMesh& out);

/// Signed doubled area of a projected triangle in (u, v-down) pixels; negative means the
/// triangle faces the camera when the mesh is counter-clockwise seen from outside.
inline float projected_area2(const ProjectedMesh& p, const geometry::Tri& t) {
  const Eigen::Vector2f a = p.uv[t[1]] - p.uv[t[0]], b = p.uv[t[2]] - p.uv[t[0]];
  return a.x() * b.y() - a.y() * b.x();
}

/// A silhouette image with the box that holds all its non-zero pixels (so that clearing and
/// XOR touch only that box).
struct MaskBuffer {
  cv::Mat mask;  // CV_8UC1, 0 or 255
  PixelBox box;
  /// Allocates width x height (when the size differs) and clears the previous box.
  void reset(int width, int height);
};

/// Fills the triangles into out.mask (after out.reset) and sets out.box. Triangles with a vertex
/// behind the camera are skipped. With front_only, only triangles facing the camera are drawn:
/// for a closed, consistently oriented mesh that gives the same silhouette at half the cost.
void rasterise_silhouette(const ProjectedMesh& p, const std::vector<geometry::Tri>& triangles, int width, int height,
                          bool front_only, MaskBuffer& out);

/// An input silhouette prepared for XOR: binarised (>= 128 is the subject), its pixel count and box.
struct InputMask {
  cv::Mat mask;  // CV_8UC1, 0 or 255
  PixelBox box;
  long long count = 0;
};
InputMask prepare_input_mask(const cv::Mat& mask8);

/// Number of pixels where exactly one of model and input is set (the numerator of Eq. 4).
long long xor_count(const MaskBuffer& model, const InputMask& input);

/// Non-zero pixels and their bounding box of a 0/255 mask (for masks not drawn by the rasteriser).
PixelBox nonzero_box(const cv::Mat& mask);

}  // namespace tt::track
