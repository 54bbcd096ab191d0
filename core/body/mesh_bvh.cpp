#include "core/body/mesh_bvh.hpp"

#include <algorithm>
#include <cmath>

namespace tt::body {

using geometry::Vec3f;

float ray_triangle(const Vec3f& o, const Vec3f& d, const Vec3f& a, const Vec3f& b, const Vec3f& c) {
  const Vec3f e1 = b - a, e2 = c - a;
  const Vec3f p = d.cross(e2);
  const float det = e1.dot(p);
  if (std::abs(det) < 1e-20f) return -1.f;
  const float inv = 1.f / det;
  const Vec3f s = o - a;
  const float u = s.dot(p) * inv;
  // A small tolerance makes rays through shared edges hit (watertight enough for visibility).
  constexpr float kEps = 1e-5f;
  if (u < -kEps || u > 1.f + kEps) return -1.f;
  const Vec3f q = s.cross(e1);
  const float v = d.dot(q) * inv;
  if (v < -kEps || u + v > 1.f + kEps) return -1.f;
  return e2.dot(q) * inv;
}

MeshBvh::MeshBvh(const geometry::Mesh& mesh) : mesh_(mesh) {
  tri_.resize(mesh.triangles.size());
  centroid_.resize(mesh.triangles.size());
  for (size_t i = 0; i < tri_.size(); ++i) {
    tri_[i] = static_cast<int>(i);
    const auto& t = mesh.triangles[i];
    centroid_[i] = (mesh.vertices[t[0]] + mesh.vertices[t[1]] + mesh.vertices[t[2]]) / 3.f;
  }
  nodes_.reserve(2 * tri_.size() / 4 + 2);
  if (!tri_.empty()) build(0, static_cast<int>(tri_.size()));
}

int MeshBvh::build(int begin, int end) {
  const int id = static_cast<int>(nodes_.size());
  nodes_.emplace_back();
  geometry::Box3 box, cbox;
  for (int i = begin; i < end; ++i) {
    const auto& t = mesh_.triangles[tri_[i]];
    for (int k = 0; k < 3; ++k) box.extend(mesh_.vertices[t[k]]);
    cbox.extend(centroid_[tri_[i]]);
  }
  nodes_[id].box = box;
  if (end - begin <= 4) {
    nodes_[id].begin = begin;
    nodes_[id].end = end;
    return id;
  }
  int axis = 0;
  const Vec3f ext = cbox.size();
  if (ext.y() > ext[axis]) axis = 1;
  if (ext.z() > ext[axis]) axis = 2;
  const int mid = (begin + end) / 2;
  std::nth_element(tri_.begin() + begin, tri_.begin() + mid, tri_.begin() + end,
                   [&](int a, int b) { return centroid_[a][axis] < centroid_[b][axis]; });
  const int l = build(begin, mid);
  const int r = build(mid, end);
  nodes_[id].left = l;
  nodes_[id].right = r;
  return id;
}

template <class F>
bool MeshBvh::visit(const Vec3f& o, const Vec3f& inv_d, float tmax, F&& leaf) const {
  if (nodes_.empty()) return false;
  int stack[128];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& n = nodes_[stack[--top]];
    // Slab test.
    float t0 = 0.f, t1 = tmax;
    bool miss = false;
    for (int a = 0; a < 3 && !miss; ++a) {
      float ta = (n.box.lo[a] - o[a]) * inv_d[a];
      float tb = (n.box.hi[a] - o[a]) * inv_d[a];
      if (std::isnan(ta) || std::isnan(tb)) {  // parallel ray on the slab's plane
        if (o[a] < n.box.lo[a] || o[a] > n.box.hi[a]) miss = true;
        continue;
      }
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
      miss = t0 > t1 * (1.f + 1e-6f) + 1e-12f;
    }
    if (miss) continue;
    if (n.left < 0) {
      for (int i = n.begin; i < n.end; ++i)
        if (leaf(tri_[i])) return true;
    } else {
      stack[top++] = n.left;
      stack[top++] = n.right;
    }
  }
  return false;
}

bool MeshBvh::segment_hits(const Vec3f& a, const Vec3f& b, int ignore_vertex, float end_eps) const {
  const Vec3f d = b - a;
  const Vec3f inv(1.f / d.x(), 1.f / d.y(), 1.f / d.z());
  return visit(a, inv, 1.f, [&](int ti) {
    const auto& t = mesh_.triangles[ti];
    if (t[0] == ignore_vertex || t[1] == ignore_vertex || t[2] == ignore_vertex) return false;
    const float h = ray_triangle(a, d, mesh_.vertices[t[0]], mesh_.vertices[t[1]], mesh_.vertices[t[2]]);
    return h > 0.f && h < 1.f - end_eps;
  });
}

int MeshBvh::ray_crossings(const Vec3f& o, const Vec3f& d) const {
  const Vec3f inv(1.f / d.x(), 1.f / d.y(), 1.f / d.z());
  int n = 0;
  visit(o, inv, std::numeric_limits<float>::infinity(), [&](int ti) {
    const auto& t = mesh_.triangles[ti];
    if (ray_triangle(o, d, mesh_.vertices[t[0]], mesh_.vertices[t[1]], mesh_.vertices[t[2]]) > 0.f) ++n;
    return false;
  });
  return n;
}

float MeshBvh::ray_first_hit(const Vec3f& o, const Vec3f& d) const {
  const Vec3f inv(1.f / d.x(), 1.f / d.y(), 1.f / d.z());
  float best = std::numeric_limits<float>::infinity();
  visit(o, inv, std::numeric_limits<float>::infinity(), [&](int ti) {
    const auto& t = mesh_.triangles[ti];
    const float h = ray_triangle(o, d, mesh_.vertices[t[0]], mesh_.vertices[t[1]], mesh_.vertices[t[2]]);
    if (h > 0.f && h < best) best = h;
    return false;
  });
  return best;
}

}  // namespace tt::body
