#include "core/calib/calibrate.hpp"

#include <map>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/capture/intrinsics_file.hpp"
#include "core/util/error.hpp"

namespace tt::calib {

namespace {

cv::Mat read_grey(const fs::path& file) {
  cv::Mat img = cv::imread(file.string(), cv::IMREAD_GRAYSCALE);
  if (img.empty()) input_error(file.string() + ": cannot read image");
  return img;
}

/// The board in one image, or the reason it is not usable; `size` is the first image's size.
std::optional<BoardView> usable_view(const fs::path& file, const BoardSpec& board, cv::Size& size, std::string& why) {
  const cv::Mat img = read_grey(file);
  if (!size.empty() && img.size() != size) {
    why = "image is " + std::to_string(img.cols) + "x" + std::to_string(img.rows) + ", the first was " +
          std::to_string(size.width) + "x" + std::to_string(size.height);
    return std::nullopt;
  }
  if (size.empty()) size = img.size();
  auto v = detect_board(img, board, &why);
  if (v) v->name = file.string();
  return v;
}

std::string skipped_list(const std::vector<ViewReport>& views) {
  std::string s;
  for (const auto& v : views)
    if (!v.used) s += "\n  " + v.name + ": " + v.why;
  return s;
}

/// The corners two views share (ChArUco views may show different ones), in the same order.
void common_corners(const BoardView& a, const BoardView& b, std::vector<cv::Point3f>& obj, std::vector<cv::Point2f>& pa,
                    std::vector<cv::Point2f>& pb) {
  std::map<int, size_t> in_b;
  for (size_t i = 0; i < b.ids.size(); ++i) in_b[b.ids[i]] = i;
  for (size_t i = 0; i < a.ids.size(); ++i) {
    const auto it = in_b.find(a.ids[i]);
    if (it == in_b.end()) continue;
    obj.push_back(a.object[i]);
    pa.push_back(a.image[i]);
    pb.push_back(b.image[it->second]);
  }
}

}  // namespace

IntrinsicsResult calibrate_intrinsics(const std::vector<fs::path>& images, const BoardSpec& board,
                                      const IntrinsicsOptions& opt, const JobContext& ctx) {
  IntrinsicsResult r;
  std::vector<std::vector<cv::Point3f>> obj;
  std::vector<std::vector<cv::Point2f>> img;
  cv::Size size;
  for (size_t i = 0; i < images.size(); ++i) {
    ctx.check_stop();
    ctx.report(0.8 * static_cast<double>(i) / images.size(), "calibrate", "board in " + images[i].filename().string());
    ViewReport vr;
    vr.name = images[i].string();
    if (auto v = usable_view(images[i], board, size, vr.why)) {
      vr.used = true;
      vr.corners = static_cast<int>(v->image.size());
      obj.push_back(v->object);
      img.push_back(v->image);
    }
    r.views.push_back(vr);
  }
  if (static_cast<int>(obj.size()) < opt.min_views)
    input_error("calibrate: the board was found in " + std::to_string(obj.size()) + " of " + std::to_string(images.size()) +
                " images, at least " + std::to_string(opt.min_views) + " needed:" + skipped_list(r.views));
  ctx.report(0.8, "calibrate", "solving");
  int flags = 0;
  cv::Mat K = cv::Mat::eye(3, 3, CV_64F);
  if (opt.fix_aspect) flags |= cv::CALIB_FIX_ASPECT_RATIO;
  if (opt.zero_tangential) flags |= cv::CALIB_ZERO_TANGENT_DIST;
  cv::Mat dist, per_view, sd_in, sd_ex;
  std::vector<cv::Mat> rvecs, tvecs;
  r.camera.rms = cv::calibrateCamera(obj, img, size, K, dist, rvecs, tvecs, sd_in, sd_ex, per_view, flags);
  r.camera.size = size;
  r.camera.K = K;
  r.camera.dist = dist.reshape(1, 1);
  int k = 0;
  for (auto& v : r.views)
    if (v.used) v.rms_px = per_view.at<double>(k++);
  ctx.report(1.0, "calibrate", "done");
  return r;
}

void write_intrinsics(const fs::path& file, const Intrinsics& cam) {
  if (file.has_parent_path()) fs::create_directories(file.parent_path());
  cv::FileStorage out(file.string(), cv::FileStorage::WRITE);
  if (!out.isOpened()) input_error(file.string() + ": cannot write");
  out << "image_width" << cam.size.width << "image_height" << cam.size.height;
  out << "camera_matrix" << cam.K << "distortion_coefficients" << cam.dist;
  out << "avg_reprojection_error" << cam.rms;
}

Intrinsics read_intrinsics(const fs::path& file, const std::string& which) {
  capture::Camera cam;
  Intrinsics c;
  capture::read_intrinsics_file(file, cam, which, &c.rms);
  c.size = cv::Size(cam.width, cam.height);
  c.K = cv::Mat(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) c.K.at<double>(r, k) = cam.K(r, k);
  c.dist = cv::Mat(cam.distortion, true).reshape(1, 1);
  return c;
}

StereoResult calibrate_stereo(const std::vector<fs::path>& left, const std::vector<fs::path>& right, const BoardSpec& board,
                              const Intrinsics* left_known, const Intrinsics* right_known, const JobContext& ctx) {
  if (left.size() != right.size() || left.empty())
    input_error("calibrate stereo: " + std::to_string(left.size()) + " left and " + std::to_string(right.size()) +
                " right images (expected pairs)");
  StereoResult r;
  r.left = left_known ? *left_known : calibrate_intrinsics(left, board, {}, ctx).camera;
  r.right = right_known ? *right_known : calibrate_intrinsics(right, board, {}, ctx).camera;
  std::vector<std::vector<cv::Point3f>> obj;
  std::vector<std::vector<cv::Point2f>> pl, pr;
  cv::Size sl, sr;
  for (size_t i = 0; i < left.size(); ++i) {
    ctx.check_stop();
    ViewReport vr;
    vr.name = left[i].string();
    std::string why_l, why_r;
    const auto a = usable_view(left[i], board, sl, why_l);
    const auto b = usable_view(right[i], board, sr, why_r);
    std::vector<cv::Point3f> o;
    std::vector<cv::Point2f> ia, ib;
    if (a && b) common_corners(*a, *b, o, ia, ib);
    if (o.size() >= 6) {
      vr.used = true;
      vr.corners = static_cast<int>(o.size());
      obj.push_back(o);
      pl.push_back(ia);
      pr.push_back(ib);
    } else {
      vr.why = !a ? "left: " + why_l : !b ? right[i].string() + ": " + why_r : "fewer than 6 corners seen by both";
    }
    r.pairs.push_back(vr);
  }
  if (obj.size() < 3)
    input_error("calibrate stereo: the board was found in both views of " + std::to_string(obj.size()) + " of " +
                std::to_string(left.size()) + " pairs, at least 3 needed:" + skipped_list(r.pairs));
  cv::Mat E, F;
  r.rms = cv::stereoCalibrate(obj, pl, pr, r.left.K, r.left.dist, r.right.K, r.right.dist, sl, r.R, r.T, E, F,
                              cv::CALIB_FIX_INTRINSIC,
                              cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-6));
  r.baseline_m = cv::norm(r.T);
  return r;
}

