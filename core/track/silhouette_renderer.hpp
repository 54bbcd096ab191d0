#pragma once
// Silhouettes of a posed mesh through calibrated cameras, with two interchangeable back ends:
// the CPU rasteriser (raster.hpp; fastest without a GPU) and the GL renderer of core/render
// (headless EGL; every worker thread that renders makes its own context on first use). Both use
// the same projection (OpenCV model, distortion per vertex) and the pixel-centre rule, so their
// masks agree up to pixels whose centre lies within 1/256 px of an edge.
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/capture/camera.hpp"
#include "core/geometry/mesh.hpp"
#include "core/track/raster.hpp"

namespace tt::track {

enum class RenderBackend { kCpu, kGl };

/// "cpu" / "gl"; parse throws tt::InputError naming the value.
std::string backend_name(RenderBackend b);
RenderBackend parse_backend(const std::string& name);

class SilhouetteRenderer {
 public:
  virtual ~SilhouetteRenderer() = default;
  virtual RenderBackend backend() const = 0;
  /// Renders the mesh with vertex positions `posed` (the topology given at construction), in
  /// the frame that camera_from_mesh maps to the camera, into out (cam.width x cam.height).
  /// When projected is given, it receives the vertices' pixel positions (the CPU back end
  /// computes them anyway; the GL back end computes them on request). Safe to call
  /// concurrently from several threads.
  virtual void render(const std::vector<geometry::Vec3f>& posed, const capture::Camera& cam,
                      const Eigen::Matrix4d& camera_from_mesh, MaskBuffer& out,
                      ProjectedMesh* projected = nullptr) const = 0;
};

/// The renderer for a mesh topology (triangles; vertex count from mesh.vertices). The CPU back
/// end draws only front faces when the mesh is closed and consistently oriented.
/// kGl throws std::runtime_error when no GL context can be made (on first render).
std::unique_ptr<SilhouetteRenderer> make_silhouette_renderer(RenderBackend backend, const geometry::Mesh& topology);

}  // namespace tt::track
