// The fast tracker (tracker.hpp): coarse-to-fine Levenberg-Marquardt on a smooth silhouette
// surrogate of Eq. 4 plus the exact least-squares priors of Eqs. 5 and 6.
//
// Silhouette surrogate for one image at pyramid factor f (w_f x h_f pixels):
//   S = f / (w_f h_f) * [ Σ_model contour vertices k c_a ρ(D_in(u_k)) + Σ_input contour px x ρ(n_x · (x - u_nn(x))) ]
// D_in: signed distance to the input silhouette boundary (positive outside), bilinear; u_k the
// projections of model vertices on the model's outer contour (contour generators whose pixel
// touches the rendered silhouette's background); c_a = (model contour pixels) / (contour
// vertices), so both sums count per contour pixel; n_x the input boundary's outward normal,
// u_nn(x) the nearest model contour vertex (a symmetric chamfer: no bias toward a larger or a
// smaller model); ρ the Huber function (threshold FastOptions::huber_px pixels of the level). For an
// aligned pair of silhouettes a boundary offset of d pixels costs ~d^2 per contour pixel, while
// the XOR costs d: both normalised by the image area and scaled by f, the surrogate matches
// E_sil for 1-pixel offsets at every level, so α_kin and α_smooth keep their meaning.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>

#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <opencv2/imgproc.hpp>

#include "core/geometry/mesh.hpp"
#include "core/render/depth_raster.hpp"
#include "core/silhouette/silhouette.hpp"
#include "core/track/pose_jacobian.hpp"
#include "core/track/tracker.hpp"
#include "core/util/error.hpp"
#include "core/util/parallel.hpp"

namespace tt::track {

namespace {

using Clock = std::chrono::steady_clock;
using MatX = Eigen::MatrixXd;
using VecX = Eigen::VectorXd;

struct LevelImage {
  capture::Camera cam;  // scaled camera
  Eigen::Matrix4d camera_from_table;
  cv::Mat sdf;          // CV_32F signed distance, px of this level
  cv::Mat inside;       // CV_8U 0/255
  std::vector<Eigen::Vector2i> contour;  // input pixels inside with a 4-neighbour outside
  InputMask input;
  MaskBuffer model;
  ProjectedMesh projected;
};

struct MeshEdge {
  int v0, v1, f0, f1;
};

struct FrameLin {
  double surrogate = 0;  // Σ over views of S
  double xor_energy = 0; // Σ over views of XOR / (w_f h_f)
  MatX A;                // Gauss-Newton Hessian of the surrogate (D x D)
  VecX g;                // gradient (1/2 of it, i.e. J^T W r)
  std::vector<Eigen::Vector3d> feet;
  MatX Jfeet;            // (3 * points) x D
  // Appearance term (FastOptions::photo_weight): per view, the value (/ g) at each sample
  // vertex of this frame and its row d value / dθ; then the blocks of the pair (t-1, t).
  std::vector<VecX> photo_value;
  std::vector<Eigen::MatrixXf> photo_row;  // float: ~200k samples x D per set of frames
  double photo = 0;      // cost of the pair (t-1, t)
  MatX P_tt, P_pp, P_tp; // Gauss-Newton blocks (t,t), (t-1,t-1), J_t^T W J_{t-1}
  VecX pg_t, pg_p;       // gradient parts of frames t and t-1
};

capture::Camera scaled_camera(const capture::Camera& c, int f) {
  if (f == 1) return c;
  capture::Camera s = c;
  const double k = 1.0 / f;
  s.width = (c.width + f - 1) / f;
  s.height = (c.height + f - 1) / f;
  // Pixel centres at integers: u_f = (u + 0.5) / f - 0.5.
  s.K(0, 0) = c.K(0, 0) * k;
  s.K(0, 1) = c.K(0, 1) * k;
  s.K(1, 1) = c.K(1, 1) * k;
  s.K(0, 2) = (c.K(0, 2) + 0.5) * k - 0.5;
  s.K(1, 2) = (c.K(1, 2) + 0.5) * k - 0.5;
  return s;
}

/// Whether pixel (x, y) of a W x H mask is set (false outside the image).
struct MaskAt {
  const cv::Mat& m;
  int W, H;
  bool operator()(int x, int y) const { return x >= 0 && y >= 0 && x < W && y < H && m.at<uchar>(y, x) != 0; }
};

/// Model vertices (their projections) in a uniform grid of `cell`-pixel cells over the rendered
/// silhouette's box, to find the nearest one to an input contour pixel without a full scan.
class VertexGrid {
 public:
  VertexGrid(const ProjectedMesh& pm, const std::vector<int>& verts, const PixelBox& box, int cell)
      : pm_(pm), verts_(verts), cell_(cell), gx0_(box.x0 - 1), gy0_(box.y0 - 1), gw_((box.x1 - gx0_) / cell + 2),
        gh_((box.y1 - gy0_) / cell + 2), grid_(static_cast<size_t>(gw_) * gh_) {
    for (int i = 0; i < static_cast<int>(verts.size()); ++i) {
      int cx, cy;
      cell_of(pm.uv[verts[i]], cx, cy);
      grid_[static_cast<size_t>(cy) * gw_ + cx].push_back(i);
    }
  }

