// Importing published multi-view sets: a ring of views written as P-matrix text and as
// Middlebury par files comes back as a capture that projects every point where the P did; a
// left-handed set comes back with flipped images; malformed files are named with their line.
#include <gtest/gtest.h>

#include <fstream>
#include <random>

#include <Eigen/Geometry>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/calib/import_views.hpp"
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
    g.views.push_back({name, (i % 2 ? -2.5 : 1.0) * P});  // P's overall sign is free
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
