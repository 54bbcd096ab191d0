#include "core/body/bone_heat.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <Eigen/SparseCholesky>

#include "core/geometry/closest_point.hpp"
#include "core/body/rig_tools.hpp"
#include "core/util/error.hpp"
#include "core/util/parallel.hpp"

namespace tt::body {

namespace {
using Clock = std::chrono::steady_clock;
// A bone is within reach of vertex k when the direction to it points into the surface by at
// least this cosine with the inward normal (grazing directions do not count).
constexpr double kReachCos = 0.1;
// Inside tests by ray parity along a direction unlikely to run along mesh edges.
const geometry::Vec3f kParityDir = geometry::Vec3f(0.5713f, 0.6017f, 0.5582f).normalized();
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }
}  // namespace

Eigen::Vector3d closest_on_segment(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double l2 = ab.squaredNorm();
  if (l2 <= 0) return a;
  const double t = std::clamp((p - a).dot(ab) / l2, 0.0, 1.0);
  return a + t * ab;
}

void cotangent_laplacian(const geometry::Mesh& mesh, std::vector<Eigen::Triplet<double>>& L, std::vector<double>& area) {
  L.clear();
  area.assign(mesh.vertices.size(), 0.0);
  L.reserve(mesh.triangles.size() * 12);
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d p[3] = {mesh.vertices[t[0]].cast<double>(), mesh.vertices[t[1]].cast<double>(),
                                  mesh.vertices[t[2]].cast<double>()};
    const double a2 = (p[1] - p[0]).cross(p[2] - p[0]).norm();  // twice the area
    if (!(a2 > 1e-20)) continue;                                 // degenerate: no stiffness, no area
    for (int k = 0; k < 3; ++k) area[t[k]] += a2 / 6.0;
    for (int k = 0; k < 3; ++k) {
      // cot of the angle at corner k, for the opposite edge (i, j).
      const int i = (k + 1) % 3, j = (k + 2) % 3;
      const double cot = (p[i] - p[k]).dot(p[j] - p[k]) / a2;
      const double w = 0.5 * cot;
      L.emplace_back(t[i], t[j], -w);
      L.emplace_back(t[j], t[i], -w);
      L.emplace_back(t[i], t[i], w);
      L.emplace_back(t[j], t[j], w);
    }
  }
}

BoneHeatResult bone_heat_weights(const geometry::Mesh& mesh, const Skeleton& s, const Eigen::VectorXd& theta,
                                 const BoneHeatOptions& options, const JobContext* job) {
  std::vector<std::string> names;
  for (const auto& b : s.bones) names.push_back(b.name);
  auto seg = bone_segments(s, theta);
  if (options.extend_leaf_bones) seg = extend_leaf_segments(mesh, s, seg);
  return bone_heat_weights(mesh, seg, names, options, job);
}

std::vector<Segment> extend_leaf_segments(const geometry::Mesh& mesh, const Skeleton& s, std::vector<Segment> seg) {
  if (mesh.triangles.empty()) return seg;
  const geometry::TriangleTree bvh(mesh);
  for (int b = 0; b < s.bone_count(); ++b) {
    if (!s.children(b).empty()) continue;
    const Eigen::Vector3d a = seg[b].first, t = seg[b].second;
    const double len = (t - a).norm();
    if (!(len > 0)) continue;
    const Eigen::Vector3f o = t.cast<float>(), d = ((t - a) / len).cast<float>();
    if (bvh.ray_crossings(o, d) % 2 == 0) continue;  // the tip is outside the mesh: leave it
    const double hit = bvh.ray_first_hit(o, d);
    if (!std::isfinite(hit)) continue;
    const double margin = std::min(0.1 * hit, 0.1 * len);
    seg[b].second = t + (t - a) / len * std::max(0.0, hit - margin);
  }
  return seg;
}

BoneHeatResult bone_heat_weights(const geometry::Mesh& mesh, const std::vector<Segment>& bones,
                                 const std::vector<std::string>& names, const BoneHeatOptions& options,
                                 const JobContext* job) {
  std::vector<std::vector<Segment>> sources;
  for (const auto& b : bones) sources.push_back({b});
  return bone_heat_weights_multi(mesh, sources, names, options, job);
}

namespace {

/// The bones as heat sources: each one or more segments.
struct Bones {
  const std::vector<std::vector<Segment>>& seg;
  const std::vector<std::string>& names;
  const BoneHeatOptions& options;
  int count;