  /// Index (into verts) of the vertex nearest q, the lowest of equals; -1 when there is none.
  int nearest(const Eigen::Vector2f& q) const {
    int cx, cy;
    cell_of(q, cx, cy);
    int best = -1;
    double best_d2 = 1e300;
    for (int ring = 0; ring < std::max(gw_, gh_); ++ring) {
      for (int yy = cy - ring; yy <= cy + ring; ++yy)
        for (int xx = cx - ring; xx <= cx + ring; ++xx) {
          if (std::max(std::abs(yy - cy), std::abs(xx - cx)) != ring || xx < 0 || yy < 0 || xx >= gw_ || yy >= gh_)
            continue;
          for (int i : grid_[static_cast<size_t>(yy) * gw_ + xx]) {
            const double d2 = (pm_.uv[verts_[i]] - q).cast<double>().squaredNorm();
            if (d2 < best_d2 || (d2 == best_d2 && i < best)) best_d2 = d2, best = i;
          }
        }
      // Any vertex outside the searched rings is farther than ring * cell.
      if (best >= 0 && std::sqrt(best_d2) <= ring * cell_) break;
    }
    return best;
  }

 private:
  void cell_of(const Eigen::Vector2f& u, int& cx, int& cy) const {
    cx = std::clamp(static_cast<int>(std::floor((u.x() - gx0_) / cell_)), 0, gw_ - 1);
    cy = std::clamp(static_cast<int>(std::floor((u.y() - gy0_) / cell_)), 0, gh_ - 1);
  }
  const ProjectedMesh& pm_;
  const std::vector<int>& verts_;
  int cell_, gx0_, gy0_, gw_, gh_;
  std::vector<std::vector<int>> grid_;
};

LevelImage make_level_image(const cv::Mat& mask8, const capture::Camera& cam, const Eigen::Matrix4d& cft, int f) {
  LevelImage li;
  li.cam = scaled_camera(cam, f);
  li.camera_from_table = cft;
  cv::Mat m = mask8;
  if (f > 1) {
    cv::Mat padded;
    cv::copyMakeBorder(mask8, padded, 0, li.cam.height * f - mask8.rows, 0, li.cam.width * f - mask8.cols,
                       cv::BORDER_CONSTANT, 0);
    cv::resize(padded, m, cv::Size(li.cam.width, li.cam.height), 0, 0, cv::INTER_AREA);
  }
  li.input = prepare_input_mask(m);
  li.inside = li.input.mask;
  li.sdf = silhouette::signed_distance(li.inside, false);
  for (int y = 0; y < m.rows; ++y)
    for (int x = 0; x < m.cols; ++x) {
      if (!li.inside.at<uchar>(y, x)) continue;
      const bool edge = x == 0 || y == 0 || x == m.cols - 1 || y == m.rows - 1 || !li.inside.at<uchar>(y, x - 1) ||
                        !li.inside.at<uchar>(y, x + 1) || !li.inside.at<uchar>(y - 1, x) ||
                        !li.inside.at<uchar>(y + 1, x);
      if (edge) li.contour.push_back({x, y});
    }
  return li;
}

// Bilinear value and gradient of a float image (clamped at the border).
double sample(const cv::Mat& img, const Eigen::Vector2d& p, Eigen::Vector2d& grad) {
  const double x = std::clamp(p.x(), 0.0, img.cols - 1.001), y = std::clamp(p.y(), 0.0, img.rows - 1.001);
  const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  const double fx = x - x0, fy = y - y0;
  const float* r0 = img.ptr<float>(y0);
  const float* r1 = img.ptr<float>(y0 + 1);
  const double s00 = r0[x0], s10 = r0[x0 + 1], s01 = r1[x0], s11 = r1[x0 + 1];
  grad.x() = (1 - fy) * (s10 - s00) + fy * (s11 - s01);
  grad.y() = (1 - fx) * (s01 - s00) + fx * (s11 - s10);
  // Outside the image the distance keeps growing: extrapolate along the clamped offset.
  double v = (1 - fy) * ((1 - fx) * s00 + fx * s10) + fy * ((1 - fx) * s01 + fx * s11);
  v += grad.x() * (p.x() - x) + grad.y() * (p.y() - y);
  return v;
}

std::vector<MeshEdge> mesh_edges(const std::vector<geometry::Tri>& tris) {
  std::vector<std::pair<std::uint64_t, int>> half;
  half.reserve(tris.size() * 3);
  for (size_t f = 0; f < tris.size(); ++f)
    for (int e = 0; e < 3; ++e) {
      const std::uint32_t a = tris[f][e], b = tris[f][(e + 1) % 3];
      half.push_back({(static_cast<std::uint64_t>(std::min(a, b)) << 32) | std::max(a, b), static_cast<int>(f)});
    }
  std::sort(half.begin(), half.end());
  std::vector<MeshEdge> edges;
  for (size_t i = 0; i < half.size();) {
    size_t j = i + 1;
    while (j < half.size() && half[j].first == half[i].first) ++j;
    MeshEdge e{static_cast<int>(half[i].first >> 32), static_cast<int>(half[i].first & 0xffffffffu), half[i].second,
               j - i >= 2 ? half[i + 1].second : -1};
    edges.push_back(e);
    i = j;
  }
  return edges;
}

class FastSolver {
 public:
  FastSolver(const TrackProblem& p, const FastOptions& o, const JobContext& ctx)
      : p_(p), o_(o), ctx_(ctx), lo_(p.model().skeleton.lower_limits()), hi_(p.model().skeleton.upper_limits()) {
    edges_ = mesh_edges(p.model().rest.triangles);
    for (const auto& M : body::forward_kinematics(p.model().skeleton, p.model().skeleton.zero_pose()))
      rest_inverse_.push_back(M.inverse());
  }

