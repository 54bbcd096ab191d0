#include "core/refine/silhouette_fit.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/track/raster.hpp"
#include "core/track/silhouette_renderer.hpp"
#include "core/util/parallel.hpp"

namespace tt::refine {

namespace {

/// What one pass over every view measured for the current rest vertices.
struct Measurement {
  long long xor_pixels = 0;
  std::vector<double> sum;  // per vertex: summed wanted move along the normal (m)
  std::vector<int> count;   // per vertex: views where it is on the outline
};

/// True when the 3x3 pixels around (x, y) of a 0/255 mask hold both values (on the outline).
bool on_outline(const cv::Mat& m, int x, int y) {
  if (x < 1 || y < 1 || x >= m.cols - 1 || y >= m.rows - 1) return false;
  bool any_in = false, any_out = false;
  for (int dy = -1; dy <= 1; ++dy) {
    const std::uint8_t* row = m.ptr<std::uint8_t>(y + dy);
    for (int dx = -1; dx <= 1; ++dx) (row[x + dx] ? any_in : any_out) = true;
  }
  return any_in && any_out;
}

/// Signed distance in pixels from the pixel centre (x, y) to the outline of a 0/255 mask, with
/// the convention of silhouette::Silhouette (positive outside, +-0.5 at the pixels on either side
/// of the outline), searched within `reach` pixels (farther counts as reach + 0.5).
float outline_distance_at(const cv::Mat& m, int x, int y, int reach) {
  const auto at = [&](int xx, int yy) {
    return xx >= 0 && yy >= 0 && xx < m.cols && yy < m.rows && m.at<std::uint8_t>(yy, xx) != 0;
  };
  const bool in = at(x, y);
  int best2 = (reach + 1) * (reach + 1);
  for (int dy = -reach; dy <= reach; ++dy)
    for (int dx = -reach; dx <= reach; ++dx)
      if (dx * dx + dy * dy < best2 && at(x + dx, y + dy) != in) best2 = dx * dx + dy * dy;
  const float d = std::sqrt(static_cast<float>(best2));
  return in ? 0.5f - d : d - 0.5f;
}

/// The same, bilinear between the four pixel centres around (u, v).
float outline_distance(const cv::Mat& m, double u, double v, int reach) {
  const int x0 = static_cast<int>(std::floor(u)), y0 = static_cast<int>(std::floor(v));
  const float fx = static_cast<float>(u - x0), fy = static_cast<float>(v - y0);
  const float d00 = outline_distance_at(m, x0, y0, reach), d10 = outline_distance_at(m, x0 + 1, y0, reach);
  const float d01 = outline_distance_at(m, x0, y0 + 1, reach), d11 = outline_distance_at(m, x0 + 1, y0 + 1, reach);
  const float top = d00 + fx * (d10 - d00), bot = d01 + fx * (d11 - d01);
  return top + fy * (bot - top);
}

std::uint8_t mask_at(const cv::Mat& m, double u, double v) {
  const int x = static_cast<int>(std::lround(u)), y = static_cast<int>(std::lround(v));
  if (x < 0 || y < 0 || x >= m.cols || y >= m.rows) return 0;
  return m.at<std::uint8_t>(y, x);
}

}  // namespace

SilhouetteFitResult fit_to_silhouettes(const body::SkinnedModel& model, const std::vector<Eigen::VectorXd>& poses,
                                       const capture::Capture& cap, const silhouette::SilhouetteSet& sils,
                                       const SilhouetteFitOptions& opt, const JobContext& ctx) {
  if (poses.size() != cap.frames.size())
    throw std::invalid_argument("fit_to_silhouettes: one pose per capture frame expected");
  const body::Skeleton& skel = model.skeleton;
  const size_t V = model.rest.vertices.size();
  const size_t F = sils.frames.size(), C = sils.cameras.size();
  const auto renderer = track::make_silhouette_renderer(track::RenderBackend::kCpu, model.rest);
  std::vector<track::InputMask> inputs(C * F);
  for (size_t ci = 0; ci < C; ++ci)
    for (size_t fi = 0; fi < F; ++fi)
      inputs[ci * F + fi] = track::prepare_input_mask(sils.items[ci * F + fi]->mask());
  std::vector<std::vector<Eigen::Matrix4d>> H(F);
  for (size_t fi = 0; fi < F; ++fi)
    H[fi] = body::skinning_transforms(skel, body::forward_kinematics(skel, poses[static_cast<size_t>(sils.frames[fi])]));

  // Every view renders the posed model; its outline vertices (normal across the ray, facing
  // out of the rendered silhouette) read the observed signed distance at their sub-pixel
  // position, less (outline_correction) the rendered model's own signed distance there: positive
  // = the model's outline reaches beyond the silhouette there, so move in.
  auto measure = [&](const std::vector<geometry::Vec3f>& rest) {
    std::vector<long long> xors(F, 0);
    std::vector<std::vector<float>> sums(F, std::vector<float>(V, 0.f));
    std::vector<std::vector<int>> counts(F, std::vector<int>(V, 0));
    tt::parallel_for(0, F, [&](size_t fi) {
      const int t = sils.frames[fi];
      const std::vector<geometry::Vec3f> posed = body::skin_vertices(rest, model.weights, H[fi]);
      const std::vector<geometry::Vec3f> normals = geometry::vertex_normals(posed, model.rest.triangles);
      track::MaskBuffer buf;
      track::ProjectedMesh proj;
      for (size_t ci = 0; ci < C; ++ci) {
        const int c = sils.cameras[ci];
        const capture::Camera& cam = cap.cameras[static_cast<size_t>(c)];
        const Eigen::Matrix4d M = cap.camera_from_table(c, t);
        renderer->render(posed, cam, M, buf, &proj);
        xors[fi] += track::xor_count(buf, inputs[ci * F + fi]);
        const silhouette::Silhouette& sil = *sils.items[ci * F + fi];
        const capture::Projector projector(cam, M);
        const Eigen::Matrix3d R = M.topLeftCorner<3, 3>();
        for (size_t k = 0; k < V; ++k) {
          if (!proj.ok[k]) continue;
          const Eigen::Vector2d uv = proj.uv[k].cast<double>();
          if (!on_outline(buf.mask, static_cast<int>(std::lround(uv.x())), static_cast<int>(std::lround(uv.y())))) continue;
          const Eigen::Vector3d X = posed[k].cast<double>();
          const Eigen::Vector3d n = normals[k].cast<double>();
          const Eigen::Vector3d ray = (R * X + M.topRightCorner<3, 1>()).normalized();
          if (std::abs((R * n).dot(ray)) > opt.max_normal_dot) continue;
          Eigen::Vector2d uv2;
          if (!projector.project(X + 0.001 * n, uv2)) continue;
          const Eigen::Vector2d d = uv2 - uv;  // image motion of a 1 mm move along the normal
          const double px_per_m = d.norm() * 1000.0;
          if (px_per_m < 1e-3) continue;
          const Eigen::Vector2d dir = d.normalized();
          // An outer outline: outside the rendered silhouette just beyond, inside just before.
          if (mask_at(buf.mask, uv.x() + 1.5 * dir.x(), uv.y() + 1.5 * dir.y()) != 0) continue;
          if (mask_at(buf.mask, uv.x() - 1.5 * dir.x(), uv.y() - 1.5 * dir.y()) == 0) continue;
          // Observed signed distance (positive: the model reaches beyond the silhouette), less
          // the vertex's own offset from the rendered outline (outline_correction).
          double e = sil.sample(uv.x(), uv.y());
          if (opt.outline_correction) e -= outline_distance(buf.mask, uv.x(), uv.y(), 3);
          e = std::clamp(e, -opt.clamp_px, opt.clamp_px);
          sums[fi][k] += static_cast<float>(-e / px_per_m);
          ++counts[fi][k];
        }
      }
    });
    Measurement m;
    for (long long x : xors) m.xor_pixels += x;
    m.sum.assign(V, 0.0);
    m.count.assign(V, 0);
    for (size_t fi = 0; fi < F; ++fi)
      for (size_t k = 0; k < V; ++k) {
        m.sum[k] += sums[fi][k];
        m.count[k] += counts[fi][k];
      }
    return m;
  };

  // Vertex neighbours (edges of the triangles) for the smoothness term.
  std::vector<std::vector<int>> nbr(V);
  for (const auto& tri : model.rest.triangles)
    for (int i = 0; i < 3; ++i) {
      nbr[static_cast<size_t>(tri[i])].push_back(tri[(i + 1) % 3]);
      nbr[static_cast<size_t>(tri[(i + 1) % 3])].push_back(tri[i]);
    }
  for (auto& l : nbr) {
    std::sort(l.begin(), l.end());
    l.erase(std::unique(l.begin(), l.end()), l.end());
  }

  SilhouetteFitResult out;
  out.model = model;
  std::vector<geometry::Vec3f> rest = model.rest.vertices;
  std::vector<double> total(V, 0.0);  // move so far along the start normal
  const std::vector<geometry::Vec3f> normals0 = geometry::vertex_normals(model.rest);
  Measurement cur = measure(rest);
  out.xor_per_round.push_back(cur.xor_pixels);
  double step_scale = 1.0;
  for (int r = 0; r < opt.rounds; ++r) {
    ctx.check_stop();
    ctx.report(static_cast<double>(r) / opt.rounds, "refine", "silhouette fit round " + std::to_string(r + 1));
    // Data term: the mean wanted move of each vertex over its outline views, weighted by their
    // number; the smoothness term carries it to its neighbours (weighted Jacobi iterations).
    std::vector<double> target(V, 0.0), d(V, 0.0), next(V, 0.0);
    for (size_t k = 0; k < V; ++k)
      if (cur.count[k] > 0) d[k] = target[k] = cur.sum[k] / cur.count[k];
    for (int it = 0; it < opt.smooth_iterations; ++it) {
      tt::parallel_for(0, V, [&](size_t k) {
        double s = 0;
        for (int j : nbr[k]) s += d[static_cast<size_t>(j)];
        const double w = cur.count[k];
        next[k] = (w * target[k] + opt.smooth * s) / (w + opt.smooth * static_cast<double>(nbr[k].size()) + 1e-12);
      });
      d.swap(next);
    }
    std::vector<geometry::Vec3f> trial = rest;
    std::vector<double> trial_total = total;
    for (size_t k = 0; k < V; ++k) {
      const double step = std::clamp(d[k] * step_scale, -opt.max_step_m, opt.max_step_m);
      trial_total[k] = std::clamp(total[k] + step, -opt.max_total_m, opt.max_total_m);
      trial[k] = model.rest.vertices[k] + static_cast<float>(trial_total[k]) * normals0[k];
    }
    Measurement m = measure(trial);
    if (m.xor_pixels >= cur.xor_pixels) {  // no better: a smaller step next round
      step_scale *= 0.5;
      continue;
    }
    rest.swap(trial);
    total.swap(trial_total);
    cur = std::move(m);
    out.xor_per_round.push_back(cur.xor_pixels);
    ++out.rounds_kept;
  }
  out.model.rest.vertices = rest;
  double s = 0;
  for (double x : total) s += std::abs(x);
  out.mean_move_m = V ? s / static_cast<double>(V) : 0.0;
  return out;
}

}  // namespace tt::refine
