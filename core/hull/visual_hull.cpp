#include "core/hull/visual_hull.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <unordered_map>
#include <unordered_set>

#include <Eigen/Dense>

#include "core/util/error.hpp"
#include "core/util/parallel.hpp"

namespace tt::hull {

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

struct Cell {
  int i, j, k;
};

int auto_top_level(const geometry::GridSpec& spec) {
  const int n = std::max({spec.nx, spec.ny, spec.nz}) - 1;
  int L = 0;
  while (L < 7 && (n >> (L + 1)) >= 6) ++L;  // about 6+ top cells along the longest axis
  return L;
}

Eigen::Vector3d point_d(const geometry::GridSpec& s, double i, double j, double k) {
  return s.origin.cast<double>() + static_cast<double>(s.voxel) * Eigen::Vector3d(i, j, k);
}

// Exact field values at grid points, evaluated in parallel (results independent of threads).
std::vector<float> evaluate_points(const HullField& field, const geometry::GridSpec& spec,
                                   const std::vector<std::int64_t>& ids, const JobContext& ctx) {
  std::vector<float> out(ids.size());
  const size_t chunk = 1024, n = (ids.size() + chunk - 1) / chunk;
  const std::int64_t nxy = static_cast<std::int64_t>(spec.nx) * spec.ny;
  parallel_for(0, n, [&](size_t c) {
    ctx.check_stop();
    const size_t begin = c * chunk, end = std::min(ids.size(), (c + 1) * chunk);
    std::vector<Eigen::Vector3d> pts(end - begin);
    for (size_t q = begin; q < end; ++q) {
      const std::int64_t id = ids[q];
      const double k = static_cast<double>(id / nxy), j = static_cast<double>((id % nxy) / spec.nx),
                   i = static_cast<double>(id % spec.nx);
      pts[q - begin] = point_d(spec, i, j, k);
    }
    field.values(pts.data(), pts.size(), out.data() + begin);
  });
  return out;
}

geometry::Box3 cells_box(const geometry::GridSpec& spec, const CellClassification& cls) {
  geometry::Box3 b;
  const std::int64_t nxy = static_cast<std::int64_t>(spec.nx) * spec.ny;
  for (const std::int64_t id : cls.surface_cells) {
    const int k = static_cast<int>(id / nxy), j = static_cast<int>((id % nxy) / spec.nx), i = static_cast<int>(id % spec.nx);
    b.extend(spec.point(i, j, k));
    b.extend(spec.point(i + 1, j + 1, k + 1));
  }
  for (const auto& blk : cls.inside_blocks) {
    const int s = 1 << blk[3];
    b.extend(spec.point(blk[0], blk[1], blk[2]));
    b.extend(spec.point(std::min(blk[0] + s, spec.nx - 1), std::min(blk[1] + s, spec.ny - 1), std::min(blk[2] + s, spec.nz - 1)));
  }
  return b;
}

}  // namespace

geometry::GridSpec grid_over(const geometry::Box3& region, double voxel) {
  geometry::GridSpec spec;
  spec.origin = region.lo;
  spec.voxel = static_cast<float>(voxel);
  const Eigen::Vector3f size = region.size();
  auto count = [&](float s) {
    const double n = std::ceil(static_cast<double>(s) / voxel) + 1.0;
    if (n > 100000) input_error("hull: the region is " + std::to_string(s) + " m long, " + std::to_string(static_cast<long long>(n)) +
                                " voxels of " + std::to_string(voxel) + " m: too many (give a box or a larger voxel)");
    return std::max(2, static_cast<int>(n));
  };
  spec.nx = count(size.x());
  spec.ny = count(size.y());
  spec.nz = count(size.z());
  return spec;
}

void corner_ids(const geometry::GridSpec& spec, std::int64_t cell, std::int64_t out[8]) {
  const std::int64_t nx = spec.nx, nxy = nx * spec.ny;
  for (int c = 0; c < 8; ++c) out[c] = cell + (c & 1) + ((c >> 1) & 1) * nx + ((c >> 2) & 1) * nxy;
}

