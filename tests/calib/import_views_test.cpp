// Importing published multi-view sets: a ring of views written as P-matrix text and as
// Middlebury par files comes back as a capture that projects every point where the P did; a
// left-handed set comes back with flipped images; malformed files are named with their line.
// The same for OpenCV FileStorage files (YAML and XML; K R T, rvec, or P per view).
#include <gtest/gtest.h>

#include <fstream>
#include <random>

#include <Eigen/Geometry>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/calib/import_views.hpp"
#include "core/calib/opencv_views.hpp"
#include "core/util/error.hpp"
#include "tests/test_support.hpp"

using namespace tt;
using namespace tt::calib;

namespace {

using P34 = Eigen::Matrix<double, 3, 4>;

/// A camera turning round the origin at height 0.3, looking at (0, 0, 0.9): the views of a
/// turntable capture seen from the table.
struct Ring {
  Eigen::Matrix3d K;
  std::vector<Eigen::Matrix3d> R;
  std::vector<Eigen::Vector3d> t;
  std::vector<ProjectionView> views;
};

Ring ring(int n, const fs::path& images) {
  Ring g;
  g.K << 820, 0.5, 318.2, 0, 815, 241.7, 0, 0, 1;
  fs::create_directories(images);
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * i / n;
    const Eigen::Vector3d C(2.5 * std::cos(a), 2.5 * std::sin(a), 1.4), target(0, 0, 0.9);
    const Eigen::Vector3d z = (target - C).normalized(), x = z.cross(Eigen::Vector3d::UnitZ()).normalized(), y = z.cross(x);
    Eigen::Matrix3d R;
    R << x.transpose(), y.transpose(), z.transpose();
    g.R.push_back(R);
    g.t.push_back(-R * C);
    P34 P;
    P << g.K * R, g.K * g.t.back();
    char name[32];
    std::snprintf(name, sizeof name, "view%02d.png", i);
    g.views.push_back({name, (i % 2 ? -2.5 : 1.0) * P, {}});  // P's overall sign is free
    cv::Mat img(480, 640, CV_8UC3, cv::Scalar(10 * i, 50, 200));
    cv::circle(img, {100, 100}, 20, cv::Scalar(255, 255, 255), cv::FILLED);  // marks left from right
    cv::imwrite((images / name).string(), img);
  }
  return g;
}

Eigen::Vector2d project(const P34& P, const Eigen::Vector3d& X) { return (P * X.homogeneous()).hnormalized(); }

/// The largest distance in pixels between where the views' P put points of a body-sized box
/// and where the imported capture puts them (mirrored: in the flipped image).
double worst_px(const std::vector<ProjectionView>& views, const capture::Capture& cap, const ImportReport& rep) {
  double worst = 0;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.3, 0.3), h(0.0, 1.8);
  for (size_t i = 0; i < views.size(); ++i) {
    const bool one = cap.cameras.size() == 1;
    const int c = one ? 0 : static_cast<int>(i), t = one ? static_cast<int>(i) : 0;
    const auto& cam = cap.cameras[static_cast<size_t>(c)];
    const Eigen::Matrix4d T = cap.camera_from_table(c, t) * rep.set_from_table.inverse();
    for (int k = 0; k < 200; ++k) {
      const Eigen::Vector3d X(u(rng), u(rng), h(rng));
      Eigen::Vector2d a = (cam.K * (T * X.homogeneous()).head<3>()).hnormalized();
      if (rep.mirrored) a.x() = cam.width - 1 - a.x();
      worst = std::max(worst, (a - project(views[i].P, X)).norm());
    }
  }
  return worst;
}

}  // namespace

TEST(ImportViews, ARingOfProjectionMatricesRoundTrips) {
  test::TempDir tmp;
  const Ring g = ring(12, tmp / "images");
  write_projection_matrices(tmp / "P.txt", g.views);
  const auto views = read_projection_matrices(tmp / "P.txt");
  ASSERT_EQ(views.size(), 12u);
  const ImportReport rep = import_views(views, tmp / "images", tmp / "cap");
  EXPECT_TRUE(rep.one_camera);
  EXPECT_TRUE(rep.ring);
  EXPECT_FALSE(rep.mirrored);
  const capture::Capture cap = capture::read_capture(tmp / "cap");
  ASSERT_EQ(cap.cameras.size(), 1u);
  ASSERT_EQ(cap.frames.size(), 12u);
  EXPECT_LT((cap.cameras[0].K - g.K).cwiseAbs().maxCoeff(), 1e-6);
  const double w = worst_px(views, cap, rep);
  std::printf("P text: worst reprojection difference %.2e px\n", w);
  EXPECT_LT(w, 0.01);
  // The ring's axis is the table's z: every frame turns about it.
  for (const auto& f : cap.frames) EXPECT_NEAR(f.table_to_world(2, 2), 1.0, 1e-9);
  EXPECT_NEAR(rep.set_from_table(2, 2), 1.0, 1e-9);
  // The images are the views' own, unflipped.
  const cv::Mat img = cap.load_image(0, 3);
  EXPECT_GT(img.at<cv::Vec3b>(100, 100)[0], 250);
}

