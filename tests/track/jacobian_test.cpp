// Analytic derivatives of FK, LBS and projection against central differences.
#include <gtest/gtest.h>

#include <random>

#include "core/track/capsule_figure.hpp"
#include "core/track/pose_jacobian.hpp"

using namespace tt;
using namespace tt::track;

TEST(PoseJacobian, SkinnedVerticesAndProjectionMatchFiniteDifferences) {
  const body::SkinnedModel fig = capsule_figure(0.05);
  const auto& s = fig.skeleton;
  std::vector<Eigen::Matrix4d> rest_inv;
  for (const auto& M : body::forward_kinematics(s, s.zero_pose())) rest_inv.push_back(M.inverse());
  Eigen::VectorXd th = wobble_poses(s, 5, 10.0)[2];
  th[s.dof_offset(s.bone_index("radius_l"))] = 35;
  const PoseDerivatives d = pose_derivatives(s, th, rest_inv);
  // FK agrees with body::forward_kinematics.
  const auto M = body::forward_kinematics(s, th);
  for (int b = 0; b < s.bone_count(); ++b) EXPECT_LT((M[b] - d.M[b]).norm(), 1e-12);
  TrackInput rig = capsule_rig(1, 320, 240, 0, true);
  const capture::Projector proj(rig.camera(1), rig.camera_from_table(1, 0));
  auto pix = [&](const Eigen::VectorXd& p, size_t k) {
    const auto H = body::skinning_transforms(s, body::forward_kinematics(s, p));
    const auto v = body::skin_vertices({fig.rest.vertices[k]}, [&] {
      body::SkinWeights w;
      w.bone = {fig.weights.bone[k]};
      w.weight = {fig.weights.weight[k]};
      return w;
    }(), H)[0];
    Eigen::Vector2d uv;
    proj.project(v.cast<double>(), uv);
    return std::pair{v.cast<double>().eval(), uv};
  };
  std::mt19937 rng(3);
  const int D = s.dof_count();
  double worst = 0;
  for (int trial = 0; trial < 30; ++trial) {
    const size_t k = rng() % fig.rest.vertices.size();
    Eigen::Matrix<double, 3, Eigen::Dynamic> J(3, D);
    skinned_vertex_jacobian(d, fig.weights, k, fig.rest.vertices[k], J);
    const Eigen::Vector3d X = pix(th, k).first;
    const Eigen::Vector3d Xc = proj.P.leftCols<3>() * X + proj.P.col(3);
    const Eigen::Matrix<double, 2, Eigen::Dynamic> Ju = projection_jacobian(proj, Xc) * proj.P.leftCols<3>() * J;
    for (int i = 0; i < D; ++i) {
      const double h = s.dof_names()[i].find(".t") != std::string::npos ? 1e-3 : 1e-3;
      Eigen::VectorXd a = th, b = th;
      a[i] += h;
      b[i] -= h;
      const auto pa = pix(a, k), pb = pix(b, k);
      const Eigen::Vector3d num = (pa.first - pb.first) / (2 * h);
      const Eigen::Vector2d numu = (pa.second - pb.second) / (2 * h);
      // float vertices: tolerances relative to float precision of the skinned positions
      EXPECT_NEAR((num - J.col(i)).norm(), 0.0, 2e-3 * (1 + J.col(i).norm())) << "dof " << s.dof_names()[i];
      EXPECT_NEAR((numu - Ju.col(i)).norm(), 0.0, 2e-2 * (1 + Ju.col(i).norm())) << "dof " << s.dof_names()[i];
      worst = std::max(worst, (numu - Ju.col(i)).norm() / (1 + Ju.col(i).norm()));
    }
  }
  std::printf("worst relative pixel-Jacobian error %.2e\n", worst);
}
