#include "core/refine/skinned_carve.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <unordered_map>

#include "core/geometry/closest_point.hpp"
#include "core/geometry/iso_surface.hpp"
#include "core/hull/hull_field.hpp"
#include "core/hull/visual_hull.hpp"
#include "core/util/error.hpp"
#include "core/util/parallel.hpp"

namespace tt::refine {

namespace {

using Clock = std::chrono::steady_clock;

/// Inside/outside of a closed mesh at the points of a grid: crossings of each grid column
/// (a line along z) with the triangles, counted with their orientation (winding number).
std::vector<std::uint8_t> inside_grid(const geometry::Mesh& m, const geometry::GridSpec& g) {
  const size_t nxy = static_cast<size_t>(g.nx) * static_cast<size_t>(g.ny);
  std::vector<std::vector<std::pair<float, int>>> cols(nxy);
  // Columns sit a little off the grid's x and y so that no column passes exactly through an
  // edge or a vertex of the mesh (its crossings would count twice or not at all).
  const double jx = 1.234567e-4 * g.voxel, jy = 2.345678e-4 * g.voxel;
  for (const auto& t : m.triangles) {
    const Eigen::Vector3d a = m.vertices[static_cast<size_t>(t[0])].cast<double>();
    const Eigen::Vector3d b = m.vertices[static_cast<size_t>(t[1])].cast<double>();
    const Eigen::Vector3d c = m.vertices[static_cast<size_t>(t[2])].cast<double>();
    const double area = (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
    if (area == 0.0) continue;
    const double ox = g.origin.x() + jx, oy = g.origin.y() + jy;
    const int i0 = std::max(0, static_cast<int>(std::ceil((std::min({a.x(), b.x(), c.x()}) - ox) / g.voxel)));
    const int i1 = std::min(g.nx - 1, static_cast<int>(std::floor((std::max({a.x(), b.x(), c.x()}) - ox) / g.voxel)));
    const int j0 = std::max(0, static_cast<int>(std::ceil((std::min({a.y(), b.y(), c.y()}) - oy) / g.voxel)));
    const int j1 = std::min(g.ny - 1, static_cast<int>(std::floor((std::max({a.y(), b.y(), c.y()}) - oy) / g.voxel)));
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) {
        const double x = ox + i * g.voxel, y = oy + j * g.voxel;
        // Barycentric coordinates in the xy projection.
        const double w0 = ((b.x() - x) * (c.y() - y) - (b.y() - y) * (c.x() - x)) / area;
        const double w1 = ((c.x() - x) * (a.y() - y) - (c.y() - y) * (a.x() - x)) / area;
        const double w2 = 1.0 - w0 - w1;
        if (w0 < 0 || w1 < 0 || w2 < 0) continue;
        const double z = w0 * a.z() + w1 * b.z() + w2 * c.z();
        // Counter-clockwise seen from outside: a face looking up (area > 0) is left going up.
        cols[static_cast<size_t>(j) * static_cast<size_t>(g.nx) + static_cast<size_t>(i)].push_back(
            {static_cast<float>(z), area > 0 ? -1 : +1});
      }
  }
  std::vector<std::uint8_t> in(nxy * static_cast<size_t>(g.nz), 0);
  tt::parallel_for(0, nxy, [&](size_t col) {
    auto& c = cols[col];
    if (c.empty()) return;
    std::sort(c.begin(), c.end());
    int wind = 0;
    size_t q = 0;
    for (int k = 0; k < g.nz; ++k) {
      const float z = g.origin.z() + static_cast<float>(k) * g.voxel;
      while (q < c.size() && c[q].first < z) wind += c[q++].second;
      if (wind > 0) in[col + nxy * static_cast<size_t>(k)] = 1;
    }
  });
  return in;
}

/// Nearest model vertex (frame-0 pose) within a radius, on a uniform hash grid.
class NearestVertex {
 public:
  NearestVertex(const std::vector<geometry::Vec3f>& pts, double cell) : pts_(pts), cell_(cell) {
    for (size_t k = 0; k < pts.size(); ++k) cells_[key(cell_of(pts[k]))].push_back(static_cast<int>(k));
  }
  /// Index of the nearest point within radius of p, or -1: shells of cells around p's cell,
  /// outward until the best distance found is inside the shells searched.
  int find(const Eigen::Vector3f& p, double radius) const {
    const Eigen::Vector3i c = cell_of(p);
    const int r_max = static_cast<int>(std::ceil(radius / cell_));
    int best = -1;
    float best_d = static_cast<float>(radius * radius);
    for (int r = 0; r <= r_max; ++r) {
      for (int dz = -r; dz <= r; ++dz)
        for (int dy = -r; dy <= r; ++dy)
          for (int dx = -r; dx <= r; ++dx) {
            if (std::max({std::abs(dx), std::abs(dy), std::abs(dz)}) != r) continue;  // this shell only
            const auto it = cells_.find(key(c + Eigen::Vector3i(dx, dy, dz)));
            if (it == cells_.end()) continue;
            for (int k : it->second) {
              const float d = (pts_[static_cast<size_t>(k)] - p).squaredNorm();
              if (d < best_d || (d == best_d && k < best)) best_d = d, best = k;
            }
          }
      // Every point not searched yet is at least r cells away.
      const double reach = r * cell_;
      if (best >= 0 && best_d <= reach * reach) break;
    }
    return best;
  }

