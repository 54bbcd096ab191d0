#pragma once
// Offscreen rendering of meshes through calibrated cameras: framebuffer with readback,
// GPU mesh buffers, and the camera shader (shaders/mesh_*.glsl). Needs a current GL context.
#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "core/capture/camera.hpp"
#include "core/geometry/mesh.hpp"

namespace tt::render {

/// An RGBA8 + 24-bit depth framebuffer, optionally multisampled (resolved on readback).
class Framebuffer {
 public:
  Framebuffer(int width, int height, int samples = 0);
  ~Framebuffer();
  Framebuffer(const Framebuffer&) = delete;
  Framebuffer& operator=(const Framebuffer&) = delete;

  void bind() const;
  void clear(float r = 0, float g = 0, float b = 0, float a = 0) const;
  int width() const { return w_; }
  int height() const { return h_; }
  /// CV_8UC3 BGR image, row 0 at the top (image order of the camera).
  cv::Mat read_bgr() const;
  /// CV_8UC1 0/255 from the red channel (>= 128).
  cv::Mat read_mask() const;
  /// CV_32FC1 camera-frame depth z (metres); 0 where nothing was drawn.
  cv::Mat read_depth(float near_m, float far_m) const;
  unsigned color_texture() const { return resolve_color_; }

 private:
  void resolve() const;
  int w_, h_, samples_;
  unsigned fbo_ = 0, color_ = 0, depth_ = 0;          // render targets
  unsigned resolve_fbo_ = 0, resolve_color_ = 0, resolve_depth_ = 0;  // single-sample copy
};

/// A mesh uploaded to the GPU. Positions can be updated cheaply (posed meshes).
class GpuMesh {
 public:
  explicit GpuMesh(const geometry::Mesh& mesh);
  ~GpuMesh();
  GpuMesh(const GpuMesh&) = delete;
  GpuMesh& operator=(const GpuMesh&) = delete;
  void update_positions(const std::vector<geometry::Vec3f>& positions,
                        const std::vector<geometry::Vec3f>* normals = nullptr);
  void draw() const;
  int vertex_count() const { return nv_; }

 private:
  unsigned vao_ = 0, vbo_pos_ = 0, vbo_nrm_ = 0, vbo_col_ = 0, vbo_uv_ = 0, ebo_ = 0;
  int nv_ = 0, ni_ = 0;
};

enum class ShadeMode { kSilhouette = 0, kVertexColor = 1, kShadedColor = 2, kTexture = 3, kShadedTexture = 4 };

/// An RGB texture (e.g. a baked atlas).
class Texture {
 public:
  explicit Texture(const cv::Mat& bgr);
  ~Texture();
  Texture(const Texture&) = delete;
  Texture& operator=(const Texture&) = delete;
  unsigned id() const { return id_; }

 private:
  unsigned id_ = 0;
};

/// Draws meshes through an OpenCV camera model into the bound framebuffer.
class CameraRenderer {
 public:
  CameraRenderer();
  ~CameraRenderer();
  CameraRenderer(const CameraRenderer&) = delete;
  CameraRenderer& operator=(const CameraRenderer&) = delete;

  /// camera_from_mesh: 4x4 from the mesh's frame to the camera frame (OpenCV axes).
  void draw(const GpuMesh& mesh, const capture::Camera& cam, const Eigen::Matrix4d& camera_from_mesh,
            ShadeMode mode, const Texture* texture = nullptr, float near_m = 0.05f, float far_m = 50.f);

 private:
  unsigned program_ = 0;
};

/// Convenience: a silhouette mask (CV_8UC1 0/255) of a mesh seen by a camera.
cv::Mat render_silhouette(const geometry::Mesh& mesh, const capture::Camera& cam,
                          const Eigen::Matrix4d& camera_from_mesh);

}  // namespace tt::render
