#pragma once
// Camera calibration from board views (OpenCV's model: K with fx, fy, cx, cy, and distortion
// k1 k2 p1 p2 k3), and the fixed relative pose of two cameras from simultaneous views. The
// intrinsics file is OpenCV FileStorage YAML with the keys of OpenCV's calibration sample
// (image_width, image_height, camera_matrix, distortion_coefficients, avg_reprojection_error),
// which capture.json can name as a camera's "intrinsics".
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/calib/board.hpp"
#include "core/util/job.hpp"

namespace tt::calib {

namespace fs = std::filesystem;

struct Intrinsics {
  cv::Size size;
  cv::Mat K;      // 3x3 CV_64F
  cv::Mat dist;   // 1xN CV_64F, N = 5 unless a file gave another count
  double rms = 0; // reprojection error of the calibration, pixels (0 when unknown)
};

struct ViewReport {
  std::string name;
  bool used = false;
  std::string why;      // why it was skipped
  double rms_px = 0;    // its reprojection error, when used
  int corners = 0;
};

struct IntrinsicsOptions {
  bool fix_aspect = false;      // fx = fy (OpenCV's CALIB_FIX_ASPECT_RATIO at 1)
  bool zero_tangential = false; // p1 = p2 = 0
  int min_views = 3;
};

struct IntrinsicsResult {
  Intrinsics camera;
  std::vector<ViewReport> views;  // every image given, in order
};

/// Detects the board in every image (files read here), skips and names those where it is not
/// found or the image size differs from the first, and calibrates. InputError when fewer than
/// min_views remain (naming the skipped files and why) or an image cannot be read.
IntrinsicsResult calibrate_intrinsics(const std::vector<fs::path>& images, const BoardSpec& board,
                                      const IntrinsicsOptions& opt = {}, const JobContext& ctx = {});

void write_intrinsics(const fs::path& file, const Intrinsics& cam);
/// An intrinsics file (capture::read_intrinsics_file; `which` "1" or "2" for a stereo file's
/// cameras); InputError naming the file and key.
Intrinsics read_intrinsics(const fs::path& file, const std::string& which = "");

struct StereoResult {
  Intrinsics left, right;
  cv::Mat R, T;           // right camera from left camera: x_R = R x_L + T (metres)
  double rms = 0;         // pixels, both cameras
  double baseline_m = 0;  // |T|
  std::vector<ViewReport> pairs;  // named by the left image
};

/// The two cameras' relative pose from pairs of simultaneous images (left[i], right[i]). With
/// the intrinsics given they are held fixed; otherwise each camera is calibrated first from its
/// own images. Pairs where either view misses the board are named and skipped.
StereoResult calibrate_stereo(const std::vector<fs::path>& left, const std::vector<fs::path>& right, const BoardSpec& board,
                              const Intrinsics* left_known, const Intrinsics* right_known, const JobContext& ctx = {});

/// The pairs of OpenCV's stereo sample list (a FileStorage file whose "imagelist" alternates
/// left and right images, relative to the file's folder).
void read_pair_list(const fs::path& file, std::vector<fs::path>& left, std::vector<fs::path>& right);

void write_stereo(const fs::path& file, const StereoResult& r);

}  // namespace tt::calib
