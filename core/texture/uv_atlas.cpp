#include "core/texture/uv_atlas.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <unordered_map>

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>

#include "core/util/error.hpp"
#include "core/util/parallel.hpp"

namespace tt::texture {

using geometry::Mesh;
using geometry::Tri;
using geometry::Vec2f;
using geometry::Vec3f;

namespace {

const std::array<Eigen::Vector3d, 6> kAxes = {Eigen::Vector3d(1, 0, 0),  Eigen::Vector3d(-1, 0, 0),
                                              Eigen::Vector3d(0, 1, 0),  Eigen::Vector3d(0, -1, 0),
                                              Eigen::Vector3d(0, 0, 1),  Eigen::Vector3d(0, 0, -1)};

/// Edge-adjacent triangles (only edges shared by exactly two triangles join them).
std::vector<std::array<int, 3>> face_neighbours(const Mesh& m) {
  const size_t nf = m.triangles.size();
  std::vector<std::pair<std::uint64_t, int>> edges;  // (edge key, face * 3 + corner)
  edges.reserve(nf * 3);
  for (size_t f = 0; f < nf; ++f)
    for (int e = 0; e < 3; ++e) {
      const auto a = static_cast<std::uint32_t>(m.triangles[f][e]);
      const auto b = static_cast<std::uint32_t>(m.triangles[f][(e + 1) % 3]);
      edges.emplace_back((static_cast<std::uint64_t>(std::min(a, b)) << 32) | std::max(a, b), static_cast<int>(f * 3 + e));
    }
  std::sort(edges.begin(), edges.end());
  std::vector<std::array<int, 3>> nb(nf, {-1, -1, -1});
  for (size_t i = 0; i < edges.size();) {
    size_t j = i;
    while (j < edges.size() && edges[j].first == edges[i].first) ++j;
    if (j - i == 2) {
      const int f = edges[i].second / 3, g = edges[i + 1].second / 3;
      nb[f][edges[i].second % 3] = g;
      nb[g][edges[i + 1].second % 3] = f;
    }
    i = j;
  }
  return nb;
}

double tri_area3(const Mesh& m, int f) {
  const auto& t = m.triangles[f];
  return 0.5 * (m.vertices[t[1]] - m.vertices[t[0]]).cross(m.vertices[t[2]] - m.vertices[t[0]]).cast<double>().norm();
}

double signed_area2(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  return 0.5 * ((b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x()));
}

/// Connected components of triangles with equal label; returns component per face.
int label_components(const std::vector<int>& label, const std::vector<std::array<int, 3>>& nb,
                     std::vector<int>& comp) {
  const int nf = static_cast<int>(label.size());
  comp.assign(nf, -1);
  int n = 0;
  std::vector<int> stack;
  for (int s = 0; s < nf; ++s) {
    if (comp[s] >= 0) continue;
    comp[s] = n;
    stack.assign(1, s);
    while (!stack.empty()) {
      const int f = stack.back();
      stack.pop_back();
      for (int g : nb[f])
        if (g >= 0 && comp[g] < 0 && label[g] == label[f]) {
          comp[g] = n;
          stack.push_back(g);
        }
    }
    ++n;
  }
  return n;
}

struct Chart {
  std::vector<int> faces;
  std::vector<int> verts;                 // mesh vertices of the chart
  std::vector<Eigen::Vector2d> uv;        // per chart vertex, metres
  int axis = 0;
  bool lscm = false;
  double w = 0, h = 0;                    // bounding rectangle after rotation
};

int count_flips(const Chart& c, const std::vector<std::array<int, 3>>& local) {
  int flips = 0;
  for (const auto& t : local)
    if (signed_area2(c.uv[t[0]], c.uv[t[1]], c.uv[t[2]]) <= 0) ++flips;
  return flips;
}

/// Least-squares conformal map (Lévy et al. 2002): per triangle the Cauchy-Riemann residuals
/// u_x - v_y and u_y + v_x, weighted by sqrt(area), two vertices pinned to `pin_uv`.
bool lscm(const Mesh& m, const Chart& c, const std::vector<std::array<int, 3>>& local, int p0, int p1,
          std::vector<Eigen::Vector2d>& uv) {
  const int nv = static_cast<int>(c.verts.size());
  std::vector<int> col(nv, -1);
  int nfree = 0;
  for (int i = 0; i < nv; ++i)
    if (i != p0 && i != p1) col[i] = nfree++;
  if (nfree == 0) return true;
  std::vector<Eigen::Triplet<double>> trips;
  trips.reserve(local.size() * 12);
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(2 * static_cast<Eigen::Index>(local.size()));
  for (size_t k = 0; k < local.size(); ++k) {
    const auto& t = local[k];
    const Eigen::Vector3d P0 = m.vertices[c.verts[t[0]]].cast<double>();
    const Eigen::Vector3d P1 = m.vertices[c.verts[t[1]]].cast<double>();
    const Eigen::Vector3d P2 = m.vertices[c.verts[t[2]]].cast<double>();
    const Eigen::Vector3d ex0 = P1 - P0;
    const double l = ex0.norm();
    const Eigen::Vector3d n = ex0.cross(P2 - P0);
    const double a2 = n.norm();  // twice the area
    if (l < 1e-12 || a2 < 1e-18) continue;
    const Eigen::Vector3d ex = ex0 / l, ey = (n / a2).cross(ex);
    const Eigen::Vector2d q[3] = {{0, 0}, {l, 0}, {(P2 - P0).dot(ex), (P2 - P0).dot(ey)}};
    const double sw = std::sqrt(0.5 * a2);
    const auto r1 = static_cast<int>(2 * k), r2 = r1 + 1;
    for (int j = 0; j < 3; ++j) {
      const Eigen::Vector2d e = q[(j + 2) % 3] - q[(j + 1) % 3];
      const double gx = -e.y() / a2 * sw, gy = e.x() / a2 * sw;  // ∇φ_j = perp(e_j) / 2A
      const int v = t[j];
      if (col[v] >= 0) {
        trips.emplace_back(r1, 2 * col[v], gx);
        trips.emplace_back(r1, 2 * col[v] + 1, -gy);
        trips.emplace_back(r2, 2 * col[v], gy);
        trips.emplace_back(r2, 2 * col[v] + 1, gx);
      } else {
        const Eigen::Vector2d& pu = uv[v];
        rhs[r1] -= gx * pu.x() - gy * pu.y();
        rhs[r2] -= gy * pu.x() + gx * pu.y();
      }
    }
  }
  Eigen::SparseMatrix<double> A(rhs.size(), 2 * nfree);
  A.setFromTriplets(trips.begin(), trips.end());
  const Eigen::SparseMatrix<double> AtA = A.transpose() * A;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(AtA);
  if (solver.info() != Eigen::Success) return false;
  const Eigen::VectorXd x = solver.solve(A.transpose() * rhs);
  if (solver.info() != Eigen::Success || !x.allFinite()) return false;
  for (int i = 0; i < nv; ++i)
    if (col[i] >= 0) uv[i] = Eigen::Vector2d(x[2 * col[i]], x[2 * col[i] + 1]);
  return true;
}

/// Unfolds one chart: planar projection along its axis, then LSCM pinned at the two planar
/// extremes; keeps whichever folds less. Scales to the chart's 3D area and rotates to the
/// minimal-area bounding rectangle (lying flat: w >= h), origin at the rectangle's corner.
void unfold_chart(const Mesh& m, Chart& c, bool conformal) {
  std::unordered_map<int, int> loc;
  loc.reserve(c.faces.size() * 2);
  std::vector<std::array<int, 3>> local(c.faces.size());
  for (size_t k = 0; k < c.faces.size(); ++k)
    for (int j = 0; j < 3; ++j) {
      const int v = m.triangles[c.faces[k]][j];
      auto [it, fresh] = loc.emplace(v, static_cast<int>(c.verts.size()));
      if (fresh) c.verts.push_back(v);
      local[k][j] = it->second;
    }
  const Eigen::Vector3d n = kAxes[c.axis];
  const Eigen::Vector3d e1 = (std::abs(n.x()) > 0.5 ? Eigen::Vector3d(0, 1, 0) : Eigen::Vector3d(1, 0, 0)).cross(n).normalized();
  const Eigen::Vector3d e2 = n.cross(e1);
  const int nv = static_cast<int>(c.verts.size());
  c.uv.resize(nv);
  for (int i = 0; i < nv; ++i) {
    const Eigen::Vector3d p = m.vertices[c.verts[i]].cast<double>();
    c.uv[i] = Eigen::Vector2d(p.dot(e1), p.dot(e2));
  }
  int flips = count_flips(c, local);
  if (conformal && nv > 3) {
    // Pins: extremes along the principal direction of the planar layout.
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (const auto& q : c.uv) mean += q;
    mean /= nv;
    Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
    for (const auto& q : c.uv) cov += (q - mean) * (q - mean).transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(cov);
    const Eigen::Vector2d dir = es.eigenvectors().col(1);
    int p0 = 0, p1 = 0;
    for (int i = 0; i < nv; ++i) {
      if (c.uv[i].dot(dir) < c.uv[p0].dot(dir)) p0 = i;
      if (c.uv[i].dot(dir) > c.uv[p1].dot(dir)) p1 = i;
    }
    std::vector<Eigen::Vector2d> uv = c.uv;
    if (p0 != p1 && lscm(m, c, local, p0, p1, uv)) {
      Chart trial;
      trial.uv = uv;
      const int lf = count_flips(trial, local);
      if (lf <= flips) {
        c.uv = std::move(uv);
        c.lscm = true;
        flips = lf;
      }
    }
  }
  // Area normalisation: UV area equals 3D area (common texel density for all charts).
  double a3 = 0, a2 = 0;
  for (size_t k = 0; k < local.size(); ++k) {
    a3 += tri_area3(m, c.faces[k]);
    a2 += std::abs(signed_area2(c.uv[local[k][0]], c.uv[local[k][1]], c.uv[local[k][2]]));
  }
  const double s = (a2 > 0 && a3 > 0) ? std::sqrt(a3 / a2) : 1.0;
  for (auto& q : c.uv) q *= s;
  // Minimal-area bounding rectangle: try the direction of every edge of the convex hull.
  std::vector<int> idx(nv);
  std::iota(idx.begin(), idx.end(), 0);
  std::sort(idx.begin(), idx.end(), [&](int a, int b) {
    return c.uv[a].x() < c.uv[b].x() || (c.uv[a].x() == c.uv[b].x() && c.uv[a].y() < c.uv[b].y());
  });
  std::vector<Eigen::Vector2d> hull;  // Andrew's monotone chain
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  for (int pass = 0; pass < 2; ++pass) {
    const size_t start = hull.size();
    for (int ii = 0; ii < nv; ++ii) {
      const auto& p = c.uv[idx[pass == 0 ? ii : nv - 1 - ii]];
      while (hull.size() >= start + 2 && cross(hull[hull.size() - 2], hull.back(), p) <= 0) hull.pop_back();
      hull.push_back(p);
    }
    hull.pop_back();
  }
  double best = 1e300, best_angle = 0;
  for (size_t i = 0; i < hull.size(); ++i) {
    const Eigen::Vector2d d = hull[(i + 1) % hull.size()] - hull[i];
    if (d.norm() < 1e-15) continue;
    const double ang = std::atan2(d.y(), d.x());
    const double cs = std::cos(-ang), sn = std::sin(-ang);
    double lo0 = 1e300, hi0 = -1e300, lo1 = 1e300, hi1 = -1e300;
    for (const auto& p : hull) {
      const double x = cs * p.x() - sn * p.y(), y = sn * p.x() + cs * p.y();
      lo0 = std::min(lo0, x), hi0 = std::max(hi0, x), lo1 = std::min(lo1, y), hi1 = std::max(hi1, y);
    }
    const double area = (hi0 - lo0) * (hi1 - lo1);
    if (area < best) best = area, best_angle = ang;
  }
  const double cs = std::cos(-best_angle), sn = std::sin(-best_angle);
  Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
  for (auto& q : c.uv) {
    q = Eigen::Vector2d(cs * q.x() - sn * q.y(), sn * q.x() + cs * q.y());
    lo = lo.cwiseMin(q), hi = hi.cwiseMax(q);
  }
  const bool turn = (hi.y() - lo.y()) > (hi.x() - lo.x());
  for (auto& q : c.uv) {
    q -= lo;
    if (turn) q = Eigen::Vector2d(q.y(), (hi.x() - lo.x()) - q.x());  // a quarter turn: keeps orientation
  }
  c.w = turn ? hi.y() - lo.y() : hi.x() - lo.x();
  c.h = turn ? hi.x() - lo.x() : hi.y() - lo.y();
}

/// Shelf packing of rectangles (tallest first) into a strip of the given width; returns the
/// height used and the corner of each rectangle.
int shelf_pack(const std::vector<std::array<int, 2>>& size, const std::vector<int>& order, int width,
               std::vector<std::array<int, 2>>& corner) {
  corner.assign(size.size(), {0, 0});
  int x = 0, y = 0, shelf = 0;
  for (int i : order) {
    if (size[i][0] > width) return 1 << 30;
    if (x + size[i][0] > width) {
      y += shelf;
      x = 0;
      shelf = 0;
    }
    corner[i] = {x, y};
    x += size[i][0];
    shelf = std::max(shelf, size[i][1]);
  }
  return y + shelf;
}

}  // namespace

UvAtlas build_uv_atlas(const Mesh& mesh, const AtlasOptions& opt) {
  if (mesh.triangles.empty()) input_error("uv atlas: the mesh has no triangles");
  if (opt.texture_size < 16 || opt.texture_size > 16384)
    input_error("uv atlas: texture_size must be in [16, 16384], got " + std::to_string(opt.texture_size));
  if (opt.gutter_px < 1) input_error("uv atlas: gutter_px must be at least 1");
  const int nf = static_cast<int>(mesh.triangles.size());
  for (const auto& t : mesh.triangles)
    for (int v : t)
      if (v < 0 || v >= static_cast<int>(mesh.vertices.size())) input_error("uv atlas: triangle index out of range");
  const auto nb = face_neighbours(mesh);

  // Face normals, smoothed over edge neighbours (marching-tetrahedra meshes are noisy).
  std::vector<Eigen::Vector3d> fn(nf);
  for (int f = 0; f < nf; ++f) {
    const auto& t = mesh.triangles[f];
    fn[f] = (mesh.vertices[t[1]] - mesh.vertices[t[0]]).cross(mesh.vertices[t[2]] - mesh.vertices[t[0]]).cast<double>();
  }
  std::vector<Eigen::Vector3d> sn = fn, next(nf);
  for (int it = 0; it < opt.normal_smoothing; ++it) {
    for (int f = 0; f < nf; ++f) {
      next[f] = sn[f];
      for (int g : nb[f])
        if (g >= 0) next[f] += sn[g];
    }
    sn.swap(next);
  }
  for (auto& n : sn) n = n.norm() > 0 ? Eigen::Vector3d(n.normalized()) : Eigen::Vector3d::UnitZ();

  // Labels: the axis closest to the smoothed normal, then majority smoothing.
  std::vector<int> label(nf);
  for (int f = 0; f < nf; ++f) {
    int best = 0;
    for (int a = 1; a < 6; ++a)
      if (sn[f].dot(kAxes[a]) > sn[f].dot(kAxes[best])) best = a;
    label[f] = best;
  }
  for (int it = 0; it < 2; ++it) {
    std::vector<int> nl = label;
    for (int f = 0; f < nf; ++f) {
      int cnt[6] = {0, 0, 0, 0, 0, 0};
      for (int g : nb[f])
        if (g >= 0) ++cnt[label[g]];
      for (int a = 0; a < 6; ++a)
        if (a != label[f] && cnt[a] >= 2 && sn[f].dot(kAxes[a]) > 0.3) nl[f] = a;
    }
    label.swap(nl);
  }

  // Charts = connected components of equal label; merge small fragments into the neighbour
  // they share most edges with, when it can still be unfolded (normals face its axis).
  std::vector<int> comp;
  int nc = label_components(label, nb, comp);
  for (int round = 0; round < 6; ++round) {
    std::vector<std::vector<int>> faces(nc);
    for (int f = 0; f < nf; ++f) faces[comp[f]].push_back(f);
    bool changed = false;
    for (int c = 0; c < nc; ++c) {
      if (static_cast<int>(faces[c].size()) >= opt.min_chart_triangles) continue;
      std::unordered_map<int, int> shared;  // neighbour component -> shared edges
      for (int f : faces[c])
        for (int g : nb[f])
          if (g >= 0 && comp[g] != c) ++shared[comp[g]];
      int target = -1, most = 0;
      for (const auto& [d, k] : shared) {
        const int ax = label[faces[d].front()];
        bool ok = true;
        for (int f : faces[c]) ok = ok && sn[f].dot(kAxes[ax]) > 0.05;
        if (ok && (k > most || (k == most && d < target))) target = d, most = k;
      }
      if (target < 0) continue;
      const int ax = label[faces[target].front()];
      for (int f : faces[c]) label[f] = ax, comp[f] = target;
      faces[target].insert(faces[target].end(), faces[c].begin(), faces[c].end());
      faces[c].clear();
      changed = true;
    }
    nc = label_components(label, nb, comp);
    if (!changed) break;
  }

  std::vector<Chart> charts(nc);
  for (int f = 0; f < nf; ++f) charts[comp[f]].faces.push_back(f);
  for (auto& c : charts) c.axis = label[c.faces.front()];
  parallel_for(0, charts.size(), [&](size_t i) { unfold_chart(mesh, charts[i], opt.conformal); });

  // Packing: the largest common scale (texels per metre) at which every chart's rectangle plus
  // gutters fits in the square (binary search over shelf packings, tallest first).
  const int S = opt.texture_size, g = opt.gutter_px;
  std::vector<int> order(nc);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    return charts[a].h > charts[b].h || (charts[a].h == charts[b].h && a < b);
  });
  double total = 0;
  for (const auto& c : charts) total += c.w * c.h;
  auto sizes_at = [&](double s) {
    std::vector<std::array<int, 2>> sz(nc);
    for (int c = 0; c < nc; ++c)
      sz[c] = {static_cast<int>(std::ceil(charts[c].w * s)) + 2 * g + 1, static_cast<int>(std::ceil(charts[c].h * s)) + 2 * g + 1};
    return sz;
  };
  double lo = 0, hi = S / std::sqrt(std::max(total, 1e-12));
  std::vector<std::array<int, 2>> corner;
  for (int it = 0; it < 40; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (shelf_pack(sizes_at(mid), order, S, corner) <= S) lo = mid;
    else hi = mid;
  }
  if (lo <= 0) input_error("uv atlas: " + std::to_string(nc) + " charts do not fit a " + std::to_string(S) +
                           "^2 atlas with gutter " + std::to_string(g) + " (raise texture_size)");
  const auto sz = sizes_at(lo);
  shelf_pack(sz, order, S, corner);

  UvAtlas at;
  at.texture_size = S;
  at.chart_count = nc;
  at.texels_per_metre = lo;
  at.triangles.resize(nf);
  at.chart_of_triangle = comp;
  at.chart_rect.resize(nc);
  for (int c = 0; c < nc; ++c) {
    Chart& ch = charts[c];
    at.chart_rect[c] = {corner[c][0], corner[c][1], sz[c][0], sz[c][1]};
    if (ch.lscm) ++at.lscm_charts;
    const int base = static_cast<int>(at.uvs.size());
    const double ox = corner[c][0] + g + 0.5, oy = corner[c][1] + g + 0.5;
    for (size_t i = 0; i < ch.verts.size(); ++i) {
      at.source_vertex.push_back(ch.verts[i]);
      at.uvs.emplace_back(static_cast<float>((ox + ch.uv[i].x() * lo) / S), static_cast<float>((oy + ch.uv[i].y() * lo) / S));
    }
    std::unordered_map<int, int> loc;
    for (size_t i = 0; i < ch.verts.size(); ++i) loc.emplace(ch.verts[i], base + static_cast<int>(i));
    for (int f : ch.faces)
      for (int j = 0; j < 3; ++j) at.triangles[f][j] = loc.at(mesh.triangles[f][j]);
  }
  double uv_area = 0;
  for (const auto& t : at.triangles)
    uv_area += std::abs(signed_area2(at.uvs[t[0]].cast<double>(), at.uvs[t[1]].cast<double>(), at.uvs[t[2]].cast<double>()));
  at.fill_ratio = uv_area;
  return at;
}