  void build_level(int f) {
    const int T = p_.frame_count(), K = p_.view_count();
    level_.assign(T, std::vector<LevelImage>(K));
    factor_ = f;
    tt::parallel_for(0, static_cast<size_t>(T) * K, [&](size_t i) {
      const int t = static_cast<int>(i) / K, k = static_cast<int>(i) % K;
      level_[t][k] = make_level_image(p_.input().masks[t][k], p_.input().camera(k), p_.input().camera_from_table(k, t), f);
    });
  }

  bool photo_active() const { return photo_on_; }

  /// The appearance term's samples at the poses tracking starts from (full resolution only):
  /// per frame and view the vertices seen there (front-facing, unoccluded by the z-buffer, at
  /// least photo_edge_px from an occlusion edge, on texture), and the pairs of consecutive
  /// frames' samples of the same vertex.
  void prepare_photo(const std::vector<VecX>& poses) {
    photo_on_ = false;
    const auto& in = p_.input();
    if (o_.photo_weight <= 0 || in.photo.empty() || factor_ != 1) return;
    const int T = p_.frame_count(), K = p_.view_count();
    const auto& tris = p_.model().rest.triangles;
    photo_verts_.assign(T, std::vector<std::vector<int>>(K));
    std::vector<std::vector<std::vector<float>>> grads(T, std::vector<std::vector<float>>(K));
    // Per frame: the posed mesh and its normals once, then every view.
    tt::parallel_for(0, static_cast<size_t>(T), [&](size_t ti) {
      const int t = static_cast<int>(ti);
      const auto posed = p_.posed_vertices(poses[t]);
      const auto normals = geometry::vertex_normals(posed, tris);
      for (int k = 0; k < K; ++k) {
        const capture::Camera& cam = in.camera(k);
        const Eigen::Matrix4d cft = in.camera_from_table(k, t);
        const capture::Projector proj(cam, cft);
        // Visibility from a half-resolution z-buffer; a sample is near an occlusion edge when the
        // z-buffer at +-photo_edge_px (full-resolution pixels) around it is empty or jumps by
        // more than 5 cm (a slanted surface changes by less over a few pixels).
        const capture::Projector half(scaled_camera(cam, 2), cft);
        const cv::Mat depth = render::render_depth(posed, tris, half);
        const int e = std::max(1, static_cast<int>(std::lround(0.5 * o_.photo_edge_px)));
        auto depth_at = [&](int x, int y) { return x < 0 || y < 0 || x >= depth.cols || y >= depth.rows ? 0.f : depth.at<float>(y, x); };
        const Eigen::Matrix3d R = cft.topLeftCorner<3, 3>();
        const Eigen::Vector3d C = -R.transpose() * cft.topRightCorner<3, 1>();  // camera centre, table frame
        const cv::Mat& img = in.photo[t][k];
        for (size_t v = 0; v < posed.size(); ++v) {
          const Eigen::Vector3d X = posed[v].cast<double>();
          Eigen::Vector2d uv;
          if (!proj.project(X, uv)) continue;
          const int x = static_cast<int>(std::lround(uv.x())), y = static_cast<int>(std::lround(uv.y()));
          if (x < 2 || y < 2 || x >= cam.width - 2 || y >= cam.height - 2) continue;
          const Eigen::Vector3d view = (C - X).normalized();
          if (normals[v].cast<double>().dot(view) < o_.photo_min_cos) continue;
          Eigen::Vector2d uh;
          half.project(X, uh);
          const int hx = static_cast<int>(std::lround(uh.x())), hy = static_cast<int>(std::lround(uh.y()));
          const double z = proj.depth(X);
          const float zb = depth_at(hx, hy);
          if (zb <= 0 || std::abs(zb - z) > 0.015) continue;
          bool near_edge = false;
          for (int dy = -e; dy <= e && !near_edge; dy += e)
            for (int dx = -e; dx <= e && !near_edge; dx += e) {
              const float zn = depth_at(hx + dx, hy + dy);
              near_edge = zn <= 0 || std::abs(zn - z) > 0.05;
            }
          if (near_edge) continue;
          Eigen::Vector2d g;
          sample(img, uv, g);
          if (g.norm() < o_.photo_min_gradient) continue;
          photo_verts_[t][k].push_back(static_cast<int>(v));
          grads[t][k].push_back(static_cast<float>(g.norm()));
        }
      }
    });
    std::vector<float> all;
    for (const auto& f : grads)
      for (const auto& v : f) all.insert(all.end(), v.begin(), v.end());
    if (all.empty()) return;
    std::nth_element(all.begin(), all.begin() + all.size() / 2, all.end());
    photo_scale_ = all[all.size() / 2];
    photo_pairs_.assign(T, std::vector<std::vector<std::pair<int, int>>>(K));
    for (int t = 1; t < T; ++t)
      for (int k = 0; k < K; ++k) {
        const auto &a = photo_verts_[t][k], &b = photo_verts_[t - 1][k];
        for (size_t i = 0, j = 0; i < a.size() && j < b.size();) {
          if (a[i] < b[j]) ++i;
          else if (b[j] < a[i]) ++j;
          else photo_pairs_[t][k].push_back({static_cast<int>(i++), static_cast<int>(j++)});
        }
      }
    photo_on_ = true;
    photo_samples_ = photo_pair_count_ = 0;
    for (const auto& f : photo_verts_)
      for (const auto& v : f) photo_samples_ += static_cast<long>(v.size());
    for (const auto& f : photo_pairs_)
      for (const auto& v : f) photo_pair_count_ += static_cast<long>(v.size());
  }

