#include "core/body/limb_proxy.hpp"

#include <algorithm>
#include <cmath>

#include "core/geometry/closest_point.hpp"

namespace tt::body {

namespace {

using geometry::Vec3f;

bool extended_leaf(const Skeleton& s, int b, const LimbProxyOptions& opt) {
  if (!s.children(b).empty()) return false;
  const std::string& name = s.bones[static_cast<size_t>(b)].name;
  return std::any_of(opt.extended_leaves.begin(), opt.extended_leaves.end(),
                     [&](const std::string& prefix) { return name.rfind(prefix, 0) == 0; });
}

/// A closed capsule from a (radius ra) to b (radius rb): hemispherical caps, rings every ~2 cm.
geometry::Mesh capsule_mesh(const Vec3f& a, const Vec3f& b, float ra, float rb) {
  const int around = 12, cap_rings = 3;
  const Vec3f w = (b - a).normalized();
  const Vec3f u = (std::abs(w.x()) < 0.9f ? Vec3f::UnitX() : Vec3f::UnitY()).cross(w).normalized();
  const Vec3f v = w.cross(u);
  struct Ring {
    Vec3f c;
    float r;
  };
  std::vector<Ring> rings;
  const float half_pi = 1.5707963f;
  for (int k = cap_rings; k >= 1; --k) {  // from near the pole at a down to the equator
    const float phi = half_pi * static_cast<float>(k) / (cap_rings + 1);
    rings.push_back({a - ra * std::sin(phi) * w, ra * std::cos(phi)});
  }
  const int along = std::max(2, static_cast<int>(std::ceil((b - a).norm() / 0.02f)));
  for (int j = 0; j <= along; ++j) {
    const float f = static_cast<float>(j) / along;
    rings.push_back({a + f * (b - a), ra + f * (rb - ra)});
  }
  for (int k = 1; k <= cap_rings; ++k) {
    const float phi = half_pi * static_cast<float>(k) / (cap_rings + 1);
    rings.push_back({b + rb * std::sin(phi) * w, rb * std::cos(phi)});
  }
  geometry::Mesh m;
  m.vertices.push_back(a - ra * w);
  for (const Ring& g : rings)
    for (int i = 0; i < around; ++i) {
      const float t = 6.2831853f * static_cast<float>(i) / around;
      m.vertices.push_back(g.c + g.r * (std::cos(t) * u + std::sin(t) * v));
    }
  m.vertices.push_back(b + rb * w);
  const int top = static_cast<int>(m.vertices.size()) - 1;
  auto at = [&](size_t ring, int i) { return 1 + static_cast<int>(ring) * around + (i % around); };
  for (int i = 0; i < around; ++i) {
    m.triangles.push_back({0, at(0, i + 1), at(0, i)});
    for (size_t g = 0; g + 1 < rings.size(); ++g) {
      m.triangles.push_back({at(g, i), at(g, i + 1), at(g + 1, i + 1)});
      m.triangles.push_back({at(g, i), at(g + 1, i + 1), at(g + 1, i)});
    }
    m.triangles.push_back({top, at(rings.size() - 1, i), at(rings.size() - 1, i + 1)});
  }
  return m;
}

double proxy_radius(double length, const LimbProxyOptions& opt) {
  return std::clamp(opt.radius_fraction * length, opt.min_radius_m, opt.max_radius_m);
}

}  // namespace

std::vector<LimbProxy> missing_limbs(const SkinnedModel& model, const Eigen::VectorXd& theta, const LimbProxyOptions& opt) {
  std::vector<LimbProxy> out;
  if (model.rest.triangles.empty()) return out;
  const Skeleton& s = model.skeleton;
  const auto M = forward_kinematics(s, theta);
  const geometry::Mesh posed = pose_mesh(model, theta);
  const geometry::TriangleTree tree(posed);
  for (int b = 0; b < s.bone_count(); ++b) {
    const Eigen::Vector3d tip = s.bones[static_cast<size_t>(b)].tip;
    const double len = tip.norm();
    if (len < opt.min_length_m || s.bones[static_cast<size_t>(b)].parent < 0) continue;
    const double end = extended_leaf(s, b, opt) ? opt.leaf_extension : 1.0;
    const double r = proxy_radius(len, opt);
    for (int i = 0; i < opt.samples; ++i) {
      const double f = end * (i + 0.5) / opt.samples;
      const Vec3f p = (M[static_cast<size_t>(b)] * (f * tip).homogeneous()).head<3>().cast<float>();
      if (tree.winding_number(p) > 0 || tree.distance(p) < 0.5 * r) continue;
      out.push_back({b, std::max(0.0, f - 0.5 * end / opt.samples), r});
      break;
    }
  }
  return out;
}

SkinnedModel with_limb_proxies(const SkinnedModel& model, const std::vector<LimbProxy>& proxies,
                               const LimbProxyOptions& opt) {
  if (proxies.empty()) return model;
  SkinnedModel m = model;
  const Skeleton& s = m.skeleton;
  const auto M = forward_kinematics(s, s.zero_pose());
  const bool normals = m.rest.normals.size() == m.rest.vertices.size() && !m.rest.vertices.empty();
  const bool colours = m.rest.colors.size() == m.rest.vertices.size() && !m.rest.vertices.empty();
  const bool uvs = m.rest.uvs.size() == m.rest.vertices.size() && !m.rest.vertices.empty();
  for (const LimbProxy& p : proxies) {
    const Eigen::Vector3d tip = s.bones[static_cast<size_t>(p.bone)].tip;
    const bool leaf = extended_leaf(s, p.bone, opt);
    const double end = leaf ? opt.leaf_extension : 1.0;
    auto point = [&](double f) { return (M[static_cast<size_t>(p.bone)] * (f * tip).homogeneous()).head<3>().cast<float>(); };
    const auto r = static_cast<float>(p.radius_m);
    const geometry::Mesh c = capsule_mesh(point(p.from), point(end), r, leaf ? r * static_cast<float>(opt.leaf_tip_taper) : r);
    const int base = static_cast<int>(m.rest.vertices.size());
    m.rest.vertices.insert(m.rest.vertices.end(), c.vertices.begin(), c.vertices.end());
    for (const auto& t : c.triangles) m.rest.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
    if (normals) {
      const auto n = geometry::vertex_normals(c);
      m.rest.normals.insert(m.rest.normals.end(), n.begin(), n.end());
    }
    if (colours) m.rest.colors.resize(m.rest.vertices.size(), {128, 128, 128});
    if (uvs) m.rest.uvs.resize(m.rest.vertices.size(), geometry::Vec2f::Zero());
    for (size_t k = 0; k < c.vertices.size(); ++k) {
      m.weights.bone.push_back({p.bone, -1, -1, -1});
      m.weights.weight.push_back({1.f, 0.f, 0.f, 0.f});
    }
  }
  return m;
}

std::vector<std::string> proxy_bone_names(const Skeleton& s, const std::vector<LimbProxy>& proxies) {
  std::vector<std::string> names;
  for (const auto& p : proxies) names.push_back(s.bones[static_cast<size_t>(p.bone)].name);
  return names;
}

}  // namespace tt::body