 private:
  Eigen::Vector3i cell_of(const Eigen::Vector3f& p) const {
    return Eigen::Vector3i(static_cast<int>(std::floor(p.x() / cell_)), static_cast<int>(std::floor(p.y() / cell_)),
                           static_cast<int>(std::floor(p.z() / cell_)));
  }
  static long long key(const Eigen::Vector3i& c) {
    return (static_cast<long long>(c.x() + (1 << 20)) << 42) | (static_cast<long long>(c.y() + (1 << 20)) << 21) |
           static_cast<long long>(c.z() + (1 << 20));
  }
  const std::vector<geometry::Vec3f>& pts_;
  double cell_;
  std::unordered_map<long long, std::vector<int>> cells_;
};

/// The carving field at a point (metres, negative inside): the (outlier_views + 1)-th largest
/// over the views of (signed pixel distance - tol) at depth / f, the point carried from frame 0
/// to every frame by the skinning of its nearest model vertex; -1 for a point farther than
/// max_weight_distance_m from every model vertex (kept). Without `exact`, only its sign: 1 as
/// soon as enough views see the point outside (the dense sign pass).
class CarveField {
 public:
  static constexpr int kMaxKeep = 16;

  CarveField(const body::SkinnedModel& model, const std::vector<Eigen::VectorXd>& poses, const capture::Capture& cap,
             const silhouette::SilhouetteSet& sils, const SkinnedCarveOptions& opt)
      : model_(model), opt_(opt), F_(sils.frames.size()), C_(sils.cameras.size()),
        keep_(std::clamp(opt.outlier_views + 1, 1, kMaxKeep)) {
    // Transforms: H_b at frame 0's pose and at every silhouette frame; the views' projectors.
    const body::Skeleton& skel = model.skeleton;
    H0_ = body::skinning_transforms(skel, body::forward_kinematics(skel, poses[0]));
    H_.resize(F_);
    for (size_t fi = 0; fi < F_; ++fi)
      H_[fi] = body::skinning_transforms(skel, body::forward_kinematics(skel, poses[static_cast<size_t>(sils.frames[fi])]));
    proj_.resize(F_ * C_);
    sil_.resize(F_ * C_);
    f_eff_.resize(F_ * C_);
    for (size_t fi = 0; fi < F_; ++fi)
      for (size_t ci = 0; ci < C_; ++ci) {
        const int c = sils.cameras[ci], t = sils.frames[fi];
        const capture::Camera& cam = cap.cameras[static_cast<size_t>(c)];
        proj_[fi * C_ + ci] = capture::Projector(cam, cap.camera_from_table(c, t));
        sil_[fi * C_ + ci] = sils.at(c, t).get();
        f_eff_[fi * C_ + ci] = std::sqrt(proj_[fi * C_ + ci].fx * proj_[fi * C_ + ci].fy);
      }
    posed0_ = body::skin_vertices(model.rest.vertices, model.weights, H0_);
    nearest_.emplace(posed0_, 0.02);
  }