void read_pair_list(const fs::path& file, std::vector<fs::path>& left, std::vector<fs::path>& right) {
  const cv::FileStorage in = capture::open_opencv_file(file, "an OpenCV image list");
  const cv::FileNode list = in["imagelist"];
  if (list.type() != cv::FileNode::SEQ) input_error(file.string() + ": no \"imagelist\" sequence");
  std::vector<std::string> names;
  for (const auto& n : list) names.push_back(static_cast<std::string>(n));
  if (names.empty() || names.size() % 2 != 0)
    input_error(file.string() + ": " + std::to_string(names.size()) + " images in the list (expected left/right pairs)");
  for (size_t i = 0; i < names.size(); i += 2) {
    left.push_back(file.parent_path() / names[i]);
    right.push_back(file.parent_path() / names[i + 1]);
  }
}

void write_stereo(const fs::path& file, const StereoResult& r) {
  if (file.has_parent_path()) fs::create_directories(file.parent_path());
  cv::FileStorage out(file.string(), cv::FileStorage::WRITE);
  if (!out.isOpened()) input_error(file.string() + ": cannot write");
  out << "image_width" << r.left.size.width << "image_height" << r.left.size.height;
  out << "M1" << r.left.K << "D1" << r.left.dist << "M2" << r.right.K << "D2" << r.right.dist;
  out << "R" << r.R << "T" << r.T << "rms" << r.rms << "baseline" << r.baseline_m;
}

}  // namespace tt::calib
