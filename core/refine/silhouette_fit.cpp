#include "core/refine/silhouette_fit.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <optional>
#include <stdexcept>

#include <Eigen/Dense>

#include "core/track/raster.hpp"
#include "core/track/silhouette_renderer.hpp"
#include "core/util/parallel.hpp"

namespace tt::refine {

namespace {

constexpr int kUnknowns = 1 + body::kMaxInfluences;  // move along the normal, weight changes
using VecU = Eigen::Matrix<double, kUnknowns, 1>;
using MatU = Eigen::Matrix<double, kUnknowns, kUnknowns>;

/// One outline reading of a vertex: the wanted move along its posed normal (m) and how the
/// unknowns move it there (1 for the normal move, n . (H_b r - p) per influence b).
struct Reading {
  int vertex;
  float e;
  std::array<float, kUnknowns> phi;
};

/// What one pass over every view measured for the current rest vertices and weights: per vertex
/// the normal equations of its readings (A x = b, x = unknowns above).
struct Measurement {
  long long xor_pixels = 0;
  std::vector<MatU> A;
  std::vector<VecU> b;
  Eigen::MatrixXd joint_N;  // normal equations of the joint moves (fit_joints), 3 per bone
  Eigen::VectorXd joint_r;
};

/// True when the 3x3 pixels around (x, y) of a 0/255 mask hold both values (on the outline).
bool on_outline(const cv::Mat& m, int x, int y) {
  if (x < 1 || y < 1 || x >= m.cols - 1 || y >= m.rows - 1) return false;
  bool any_in = false, any_out = false;
  for (int dy = -1; dy <= 1; ++dy) {
    const std::uint8_t* row = m.ptr<std::uint8_t>(y + dy);
    for (int dx = -1; dx <= 1; ++dx) (row[x + dx] ? any_in : any_out) = true;
  }
  return any_in && any_out;
}

/// Signed distance in pixels from the pixel centre (x, y) to the outline of a 0/255 mask, with
/// the convention of silhouette::Silhouette (positive outside, +-0.5 at the pixels on either side
/// of the outline), searched within `reach` pixels (farther counts as reach + 0.5).
float outline_distance_at(const cv::Mat& m, int x, int y, int reach) {
  const auto at = [&](int xx, int yy) {
    return xx >= 0 && yy >= 0 && xx < m.cols && yy < m.rows && m.at<std::uint8_t>(yy, xx) != 0;
  };
  const bool in = at(x, y);
  int best2 = (reach + 1) * (reach + 1);
  for (int dy = -reach; dy <= reach; ++dy)
    for (int dx = -reach; dx <= reach; ++dx)
      if (dx * dx + dy * dy < best2 && at(x + dx, y + dy) != in) best2 = dx * dx + dy * dy;
  const float d = std::sqrt(static_cast<float>(best2));
  return in ? 0.5f - d : d - 0.5f;
}

/// The same, bilinear between the four pixel centres around (u, v).
float outline_distance(const cv::Mat& m, double u, double v, int reach) {
  const int x0 = static_cast<int>(std::floor(u)), y0 = static_cast<int>(std::floor(v));
  const float fx = static_cast<float>(u - x0), fy = static_cast<float>(v - y0);
  const float d00 = outline_distance_at(m, x0, y0, reach), d10 = outline_distance_at(m, x0 + 1, y0, reach);
  const float d01 = outline_distance_at(m, x0, y0 + 1, reach), d11 = outline_distance_at(m, x0 + 1, y0 + 1, reach);
  const float top = d00 + fx * (d10 - d00), bot = d01 + fx * (d11 - d01);
  return top + fy * (bot - top);
}

std::uint8_t mask_at(const cv::Mat& m, double u, double v) {
  const int x = static_cast<int>(std::lround(u)), y = static_cast<int>(std::lround(v));
  if (x < 0 || y < 0 || x >= m.cols || y >= m.rows) return 0;
  return m.at<std::uint8_t>(y, x);
}

/// What fit_to_silhouettes works with: the views' input masks, the mesh's neighbours and, for
/// the current skeleton, every frame's skinning transforms and joint levers.
class Fitter {
 public:
  Fitter(const body::SkinnedModel& model, const std::vector<Eigen::VectorXd>& poses, const capture::Capture& cap,
         const silhouette::SilhouetteSet& sils, const SilhouetteFitOptions& opt)
      : model_(model), poses_(poses), cap_(cap), sils_(sils), opt_(opt), nb_(model.skeleton.bone_count()),
        V_(model.rest.vertices.size()), F_(sils.frames.size()), C_(sils.cameras.size()),
        J_(opt.fit_joints ? 3 * nb_ : 0), U_(opt.fit_weights ? kUnknowns : 1),
        renderer_(track::make_silhouette_renderer(track::RenderBackend::kCpu, model.rest)) {
    inputs_.resize(C_ * F_);
    for (size_t ci = 0; ci < C_; ++ci)
      for (size_t fi = 0; fi < F_; ++fi)
        inputs_[ci * F_ + fi] = track::prepare_input_mask(sils.items[ci * F_ + fi]->mask());
    // Vertex neighbours (edges of the triangles) for the smoothness term.
    nbr_.resize(V_);
    for (const auto& tri : model.rest.triangles)
      for (int i = 0; i < 3; ++i) {
        nbr_[static_cast<size_t>(tri[i])].push_back(tri[(i + 1) % 3]);
        nbr_[static_cast<size_t>(tri[(i + 1) % 3])].push_back(tri[i]);
      }
    for (auto& l : nbr_) {
      std::sort(l.begin(), l.end());
      l.erase(std::unique(l.begin(), l.end()), l.end());
    }
    transforms(model.skeleton);
  }

