#include "core/synth/mannequin.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

#include "core/body/default_skeleton.hpp"
#include "core/body/skinning.hpp"
#include "core/geometry/iso_surface.hpp"
#include "core/util/error.hpp"
#include "core/util/parallel.hpp"

namespace tt::synth {

namespace {

using Eigen::Vector3f;

enum class Region { kSkin, kShirt, kTrousers, kShoes, kHead };

/// One body part: a tapered capsule (a -> b, radii ra -> rb) or an ellipsoid (centre c, axes
/// the rows of R, semi-axes e). d() is a distance estimate, exact on the zero set.
struct Part {
  bool ellipsoid = false;
  Vector3f a = Vector3f::Zero(), b = Vector3f::Zero();
  float ra = 0, rb = 0;
  Vector3f c = Vector3f::Zero();
  Eigen::Matrix3f R = Eigen::Matrix3f::Identity();
  Vector3f e = Vector3f::Ones();
  int bone = 0;
  Region region = Region::kSkin;

  float d(const Vector3f& p) const {
    if (ellipsoid) {
      const Vector3f q = R * (p - c);
      const float k0 = q.cwiseQuotient(e).norm();
      const float k1 = q.cwiseQuotient(e.cwiseProduct(e)).norm();
      if (k1 < 1e-12f) return -e.minCoeff();
      return k0 * (k0 - 1.f) / k1;  // f / |grad f| for f = |q/e| - 1
    }
    const Vector3f ab = b - a;
    const float t = std::clamp((p - a).dot(ab) / std::max(ab.squaredNorm(), 1e-12f), 0.f, 1.f);
    return (p - (a + t * ab)).norm() - (ra + t * (rb - ra));
  }
  void extend(geometry::Box3& box) const {
    if (ellipsoid) {
      const float r = e.maxCoeff();
      box.extend(c - Vector3f::Constant(r));
      box.extend(c + Vector3f::Constant(r));
    } else {
      const float r = std::max(ra, rb);
      for (const Vector3f& q : {a, b}) {
        box.extend(q - Vector3f::Constant(r));
        box.extend(q + Vector3f::Constant(r));
      }
    }
  }
};

/// Polynomial smooth minimum (blend radius k).
float smin(float x, float y, float k) {
  const float h = std::max(k - std::abs(x - y), 0.f) / k;
  return std::min(x, y) - h * h * k * 0.25f;
}

struct Body {
  std::vector<Part> parts;
  float blend = 0.03f;
  float field(const Vector3f& p) const {
    float f = parts[0].d(p);
    for (size_t i = 1; i < parts.size(); ++i) f = smin(f, parts[i].d(p), blend);
    return std::max(f, -p.z());  // flat soles on the table
  }
};

// ------------------------------------------------------------------ procedural colour
std::uint32_t hash3(int x, int y, int z) {
  std::uint32_t h = static_cast<std::uint32_t>(x) * 73856093u ^ static_cast<std::uint32_t>(y) * 19349663u ^
                    static_cast<std::uint32_t>(z) * 83492791u;
  h ^= h >> 13;
  h *= 0x5bd1e995u;
  h ^= h >> 15;
  return h;
}
float lattice(int x, int y, int z) { return static_cast<float>(hash3(x, y, z) & 0xffffu) / 65535.f; }

/// Smooth value noise in [0, 1] with features of about `cell` metres.
float value_noise(const Vector3f& p, float cell) {
  const Vector3f q = p / cell;
  const int x0 = static_cast<int>(std::floor(q.x())), y0 = static_cast<int>(std::floor(q.y())),
            z0 = static_cast<int>(std::floor(q.z()));
  auto fade = [](float t) { return t * t * (3.f - 2.f * t); };
  const float fx = fade(q.x() - x0), fy = fade(q.y() - y0), fz = fade(q.z() - z0);
  float v = 0;
  for (int c = 0; c < 8; ++c) {
    const int dx = c & 1, dy = (c >> 1) & 1, dz = (c >> 2) & 1;
    const float w = (dx ? fx : 1 - fx) * (dy ? fy : 1 - fy) * (dz ? fz : 1 - fz);
    v += w * lattice(x0 + dx, y0 + dy, z0 + dz);
  }
  return v;
}

struct Outfit {
  Vector3f head_centre, up, left, forward;
  float head_up = 0.1f, head_fwd = 0.1f, scale = 1.f;

