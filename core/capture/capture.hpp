#pragma once
// A capture folder (CAPTURE_FORMAT.md, version 1): reader, writer, validation and summary.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "core/capture/camera.hpp"

namespace tt::capture {

namespace fs = std::filesystem;

struct Frame {
  int index = 0;
  Eigen::Matrix4d table_to_world = Eigen::Matrix4d::Identity();
};

struct Capture {
  fs::path root;                 // the capture folder
  std::vector<Camera> cameras;
  std::vector<Frame> frames;
  nlohmann::json extra;          // keys of capture.json this reader does not interpret

  int camera_index(const std::string& name) const;  // -1 when absent
  std::vector<int> reconstruct_cameras() const;
  std::vector<int> holdout_cameras() const;

  /// camera_from_table for camera c at frame t: world_to_camera * table_to_world_t.
  Eigen::Matrix4d camera_from_table(int c, int t) const;

  /// images/<camera>/<frame>.png (or .jpg when that is what exists).
  fs::path image_path(int c, int t) const;
  fs::path mask_path(int c, int t) const;
  fs::path background_path(int c) const;
  bool has_masks(int c) const;          // every frame of camera c has a mask file
  bool has_ground_truth() const;

  /// Loaders (InputError naming the file on failure).
  cv::Mat load_image(int c, int t) const;   // CV_8UC3, BGR
  cv::Mat load_mask(int c, int t) const;    // CV_8UC1, 0 or 255 (>= 128 is the subject)
  /// The image's size, from a PNG's header and end alone (other formats, and a PNG that looks
  /// broken, are decoded: InputError naming the file).
  cv::Size image_size(int c, int t) const;
};

/// Reads capture.json and checks everything that can be checked without opening images.
/// Throws tt::InputError with one line naming the file and key/frame/camera.
Capture read_capture(const fs::path& folder);

/// Opens every image and mask: existence, readability, size equal to the camera's, masks 8-bit.
void validate_images(const Capture& cap);

/// Writes capture.json atomically into cap.root (images are written by their producers).
void write_capture_json(const Capture& cap);

/// The manifest as JSON (the writer's content).
nlohmann::json capture_to_json(const Capture& cap);

/// Writes an image/mask atomically at the capture's path for (c, t).
void write_image(const Capture& cap, int c, int t, const cv::Mat& bgr);
void write_mask(const Capture& cap, int c, int t, const cv::Mat& mask);

/// Turntable motion estimated from the frames: mean step angle and the rotation axis (world).
struct TurntableMotion {
  double step_deg = 0;
  double step_deg_spread = 0;     // max |step - mean|
  std::vector<double> steps_deg;  // frame t-1 -> t for t = 1.. (signed about axis_world's side)
  Eigen::Vector3d axis_world = Eigen::Vector3d::UnitZ();
  bool valid = false;
};
TurntableMotion estimate_turntable_motion(const Capture& cap);

/// Human-readable and JSON summaries for `turntable check`.
nlohmann::json summarise(const Capture& cap);
std::string summary_text(const nlohmann::json& summary);

}  // namespace tt::capture