  int joint_unknowns() const { return J_; }

  /// Per frame: the skinning transforms H_b = M_b(θ_t) M_b(0)^-1 and (fit_joints) for every bone
  /// b the joints j above it (the root's offset, which places the whole skeleton, is not fitted)
  /// with D_bj = L(M_p(θ_t)) - L(H_b) L(M_p(0)), p = j's parent, L the 3x3 part: moving joint j
  /// by δ (its offset, in the parent's frame) moves a point of bone b by D_bj δ. Called again
  /// when the joints move.
  void transforms(const body::Skeleton& sk) {
    H_.resize(F_);
    levers_.resize(F_);
    const std::vector<Eigen::Matrix4d> M0 = body::forward_kinematics(sk, sk.zero_pose());
    for (size_t fi = 0; fi < F_; ++fi) {
      const std::vector<Eigen::Matrix4d> Mt = body::forward_kinematics(sk, poses_[static_cast<size_t>(sils_.frames[fi])]);
      H_[fi] = body::skinning_transforms(sk, Mt);
      if (J_ == 0) continue;
      levers_[fi].assign(static_cast<size_t>(nb_), {});
      for (int b = 0; b < nb_; ++b) {
        const Eigen::Matrix3d Lh = H_[fi][static_cast<size_t>(b)].topLeftCorner<3, 3>();
        for (int j = b; sk.bones[static_cast<size_t>(j)].parent >= 0; j = sk.bones[static_cast<size_t>(j)].parent) {
          const auto p = static_cast<size_t>(sk.bones[static_cast<size_t>(j)].parent);
          levers_[fi][static_cast<size_t>(b)].push_back(
              {j, Eigen::Matrix3d(Mt[p].topLeftCorner<3, 3>()) - Lh * Eigen::Matrix3d(M0[p].topLeftCorner<3, 3>())});
        }
      }
    }
  }