  std::array<std::uint8_t, 3> colour(Region r, const Vector3f& p) const {
    Vector3f c = Vector3f(226, 176, 142);
    const float n = value_noise(p, 0.035f * scale) - 0.5f;  // fine mottling everywhere
    switch (r) {
      case Region::kShirt: {
        const float stripe = std::fmod(std::abs(p.dot(up)) / (0.07f * scale), 1.f);
        c = stripe < 0.32f ? Vector3f(236, 188, 64) : Vector3f(186, 52, 44);
        if (value_noise(p + Vector3f(3, 7, 1), 0.09f * scale) > 0.72f) c = Vector3f(245, 240, 225);  // patches
        break;
      }
      case Region::kTrousers: {
        const float cell = 0.06f * scale;
        const int parity = static_cast<int>(std::floor(p.x() / cell) + std::floor(p.y() / cell) +
                                            std::floor(p.z() / cell)) & 1;
        c = parity ? Vector3f(92, 96, 70) : Vector3f(148, 140, 96);
        break;
      }
      case Region::kShoes: c = Vector3f(52, 44, 40); break;
      case Region::kSkin: c = Vector3f(226, 176, 142); break;
      case Region::kHead: {
        const Vector3f q = p - head_centre;
        const float u = q.dot(up) / head_up, f = q.dot(forward) / head_fwd;
        c = Vector3f(226, 176, 142);
        if (u > 0.25f || (f < -0.2f && u > -0.55f)) c = Vector3f(78, 50, 32);  // hair
        for (float side : {-1.f, 1.f}) {  // eyes and mouth give the face a front
          const Vector3f eye = head_centre + 0.85f * head_fwd * forward + 0.05f * head_up * up +
                               side * 0.032f * scale * left;
          if ((p - eye).norm() < 0.014f * scale) c = Vector3f(40, 30, 30);
        }
        const Vector3f mouth = head_centre + 0.8f * head_fwd * forward - 0.45f * head_up * up;
        if ((p - mouth).norm() < 0.018f * scale && std::abs((p - mouth).dot(up)) < 0.006f * scale)
          c = Vector3f(150, 60, 60);
        break;
      }
    }
    c *= 1.f + 0.28f * n;
    std::array<std::uint8_t, 3> out;
    for (int k = 0; k < 3; ++k) out[k] = static_cast<std::uint8_t>(std::clamp(c[k], 0.f, 255.f));
    return out;
  }
};

// ------------------------------------------------------------------ the body plan
struct Plan {
  Body body;
  Outfit outfit;
};

Plan plan_body(const body::Skeleton& s, const Eigen::VectorXd& theta, const MannequinOptions& o) {
  const auto M = body::forward_kinematics(s, theta);
  auto need = [&](BoneRole role, int side, const char* what) {
    const int b = find_bone(s, role, side);
    if (b < 0) input_error(std::string("mannequin: the skeleton has no ") + what + " bone");
    return b;
  };
  auto J = [&](int b) { return Vector3f(M[b].topRightCorner<3, 1>().cast<float>()); };
  auto T = [&](int b) {
    return Vector3f((M[b].topLeftCorner<3, 3>() * s.bones[b].tip + M[b].topRightCorner<3, 1>()).cast<float>());
  };
  const int root = need(BoneRole::kRoot, 0, "root");
  const int thorax = find_bone(s, BoneRole::kThorax, 0) >= 0 ? find_bone(s, BoneRole::kThorax, 0)
                                                             : need(BoneRole::kBack, 0, "back or thorax");
  const int back = find_bone(s, BoneRole::kBack, 0) >= 0 ? find_bone(s, BoneRole::kBack, 0) : thorax;
  const int neck = need(BoneRole::kNeck, 0, "neck");
  const int head = need(BoneRole::kHead, 0, "head");
  const BodyAxes ax = body_axes(s, theta);
  const Vector3f up = ax.up.cast<float>(), left = ax.left.cast<float>(), fwd = ax.forward.cast<float>();
  Eigen::Matrix3f torso_frame;  // rows: left, forward, up
  torso_frame.row(0) = left;
  torso_frame.row(1) = fwd;
  torso_frame.row(2) = up;

  const int femur_l = need(BoneRole::kFemur, 1, "left femur"), femur_r = need(BoneRole::kFemur, -1, "right femur");
  const int hum_l = need(BoneRole::kHumerus, 1, "left humerus"), hum_r = need(BoneRole::kHumerus, -1, "right humerus");
  const Vector3f hip = 0.5f * (J(femur_l) + J(femur_r));
  const Vector3f shoulder = 0.5f * (J(hum_l) + J(hum_r));
  const Vector3f neck_base = J(neck);
  const float scale = std::max(0.3f, hip.z() / 0.9f);  // a 1.75 m adult has hips about 0.9 m up
  const float S = scale;
  const float torso_h = std::max(0.2f * S, (neck_base - hip).dot(up));

  Plan plan;
  Body& B = plan.body;
  B.blend = static_cast<float>(o.blend_m) * S;
  auto ellipsoid = [&](const Vector3f& c, const Eigen::Matrix3f& R, const Vector3f& e, int bone, Region r) {
    Part p;
    p.ellipsoid = true;
    p.c = c;
    p.R = R;
    p.e = e;
    p.bone = bone;
    p.region = r;
    B.parts.push_back(p);
  };
  auto capsule = [&](const Vector3f& a, const Vector3f& b, float ra, float rb, int bone, Region r) {
    Part p;
    p.a = a;
    p.b = b;
    p.ra = ra;
    p.rb = rb;
    p.bone = bone;
    p.region = r;
    B.parts.push_back(p);
  };

  // Torso: pelvis, abdomen, chest, shoulders.
  ellipsoid(hip + 0.06f * S * up, torso_frame, Vector3f(0.165f, 0.105f, 0.12f) * S, root, Region::kTrousers);
  ellipsoid(hip + 0.40f * torso_h * up, torso_frame, Vector3f(0.14f, 0.095f, 0.17f) * S, back, Region::kShirt);
  const Vector3f chest_c = shoulder - 0.15f * S * up;
  ellipsoid(chest_c, torso_frame, Vector3f(0.17f, 0.105f, 0.175f) * S, thorax, Region::kShirt);
  for (int side : {1, -1}) {
    const int hum = side > 0 ? hum_l : hum_r;
    const int cl = find_bone(s, BoneRole::kClavicle, side);
    capsule(neck_base - 0.03f * S * up, J(hum), 0.055f * S, 0.05f * S, cl >= 0 ? cl : thorax, Region::kShirt);
  }
  // Neck and head.
  const Vector3f head_base = J(head);
  Vector3f head_dir = T(head) - head_base;
  head_dir = head_dir.norm() > 0.02f ? head_dir.normalized() : up;
  capsule(neck_base, head_base + 0.02f * S * head_dir, 0.052f * S, 0.048f * S, neck, Region::kSkin);
  const Vector3f head_c = head_base + 0.085f * S * head_dir + 0.01f * S * fwd;
  const Vector3f head_e = Vector3f(0.074f, 0.094f, 0.112f) * S;
  ellipsoid(head_c, torso_frame, head_e, head, Region::kHead);
  plan.outfit.head_centre = head_c;
  plan.outfit.head_up = head_e.z();
  plan.outfit.head_fwd = head_e.y();
  plan.outfit.up = up;
  plan.outfit.left = left;
  plan.outfit.forward = fwd;
  plan.outfit.scale = S;

  for (int side : {1, -1}) {
    // Arm: upper arm, forearm, hand (flat ellipsoid beyond the wrist, palm towards the body).
    const int hum = side > 0 ? hum_l : hum_r;
    const int rad = need(BoneRole::kRadius, side, side > 0 ? "left radius" : "right radius");
    const Vector3f elbow = J(rad), wrist = T(rad);
    capsule(J(hum), elbow, 0.052f * S, 0.04f * S, hum, Region::kShirt);
    capsule(elbow, wrist, 0.039f * S, 0.029f * S, rad, Region::kSkin);
    const Vector3f along = (wrist - elbow).normalized();
    Vector3f thick = left - left.dot(along) * along;
    thick = thick.norm() > 1e-3f ? thick.normalized() : fwd;
    Eigen::Matrix3f hand_frame;
    hand_frame.row(0) = along;
    hand_frame.row(1) = thick;
    hand_frame.row(2) = along.cross(thick);
    const int hand = find_bone(s, BoneRole::kHand, side);
    ellipsoid(wrist + 0.075f * S * along, hand_frame, Vector3f(0.09f, 0.024f, 0.047f) * S, hand >= 0 ? hand : rad,
              Region::kSkin);
    // Leg: thigh, shin, foot (cut flat at z = 0 by the field).
    const int fem = side > 0 ? femur_l : femur_r;
    const int tib = need(BoneRole::kTibia, side, side > 0 ? "left tibia" : "right tibia");
    const int foot = need(BoneRole::kFoot, side, side > 0 ? "left foot" : "right foot");
    const Vector3f knee = J(tib), ankle = J(foot);
    capsule(J(fem) + 0.02f * S * up, knee, 0.088f * S, 0.056f * S, fem, Region::kTrousers);
    capsule(knee, ankle, 0.054f * S, 0.037f * S, tib, Region::kTrousers);
    Vector3f toe_dir = T(foot) - ankle;
    toe_dir -= toe_dir.dot(up) * up;
    toe_dir = toe_dir.norm() > 0.02f * S ? toe_dir.normalized() : fwd;
    const Vector3f sole = Vector3f(ankle.x(), ankle.y(), 0.f);
    Eigen::Matrix3f foot_frame;
    foot_frame.row(0) = toe_dir;
    foot_frame.row(1) = up.cross(toe_dir);
    foot_frame.row(2) = up;
    const Vector3f foot_c = sole + 0.055f * S * toe_dir + 0.022f * S * up;
    ellipsoid(foot_c, foot_frame, Vector3f(0.125f, 0.05f, 0.05f) * S, foot, Region::kShoes);
    capsule(ankle, foot_c + 0.01f * S * up, 0.036f * S, 0.036f * S, foot, Region::kShoes);
  }
  return plan;
}

/// Meshes the zero set of the body field on a grid of step `voxel`.
geometry::Mesh mesh_body(const Body& B, float voxel) {
  geometry::Box3 box;
  for (const Part& p : B.parts) p.extend(box);
  box.lo.z() = std::max(box.lo.z(), -2.f * voxel);
  geometry::GridSpec g;
  g.voxel = voxel;
  // Half a voxel off z = 0 so that no grid point lies exactly on the soles' plane.
  const float z0 = -0.5f * voxel - voxel * std::ceil((-box.lo.z()) / voxel + 1.f);
  g.origin = Vector3f(box.lo.x() - 2 * voxel, box.lo.y() - 2 * voxel, z0);
  g.nx = static_cast<int>(std::ceil((box.hi.x() - g.origin.x()) / voxel)) + 3;
  g.ny = static_cast<int>(std::ceil((box.hi.y() - g.origin.y()) / voxel)) + 3;
  g.nz = static_cast<int>(std::ceil((box.hi.z() - g.origin.z()) / voxel)) + 3;
  geometry::ScalarGrid grid;
  grid.spec = g;
  grid.values.resize(static_cast<size_t>(g.nx) * g.ny * g.nz);
  tt::parallel_for(0, static_cast<size_t>(g.nz), [&](size_t k) {
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i)
        grid.values[static_cast<size_t>(g.index(i, j, static_cast<int>(k)))] =
            B.field(g.point(i, j, static_cast<int>(k)));
  });
  std::vector<std::int64_t> cells;
  for (int k = 0; k + 1 < g.nz; ++k)
    for (int j = 0; j + 1 < g.ny; ++j)
      for (int i = 0; i + 1 < g.nx; ++i) {
        bool in = false, out = false;
        for (int c = 0; c < 8; ++c) (grid.at(i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1)) < 0 ? in : out) = true;
        if (in && out) cells.push_back(g.index(i, j, k));
      }
  geometry::Mesh m =
      geometry::extract_iso_surface(g, cells, [&](int i, int j, int k) { return grid.at(i, j, k); });
  return geometry::largest_component(m);
}

}  // namespace