  double value(const Eigen::Vector3f& X, bool exact) const {
    const int k = nearest_->find(X, opt_.max_weight_distance_m);
    if (k < 0) return -1.0;
    const auto& bones = model_.weights.bone[static_cast<size_t>(k)];
    const auto& ws = model_.weights.weight[static_cast<size_t>(k)];
    Eigen::Matrix4d M0 = Eigen::Matrix4d::Zero();
    for (int i = 0; i < body::kMaxInfluences; ++i)
      if (bones[i] >= 0) M0 += static_cast<double>(ws[i]) * H0_[static_cast<size_t>(bones[i])];
    const Eigen::Vector4d rest = M0.inverse() * Eigen::Vector4d(X.x(), X.y(), X.z(), 1.0);
    double top[kMaxKeep];
    std::fill(top, top + kMaxKeep, -1e30);
    int outside = 0;
    for (size_t fi = 0; fi < F_; ++fi) {
      Eigen::Vector4d p = Eigen::Vector4d::Zero();
      for (int i = 0; i < body::kMaxInfluences; ++i)
        if (bones[i] >= 0) p += static_cast<double>(ws[i]) * (H_[fi][static_cast<size_t>(bones[i])] * rest);
      const Eigen::Vector3d Xf = p.head<3>();
      for (size_t ci = 0; ci < C_; ++ci) {
        const size_t v = fi * C_ + ci;
        Eigen::Vector2d uv;
        if (!proj_[v].project(Xf, uv)) continue;
        const double px = sil_[v]->sample(uv.x(), uv.y()) - opt_.tol_px;
        if (!exact) {
          if (px > 0 && ++outside >= keep_) return 1.0;
          continue;
        }
        hull::add_top(top, keep_, px * proj_[v].depth(Xf) / f_eff_[v]);
      }
    }
    return exact ? top[keep_ - 1] : -1.0;
  }