  /// The pair terms (t-1, t) of the appearance term into lins[t] (t >= 1).
  void photo_pairs(std::vector<FrameLin>& lins) const {
    if (!photo_on_) return;
    const int D = p_.dof_count(), K = p_.view_count();
    tt::parallel_for(1, lins.size(), [&](size_t t) {
      FrameLin& L = lins[t];
      const FrameLin& P = lins[t - 1];
      L.P_tt = MatX::Zero(D, D);
      L.P_pp = MatX::Zero(D, D);
      L.P_tp = MatX::Zero(D, D);
      L.pg_t = VecX::Zero(D);
      L.pg_p = VecX::Zero(D);
      L.photo = 0;
      const double h = o_.photo_huber_px;
      for (int k = 0; k < K; ++k) {
        const auto& pairs = photo_pairs_[t][static_cast<size_t>(k)];
        if (pairs.empty()) continue;
        const capture::Camera& cam = p_.input().camera(k);
        const double c = o_.photo_weight / (static_cast<double>(cam.width) * cam.height);
        const Eigen::Index n = static_cast<Eigen::Index>(pairs.size());
        MatX Rt(n, D), Rp(n, D);
        VecX swr(n);
        for (Eigen::Index i = 0; i < n; ++i) {
          const auto [a, b] = pairs[static_cast<size_t>(i)];
          const double r = L.photo_value[k][a] - P.photo_value[k][b];
          const double ar = std::abs(r);
          const double hw = ar <= h ? 1.0 : h / ar;
          L.photo += c * (ar <= h ? r * r : 2 * h * ar - h * h);
          const double sw = std::sqrt(hw);
          Rt.row(i) = sw * L.photo_row[k].row(a).cast<double>();
          Rp.row(i) = sw * P.photo_row[k].row(b).cast<double>();
          swr[i] = sw * r;
        }
        L.P_tt.selfadjointView<Eigen::Lower>().rankUpdate(Rt.transpose(), c);
        L.P_pp.selfadjointView<Eigen::Lower>().rankUpdate(Rp.transpose(), c);
        L.P_tp.noalias() += c * Rt.transpose() * Rp;
        L.pg_t.noalias() += c * Rt.transpose() * swr;
        L.pg_p.noalias() -= c * Rp.transpose() * swr;
      }
      L.P_tt.triangularView<Eigen::StrictlyUpper>() = L.P_tt.transpose();
      L.P_pp.triangularView<Eigen::StrictlyUpper>() = L.P_pp.transpose();
    });
  }

  /// The model's contour generators in a view (vertices of edges between a front- and a
  /// back-facing triangle, or of open edges) on the outer boundary of its rendered silhouette
  /// (a background pixel nearby). flag (one per vertex) and front are scratch.
  std::vector<int> outline_vertices(const ProjectedMesh& pm, const MaskAt& model_at, std::vector<char>& flag,
                                    std::vector<char>& front) const {
    std::fill(flag.begin(), flag.end(), 0);
    const auto& tris = p_.model().rest.triangles;
    front.resize(tris.size());
    for (size_t f = 0; f < tris.size(); ++f) {
      const auto& a = pm.fixed[tris[f][0]];
      const auto& b = pm.fixed[tris[f][1]];
      const auto& cc = pm.fixed[tris[f][2]];
      const std::int64_t area2 = static_cast<std::int64_t>(b.x() - a.x()) * (cc.y() - a.y()) -
                                 static_cast<std::int64_t>(b.y() - a.y()) * (cc.x() - a.x());
      front[f] = area2 < 0;
    }
    for (const auto& e : edges_) {
      if (!pm.ok[e.v0] || !pm.ok[e.v1]) continue;
      if (e.f1 < 0 || front[e.f0] != front[e.f1]) flag[e.v0] = flag[e.v1] = 1;
    }
    std::vector<int> verts;
    for (size_t v = 0; v < flag.size(); ++v) {
      if (!flag[v]) continue;
      const int x = static_cast<int>(std::lround(pm.uv[v].x())), y = static_cast<int>(std::lround(pm.uv[v].y()));
      bool boundary = false;
      for (int dy = -1; dy <= 1 && !boundary; ++dy)
        for (int dx = -1; dx <= 1 && !boundary; ++dx) boundary = !model_at(x + dx, y + dy);
      if (boundary) verts.push_back(static_cast<int>(v));
    }
    return verts;
  }

