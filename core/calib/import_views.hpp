#pragma once
// Published multi-view sets into a capture folder: per-view 3x4 projection matrices in a text
// file (a line naming the view, then the three rows of P, as the Oxford multi-view sets ship
// them) or Middlebury's `*_par.txt` (a count, then `name k11..k33 r11..r33 t1 t2 t3` per view).
// Each P is split into K [R|t] by RQ decomposition with positive focal lengths (P's overall
// sign is free). A set whose views see the object behind them with every proper decomposition
// (a left-handed set) is converted by mirroring the image x axis: the images are written
// flipped. Views that share one K become one camera with one frame per view (a camera moving
// round the object, or an object turning before it); otherwise every view is a camera of its
// own with one frame. When the view centres form a ring, the table frame's z is its axis.
#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/capture/capture.hpp"

namespace tt::calib {

namespace fs = std::filesystem;

struct ProjectionView {
  std::string name;                 // as the file names it (an image file name or an index)
  Eigen::Matrix<double, 3, 4> P;
  std::vector<double> distortion;   // OpenCV's coefficients where the file gives them
};

/// InputError "<where>: the projection matrix has rank < 3" for a P that projects no image.
void check_projection_rank(const Eigen::Matrix<double, 3, 4>& P, const std::string& where);

/// InputError naming the file and line for a malformed entry (a row without 4 numbers, a
/// missing row, a P of rank < 3).
std::vector<ProjectionView> read_projection_matrices(const fs::path& file);
std::vector<ProjectionView> read_middlebury_par(const fs::path& file);
void write_projection_matrices(const fs::path& file, const std::vector<ProjectionView>& views);

/// K (upper triangular, positive diagonal, K(2,2) = 1), R (a proper rotation) and t of one P,
/// with P ~ K [R|t] up to sign. Whether the scene then lies in front of the camera is for
/// import_views to check (it needs the scene).
void decompose_projection(const Eigen::Matrix<double, 3, 4>& P, Eigen::Matrix3d& K, Eigen::Matrix3d& R, Eigen::Vector3d& t);

struct ImportReport {
  bool mirrored = false;   // the images were flipped left to right
  bool one_camera = false; // every view shares one K
  bool ring = false;       // the table frame's z is the ring's axis
  Eigen::Matrix4d set_from_table = Eigen::Matrix4d::Identity();  // the table frame in the set's world
  std::vector<std::string> notes;
};

/// Writes a capture folder at `out` from the views and their images (found in `images_dir` by
/// the views' names, or in order when the names are indices); InputError naming what is
/// missing. Nothing is written on error.
ImportReport import_views(const std::vector<ProjectionView>& views, const fs::path& images_dir, const fs::path& out);

}  // namespace tt::calib
