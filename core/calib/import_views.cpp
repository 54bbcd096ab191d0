#include "core/calib/import_views.hpp"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>

#include <Eigen/Dense>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/util/error.hpp"

namespace tt::calib {

namespace {

using P34 = Eigen::Matrix<double, 3, 4>;

std::vector<double> numbers_of(const std::string& line, bool& only_numbers) {
  std::istringstream in(line);
  std::vector<double> v;
  std::string tok;
  only_numbers = true;
  while (in >> tok) {
    char* end = nullptr;
    const double x = std::strtod(tok.c_str(), &end);
    if (end == tok.c_str() || *end) only_numbers = false;
    else v.push_back(x);
  }
  return v;
}

std::string trimmed(const std::string& s) {
  const auto a = s.find_first_not_of(" \t\r");
  if (a == std::string::npos) return "";
  return s.substr(a, s.find_last_not_of(" \t\r") - a + 1);
}

Eigen::Matrix4d rigid(const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = R;
  T.topRightCorner<3, 1>() = t;
  return T;
}

struct Decomposed {
  Eigen::Matrix3d K, R;
  Eigen::Vector3d t;
  std::vector<double> distortion;
  cv::Mat image;
};

/// The distortion of an image flipped left to right (x -> -x in normalised coordinates): the
/// terms odd in x change sign (p2, and the thin prism's s1 s2 that add to x).
std::vector<double> mirrored_distortion(std::vector<double> d, const std::string& view) {
  if (d.size() > 12) input_error("import: view \"" + view + "\": a tilted sensor's distortion cannot be mirrored");
  if (d.size() >= 4) d[3] = -d[3];
  if (d.size() == 12) d[8] = -d[8], d[9] = -d[9];
  return d;
}

/// The point nearest every view's principal axis (where a ring of views looks).
Eigen::Vector3d looked_at(const std::vector<P34>& Ps) {
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (const auto& P : Ps) {
    const Eigen::Matrix3d M = P.leftCols<3>();
    const Eigen::Vector3d C = -M.inverse() * P.col(3);
    const Eigen::Vector3d d = M.row(2).transpose().normalized();
    const Eigen::Matrix3d Q = Eigen::Matrix3d::Identity() - d * d.transpose();
    A += Q;
    b += Q * C;
  }
  return A.colPivHouseholderQr().solve(b);
}

/// Sign of the depth of X in the view (Hartley and Zisserman 6.2.3: invariant to P's sign).
double depth_sign(const P34& P, const Eigen::Vector3d& X) {
  const double w = P.row(2).dot(X.homogeneous());
  return (P.leftCols<3>().determinant() > 0 ? 1.0 : -1.0) * w;
}

/// The table frame in the set's world: z the axis of the ring of view centres where they form
/// one (pointing to the cameras' up), else the world itself.
Eigen::Matrix4d table_in_world(const std::vector<Decomposed>& d, ImportReport& rep) {
  const size_t n = d.size();
  if (n < 4) return Eigen::Matrix4d::Identity();
  std::vector<Eigen::Vector3d> C;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero(), up = Eigen::Vector3d::Zero();
  for (const auto& v : d) {
    C.push_back(-v.R.transpose() * v.t);
    mean += C.back() / static_cast<double>(n);
    up -= v.R.row(1).transpose();  // the image's up, -y of the camera, in the world
  }
  Eigen::MatrixXd A(n, 3);
  for (size_t i = 0; i < n; ++i) A.row(static_cast<Eigen::Index>(i)) = (C[i] - mean).transpose();
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullV);
  Eigen::Vector3d z = svd.matrixV().col(2);
  if (z.dot(up) < 0) z = -z;
  double r = 0, r2 = 0, off = 0;
  for (const auto& c : C) {
    const Eigen::Vector3d q = c - mean;
    const double ri = (q - q.dot(z) * z).norm();
    r += ri / n;
    r2 += ri * ri / n;
    off += q.dot(z) * q.dot(z) / n;
  }
  const double spread = std::sqrt(std::max(0.0, r2 - r * r));
  if (!(r > 0) || std::sqrt(off) > 0.05 * r || spread > 0.1 * r) return Eigen::Matrix4d::Identity();
  rep.ring = true;
  const Eigen::Vector3d x = ((C[0] - mean) - (C[0] - mean).dot(z) * z).normalized();
  Eigen::Matrix3d R;
  R << x, z.cross(x), z;
  return rigid(R, mean);
}

cv::Mat image_for(const ProjectionView& v, size_t index, const fs::path& dir, const std::vector<fs::path>& listing) {
  fs::path file = dir / v.name;
  if (!fs::is_regular_file(file)) {
    if (index >= listing.size())
      input_error(dir.string() + ": no image for view \"" + v.name + "\" (neither a file of that name nor a " +
                  std::to_string(index + 1) + "th image)");
    file = listing[index];
  }
  cv::Mat img = cv::imread(file.string(), cv::IMREAD_COLOR);
  if (img.empty()) input_error(file.string() + ": cannot read image");
  return img;
}

std::vector<fs::path> image_listing(const fs::path& dir) {
  std::vector<fs::path> v;
  if (!fs::is_directory(dir)) input_error(dir.string() + ": not a folder");
  for (const auto& e : fs::directory_iterator(dir)) {
    std::string ext = e.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    if (ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".ppm" || ext == ".pgm" || ext == ".tif") v.push_back(e.path());
  }
  std::sort(v.begin(), v.end());
  return v;
}

bool same_camera(const std::vector<Decomposed>& d) {
  for (const auto& v : d)
    if (v.image.size() != d[0].image.size() || (v.K - d[0].K).cwiseAbs().maxCoeff() > 1e-6 * d[0].K(0, 0) ||
        v.distortion != d[0].distortion)
      return false;
  return true;
}

capture::Camera camera_of(const std::string& name, const Decomposed& v) {
  capture::Camera c;
  c.name = name;
  c.width = v.image.cols;
  c.height = v.image.rows;
  c.K = v.K;
  c.distortion = v.distortion;
  return c;
}

}  // namespace

