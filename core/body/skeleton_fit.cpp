#include "core/body/skeleton_fit.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>

#include <Eigen/Dense>

#include "core/body/default_skeleton.hpp"
#include "core/util/error.hpp"

namespace tt::body {

Skeleton scaled_skeleton(const Skeleton& base, const std::vector<Eigen::Vector3d>& scales) {
  Skeleton s = base;
  for (int b = 0; b < s.bone_count(); ++b) {
    s.bones[b].tip = scales[b].cwiseProduct(base.bones[b].tip);
    const int p = base.bones[b].parent;
    if (p >= 0) s.bones[b].rest_offset.topRightCorner<3, 1>() = scales[p].cwiseProduct(base.bones[b].rest_offset.topRightCorner<3, 1>());
  }
  return s;
}

Eigen::Vector3d target_point(const Skeleton& s, const std::vector<Eigen::Matrix4d>& M, const JointTarget& t) {
  const Eigen::Matrix4d& m = M[t.bone];
  return t.tip ? Eigen::Vector3d(m.topLeftCorner<3, 3>() * s.bones[t.bone].tip + m.topRightCorner<3, 1>())
               : Eigen::Vector3d(m.topRightCorner<3, 1>());
}

namespace {

// ---- Projected Levenberg–Marquardt with a forward-difference Jacobian. ----
using ResidualFn = std::function<Eigen::VectorXd(const Eigen::VectorXd&)>;

int levenberg_marquardt(const ResidualFn& f, Eigen::VectorXd& x, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi,
                        const Eigen::VectorXd& step, int max_iterations, const JobContext* job) {
  x = x.cwiseMax(lo).cwiseMin(hi);
  Eigen::VectorXd r = f(x);
  double cost = r.squaredNorm();
  double mu = 1e-3;
  int it = 0;
  for (; it < max_iterations; ++it) {
    if (job) job->check_stop();
    Eigen::MatrixXd J(r.size(), x.size());
    for (Eigen::Index i = 0; i < x.size(); ++i) {
      Eigen::VectorXd xp = x;
      double h = step[i];
      if (xp[i] + h > hi[i]) h = -h;  // stay inside the box
      xp[i] += h;
      J.col(i) = (f(xp) - r) / h;
    }
    const Eigen::MatrixXd JtJ = J.transpose() * J;
    const Eigen::VectorXd g = J.transpose() * r;
    bool improved = false;
    for (int tries = 0; tries < 8 && !improved; ++tries) {
      Eigen::MatrixXd A = JtJ;
      A.diagonal() += mu * (JtJ.diagonal().array() + 1e-9).matrix();
      const Eigen::VectorXd dx = A.ldlt().solve(-g);
      const Eigen::VectorXd xn = (x + dx).cwiseMax(lo).cwiseMin(hi);
      const Eigen::VectorXd rn = f(xn);
      const double cn = rn.squaredNorm();
      if (cn < cost) {
        const double gain = cost - cn;
        x = xn;
        r = rn;
        cost = cn;
        mu = std::max(mu / 3.0, 1e-9);
        improved = true;
        if (gain < 1e-12 * (1 + cost)) return it + 1;
      } else {
        mu *= 4.0;
      }
    }
    if (!improved) break;
  }
  return it;
}

// ---- Slices of the body ----
struct Cluster {
  double xmin = 0, xmax = 0;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  double ymin = 0, ymax = 0;
  int n = 0;
  bool spans_midline(double mid) const { return xmin < mid && xmax > mid; }
};

// Cross-sections of the mesh by horizontal planes: the triangles' intersection segments, joined
// into connected loops through the mesh edges they cross.
class Slicer {
 public:
  explicit Slicer(const geometry::Mesh& m) : m_(m) {
    const auto box = geometry::bounding_box(m.vertices);
    zmin_ = box.lo.z();
    zmax_ = box.hi.z();
  }
  std::vector<Cluster> at(double z, double /*half*/ = 0, double /*gap*/ = 0) const {
    std::map<std::pair<int, int>, int> edge_id;
    std::vector<int> parent;
    std::vector<Eigen::Vector3d> point;
    auto find = [&](int a) {
      while (parent[a] != a) a = parent[a] = parent[parent[a]];
      return a;
    };
    auto node = [&](int a, int b) {
      if (a > b) std::swap(a, b);
      auto [it, fresh] = edge_id.emplace(std::make_pair(a, b), static_cast<int>(parent.size()));
      if (fresh) {
        parent.push_back(it->second);
        const Eigen::Vector3d pa = m_.vertices[a].cast<double>(), pb = m_.vertices[b].cast<double>();
        const double u = (z - pa.z()) / (pb.z() - pa.z());
        point.push_back(pa + u * (pb - pa));
      }
      return it->second;
    };
    std::vector<std::pair<int, int>> segs;
    for (const auto& t : m_.triangles) {
      int ends[2], n = 0;
      for (int k = 0; k < 3 && n < 2; ++k) {
        const int a = t[k], b = t[(k + 1) % 3];
        const bool above_a = m_.vertices[a].z() > z, above_b = m_.vertices[b].z() > z;
        if (above_a != above_b) ends[n++] = node(a, b);
      }
      if (n == 2) {
        segs.push_back({ends[0], ends[1]});
        parent[find(ends[0])] = find(ends[1]);
      }
    }
    std::map<int, Cluster> by_root;
    std::map<int, double> length;
    for (const auto& [a, b] : segs) {
      const int r = find(a);
      Cluster& c = by_root[r];
      const double l = (point[a] - point[b]).norm();
      if (c.n == 0) {
        c.xmin = c.xmax = point[a].x();
        c.ymin = c.ymax = point[a].y();
      }
      for (const auto& p : {point[a], point[b]}) {
        c.xmin = std::min(c.xmin, p.x());
        c.xmax = std::max(c.xmax, p.x());
        c.ymin = std::min(c.ymin, p.y());
        c.ymax = std::max(c.ymax, p.y());
      }
      c.centroid += l * 0.5 * (point[a] + point[b]);
      length[r] += l;
      ++c.n;
    }
    std::vector<Cluster> out;
    for (auto& [r, c] : by_root) {
      if (length[r] <= 0) continue;
      c.centroid /= length[r];
      out.push_back(c);
    }
    return out;
  }
  double zmin() const { return zmin_; }
  double zmax() const { return zmax_; }