  /// Closest point of bone b (the nearest of its segments) to p.
  Eigen::Vector3d closest(const Eigen::Vector3d& p, int b) const {
    Eigen::Vector3d best = closest_on_segment(p, seg[b][0].first, seg[b][0].second);
    for (size_t i = 1; i < seg[b].size(); ++i) {
      const Eigen::Vector3d q = closest_on_segment(p, seg[b][i].first, seg[b][i].second);
      if ((q - p).squaredNorm() < (best - p).squaredNorm()) best = q;
    }
    return best;
  }
  bool used(int b) const {
    return options.use_bone.empty() || (b < static_cast<int>(options.use_bone.size()) && options.use_bone[b]);
  }
  std::string list() const {
    std::string s;
    for (int b = 0; b < count && b < 40; ++b)
      if (used(b)) s += (s.empty() ? "" : ", ") + names[b];
    return s;
  }
};

/// Per vertex: H_kk, its nearest visible bones (p_b(k)), its nearest bone ignoring visibility
/// and the distance to it, and why no bone is visible (1: the nearest on the outer side, 2:
/// occluded).
struct Reach {
  std::vector<double> H;
  std::vector<std::vector<int>> nearest;
  std::vector<int> closest_any;
  std::vector<double> closest_any_d;
  std::vector<char> why;
};

/// Step 1: the nearest visible bones of every vertex.
Reach nearest_visible_bones(const geometry::Mesh& mesh, const Bones& bones, const geometry::TriangleTree& bvh,
                            BoneHeatReport& rep) {
  const int n = static_cast<int>(mesh.vertices.size()), nb = bones.count;
  const BoneHeatOptions& options = bones.options;
  // Outward normals (flipped when the mesh is inside out): a bone is within reach of a vertex
  // only when it lies on the inner side of the surface there.
  std::vector<geometry::Vec3f> normal = mesh.normals.size() == mesh.vertices.size() ? mesh.normals
                                                                                     : geometry::vertex_normals(mesh);
  if (geometry::signed_volume(mesh) < 0)
    for (auto& v : normal) v = -v;
  const bool closed = geometry::analyse_topology(mesh).closed;
  if (!closed) rep.warnings.push_back("bone heat: the mesh is not closed; reach judged by vertex normals");
  Reach r{std::vector<double>(n, 0.0), std::vector<std::vector<int>>(n), std::vector<int>(n, -1),
          std::vector<double>(n, 0.0), std::vector<char>(n, 0)};
  tt::parallel_for(0, static_cast<size_t>(n), [&](size_t k) {
    const Eigen::Vector3d p = mesh.vertices[k].cast<double>();
    std::vector<std::pair<double, int>> d;
    d.reserve(nb);
    for (int b = 0; b < nb; ++b)
      if (bones.used(b)) d.push_back({(p - bones.closest(p, b)).norm(), b});
    if (d.empty()) return;
    std::sort(d.begin(), d.end());
    r.closest_any[k] = d[0].second;
    r.closest_any_d[k] = d[0].first;
    double dmin = d[0].first;
    for (const auto& [dist, b] : d) {
      if (dist > dmin * options.nearest_slack + 1e-12) {
        // Pinocchio/Blender stop at the nearest bones; nearest_visible goes on to the nearest seen one.
        if (!options.nearest_visible || !r.nearest[k].empty()) break;
        dmin = dist;
      }
      const Eigen::Vector3d q = bones.closest(p, b);
      // Within reach: the bone point lies inside the body (closed mesh: ray parity), else on the
      // inner side of the surface at k. With the segment crossing no triangle, the whole segment
      // vertex -> bone then lies inside the body (Baran & Popović's visibility).
      const bool inside = closed ? bvh.ray_crossings(q.cast<float>(), kParityDir) % 2 == 1
                                 : (q - p).dot(normal[k].cast<double>()) < -kReachCos * (q - p).norm();
      if (!inside) {
        r.why[k] = 1;
        continue;
      }
      if (!bvh.segment_hits(q.cast<float>(), mesh.vertices[k], static_cast<int>(k))) r.nearest[k].push_back(b);
      else r.why[k] = 2;
    }
    if (!r.nearest[k].empty()) r.H[k] = options.heat_c / std::max(dmin * dmin, 1e-12);
  });
  return r;
}

/// Step 2: a component where no vertex sees a bone gets its vertex nearest to a bone tied to it.
void attach_islands(const geometry::Mesh& mesh, const Bones& bones, Reach& r, BoneHeatReport& rep) {
  const int n = static_cast<int>(mesh.vertices.size());
  std::vector<int> comp;
  rep.components = geometry::connected_components(mesh, comp);
  std::vector<char> heated(rep.components, 0);
  std::vector<int> best(rep.components, -1);
  for (int k = 0; k < n; ++k) {
    const int c = comp[k];
    if (c < 0) continue;
    if (r.H[k] > 0) heated[c] = 1;
    if (r.closest_any[k] >= 0 && (best[c] < 0 || r.closest_any_d[k] < r.closest_any_d[best[c]])) best[c] = k;
  }
  for (int c = 0; c < rep.components; ++c) {
    if (heated[c] || best[c] < 0) continue;
    const int k = best[c];
    r.nearest[k] = {r.closest_any[k]};
    r.H[k] = bones.options.heat_c / std::max(r.closest_any_d[k] * r.closest_any_d[k], 1e-12);
    ++rep.islands_attached;
    int size = 0;
    for (int v = 0; v < n; ++v) size += comp[v] == c;
    rep.warnings.push_back("bone heat: island of " + std::to_string(size) + " vertices sees no bone; attached to " +
                           bones.names[r.closest_any[k]]);
  }
}

using Ldlt = Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>>;

/// Step 3: (L + A H) factorised once; area gets each vertex's (a nominal one where it has none).
void factorise(const geometry::Mesh& mesh, const Reach& r, const BoneHeatOptions& options, Ldlt& ldlt,
               std::vector<double>& area, BoneHeatReport& rep) {
  const int n = static_cast<int>(mesh.vertices.size());
  std::vector<Eigen::Triplet<double>> trip;
  cotangent_laplacian(mesh, trip, area);
  double mean_area = 0;
  for (double a : area) mean_area += a;
  mean_area = std::max(mean_area / n, 1e-30);
  for (int k = 0; k < n; ++k) {
    // Vertices in no triangle have no area: give them a nominal one so that H still pins them.
    if (area[k] <= 0) area[k] = mean_area;
    trip.emplace_back(k, k, area[k] * r.H[k]);
  }
  Eigen::SparseMatrix<double> K(n, n);
  K.setFromTriplets(trip.begin(), trip.end());
  ldlt.compute(K);
  auto bad = [&] {
    if (ldlt.info() != Eigen::Success) return true;
    const auto& D = ldlt.vectorD();
    return !(D.minCoeff() > 0) || !D.allFinite();
  };
  if (bad()) {
    // Zero-area or isolated pieces can leave K singular: regularise lightly and say so.
    rep.factorisation_regularised = true;
    rep.warnings.push_back("bone heat: factorisation failed; retried with a small regularisation");
    Eigen::SparseMatrix<double> I(n, n);
    I.setIdentity();
    K += I * (1e-8 * mean_area * options.heat_c / std::max(1e-12, r.closest_any_d[0] * r.closest_any_d[0]));
    ldlt.compute(K);
    if (ldlt.info() != Eigen::Success)
      input_error("bone heat: the sparse Cholesky factorisation failed even with regularisation (degenerate mesh?)");
  }
}

/// Step 4: (L + A H) w_b = A H p_b, one solve per bone; per vertex the bones whose weight
/// reaches min_weight.
std::vector<std::vector<std::pair<float, int>>> solve_bones(const Bones& bones, const Reach& r, const std::vector<double>& area,
                                                            const Ldlt& ldlt, const JobContext* job) {
  const int n = static_cast<int>(r.H.size()), nb = bones.count;
  std::vector<std::vector<std::pair<float, int>>> cand(n);
  Eigen::VectorXd rhs(n);
  for (int b = 0; b < nb; ++b) {
    if (!bones.used(b)) continue;
    rhs.setZero();
    bool any = false;
    for (int k = 0; k < n; ++k)
      for (int x : r.nearest[k])
        if (x == b) {
          rhs[k] = area[k] * r.H[k] / static_cast<double>(r.nearest[k].size());
          any = true;
        }
    if (!any) continue;  // a bone no vertex sees: its heat solution is zero
    const Eigen::VectorXd w = ldlt.solve(rhs);
    for (int k = 0; k < n; ++k) {
      const double x = std::min(1.0, w[k]);
      if (x >= bones.options.min_weight) cand[k].push_back({static_cast<float>(x), b});
    }
    if (job) {
      job->check_stop();
      job->report(0.4 + 0.6 * (b + 1) / nb, "skin", "bone " + bones.names[b]);
    }
  }
  return cand;
}

}  // namespace

