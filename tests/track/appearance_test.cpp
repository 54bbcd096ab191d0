// The fast tracker's appearance term (FastOptions::photo_weight) on a motion no silhouette can
// see: a textured upright cylinder that spins about its own axis on the turntable. Every spin
// gives the same silhouettes, so the silhouette terms leave the spin where it starts; the
// appearance term (the same surface point shows the same texture in consecutive frames of a
// camera) recovers the spin of every frame relative to frame 0.
#include <gtest/gtest.h>

#include <cmath>

#include "core/track/capsule_figure.hpp"
#include "core/track/tracker.hpp"
#include "core/util/error.hpp"

using namespace tt;
using namespace tt::track;

namespace {

constexpr double kRadius = 0.3, kZ0 = 0.45, kZ1 = 1.45;
constexpr int kSegments = 96, kRings = 24;

// Texture of the cylinder in its own frame: a pattern around the side and on the caps.
double side_texture(double phi, double z) { return 128 + 70 * std::sin(8 * phi) * std::cos(2 * M_PI * z / 0.25); }
double cap_texture(double x, double y) { return 128 + 70 * std::sin(12 * x) * std::sin(12 * y); }

body::SkinnedModel cylinder_model() {
  body::SkinnedModel m;
  body::Bone root;
  root.name = "root";
  root.tip = Eigen::Vector3d(0, 0, 1);
  body::Dof spin;
  spin.type = body::DofType::kRotation;
  spin.axis = 2;
  spin.lo = -45;
  spin.hi = 45;
  root.dofs = {spin};
  m.skeleton.bones = {root};
  auto& v = m.rest.vertices;
  auto& f = m.rest.triangles;
  for (int i = 0; i <= kRings; ++i)
    for (int j = 0; j < kSegments; ++j) {
      const double phi = 2 * M_PI * j / kSegments, z = kZ0 + (kZ1 - kZ0) * i / kRings;
      v.push_back(geometry::Vec3f(static_cast<float>(kRadius * std::cos(phi)), static_cast<float>(kRadius * std::sin(phi)),
                                  static_cast<float>(z)));
    }
  auto id = [](int i, int j) { return i * kSegments + (j % kSegments); };
  for (int i = 0; i < kRings; ++i)
    for (int j = 0; j < kSegments; ++j) {
      f.push_back({id(i, j), id(i, j + 1), id(i + 1, j + 1)});
      f.push_back({id(i, j), id(i + 1, j + 1), id(i + 1, j)});
    }
  const int bottom = static_cast<int>(v.size());
  v.push_back(geometry::Vec3f(0, 0, static_cast<float>(kZ0)));
  const int top = static_cast<int>(v.size());
  v.push_back(geometry::Vec3f(0, 0, static_cast<float>(kZ1)));
  for (int j = 0; j < kSegments; ++j) {
    f.push_back({bottom, id(0, j + 1), id(0, j)});
    f.push_back({top, id(kRings, j), id(kRings, j + 1)});
  }
  m.weights.bone.assign(v.size(), {0, -1, -1, -1});
  m.weights.weight.assign(v.size(), {1.f, 0.f, 0.f, 0.f});
  return m;
}

// Mask and grey image of the spinning cylinder, ray-cast at every pixel centre (no distortion).
void render(const TrackInput& in, int t, int k, double spin_deg, cv::Mat& mask, cv::Mat& bgr) {
  const capture::Camera& cam = in.camera(k);
  const Eigen::Matrix4d table_from_camera = in.camera_from_table(k, t).inverse();
  const Eigen::Vector3d o = table_from_camera.topRightCorner<3, 1>();
  const Eigen::Matrix3d R = table_from_camera.topLeftCorner<3, 3>();
  const double s = spin_deg * M_PI / 180;
  mask = cv::Mat(cam.height, cam.width, CV_8UC1, cv::Scalar(0));
  bgr = cv::Mat(cam.height, cam.width, CV_8UC3, cv::Scalar(40, 40, 40));
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width; ++x) {
      const Eigen::Vector3d d =
          R * Eigen::Vector3d((x - cam.K(0, 2)) / cam.K(0, 0), (y - cam.K(1, 2)) / cam.K(1, 1), 1.0).normalized();
      double best = 1e300, value = 0;
      // Side: |o_xy + l d_xy| = r.
      const double a = d.x() * d.x() + d.y() * d.y(), b = 2 * (o.x() * d.x() + o.y() * d.y()),
                   c = o.x() * o.x() + o.y() * o.y() - kRadius * kRadius, disc = b * b - 4 * a * c;
      if (a > 1e-12 && disc >= 0) {
        const double l = (-b - std::sqrt(disc)) / (2 * a);
        const Eigen::Vector3d p = o + l * d;
        if (l > 0 && p.z() >= kZ0 && p.z() <= kZ1) {
          best = l;
          value = side_texture(std::atan2(p.y(), p.x()) - s, p.z());
        }
      }
      // Caps.
      for (double zc : {kZ0, kZ1}) {
        if (std::abs(d.z()) < 1e-12) continue;
        const double l = (zc - o.z()) / d.z();
        const Eigen::Vector3d p = o + l * d;
        if (l > 0 && l < best && p.head<2>().norm() <= kRadius) {
          best = l;
          const double cx = std::cos(-s) * p.x() - std::sin(-s) * p.y(), cy = std::sin(-s) * p.x() + std::cos(-s) * p.y();
          value = cap_texture(cx, cy);
        }
      }
      if (best < 1e299) {
        mask.at<uchar>(y, x) = 255;
        const auto g = cv::saturate_cast<uchar>(value);
        bgr.at<cv::Vec3b>(y, x) = cv::Vec3b(g, g, g);
      }
    }
}