 private:
  const body::SkinnedModel& model_;
  const SkinnedCarveOptions& opt_;
  size_t F_, C_;
  int keep_;
  std::vector<Eigen::Matrix4d> H0_;
  std::vector<std::vector<Eigen::Matrix4d>> H_;
  std::vector<capture::Projector> proj_;
  std::vector<const silhouette::Silhouette*> sil_;
  std::vector<double> f_eff_;
  std::vector<geometry::Vec3f> posed0_;
  std::optional<NearestVertex> nearest_;  // over posed0_
};

/// Depth of every inside grid point below the hull's surface, in voxels (chamfer distance to
/// the nearest outside point, 6-neighbour steps), clamped at max_depth + 1.
std::vector<std::uint8_t> depth_below_surface(const std::vector<std::uint8_t>& inside, const geometry::GridSpec& g,
                                              int max_depth) {
  const size_t nxy = static_cast<size_t>(g.nx) * static_cast<size_t>(g.ny), N = nxy * static_cast<size_t>(g.nz);
  std::vector<std::uint8_t> depth(N, 0);
  const std::uint8_t cap_depth = static_cast<std::uint8_t>(std::min(max_depth + 1, 255));
  for (size_t id = 0; id < N; ++id) depth[id] = inside[id] ? cap_depth : 0;
  const std::int64_t sx = 1, sy = g.nx, sz = static_cast<std::int64_t>(nxy);
  auto relax = [&](std::int64_t id, std::int64_t nb) {
    if (depth[static_cast<size_t>(nb)] + 1 < depth[static_cast<size_t>(id)]) depth[static_cast<size_t>(id)] = static_cast<std::uint8_t>(depth[static_cast<size_t>(nb)] + 1);
  };
  // Forward and backward raster passes (the grid's border points are outside: two voxels of margin).
  for (int k = 1; k < g.nz; ++k)
    for (int j = 1; j < g.ny; ++j)
      for (int i = 1; i < g.nx; ++i) {
        const std::int64_t id = g.index(i, j, k);
        if (!depth[static_cast<size_t>(id)]) continue;
        relax(id, id - sx), relax(id, id - sy), relax(id, id - sz);
      }
  for (int k = g.nz - 2; k >= 0; --k)
    for (int j = g.ny - 2; j >= 0; --j)
      for (int i = g.nx - 2; i >= 0; --i) {
        const std::int64_t id = g.index(i, j, k);
        if (!depth[static_cast<size_t>(id)]) continue;
        relax(id, id + sx), relax(id, id + sy), relax(id, id + sz);
      }
  return depth;
}

/// The grid cells with a sign change of `in`, and their corners (sorted, each once).
void sign_change_cells(const geometry::GridSpec& g, const std::vector<std::uint8_t>& in, std::vector<std::int64_t>& cells,
                       std::vector<std::int64_t>& corners) {
  for (int k = 0; k + 1 < g.nz; ++k)
    for (int j = 0; j + 1 < g.ny; ++j)
      for (int i = 0; i + 1 < g.nx; ++i) {
        const std::int64_t id = g.index(i, j, k);
        std::int64_t c[8];
        hull::corner_ids(g, id, c);
        int n_in = 0;
        for (std::int64_t q : c) n_in += in[static_cast<size_t>(q)];
        if (n_in > 0 && n_in < 8) cells.push_back(id);
      }
  corners.reserve(cells.size() * 2);
  for (std::int64_t id : cells) {
    std::int64_t c[8];
    hull::corner_ids(g, id, c);
    corners.insert(corners.end(), c, c + 8);
  }
  std::sort(corners.begin(), corners.end());
  corners.erase(std::unique(corners.begin(), corners.end()), corners.end());
}

}  // namespace

SkinnedCarveResult skinned_carve(const geometry::Mesh& hull, const body::SkinnedModel& model,
                                 const std::vector<Eigen::VectorXd>& poses, const capture::Capture& cap,
                                 const silhouette::SilhouetteSet& sils, const SkinnedCarveOptions& opt,
                                 const JobContext& ctx) {
  const auto t0 = Clock::now();
  if (poses.size() != cap.frames.size())
    throw std::invalid_argument("skinned_carve: one pose per capture frame expected");
  if (hull.triangles.empty()) input_error("skinned carve: empty hull");

  // The grid over the hull's box, two voxels of margin.
  geometry::Box3 box = geometry::bounding_box(hull.vertices);
  box.lo.array() -= static_cast<float>(2 * opt.voxel_m);
  box.hi.array() += static_cast<float>(2 * opt.voxel_m);
  const geometry::GridSpec g = hull::grid_over(box, opt.voxel_m);
  const std::vector<std::uint8_t> inside = inside_grid(hull, g);
  ctx.check_stop();
  const CarveField field(model, poses, cap, sils, opt);

  // Only points up to max_depth_m below the hull's surface are tested: the core of the torso
  // cannot stick out of a silhouette.
  const size_t nxy = static_cast<size_t>(g.nx) * static_cast<size_t>(g.ny), N = nxy * static_cast<size_t>(g.nz);
  const int max_depth = std::max(1, static_cast<int>(std::lround(opt.max_depth_m / opt.voxel_m)));
  const std::vector<std::uint8_t> depth = depth_below_surface(inside, g, max_depth);

  // Dense sign pass: a grid point is inside when inside the hull and not carved.
  std::vector<std::uint8_t> in(N, 0);
  std::vector<long long> carved_per_slice(static_cast<size_t>(g.nz), 0), inside_per_slice(static_cast<size_t>(g.nz), 0);
  tt::parallel_for(0, static_cast<size_t>(g.nz), [&](size_t k) {
    for (size_t q = 0; q < nxy; ++q) {
      const size_t id = q + nxy * k;
      if (!inside[id]) continue;
      ++inside_per_slice[k];
      if (depth[id] > max_depth) {
        in[id] = 1;
        continue;
      }
      const int i = static_cast<int>(q % static_cast<size_t>(g.nx)), j = static_cast<int>(q / static_cast<size_t>(g.nx));
      if (field.value(g.point(i, j, static_cast<int>(k)), false) > 0) {
        ++carved_per_slice[k];
        continue;
      }
      in[id] = 1;
    }
  });
  ctx.check_stop();
  SkinnedCarveResult out;
  for (size_t k = 0; k < carved_per_slice.size(); ++k) {
    out.carved_voxels += carved_per_slice[k];
    out.inside_voxels += inside_per_slice[k];
  }

  // Cells with a sign change, and exact values at their corners: max(hull sdf, carving field).
  std::vector<std::int64_t> cells, ids;
  sign_change_cells(g, in, cells, ids);
  const geometry::TriangleTree tree(hull);
  std::vector<float> vals(ids.size());
  tt::parallel_for(0, ids.size(), [&](size_t q) {
    const std::int64_t id = ids[q];
    const int i = static_cast<int>(id % g.nx), j = static_cast<int>((id / g.nx) % g.ny), k = static_cast<int>(id / static_cast<std::int64_t>(nxy));
    const Eigen::Vector3f X = g.point(i, j, k);
    const float d = tree.distance(X);
    const double hull_sdf = inside[static_cast<size_t>(id)] ? -d : d;
    double v = std::max(hull_sdf, inside[static_cast<size_t>(id)] ? field.value(X, true) : -1.0);
    // The sign must be the dense pass's (the iso-surface cells were chosen from it).
    const bool want_in = in[static_cast<size_t>(id)] != 0;
    if (want_in && v >= 0) v = -1e-6;
    if (!want_in && v < 0) v = 1e-6;
    vals[q] = static_cast<float>(v);
  });
  ctx.check_stop();
  geometry::Mesh mesh = geometry::extract_iso_surface(g, cells, [&](int i, int j, int k) {
    const std::int64_t id = g.index(i, j, k);
    return vals[static_cast<size_t>(std::lower_bound(ids.begin(), ids.end(), id) - ids.begin())];
  });
  if (mesh.triangles.empty()) input_error("skinned carve: nothing is left of the hull");
  out.mesh = geometry::largest_component(mesh);
  out.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return out;
}

}  // namespace tt::refine
