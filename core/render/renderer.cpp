#include "core/render/renderer.hpp"

#include <stdexcept>

#include <glad/gl.h>
#include <glm/gtc/type_ptr.hpp>
#include <glm/vec2.hpp>
#include <glm/vec4.hpp>
#include <opencv2/imgproc.hpp>
#include <tt_shaders/shaders.hpp>

#include "core/render/gl_math.hpp"
#include "core/render/shader_program.hpp"

namespace tt::render {

// ---------------------------------------------------------------- Framebuffer
Framebuffer::Framebuffer(int width, int height, int samples) : w_(width), h_(height), samples_(samples) {
  auto make_targets = [&](unsigned& fbo, unsigned& color, unsigned& depth, int s) {
    glGenFramebuffers(1, &fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glGenRenderbuffers(1, &depth);
    glBindRenderbuffer(GL_RENDERBUFFER, depth);
    if (s > 0) {
      glGenRenderbuffers(1, &color);
      glBindRenderbuffer(GL_RENDERBUFFER, color);
      glRenderbufferStorageMultisample(GL_RENDERBUFFER, s, GL_RGBA8, w_, h_);
      glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color);
      glBindRenderbuffer(GL_RENDERBUFFER, depth);
      glRenderbufferStorageMultisample(GL_RENDERBUFFER, s, GL_DEPTH_COMPONENT24, w_, h_);
    } else {
      glGenTextures(1, &color);
      glBindTexture(GL_TEXTURE_2D, color);
      glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, w_, h_, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
      glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, color, 0);
      glBindRenderbuffer(GL_RENDERBUFFER, depth);
      glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, w_, h_);
    }
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
      throw std::runtime_error("incomplete framebuffer");
  };
  if (samples_ > 0) {
    make_targets(fbo_, color_, depth_, samples_);
    make_targets(resolve_fbo_, resolve_color_, resolve_depth_, 0);
  } else {
    make_targets(fbo_, color_, depth_, 0);
    resolve_fbo_ = fbo_;
    resolve_color_ = color_;
  }
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
}

Framebuffer::~Framebuffer() {
  if (samples_ > 0) {
    glDeleteFramebuffers(1, &resolve_fbo_);
    glDeleteTextures(1, &resolve_color_);
    glDeleteRenderbuffers(1, &resolve_depth_);
    glDeleteRenderbuffers(1, &color_);
  } else {
    glDeleteTextures(1, &color_);
  }
  glDeleteFramebuffers(1, &fbo_);
  glDeleteRenderbuffers(1, &depth_);
}

void Framebuffer::bind() const {
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
  glViewport(0, 0, w_, h_);
}

void Framebuffer::clear(float r, float g, float b, float a) const {
  bind();
  glClearColor(r, g, b, a);
  glClearDepth(1.0);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
}

void Framebuffer::resolve() const {
  if (samples_ <= 0) return;
  glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo_);
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, resolve_fbo_);
  glBlitFramebuffer(0, 0, w_, h_, 0, 0, w_, h_, GL_COLOR_BUFFER_BIT, GL_NEAREST);
}

cv::Mat Framebuffer::read_bgr() const {
  resolve();
  glBindFramebuffer(GL_READ_FRAMEBUFFER, resolve_fbo_);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  cv::Mat rgba(h_, w_, CV_8UC4);
  glReadPixels(0, 0, w_, h_, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data);
  cv::Mat bgr;
  cv::cvtColor(rgba, bgr, cv::COLOR_RGBA2BGR);
  bind();
  return bgr;
}

cv::Mat Framebuffer::read_mask() const {
  resolve();
  glBindFramebuffer(GL_READ_FRAMEBUFFER, resolve_fbo_);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  cv::Mat red(h_, w_, CV_8UC1);
  glReadPixels(0, 0, w_, h_, GL_RED, GL_UNSIGNED_BYTE, red.data);
  cv::Mat out;
  cv::threshold(red, out, 127, 255, cv::THRESH_BINARY);
  bind();
  return out;
}