Mesh atlas_mesh(const Mesh& mesh, const UvAtlas& atlas) {
  Mesh out;
  const size_t n = atlas.source_vertex.size();
  out.vertices.resize(n);
  if (!mesh.normals.empty()) out.normals.resize(n);
  if (!mesh.colors.empty()) out.colors.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const int s = atlas.source_vertex[i];
    out.vertices[i] = mesh.vertices[s];
    if (!mesh.normals.empty()) out.normals[i] = mesh.normals[s];
    if (!mesh.colors.empty()) out.colors[i] = mesh.colors[s];
  }
  out.uvs = atlas.uvs;
  out.triangles = atlas.triangles;
  return out;
}

AtlasDistortion measure_distortion(const Mesh& mesh, const UvAtlas& atlas) {
  AtlasDistortion d;
  std::vector<std::pair<double, double>> stretch_area;
  double total = 0, acc = 0;
  for (size_t f = 0; f < atlas.triangles.size(); ++f) {
    const auto& t = mesh.triangles[f];
    const auto& ta = atlas.triangles[f];
    const Eigen::Vector3d P0 = mesh.vertices[t[0]].cast<double>(), P1 = mesh.vertices[t[1]].cast<double>(),
                          P2 = mesh.vertices[t[2]].cast<double>();
    const Eigen::Vector2d u0 = atlas.uvs[ta[0]].cast<double>(), u1 = atlas.uvs[ta[1]].cast<double>(),
                          u2 = atlas.uvs[ta[2]].cast<double>();
    if (signed_area2(u0, u1, u2) <= 0) ++d.flipped_triangles;
    const Eigen::Vector3d ex0 = P1 - P0, n = ex0.cross(P2 - P0);
    const double a = 0.5 * n.norm();
    if (a < 1e-14 || ex0.norm() < 1e-12) continue;
    const Eigen::Vector3d ex = ex0.normalized(), ey = n.normalized().cross(ex);
    Eigen::Matrix2d Q, U;  // local 3D edge vectors and UV edge vectors
    Q << ex0.dot(ex), (P2 - P0).dot(ex), ex0.dot(ey), (P2 - P0).dot(ey);
    U << (u1 - u0).x(), (u2 - u0).x(), (u1 - u0).y(), (u2 - u0).y();
    const Eigen::Matrix2d J = U * Q.inverse();
    Eigen::JacobiSVD<Eigen::Matrix2d> svd(J);
    const auto sv = svd.singularValues();
    const double st = sv[1] > 1e-15 ? sv[0] / sv[1] : 1e6;
    stretch_area.emplace_back(st, a);
    total += a;
    acc += st * a;
  }
  if (total > 0) {
    d.mean_stretch = acc / total;
    std::sort(stretch_area.begin(), stretch_area.end());
    double run = 0;
    for (const auto& [s, a] : stretch_area) {
      run += a;
      if (run >= 0.95 * total) {
        d.p95_stretch = s;
        break;
      }
    }
  }
  return d;
}

}  // namespace tt::texture
