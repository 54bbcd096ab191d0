#include "core/hull/hull_field.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Dense>

#include "core/util/error.hpp"

namespace tt::hull {

namespace {
constexpr double kNear = 1e-4;     // metres in front of the camera centre
constexpr double kBehindPx = 1e6;  // value of a point behind a camera
constexpr int kMaxOutliers = 15;

/// Pixel radius within which a view's projection of a ball (radius r, camera-frame centre c,
/// z = c.z() > r) stays: |Δ(x/z, y/z)| <= r (1 + |n|) / (z - r), scaled by the view's largest
/// pixel scale and distortion stretch, with margin and half a pixel of sampling. sqrt, not
/// std::hypot: the values are bounded and this runs for every cell and view.
inline double ball_radius_px(const PreparedView& pv, const Eigen::Vector3d& c, double r, double margin) {
  const double n = std::sqrt(c.x() * c.x() + c.y() * c.y()) / c.z();
  return margin * pv.gain * pv.f_max * r * (1.0 + n) / (c.z() - r) + 0.5;
}
}  // namespace

double box_sdf(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const Eigen::Vector3d& X) {
  const Eigen::Vector3d c = 0.5 * (lo + hi), h = 0.5 * (hi - lo);
  const Eigen::Vector3d q = (X - c).cwiseAbs() - h;
  const double outside = q.cwiseMax(0.0).norm();
  const double inside = std::min(q.maxCoeff(), 0.0);
  return outside + inside;
}

PreparedView prepare_view(const View& v) {
  PreparedView p;
  const auto& cam = v.camera;
  p.P = v.camera_from_piece.topRows<3>();
  p.fx = cam.K(0, 0);
  p.fy = cam.K(1, 1);
  p.cx = cam.K(0, 2);
  p.cy = cam.K(1, 2);
  p.skew = cam.K(0, 1);
  p.f_eff = std::sqrt(std::abs(p.fx * p.fy));
  p.f_max = std::max(std::abs(p.fx), std::abs(p.fy)) + std::abs(p.skew);
  p.dist = cam.distortion;
  p.distorted = cam.has_distortion();
  p.sil = v.silhouette.get();
  if (!p.distorted) return p;
  // Normalised rectangle covering the undistorted image, with a margin.
  auto to_norm = [&](double u, double vv) {
    const double yn = (vv - p.cy) / p.fy;
    const double xn = (u - p.cx - p.skew * yn) / p.fx;
    return capture::undistort_normalized(p.dist, Eigen::Vector2d(xn, yn));
  };
  Eigen::Vector2d lo(1e30, 1e30), hi(-1e30, -1e30);
  const int steps = 32;
  for (int s = 0; s <= steps; ++s) {
    const double a = static_cast<double>(s) / steps;
    const double W = cam.width - 0.5, H = cam.height - 0.5;
    for (const Eigen::Vector2d& q : {to_norm(-0.5 + a * (W + 0.5), -0.5), to_norm(-0.5 + a * (W + 0.5), H),
                                     to_norm(-0.5, -0.5 + a * (H + 0.5)), to_norm(W, -0.5 + a * (H + 0.5))}) {
      lo = lo.cwiseMin(q);
      hi = hi.cwiseMax(q);
    }
  }
  auto jac_stats = [&](const Eigen::Vector2d& l, const Eigen::Vector2d& h, double& gain, double& min_det) {
    gain = 0;
    min_det = 1e30;
    const int n = 24;
    for (int i = 0; i <= n; ++i)
      for (int j = 0; j <= n; ++j) {
        const Eigen::Vector2d x = l + (h - l).cwiseProduct(Eigen::Vector2d(double(i) / n, double(j) / n));
        const double e = 1e-6;
        Eigen::Matrix2d J;
        J.col(0) = (capture::distort_normalized(p.dist, x + Eigen::Vector2d(e, 0)) - capture::distort_normalized(p.dist, x - Eigen::Vector2d(e, 0))) / (2 * e);
        J.col(1) = (capture::distort_normalized(p.dist, x + Eigen::Vector2d(0, e)) - capture::distort_normalized(p.dist, x - Eigen::Vector2d(0, e))) / (2 * e);
        const Eigen::JacobiSVD<Eigen::Matrix2d> svd(J);
        gain = std::max(gain, svd.singularValues()(0));
        min_det = std::min(min_det, J.determinant());
      }
  };
  for (double margin : {0.15, 0.05, 0.0}) {
    const Eigen::Vector2d m = margin * (hi - lo);
    double gain = 0, min_det = 0;
    jac_stats(lo - m, hi + m, gain, min_det);
    p.valid_lo = lo - m;
    p.valid_hi = hi + m;
    p.gain = 1.05 * std::max(gain, 1.0);
    if (min_det > 0) break;  // the model does not fold inside the rectangle
  }
  return p;
}

HullField::HullField(std::vector<Piece> pieces, double clip_m, const geometry::Box3& extra_box)
    : pieces_(std::move(pieces)), clip_(clip_m), extra_box_(extra_box) {
  for (const Piece& pc : pieces_) {
    const std::string name = pc.name.empty() ? "piece" : pc.name;
    if (pc.views.empty()) input_error("hull: " + name + " has no views");
    Prepared pr;
    pr.piece_from_out = pc.table0_from_piece.inverse();
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(pr.piece_from_out.topLeftCorner<3, 3>());
    pr.scale = svd.singularValues()(0);
    pr.has_box = pc.box.valid();
    if (pc.outlier_views < 0 || pc.outlier_views > kMaxOutliers || pc.outlier_views >= static_cast<int>(pc.views.size()))
      input_error("hull: " + name + ": outlier_views must be in [0, views) (got " + std::to_string(pc.outlier_views) + ")");
    pr.outliers = pc.outlier_views;
    if (pr.has_box) {
      pr.lo = pc.box.lo.cast<double>();
      pr.hi = pc.box.hi.cast<double>();
    }
    for (size_t v = 0; v < pc.views.size(); ++v) {
      const View& view = pc.views[v];
      if (!view.silhouette || view.silhouette->empty())
        input_error("hull: " + name + " view " + std::to_string(v) + " (camera " + view.camera.name + ") has no silhouette");
      if (view.silhouette->width() != view.camera.width || view.silhouette->height() != view.camera.height)
        input_error("hull: " + name + " view " + std::to_string(v) + ": silhouette size differs from camera " + view.camera.name + "'s");
      pr.views.push_back(prepare_view(view));
    }
    prep_.push_back(std::move(pr));
  }
}

double HullField::view_px(int p, int v, const Eigen::Vector3d& X, double* depth) const {
  const PreparedView& pv = prep_[static_cast<size_t>(p)].views[static_cast<size_t>(v)];
  const Eigen::Vector3d c = pv.P.leftCols<3>() * X + pv.P.col(3);
  if (depth) *depth = c.z();
  if (c.z() <= kNear) return kBehindPx;
  double xn = c.x() / c.z(), yn = c.y() / c.z();
  double extra = 0;
  if (pv.distorted) {
    const double qx = std::clamp(xn, pv.valid_lo.x(), pv.valid_hi.x());
    const double qy = std::clamp(yn, pv.valid_lo.y(), pv.valid_hi.y());
    if (qx != xn || qy != yn) extra = pv.gain * pv.f_max * std::hypot(xn - qx, yn - qy);
    const Eigen::Vector2d d = capture::distort_normalized(pv.dist, Eigen::Vector2d(qx, qy));
    xn = d.x();
    yn = d.y();
  }
  const double u = pv.fx * xn + pv.skew * yn + pv.cx;
  const double vv = pv.fy * yn + pv.cy;
  return static_cast<double>(pv.sil->sample(u, vv)) + extra;
}


double HullField::piece_value(int p, const Eigen::Vector3d& X, double stop_at) const {
  const Prepared& pr = prep_[static_cast<size_t>(p)];
  const double b = pr.has_box ? box_sdf(pr.lo, pr.hi, X) : -std::numeric_limits<double>::infinity();
  if (b >= stop_at) return b;
  const int m = pr.outliers + 1;
  double top[kMaxOutliers + 1];
  std::fill(top, top + m, -std::numeric_limits<double>::infinity());
  const int nv = static_cast<int>(pr.views.size());
  for (int i = 0; i < nv; ++i) {
    double z = 0;
    const double px = view_px(p, i, X, &z);
    // Pixels to metres at the point's depth (the zero set is unchanged: each view is scaled by a
    // positive factor), so views at different distances and the box clip share one unit.
    add_top(top, m, px * std::max(z, kNear) / pr.views[static_cast<size_t>(i)].f_eff);
    if (top[m - 1] >= stop_at) return std::max(b, top[m - 1]);
  }
  return std::max(b, top[m - 1]);
}

float HullField::value(const Eigen::Vector3d& Y) const {
  double best = clip_;
  for (size_t p = 0; p < prep_.size(); ++p) {
    const Eigen::Vector3d X = prep_[p].piece_from_out.topLeftCorner<3, 3>() * Y + prep_[p].piece_from_out.topRightCorner<3, 1>();
    best = std::min(best, piece_value(static_cast<int>(p), X, best));
  }
  if (extra_box_.valid()) best = std::max(best, box_sdf(extra_box_.lo.cast<double>(), extra_box_.hi.cast<double>(), Y));
  return static_cast<float>(std::clamp(best, -clip_, clip_));
}

BallClass HullField::classify_piece(int p, const Eigen::Vector3d& X, double r, double margin) const {
  const Prepared& pr = prep_[static_cast<size_t>(p)];
  bool box_inside = true;
  if (pr.has_box) {
    const double b = box_sdf(pr.lo, pr.hi, X);
    if (b > r) return BallClass::kOutside;
    if (b >= -r) box_inside = false;
  }
  // Outside once more than `outliers` views prove the ball outside; inside when at most
  // `outliers` views fail to prove it inside.
  int n_out = 0, n_not_in = 0;
  const int nv = static_cast<int>(pr.views.size());
  for (int i = 0; i < nv; ++i) {
    const PreparedView& pv = pr.views[static_cast<size_t>(i)];
    const Eigen::Vector3d c = pv.P.leftCols<3>() * X + pv.P.col(3);
    const double z = c.z();
    if (z + r <= kNear) {  // wholly behind the camera
      ++n_not_in;
      if (++n_out > pr.outliers) return BallClass::kOutside;
      continue;
    }
    if (z - r <= kNear) {
      ++n_not_in;
      continue;
    }
    const double r_px = ball_radius_px(pv, c, r, margin);
    const double px = view_px(p, i, X);
    if (px > r_px && ++n_out > pr.outliers) return BallClass::kOutside;
    if (px >= -r_px) ++n_not_in;
  }
  return box_inside && n_not_in <= pr.outliers ? BallClass::kInside : BallClass::kUnknown;
}

BallClass HullField::classify(const Eigen::Vector3d& Y, double r, double margin) const {
  bool extra_inside = true;
  if (extra_box_.valid()) {
    const double e = box_sdf(extra_box_.lo.cast<double>(), extra_box_.hi.cast<double>(), Y);
    if (e > r) return BallClass::kOutside;
    extra_inside = e < -r;
  }
  bool unknown = false;
  for (size_t p = 0; p < prep_.size(); ++p) {
    const Eigen::Vector3d X = prep_[p].piece_from_out.topLeftCorner<3, 3>() * Y + prep_[p].piece_from_out.topRightCorner<3, 1>();
    const BallClass c = classify_piece(static_cast<int>(p), X, r * prep_[p].scale, margin);
    if (c == BallClass::kInside) return extra_inside ? BallClass::kInside : BallClass::kUnknown;
    if (c == BallClass::kUnknown) unknown = true;
  }
  return unknown ? BallClass::kUnknown : BallClass::kOutside;
}

void HullField::values(const Eigen::Vector3d* Y, std::size_t n, float* out) const {
  std::vector<double> best(n, clip_), v(n);
  std::vector<Eigen::Vector3d> X(n);
  std::vector<std::uint32_t> active;
  active.reserve(n);
  std::vector<double> top;
  for (size_t p = 0; p < prep_.size(); ++p) {
    const Prepared& pr = prep_[p];
    active.clear();
    const int m = pr.outliers + 1;
    top.assign(n * static_cast<size_t>(m), -std::numeric_limits<double>::infinity());
    for (size_t i = 0; i < n; ++i) {
      X[i] = pr.piece_from_out.topLeftCorner<3, 3>() * Y[i] + pr.piece_from_out.topRightCorner<3, 1>();
      v[i] = pr.has_box ? box_sdf(pr.lo, pr.hi, X[i]) : -std::numeric_limits<double>::infinity();
      if (v[i] < best[i]) active.push_back(static_cast<std::uint32_t>(i));
    }
    const int nv = static_cast<int>(pr.views.size());
    for (int k = 0; k < nv && !active.empty(); ++k) {
      const double inv_f = 1.0 / pr.views[static_cast<size_t>(k)].f_eff;
      size_t keep = 0;
      for (const std::uint32_t i : active) {
        double z = 0;
        double* ti = top.data() + static_cast<size_t>(i) * m;
        add_top(ti, m, view_px(static_cast<int>(p), k, X[i], &z) * std::max(z, kNear) * inv_f);
        if (std::max(v[i], ti[m - 1]) < best[i]) active[keep++] = i;  // still below the running minimum: keep going
      }
      active.resize(keep);
    }
    for (size_t i = 0; i < n; ++i) best[i] = std::min(best[i], std::max(v[i], top[i * static_cast<size_t>(m) + m - 1]));
  }
  const bool extra = extra_box_.valid();
  for (size_t i = 0; i < n; ++i) {
    double b = best[i];
    if (extra) b = std::max(b, box_sdf(extra_box_.lo.cast<double>(), extra_box_.hi.cast<double>(), Y[i]));
    out[i] = static_cast<float>(std::clamp(b, -clip_, clip_));
  }
}

void HullField::classify(const Eigen::Vector3d* Y, std::size_t n, double r, double margin, BallClass* out) const {
  // Per cell: decided (inside for some piece, or outside for all) or still unknown.
  std::vector<std::uint8_t> inside(n, 0), unknown(n, 0), extra_inside(n, 1);
  std::vector<Eigen::Vector3d> X(n);
  std::vector<std::uint8_t> all_in(n);
  std::vector<std::uint16_t> n_out(n), n_not_in(n);
  std::vector<std::uint32_t> active;
  active.reserve(n);
  std::vector<std::uint8_t> skip(n, 0);
  if (extra_box_.valid())
    for (size_t i = 0; i < n; ++i) {
      const double e = box_sdf(extra_box_.lo.cast<double>(), extra_box_.hi.cast<double>(), Y[i]);
      if (e > r) skip[i] = 1;  // outside the output clip: outside
      extra_inside[i] = e < -r;
    }
  for (size_t p = 0; p < prep_.size(); ++p) {
    const Prepared& pr = prep_[p];
    const double rp = r * pr.scale;
    active.clear();
    for (size_t i = 0; i < n; ++i) {
      if (skip[i] || inside[i]) continue;
      X[i] = pr.piece_from_out.topLeftCorner<3, 3>() * Y[i] + pr.piece_from_out.topRightCorner<3, 1>();
      all_in[i] = 1;
      n_out[i] = n_not_in[i] = 0;
      if (pr.has_box) {
        const double b = box_sdf(pr.lo, pr.hi, X[i]);
        if (b > rp) continue;  // outside this piece
        if (b >= -rp) all_in[i] = 0;
      }
      active.push_back(static_cast<std::uint32_t>(i));
    }
    // As classify_piece: outside once more than `outliers` views prove it, inside when at most
    // `outliers` views fail to prove it inside.
    const int k_out = pr.outliers;
    const int nv = static_cast<int>(pr.views.size());
    for (int k = 0; k < nv && !active.empty(); ++k) {
      const PreparedView& pv = pr.views[static_cast<size_t>(k)];
      size_t keep = 0;
      for (const std::uint32_t i : active) {
        const Eigen::Vector3d c = pv.P.leftCols<3>() * X[i] + pv.P.col(3);
        const double z = c.z();
        if (z + rp <= kNear) {  // wholly behind the camera
          ++n_not_in[i];
          if (++n_out[i] <= k_out) active[keep++] = i;
          continue;
        }
        if (z - rp <= kNear) {
          ++n_not_in[i];
          active[keep++] = i;
          continue;
        }
        const double r_px = ball_radius_px(pv, c, rp, margin);
        const double px = view_px(static_cast<int>(p), k, X[i]);
        if (px >= -r_px) ++n_not_in[i];
        if (px > r_px && ++n_out[i] > k_out) continue;  // outside this piece
        active[keep++] = i;
      }
      active.resize(keep);
    }
    for (const std::uint32_t i : active) {  // not proven outside by this piece
      if (all_in[i] && n_not_in[i] <= k_out) inside[i] = 1;
      else unknown[i] = 1;
    }
  }
  for (size_t i = 0; i < n; ++i) {
    if (skip[i]) out[i] = BallClass::kOutside;
    else if (inside[i]) out[i] = extra_inside[i] ? BallClass::kInside : BallClass::kUnknown;
    else out[i] = unknown[i] ? BallClass::kUnknown : BallClass::kOutside;
  }
}

geometry::Box3 HullField::output_box() const {
  geometry::Box3 out;
  for (const Piece& pc : pieces_) {
    if (!pc.box.valid()) return geometry::Box3{};
    for (int c = 0; c < 8; ++c) {
      const Eigen::Vector3d x((c & 1) ? pc.box.hi.x() : pc.box.lo.x(), (c & 2) ? pc.box.hi.y() : pc.box.lo.y(),
                              (c & 4) ? pc.box.hi.z() : pc.box.lo.z());
      const Eigen::Vector3d y = pc.table0_from_piece.topLeftCorner<3, 3>() * x + pc.table0_from_piece.topRightCorner<3, 1>();
      out.extend(y.cast<float>());
    }
  }
  return out;
}

}  // namespace tt::hull
