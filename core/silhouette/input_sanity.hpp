#pragma once
// Input sanity (issue 26): per camera and frame, silhouettes that cover nearly the whole image
// or nothing, silhouettes cut by the image border, cameras that do not look at the table, and
// turntable poses that do not form a ring. `turntable check` and the pipeline's silhouettes
// stage both call check_input; an error is an InputError naming the camera and frames, the
// rest are warning lines (report.json `warnings`).
#include <functional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/capture/capture.hpp"
#include "core/silhouette/capture_silhouettes.hpp"

namespace tt::silhouette {

/// A mask covering more of its image than this is a failed segmentation (the backdrop was taken
/// for the subject); one covering less than kEmptyCoverage holds no subject.
constexpr double kFullCoverage = 0.95;
constexpr double kEmptyCoverage = 0.0005;
/// A silhouette touches the border when at least this many of its pixels lie on one edge row or
/// column (a stray pixel of segmentation noise does not count).
constexpr int kBorderMinPx = 3;

/// What one mask shows: its share of the image and its pixels on each image edge.
struct MaskLook {
  double coverage = 0;
  int border_px[4] = {0, 0, 0, 0};  // top, bottom, left, right
};
MaskLook look_at_mask(const cv::Mat& mask);

struct InputFindings {
  std::vector<std::string> warnings;  // one line each, naming camera and frames
  std::vector<int> excluded;          // reconstruct cameras whose masks are (nearly) full
};

/// Checks the masks of `cameras` at every frame (mask_of(c, t): CV_8UC1, >= 128 inside) and the
/// capture's geometry (cameras looking at the table, a ring of table poses). Throws InputError
/// for an empty silhouette in a reconstruct camera (it would carve the whole model away) and
/// when every reconstruct camera's masks are full. A reconstruct camera with a full mask is
/// left out of the reconstruction (`excluded`, with a warning); the rest are warnings.
InputFindings check_input(const capture::Capture& cap, const std::vector<int>& cameras,
                          const std::function<cv::Mat(int, int)>& mask_of);

/// Warnings about the capture's geometry alone: a camera whose view misses the turntable's axis,
/// table poses that are not one rotation about a fixed axis in steady steps of one direction.
std::vector<std::string> check_geometry(const capture::Capture& cap);

/// The pipeline's check (silhouettes stage): every existing image's size against its camera's,
/// then check_input on the set's silhouettes and the holdout cameras' masks where present. The
/// cameras it excludes are removed from `sils`.
InputFindings check_silhouette_set(const capture::Capture& cap, SilhouetteSet& sils);

/// "0-3, 7, 9": frame numbers as ranges.
std::string frame_list(const std::vector<int>& frames);
}  // namespace tt::silhouette
