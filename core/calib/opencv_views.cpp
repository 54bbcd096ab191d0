#include "core/calib/opencv_views.hpp"

#include <cmath>

#include <Eigen/Dense>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>

#include "core/capture/intrinsics_file.hpp"
#include "core/util/error.hpp"

namespace tt::calib {

namespace {

using P34 = Eigen::Matrix<double, 3, 4>;

/// OpenCV allocates a matrix at its header's rows x cols before reading the data, so a header
/// claiming more values than the data holds is refused first (100000 x 100000 would take 80 GB).
void check_matrix_header(const cv::FileNode& n, const std::string& where, const char* key) {
  if (!n.isMap()) return;
  const double rows = n["rows"].real(), cols = n["cols"].real();
  const double held = static_cast<double>(n["data"].size());
  if (!(rows >= 0 && cols >= 0 && rows * cols <= held))
    input_error(where + ": \"" + key + "\" is " + std::to_string(rows) + "x" + std::to_string(cols) + " but holds " +
                std::to_string(static_cast<long long>(held)) + " values");
}

/// The first of `keys` present in the view's map as a finite matrix (empty when none is there).
cv::Mat matrix_of(const cv::FileNode& view, std::initializer_list<const char*> keys, const std::string& where) {
  for (const char* key : keys) {
    const cv::FileNode n = view[key];
    if (n.empty()) continue;
    check_matrix_header(n, where, key);
    cv::Mat m;
    try {
      n >> m;
    } catch (const cv::Exception& e) {
      input_error(where + ": \"" + key + "\" is not a matrix (" + e.msg + ")");
    }
    if (m.empty()) input_error(where + ": \"" + key + "\" is not a matrix");
    m.convertTo(m, CV_64F);
    if (!cv::checkRange(m)) input_error(where + ": \"" + key + "\" holds a number that is not finite");
    return m;
  }
  return {};
}

void require_size(const cv::Mat& m, int rows, int cols, const std::string& where, const std::string& what) {
  if (m.rows != rows || m.cols != cols)
    input_error(where + ": " + what + " is " + std::to_string(m.rows) + "x" + std::to_string(m.cols) + ", expected " +
                std::to_string(rows) + "x" + std::to_string(cols));
}

/// P = K [R | t] from the view's K, R (or rvec) and T.
P34 projection_from_parts(const cv::FileNode& view, const std::string& where) {
  const cv::Mat K = matrix_of(view, {"camera_matrix", "K"}, where);
  if (K.empty()) input_error(where + ": neither \"P\" nor \"camera_matrix\" (K)");
  require_size(K, 3, 3, where, "camera_matrix");
  cv::Mat R = matrix_of(view, {"R"}, where);
  if (R.empty()) {
    const cv::Mat r = matrix_of(view, {"rvec"}, where);
    if (r.empty()) input_error(where + ": no rotation (\"R\" or \"rvec\")");
    if (r.total() != 3) input_error(where + ": rvec has " + std::to_string(r.total()) + " values, expected 3");
    cv::Rodrigues(r.reshape(1, 3), R);
  }
  if (R.total() == 3) cv::Rodrigues(cv::Mat(R.reshape(1, 3)), R);
  require_size(R, 3, 3, where, "R");
  const cv::Mat T = matrix_of(view, {"T", "t", "tvec"}, where);
  if (T.empty()) input_error(where + ": no translation (\"T\", \"t\" or \"tvec\")");
  if (T.total() != 3) input_error(where + ": T has " + std::to_string(T.total()) + " values, expected 3");
  Eigen::Matrix3d Ke, Re;
  cv::cv2eigen(K, Ke);
  cv::cv2eigen(R, Re);
  if (std::abs(Re.determinant() - 1.0) > 1e-3 || (Re * Re.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-3)
    input_error(where + ": R is not a rotation");
  Eigen::Vector3d te;
  for (int i = 0; i < 3; ++i) te(i) = T.reshape(1, 3).at<double>(i);
  P34 P;
  P << Ke * Re, Ke * te;
  return P;
}

std::vector<double> distortion_of(const cv::FileNode& view, const std::string& where) {
  const cv::Mat d = matrix_of(view, {"distortion_coefficients", "D"}, where);
  if (d.empty()) return {};
  const auto n = d.total();
  if (n != 4 && n != 5 && n != 8 && n != 12)
    input_error(where + ": " + std::to_string(n) + " distortion coefficients (expected 4, 5, 8 or 12)");
  const cv::Mat row = d.reshape(1, 1);
  return {row.begin<double>(), row.end<double>()};
}

std::string name_of(const cv::FileNode& view, size_t index) {
  if (!view.isMap()) return std::to_string(index);  // FileNode::operator[] asserts on a non-map
  const cv::FileNode n = view["name"];
  if (n.isString()) return static_cast<std::string>(n);
  return std::to_string(index);
}

}  // namespace

std::vector<ProjectionView> read_opencv_views(const fs::path& file) {
  const cv::FileStorage in = capture::open_opencv_file(file, "an OpenCV YAML/XML file");
  if (!in.root().isMap()) input_error(file.string() + ": no \"views\" sequence (the top level is not a map)");
  const cv::FileNode seq = in["views"];
  if (seq.empty() || !seq.isSeq()) input_error(file.string() + ": no \"views\" sequence");
  std::vector<ProjectionView> views;
  for (size_t i = 0; i < seq.size(); ++i) {
    const cv::FileNode v = seq[static_cast<int>(i)];
    ProjectionView pv{name_of(v, i), P34::Zero(), {}};
    const std::string where = file.string() + ": view " + std::to_string(i) + " (\"" + pv.name + "\")";
    if (!v.isMap()) input_error(where + ": not a map of matrices");
    const cv::Mat P = matrix_of(v, {"P"}, where);
    if (!P.empty()) {
      require_size(P, 3, 4, where, "P");
      cv::cv2eigen(P, pv.P);
    } else {
      pv.P = projection_from_parts(v, where);
    }
    check_projection_rank(pv.P, where);
    pv.distortion = distortion_of(v, where);
    views.push_back(std::move(pv));
  }
  if (views.empty()) input_error(file.string() + ": the \"views\" sequence is empty");
  return views;
}

void write_opencv_views(const fs::path& file, const std::vector<ProjectionView>& views) {
  cv::FileStorage out;
  try {
    out.open(file.string(), cv::FileStorage::WRITE);
  } catch (const cv::Exception& e) {
    input_error(file.string() + ": cannot write (" + e.msg + ")");
  }
  if (!out.isOpened()) input_error(file.string() + ": cannot write");
  out << "views" << "[";
  for (const auto& v : views) {
    Eigen::Matrix3d K, R;
    Eigen::Vector3d t;
    decompose_projection(v.P, K, R, t);
    cv::Mat Kc, Rc, tc;
    cv::eigen2cv(K, Kc);
    cv::eigen2cv(R, Rc);
    cv::eigen2cv(t, tc);
    out << "{" << "name" << v.name << "camera_matrix" << Kc << "R" << Rc << "T" << tc;
    if (!v.distortion.empty()) out << "distortion_coefficients" << cv::Mat(v.distortion).t();
    out << "}";
  }
  out << "]";
}

}  // namespace tt::calib