TEST(ImportViews, MiddleburyParFilesRoundTrip) {
  test::TempDir tmp;
  const Ring g = ring(8, tmp / "images");
  {
    std::ofstream par(tmp / "set_par.txt");
    par << g.views.size() << "\n";
    par.precision(17);
    for (size_t i = 0; i < g.views.size(); ++i) {
      par << g.views[i].name;
      for (int k = 0; k < 9; ++k) par << " " << g.K(k / 3, k % 3);
      for (int k = 0; k < 9; ++k) par << " " << g.R[i](k / 3, k % 3);
      for (int k = 0; k < 3; ++k) par << " " << g.t[i](k);
      par << "\n";
    }
  }
  const auto views = read_middlebury_par(tmp / "set_par.txt");
  const ImportReport rep = import_views(views, tmp / "images", tmp / "cap");
  const capture::Capture cap = capture::read_capture(tmp / "cap");
  const double w = worst_px(views, cap, rep);
  std::printf("Middlebury: worst reprojection difference %.2e px\n", w);
  EXPECT_LT(w, 0.01);
  EXPECT_TRUE(rep.ring);
}

TEST(ImportViews, ALeftHandedSetIsFlipped) {
  test::TempDir tmp;
  Ring g = ring(6, tmp / "images");
  // The same views with mirrored image x axes (as a left-handed set publishes them).
  Eigen::Matrix3d F = Eigen::Matrix3d::Identity();
  F(0, 0) = -1;
  F(0, 2) = 639;
  for (auto& v : g.views) v.P = F * v.P;
  const ImportReport rep = import_views(g.views, tmp / "images", tmp / "cap");
  EXPECT_TRUE(rep.mirrored);
  ASSERT_FALSE(rep.notes.empty());
  const capture::Capture cap = capture::read_capture(tmp / "cap");
  EXPECT_LT(worst_px(g.views, cap, rep), 0.01);
  const cv::Mat img = cap.load_image(0, 0);
  EXPECT_GT(img.at<cv::Vec3b>(100, 539)[0], 250);  // the mark moved to the other side
  EXPECT_LT(img.at<cv::Vec3b>(100, 100)[1], 100);
}