  /// The appearance samples of view k at frame t into L: value and d value / dθ, both / g.
  template <class PixelJacobian>
  void appearance_samples(int t, int k, const ProjectedMesh& pm, const PixelJacobian& pixel_jacobian, FrameLin& L) const {
    const auto& vs = photo_verts_[t][static_cast<size_t>(k)];
    const cv::Mat& img = p_.input().photo[t][k];
    VecX& val = L.photo_value[static_cast<size_t>(k)];
    Eigen::MatrixXf& prow = L.photo_row[static_cast<size_t>(k)];
    val.resize(static_cast<Eigen::Index>(vs.size()));
    prow.resize(static_cast<Eigen::Index>(vs.size()), p_.dof_count());
    for (size_t i = 0; i < vs.size(); ++i) {
      const int v = vs[i];
      Eigen::Vector2d grad;
      val[static_cast<Eigen::Index>(i)] = sample(img, pm.uv[v].cast<double>(), grad) / photo_scale_;
      prow.row(static_cast<Eigen::Index>(i)) = ((grad.transpose() / photo_scale_) * pixel_jacobian(v)).template cast<float>();
    }
  }

  FrameLin linearise(int t, const VecX& theta) {
    const int D = p_.dof_count();
    const auto& model = p_.model();
    FrameLin L;
    L.A = MatX::Zero(D, D);
    L.g = VecX::Zero(D);
    L.Jfeet.resize(0, D);  // a skeleton without feet has no Eq. 6 rows
    const PoseDerivatives d = pose_derivatives(model.skeleton, theta, rest_inverse_);
    const auto posed = body::skin_vertices(model.rest.vertices, model.weights, d.H);  // Eq. 2
    for (int b : p_.foot_bones()) {
      const Eigen::Vector3d o = d.M[b].topRightCorner<3, 1>();
      const Eigen::Vector3d tip = d.M[b].topLeftCorner<3, 3>() * model.skeleton.bones[b].tip + o;
      for (const auto& q : {o, tip}) {
        L.feet.push_back(q);
        L.Jfeet.conservativeResize(3 * static_cast<Eigen::Index>(L.feet.size()), D);
        auto J = L.Jfeet.bottomRows<3>();
        J.setZero();
        add_point_jacobian(d, b, q, 1.0, J);
      }
    }
    const double huber = o_.huber_px;  // pixels of this level
    std::vector<char> flag(posed.size()), front;  // outline_vertices' scratch
    if (photo_on_) {
      L.photo_value.resize(static_cast<size_t>(p_.view_count()));
      L.photo_row.resize(static_cast<size_t>(p_.view_count()));
    }
    Eigen::Matrix<double, 3, Eigen::Dynamic> Jv(3, D);
    for (int k = 0; k < p_.view_count(); ++k) {
      LevelImage& li = level_[t][k];
      const capture::Projector proj(li.cam, li.camera_from_table);
      // d(u, v)/dθ (2 x D) of model vertex v in this view (Eq. 2 then the projection).
      auto pixel_jacobian = [&](int v) -> Eigen::Matrix<double, 2, Eigen::Dynamic> {
        skinned_vertex_jacobian(d, model.weights, v, model.rest.vertices[v], Jv);
        const Eigen::Vector3d Xc = proj.P.leftCols<3>() * posed[v].cast<double>() + proj.P.col(3);
        return (projection_jacobian(proj, Xc) * proj.P.leftCols<3>()) * Jv;
      };
      p_.renderer().render(posed, li.cam, li.camera_from_table, li.model, &li.projected);
      const double area = static_cast<double>(li.cam.width) * li.cam.height;
      L.xor_energy += static_cast<double>(xor_count(li.model, li.input)) / area;
      const ProjectedMesh& pm = li.projected;
      const cv::Mat& mm = li.model.mask;
      const MaskAt model_at{mm, li.cam.width, li.cam.height};
      const std::vector<int> verts = outline_vertices(pm, model_at, flag, front);
      if (verts.empty() && photo_on_) {  // keep the appearance samples' sizes (values stay 0)
        L.photo_value[static_cast<size_t>(k)] = VecX::Zero(static_cast<Eigen::Index>(photo_verts_[t][static_cast<size_t>(k)].size()));
        L.photo_row[static_cast<size_t>(k)] = Eigen::MatrixXf::Zero(static_cast<Eigen::Index>(photo_verts_[t][static_cast<size_t>(k)].size()), D);
      }
      if (verts.empty()) {  // nothing of the model in view: as bad as missing every input contour pixel
        L.surrogate += factor_ / area * static_cast<double>(li.contour.size()) * huber * huber * 4;
        continue;
      }
      long long model_contour = 0;
      for (int y = li.model.box.y0; y < li.model.box.y1; ++y)
        for (int x = li.model.box.x0; x < li.model.box.x1; ++x)
          if (mm.at<uchar>(y, x) &&
              (!model_at(x - 1, y) || !model_at(x + 1, y) || !model_at(x, y - 1) || !model_at(x, y + 1)))
            ++model_contour;
      const double c_a = static_cast<double>(model_contour) / verts.size();
      // Pixel Jacobians of the kept vertices.
      const int N = static_cast<int>(verts.size());
      MatX Ju_all(2 * static_cast<Eigen::Index>(N), D);
      auto Ju = [&](int i) { return Ju_all.middleRows<2>(2 * static_cast<Eigen::Index>(i)); };
      for (int i = 0; i < N; ++i) Ju(i) = pixel_jacobian(verts[i]);
      // Residual rows, weights (sampling weight x Huber) and values.
      std::vector<double> r, w;
      double view_cost = 0;
      MatX rows(N + static_cast<Eigen::Index>(li.contour.size()), D);
      int n = 0;
      auto push = [&](double value, double sample_w, const auto& row) {
        const double a = std::abs(value);
        const double hw = a <= huber ? 1.0 : huber / a;
        view_cost += sample_w * (a <= huber ? value * value : 2 * huber * a - huber * huber);
        rows.row(n++) = row;
        r.push_back(value);
        w.push_back(sample_w * hw);
      };
      for (int i = 0; i < N; ++i) {
        Eigen::Vector2d grad;
        const double s = sample(li.sdf, pm.uv[verts[i]].cast<double>(), grad);
        push(s, c_a, grad.transpose() * Ju(i));
      }
      // Input contour pixels and the nearest model contour vertex (a uniform grid of 8-pixel
      // cells over the vertices).
      const VertexGrid grid(pm, verts, li.model.box, 8);
      for (const auto& px : li.contour) {
        const bool covered = mm.at<uchar>(px.y(), px.x()) != 0;
        const Eigen::Vector2f q(static_cast<float>(px.x()), static_cast<float>(px.y()));
        const int best = grid.nearest(q);
        if (best < 0) continue;
        // Signed point-to-line distance along the input boundary's outward normal at x (the
        // model's contour runs parallel to it near convergence): > 0 where the model falls
        // short of x, < 0 where it reaches beyond; point-to-point when the normals disagree.
        const Eigen::Vector2d dv = (q - pm.uv[verts[best]]).cast<double>();
        Eigen::Vector2d n;
        sample(li.sdf, q.cast<double>(), n);
        const double nn = n.norm(), dn = dv.norm();
        if (nn > 1e-6 && std::abs((n / nn).dot(dv)) >= 0.5 * dn) {
          n /= nn;
          push(n.dot(dv), 1.0, -n.transpose() * Ju(best));
        } else if (!covered && dn > 1e-9) {
          push(dn, 1.0, -(dv / dn).transpose() * Ju(best));
        }
      }
      if (photo_on_) appearance_samples(t, k, pm, pixel_jacobian, L);
      const double c = factor_ / area;
      // Rows scaled by sqrt(w): A += c R^T W R as a symmetric rank update (half the products of
      // the general one), g += c R^T W r.
      auto R = rows.topRows(n);
      VecX sw_r(n);
      for (int i = 0; i < n; ++i) {
        const double sw = std::sqrt(w[static_cast<size_t>(i)]);
        R.row(i) *= sw;
        sw_r[i] = sw * r[static_cast<size_t>(i)];
      }
      L.A.selfadjointView<Eigen::Lower>().rankUpdate(R.transpose(), c);
      L.g.noalias() += c * R.transpose() * sw_r;
      L.surrogate += c * view_cost;
    }
    L.A.triangularView<Eigen::StrictlyUpper>() = L.A.transpose();
    return L;
  }

