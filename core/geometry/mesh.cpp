#include "core/geometry/mesh.hpp"

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <unordered_map>

#include <Eigen/Geometry>

namespace tt::geometry {

Box3 bounding_box(const std::vector<Vec3f>& points) {
  Box3 b;
  for (const auto& p : points) b.extend(p);
  return b;
}

std::vector<Vec3f> vertex_normals(const Mesh& mesh) { return vertex_normals(mesh.vertices, mesh.triangles); }

std::vector<Vec3f> vertex_normals(const std::vector<Vec3f>& vertices, const std::vector<Tri>& triangles) {
  std::vector<Vec3f> n(vertices.size(), Vec3f::Zero());
  for (const auto& t : triangles) {
    const Vec3f& a = vertices[t[0]];
    const Vec3f& b = vertices[t[1]];
    const Vec3f& c = vertices[t[2]];
    const Vec3f fn = (b - a).cross(c - a);  // length = 2 * area
    for (int k = 0; k < 3; ++k) n[t[k]] += fn;
  }
  for (auto& v : n) {
    const float l = v.norm();
    if (l > 0) v /= l;
  }
  return n;
}

namespace {
struct Dsu {
  std::vector<int> p;
  explicit Dsu(int n) : p(n) { std::iota(p.begin(), p.end(), 0); }
  int find(int x) {
    while (p[x] != x) x = p[x] = p[p[x]];
    return x;
  }
  void unite(int a, int b) { p[find(a)] = find(b); }
};
}  // namespace

int connected_components(const Mesh& mesh, std::vector<int>& comp) {
  const int n = static_cast<int>(mesh.vertices.size());
  Dsu d(n);
  for (const auto& t : mesh.triangles) {
    d.unite(t[0], t[1]);
    d.unite(t[1], t[2]);
  }
  std::vector<char> used(n, 0);
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) used[t[k]] = 1;
  comp.assign(n, -1);
  std::unordered_map<int, int> id;
  int count = 0;
  for (int v = 0; v < n; ++v) {
    if (!used[v]) continue;
    const int r = d.find(v);
    auto it = id.find(r);
    if (it == id.end()) it = id.emplace(r, count++).first;
    comp[v] = it->second;
  }
  return count;
}

Mesh keep_components(const Mesh& mesh, const std::vector<int>& comp, const std::vector<int>& keep) {
  std::vector<char> k(*std::max_element(comp.begin(), comp.end()) + 2, 0);
  for (int c : keep)
    if (c >= 0 && c + 1 < static_cast<int>(k.size())) k[c] = 1;
  Mesh out;
  std::vector<int> remap(mesh.vertices.size(), -1);
  for (size_t v = 0; v < mesh.vertices.size(); ++v) {
    if (comp[v] < 0 || !k[comp[v]]) continue;
    remap[v] = static_cast<int>(out.vertices.size());
    out.vertices.push_back(mesh.vertices[v]);
    if (!mesh.normals.empty()) out.normals.push_back(mesh.normals[v]);
    if (!mesh.colors.empty()) out.colors.push_back(mesh.colors[v]);
    if (!mesh.uvs.empty()) out.uvs.push_back(mesh.uvs[v]);
  }
  for (const auto& t : mesh.triangles)
    if (remap[t[0]] >= 0) out.triangles.push_back({remap[t[0]], remap[t[1]], remap[t[2]]});
  return out;
}

Mesh largest_component(const Mesh& mesh) {
  std::vector<int> comp;
  const int n = connected_components(mesh, comp);
  if (n <= 1) return mesh;
  std::vector<int> tris(n, 0);
  for (const auto& t : mesh.triangles) ++tris[comp[t[0]]];
  const int best = static_cast<int>(std::max_element(tris.begin(), tris.end()) - tris.begin());
  return keep_components(mesh, comp, {best});
}

