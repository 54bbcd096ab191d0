#include "core/track/silhouette_renderer.hpp"

#include <condition_variable>
#include <deque>
#include <functional>
#include <future>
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

// One GL context on one thread of the renderer's own: every EGL/GL call runs there, so worker
// threads of the tracker (TBB) never touch EGL (Mesa keeps per-thread EGL state that must not
// outlive the contexts it refers to). render() hands the job to that thread and waits; the GPU
// (or llvmpipe's own threads) does the parallel work. The context and every GL object are
// created and destroyed on the render thread.
class GlRenderer final : public SilhouetteRenderer {
 public:
  explicit GlRenderer(const geometry::Mesh& m) : topology_(m) {
    topology_.normals.clear();
    topology_.colors.clear();
    topology_.uvs.clear();
    thread_ = std::thread([this] { loop(); });
    // Fails here, not in a worker, when there is no GL.
    run([this] {
      state_.ctx = render::create_headless_context();
      state_.renderer = std::make_unique<render::CameraRenderer>();
      state_.mesh = std::make_unique<render::GpuMesh>(topology_);
    });
  }
  ~GlRenderer() override {
    try {
      run([this] {
        state_.fbs.clear();
        state_.mesh.reset();
        state_.renderer.reset();
        state_.ctx.reset();
      });
    } catch (...) {
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      quit_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }
  RenderBackend backend() const override { return RenderBackend::kGl; }
  void render(const std::vector<geometry::Vec3f>& posed, const capture::Camera& cam,
              const Eigen::Matrix4d& camera_from_mesh, MaskBuffer& out, ProjectedMesh* projected) const override {
    if (projected) project_vertices(capture::Projector(cam, camera_from_mesh), posed, *projected);
    run([&] {
      State& s = state_;
      s.mesh->update_positions(posed);
      auto& fb = s.fbs[{cam.width, cam.height}];
      if (!fb) fb = std::make_unique<render::Framebuffer>(cam.width, cam.height, 0);
      fb->clear();
      s.renderer->draw(*s.mesh, cam, camera_from_mesh, render::ShadeMode::kSilhouette, nullptr, 0.01f, 100.f);
      out.mask = fb->read_mask();
    });
    out.box = nonzero_box(out.mask);
  }

 private:
  struct State {
    std::unique_ptr<render::GlContext> ctx;
    std::unique_ptr<render::CameraRenderer> renderer;
    std::unique_ptr<render::GpuMesh> mesh;
    std::map<std::pair<int, int>, std::unique_ptr<render::Framebuffer>> fbs;
  };
  struct Job {
    std::function<void()> fn;
    std::promise<void> done;
  };
  /// Runs fn on the render thread and waits for it; its exception is rethrown here.
  void run(std::function<void()> fn) const {
    Job job{std::move(fn), {}};
    std::future<void> f = job.done.get_future();
    {
      std::lock_guard<std::mutex> lock(mutex_);
      queue_.push_back(&job);
    }
    cv_.notify_all();
    f.get();
  }
  void loop() {
    for (;;) {
      Job* job = nullptr;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        cv_.wait(lock, [this] { return quit_ || !queue_.empty(); });
        if (queue_.empty()) return;
        job = queue_.front();
        queue_.pop_front();
      }
      try {
        job->fn();
        job->done.set_value();
      } catch (...) {
        job->done.set_exception(std::current_exception());
      }
    }
  }
  geometry::Mesh topology_;
  mutable State state_;  // used on the render thread only
  mutable std::mutex mutex_;
  mutable std::condition_variable cv_;
  mutable std::deque<Job*> queue_;
  bool quit_ = false;
  std::thread thread_;
};

}  // namespace

std::unique_ptr<SilhouetteRenderer> make_silhouette_renderer(RenderBackend backend, const geometry::Mesh& topology) {
  if (backend == RenderBackend::kGl) return std::make_unique<GlRenderer>(topology);
  return std::make_unique<CpuRenderer>(topology);
}

}  // namespace tt::track
