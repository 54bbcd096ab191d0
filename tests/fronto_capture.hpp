#pragma once
// A capture folder of cameras 3 m in front of the table's origin, looking along +z, every frame
// at the identity turntable pose: the set-up of the image tests that draw their own pictures
// (segmentation, mask painting). capture.json is written; the images are the caller's.
#include <filesystem>
#include <string>
#include <vector>

#include "core/capture/capture.hpp"

namespace tt::test {

inline capture::Capture fronto_capture(const std::filesystem::path& root, const std::vector<std::string>& names, int w,
                                       int h, double f_px, int frames) {
  capture::Capture cap;
  cap.root = root;
  for (const std::string& name : names) {
    capture::Camera c;
    c.name = name;
    c.width = w;
    c.height = h;
    c.K << f_px, 0, (w - 1) / 2.0, 0, f_px, (h - 1) / 2.0, 0, 0, 1;
    c.world_to_camera(2, 3) = 3.0;
    cap.cameras.push_back(c);
  }
  for (int t = 0; t < frames; ++t) cap.frames.push_back({t, Eigen::Matrix4d::Identity()});
  capture::write_capture_json(cap);
  return cap;
}

}  // namespace tt::test