  /// Every view renders the posed model; its outline vertices (normal across the ray, facing
  /// out of the rendered silhouette) read the observed signed distance at their sub-pixel
  /// position, less (outline_correction) the rendered model's own signed distance there:
  /// positive = the model's outline reaches beyond the silhouette there, so move in.
  Measurement measure(const std::vector<geometry::Vec3f>& rest, const body::SkinWeights& weights) const {
    std::vector<long long> xors(F_, 0);
    std::vector<std::vector<Reading>> readings(F_);
    std::vector<Eigen::MatrixXd> Nj(F_, Eigen::MatrixXd::Zero(J_, J_));
    std::vector<Eigen::VectorXd> rj(F_, Eigen::VectorXd::Zero(J_));
    tt::parallel_for(0, F_, [&](size_t fi) {
      const std::vector<geometry::Vec3f> posed = body::skin_vertices(rest, weights, H_[fi]);
      const std::vector<geometry::Vec3f> normals = geometry::vertex_normals(posed, model_.rest.triangles);
      track::MaskBuffer buf;
      track::ProjectedMesh proj;
      for (size_t ci = 0; ci < C_; ++ci) {
        const int c = sils_.cameras[ci], t = sils_.frames[fi];
        const capture::Camera& cam = cap_.cameras[static_cast<size_t>(c)];
        const Eigen::Matrix4d M = cap_.camera_from_table(c, t);
        renderer_->render(posed, cam, M, buf, &proj);
        xors[fi] += track::xor_count(buf, inputs_[ci * F_ + fi]);
        const silhouette::Silhouette& sil = *sils_.items[ci * F_ + fi];
        const capture::Projector projector(cam, M);
        for (size_t k = 0; k < V_; ++k) {
          if (!proj.ok[k]) continue;
          const Eigen::Vector3d n = normals[k].cast<double>();
          const auto rd = outline_reading(fi, k, proj.uv[k].cast<double>(), posed[k].cast<double>(), n, M, projector, buf,
                                          sil, rest, weights);
          if (!rd) continue;
          readings[fi].push_back(*rd);
          if (J_ > 0) add_joint_reading(fi, k, n, weights, *rd, Nj[fi], rj[fi]);
        }
      }
    });
    Measurement m;
    for (long long x : xors) m.xor_pixels += x;
    m.joint_N = Eigen::MatrixXd::Zero(J_, J_);
    m.joint_r = Eigen::VectorXd::Zero(J_);
    for (size_t fi = 0; fi < F_; ++fi) {
      m.joint_N += Nj[fi];
      m.joint_r += rj[fi];
    }
    // Blocks (ja, jb) with ja >= jb were accumulated whole: mirror them.
    for (int a = 0; a < J_ / 3; ++a)
      for (int b = 0; b < a; ++b) m.joint_N.block<3, 3>(3 * b, 3 * a) = m.joint_N.block<3, 3>(3 * a, 3 * b).transpose();
    m.A.assign(V_, MatU::Zero());
    m.b.assign(V_, VecU::Zero());
    for (const auto& list : readings)
      for (const Reading& rd : list) {
        const VecU phi = Eigen::Map<const Eigen::Matrix<float, kUnknowns, 1>>(rd.phi.data()).cast<double>();
        const size_t k = static_cast<size_t>(rd.vertex);
        m.A[k] += phi * phi.transpose();
        m.b[k] += phi * static_cast<double>(rd.e);
      }
    return m;
  }

  /// The joints' step: one least-squares step of all of them over every reading, with a prior
  /// against moving them from where this fit started (joint_reg: a freedom the readings hardly
  /// see, such as a leg's joints when the legs hardly turn, stays put instead of wandering a
  /// step per round), scaled by joint_scale; the skeleton moved by it.
  body::Skeleton joint_step(const body::Skeleton& skel, const Measurement& cur, double joint_scale) const {
    Eigen::MatrixXd N = cur.joint_N;
    N.diagonal().array() += opt_.joint_reg;
    Eigen::VectorXd moved(J_);
    for (int j = 0; j < nb_; ++j)
      moved.segment<3>(3 * j) = skel.bones[static_cast<size_t>(j)].rest_offset.topRightCorner<3, 1>() -
                                model_.skeleton.bones[static_cast<size_t>(j)].rest_offset.topRightCorner<3, 1>();
    const Eigen::VectorXd delta = N.ldlt().solve(cur.joint_r - opt_.joint_reg * moved) * joint_scale;
    body::Skeleton trial = skel;
    // A parent's far end (tip) is where its child joint was: it follows that child when it is
    // the only child there (a chain such as humerus -> radius), and stays where several
    // children start (the thorax's end, shared by the neck and both clavicles).
    auto at_tip = [&](int j) {
      const body::Bone& b = skel.bones[static_cast<size_t>(j)];
      return b.parent >= 0 && (skel.bones[static_cast<size_t>(b.parent)].tip - b.rest_offset.topRightCorner<3, 1>()).norm() < 1e-9;
    };
    std::vector<int> children_at_tip(static_cast<size_t>(nb_), 0);
    for (int j = 0; j < nb_; ++j)
      if (at_tip(j)) ++children_at_tip[static_cast<size_t>(skel.bones[static_cast<size_t>(j)].parent)];
    for (int j = 0; j < nb_; ++j) {
      Eigen::Vector3d dj = delta.segment<3>(3 * j);
      if (dj.norm() > opt_.max_joint_step_m) dj *= opt_.max_joint_step_m / dj.norm();
      body::Bone& bone = trial.bones[static_cast<size_t>(j)];
      bone.rest_offset.topRightCorner<3, 1>() += dj;
      if (at_tip(j) && children_at_tip[static_cast<size_t>(bone.parent)] == 1)
        trial.bones[static_cast<size_t>(bone.parent)].tip = bone.rest_offset.topRightCorner<3, 1>();
    }
    return trial;
  }