BoneHeatResult bone_heat_weights_multi(const geometry::Mesh& mesh, const std::vector<std::vector<Segment>>& bones,
                                       const std::vector<std::string>& names, const BoneHeatOptions& options,
                                       const JobContext* job) {
  BoneHeatResult res;
  BoneHeatReport& rep = res.report;
  const int n = static_cast<int>(mesh.vertices.size());
  const int nb = static_cast<int>(bones.size());
  rep.vertices = n;
  rep.bones = nb;
  if (n == 0) input_error("bone heat: the mesh has no vertices");
  if (nb == 0) input_error("bone heat: no bones");
  if (static_cast<int>(names.size()) != nb) input_error("bone heat: " + std::to_string(names.size()) + " names for " + std::to_string(nb) + " bones");
  for (int b = 0; b < nb; ++b)
    if (bones[b].empty()) input_error("bone heat: bone " + names[b] + " has no segment");
  const Bones src{bones, names, options, nb};
  if (job) job->report(0.0, "skin", "visibility");
  if (!std::isfinite(options.heat_c) || options.heat_c <= 0) input_error("bone heat: heat_c must be positive");

  // 1. Nearest visible bones per vertex (H_kk, p_b(k)).
  auto t0 = Clock::now();
  const geometry::TriangleTree bvh(mesh);
  Reach reach = nearest_visible_bones(mesh, src, bvh, rep);
  if (job) job->check_stop();
  std::vector<char> seen(nb, 0);
  int visible = 0;
  for (int k = 0; k < n; ++k) {
    if (reach.H[k] > 0) ++visible;
    else ++rep.vertices_without_visible_bone;
    rep.vertices_bone_outside += reach.why[k] == 1 && reach.H[k] == 0;
    rep.vertices_bone_occluded += reach.why[k] == 2 && reach.H[k] == 0;
    for (int b : reach.nearest[k]) seen[b] = 1;
  }
  if (visible == 0)
    input_error("bone heat: no vertex of the mesh (" + std::to_string(n) + " vertices) is within reach of any bone (" +
                src.list() + "); is the skeleton placed inside the mesh?");

  // 2. Islands.
  attach_islands(mesh, src, reach, rep);
  for (int b = 0; b < nb; ++b)
    if (src.used(b) && !seen[b]) {
      rep.bones_seen_by_no_vertex.push_back(names[b]);
      rep.warnings.push_back("bone heat: bone " + names[b] + " is visible from no vertex (gets weight only by diffusion)");
    }
  rep.seconds_visibility = since(t0);

  // 3. (L + A H) w_b = A H p_b: one factorisation.
  t0 = Clock::now();
  if (job) job->report(0.3, "skin", "factorising");
  std::vector<double> area;
  Ldlt ldlt;
  factorise(mesh, reach, options, ldlt, area, rep);
  rep.seconds_factor = since(t0);
  if (job) job->check_stop();

  // 4. One solve per bone.
  t0 = Clock::now();
  const std::vector<std::vector<std::pair<float, int>>> cand = solve_bones(src, reach, area, ldlt, job);
  rep.seconds_solve = since(t0);

  // 5. Keep 4, renormalise; vertices left with nothing get their nearest bone.
  res.weights.bone.assign(n, {-1, -1, -1, -1});
  res.weights.weight.assign(n, {0, 0, 0, 0});
  for (int k = 0; k < n; ++k) {
    std::vector<std::pair<double, int>> list;
    for (const auto& [x, b] : cand[k]) list.push_back({x, b});
    if (list.empty()) {
      if (reach.closest_any[k] < 0) continue;
      list = {{1.0, reach.closest_any[k]}};
      ++rep.zero_sum_vertices;
    }
    set_influences(res.weights, static_cast<size_t>(k), list);
  }
  if (rep.zero_sum_vertices > 0)
    rep.warnings.push_back("bone heat: " + std::to_string(rep.zero_sum_vertices) +
                           " vertices had no weight above min_weight; given to their nearest bone");
  return res;
}

}  // namespace tt::body
