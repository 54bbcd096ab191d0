#include "core/calib/turntable.hpp"

#include <cmath>

#include <Eigen/Dense>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/util/error.hpp"

namespace tt::calib {

namespace {

constexpr double kDeg = M_PI / 180.0;

Eigen::Matrix4d pose_of(const cv::Mat& rvec, const cv::Mat& tvec) {
  cv::Mat R;
  cv::Rodrigues(rvec, R);
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) T(r, c) = R.at<double>(r, c);
    T(r, 3) = tvec.at<double>(r);
  }
  return T;
}

/// RMS distance in pixels between the corners and the board seen at pose T (board to camera).
double rms_at(const BoardView& v, const Intrinsics& cam, const Eigen::Matrix4d& T) {
  cv::Mat R(3, 3, CV_64F), t(3, 1, CV_64F), rvec;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) R.at<double>(r, c) = T(r, c);
    t.at<double>(r) = T(r, 3);
  }
  cv::Rodrigues(R, rvec);
  std::vector<cv::Point2f> p;
  cv::projectPoints(v.object, rvec, t, cam.K, cam.dist, p);
  double s = 0;
  for (size_t i = 0; i < p.size(); ++i) s += std::pow(cv::norm(p[i] - v.image[i]), 2);
  return std::sqrt(s / static_cast<double>(p.size()));
}

Eigen::Matrix3d about(const Eigen::Vector3d& axis, double deg) {
  return Eigen::AngleAxisd(deg * kDeg, axis).toRotationMatrix();
}

/// The rotation axis shared by the rotations R_t R_0^T: the direction that all of them leave
/// (nearly) unchanged, in the least-squares sense.
Eigen::Vector3d common_axis(const std::vector<Eigen::Matrix4d>& T) {
  Eigen::MatrixXd A(3 * (T.size() - 1), 3);
  const Eigen::Matrix3d R0 = T[0].topLeftCorner<3, 3>();
  for (size_t t = 1; t < T.size(); ++t)
    A.block<3, 3>(3 * (t - 1), 0) = T[t].topLeftCorner<3, 3>() * R0.transpose() - Eigen::Matrix3d::Identity();
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullV);
  return svd.matrixV().col(2).normalized();
}

/// The angle of a rotation about the unit axis a (exact for a rotation about a).
double angle_about(const Eigen::Matrix3d& R, const Eigen::Vector3d& a) {
  const Eigen::Vector3d v(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));
  return std::atan2(0.5 * v.dot(a), 0.5 * (R.trace() - 1.0)) / kDeg;
}

/// The point of the axis on the board's plane at frame 0: p_t = c + R_t (p_0 - c) for the board
/// origins p_t, with n . c = n . p_0.
Eigen::Vector3d axis_point(const std::vector<Eigen::Matrix4d>& T, const Eigen::Vector3d& a, const std::vector<double>& deg) {
  Eigen::MatrixXd A(3 * (T.size() - 1) + 1, 3);
  Eigen::VectorXd b(A.rows());
  const Eigen::Vector3d p0 = T[0].topRightCorner<3, 1>();
  for (size_t t = 1; t < T.size(); ++t) {
    const Eigen::Matrix3d R = about(a, deg[t]);
    A.block<3, 3>(3 * (t - 1), 0) = Eigen::Matrix3d::Identity() - R;
    b.segment<3>(3 * (t - 1)) = Eigen::Vector3d(T[t].topRightCorner<3, 1>()) - R * p0;
  }
  const Eigen::Vector3d n = T[0].block<3, 1>(0, 2);
  A.row(A.rows() - 1) = n.transpose();
  b(b.rows() - 1) = n.dot(p0);
  return A.colPivHouseholderQr().solve(b);
}

}  // namespace

Eigen::Matrix4d TurntableResult::table_to_world(size_t t) const {
  Eigen::Matrix4d M = Eigen::Matrix4d::Identity();
  M.topLeftCorner<3, 3>() = about(Eigen::Vector3d::UnitZ(), frames.at(t).angle_deg);
  return M;
}

