#pragma once
// The generator's rendering of one posed subject through a camera: a colour image and a mask,
// ideal or realistic (RenderKind in synth.hpp). Owns a headless GL context on the calling thread.
#include <memory>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "core/capture/camera.hpp"
#include "core/geometry/mesh.hpp"
#include "core/synth/synth.hpp"

namespace tt::synth {

/// The supersampling factor (per axis) of realistic rendering at width x height: 4, or less
/// where 4x4 would pass 16384 px a side or 64 million pixels.
int realistic_supersampling(int width, int height);

/// Realistic images from a supersampled rendering (factor f): the colour box-filtered to
/// 1/f size, and the mask of the pixels more than half of whose samples see the subject
/// (exactly half: pixels with x + y even). `coverage` holds 255 where a sample sees the subject.
void downsample(const cv::Mat& colour_big, const cv::Mat& coverage, int f, cv::Mat& colour, cv::Mat& mask);

/// A camera seeing the same scene at f times the resolution (pixel centres at integers).
capture::Camera supersampled(const capture::Camera& cam, int f);

class FrameRenderer {
 public:
  FrameRenderer(const SynthOptions& o, const Subject& subject);
  ~FrameRenderer();
  FrameRenderer(const FrameRenderer&) = delete;
  FrameRenderer& operator=(const FrameRenderer&) = delete;

  /// The subject posed for one frame (table frame) and the table's rotation into the world.
  void set_pose(const std::vector<geometry::Vec3f>& vertices, const Eigen::Matrix3d& table_to_world);
  /// Colour (CV_8UC3 BGR) and mask (CV_8UC1 0/255) of the current pose through `cam`.
  void render(const capture::Camera& cam, const Eigen::Matrix4d& cam_from_table, cv::Mat& colour, cv::Mat& mask);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tt::synth