nlohmann::json Stats::to_json() const {
  return {{"box", {box.lo.x(), box.lo.y(), box.lo.z(), box.hi.x(), box.hi.y(), box.hi.z()}},
          {"grid", {nx, ny, nz}},
          {"top_level", top_level},
          {"cells_classified", cells_classified},
          {"cells_inside", cells_inside},
          {"surface_cells", surface_cells},
          {"closure_cells", closure_cells},
          {"points_evaluated", points_evaluated},
          {"components", components},
          {"dropped_components", dropped_components},
          {"dropped_triangles", dropped_triangles},
          {"seconds", {{"box", seconds_box}, {"classify", seconds_classify}, {"points", seconds_points},
                       {"mesh", seconds_mesh}, {"total", seconds}}}};
}

CellClassification classify_cells(const HullField& field, const geometry::GridSpec& spec, int top_level,
                                  double margin, const JobContext& ctx) {
  CellClassification out;
  const int ncx = spec.nx - 1, ncy = spec.ny - 1, ncz = spec.nz - 1;
  if (ncx <= 0 || ncy <= 0 || ncz <= 0) return out;
  const int S = 1 << top_level;
  std::vector<Cell> cur;
  for (int k = 0; k < ncz; k += S)
    for (int j = 0; j < ncy; j += S)
      for (int i = 0; i < ncx; i += S) cur.push_back({i, j, k});
  for (int level = top_level; level >= 0; --level) {
    const int size = 1 << level, half = size / 2;
    const double r = spec.voxel * size * std::sqrt(3.0) / 2.0;
    const size_t chunk = 256, nch = (cur.size() + chunk - 1) / chunk;
    std::vector<std::vector<Cell>> next(nch);
    std::vector<std::vector<std::int64_t>> leaves(nch);
    std::vector<std::vector<std::array<int, 4>>> inside(nch);
    parallel_for(0, nch, [&](size_t c) {
      ctx.check_stop();
      const size_t begin = c * chunk, end = std::min(cur.size(), (c + 1) * chunk);
      std::vector<Eigen::Vector3d> centres(end - begin);
      std::vector<BallClass> classes(end - begin);
      for (size_t q = begin; q < end; ++q)
        centres[q - begin] = point_d(spec, cur[q].i + 0.5 * size, cur[q].j + 0.5 * size, cur[q].k + 0.5 * size);
      field.classify(centres.data(), centres.size(), r, margin, classes.data());
      for (size_t q = begin; q < end; ++q) {
        const Cell& cell = cur[q];
        const BallClass cls = classes[q - begin];
        if (cls == BallClass::kOutside) continue;
        if (cls == BallClass::kInside) {
          inside[c].push_back({cell.i, cell.j, cell.k, level});
        } else if (level == 0) {
          leaves[c].push_back(spec.index(cell.i, cell.j, cell.k));
        } else {
          for (int d = 0; d < 8; ++d) {
            const Cell ch{cell.i + (d & 1) * half, cell.j + ((d >> 1) & 1) * half, cell.k + ((d >> 2) & 1) * half};
            if (ch.i < ncx && ch.j < ncy && ch.k < ncz) next[c].push_back(ch);
          }
        }
      }
    });
    out.classified += static_cast<long long>(cur.size());
    cur.clear();
    for (size_t c = 0; c < nch; ++c) {
      cur.insert(cur.end(), next[c].begin(), next[c].end());
      out.surface_cells.insert(out.surface_cells.end(), leaves[c].begin(), leaves[c].end());
      out.inside_blocks.insert(out.inside_blocks.end(), inside[c].begin(), inside[c].end());
    }
  }
  std::sort(out.surface_cells.begin(), out.surface_cells.end());
  return out;
}