  /// Linearises every frame (in parallel; throws tt::Cancelled when a stop was requested).
  std::vector<FrameLin> linearise_all(const std::vector<VecX>& poses) {
    std::vector<FrameLin> lins(poses.size());
    std::atomic<bool> stop{false};
    tt::parallel_for(0, poses.size(), [&](size_t t) {
      if (stop || ctx_.stop_requested()) {
        stop = true;
        return;
      }
      lins[t] = linearise(static_cast<int>(t), poses[t]);
    });
    if (stop) throw Cancelled();
    renders_ += static_cast<long>(poses.size());
    photo_pairs(lins);
    return lins;
  }

  double kin_scale() const { return std::sqrt(p_.weights().alpha_kin) / p_.weights().kin_unit_m; }

  /// Surrogate of Eq. 3: silhouettes plus the exact priors.
  double total(const std::vector<FrameLin>& lins, const std::vector<VecX>& poses) const {
    double e = 0;
    for (const auto& l : lins) e += l.surrogate + l.photo;
    const double sk = kin_scale(), ss = std::sqrt(p_.weights().alpha_smooth);
    for (size_t t = 1; t < lins.size(); ++t) {
      for (size_t i = 0; i < lins[t].feet.size(); ++i) e += (sk * (lins[t].feet[i] - lins[0].feet[i])).squaredNorm();
      e += (ss * (poses[t] - poses[t - 1]).cwiseProduct(p_.smooth_scale())).squaredNorm();  // Eq. 5
    }
    return e;
  }

