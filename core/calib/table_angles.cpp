#include "core/calib/table_angles.hpp"

#include <cmath>
#include <cstdio>
#include <optional>

#include <Eigen/Geometry>
#include <opencv2/calib3d.hpp>

#include "core/util/error.hpp"

namespace tt::calib {

namespace {

struct Sighting {
  int frame = 0;
  double angle_deg = 0;  // the turn from the reference frame, unwrapped
  double rms_px = 0;
};

// The board's rotation (board to camera) and its reprojection RMS, or nullopt without a board.
std::optional<std::pair<Eigen::Matrix3d, double>> board_rotation(const cv::Mat& image, const capture::Camera& cam,
                                                                 const BoardSpec& board) {
  const auto v = detect_board(image, board);
  if (!v) return std::nullopt;
  cv::Mat K(3, 3, CV_64F), dist(1, static_cast<int>(cam.distortion.size()), CV_64F), rvec, tvec;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) K.at<double>(r, c) = cam.K(r, c);
  for (size_t i = 0; i < cam.distortion.size(); ++i) dist.at<double>(0, static_cast<int>(i)) = cam.distortion[i];
  cv::solvePnP(v->object, v->image, K, cam.distortion.empty() ? cv::Mat() : dist, rvec, tvec);
  std::vector<cv::Point2f> back;
  cv::projectPoints(v->object, rvec, tvec, K, cam.distortion.empty() ? cv::Mat() : dist, back);
  double ss = 0;
  for (size_t i = 0; i < back.size(); ++i) ss += std::pow(cv::norm(back[i] - v->image[i]), 2);
  cv::Mat R;
  cv::Rodrigues(rvec, R);
  Eigen::Matrix3d out;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out(r, c) = R.at<double>(r, c);
  return std::make_pair(out, std::sqrt(ss / static_cast<double>(std::max<size_t>(back.size(), 1))));
}

std::string fmt_deg(double d) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", d);
  return b;
}

}  // namespace

double signed_angle_about(const Eigen::Matrix3d& R, const Eigen::Vector3d& axis) {
  const Eigen::AngleAxisd aa(R);
  const double deg = aa.angle() * 180.0 / M_PI;
  return aa.axis().dot(axis) < 0 ? -deg : deg;
}

TableAngleSelection select_by_table_angle(capture::ImageStream& stream, const std::string& stream_name,
                                          const capture::Camera& camera, const BoardSpec& board,
                                          const TableAngleOptions& opt, const JobContext& ctx) {
  if (!(opt.every_deg > 0) || opt.every_deg > 180) input_error(stream_name + ": --every-deg must be in (0, 180]");
  const int wanted = opt.count > 0 ? opt.count : static_cast<int>(std::ceil(360.0 / opt.every_deg - 1e-9));
  // The table's axis in the camera frame: the world is the table frame at frame 0, z its axis.
  const Eigen::Vector3d axis = camera.world_to_camera.topLeftCorner<3, 3>() * Eigen::Vector3d::UnitZ();
  TableAngleSelection out;
  std::optional<Eigen::Matrix3d> ref;
  std::optional<Sighting> prev;
  int dir = 0, next = 1;  // the turn's sense once it shows; the next step to reach
  const auto keep = [&](const Sighting& s) {
    out.frames.push_back(s.frame);
    out.angles_deg.push_back(s.angle_deg);
    out.pnp_rms_px.push_back(s.rms_px);
  };
  for (int k = opt.first; k < stream.frame_count() && static_cast<int>(out.frames.size()) < wanted; ++k) {
    ctx.check_stop();
    ++out.searched;
    const auto seen = board_rotation(stream.frame(k), camera, board);
    if (!seen) {
      ++out.without_board;
      continue;
    }
    Sighting cur{k, 0.0, seen->second};
    if (!ref) {
      ref = seen->first;
      keep(cur);
      prev = cur;
      continue;
    }
    const double a = signed_angle_about(seen->first * ref->transpose(), axis);
    cur.angle_deg = a + 360.0 * std::round((prev->angle_deg - a) / 360.0);  // unwrapped next to the last
    ctx.report(static_cast<double>(out.frames.size()) / wanted, "import",
               "frame " + std::to_string(k) + ": table at " + fmt_deg(cur.angle_deg) + " deg");
    if (std::abs(cur.angle_deg - prev->angle_deg) > opt.every_deg)
      input_error(stream_name + ": the table turns " + fmt_deg(std::abs(cur.angle_deg - prev->angle_deg)) +
                  " deg between frames " + std::to_string(prev->frame) + " and " + std::to_string(k) +
                  ", more than --every-deg " + fmt_deg(opt.every_deg) + " (or the board's pose flipped there)");
    if (dir == 0 && std::abs(cur.angle_deg) >= 0.5 * opt.every_deg) dir = cur.angle_deg > 0 ? 1 : -1;
    if (dir != 0 && dir * cur.angle_deg >= next * opt.every_deg) {
      // The sighting nearer to the step: this one, or the last one before it.
      const double target = next * opt.every_deg;
      const bool prev_nearer = prev->frame != out.frames.back() && target - dir * prev->angle_deg < dir * cur.angle_deg - target;
      keep(prev_nearer ? *prev : cur);
      ++next;
    }
    prev = cur;
  }
  if (!ref) input_error(stream_name + ": no frame from " + std::to_string(opt.first) + " on shows the board");
  if (static_cast<int>(out.frames.size()) < wanted)
    input_error(stream_name + ": the table turns " + fmt_deg(std::abs(prev->angle_deg)) + " deg from frame " +
                std::to_string(out.frames.front()) + " to " + std::to_string(prev->frame) + ", " +
                std::to_string(out.frames.size()) + " of " + std::to_string(wanted) + " steps of " + fmt_deg(opt.every_deg) +
                " deg");
  return out;
}

}  // namespace tt::calib
