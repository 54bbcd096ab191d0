#include "core/body/placement_check.hpp"

#include <cmath>
#include <cstdint>

#include <Eigen/Geometry>

namespace tt::body {

double share_outside_silhouettes(const Skeleton& s, const Eigen::VectorXd& pose, const capture::Capture& cap,
                                 const std::vector<cv::Mat>& masks, int t) {
  constexpr int kSamplesPerBone = 8;
  const auto M = forward_kinematics(s, pose);
  const auto tips = tip_positions(s, M);
  long outside = 0, total = 0;
  for (size_t c = 0; c < masks.size() && c < cap.cameras.size(); ++c) {
    const cv::Mat& mask = masks[c];
    if (mask.empty()) continue;
    const Eigen::Matrix4d T = cap.camera_from_table(static_cast<int>(c), t);
    for (int b = 0; b < s.bone_count(); ++b) {
      const Eigen::Vector3d a = M[static_cast<size_t>(b)].topRightCorner<3, 1>(), e = tips[static_cast<size_t>(b)];
      if ((e - a).norm() < 1e-6) continue;
      for (int k = 0; k <= kSamplesPerBone; ++k) {
        const Eigen::Vector3d X = a + (e - a) * (static_cast<double>(k) / kSamplesPerBone);
        Eigen::Vector2d uv;
        ++total;
        const bool seen = capture::project_camera_point(cap.cameras[c], (T * X.homogeneous()).head<3>(), uv);
        const int u = static_cast<int>(std::lround(uv.x())), v = static_cast<int>(std::lround(uv.y()));
        if (!seen || u < 0 || v < 0 || u >= mask.cols || v >= mask.rows || mask.at<std::uint8_t>(v, u) < 128) ++outside;
      }
    }
  }
  return total ? static_cast<double>(outside) / static_cast<double>(total) : 0.0;
}

}  // namespace tt::body