  /// Levenberg-Marquardt step for all frames: (H + λ diag H + μ I) δ = -g, H block tridiagonal
  /// plus the frame-0 row and column of Eq. 6.
  std::vector<VecX> solve(const std::vector<FrameLin>& lins, const std::vector<VecX>& poses, double lambda) const {
    const int T = static_cast<int>(poses.size()), D = p_.dof_count();
    std::vector<MatX> diag(T, MatX::Zero(D, D)), sub(T, MatX::Zero(D, D)), zero(T, MatX::Zero(D, D));
    std::vector<VecX> g(T, VecX::Zero(D));
    const double sk = kin_scale(), as = p_.weights().alpha_smooth;
    const VecX S2 = p_.smooth_scale().cwiseAbs2();
    for (int t = 0; t < T; ++t) {
      diag[t] += lins[t].A;
      g[t] += lins[t].g;
      if (t == 0) continue;
      if (photo_on_) {
        diag[t] += lins[t].P_tt;
        diag[t - 1] += lins[t].P_pp;
        sub[t] -= lins[t].P_tp;  // block (t, t-1): J_t^T W (-J_{t-1})
        g[t] += lins[t].pg_t;
        g[t - 1] += lins[t].pg_p;
      }
      // Eq. 6: r = sk (X_t - X_0), dr/dθ_t = sk Jf_t, dr/dθ_0 = -sk Jf_0.
      const MatX Jt = sk * lins[t].Jfeet, J0 = -sk * lins[0].Jfeet;
      VecX r(Jt.rows());
      for (size_t i = 0; i < lins[t].feet.size(); ++i)
        r.segment<3>(3 * static_cast<Eigen::Index>(i)) = sk * (lins[t].feet[i] - lins[0].feet[i]);
      diag[t] += Jt.transpose() * Jt;
      diag[0] += J0.transpose() * J0;
      zero[t] += Jt.transpose() * J0;  // block (t, 0)
      g[t] += Jt.transpose() * r;
      g[0] += J0.transpose() * r;
      // Eq. 5: r = sqrt(as) S (θ_t - θ_{t-1}).
      const VecX diff = (poses[t] - poses[t - 1]).cwiseProduct(S2) * as;
      diag[t].diagonal() += as * S2;
      diag[t - 1].diagonal() += as * S2;
      sub[t].diagonal() -= as * S2;  // block (t, t-1)
      g[t] += diff;
      g[t - 1] -= diff;
    }
    double mean_diag = 0;
    for (const auto& d : diag) mean_diag += d.diagonal().sum();
    mean_diag /= static_cast<double>(T) * D;
    const double mu = 1e-6 * mean_diag + 1e-15;
    // Joint limits (bound-constrained LM): a freedom that sits on one of its limits and that the
    // step would push further out is held there, and the others are solved without it. Clamping
    // the unconstrained step instead leaves the other freedoms moved as if it had moved too
    // (a twist pinned at its limit drags the bends of the same joint along).
    const VecX &lo = lo_, &hi = hi_;
    std::vector<char> held(static_cast<size_t>(T) * D, 0);
    auto solve_held = [&]() {
      std::vector<Eigen::Triplet<double>> trip;
      auto free_at = [&](int bi, int i) { return !held[static_cast<size_t>(bi) * D + i]; };
      auto add_block = [&](int bi, int bj, const MatX& m) {
        for (int i = 0; i < D; ++i) {
          if (!free_at(bi, i)) continue;
          for (int j = 0; j < D; ++j)
            if (m(i, j) != 0 && free_at(bj, j)) trip.emplace_back(bi * D + i, bj * D + j, m(i, j));
        }
      };
      for (int t = 0; t < T; ++t) {
        MatX d = diag[t];
        d.diagonal() += lambda * diag[t].diagonal() + VecX::Constant(D, mu);
        add_block(t, t, d);
        for (int i = 0; i < D; ++i)
          if (!free_at(t, i)) trip.emplace_back(t * D + i, t * D + i, 1.0);
        if (t > 0) {
          // (t, t-1) and (t, 0) may be the same block when t == 1.
          MatX off = sub[t];
          if (t == 1) off += zero[t];
          add_block(t, t - 1, off);
          add_block(t - 1, t, off.transpose());
          if (t > 1) {
            add_block(t, 0, zero[t]);
            add_block(0, t, zero[t].transpose());
          }
        }
      }
      Eigen::SparseMatrix<double> H(T * D, T * D);
      H.setFromTriplets(trip.begin(), trip.end());
      VecX rhs(T * D);
      for (int t = 0; t < T; ++t) rhs.segment(t * D, D) = -g[t];
      for (size_t i = 0; i < held.size(); ++i)
        if (held[i]) rhs[static_cast<Eigen::Index>(i)] = 0;
      Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(H);
      return ldlt.info() == Eigen::Success ? VecX(ldlt.solve(rhs)) : VecX(VecX::Zero(T * D));
    };
    VecX delta = solve_held();
    bool more = false;
    for (int t = 0; t < T; ++t)
      for (int i = 0; i < D; ++i) {
        const double x = poses[t][i], dx = delta[t * D + i];
        const double eps = 1e-9;  // degrees or metres: the clamp puts a freedom exactly on its limit
        if ((std::isfinite(lo[i]) && x <= lo[i] + eps && dx < 0) || (std::isfinite(hi[i]) && x >= hi[i] - eps && dx > 0)) {
          held[static_cast<size_t>(t) * D + i] = 1;
          more = true;
        }
      }
    if (more) delta = solve_held();
    std::vector<VecX> out(T);
    for (int t = 0; t < T; ++t) out[t] = p_.clamp(poses[t] + delta.segment(t * D, D));
    return out;
  }

