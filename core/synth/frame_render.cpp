#include "core/synth/frame_render.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

#include "core/render/gl_context.hpp"
#include "core/render/renderer.hpp"

namespace tt::synth {

namespace {

/// Per-vertex light of the realistic rendering: ambient, a key light from the front left above
/// the cameras and a weaker fill from the right, fixed in the world (directions towards them).
std::vector<std::array<std::uint8_t, 3>> light_colours(const std::vector<geometry::Vec3f>& normals,
                                                       const Eigen::Matrix3f& R) {
  const Eigen::Vector3f key = Eigen::Vector3f(-0.5f, -1.0f, 1.0f).normalized();
  const Eigen::Vector3f fill = Eigen::Vector3f(1.0f, -0.3f, 0.2f).normalized();
  std::vector<std::array<std::uint8_t, 3>> out(normals.size());
  for (size_t i = 0; i < normals.size(); ++i) {
    const Eigen::Vector3f n = R * normals[i];
    const float l = std::min(1.0f, 0.28f + 0.62f * std::max(0.0f, n.dot(key)) + 0.18f * std::max(0.0f, n.dot(fill)));
    // Red and green carry the light, blue marks the subject (the background is cleared to 0 there).
    const auto v = static_cast<std::uint8_t>(std::lround(255.0f * l));
    out[i] = {v, v, 255};
  }
  return out;
}

}  // namespace

int realistic_supersampling(int width, int height) {
  for (int f = 4; f > 1; --f)
    if (std::max(width, height) * f <= 16384 && double(width) * height * f * f <= 64e6) return f;
  return 1;
}

capture::Camera supersampled(const capture::Camera& cam, int f) {
  capture::Camera c = cam;
  c.width = cam.width * f;
  c.height = cam.height * f;
  c.K(0, 0) *= f;
  c.K(0, 1) *= f;
  c.K(1, 1) *= f;
  c.K(0, 2) = f * cam.K(0, 2) + 0.5 * (f - 1);
  c.K(1, 2) = f * cam.K(1, 2) + 0.5 * (f - 1);
  return c;
}

void downsample(const cv::Mat& colour_big, const cv::Mat& coverage, int f, cv::Mat& colour, cv::Mat& mask) {
  const cv::Size small(colour_big.cols / f, colour_big.rows / f);
  cv::Mat c32, c_small, cov32, cov_small;
  colour_big.convertTo(c32, CV_32FC3);
  cv::resize(c32, c_small, small, 0, 0, cv::INTER_AREA);  // the exact box mean at integer factors
  c_small.convertTo(colour, CV_8UC3);
  coverage.convertTo(cov32, CV_32F, 1.0 / 255.0);
  cv::resize(cov32, cov_small, small, 0, 0, cv::INTER_AREA);
  // More than half the samples; exactly half (common where an edge crosses a pixel) on alternate
  // pixels, so that the masks' area has no bias.
  mask.create(small, CV_8UC1);
  for (int y = 0; y < small.height; ++y)
    for (int x = 0; x < small.width; ++x) {
      const float c = cov_small.at<float>(y, x);
      const bool tie = std::abs(c - 0.5f) < 1e-4f;
      mask.at<uchar>(y, x) = (tie ? (x + y) % 2 == 0 : c > 0.5f) ? 255 : 0;
    }
}

struct FrameRenderer::Impl {
  std::unique_ptr<render::GlContext> gl;  // first in, last out: the GL objects below need it
  RenderKind kind = RenderKind::kIdeal;
  int width = 0, height = 0, factor = 1;
  std::unique_ptr<render::Framebuffer> fb_colour, fb_mask, fb_big;
  std::unique_ptr<render::CameraRenderer> renderer;
  std::unique_ptr<render::GpuMesh> gpu, light;
  std::unique_ptr<render::Texture> texture;
  render::ShadeMode shade = render::ShadeMode::kShadedColor;
  std::vector<geometry::Tri> triangles;
  float bg[3] = {kBackdropRgb[0] / 255.f, kBackdropRgb[1] / 255.f, kBackdropRgb[2] / 255.f};