MeshTopology analyse_topology(const Mesh& mesh) {
  MeshTopology r;
  std::vector<int> comp;
  r.components = connected_components(mesh, comp);
  const int n = static_cast<int>(mesh.vertices.size());
  // Edges as sorted 64-bit keys (sorting beats a tree map by far on hull-sized meshes).
  auto key = [](int a, int b) { return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) | static_cast<std::uint32_t>(b); };
  std::vector<std::uint64_t> directed, undirected;
  directed.reserve(3 * mesh.triangles.size());
  undirected.reserve(3 * mesh.triangles.size());
  for (const auto& t : mesh.triangles) {
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) ++r.degenerate_triangles;
    for (int k = 0; k < 3; ++k) {
      const int a = t[k], b = t[(k + 1) % 3];
      directed.push_back(key(a, b));
      // Low bit of the undirected key: whether it was seen as (min, max).
      undirected.push_back((key(std::min(a, b), std::max(a, b)) << 1) | static_cast<std::uint64_t>(a < b));
    }
  }
  std::sort(directed.begin(), directed.end());
  std::sort(undirected.begin(), undirected.end());
  bool oriented = std::adjacent_find(directed.begin(), directed.end()) == directed.end();
  long long edges = 0;
  for (size_t i = 0; i < undirected.size();) {
    size_t j = i + 1;
    while (j < undirected.size() && (undirected[j] >> 1) == (undirected[i] >> 1)) ++j;
    const size_t c = j - i;
    ++edges;
    if (c == 1) ++r.boundary_edges;
    if (c > 2) ++r.nonmanifold_edges;
    if (c == 2 && (undirected[i] & 1) == (undirected[i + 1] & 1)) oriented = false;  // both the same way
    i = j;
  }
  // Vertex manifoldness: the triangles around a vertex form one fan (its link is connected).
  std::vector<int> start(static_cast<size_t>(n) + 1, 0);
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) ++start[static_cast<size_t>(t[k]) + 1];
  std::partial_sum(start.begin(), start.end(), start.begin());
  std::vector<std::pair<int, int>> link(3 * mesh.triangles.size());
  std::vector<int> fill(start.begin(), start.end() - 1);
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) link[static_cast<size_t>(fill[t[k]]++)] = {t[(k + 1) % 3], t[(k + 2) % 3]};
  std::vector<int> ids;
  std::vector<std::pair<int, int>> local;  // the link of one vertex, in slots of ids
  long long used = 0;
  for (int v = 0; v < n; ++v) {
    const int b0 = start[v], b1 = start[v + 1];
    if (b0 == b1) continue;
    ++used;
    ids.clear();
    auto slot = [&](int x) {
      for (size_t i = 0; i < ids.size(); ++i)
        if (ids[i] == x) return static_cast<int>(i);
      ids.push_back(x);
      return static_cast<int>(ids.size() - 1);
    };
    local.clear();
    for (int i = b0; i < b1; ++i) {
      const int x = slot(link[i].first);
      local.push_back({x, slot(link[i].second)});
    }
    Dsu d(static_cast<int>(ids.size()));
    for (const auto& [x, y] : local) d.unite(x, y);
    int roots = 0;
    for (int i = 0; i < static_cast<int>(ids.size()); ++i)
      if (d.find(i) == i) ++roots;
    if (roots != 1) ++r.nonmanifold_vertices;
  }
  r.oriented = oriented;
  r.closed = r.boundary_edges == 0 && r.nonmanifold_edges == 0 && !mesh.triangles.empty();
  r.manifold = r.nonmanifold_edges == 0 && r.nonmanifold_vertices == 0 && oriented &&
               r.degenerate_triangles == 0;
  r.euler = used - edges + static_cast<long long>(mesh.triangles.size());
  return r;
}

double signed_volume(const Mesh& mesh) {
  double v = 0;
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices[t[0]].cast<double>();
    const Eigen::Vector3d b = mesh.vertices[t[1]].cast<double>();
    const Eigen::Vector3d c = mesh.vertices[t[2]].cast<double>();
    v += a.dot(b.cross(c));
  }
  return v / 6.0;
}

Mesh transformed(const Mesh& mesh, const Eigen::Matrix4f& m) {
  Mesh out = mesh;
  const Eigen::Matrix3f r = m.topLeftCorner<3, 3>();
  const Eigen::Vector3f t = m.topRightCorner<3, 1>();
  for (auto& v : out.vertices) v = r * v + t;
  if (!out.normals.empty()) {
    const Eigen::Matrix3f nr = r.inverse().transpose();
    for (auto& n : out.normals) n = (nr * n).normalized();
  }
  return out;
}

}  // namespace tt::geometry