geometry::Box3 working_volume(const Piece& piece, const JobContext& ctx, double margin_m) {
  const std::string name = piece.name.empty() ? "hull" : piece.name;
  if (piece.views.empty()) input_error(name + ": no views to find a working volume from");
  // The point closest to every optical axis (least squares) and the cameras' distance from it.
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> centres;
  for (const View& v : piece.views) {
    const Eigen::Matrix3d R = v.camera_from_piece.topLeftCorner<3, 3>();
    const Eigen::Vector3d t = v.camera_from_piece.topRightCorner<3, 1>();
    const Eigen::Matrix3d Rinv = R.inverse();
    const Eigen::Vector3d c = -Rinv * t;
    const Eigen::Vector3d d = (Rinv * Eigen::Vector3d::UnitZ()).normalized();
    const Eigen::Matrix3d Q = Eigen::Matrix3d::Identity() - d * d.transpose();
    A += Q;
    b += Q * c;
    centres.push_back(c);
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(A);
  if (es.eigenvalues()(0) < 1e-3 * static_cast<double>(piece.views.size()))
    input_error(name + ": the cameras' optical axes are (nearly) parallel, so their silhouette cones do not bound a "
                       "volume; give a box (--box x0,y0,z0,x1,y1,z1)");
  const Eigen::Vector3d p0 = A.ldlt().solve(b);
  double radius = 0.05;
  for (const auto& c : centres) radius = std::max(radius, (c - p0).norm());
  geometry::Box3 box;
  box.lo = (p0 - Eigen::Vector3d::Constant(radius)).cast<float>();
  box.hi = (p0 + Eigen::Vector3d::Constant(radius)).cast<float>();
  // Carve twice: over the cube, then over what survived, each time at 1/48 of the longest side.
  for (int pass = 0; pass < 2; ++pass) {
    Piece p = piece;
    p.table0_from_piece = Eigen::Matrix4d::Identity();
    p.box = box;
    const double voxel = static_cast<double>(box.size().maxCoeff()) / 48.0;
    const HullField field({p}, 4 * voxel);
    const geometry::GridSpec spec = grid_over(box, voxel);
    const CellClassification cls = classify_cells(field, spec, auto_top_level(spec), 1.5, ctx);
    const geometry::Box3 found = cells_box(spec, cls);
    if (!found.valid())
      input_error(name + ": the silhouette cones of its " + std::to_string(piece.views.size()) +
                  " views do not intersect (empty visual hull): check the calibration and the masks");
    box.lo = found.lo.array() - static_cast<float>(voxel);
    box.hi = found.hi.array() + static_cast<float>(voxel);
  }
  box.lo.array() -= static_cast<float>(margin_m);
  box.hi.array() += static_cast<float>(margin_m);
  return box;
}

Piece capture_piece(const capture::Capture& cap, const silhouette::SilhouetteSet& sils) {
  Piece p;
  p.name = "hull";
  for (int c : sils.cameras)
    for (int t : sils.frames)
      p.views.push_back(View{sils.at(c, t), cap.cameras.at(static_cast<size_t>(c)), cap.camera_from_table(c, t)});
  return p;
}

geometry::Mesh extract(const std::vector<Piece>& pieces_in, const Options& opt, const JobContext& ctx, Stats* stats_out) {
  const auto t0 = Clock::now();
  Stats st;
  if (pieces_in.empty()) input_error("hull: no pieces to mesh");
  if (!(opt.voxel_m > 0)) input_error("hull: voxel size must be positive");
  std::vector<Piece> pieces = pieces_in;
  ctx.report(0.0, "hull", "working volume");
  for (Piece& p : pieces)
    if (!p.box.valid()) p.box = working_volume(p, ctx, opt.auto_box_margin_m);
  st.seconds_box = since(t0);

  const double voxel = opt.voxel_m;
  const HullField field(std::move(pieces), 8.0 * voxel, opt.box);
  geometry::Box3 region = field.output_box();
  if (opt.box.valid()) {
    region.lo = region.lo.cwiseMax(opt.box.lo);
    region.hi = region.hi.cwiseMin(opt.box.hi);
  }
  if (!region.valid()) input_error("hull: the pieces' boxes and the given box do not overlap");
  region.lo.array() -= static_cast<float>(2 * voxel);
  region.hi.array() += static_cast<float>(2 * voxel);
  const geometry::GridSpec spec = grid_over(region, voxel);
  st.box = region;
  st.nx = spec.nx;
  st.ny = spec.ny;
  st.nz = spec.nz;
  st.top_level = opt.top_level > 0 ? std::min(opt.top_level, 10) : auto_top_level(spec);

  // 1. Coarse-to-fine bounds (cost ~ surface area).
  auto t1 = Clock::now();
  ctx.report(0.1, "hull", "classifying cells");
  const CellClassification cls = classify_cells(field, spec, st.top_level, opt.margin, ctx);
  st.cells_classified = cls.classified;
  for (const auto& blk : cls.inside_blocks) {
    const long long s = 1LL << blk[3];
    st.cells_inside += std::min<long long>(s, spec.nx - 1 - blk[0]) * std::min<long long>(s, spec.ny - 1 - blk[1]) *
                       std::min<long long>(s, spec.nz - 1 - blk[2]);
  }
  st.seconds_classify = since(t1);

  // 2. Exact values at the corners of the surface cells, then closure: every face the surface
  //    crosses must have its neighbour listed too (watertight whatever the bounds did).
  t1 = Clock::now();
  ctx.report(0.5, "hull", std::to_string(cls.surface_cells.size()) + " surface cells");
  std::vector<std::int64_t> cells = cls.surface_cells;
  std::unordered_set<std::int64_t> listed(cells.begin(), cells.end());
  std::unordered_map<std::int64_t, float> values;
  values.reserve(cells.size() * 2);
  static constexpr int kFaces[6][4] = {{0, 2, 4, 6}, {1, 3, 5, 7}, {0, 1, 4, 5}, {2, 3, 6, 7}, {0, 1, 2, 3}, {4, 5, 6, 7}};
  const std::int64_t nx = spec.nx, nxy = nx * spec.ny;
  const std::int64_t step[6] = {-1, 1, -nx, nx, -nxy, nxy};
  std::vector<std::int64_t> frontier = cells;
  while (!frontier.empty()) {
    std::vector<std::int64_t> ids;
    ids.reserve(frontier.size() * 8);
    for (const std::int64_t c : frontier) {
      std::int64_t cid[8];
      corner_ids(spec, c, cid);
      for (const std::int64_t id : cid)
        if (!values.count(id)) ids.push_back(id);
    }
    std::sort(ids.begin(), ids.end());
    ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
    const std::vector<float> v = evaluate_points(field, spec, ids, ctx);
    for (size_t q = 0; q < ids.size(); ++q) values.emplace(ids[q], v[q]);
    st.points_evaluated += static_cast<long long>(ids.size());
    std::vector<std::int64_t> added;
    for (const std::int64_t c : frontier) {
      std::int64_t cid[8];
      corner_ids(spec, c, cid);
      bool in[8];
      for (int q = 0; q < 8; ++q) in[q] = values.at(cid[q]) < 0.f;
      const int i = static_cast<int>(c % nx), j = static_cast<int>((c % nxy) / nx), k = static_cast<int>(c / nxy);
      const int coord[3] = {i, j, k}, limit[3] = {spec.nx - 1, spec.ny - 1, spec.nz - 1};
      for (int f = 0; f < 6; ++f) {
        const int n_in = in[kFaces[f][0]] + in[kFaces[f][1]] + in[kFaces[f][2]] + in[kFaces[f][3]];
        if (n_in == 0 || n_in == 4) continue;
        const int axis = f / 2, to = coord[axis] + ((f & 1) ? 1 : -1);
        if (to < 0 || to >= limit[axis]) continue;
        const std::int64_t nb = c + step[f];
        if (listed.insert(nb).second) added.push_back(nb);
      }
    }
    std::sort(added.begin(), added.end());
    st.closure_cells += static_cast<long long>(added.size());
    cells.insert(cells.end(), added.begin(), added.end());
    frontier = std::move(added);
  }
  std::sort(cells.begin(), cells.end());
  st.surface_cells = static_cast<long long>(cells.size());
  st.seconds_points = since(t1);

  // 3. Marching tetrahedra over the listed cells only.
  t1 = Clock::now();
  ctx.report(0.8, "hull", "meshing");
  ctx.check_stop();
  geometry::Mesh mesh = geometry::extract_iso_surface(spec, cells, [&](int i, int j, int k) { return values.at(spec.index(i, j, k)); });
  std::vector<int> comp;
  st.components = mesh.triangles.empty() ? 0 : geometry::connected_components(mesh, comp);
  if (st.components == 0)
    input_error("hull: the visual hull is empty (no point is inside every silhouette): check the calibration, masks and box");
  if (opt.keep_largest && st.components > 1) {
    std::vector<long long> tris(static_cast<size_t>(st.components), 0);
    for (const auto& t : mesh.triangles) ++tris[static_cast<size_t>(comp[static_cast<size_t>(t[0])])];
    const int best = static_cast<int>(std::max_element(tris.begin(), tris.end()) - tris.begin());
    st.dropped_components = st.components - 1;
    st.dropped_triangles = static_cast<long long>(mesh.triangles.size()) - tris[static_cast<size_t>(best)];
    mesh = geometry::keep_components(mesh, comp, {best});
  }
  st.seconds_mesh = since(t1);
  st.seconds = since(t0);
  ctx.report(1.0, "hull", std::to_string(mesh.vertices.size()) + " vertices");
  if (stats_out) *stats_out = st;
  return mesh;
}

}  // namespace tt::hull