Subject build_mannequin(const body::Skeleton& skeleton, const MannequinOptions& o) {
  skeleton.validate("mannequin skeleton");
  Subject subj;
  subj.name = "mannequin";
  subj.base_pose = base_pose(skeleton, o.pose);
  const Plan plan = plan_body(skeleton, subj.base_pose, o);
  const geometry::Mesh posed = mesh_body(plan.body, static_cast<float>(o.voxel_m));
  if (posed.triangles.empty()) input_error("mannequin: the body field has no surface (skeleton too small?)");

  // Weights: softmax over the parts' distances, summed per bone; colours from the part the
  // vertex is deepest in. Both computed in the A-pose, where the parts were placed.
  const size_t n = posed.vertices.size();
  const float soft = static_cast<float>(o.weight_softness_m) * std::max(0.3f, plan.outfit.scale);
  body::SkinWeights w;
  w.bone.resize(n);
  w.weight.resize(n);
  std::vector<std::array<std::uint8_t, 3>> colours(n);
  const int nb = skeleton.bone_count();
  tt::parallel_for(0, n, [&](size_t v) {
    const Vector3f& p = posed.vertices[v];
    std::vector<float> d(plan.body.parts.size());
    float dmin = 1e30f;
    size_t deepest = 0;
    for (size_t i = 0; i < d.size(); ++i) {
      d[i] = plan.body.parts[i].d(p);
      if (d[i] < dmin) {
        dmin = d[i];
        deepest = i;
      }
    }
    std::vector<double> per_bone(static_cast<size_t>(nb), 0.0);
    for (size_t i = 0; i < d.size(); ++i) per_bone[plan.body.parts[i].bone] += std::exp(-(d[i] - dmin) / soft);
    std::array<int, body::kMaxInfluences> bi;
    std::array<float, body::kMaxInfluences> bw;
    bi.fill(-1);
    bw.fill(0.f);
    for (int slot = 0; slot < body::kMaxInfluences; ++slot) {
      int best = -1;
      for (int b = 0; b < nb; ++b)
        if (per_bone[b] > 0 && (best < 0 || per_bone[b] > per_bone[best])) best = b;
      if (best < 0) break;
      bi[slot] = best;
      bw[slot] = static_cast<float>(per_bone[best]);
      per_bone[best] = 0;
    }
    float sum = 0;
    for (int slot = 0; slot < body::kMaxInfluences; ++slot) {
      if (bw[slot] < 0.01f * bw[0]) {
        bi[slot] = -1;
        bw[slot] = 0.f;
      }
      sum += bw[slot];
    }
    for (float& x : bw) x /= sum;
    w.bone[v] = bi;
    w.weight[v] = bw;
    colours[v] = plan.outfit.colour(plan.body.parts[deepest].region, p);
  });

  subj.model.skeleton = skeleton;
  subj.model.weights = std::move(w);
  subj.model.rest.triangles = posed.triangles;
  subj.model.rest.colors = std::move(colours);
  // Rest shape: the inverse of Eq. 2 at the base pose.
  subj.model.rest.vertices = body::unpose_vertices(skeleton, posed.vertices, subj.model.weights, subj.base_pose);
  subj.model.rest.normals = geometry::vertex_normals(subj.model.rest);
  return subj;
}