TEST(ImportViews, MalformedFilesAreNamedWithTheirLine) {
  test::TempDir tmp;
  const auto error_of = [&](const std::string& text, bool par) {
    std::ofstream(tmp / "f.txt") << text;
    try {
      if (par) read_middlebury_par(tmp / "f.txt");
      else read_projection_matrices(tmp / "f.txt");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error_of("v0\n1 0 0 0\n0 1 0 0\n0 2 0 0\n", false).find("f.txt:4: the projection matrix has rank < 3"),
            std::string::npos);
  EXPECT_NE(error_of("v0\n1 0 0 0\n0 1 0\n", false).find("f.txt:3: row 2"), std::string::npos);
  EXPECT_NE(error_of("v0\n1 0 0 0\n", false).find("ends after 1 rows"), std::string::npos);
  std::string line = "a.png";
  for (int i = 0; i < 20; ++i) line += " 1";
  EXPECT_NE(error_of("1\n" + line + "\n", true).find("f.txt:2: expected a name and 21 numbers"), std::string::npos);
  const std::string identity = "a.png 1 0 0 0 1 0 0 0 1 1 0 0 0 1 0 0 0 1 0 0 1";
  EXPECT_NE(error_of("2\n" + identity + "\n", true).find("says 2 views, holds 1"), std::string::npos);
}

TEST(ImportViews, OpenCvYamlAndXmlRoundTrip) {
  test::TempDir tmp;
  Ring g = ring(10, tmp / "images");
  const std::vector<double> dist{-0.21, 0.05, 0.001, -0.002, 0.01};
  for (auto& v : g.views) v.distortion = dist;
  for (const char* file : {"views.yml", "views.xml"}) {
    write_opencv_views(tmp / file, g.views);
    const auto views = read_opencv_views(tmp / file);
    ASSERT_EQ(views.size(), g.views.size());
    EXPECT_EQ(views[4].name, "view04.png");
    EXPECT_EQ(views[4].distortion, dist);
    const fs::path out = tmp / (std::string("cap_") + file);
    const ImportReport rep = import_views(views, tmp / "images", out);
    EXPECT_TRUE(rep.one_camera);
    EXPECT_TRUE(rep.ring);
    const capture::Capture cap = capture::read_capture(out);
    ASSERT_EQ(cap.cameras.size(), 1u);
    EXPECT_EQ(cap.cameras[0].distortion, dist);
    // Without distortion the capture's K [R|t] must project as each view's P did.
    capture::Capture pinhole = cap;
    pinhole.cameras[0].distortion.clear();
    const double w = worst_px(views, pinhole, rep);
    std::printf("%s: worst reprojection difference %.2e px\n", file, w);
    EXPECT_LT(w, 0.01);
  }
}

TEST(ImportViews, OpenCvViewsTakeRvecOrPAndAMirroredSetFlipsTheDistortion) {
  test::TempDir tmp;
  Ring g = ring(6, tmp / "images");
  {
    cv::FileStorage fs((tmp / "mixed.yml").string(), cv::FileStorage::WRITE);
    fs << "views" << "[";
    for (size_t i = 0; i < g.views.size(); ++i) {
      cv::Mat P;
      Eigen::Matrix3d F = Eigen::Matrix3d::Identity();  // a left-handed set: image x mirrored
      F(0, 0) = -1;
      F(0, 2) = 639;
      const P34 Pm = F * g.views[i].P;
      cv::eigen2cv(Pm, P);
      fs << "{" << "name" << g.views[i].name << "P" << P;
      fs << "D" << cv::Mat(std::vector<double>{0.1, 0.0, 0.003, 0.004}).t() << "}";
    }
    fs << "]";
  }
  const auto views = read_opencv_views(tmp / "mixed.yml");
  const ImportReport rep = import_views(views, tmp / "images", tmp / "cap");
  EXPECT_TRUE(rep.mirrored);
  const capture::Capture cap = capture::read_capture(tmp / "cap");
  EXPECT_EQ(cap.cameras[0].distortion, (std::vector<double>{0.1, 0.0, 0.003, -0.004}));
  // rvec and tvec, as solvePnP returns them, give the same P as R and T.
  {
    cv::FileStorage fs((tmp / "rvec.yml").string(), cv::FileStorage::WRITE);
    cv::Mat K, R, r, t;
    cv::eigen2cv(g.K, K);
    cv::eigen2cv(g.R[2], R);
    cv::eigen2cv(g.t[2], t);
    cv::Rodrigues(R, r);
    fs << "views" << "[" << "{" << "K" << K << "rvec" << r << "tvec" << t << "}" << "]";
  }
  const auto rv = read_opencv_views(tmp / "rvec.yml");
  ASSERT_EQ(rv.size(), 1u);
  EXPECT_EQ(rv[0].name, "0");
  const P34 want = g.views[2].P;
  EXPECT_LT((rv[0].P - want).cwiseAbs().maxCoeff(), 1e-9 * want.cwiseAbs().maxCoeff());
}

TEST(ImportViews, MalformedOpenCvFilesNameTheViewAndKey) {
  test::TempDir tmp;
  const auto error_of = [&](const std::string& text) {
    std::ofstream(tmp / "f.yml") << "%YAML:1.0\n---\n" << text;
    try {
      read_opencv_views(tmp / "f.yml");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string K = "camera_matrix: !!opencv-matrix {rows: 3, cols: 3, dt: d, data: [800, 0, 320, 0, 800, 240, 0, 0, 1]}";
  const std::string R = "R: !!opencv-matrix {rows: 3, cols: 3, dt: d, data: [1, 0, 0, 0, 1, 0, 0, 0, 1]}";
  const std::string T = "T: !!opencv-matrix {rows: 3, cols: 1, dt: d, data: [0, 0, 2]}";
  EXPECT_NE(error_of("cameras: []\n").find("no \"views\" sequence"), std::string::npos);
  EXPECT_NE(error_of("views:\n  - {name: a.png, " + R + ", " + T + "}\n").find("view 0 (\"a.png\"): neither \"P\" nor"),
            std::string::npos);
  EXPECT_NE(error_of("views:\n  - {" + K + ", " + T + "}\n").find("no rotation"), std::string::npos);
  EXPECT_NE(error_of("views:\n  - {" + K + ", " + R + "}\n").find("no translation"), std::string::npos);
  EXPECT_NE(error_of("views:\n  - {" + K + ", R: !!opencv-matrix {rows: 3, cols: 3, dt: d, data: [2, 0, 0, 0, 1, 0, 0, 0, 1]}, " +
                     T + "}\n")
                .find("R is not a rotation"),
            std::string::npos);
  EXPECT_NE(error_of("views:\n  - {P: !!opencv-matrix {rows: 3, cols: 4, dt: d, data: [1, 0, 0, 0, 0, 1, 0, 0, 0, 2, 0, 0]}}\n")
                .find("rank < 3"),
            std::string::npos);
  EXPECT_NE(error_of("views:\n  - {P: !!opencv-matrix {rows: 3, cols: 3, dt: d, data: [1, 0, 0, 0, 1, 0, 0, 0, 1]}}\n")
                .find("P is 3x3, expected 3x4"),
            std::string::npos);
  EXPECT_NE(error_of("views:\n  - {" + K + ", " + R + ", " + T +
                     ", D: !!opencv-matrix {rows: 1, cols: 3, dt: d, data: [0, 0, 0]}}\n")
                .find("3 distortion coefficients"),
            std::string::npos);
  EXPECT_NE(error_of("views: [ {P: [1, 2]} ]\n").find("\"P\" is not a matrix"), std::string::npos);
}