 private:
  const geometry::Mesh& m_;
  double zmin_ = 0, zmax_ = 0;
};

// Winter's segment proportions (fractions of stature H).
constexpr double kAnkle = 0.039, kKnee = 0.285, kHip = 0.530, kShoulder = 0.818, kChin = 0.870;
constexpr double kUpperArm = 0.186, kForearm = 0.146, kHand = 0.108;
constexpr double kRootAboveHip = 0.03;  // the pelvis reference point a little above the hip joints

}  // namespace

std::vector<JointTarget> guess_joint_targets(const Skeleton& base, const geometry::Mesh& body) {
  if (body.vertices.size() < 100) input_error("skeleton fit: the body mesh has too few vertices");
  const Slicer sl(body);
  const double z0 = sl.zmin();
  const double H = sl.zmax() - z0;
  if (!(H > 0.3)) input_error("skeleton fit: the body is " + std::to_string(H) + " m tall; expected a standing person in metres");
  const double mid = 0.5 * (geometry::bounding_box(body.vertices).lo.x() + geometry::bounding_box(body.vertices).hi.x());
  auto Z = [&](double f) { return z0 + f * H; };
  auto torso = [&](double z) -> Cluster {
    const auto cs = sl.at(z);
    for (const auto& c : cs)
      if (c.spans_midline(mid)) return c;
    input_error("skeleton fit: no body slice crosses the midline at height " + std::to_string(z - z0) + " m");
  };
  // The side's cluster closest to the midline (legs), or farthest from it (arms).
  auto side_cluster = [&](const std::vector<Cluster>& cs, double sigma, bool outermost, const Cluster** out) {
    *out = nullptr;
    for (const auto& c : cs) {
      if (c.spans_midline(mid) || sigma * (c.centroid.x() - mid) <= 0) continue;
      if (!*out || (outermost ? sigma * (c.centroid.x() - (*out)->centroid.x()) > 0
                              : sigma * (c.centroid.x() - (*out)->centroid.x()) < 0))
        *out = &c;
    }
  };
  // Crotch: the first height where a slice crosses the midline.
  double crotch = -1;
  for (double f = 0.30; f < 0.65; f += 0.003) {
    bool spans = false;
    for (const auto& c : sl.at(Z(f))) spans = spans || c.spans_midline(mid);
    if (spans) {
      crotch = Z(f);
      break;
    }
  }
  if (crotch < 0) input_error("skeleton fit: could not find the crotch (legs never join); is the body standing?");

  std::vector<JointTarget> t;
  auto add = [&](const std::string& name, const std::string& bone, bool tip, const Eigen::Vector3d& p, double w = 1.0) {
    const int b = base.bone_index(bone);
    if (b < 0) input_error("skeleton fit: the skeleton has no bone " + bone + " (the guess needs the default skeleton's bones)");
    t.push_back({name, b, tip, p, w});
  };
  double hip_z = 0;
  for (const double sigma : {1.0, -1.0}) {
    const std::string s = sigma > 0 ? "_l" : "_r";  // the subject's left is +x
    auto leg_at = [&](double z) {
      const auto cs = sl.at(z);
      const Cluster* c = nullptr;
      side_cluster(cs, sigma, false, &c);
      if (!c) input_error("skeleton fit: no " + std::string(sigma > 0 ? "left" : "right") + " leg at height " +
                          std::to_string(z - z0) + " m");
      return *c;
    };
    const Cluster shank = leg_at(Z(2 * kAnkle));
    const Cluster foot = leg_at(Z(0.3 * kAnkle));
    const Cluster knee = leg_at(Z(kKnee));
    const Cluster thigh = leg_at(crotch - 0.03 * H);
    const double zh = std::max(Z(kHip), crotch + 0.02 * H);
    hip_z += 0.5 * zh;
    add("ankle" + s, "foot" + s, false, {shank.centroid.x(), shank.centroid.y(), Z(kAnkle)});
    add("toe" + s, "foot" + s, true, {foot.centroid.x(), foot.ymin + 0.01 * H, z0 + 0.005 * H}, 0.3);
    add("knee" + s, "tibia" + s, false, {knee.centroid.x(), knee.centroid.y(), Z(kKnee)});
    add("hip" + s, "femur" + s, false, {thigh.centroid.x(), torso(zh).centroid.y(), zh});

    // The arm: slice centroids from where it leaves the torso down to the finger tips.
    std::vector<Eigen::Vector3d> line;
    double bottom = -1;
    for (double z = Z(kShoulder); z > z0 + 0.2 * H; z -= 0.01) {
      const auto cs = sl.at(z);
      const Cluster* c = nullptr;
      side_cluster(cs, sigma, true, &c);
      const Cluster* inner = nullptr;
      side_cluster(cs, sigma, false, &inner);
      // Below the crotch the innermost cluster is the leg; the arm must be a separate one.
      if (c && z < crotch && c == inner) c = nullptr;
      if (c && !line.empty() && (c->centroid - line.back()).norm() > 0.08) c = nullptr;
      if (!c) {
        if (!line.empty()) break;
        continue;
      }
      line.push_back(c->centroid);
      bottom = z;
    }
    if (line.size() < 10)
      input_error(std::string("skeleton fit: no separate ") + (sigma > 0 ? "left" : "right") +
                  " arm found in the slices; the body should hold its arms away from the body (A-pose)");
    // Shoulder: the first 12 cm of the free arm extrapolated up to the shoulder height.
    const size_t k = std::min<size_t>(line.size() - 1, 12);
    const Eigen::Vector3d d = (line[0] - line[k]).normalized();
    const double zs = Z(kShoulder);
    const Eigen::Vector3d shoulder = line[0] + d * ((zs - line[0].z()) / std::max(1e-3, d.z()));
    std::vector<Eigen::Vector3d> poly = {shoulder};
    poly.insert(poly.end(), line.begin(), line.end());
    poly.push_back(Eigen::Vector3d(line.back().x(), line.back().y(), bottom - 0.01));
    std::vector<double> arc = {0};
    for (size_t i = 1; i < poly.size(); ++i) arc.push_back(arc.back() + (poly[i] - poly[i - 1]).norm());
    auto at_arc = [&](double a) {
      for (size_t i = 1; i < poly.size(); ++i)
        if (arc[i] >= a) {
          const double u = (a - arc[i - 1]) / std::max(1e-9, arc[i] - arc[i - 1]);
          return Eigen::Vector3d(poly[i - 1] + u * (poly[i] - poly[i - 1]));
        }
      return poly.back();
    };
    const double wrist_arc = std::max(0.3 * arc.back(), arc.back() - kHand * H);
    add("shoulder" + s, "humerus" + s, false, shoulder);
    add("elbow" + s, "radius" + s, false, at_arc(wrist_arc * kUpperArm / (kUpperArm + kForearm)));
    add("wrist" + s, "radius" + s, true, at_arc(wrist_arc));
  }
  // The spine on the torso's slice centroids.
  const auto M0 = forward_kinematics(base, base.zero_pose());
  const auto j0 = joint_positions(base, M0);
  const int rb = 0, th = require_bone(base, "thorax", "skeleton fit"), nk = require_bone(base, "neck", "skeleton fit");
  const double thorax_frac = (j0[th].z() - j0[rb].z()) / std::max(1e-6, j0[nk].z() - j0[rb].z());
  const double root_z = hip_z + kRootAboveHip * H;
  const double neck_z = Z(0.5 * (kShoulder + kChin));
  const double top_z = z0 + H;
  const double head_z = 0.5 * (neck_z + top_z);
  const double thorax_z = root_z + thorax_frac * (neck_z - root_z);
  auto spine = [&](double z) {
    const Cluster c = torso(z);
    return Eigen::Vector3d(mid, c.centroid.y(), z);
  };
  add("root", base.bones[0].name, false, spine(root_z));
  add("thorax", "thorax", false, spine(thorax_z));
  add("neck", "neck", false, spine(neck_z));
  add("head", "head", false, spine(head_z));
  Eigen::Vector3d top = spine(Z(0.97));
  top.z() = top_z;
  add("head_top", "head", true, top, 0.5);
  return t;
}

FitResult fit_skeleton_to_targets(const Skeleton& base, const std::vector<JointTarget>& targets,
                                  const Eigen::VectorXd& theta_start, const FitOptions& o, const JobContext* job) {
  if (targets.empty()) input_error("skeleton fit: no joint targets");
  for (const auto& t : targets)
    if (t.bone < 0 || t.bone >= base.bone_count()) input_error("skeleton fit: target " + t.name + " names no bone");
  const int nd = base.dof_count();
  // Scale groups: the root's three axes, then one per bone (or per left/right pair).
  std::vector<int> group(base.bone_count(), -1);
  std::map<std::string, int> by_name;
  int ng = 3;
  for (int b = 1; b < base.bone_count(); ++b) {
    std::string key = base.bones[b].name;
    if (o.symmetric_scales && key.size() > 2 && (key.ends_with("_l") || key.ends_with("_r"))) key.resize(key.size() - 2);
    auto it = by_name.find(key);
    if (it == by_name.end()) it = by_name.emplace(key, ng++).first;
    group[b] = it->second;
  }
  const int nx = nd + (o.fit_scales ? ng : 0);
  auto scales_of = [&](const Eigen::VectorXd& x, double s0) {
    std::vector<Eigen::Vector3d> s(base.bone_count(), Eigen::Vector3d::Constant(s0));
    if (!o.fit_scales) return s;
    s[0] = Eigen::Vector3d(std::exp(x[nd]), std::exp(x[nd + 1]), std::exp(x[nd + 2]));
    for (int b = 1; b < base.bone_count(); ++b) s[b].setConstant(std::exp(x[nd + group[b]]));
    return s;
  };
  // Global scale: the spread of the targets against the skeleton's at the start pose.
  Eigen::VectorXd theta0 = theta_start.size() == nd ? theta_start : a_pose(base);
  theta0 = base.clamp(theta0);
  auto spread = [&](const std::vector<Eigen::Vector3d>& p) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const auto& q : p) c += q;
    c /= static_cast<double>(p.size());
    double s = 0;
    for (const auto& q : p) s += (q - c).norm();
    return std::make_pair(c, s);
  };
  std::vector<Eigen::Vector3d> tp, sp;
  const auto M0 = forward_kinematics(base, theta0);
  for (const auto& t : targets) {
    tp.push_back(t.position);
    sp.push_back(target_point(base, M0, t));
  }
  const auto [tc, ts] = spread(tp);
  const auto [sc, ss] = spread(sp);
  const double s0 = theta_start.size() == nd ? 1.0 : std::clamp(ts / std::max(ss, 1e-9), o.scale_lo, o.scale_hi);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(nx);
  x.head(nd) = theta0;
  if (o.fit_scales) x.tail(ng).setConstant(std::log(s0));
  if (theta_start.size() != nd) {
    // Place the root so that the scaled skeleton's targets are centred on the targets.
    const Skeleton s1 = scaled_skeleton(base, scales_of(x, s0));
    const auto M1 = forward_kinematics(s1, theta0);
    Eigen::Vector3d c1 = Eigen::Vector3d::Zero();
    for (const auto& t : targets) c1 += target_point(s1, M1, t);
    c1 /= static_cast<double>(targets.size());
    for (int k = 0; k < static_cast<int>(base.bones[0].dofs.size()); ++k)
      if (base.bones[0].dofs[k].type == DofType::kTranslation) x[k] += (tc - c1)[base.bones[0].dofs[k].axis];
  }
  Eigen::VectorXd lo(nx), hi(nx), step(nx);
  {
    int k = 0;
    for (const auto& b : base.bones)
      for (const auto& d : b.dofs) {
        lo[k] = d.lo;
        hi[k] = d.hi;
        step[k] = d.type == DofType::kRotation ? 0.05 : 1e-4;
        ++k;
      }
    for (int g = 0; g < (o.fit_scales ? ng : 0); ++g) {
      lo[nd + g] = std::log(o.scale_lo);
      hi[nd + g] = std::log(o.scale_hi);
      step[nd + g] = 1e-4;
    }
  }
  const Eigen::VectorXd x0 = x;
  const double log_s0 = std::log(s0);
  auto residual = [&](const Eigen::VectorXd& xv) {
    const Skeleton s = scaled_skeleton(base, scales_of(xv, s0));
    const auto M = forward_kinematics(s, xv.head(nd));
    Eigen::VectorXd r(3 * targets.size() + nd + (o.fit_scales ? ng : 0));
    int k = 0;
    for (const auto& t : targets) {
      r.segment<3>(k) = std::sqrt(t.weight) * (target_point(s, M, t) - t.position);
      k += 3;
    }
    int d = 0;
    for (int b = 0; b < base.bone_count(); ++b)
      for (const auto& dof : base.bones[b].dofs) {
        r[k++] = (b > 0 && dof.type == DofType::kRotation) ? o.angle_prior * (xv[d] - x0[d]) : 0.0;
        ++d;
      }
    for (int g = 0; g < (o.fit_scales ? ng : 0); ++g) r[k++] = o.scale_prior * (xv[nd + g] - log_s0);
    return r;
  };
  FitResult res;
  res.iterations = levenberg_marquardt(residual, x, lo, hi, step, o.max_iterations, job);
  res.scales = scales_of(x, s0);
  res.skeleton = scaled_skeleton(base, res.scales);
  res.theta = res.skeleton.clamp(x.head(nd));
  res.targets = targets;
  const auto M = forward_kinematics(res.skeleton, res.theta);
  for (const auto& t : targets) {
    const double e = (target_point(res.skeleton, M, t) - t.position).norm();
    res.target_error_m.push_back(e);
    res.mean_error_m += e / static_cast<double>(targets.size());
    res.max_error_m = std::max(res.max_error_m, e);
    if (e > 0.05) res.warnings.push_back("skeleton fit: target " + t.name + " missed by " + std::to_string(e) + " m");
  }
  for (int g = 0; g < (o.fit_scales ? ng : 0); ++g)
    if (x[nd + g] <= lo[nd + g] + 1e-9 || x[nd + g] >= hi[nd + g] - 1e-9)
      res.warnings.push_back("skeleton fit: a bone scale reached its bound");
  return res;
}

