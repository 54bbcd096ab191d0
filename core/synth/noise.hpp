#pragma once
// What real rigs add to a clean rendering (`--noise realistic`): silhouette boundaries off by
// 1–2 px, a few small holes and specks, sensor noise in the colour images, and a calibration
// that is slightly wrong (0.5 px principal point, 0.2° rotation) while the images keep the
// true cameras (generate.cpp adds the table angles' error, 0.15° sigma). All draws are
// deterministic in the seed and independent of thread order.
#include <cstdint>

#include <opencv2/core.hpp>

#include "core/capture/camera.hpp"

namespace tt::synth {

struct MaskNoise {
  double boundary_px = 1.5;  // peak boundary displacement (smooth field, |shift| <= 2 px)
  int holes = 3;             // small discs removed inside
  int specks = 3;            // small discs added outside, near the subject
};

/// A noisy copy of a 0/255 mask.
cv::Mat noisy_mask(const cv::Mat& mask, std::uint64_t seed, const MaskNoise& n = {});

/// Adds Gaussian sensor noise (sigma in grey levels) and a small per-image gain to a BGR image.
void add_colour_noise(cv::Mat& bgr, std::uint64_t seed, double sigma = 3.0);

/// The camera with its principal point moved by `shift_px` in a random direction and its
/// orientation turned by `rotation_deg` about a random axis through its centre.
capture::Camera perturb_camera(const capture::Camera& cam, std::uint64_t seed, double shift_px = 0.5,
                               double rotation_deg = 0.2);

}  // namespace tt::synth