const Subject& mannequin() {
  static const Subject s = build_mannequin(body::default_skeleton());
  return s;
}

void paint_by_roles(body::SkinnedModel& m) {
  const std::vector<RoleOf> roles = bone_roles(m.skeleton);
  const auto M = body::forward_kinematics(m.skeleton, m.skeleton.zero_pose());
  const BodyAxes ax = body_axes(m.skeleton, m.skeleton.zero_pose());
  Outfit outfit;
  outfit.up = ax.up.cast<float>();
  outfit.left = ax.left.cast<float>();
  outfit.forward = ax.forward.cast<float>();
  const geometry::Box3 box = geometry::bounding_box(m.rest.vertices);
  outfit.scale = std::max(0.3f, box.size().z() / 1.75f);
  const int head = find_bone(m.skeleton, BoneRole::kHead, 0);
  // The head's ellipsoid from the vertices it carries most.
  geometry::Box3 head_box;
  for (size_t v = 0; v < m.rest.vertices.size(); ++v)
    if (head >= 0 && m.weights.bone[v][0] == head) head_box.extend(m.rest.vertices[v]);
  if (head_box.valid()) {
    outfit.head_centre = head_box.center();
    outfit.head_up = std::max(0.02f, 0.5f * head_box.size().dot(outfit.up.cwiseAbs()));
    outfit.head_fwd = std::max(0.02f, 0.5f * head_box.size().dot(outfit.forward.cwiseAbs()));
  } else if (head >= 0) {
    outfit.head_centre = M[head].topRightCorner<3, 1>().cast<float>();
  }
  m.rest.colors.resize(m.rest.vertices.size());
  for (size_t v = 0; v < m.rest.vertices.size(); ++v) {
    const int b = m.weights.bone[v][0];
    Region r = Region::kSkin;
    switch (b >= 0 ? roles[b].role : BoneRole::kOther) {
      case BoneRole::kBack:
      case BoneRole::kThorax:
      case BoneRole::kClavicle:
      case BoneRole::kHumerus: r = Region::kShirt; break;
      case BoneRole::kRoot:
      case BoneRole::kFemur:
      case BoneRole::kTibia: r = Region::kTrousers; break;
      case BoneRole::kFoot:
      case BoneRole::kToes: r = Region::kShoes; break;
      case BoneRole::kHead: r = head_box.valid() ? Region::kHead : Region::kSkin; break;
      default: r = Region::kSkin;
    }
    m.rest.colors[v] = outfit.colour(r, m.rest.vertices[v]);
  }
}

}  // namespace tt::synth