struct SpinScene {
  body::SkinnedModel model = cylinder_model();
  TrackInput rig;
  std::vector<double> spin;  // true spin per frame, degrees
};

SpinScene spin_scene(int frames) {
  SpinScene s;
  s.rig = capsule_rig(frames, 480, 360, 12.0, false);
  s.rig.photo.assign(static_cast<size_t>(frames), std::vector<cv::Mat>(2));
  for (int t = 0; t < frames; ++t) {
    s.spin.push_back(5.0 * std::sin(2 * M_PI * t / 6.0 + 0.5));
    for (int k = 0; k < 2; ++k) {
      cv::Mat bgr;
      render(s.rig, t, k, s.spin.back(), s.rig.masks[t][k], bgr);
      s.rig.photo[t][k] = photometric_image(bgr);
    }
  }
  return s;
}

// Mean |(θ_t - θ_0) - (s_t - s_0)| over frames t > 0: the spin relative to frame 0 (a constant
// spin of every frame is seen by neither term).
double relative_spin_error(const SpinScene& s, const std::vector<Eigen::VectorXd>& poses) {
  double e = 0;
  for (size_t t = 1; t < poses.size(); ++t) e += std::abs((poses[t][0] - poses[0][0]) - (s.spin[t] - s.spin[0]));
  return e / static_cast<double>(poses.size() - 1);
}

}  // namespace

TEST(Appearance, RecoversASpinTheSilhouettesCannotSee) {
  const SpinScene sc = spin_scene(6);
  const std::vector<Eigen::VectorXd> init(6, sc.model.skeleton.zero_pose());
  TrackOptions off;
  off.fast.pyramid = {1};
  TrackOptions on = off;
  on.fast.photo_weight = 2.0;
  const TrackResult r_off = track::track(sc.model, sc.rig, init, off);
  const TrackResult r_on = track::track(sc.model, sc.rig, init, on);
  const double e0 = relative_spin_error(sc, init), e_off = relative_spin_error(sc, r_off.poses),
               e_on = relative_spin_error(sc, r_on.poses);
  std::printf("relative spin error: start %.2f deg, silhouettes only %.2f deg, with the appearance term %.2f deg "
              "(%ld samples, %ld pairs, gradient scale %.1f)\n",
              e0, e_off, e_on, r_on.photo_samples, r_on.photo_pairs, r_on.photo_scale);
  for (size_t t = 0; t < r_on.poses.size(); ++t)
    std::printf("  frame %zu: true %.2f, tracked %.2f (silhouettes only %.2f)\n", t, sc.spin[t] - sc.spin[0],
                r_on.poses[t][0] - r_on.poses[0][0], r_off.poses[t][0] - r_off.poses[0][0]);
  EXPECT_EQ(r_off.photo_pairs, 0);
  EXPECT_GT(r_on.photo_pairs, 1000);
  EXPECT_GT(e_off, 0.6 * e0);  // the silhouettes do not see the spin
  EXPECT_LT(e_on, 0.15 * e0);
  EXPECT_LT(e_on, 0.5);
  // The silhouettes stay as well fitted as without the term.
  EXPECT_LT(r_on.final.sil, r_off.final.sil * 1.1 + 1e-4);
}

TEST(Appearance, WithoutImagesTheTermIsOffAndMissizedImagesAreInputErrors) {
  SpinScene sc = spin_scene(3);
  const std::vector<Eigen::VectorXd> init(3, sc.model.skeleton.zero_pose());
  TrackOptions on;
  on.fast.pyramid = {1};
  on.fast.photo_weight = 2.0;
  const cv::Mat good = sc.rig.photo[1][1];
  sc.rig.photo[1][1] = cv::Mat(10, 10, CV_32F, cv::Scalar(0));
  EXPECT_THROW(track::track(sc.model, sc.rig, init, on), InputError);
  sc.rig.photo[1][1] = good;
  sc.rig.photo[2].pop_back();  // one view short
  EXPECT_THROW(track::track(sc.model, sc.rig, init, on), InputError);
  sc.rig.photo.clear();
  const TrackResult r = track::track(sc.model, sc.rig, init, on);
  EXPECT_EQ(r.photo_pairs, 0);
  EXPECT_EQ(r.photo_samples, 0);
}