void check_projection_rank(const P34& P, const std::string& where) {
  if (!P.allFinite()) input_error(where + ": the projection matrix holds a number that is not finite");
  const Eigen::JacobiSVD<P34> svd(P);
  const auto s = svd.singularValues();
  if (!(s(2) > 1e-12 * s(0))) input_error(where + ": the projection matrix has rank < 3");
}

std::vector<ProjectionView> read_projection_matrices(const fs::path& file) {
  std::ifstream in(file);
  if (!in) input_error(file.string() + ": cannot read");
  std::vector<ProjectionView> views;
  std::string line;
  int row = -1, lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    const std::string where = file.string() + ":" + std::to_string(lineno);
    const std::string t = trimmed(line);
    if (t.empty() || t[0] == '#') continue;
    bool numeric = false;
    const auto v = numbers_of(t, numeric);
    if (row < 0) {  // a view's name (its index or image)
      views.push_back({t, P34::Zero(), {}});
      row = 0;
      continue;
    }
    if (!numeric || v.size() != 4)
      input_error(where + ": row " + std::to_string(row + 1) + " of view \"" + views.back().name + "\": expected 4 numbers, found " +
                  (numeric ? std::to_string(v.size()) : std::string("text")));
    for (int c = 0; c < 4; ++c) views.back().P(row, c) = v[static_cast<size_t>(c)];
    if (++row == 3) {
      check_projection_rank(views.back().P, where);
      row = -1;
    }
  }
  if (row >= 0) input_error(file.string() + ": view \"" + views.back().name + "\" ends after " + std::to_string(row) + " rows");
  if (views.empty()) input_error(file.string() + ": no projection matrices");
  return views;
}

std::vector<ProjectionView> read_middlebury_par(const fs::path& file) {
  std::ifstream in(file);
  if (!in) input_error(file.string() + ": cannot read");
  std::vector<ProjectionView> views;
  std::string line;
  long count = -1;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    const std::string where = file.string() + ":" + std::to_string(lineno);
    const std::string t = trimmed(line);
    if (t.empty()) continue;
    if (count < 0) {
      char* end = nullptr;
      count = std::strtol(t.c_str(), &end, 10);
      if (*end || count <= 0) input_error(where + ": expected the number of views");
      continue;
    }
    std::istringstream ss(t);
    std::string name;
    ss >> name;
    bool numeric = false;
    const auto v = numbers_of(t.substr(name.size()), numeric);
    if (!numeric || v.size() != 21)
      input_error(where + ": expected a name and 21 numbers (k11..k33 r11..r33 t1 t2 t3), found " +
                  (numeric ? std::to_string(v.size()) : std::string("text")));
    Eigen::Matrix3d K, R;
    for (int i = 0; i < 9; ++i) {
      K(i / 3, i % 3) = v[static_cast<size_t>(i)];
      R(i / 3, i % 3) = v[static_cast<size_t>(9 + i)];
    }
    const Eigen::Vector3d tv(v[18], v[19], v[20]);
    P34 P;
    P << K * R, K * tv;
    check_projection_rank(P, where);
    views.push_back({name, P, {}});
  }
  if (count < 0) input_error(file.string() + ": empty");
  if (static_cast<long>(views.size()) != count)
    input_error(file.string() + ": says " + std::to_string(count) + " views, holds " + std::to_string(views.size()));
  return views;
}