  /// The vertices' step: each vertex's readings in least squares (without weights: the mean
  /// wanted move over its outline views, weighted by their number); the smoothness term carries
  /// the solution to its neighbours (weighted Jacobi iterations; a weight change is carried to a
  /// neighbour's influence of the same bone). Per vertex: move along the normal, weight changes.
  std::vector<VecU> vertex_step(const Measurement& cur, const body::SkinWeights& weights) const {
    std::vector<MatU> inv(V_);
    tt::parallel_for(0, V_, [&](size_t k) {
      MatU M = cur.A[k];
      const double deg = static_cast<double>(nbr_[k].size());
      M(0, 0) += opt_.smooth * deg + 1e-12;
      for (int i = 1; i < kUnknowns; ++i) {
        M(i, i) += opt_.weight_smooth * deg + opt_.weight_reg;
        if (i >= U_ || weights.bone[k][i - 1] < 0) {  // not an unknown: held at 0
          M.row(i).setZero();
          M.col(i).setZero();
          M(i, i) = 1;
        }
      }
      inv[k] = M.inverse();
    });
    std::vector<VecU> d(V_, VecU::Zero()), next(V_, VecU::Zero());
    for (int it = 0; it < opt_.smooth_iterations; ++it) {
      tt::parallel_for(0, V_, [&](size_t k) {
        VecU s = cur.b[k];
        for (int j : nbr_[k]) {
          const VecU& dj = d[static_cast<size_t>(j)];
          s[0] += opt_.smooth * dj[0];
          for (int i = 1; i < U_; ++i) {
            const int bone = weights.bone[k][i - 1];
            if (bone < 0) continue;
            for (int q = 0; q < body::kMaxInfluences; ++q)
              if (weights.bone[static_cast<size_t>(j)][q] == bone) s[i] += opt_.weight_smooth * dj[1 + q];
          }
        }
        for (int i = 1; i < kUnknowns; ++i)
          if (i >= U_ || weights.bone[k][i - 1] < 0) s[i] = 0;
        next[k] = inv[k] * s;
      });
      d.swap(next);
    }
    return d;
  }

  /// The step d scaled by step_scale and clamped (max_step_m, max_total_m from the start along
  /// its start normal; max_weight_step, weights >= 0 and normalised) into trial's vertices,
  /// total moves and weights.
  void apply_step(const std::vector<VecU>& d, double step_scale, const std::vector<double>& total,
                  const body::SkinWeights& weights, const std::vector<geometry::Vec3f>& normals0,
                  std::vector<geometry::Vec3f>& trial, std::vector<double>& trial_total, body::SkinWeights& trial_weights) const {
    for (size_t k = 0; k < V_; ++k) {
      const double step = std::clamp(d[k][0] * step_scale, -opt_.max_step_m, opt_.max_step_m);
      trial_total[k] = std::clamp(total[k] + step, -opt_.max_total_m, opt_.max_total_m);
      trial[k] = model_.rest.vertices[k] + static_cast<float>(trial_total[k]) * normals0[k];
      if (U_ == 1) continue;
      auto& w = trial_weights.weight[k];
      float sum = 0;
      for (int i = 0; i < body::kMaxInfluences; ++i) {
        if (trial_weights.bone[k][i] < 0) continue;
        w[i] = std::max(0.f, w[i] + static_cast<float>(std::clamp(d[k][1 + i] * step_scale, -opt_.max_weight_step, opt_.max_weight_step)));
        sum += w[i];
      }
      if (sum <= 0) {
        trial_weights.weight[k] = weights.weight[k];
        continue;
      }
      for (float& x : w) x /= sum;
    }
  }