  const TrackProblem& p_;
  FastOptions o_;
  const JobContext& ctx_;
  const VecX lo_, hi_;  // joint limits of every freedom (solve holds those a step pushes out)
  std::vector<MeshEdge> edges_;
  std::vector<Eigen::Matrix4d> rest_inverse_;
  std::vector<std::vector<LevelImage>> level_;
  int factor_ = 1;
  long renders_ = 0;
  bool photo_on_ = false;
  double photo_scale_ = 1;
  long photo_samples_ = 0, photo_pair_count_ = 0;
  std::vector<std::vector<std::vector<int>>> photo_verts_;                  // [t][k] sorted vertex ids
  std::vector<std::vector<std::vector<std::pair<int, int>>>> photo_pairs_;  // [t][k] (index in t, index in t-1)
};

}  // namespace

TrackResult track_fast(const TrackProblem& P, std::vector<VecX> poses, const FastOptions& o, const JobContext& ctx) {
  const auto t0 = Clock::now();
  auto seconds = [&] { return std::chrono::duration<double>(Clock::now() - t0).count(); };
  std::vector<int> pyramid = o.pyramid;
  if (pyramid.empty()) {
    int width = 1 << 30;
    for (int k = 0; k < P.view_count(); ++k) width = std::min(width, P.input().camera(k).width);
    for (int f = 1; width / f >= o.min_level_width; f *= 2) pyramid.insert(pyramid.begin(), f);
    if (pyramid.empty()) pyramid = {1};
  }
  if (pyramid.back() != 1) input_error("track: the fast optimiser's pyramid must end at factor 1");
  for (auto& th : poses) th = P.clamp(th);
  TrackResult res;
  res.optimizer = "fast";
  res.initial = P.energy(poses);
  res.curve.push_back({0, 1, res.initial, seconds(), P.frame_count()});
  std::vector<VecX> best = poses;
  double best_e = res.initial.total;
  FastSolver S(P, o, ctx);
  int iteration = 0;
  const int levels = static_cast<int>(pyramid.size());
  for (int li = 0; li < levels; ++li) {
    const int f = pyramid[li];
    S.build_level(f);
    if (f == 1) S.prepare_photo(poses);
    auto lins = S.linearise_all(poses);
    double F = S.total(lins, poses);
    double lambda = 1e-3;
    for (int it = 0; it < o.iterations; ++it) {
      bool accepted = false;
      std::vector<VecX> trial;
      std::vector<FrameLin> trial_lins;
      double Fn = F;
      for (int tries = 0; tries < 6 && !accepted; ++tries) {
        trial = S.solve(lins, poses, lambda);
        trial_lins = S.linearise_all(trial);
        Fn = S.total(trial_lins, trial);
        if (Fn < F) accepted = true;
        else lambda *= 4;
      }
      if (!accepted) break;
      const double rel = (F - Fn) / std::max(F, 1e-300);
      poses = std::move(trial);
      lins = std::move(trial_lins);
      F = Fn;
      lambda = std::max(lambda / 3, 1e-7);
      std::vector<double> sil(lins.size());
      for (size_t t = 0; t < lins.size(); ++t) sil[t] = lins[t].xor_energy;
      const EnergyTerms e = P.combine(sil, poses);
      res.curve.push_back({++iteration, f, e, seconds(), S.renders_ + P.frame_count()});
      if (f == 1 && (S.photo_active() || e.total < best_e)) {
        best_e = e.total;
        best = poses;
      }
      char msg[160];
      std::snprintf(msg, sizeof msg, "level %d/%d iteration %d E=%.5f (sil %.5f)", li + 1, levels, it + 1, e.total,
                    e.sil);
      ctx.report((li + (it + 1.0) / o.iterations) / levels, "track", msg);
      if (rel < o.min_rel_decrease) break;
    }
  }
  res.poses = best;
  if (S.photo_active()) {
    res.photo_samples = S.photo_samples_;
    res.photo_pairs = S.photo_pair_count_;
    res.photo_scale = S.photo_scale_;
  }
  res.final = P.energy(best, &res.final_sil_per_frame);
  res.evaluations = S.renders_ + 2L * P.frame_count();
  res.seconds = seconds();
  return res;
}

}  // namespace tt::track