FitResult fit_skeleton(const Skeleton& base, const geometry::Mesh& body, const FitOptions& options, const JobContext* job) {
  if (job) job->report(0.0, "fit", "guessing joints");
  const auto targets = guess_joint_targets(base, body);
  if (job) job->report(0.2, "fit", "inverse kinematics");
  auto r = fit_skeleton_to_targets(base, targets, {}, options, job);
  if (job) job->report(1.0, "fit", "done");
  return r;
}

Eigen::VectorXd ik_move_joint(const Skeleton& s, const Eigen::VectorXd& theta, int bone, const Eigen::Vector3d& target,
                              const IkOptions& o) {
  if (bone < 0 || bone >= s.bone_count()) input_error("ik: no bone with index " + std::to_string(bone));
  if (theta.size() != s.dof_count()) input_error("ik: pose has " + std::to_string(theta.size()) + " values, skeleton " +
                                                 std::to_string(s.dof_count()));
  // Free: the rotations of the bone's ancestors (and its own when moving its tip); the root's
  // translation only when the root itself is moved.
  std::vector<int> free;
  std::vector<char> chain(s.bone_count(), 0);
  for (int b = o.move_tip ? bone : s.bones[bone].parent; b >= 0; b = s.bones[b].parent) chain[b] = 1;
  for (int b = 0; b < s.bone_count(); ++b) {
    for (size_t k = 0; k < s.bones[b].dofs.size(); ++k) {
      const Dof& d = s.bones[b].dofs[k];
      const bool ok = (chain[b] && d.type == DofType::kRotation) || (b == 0 && bone == 0 && d.type == DofType::kTranslation);
      if (ok) free.push_back(s.dof_offset(b) + static_cast<int>(k));
    }
  }
  if (free.empty()) return theta;
  const JointTarget goal{"goal", bone, o.move_tip, target, 1.0};
  std::vector<JointTarget> pins;
  const auto M0 = forward_kinematics(s, theta);
  for (int p : o.pinned)
    if (p >= 0 && p < s.bone_count()) pins.push_back({"pin", p, false, M0[p].topRightCorner<3, 1>(), 10.0});
  Eigen::VectorXd x(free.size()), lo(free.size()), hi(free.size()), step(free.size());
  for (size_t i = 0; i < free.size(); ++i) {
    x[i] = theta[free[i]];
    int b = 0, k = free[i];
    while (k >= static_cast<int>(s.bones[b].dofs.size())) k -= static_cast<int>(s.bones[b++].dofs.size());
    lo[i] = s.bones[b].dofs[k].lo;
    hi[i] = s.bones[b].dofs[k].hi;
    step[i] = s.bones[b].dofs[k].type == DofType::kRotation ? 0.05 : 1e-4;
  }
  const Eigen::VectorXd x0 = x;
  auto residual = [&](const Eigen::VectorXd& xv) {
    Eigen::VectorXd th = theta;
    for (size_t i = 0; i < free.size(); ++i) th[free[i]] = xv[i];
    const auto M = forward_kinematics(s, th);
    Eigen::VectorXd r(3 + 3 * pins.size() + free.size());
    r.head<3>() = target_point(s, M, goal) - target;
    for (size_t i = 0; i < pins.size(); ++i) r.segment<3>(3 + 3 * i) = std::sqrt(pins[i].weight) * (target_point(s, M, pins[i]) - pins[i].position);
    r.tail(free.size()) = o.stay_weight * (xv - x0);
    return r;
  };
  levenberg_marquardt(residual, x, lo, hi, step, o.max_iterations, nullptr);
  Eigen::VectorXd out = theta;
  for (size_t i = 0; i < free.size(); ++i) out[free[i]] = x[i];
  return s.clamp(out);
}

}  // namespace tt::body