 private:
  /// Vertex k's reading in one view (its image position uv, posed position X and normal n;
  /// camera_from_table M), or nullopt when it is not on the rendered outer outline with its
  /// normal across the ray.
  std::optional<Reading> outline_reading(size_t fi, size_t k, const Eigen::Vector2d& uv, const Eigen::Vector3d& X,
                                         const Eigen::Vector3d& n, const Eigen::Matrix4d& M, const capture::Projector& projector,
                                         const track::MaskBuffer& buf, const silhouette::Silhouette& sil,
                                         const std::vector<geometry::Vec3f>& rest, const body::SkinWeights& weights) const {
    if (!on_outline(buf.mask, static_cast<int>(std::lround(uv.x())), static_cast<int>(std::lround(uv.y())))) return std::nullopt;
    const Eigen::Matrix3d R = M.topLeftCorner<3, 3>();
    const Eigen::Vector3d ray = (R * X + M.topRightCorner<3, 1>()).normalized();
    if (std::abs((R * n).dot(ray)) > opt_.max_normal_dot) return std::nullopt;
    Eigen::Vector2d uv2;
    if (!projector.project(X + 0.001 * n, uv2)) return std::nullopt;
    const Eigen::Vector2d d = uv2 - uv;  // image motion of a 1 mm move along the normal
    const double px_per_m = d.norm() * 1000.0;
    if (px_per_m < 1e-3) return std::nullopt;
    const Eigen::Vector2d dir = d.normalized();
    // An outer outline: outside the rendered silhouette just beyond, inside just before.
    if (mask_at(buf.mask, uv.x() + 1.5 * dir.x(), uv.y() + 1.5 * dir.y()) != 0) return std::nullopt;
    if (mask_at(buf.mask, uv.x() - 1.5 * dir.x(), uv.y() - 1.5 * dir.y()) == 0) return std::nullopt;
    // Observed signed distance (positive: the model reaches beyond the silhouette), less the
    // vertex's own offset from the rendered outline (outline_correction).
    double e = sil.sample(uv.x(), uv.y());
    if (opt_.outline_correction) e -= outline_distance(buf.mask, uv.x(), uv.y(), 3);
    e = std::clamp(e, -opt_.clamp_px, opt_.clamp_px);
    Reading rd{static_cast<int>(k), static_cast<float>(-e / px_per_m), {}};
    rd.phi.fill(0.f);
    rd.phi[0] = 1.f;
    if (opt_.fit_weights) {
      // Shifting weight Δw_i onto influence i (Σ Δw = 0) moves the vertex by Σ_i Δw_i (H_bi r - p).
      const Eigen::Vector4d r(rest[k].x(), rest[k].y(), rest[k].z(), 1.0);
      for (int i = 0; i < body::kMaxInfluences; ++i) {
        const int bone = weights.bone[k][i];
        if (bone < 0) continue;
        rd.phi[1 + i] = static_cast<float>(n.dot((H_[fi][static_cast<size_t>(bone)] * r).head<3>() - X));
      }
    }
    return rd;
  }

  /// A reading's rows of the joints' normal equations: the vertex moves by Σ_i w_i D_{b_i j} δ_j;
  /// only the joints above its bones move it, so only those blocks are accumulated.
  void add_joint_reading(size_t fi, size_t k, const Eigen::Vector3d& n, const body::SkinWeights& weights,
                         const Reading& rd, Eigen::MatrixXd& N, Eigen::VectorXd& r) const {
    std::array<int, 64> js;
    std::array<Eigen::Vector3d, 64> ph;
    int nj = 0;
    for (int i = 0; i < body::kMaxInfluences; ++i) {
      const int bone = weights.bone[k][i];
      const double w = weights.weight[k][i];
      if (bone < 0 || w == 0) continue;
      for (const JointLever& lv : levers_[fi][static_cast<size_t>(bone)]) {
        const int j = lv.joint;
        const Eigen::Vector3d d = w * (n.transpose() * lv.D).transpose();
        int slot = 0;
        while (slot < nj && js[static_cast<size_t>(slot)] != j) ++slot;
        if (slot == nj) {
          if (nj == static_cast<int>(js.size())) continue;  // deeper than any body skeleton
          js[static_cast<size_t>(nj)] = j;
          ph[static_cast<size_t>(nj++)] = Eigen::Vector3d::Zero();
        }
        ph[static_cast<size_t>(slot)] += d;
      }
    }
    for (int a = 0; a < nj; ++a) {
      const int ja = js[static_cast<size_t>(a)];
      r.segment<3>(3 * ja) += ph[static_cast<size_t>(a)] * static_cast<double>(rd.e);
      for (int b = 0; b < nj; ++b) {
        const int jb = js[static_cast<size_t>(b)];
        if (jb > ja) continue;  // the lower triangle of blocks (ja >= jb)
        N.block<3, 3>(3 * ja, 3 * jb) += ph[static_cast<size_t>(a)] * ph[static_cast<size_t>(b)].transpose();
      }
    }
  }

