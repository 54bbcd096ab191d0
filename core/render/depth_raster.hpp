#pragma once
// CPU z-buffer of a (posed) mesh seen through a calibrated camera (the same projection as the
// GL camera shader: distortion per vertex, pixel centres at integers, perspective-correct
// depth), and the occlusion-edge distance map that texture baking weights by.
#include <vector>

#include <opencv2/core.hpp>

#include "core/capture/camera.hpp"
#include "core/geometry/mesh.hpp"

namespace tt::render {

/// CV_32FC1 camera-frame depth z in metres, 0 where no triangle covers the pixel centre.
cv::Mat render_depth(const std::vector<geometry::Vec3f>& vertices, const std::vector<geometry::Tri>& triangles,
                     const capture::Projector& projector);

/// Distance in pixels from every pixel to the nearest occlusion edge of the depth map
/// (coverage boundaries and depth jumps larger than jump_m) and, when `mask` is not empty,
/// to the nearest boundary of the subject mask. CV_32FC1.
cv::Mat edge_distance(const cv::Mat& depth, double jump_m, const cv::Mat& mask = cv::Mat());

}  // namespace tt::render