  void render_ideal(const capture::Camera& cam, const Eigen::Matrix4d& cft, cv::Mat& colour, cv::Mat& mask);
  void render_realistic(const capture::Camera& cam, const Eigen::Matrix4d& cft, cv::Mat& colour, cv::Mat& mask);
};

FrameRenderer::FrameRenderer(const SynthOptions& o, const Subject& subj) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.gl = render::create_headless_context();
  m.kind = o.render;
  m.width = o.width;
  m.height = o.height;
  if (m.kind == RenderKind::kIdeal) {
    try {
      m.fb_colour = std::make_unique<render::Framebuffer>(o.width, o.height, std::max(0, o.colour_samples));
    } catch (const std::runtime_error&) {
      m.fb_colour = std::make_unique<render::Framebuffer>(o.width, o.height, 0);  // no multisampling here
    }
    m.fb_mask = std::make_unique<render::Framebuffer>(o.width, o.height, 0);
  } else {
    m.factor = realistic_supersampling(o.width, o.height);
    m.fb_big = std::make_unique<render::Framebuffer>(o.width * m.factor, o.height * m.factor, 0);
  }
  m.renderer = std::make_unique<render::CameraRenderer>();
  m.gpu = std::make_unique<render::GpuMesh>(subj.model.rest);
  m.triangles = subj.model.rest.triangles;
  const bool textured = !subj.texture.empty() && subj.model.rest.uvs.size() == subj.model.rest.vertices.size();
  if (textured) m.texture = std::make_unique<render::Texture>(subj.texture);
  if (m.kind == RenderKind::kIdeal)
    m.shade = textured ? render::ShadeMode::kShadedTexture : render::ShadeMode::kShadedColor;
  else
    m.shade = textured ? render::ShadeMode::kTexture : render::ShadeMode::kVertexColor;  // lit by the light pass
}

FrameRenderer::~FrameRenderer() = default;

void FrameRenderer::set_pose(const std::vector<geometry::Vec3f>& vertices, const Eigen::Matrix3d& table_to_world) {
  Impl& m = *impl_;
  geometry::Mesh posed;
  posed.vertices = vertices;
  posed.triangles = m.triangles;
  const std::vector<geometry::Vec3f> normals = geometry::vertex_normals(posed);
  m.gpu->update_positions(posed.vertices, &normals);
  if (m.kind != RenderKind::kRealistic) return;
  posed.colors = light_colours(normals, table_to_world.cast<float>());
  posed.normals = normals;
  m.light = std::make_unique<render::GpuMesh>(posed);
}

void FrameRenderer::render(const capture::Camera& cam, const Eigen::Matrix4d& cft, cv::Mat& colour, cv::Mat& mask) {
  if (impl_->kind == RenderKind::kIdeal) impl_->render_ideal(cam, cft, colour, mask);
  else impl_->render_realistic(cam, cft, colour, mask);
}

void FrameRenderer::Impl::render_ideal(const capture::Camera& cam, const Eigen::Matrix4d& cft, cv::Mat& colour,
                                       cv::Mat& mask) {
  fb_colour->clear(bg[0], bg[1], bg[2], 1.f);
  renderer->draw(*gpu, cam, cft, shade, texture.get());
  colour = fb_colour->read_bgr();
  fb_mask->clear();
  renderer->draw(*gpu, cam, cft, render::ShadeMode::kSilhouette);
  mask = fb_mask->read_mask();
}

/// Two supersampled passes: the albedo (texture or vertex colours) on the backdrop, then the
/// light with the subject's coverage; their product box-filtered is the image, the coverage the mask.
void FrameRenderer::Impl::render_realistic(const capture::Camera& cam, const Eigen::Matrix4d& cft, cv::Mat& colour,
                                           cv::Mat& mask) {
  const capture::Camera big = supersampled(cam, factor);
  fb_big->clear(bg[0], bg[1], bg[2], 1.f);
  renderer->draw(*gpu, big, cft, shade, texture.get());
  const cv::Mat albedo = fb_big->read_bgr();
  fb_big->clear(1.f, 1.f, 0.f, 1.f);
  renderer->draw(*light, big, cft, render::ShadeMode::kVertexColor);
  const cv::Mat lit = fb_big->read_bgr();  // B: coverage, R: light (1 on the backdrop)
  cv::Mat ch[3];
  cv::split(lit, ch);
  cv::Mat light_f, shaded;
  ch[2].convertTo(light_f, CV_32F, 1.0 / 255.0);
  cv::Mat light3;
  cv::merge(std::vector<cv::Mat>{light_f, light_f, light_f}, light3);
  albedo.convertTo(shaded, CV_32FC3);
  cv::multiply(shaded, light3, shaded);
  downsample(shaded, ch[0], factor, colour, mask);
}

}  // namespace tt::synth