  struct JointLever {
    int joint;
    Eigen::Matrix3d D;
  };
  const body::SkinnedModel& model_;
  const std::vector<Eigen::VectorXd>& poses_;
  const capture::Capture& cap_;
  const silhouette::SilhouetteSet& sils_;
  const SilhouetteFitOptions& opt_;
  int nb_;
  size_t V_, F_, C_;
  int J_;  // joint unknowns: each bone's offset from its parent
  int U_;  // unknowns per vertex: the move along the normal (and the weight changes)
  std::unique_ptr<track::SilhouetteRenderer> renderer_;
  std::vector<track::InputMask> inputs_;
  std::vector<std::vector<int>> nbr_;
  std::vector<std::vector<Eigen::Matrix4d>> H_;
  std::vector<std::vector<std::vector<JointLever>>> levers_;  // [frame][bone]
};

}  // namespace

SilhouetteFitResult fit_to_silhouettes(const body::SkinnedModel& model, const std::vector<Eigen::VectorXd>& poses,
                                       const capture::Capture& cap, const silhouette::SilhouetteSet& sils,
                                       const SilhouetteFitOptions& opt, const JobContext& ctx) {
  if (poses.size() != cap.frames.size())
    throw std::invalid_argument("fit_to_silhouettes: one pose per capture frame expected");
  body::Skeleton skel = model.skeleton;
  const int nb = skel.bone_count();
  const size_t V = model.rest.vertices.size();
  Fitter fitter(model, poses, cap, sils, opt);

  SilhouetteFitResult out;
  out.model = model;
  std::vector<geometry::Vec3f> rest = model.rest.vertices;
  body::SkinWeights weights = model.weights;
  std::vector<double> total(V, 0.0);  // move so far along the start normal
  const std::vector<geometry::Vec3f> normals0 = geometry::vertex_normals(model.rest);
  Measurement cur = fitter.measure(rest, weights);
  out.xor_per_round.push_back(cur.xor_pixels);
  double step_scale = 1.0;
  double joint_scale = 1.0;
  for (int r = 0; r < opt.rounds; ++r) {
    ctx.check_stop();
    ctx.report(static_cast<double>(r) / opt.rounds, "refine", "silhouette fit round " + std::to_string(r + 1));
    if (fitter.joint_unknowns() > 0) {
      // The joints first, kept when the XOR falls.
      body::Skeleton trial = fitter.joint_step(skel, cur, joint_scale);
      fitter.transforms(trial);
      Measurement m = fitter.measure(rest, weights);
      if (m.xor_pixels < cur.xor_pixels) {
        skel = std::move(trial);
        cur = std::move(m);
        out.xor_per_round.push_back(cur.xor_pixels);
      } else {
        fitter.transforms(skel);
        joint_scale *= 0.5;
      }
    }
    // Then the vertices (and weights), kept when the XOR falls.
    const std::vector<VecU> d = fitter.vertex_step(cur, weights);
    std::vector<geometry::Vec3f> trial = rest;
    std::vector<double> trial_total = total;
    body::SkinWeights trial_weights = weights;
    fitter.apply_step(d, step_scale, total, weights, normals0, trial, trial_total, trial_weights);
    Measurement m = fitter.measure(trial, trial_weights);
    if (m.xor_pixels >= cur.xor_pixels) {  // no better: a smaller step next round
      step_scale *= 0.5;
      continue;
    }
    rest.swap(trial);
    total.swap(trial_total);
    weights = std::move(trial_weights);
    cur = std::move(m);
    out.xor_per_round.push_back(cur.xor_pixels);
    ++out.rounds_kept;
  }
  out.model.rest.vertices = rest;
  out.model.weights = weights;
  out.model.skeleton = skel;
  double s = 0;
  for (double x : total) s += std::abs(x);
  out.mean_move_m = V ? s / static_cast<double>(V) : 0.0;
  double dw = 0;
  for (size_t k = 0; k < V; ++k)
    for (int i = 0; i < body::kMaxInfluences; ++i) dw += 0.5 * std::abs(weights.weight[k][i] - model.weights.weight[k][i]);
  out.mean_weight_change = V ? dw / static_cast<double>(V) : 0.0;
  for (int j = 0; j < nb; ++j)
    out.max_joint_move_m = std::max(out.max_joint_move_m, (skel.bones[static_cast<size_t>(j)].rest_offset.topRightCorner<3, 1>() -
                                                           model.skeleton.bones[static_cast<size_t>(j)].rest_offset.topRightCorner<3, 1>()).norm());
  return out;
}

}  // namespace tt::refine
