#include "core/geometry/iso_surface.hpp"

#include <algorithm>
#include <array>
#include <unordered_map>

#include <Eigen/Geometry>

namespace tt::geometry {

namespace {

// Corner c of a cube: bit 0 = +x, bit 1 = +y, bit 2 = +z.
constexpr std::array<std::array<int, 4>, 6> kTets = {{
    {0, 1, 3, 7}, {0, 1, 5, 7}, {0, 2, 3, 7}, {0, 2, 6, 7}, {0, 4, 5, 7}, {0, 4, 6, 7},
}};

// Edge direction ids for the 7 non-zero offsets in {0,1}^3 (index = bit pattern - 1).
inline int dir_id(int bits) { return bits - 1; }

}  // namespace

Mesh extract_iso_surface(const GridSpec& spec, const std::vector<std::int64_t>& cells,
                         const std::function<float(int, int, int)>& value, float iso) {
  Mesh mesh;
  std::unordered_map<std::int64_t, int> edge_vertex;
  edge_vertex.reserve(cells.size() * 4);
  std::unordered_map<std::int64_t, float> cache;
  cache.reserve(cells.size() * 2);
  auto val = [&](int i, int j, int k) {
    const std::int64_t id = spec.index(i, j, k);
    auto it = cache.find(id);
    if (it != cache.end()) return it->second;
    const float v = value(i, j, k) - iso;
    cache.emplace(id, v);
    return v;
  };
  const std::int64_t nxy = static_cast<std::int64_t>(spec.nx) * spec.ny;
  for (const std::int64_t cell : cells) {
    const int k = static_cast<int>(cell / nxy);
    const int j = static_cast<int>((cell % nxy) / spec.nx);
    const int i = static_cast<int>(cell % spec.nx);
    if (i + 1 >= spec.nx || j + 1 >= spec.ny || k + 1 >= spec.nz) continue;
    std::array<float, 8> v;
    bool any_in = false, any_out = false;
    for (int c = 0; c < 8; ++c) {
      v[c] = val(i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1));
      (v[c] < 0 ? any_in : any_out) = true;
    }
    if (!any_in || !any_out) continue;
    auto corner = [&](int c) { return Eigen::Vector3i(i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1)); };
    // Vertex on the edge between corners a and b (a < b in the Kuhn split: b = a + offset bits).
    auto edge = [&](int a, int b) -> int {
      if (a > b) std::swap(a, b);
      const Eigen::Vector3i pa = corner(a);
      const int bits = b & ~a;  // corners along a Kuhn path differ by adding bits
      const std::int64_t key = spec.index(pa.x(), pa.y(), pa.z()) * 7 + dir_id(bits);
      auto it = edge_vertex.find(key);
      if (it != edge_vertex.end()) return it->second;
      const float fa = v[a], fb = v[b];
      float t = fa / (fa - fb);
      t = std::clamp(t, 1e-4f, 1.f - 1e-4f);
      const Eigen::Vector3f xa = spec.point(pa.x(), pa.y(), pa.z());
      const Eigen::Vector3i pb = corner(b);
      const Eigen::Vector3f xb = spec.point(pb.x(), pb.y(), pb.z());
      const int id = static_cast<int>(mesh.vertices.size());
      mesh.vertices.push_back(xa + t * (xb - xa));
      edge_vertex.emplace(key, id);
      return id;
    };
    for (const auto& tet : kTets) {
      std::array<int, 4> in{}, out{};
      int ni = 0, no = 0;
      for (int q = 0; q < 4; ++q) (v[tet[q]] < 0 ? in[ni++] : out[no++]) = tet[q];
      if (ni == 0 || no == 0) continue;
      Eigen::Vector3f cin = Eigen::Vector3f::Zero(), cout = Eigen::Vector3f::Zero();
      for (int q = 0; q < ni; ++q) { const auto p = corner(in[q]); cin += Eigen::Vector3f(p.x(), p.y(), p.z()); }
      for (int q = 0; q < no; ++q) { const auto p = corner(out[q]); cout += Eigen::Vector3f(p.x(), p.y(), p.z()); }
      const Eigen::Vector3f outward = cout / static_cast<float>(no) - cin / static_cast<float>(ni);
      auto emit = [&](int a, int b, int c) {
        const Eigen::Vector3f n = (mesh.vertices[b] - mesh.vertices[a]).cross(mesh.vertices[c] - mesh.vertices[a]);
        if (n.dot(outward) < 0) std::swap(b, c);
        mesh.triangles.push_back({a, b, c});
      };
      if (ni == 1 || no == 1) {
        const bool single_in = ni == 1;
        const int s = single_in ? in[0] : out[0];
        const auto& others = single_in ? out : in;
        emit(edge(s, others[0]), edge(s, others[1]), edge(s, others[2]));
      } else {
        // Quad between the two inside and two outside corners.
        const int a = edge(in[0], out[0]), b = edge(in[0], out[1]), c = edge(in[1], out[1]), d = edge(in[1], out[0]);
        emit(a, b, c);
        emit(a, c, d);
      }
    }
  }
  return mesh;
}

Mesh extract_iso_surface(const ScalarGrid& grid, float iso) {
  const GridSpec& s = grid.spec;
  std::vector<std::int64_t> cells;
  for (int k = 0; k + 1 < s.nz; ++k)
    for (int j = 0; j + 1 < s.ny; ++j)
      for (int i = 0; i + 1 < s.nx; ++i) cells.push_back(s.index(i, j, k));
  return extract_iso_surface(s, cells, [&](int i, int j, int k) { return grid.at(i, j, k); }, iso);
}

}  // namespace tt::geometry
