#pragma once
// A multi-view set described in an OpenCV FileStorage file (YAML or XML): a sequence `views`,
// each a map with an optional `name` (its image file, else the view's place in the sorted
// image folder) and either `P` (3x4) or `camera_matrix` (alias `K`), a rotation `R` (3x3, or a
// Rodrigues vector `rvec`) and a translation `T` (aliases `t`, `tvec`), and optionally
// `distortion_coefficients` (alias `D`; 4, 5, 8 or 12 values in OpenCV's order). These are the
// names OpenCV's calibration samples write, so per-view results of calibrateCamera or
// solvePnP can be listed as they come.
#include <filesystem>
#include <vector>

#include "core/calib/import_views.hpp"

namespace tt::calib {

/// InputError naming the file, the view (index and name) and the key that is missing or
/// malformed (a matrix of the wrong size, a P or K of rank < 3, a non-finite number).
std::vector<ProjectionView> read_opencv_views(const fs::path& file);

/// Writes the views as K, R, T (and D where a view has distortion), split by RQ decomposition;
/// the extension (.yml, .yaml, .xml) picks the syntax.
void write_opencv_views(const fs::path& file, const std::vector<ProjectionView>& views);

}  // namespace tt::calib