TurntableResult calibrate_turntable(const std::vector<fs::path>& images, const BoardSpec& board, const Intrinsics& cam,
                                    const TurntableOptions& opt, const JobContext& ctx) {
  if (images.size() < 3) input_error("calibrate turntable: " + std::to_string(images.size()) + " images, at least 3 needed");
  TurntableResult r;
  std::vector<BoardView> views;
  std::vector<Eigen::Matrix4d> T;  // board to camera, per frame
  for (size_t i = 0; i < images.size(); ++i) {
    ctx.check_stop();
    ctx.report(0.9 * static_cast<double>(i) / images.size(), "calibrate", "board in " + images[i].filename().string());
    const cv::Mat img = cv::imread(images[i].string(), cv::IMREAD_GRAYSCALE);
    if (img.empty()) input_error(images[i].string() + ": cannot read image");
    std::string why;
    auto v = detect_board(img, board, &why);
    if (!v) input_error(images[i].string() + ": " + why + " (every frame must show the board)");
    cv::Mat rvec, tvec;
    cv::solvePnP(v->object, v->image, cam.K, cam.dist, rvec, tvec);
    T.push_back(pose_of(rvec, tvec));
    views.push_back(*v);
    r.frames.push_back({images[i].string(), 0, rms_at(*v, cam, T.back()), 0});
  }
  Eigen::Vector3d a = common_axis(T);
  const Eigen::Vector3d up = -T[0].block<3, 1>(0, 2);  // the board's z points into the table
  if (a.dot(up) < 0) a = -a;
  r.axis_camera = a;
  r.tilt_deg = std::acos(std::clamp(a.dot(up), -1.0, 1.0)) / kDeg;
  const Eigen::Matrix3d R0 = T[0].topLeftCorner<3, 3>();
  std::vector<double> deg;
  for (const auto& Tt : T) deg.push_back(angle_about(Tt.topLeftCorner<3, 3>() * R0.transpose(), a));
  double st = 0, tt = 0;
  for (size_t t = 0; t < deg.size(); ++t) {
    st += static_cast<double>(t) * deg[t];
    tt += static_cast<double>(t * t);
  }
  r.step_deg = st / tt;
  if (std::abs(deg.back()) < 1.0 && std::abs(r.step_deg) < 0.1) input_error("calibrate turntable: the table did not turn");
  if (opt.constant_step)
    for (size_t t = 0; t < deg.size(); ++t) deg[t] = r.step_deg * static_cast<double>(t);
  // The table frame at frame 0 in the camera: origin on the axis at the table top.
  const Eigen::Vector3d origin = axis_point(T, a, deg) - opt.board_thickness_m * a;
  const Eigen::Vector3d x = (R0.col(0) - R0.col(0).dot(a) * a).normalized();
  Eigen::Matrix4d cam_from_table = Eigen::Matrix4d::Identity();
  cam_from_table.block<3, 1>(0, 0) = x;
  cam_from_table.block<3, 1>(0, 1) = a.cross(x);
  cam_from_table.block<3, 1>(0, 2) = a;
  cam_from_table.block<3, 1>(0, 3) = origin;
  r.world_to_camera = cam_from_table;
  const Eigen::Matrix4d table_from_board = cam_from_table.inverse() * T[0];
  for (size_t t = 0; t < T.size(); ++t) {
    r.frames[t].angle_deg = deg[t];
    r.frames[t].model_rms_px = rms_at(views[t], cam, cam_from_table * r.table_to_world(t) * table_from_board);
  }
  ctx.report(1.0, "calibrate", "done");
  return r;
}

nlohmann::json turntable_json(const TurntableResult& r) {
  const auto rows = [](const Eigen::Matrix4d& M) {
    nlohmann::json j = nlohmann::json::array();
    for (int i = 0; i < 4; ++i) j.push_back({M(i, 0), M(i, 1), M(i, 2), M(i, 3)});
    return j;
  };
  nlohmann::json frames = nlohmann::json::array();
  for (size_t t = 0; t < r.frames.size(); ++t) {
    const auto& f = r.frames[t];
    frames.push_back({{"index", t}, {"table_to_world", rows(r.table_to_world(t))}, {"angle_deg", f.angle_deg},
                      {"pnp_rms_px", f.pnp_rms_px}, {"model_rms_px", f.model_rms_px}, {"image", f.image}});
  }
  return {{"world_to_camera", rows(r.world_to_camera)},
          {"axis_camera", {r.axis_camera.x(), r.axis_camera.y(), r.axis_camera.z()}},
          {"step_deg", r.step_deg},
          {"tilt_deg", r.tilt_deg},
          {"frames", frames}};
}

}  // namespace tt::calib