cv::Mat Framebuffer::read_depth(float n, float f) const {
  if (samples_ > 0) throw std::runtime_error("depth readback needs a single-sample framebuffer");
  glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo_);
  glPixelStorei(GL_PACK_ALIGNMENT, 4);
  cv::Mat d(h_, w_, CV_32FC1);
  glReadPixels(0, 0, w_, h_, GL_DEPTH_COMPONENT, GL_FLOAT, d.data);
  for (int y = 0; y < h_; ++y) {
    float* row = d.ptr<float>(y);
    for (int x = 0; x < w_; ++x) {
      const float z_ndc = row[x] * 2.f - 1.f;
      row[x] = row[x] >= 1.f ? 0.f : 2.f * f * n / ((f + n) - z_ndc * (f - n));
    }
  }
  return d;
}

// ---------------------------------------------------------------- GpuMesh
GpuMesh::GpuMesh(const geometry::Mesh& mesh)
    : nv_(static_cast<int>(mesh.vertices.size())), ni_(static_cast<int>(mesh.triangles.size() * 3)) {
  glGenVertexArrays(1, &vao_);
  glBindVertexArray(vao_);
  auto buffer = [](unsigned& vbo, const void* data, size_t bytes, int loc, int comps, GLenum usage) {
    glGenBuffers(1, &vbo);
    glBindBuffer(GL_ARRAY_BUFFER, vbo);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(bytes), data, usage);
    glEnableVertexAttribArray(loc);
    glVertexAttribPointer(loc, comps, GL_FLOAT, GL_FALSE, 0, nullptr);
  };
  buffer(vbo_pos_, mesh.vertices.data(), mesh.vertices.size() * 12, 0, 3, GL_DYNAMIC_DRAW);
  const std::vector<geometry::Vec3f> normals =
      mesh.normals.size() == mesh.vertices.size() ? mesh.normals : geometry::vertex_normals(mesh);
  buffer(vbo_nrm_, normals.data(), normals.size() * 12, 1, 3, GL_DYNAMIC_DRAW);
  std::vector<float> col(mesh.vertices.size() * 3, 0.8f);
  if (mesh.colors.size() == mesh.vertices.size())
    for (size_t i = 0; i < mesh.colors.size(); ++i)
      for (int k = 0; k < 3; ++k) col[i * 3 + k] = mesh.colors[i][k] / 255.f;
  buffer(vbo_col_, col.data(), col.size() * 4, 2, 3, GL_STATIC_DRAW);
  std::vector<float> uv(mesh.vertices.size() * 2, 0.f);
  if (mesh.uvs.size() == mesh.vertices.size())
    for (size_t i = 0; i < mesh.uvs.size(); ++i) {
      uv[i * 2] = mesh.uvs[i].x();
      uv[i * 2 + 1] = mesh.uvs[i].y();
    }
  buffer(vbo_uv_, uv.data(), uv.size() * 4, 3, 2, GL_STATIC_DRAW);
  glGenBuffers(1, &ebo_);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ebo_);
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(mesh.triangles.size() * 12), mesh.triangles.data(),
               GL_STATIC_DRAW);
  glBindVertexArray(0);
}

GpuMesh::~GpuMesh() {
  const unsigned bufs[] = {vbo_pos_, vbo_nrm_, vbo_col_, vbo_uv_, ebo_};
  glDeleteBuffers(5, bufs);
  glDeleteVertexArrays(1, &vao_);
}

void GpuMesh::update_positions(const std::vector<geometry::Vec3f>& p, const std::vector<geometry::Vec3f>* n) {
  if (static_cast<int>(p.size()) != nv_) throw std::runtime_error("update_positions: vertex count changed");
  glBindBuffer(GL_ARRAY_BUFFER, vbo_pos_);
  glBufferSubData(GL_ARRAY_BUFFER, 0, static_cast<GLsizeiptr>(p.size() * 12), p.data());
  if (n && static_cast<int>(n->size()) == nv_) {
    glBindBuffer(GL_ARRAY_BUFFER, vbo_nrm_);
    glBufferSubData(GL_ARRAY_BUFFER, 0, static_cast<GLsizeiptr>(n->size() * 12), n->data());
  }
}

