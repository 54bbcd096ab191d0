#pragma once
// A camera's intrinsics in an OpenCV FileStorage file (YAML or XML), as OpenCV's calibration
// samples and `turntable calibrate intrinsics` write them: image_width, image_height,
// camera_matrix (3x3) and distortion_coefficients (4, 5, 8 or 12 values); the stereo
// sample's M1/D1 and M2/D2 when `which` is "1" or "2". capture.json names such a file as a
// camera's "intrinsics" instead of giving K, distortion, width and height.
#include <filesystem>
#include <string>

#include <opencv2/core.hpp>

#include "core/capture/camera.hpp"

namespace tt::capture {

/// An OpenCV FileStorage file opened for reading; InputError naming it (`what` says what it
/// should have been) when it cannot be read or parsed.
cv::FileStorage open_opencv_file(const std::filesystem::path& file, const std::string& what);

/// Fills cam.K, cam.distortion, cam.width and cam.height (the size only where the file gives
/// one) from the file, and *rms with its avg_reprojection_error (0 when absent); InputError
/// naming the file and the key that is missing or malformed.
void read_intrinsics_file(const std::filesystem::path& file, Camera& cam, const std::string& which = "",
                          double* rms = nullptr);

}  // namespace tt::capture
