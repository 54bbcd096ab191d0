#include "core/synth/noise.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>
#include <opencv2/imgproc.hpp>

#include "core/silhouette/silhouette.hpp"
#include "core/synth/random.hpp"

namespace tt::synth {

cv::Mat noisy_mask(const cv::Mat& mask, std::uint64_t seed, const MaskNoise& n) {
  CV_Assert(mask.type() == CV_8UC1);
  // Signed distance to the boundary, positive inside, the boundary itself at 0.
  const cv::Mat sd = -silhouette::signed_distance(mask, false);
  // A smooth random boundary shift: uniform values on a 12 px lattice, cubic interpolation.
  Rng rng = Rng::stream(seed, 0x6d61736bULL);  // "mask"
  const int cell = 12;
  cv::Mat coarse(mask.rows / cell + 3, mask.cols / cell + 3, CV_32F);
  const double amp = n.boundary_px * 4.0 / 3.0;
  for (int y = 0; y < coarse.rows; ++y)
    for (int x = 0; x < coarse.cols; ++x) coarse.at<float>(y, x) = static_cast<float>(rng.uniform(-amp, amp));
  cv::Mat field;
  cv::resize(coarse, field, cv::Size(coarse.cols * cell, coarse.rows * cell), 0, 0, cv::INTER_CUBIC);
  field = field(cv::Rect(cell, cell, mask.cols, mask.rows));
  cv::Mat res(mask.size(), CV_8UC1);
  const float lim = static_cast<float>(std::min(2.0, std::max(amp, 0.0)));
  for (int y = 0; y < mask.rows; ++y) {
    const float* s = sd.ptr<float>(y);
    const float* f = field.ptr<float>(y);
    uchar* r = res.ptr<uchar>(y);
    for (int x = 0; x < mask.cols; ++x) r[x] = s[x] + std::clamp(f[x], -lim, lim) > 0.f ? 255 : 0;
  }
  // Holes inside and specks outside near the subject, 1-2 px in radius.
  auto scatter = [&](int count, float lo, float hi, uchar value) {
    for (int placed = 0, tries = 0; placed < count && tries < 20000; ++tries) {
      const int x = rng.below(mask.cols), y = rng.below(mask.rows);
      const float s = sd.at<float>(y, x);
      if (s < lo || s > hi) continue;
      cv::circle(res, cv::Point(x, y), 1 + rng.below(2), cv::Scalar(value), cv::FILLED, cv::LINE_8);
      ++placed;
    }
  };
  scatter(n.holes, 5.f, 1e9f, 0);
  scatter(n.specks, -30.f, -6.f, 255);
  return res;
}

void add_colour_noise(cv::Mat& bgr, std::uint64_t seed, double sigma) {
  CV_Assert(bgr.type() == CV_8UC3);
  Rng rng = Rng::stream(seed, 0x636f6c6f7572ULL);  // "colour"
  cv::RNG cvrng(rng.next() | 1ULL);
  cv::Mat noise(bgr.size(), CV_32FC3);
  cvrng.fill(noise, cv::RNG::NORMAL, cv::Scalar::all(0), cv::Scalar::all(sigma));
  const cv::Scalar gain(1.0 + 0.02 * rng.normal(), 1.0 + 0.02 * rng.normal(), 1.0 + 0.02 * rng.normal());
  cv::Mat f;
  bgr.convertTo(f, CV_32FC3);
  cv::multiply(f, gain, f);
  f += noise;
  f.convertTo(bgr, CV_8UC3);  // saturating
}

capture::Camera perturb_camera(const capture::Camera& cam, std::uint64_t seed, double shift_px, double rotation_deg) {
  Rng rng = Rng::stream(seed, 0x63616c6962ULL);  // "calib"
  capture::Camera c = cam;
  const double phi = rng.uniform(0.0, 2.0 * M_PI);
  c.K(0, 2) += shift_px * std::cos(phi);
  c.K(1, 2) += shift_px * std::sin(phi);
  Eigen::Vector3d axis(rng.normal(), rng.normal(), rng.normal());
  if (axis.norm() < 1e-9) axis = Eigen::Vector3d::UnitX();
  const Eigen::Matrix3d dR = Eigen::AngleAxisd(rotation_deg * M_PI / 180.0, axis.normalized()).toRotationMatrix();
  c.world_to_camera.topLeftCorner<3, 3>() = dR * cam.world_to_camera.topLeftCorner<3, 3>();
  c.world_to_camera.topRightCorner<3, 1>() = dR * cam.world_to_camera.topRightCorner<3, 1>();
  return c;
}

}  // namespace tt::synth