void GpuMesh::draw() const {
  glBindVertexArray(vao_);
  glDrawElements(GL_TRIANGLES, ni_, GL_UNSIGNED_INT, nullptr);
  glBindVertexArray(0);
}

// ---------------------------------------------------------------- Texture
Texture::Texture(const cv::Mat& bgr) {
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  glGenTextures(1, &id_);
  glBindTexture(GL_TEXTURE_2D, id_);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB8, rgb.cols, rgb.rows, 0, GL_RGB, GL_UNSIGNED_BYTE, rgb.data);
  glGenerateMipmap(GL_TEXTURE_2D);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
}

Texture::~Texture() { glDeleteTextures(1, &id_); }

// ---------------------------------------------------------------- CameraRenderer
CameraRenderer::CameraRenderer() { program_ = compile_program(shaders::mesh_vs, shaders::mesh_fs, "mesh"); }
CameraRenderer::~CameraRenderer() { glDeleteProgram(program_); }

void CameraRenderer::draw(const GpuMesh& mesh, const capture::Camera& cam, const Eigen::Matrix4d& camera_from_mesh,
                          ShadeMode mode, const Texture* texture, float near_m, float far_m) {
  glUseProgram(program_);
  // The uniforms as GL takes them (gl_math.hpp): the model-view transform (OpenCV camera axes;
  // the shader projects through the intrinsics and distortion itself), fx fy cx cy, size, near/far.
  const glm::mat4 mv = to_glm(camera_from_mesh);
  const glm::vec4 intrinsics(cam.K(0, 0), cam.K(1, 1), cam.K(0, 2), cam.K(1, 2));
  const glm::vec2 size(cam.width, cam.height), near_far(near_m, far_m);
  glUniformMatrix4fv(glGetUniformLocation(program_, "u_model_view"), 1, GL_FALSE, glm::value_ptr(mv));
  glUniform4fv(glGetUniformLocation(program_, "u_intrinsics"), 1, glm::value_ptr(intrinsics));
  glUniform1f(glGetUniformLocation(program_, "u_skew"), static_cast<float>(cam.K(0, 1)));
  glUniform2fv(glGetUniformLocation(program_, "u_size"), 1, glm::value_ptr(size));
  glUniform2fv(glGetUniformLocation(program_, "u_near_far"), 1, glm::value_ptr(near_far));
  float d[12] = {0};
  for (size_t i = 0; i < cam.distortion.size() && i < 12; ++i) d[i] = static_cast<float>(cam.distortion[i]);
  glUniform1fv(glGetUniformLocation(program_, "u_dist"), 12, d);
  glUniform1i(glGetUniformLocation(program_, "u_ndist"), cam.has_distortion() ? 12 : 0);
  glUniform1i(glGetUniformLocation(program_, "u_mode"), static_cast<int>(mode));
  if (texture) {
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D, texture->id());
    glUniform1i(glGetUniformLocation(program_, "u_texture"), 0);
  }
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDisable(GL_CULL_FACE);
  glDisable(GL_BLEND);
  mesh.draw();
  glUseProgram(0);
}

cv::Mat render_silhouette(const geometry::Mesh& mesh, const capture::Camera& cam, const Eigen::Matrix4d& camera_from_mesh) {
  Framebuffer fb(cam.width, cam.height, 0);
  fb.clear();
  GpuMesh gm(mesh);
  CameraRenderer r;
  r.draw(gm, cam, camera_from_mesh, ShadeMode::kSilhouette);
  return fb.read_mask();
}

}  // namespace tt::render
