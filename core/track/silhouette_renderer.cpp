#include "core/track/silhouette_renderer.hpp"

#include <map>
#include <mutex>
#include <thread>

#include "core/render/gl_context.hpp"
#include "core/render/renderer.hpp"
#include "core/util/error.hpp"

namespace tt::track {

std::string backend_name(RenderBackend b) { return b == RenderBackend::kGl ? "gl" : "cpu"; }

RenderBackend parse_backend(const std::string& name) {
  if (name == "cpu") return RenderBackend::kCpu;
  if (name == "gl") return RenderBackend::kGl;
  input_error("renderer: unknown back end \"" + name + "\" (expected cpu or gl)");
}

namespace {

class CpuRenderer final : public SilhouetteRenderer {
 public:
  explicit CpuRenderer(const geometry::Mesh& m) : triangles_(m.triangles) {
    const auto topo = geometry::analyse_topology(m);
    front_only_ = topo.closed && topo.oriented && topo.nonmanifold_edges == 0;
  }
  RenderBackend backend() const override { return RenderBackend::kCpu; }
  void render(const std::vector<geometry::Vec3f>& posed, const capture::Camera& cam,
              const Eigen::Matrix4d& camera_from_mesh, MaskBuffer& out, ProjectedMesh* projected) const override {
    ProjectedMesh local;
    ProjectedMesh& p = projected ? *projected : local;
    project_vertices(capture::Projector(cam, camera_from_mesh), posed, p);
    rasterise_silhouette(p, triangles_, cam.width, cam.height, front_only_, out);
  }

 private:
  std::vector<geometry::Tri> triangles_;
  bool front_only_ = false;
};

// One GL context per rendering thread (contexts are never shared across threads). Each is
// released after every render so that the renderer's destructor can make it current to free it.
class GlRenderer final : public SilhouetteRenderer {
 public:
  explicit GlRenderer(const geometry::Mesh& m) : topology_(m) {
    topology_.normals.clear();
    topology_.colors.clear();
    topology_.uvs.clear();
    state_for_this_thread();  // fails here, not in a worker, when there is no GL
  }
  ~GlRenderer() override {
    for (auto& [id, s] : states_) {
      s->ctx->make_current();
      s->fbs.clear();
      s->mesh.reset();
      s->renderer.reset();
      s->ctx->release_current();
    }
  }
  RenderBackend backend() const override { return RenderBackend::kGl; }
  void render(const std::vector<geometry::Vec3f>& posed, const capture::Camera& cam,
              const Eigen::Matrix4d& camera_from_mesh, MaskBuffer& out, ProjectedMesh* projected) const override {
    if (projected) project_vertices(capture::Projector(cam, camera_from_mesh), posed, *projected);
    State& s = state_for_this_thread();
    s.ctx->make_current();
    s.mesh->update_positions(posed);
    auto& fb = s.fbs[{cam.width, cam.height}];
    if (!fb) fb = std::make_unique<render::Framebuffer>(cam.width, cam.height, 0);
    fb->clear();
    s.renderer->draw(*s.mesh, cam, camera_from_mesh, render::ShadeMode::kSilhouette, nullptr, 0.01f, 100.f);
    out.mask = fb->read_mask();
    s.ctx->release_current();
    out.box = nonzero_box(out.mask);
  }

 private:
  struct State {
    std::unique_ptr<render::GlContext> ctx;
    std::unique_ptr<render::CameraRenderer> renderer;
    std::unique_ptr<render::GpuMesh> mesh;
    std::map<std::pair<int, int>, std::unique_ptr<render::Framebuffer>> fbs;
  };
  State& state_for_this_thread() const {
    std::lock_guard<std::mutex> lock(mutex_);
    auto& s = states_[std::this_thread::get_id()];
    if (!s) {
      auto n = std::make_unique<State>();
      n->ctx = render::create_headless_context();
      n->renderer = std::make_unique<render::CameraRenderer>();
      n->mesh = std::make_unique<render::GpuMesh>(topology_);
      n->ctx->release_current();
      s = std::move(n);
    }
    return *s;
  }
  geometry::Mesh topology_;
  mutable std::mutex mutex_;
  mutable std::map<std::thread::id, std::unique_ptr<State>> states_;
};

}  // namespace

std::unique_ptr<SilhouetteRenderer> make_silhouette_renderer(RenderBackend backend, const geometry::Mesh& topology) {
  if (backend == RenderBackend::kGl) return std::make_unique<GlRenderer>(topology);
  return std::make_unique<CpuRenderer>(topology);
}

}  // namespace tt::track
