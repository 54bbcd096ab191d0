#include "core/body/skinning.hpp"

#include <Eigen/Dense>

#include "core/util/parallel.hpp"

namespace tt::body {

float SkinWeights::of(size_t k, int b) const {
  for (int i = 0; i < kMaxInfluences; ++i)
    if (bone[k][i] == b) return weight[k][i];
  return 0.f;
}

std::vector<Eigen::Matrix4d> skinning_transforms(const Skeleton& s, const std::vector<Eigen::Matrix4d>& M) {
  const auto rest = forward_kinematics(s, s.zero_pose());
  std::vector<Eigen::Matrix4d> H(M.size());
  for (size_t b = 0; b < M.size(); ++b) H[b] = M[b] * rest[b].inverse();
  return H;
}

std::vector<geometry::Vec3f> skin_vertices(const std::vector<geometry::Vec3f>& rest, const SkinWeights& w,
                                           const std::vector<Eigen::Matrix4d>& H) {
  std::vector<Eigen::Matrix<float, 3, 4>> Hf(H.size());
  for (size_t b = 0; b < H.size(); ++b) Hf[b] = H[b].topRows<3>().cast<float>();
  std::vector<geometry::Vec3f> out(rest.size());
  const size_t n = rest.size();
  const size_t chunk = 4096;
  tt::parallel_for(0, (n + chunk - 1) / chunk, [&](size_t c) {
    const size_t end = std::min(n, (c + 1) * chunk);
    for (size_t k = c * chunk; k < end; ++k) {
      Eigen::Matrix<float, 3, 4> A = Eigen::Matrix<float, 3, 4>::Zero();
      for (int i = 0; i < kMaxInfluences; ++i) {
        const int b = w.bone[k][i];
        if (b >= 0 && w.weight[k][i] != 0.f) A += w.weight[k][i] * Hf[b];
      }
      out[k] = A.leftCols<3>() * rest[k] + A.col(3);
    }
  });
  return out;
}

geometry::Mesh pose_mesh(const SkinnedModel& model, const Eigen::VectorXd& theta) {
  geometry::Mesh m;
  m.triangles = model.rest.triangles;
  m.uvs = model.rest.uvs;
  m.colors = model.rest.colors;
  const auto H = skinning_transforms(model.skeleton, forward_kinematics(model.skeleton, theta));
  m.vertices = skin_vertices(model.rest.vertices, model.weights, H);
  m.normals = geometry::vertex_normals(m);
  return m;
}

std::vector<geometry::Vec3f> unpose_vertices(const Skeleton& s, const std::vector<geometry::Vec3f>& posed,
                                             const SkinWeights& w, const Eigen::VectorXd& theta_pose) {
  const auto H = skinning_transforms(s, forward_kinematics(s, theta_pose));
  std::vector<geometry::Vec3f> out(posed.size());
  tt::parallel_for(0, posed.size(), [&](size_t k) {
    Eigen::Matrix4d A = Eigen::Matrix4d::Zero();
    for (int i = 0; i < kMaxInfluences; ++i) {
      const int b = w.bone[k][i];
      if (b >= 0) A += static_cast<double>(w.weight[k][i]) * H[b];
    }
    const Eigen::Vector4d v(posed[k].x(), posed[k].y(), posed[k].z(), 1.0);
    const Eigen::Vector4d r = A.partialPivLu().solve(v);
    out[k] = (r.head<3>() / r.w()).cast<float>();
  });
  return out;
}

}  // namespace tt::body
