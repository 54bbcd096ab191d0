#include "core/geometry/closest_point.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>

#include "core/util/parallel.hpp"

namespace tt::geometry {

Vec3f closest_point_on_triangle(const Vec3f& p, const Vec3f& a, const Vec3f& b, const Vec3f& c) {
  // Ericson, Real-Time Collision Detection, 5.1.5 (Voronoi regions of the triangle).
  const Vec3f ab = b - a, ac = c - a, ap = p - a;
  const float d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vec3f bp = p - b;
  const float d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const float vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + ab * (d1 / (d1 - d3));
  const Vec3f cp = p - c;
  const float d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const float vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + ac * (d2 / (d2 - d6));
  const float va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  const float denom = 1.f / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

TriangleTree::TriangleTree(const Mesh& mesh) : mesh_(&mesh) {
  const int n = static_cast<int>(mesh.triangles.size());
  order_.resize(n);
  std::iota(order_.begin(), order_.end(), 0);
  centroid_.resize(n);
  for (int i = 0; i < n; ++i) {
    const auto& t = mesh.triangles[i];
    centroid_[i] = (mesh.vertices[t[0]] + mesh.vertices[t[1]] + mesh.vertices[t[2]]) / 3.f;
  }
  nodes_.reserve(2 * static_cast<size_t>(n / 4 + 1));
  if (n > 0) build(0, n, 0);
}

int TriangleTree::build(int first, int count, int depth) {
  Node node;
  node.first = first;
  node.count = count;
  for (int i = first; i < first + count; ++i)
    for (int k : mesh_->triangles[order_[i]]) node.box.extend(mesh_->vertices[k]);
  const int id = static_cast<int>(nodes_.size());
  nodes_.push_back(node);
  if (count <= 4 || depth > 40) return id;
  int axis;
  node.box.size().maxCoeff(&axis);
  const int mid = first + count / 2;
  std::nth_element(order_.begin() + first, order_.begin() + mid, order_.begin() + first + count,
                   [&](int a, int b) { return centroid_[a][axis] < centroid_[b][axis]; });
  const int l = build(first, mid - first, depth + 1);
  const int r = build(mid, first + count - mid, depth + 1);
  nodes_[id].left = l;
  nodes_[id].right = r;
  nodes_[id].count = 0;
  return id;
}

namespace {
float box_dist2(const Box3& b, const Vec3f& p) {
  const Vec3f d = (b.lo - p).cwiseMax(p - b.hi).cwiseMax(Vec3f::Zero());
  return d.squaredNorm();
}
}  // namespace

float TriangleTree::distance(const Vec3f& p, Vec3f* closest, int* triangle) const {
  if (nodes_.empty()) return 1e30f;
  float best = 1e30f;
  Vec3f best_p = Vec3f::Zero();
  int best_t = -1;
  int stack[128];
  int sp = 0;
  stack[sp++] = 0;
  while (sp > 0) {
    const Node& n = nodes_[stack[--sp]];
    if (box_dist2(n.box, p) >= best) continue;
    if (n.left < 0) {
      for (int i = n.first; i < n.first + n.count; ++i) {
        const auto& t = mesh_->triangles[order_[i]];
        const Vec3f q = closest_point_on_triangle(p, mesh_->vertices[t[0]], mesh_->vertices[t[1]], mesh_->vertices[t[2]]);
        const float d = (q - p).squaredNorm();
        if (d < best) {
          best = d;
          best_p = q;
          best_t = order_[i];
        }
      }
      continue;
    }
    const float dl = box_dist2(nodes_[n.left].box, p), dr = box_dist2(nodes_[n.right].box, p);
    if (dl < dr) {
      stack[sp++] = n.right;
      stack[sp++] = n.left;
    } else {
      stack[sp++] = n.left;
      stack[sp++] = n.right;
    }
  }
  if (closest) *closest = best_p;
  if (triangle) *triangle = best_t;
  return std::sqrt(best);
}

float ray_triangle(const Vec3f& o, const Vec3f& d, const Vec3f& a, const Vec3f& b, const Vec3f& c, bool* on_edge) {
  // Shear the ray to +z (its largest component), then the edge functions of the triangle
  // projected along it; each edge's function is the exact negative of its twin's in the
  // neighbouring triangle, so a ray not exactly on the edge meets one of them only.
  int kz = 0;
  if (std::abs(d.y()) > std::abs(d[kz])) kz = 1;
  if (std::abs(d.z()) > std::abs(d[kz])) kz = 2;
  int kx = (kz + 1) % 3, ky = (kx + 1) % 3;
  if (d[kz] < 0) std::swap(kx, ky);  // keep the winding
  const float sx = d[kx] / d[kz], sy = d[ky] / d[kz], sz = 1.f / d[kz];
  const Vec3f A = a - o, B = b - o, C = c - o;
  const float ax = A[kx] - sx * A[kz], ay = A[ky] - sy * A[kz];
  const float bx = B[kx] - sx * B[kz], by = B[ky] - sy * B[kz];
  const float cx = C[kx] - sx * C[kz], cy = C[ky] - sy * C[kz];
  double u = cx * by - cy * bx, v = ax * cy - ay * cx, w = bx * ay - by * ax;
  if (u == 0 || v == 0 || w == 0) {  // on an edge in single precision: decide in double
    u = static_cast<double>(cx) * by - static_cast<double>(cy) * bx;
    v = static_cast<double>(ax) * cy - static_cast<double>(ay) * cx;
    w = static_cast<double>(bx) * ay - static_cast<double>(by) * ax;
  }
  if ((u < 0 || v < 0 || w < 0) && (u > 0 || v > 0 || w > 0)) return -1.f;
  const double det = u + v + w;
  if (det == 0) return -1.f;
  if (on_edge && (u == 0 || v == 0 || w == 0)) *on_edge = true;
  const double t = (u * (sz * A[kz]) + v * (sz * B[kz]) + w * (sz * C[kz])) / det;
  return static_cast<float>(t);
}

template <class F>
bool TriangleTree::visit_ray(const Vec3f& o, const Vec3f& d, float tmax, F&& leaf) const {
  if (nodes_.empty()) return false;
  const Vec3f inv(1.f / d.x(), 1.f / d.y(), 1.f / d.z());
  int stack[128];
  int sp = 0;
  stack[sp++] = 0;
  while (sp > 0) {
    const Node& n = nodes_[stack[--sp]];
    float t0 = 0.f, t1 = tmax;
    bool miss = false;
    for (int k = 0; k < 3 && !miss; ++k) {  // slab test, widened a little so no crossing is lost
      float ta = (n.box.lo[k] - o[k]) * inv[k], tb = (n.box.hi[k] - o[k]) * inv[k];
      if (std::isnan(ta) || std::isnan(tb)) {  // a ray parallel to the slab, on its plane
        miss = o[k] < n.box.lo[k] || o[k] > n.box.hi[k];
        continue;
      }
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
      miss = t0 > t1 * (1.f + 1e-6f) + 1e-12f;
    }
    if (miss) continue;
    if (n.left < 0) {
      for (int i = n.first; i < n.first + n.count; ++i)
        if (leaf(order_[i])) return true;
    } else {
      stack[sp++] = n.left;
      stack[sp++] = n.right;
    }
  }
  return false;
}

bool TriangleTree::segment_hits(const Vec3f& a, const Vec3f& b, int ignore_vertex, float end_eps) const {
  const Vec3f d = b - a;
  return visit_ray(a, d, 1.f, [&](int ti) {
    const auto& t = mesh_->triangles[ti];
    if (t[0] == ignore_vertex || t[1] == ignore_vertex || t[2] == ignore_vertex) return false;
    const float h = ray_triangle(a, d, mesh_->vertices[t[0]], mesh_->vertices[t[1]], mesh_->vertices[t[2]]);
    return h > 0.f && h < 1.f - end_eps;
  });
}

int TriangleTree::ray_count(const Vec3f& o, const Vec3f& d, bool winding) const {
  Vec3f dir = d;
  for (int attempt = 0; attempt < 8; ++attempt) {
    int n = 0;
    bool on_edge = false;
    visit_ray(o, dir, std::numeric_limits<float>::infinity(), [&](int ti) {
      const auto& t = mesh_->triangles[ti];
      const Vec3f &a = mesh_->vertices[t[0]], &b = mesh_->vertices[t[1]], &c = mesh_->vertices[t[2]];
      if (ray_triangle(o, dir, a, b, c, &on_edge) > 0.f) n += !winding || (b - a).cross(c - a).dot(dir) > 0.f ? 1 : -1;
      return false;
    });
    if (!on_edge) return n;
    // Exactly through an edge or vertex: turn the direction by a small, fixed amount.
    const float s = 1e-3f * static_cast<float>(attempt + 1) * dir.norm();
    dir += Vec3f(s * 0.5773f, -s * 0.3111f, s * 0.7071f);
  }
  return 0;
}

int TriangleTree::ray_crossings(const Vec3f& o, const Vec3f& d) const { return ray_count(o, d, false); }

int TriangleTree::winding_number(const Vec3f& p) const { return ray_count(p, Vec3f(0.31f, 0.47f, 0.83f), true); }

float TriangleTree::ray_first_hit(const Vec3f& o, const Vec3f& d) const {
  float best = std::numeric_limits<float>::infinity();
  visit_ray(o, d, std::numeric_limits<float>::infinity(), [&](int ti) {
    const auto& t = mesh_->triangles[ti];
    const float h = ray_triangle(o, d, mesh_->vertices[t[0]], mesh_->vertices[t[1]], mesh_->vertices[t[2]]);
    if (h > 0.f && h < best) best = h;
    return false;
  });
  return best;
}

std::vector<char> seen_from_outside(const Mesh& mesh, const std::vector<Vec3f>& points, int directions) {
  // A Fibonacci sphere of directions; each ray starts 1 mm out along itself (off the surface).
  std::vector<Vec3f> dirs;
  const float golden = 2.3999632f;
  for (int i = 0; i < directions; ++i) {
    const float z = 1.f - 2.f * (static_cast<float>(i) + 0.5f) / static_cast<float>(directions);
    const float r = std::sqrt(std::max(0.f, 1.f - z * z));
    dirs.push_back({r * std::cos(golden * static_cast<float>(i)), r * std::sin(golden * static_cast<float>(i)), z});
  }
  const TriangleTree tree(mesh);
  const float reach = 2.f * bounding_box(mesh.vertices).size().norm() + 1.f;  // past the whole mesh
  std::vector<char> seen(points.size(), 0);
  tt::parallel_for(0, points.size(), [&](size_t k) {
    for (const Vec3f& d : dirs)
      if (!tree.segment_hits(points[k] + 1e-3f * d, points[k] + reach * d)) {
        seen[k] = 1;
        return;
      }
  });
  return seen;
}

DistanceStats distance_stats(const std::vector<float>& d) {
  DistanceStats s;
  if (d.empty()) return s;
  double sum = 0;
  for (float x : d) sum += x;
  s.mean = sum / static_cast<double>(d.size());
  std::vector<float> sorted = d;
  const size_t k = std::min(sorted.size() - 1, static_cast<size_t>(0.9 * static_cast<double>(sorted.size())));
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(k), sorted.end());
  s.p90 = sorted[k];
  s.max = *std::max_element(d.begin(), d.end());
  return s;
}

std::vector<float> point_distances(const std::vector<Vec3f>& points, const Mesh& to) {
  const TriangleTree tree(to);
  std::vector<float> d(points.size());
  tt::parallel_for(0, d.size(), [&](size_t i) { d[i] = tree.distance(points[i]); });
  return d;
}

DistanceStats surface_distance(const Mesh& from, const Mesh& to, std::vector<float>* per_vertex) {
  std::vector<float> d = point_distances(from.vertices, to);
  const DistanceStats s = distance_stats(d);
  if (per_vertex) *per_vertex = std::move(d);
  return s;
}

std::vector<Vec3f> sample_surface(const Mesh& mesh, int count, unsigned long long seed) {
  std::vector<double> cumulative(mesh.triangles.size());
  double total = 0;
  for (size_t i = 0; i < mesh.triangles.size(); ++i) {
    const auto& t = mesh.triangles[i];
    const Vec3f& a = mesh.vertices[t[0]];
    total += 0.5 * static_cast<double>((mesh.vertices[t[1]] - a).cross(mesh.vertices[t[2]] - a).norm());
    cumulative[i] = total;
  }
  std::vector<Vec3f> out;
  if (count <= 0 || total <= 0) return out;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  out.reserve(static_cast<size_t>(count));
  for (int k = 0; k < count; ++k) {
    const double at = u(rng) * total;
    const size_t i = std::min(cumulative.size() - 1,
                              static_cast<size_t>(std::lower_bound(cumulative.begin(), cumulative.end(), at) - cumulative.begin()));
    double r1 = u(rng), r2 = u(rng);
    if (r1 + r2 > 1.0) {  // fold the unit square onto the triangle
      r1 = 1.0 - r1;
      r2 = 1.0 - r2;
    }
    const auto& t = mesh.triangles[i];
    const Vec3f& a = mesh.vertices[t[0]];
    out.push_back(a + static_cast<float>(r1) * (mesh.vertices[t[1]] - a) + static_cast<float>(r2) * (mesh.vertices[t[2]] - a));
  }
  return out;
}

}  // namespace tt::geometry
