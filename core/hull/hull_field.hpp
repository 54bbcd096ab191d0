#pragma once
// The visual hull as a scalar field (paper Sec. 3 and 3.3).
//
// A piece is a rigid part with its own frame (the whole subject for the plain hull; one bone for
// refinement, Eq. 7: P^b_i,t = P_i,t M_b(θ_t), here camera_from_piece = world_to_camera *
// table_to_world_t * M_b(θ_t)). Its field at a point X of its frame is
//     f_piece(X) = max( box_sdf(X), max_views sdf_view(project_view(X)) * z / f )
// (with outlier_views = k: the (k+1)-th largest view value instead of the largest)
// i.e. the signed silhouette distance (pixels, negative inside) turned into metres at the
// point's depth, clipped to the piece's box (outside the box is outside). The union of pieces
// (G = ∪_b G_b) is the minimum over pieces of f_piece evaluated at the point brought into each
// piece's frame. The zero level set is the hull surface; values are exact near it and clipped
// far away (they only need the right sign there).
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/capture/camera.hpp"
#include "core/geometry/mesh.hpp"
#include "core/silhouette/silhouette.hpp"

namespace tt::hull {

/// Keeps a[0..m) as the m largest values seen, largest first; a[m - 1] is the m-th largest
/// (the "(outlier_views + 1)-th largest view value" of the fields; start a[] at -inf).
inline void add_top(double* a, int m, double x) {
  if (x <= a[m - 1]) return;
  int i = m - 1;
  for (; i > 0 && a[i - 1] < x; --i) a[i] = a[i - 1];
  a[i] = x;
}

/// One observation of a piece: a silhouette and the camera that saw it.
struct View {
  std::shared_ptr<const silhouette::Silhouette> silhouette;
  capture::Camera camera;
  Eigen::Matrix4d camera_from_piece = Eigen::Matrix4d::Identity();
};

/// A rigid piece: its views, its box (in its own frame), and where it goes in the output frame.
struct Piece {
  std::string name;                                               // for messages ("bone 3", "hull")
  Eigen::Matrix4d table0_from_piece = Eigen::Matrix4d::Identity();  // piece frame -> output frame
  geometry::Box3 box;  // in the piece frame; invalid (default) = find it from the views
  std::vector<View> views;
  /// Views a point may fall outside of and still belong to the piece: the field takes the
  /// (outlier_views + 1)-th largest view value instead of the largest (0 = the plain visual
  /// hull). A few outliers keep a part whose registration is a little off in some frames (a
  /// tracked bone) from being carved by its worst frames.
  int outlier_views = 0;
};

/// A view prepared for fast evaluation (projection, distortion safety, scale).
struct PreparedView {
  Eigen::Matrix<double, 3, 4> P;  // camera_from_piece, top three rows
  double fx = 1, fy = 1, cx = 0, cy = 0, skew = 0;
  double f_eff = 1;               // sqrt(fx fy): pixels per metre at depth 1
  double f_max = 1;               // largest pixel scale, for bounds
  std::vector<double> dist;
  bool distorted = false;
  // Distortion is applied only inside a rectangle of normalised coordinates that covers the
  // image with a margin; outside it the value grows linearly (keeps the field sound where the
  // polynomial folds back). gain bounds the distortion's stretch there.
  Eigen::Vector2d valid_lo{-1e9, -1e9}, valid_hi{1e9, 1e9};
  double gain = 1.0;
  const silhouette::Silhouette* sil = nullptr;
};

/// Result of bounding the field over a ball.
enum class BallClass { kOutside, kInside, kUnknown };

/// The union-of-pieces hull field, ready to evaluate from many threads.
class HullField {
 public:
  /// clip_m: values beyond +-clip_m are clipped (early exit); use a few voxels.
  /// extra_box: optional clip in the output frame (invalid = none). Throws InputError on a
  /// piece without views or a view without silhouette.
  HullField(std::vector<Piece> pieces, double clip_m, const geometry::Box3& extra_box = {});

  int piece_count() const { return static_cast<int>(pieces_.size()); }
  const Piece& piece(int p) const { return pieces_[static_cast<size_t>(p)]; }
  double clip() const { return clip_; }

  /// Field (metres, negative inside) at Y in the output frame, clipped to [-clip, clip].
  float value(const Eigen::Vector3d& Y) const;
  /// The hull field of piece p at X in the piece's frame (box clip included), clipped to
  /// stop_at from above (returns >= stop_at as soon as it is known to be there).
  double piece_value(int p, const Eigen::Vector3d& X, double stop_at = 1e30) const;
  /// Signed pixel distance of view v of piece p at X (piece frame); +1e6 behind the camera.
  double view_px(int p, int v, const Eigen::Vector3d& X, double* depth = nullptr) const;

  /// Bounds the field over the ball of radius r around Y (output frame): kOutside when every
  /// point is provably outside, kInside when every point is provably inside, else kUnknown.
  /// margin multiplies the projected radius (safety for bilinear sampling and distortion).
  BallClass classify(const Eigen::Vector3d& Y, double r, double margin = 1.5) const;
  /// The same for one piece (X, r in the piece's frame).
  BallClass classify_piece(int p, const Eigen::Vector3d& X, double r, double margin = 1.5) const;

  /// Batch forms (view-major: each silhouette stays in cache over the batch; same results as
  /// the single-point calls). Y in the output frame.
  void values(const Eigen::Vector3d* Y, std::size_t n, float* out) const;
  void classify(const Eigen::Vector3d* Y, std::size_t n, double r, double margin, BallClass* out) const;

  /// Output-frame bounding box of the pieces' boxes (invalid if some box is invalid).
  geometry::Box3 output_box() const;

 private:
  struct Prepared {
    Eigen::Matrix4d piece_from_out;
    double scale = 1;  // largest stretch of piece_from_out's linear part
    int outliers = 0;  // Piece::outlier_views
    Eigen::Vector3d lo, hi;
    bool has_box = false;
    std::vector<PreparedView> views;
  };
  std::vector<Piece> pieces_;
  std::vector<Prepared> prep_;
  double clip_;
  geometry::Box3 extra_box_;
};

/// Prepares one view (exposed for tests and the working-volume search).
PreparedView prepare_view(const View& v);

/// Signed Euclidean distance to an axis-aligned box (negative inside).
double box_sdf(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const Eigen::Vector3d& X);

}  // namespace tt::hull
