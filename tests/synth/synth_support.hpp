#pragma once
// Shared helpers of the synth tests: the test subject, small captures, mask comparisons.
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/capture/capture.hpp"
#include "core/synth/mannequin.hpp"
#include "core/synth/synth.hpp"

namespace tt::test {

/// Intersection over union of two 0/255 masks.
double mask_iou(const cv::Mat& a, const cv::Mat& b);

/// The mannequin on the test skeleton (built once).
const synth::Subject& test_subject();

/// The bodies to check: the mannequin, and MakeHuman and CesiumMan when the shared data holds
/// them (each absent one printed as skipped).
std::vector<synth::Subject> subjects_at_hand();

/// Small, fast options: `frames` frames of w x h.
synth::SynthOptions small_options(int frames, int w, int h, synth::MotionKind motion, std::uint64_t seed = 7);

/// Worst IoU over all cameras and frames between the masks and the ground-truth meshes rendered
/// through the capture's own cameras (or `cameras` when given); prints per-camera minima.
double worst_reprojection_iou(const capture::Capture& cap, const std::vector<capture::Camera>* cameras = nullptr);

/// Reads every file under `dir` into one map (relative path -> bytes).
std::map<std::string, std::string> read_tree(const std::filesystem::path& dir);

}  // namespace tt::test