void write_projection_matrices(const fs::path& file, const std::vector<ProjectionView>& views) {
  std::ofstream out(file);
  if (!out) input_error(file.string() + ": cannot write");
  char buf[64];
  for (const auto& v : views) {
    out << v.name << "\n";
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 4; ++c) {
        std::snprintf(buf, sizeof buf, "%s%.17g", c ? " " : "", v.P(r, c));
        out << buf;
      }
      out << "\n";
    }
  }
}

void decompose_projection(const P34& P0, Eigen::Matrix3d& K, Eigen::Matrix3d& R, Eigen::Vector3d& t) {
  const P34 P = P0.leftCols<3>().determinant() < 0 ? P34(-P0) : P0;  // P's sign is free
  cv::Mat M, Kc, Rc;
  const Eigen::Matrix3d Me = P.leftCols<3>();
  cv::eigen2cv(Me, M);
  cv::RQDecomp3x3(M, Kc, Rc);
  Eigen::Matrix3d Ke, Re;
  cv::cv2eigen(Kc, Ke);
  cv::cv2eigen(Rc, Re);
  const Eigen::Matrix3d D = Ke.diagonal().cwiseSign().asDiagonal();  // positive focal lengths
  Ke = Ke * D;
  Re = D * Re;
  t = Ke.inverse() * P.col(3);
  K = Ke / Ke(2, 2);
  R = Re;
}

ImportReport import_views(const std::vector<ProjectionView>& views, const fs::path& images_dir, const fs::path& out) {
  if (views.empty()) input_error("import: no views");
  ImportReport rep;
  const auto listing = image_listing(images_dir);
  std::vector<P34> Ps;
  std::vector<Decomposed> d(views.size());
  for (size_t i = 0; i < views.size(); ++i) {
    Ps.push_back(views[i].P);
    d[i].image = image_for(views[i], i, images_dir, listing);
    d[i].distortion = views[i].distortion;
  }
  const Eigen::Vector3d X = looked_at(Ps);
  int behind = 0;
  for (const auto& P : Ps) behind += depth_sign(P, X) < 0;
  if (behind > 0 && behind < static_cast<int>(Ps.size()))
    input_error("import: " + std::to_string(behind) + " of " + std::to_string(Ps.size()) +
                " views see the object behind them and the others in front: not one consistent set");
  rep.mirrored = behind > 0;
  for (size_t i = 0; i < Ps.size(); ++i) {
    if (rep.mirrored) {
      // u' = W - 1 - u: a left-handed set made proper by flipping its images left to right.
      Eigen::Matrix3d F = Eigen::Matrix3d::Identity();
      F(0, 0) = -1;
      F(0, 2) = d[i].image.cols - 1;
      Ps[i] = F * Ps[i];
      cv::flip(d[i].image, d[i].image, 1);
      d[i].distortion = mirrored_distortion(d[i].distortion, views[i].name);
    }
    decompose_projection(Ps[i], d[i].K, d[i].R, d[i].t);
  }
  if (rep.mirrored) rep.notes.push_back("the set is left-handed: its images were flipped left to right");
  const Eigen::Matrix4d W = table_in_world(d, rep);
  rep.set_from_table = W;
  capture::Capture cap;
  cap.root = out;
  rep.one_camera = same_camera(d);
  if (rep.one_camera) {
    capture::Camera c = camera_of("C", d[0]);
    c.world_to_camera = rigid(d[0].R, d[0].t) * W;
    cap.cameras.push_back(c);
    for (size_t i = 0; i < d.size(); ++i)
      cap.frames.push_back({static_cast<int>(i), c.world_to_camera.inverse() * rigid(d[i].R, d[i].t) * W});
  } else {
    for (size_t i = 0; i < d.size(); ++i) {
      char name[32];
      std::snprintf(name, sizeof name, "V%03zu", i % 100000);
      capture::Camera c = camera_of(name, d[i]);
      c.world_to_camera = rigid(d[i].R, d[i].t) * W;
      cap.cameras.push_back(c);
    }
    cap.frames.push_back({0, Eigen::Matrix4d::Identity()});
    rep.notes.push_back("the views differ in K or size: one camera per view, one frame");
  }
  if (fs::exists(out / "capture.json")) input_error(out.string() + ": a capture is there already");
  fs::create_directories(out);
  for (size_t i = 0; i < d.size(); ++i)
    capture::write_image(cap, rep.one_camera ? 0 : static_cast<int>(i), rep.one_camera ? static_cast<int>(i) : 0, d[i].image);
  capture::write_capture_json(cap);
  return rep;
}

}  // namespace tt::calib
