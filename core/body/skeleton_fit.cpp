#include "core/body/skeleton_fit.hpp"

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <cmath>
#include <functional>
#include <map>

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include "core/body/default_skeleton.hpp"
#include "core/util/error.hpp"
#include "core/util/parallel.hpp"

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

// ---- Horizontal cross-sections of the body ----
// A region: one connected part of a cross-section (filled: the cells inside the outline), in the
// body frame (the table frame turned about z by -yaw, so that the subject faces -y).
struct Region {
  int cells = 0;
  double area = 0;
  Eigen::Vector2d c = Eigen::Vector2d::Zero();    // centroid
  Eigen::Matrix2d m2 = Eigen::Matrix2d::Zero();   // Σ area p pᵀ about the origin
  double xmin = 0, xmax = 0, ymin = 0, ymax = 0;
  int first = 0;                                   // its cells in Section::cells[first, first + cells)
  bool spans(double x) const { return xmin < x && xmax > x; }
};
struct Section {
  double z = 0;
  std::vector<Region> regions;
  std::vector<Eigen::Vector2d> cells;  // cell centres, grouped by region
};

// Cuts the mesh by the planes z_k = zmin + k dz once (segments per plane, one pass over the
// triangles); section() rasterises one plane's segments into a grid, fills the outlines (the
// cells the outside cannot reach) and labels the connected regions. Outlines need not be
// closed: an open one still gives a region (its rim).
class Slicer {
 public:
  Slicer(const geometry::Mesh& m, double dz) {
    const auto box = geometry::bounding_box(m.vertices);
    z0_ = box.lo.z();
    n_ = std::max(2, static_cast<int>(std::ceil((box.hi.z() - z0_) / dz)));
    dz_ = (box.hi.z() - z0_) / n_;
    segs_.resize(n_ + 1);
    for (const auto& t : m.triangles) {
      const auto& a = m.vertices[t[0]];
      const auto& b = m.vertices[t[1]];
      const auto& c = m.vertices[t[2]];
      const double lo = std::min({a.z(), b.z(), c.z()}), hi = std::max({a.z(), b.z(), c.z()});
      const int k0 = std::max(1, static_cast<int>(std::ceil((lo - z0_) / dz_)));
      const int k1 = std::min(n_ - 1, static_cast<int>(std::floor((hi - z0_) / dz_)));
      for (int k = k0; k <= k1; ++k) {
        const double z = this->z(k);
        float e[4];
        int n = 0;
        for (int i = 0; i < 3 && n < 4; ++i) {
          const auto& p = m.vertices[t[i]];
          const auto& q = m.vertices[t[(i + 1) % 3]];
          if ((p.z() > z) == (q.z() > z)) continue;
          const double u = (z - p.z()) / (q.z() - p.z());
          e[n++] = static_cast<float>(p.x() + u * (q.x() - p.x()));
          e[n++] = static_cast<float>(p.y() + u * (q.y() - p.y()));
        }
        if (n == 4) segs_[k].push_back({e[0], e[1], e[2], e[3]});
      }
    }
  }
  int count() const { return n_; }
  double z(int k) const { return z0_ + k * dz_; }
  int index(double z) const { return std::clamp(static_cast<int>(std::lround((z - z0_) / dz_)), 1, n_ - 1); }

  Section section(int k, double yaw, double cell) const {
    Section s;
    s.z = z(k);
    const auto& sg = segs_[k];
    if (sg.empty()) return s;
    const double cy = std::cos(yaw), sy = std::sin(yaw);
    std::vector<Eigen::Vector2d> p(2 * sg.size());
    Eigen::Vector2d lo = Eigen::Vector2d::Constant(1e30), hi = -lo;
    for (size_t i = 0; i < sg.size(); ++i)
      for (int e = 0; e < 2; ++e) {
        const double x = sg[i][2 * e], y = sg[i][2 * e + 1];
        p[2 * i + e] = {cy * x + sy * y, -sy * x + cy * y};  // Rz(-yaw)
        lo = lo.cwiseMin(p[2 * i + e]);
        hi = hi.cwiseMax(p[2 * i + e]);
      }
    cell = std::max(cell, (hi - lo).maxCoeff() / 1500.0);
    const Eigen::Vector2d o = lo - Eigen::Vector2d::Constant(2.5 * cell);
    const int W = static_cast<int>((hi.x() - o.x()) / cell) + 4, Hh = static_cast<int>((hi.y() - o.y()) / cell) + 4;
    std::vector<int> g(static_cast<size_t>(W) * Hh, 0);  // 0 free, -1 outline, -2 outside, >0 region label
    for (size_t i = 0; i < sg.size(); ++i) {
      const Eigen::Vector2d a = p[2 * i], d = p[2 * i + 1] - a;
      const int steps = static_cast<int>(d.norm() / (0.5 * cell)) + 1;
      for (int j = 0; j <= steps; ++j) {
        const Eigen::Vector2d q = (a + d * (static_cast<double>(j) / steps) - o) / cell;
        g[static_cast<size_t>(q.y()) * W + static_cast<size_t>(q.x())] = -1;
      }
    }
    std::vector<int> stack;
    auto flood = [&](int start, int from, int to, bool diagonal) {
      stack.assign(1, start);
      g[start] = to;
      while (!stack.empty()) {
        const int i = stack.back();
        stack.pop_back();
        const int x = i % W, y = i / W;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            if ((!diagonal && dx != 0 && dy != 0) || (dx == 0 && dy == 0)) continue;
            const int nx = x + dx, ny = y + dy;
            if (nx < 0 || ny < 0 || nx >= W || ny >= Hh) continue;
            const int j = ny * W + nx;
            if (to > 0 ? (g[j] == 0 || g[j] == -1) : g[j] == from) {
              g[j] = to;
              stack.push_back(j);
            }
          }
      }
    };
    flood(0, 0, -2, false);  // the outside: 4-connected, so a diagonal outline still stops it
    int label = 0;
    for (int i = 0; i < W * Hh; ++i)
      if (g[i] == 0 || g[i] == -1) flood(i, 0, ++label, true);
    std::vector<std::vector<Eigen::Vector2d>> cells(label);
    for (int i = 0; i < W * Hh; ++i)
      if (g[i] > 0) cells[g[i] - 1].push_back(o + cell * Eigen::Vector2d(i % W + 0.5, i / W + 0.5));
    for (auto& cs : cells) {
      if (cs.size() < 3) continue;  // specks
      Region r;
      r.first = static_cast<int>(s.cells.size());
      r.cells = static_cast<int>(cs.size());
      r.area = cs.size() * cell * cell;
      r.xmin = r.ymin = 1e30;
      r.xmax = r.ymax = -1e30;
      for (const auto& q : cs) {
        r.c += q;
        r.m2 += cell * cell * q * q.transpose();
        r.xmin = std::min(r.xmin, q.x());
        r.xmax = std::max(r.xmax, q.x());
        r.ymin = std::min(r.ymin, q.y());
        r.ymax = std::max(r.ymax, q.y());
      }
      r.c /= static_cast<double>(cs.size());
      s.cells.insert(s.cells.end(), cs.begin(), cs.end());
      s.regions.push_back(r);
    }
    return s;
  }

 private:
  double z0_ = 0, dz_ = 0.01;
  int n_ = 2;
  std::vector<std::vector<std::array<float, 4>>> segs_;
};

int largest(const Section& s) {
  int best = -1;
  for (int i = 0; i < static_cast<int>(s.regions.size()); ++i)
    if (best < 0 || s.regions[i].area > s.regions[best].area) best = i;
  return best;
}

// The region nearest to p (centroid distance), -1 when none is within reach; skip: a region to leave out.
int nearest(const Section& s, const Eigen::Vector2d& p, double reach, int skip = -1) {
  int best = -1;
  double bd = reach;
  for (int i = 0; i < static_cast<int>(s.regions.size()); ++i) {
    const double d = (s.regions[i].c - p).norm();
    if (i != skip && d < bd) bd = d, best = i;
  }
  return best;
}

/// TT_FIT_DEBUG set: the guess prints its cross-sections, chains and targets to stderr.
bool fit_debug() {
  static const bool on = std::getenv("TT_FIT_DEBUG") != nullptr;
  return on;
}

// Winter's segment proportions (fractions of stature H).
constexpr double kAnkle = 0.039, kKnee = 0.285, kHip = 0.530, kShoulder = 0.818, kChin = 0.870;
constexpr double kUpperArm = 0.186, kForearm = 0.146, kHand = 0.108;
// Shoulder joint to fingertip (an arm span about the stature): a traced arm is only extended
// when it is clearly shorter (a lost hand or forearm), not for a body of other proportions.
constexpr double kArmReach = 0.36, kArmShort = 0.8;
// An arm traced kArmMismatch shorter than the other one is extended to the other's length, up to
// kArmLongest of the usual, where both were traced apart from the body for kArmFreeMin at least
// (not a hand's scrap beside a trunk that the arm merged with).
constexpr double kArmMismatch = 0.02, kArmLongest = 1.2, kArmFreeMin = 0.1;
// Shoulder joints lie about 0.11 H from the midline; a traced point farther out than
// kShoulderMaxOut is on a raised upper arm, not at the shoulder.
constexpr double kShoulderOut = 0.11, kShoulderMaxOut = 0.13, kShoulderMinOut = 0.04;
// A traced arm that ends farther than kShoulderGap below the shoulders is not extended up to them;
// an upper arm is about 2 kUpperArmHalf thick; arm regions lie farther than kArmMinOut from the
// midline (nearer: a hull's scrap between the thighs, or hands held in front of the belly).
constexpr double kShoulderGap = 0.1, kUpperArmHalf = 0.03, kArmMinOut = 0.03;
// A measured chin farther than this from Winter's (fraction of H): a body of other proportions.
constexpr double kChinDeparture = 0.05;
// A still subject's hull joins the thighs kHipAboveCrotch below the hip joints (mannequin
// 0.046 H, CesiumMan 0.058 H, MakeHuman 0.071 H: the hull fills the top of the gap between the
// thighs); hips so measured that depart from Winter's by more than kHipDeparture are a body of
// other proportions.
constexpr double kHipAboveCrotch = 0.06, kHipDeparture = 0.05;
// An abdomen's centre farther than this from the middle between the shanks (fraction of H) has
// an arm merged with it.
constexpr double kMidlineDeparture = 0.015;
constexpr double kRootAboveHip = 0.03;  // the pelvis reference point a little above the hip joints

// Least-squares line x(z) = a + b z through points (x or y against z); evaluates it at z.
double line_at(const std::vector<Eigen::Vector3d>& pts, int axis, double z) {
  if (pts.empty()) return 0;
  if (pts.size() < 3) return pts.back()[axis];
  double sz = 0, sv = 0, szz = 0, szv = 0;
  for (const auto& q : pts) sz += q.z(), sv += q[axis], szz += q.z() * q.z(), szv += q.z() * q[axis];
  const double n = static_cast<double>(pts.size()), den = n * szz - sz * sz;
  if (std::abs(den) < 1e-12) return sv / n;
  const double b = (n * szv - sz * sv) / den;
  return (sv - b * sz) / n + b * z;
}

Eigen::Vector3d rotate_z(const Eigen::Vector3d& p, double yaw) {
  return Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * p;
}

// Guess in the body frame plus the facing (yaw) that maps it to the table frame.
struct BodyGuess {
  std::vector<JointTarget> targets;  // body frame
  double yaw = 0;                    // radians: table = Rz(yaw) body
  std::vector<std::string> warnings;
};

/// What the steps of the guess share: the body cut into horizontal slices in the body frame,
/// its height, midline and legs, and the targets found so far.
struct GuessContext {
  GuessContext(const Skeleton& b, const geometry::Mesh& body, double floor_z, double height, BodyGuess& o)
      : base(b), z0(floor_z), H(height), cell(std::clamp(height / 300, 0.002, 0.02)),
        sl(body, std::clamp(height / 180, 0.003, 0.02)), out(o) {}
  const Skeleton& base;
  double z0, H, cell;
  Slicer sl;
  BodyGuess& out;
  std::vector<Section> S;   // per slice, in the body frame (after the facing is known)
  double mid = 0;           // the midline (x of the abdomen's centre)
  double chin = 0;          // height of the neck's narrowest cross-section (about the chin)
  double reach = 0;         // how far a limb's centre moves between slices
  std::vector<int> leg_region[2];  // per slice, the leg's region (-1 above the crotch)

  double Z(double f) const { return z0 + f * H; }
  /// The shoulder joints' height: Winter's chin-to-shoulder drop below the measured chin.
  double shoulder_z() const { return chin - (kChin - kShoulder) * H; }
  int K(double f) const { return sl.index(Z(f)); }
  /// The torso at slice k: the region across the midline (else the one nearest to it).
  int torso(int k) const {
    const Section& s = S[k];
    int best = -1;
    for (int i = 0; i < static_cast<int>(s.regions.size()); ++i)
      if (s.regions[i].spans(mid) && (best < 0 || s.regions[i].area > s.regions[best].area)) best = i;
    if (best < 0) best = nearest(s, {mid, s.regions.empty() ? 0.0 : s.regions[0].c.y()}, 1e30);
    if (best < 0) input_error("skeleton fit: no body cross-section at height " + std::to_string(S[k].z - z0) + " m");
    return best;
  }
  Eigen::Vector3d torso_point(double z) const {
    const int k = sl.index(z);
    return Eigen::Vector3d(mid, S[k].regions[torso(k)].c.y(), z);
  }
  void add(const std::string& name, const std::string& bone, bool tip, const Eigen::Vector3d& p, double w = 1.0) {
    const int b = base.bone_index(bone);
    if (b < 0) input_error("skeleton fit: the skeleton has no bone " + bone + " (the guess needs the default skeleton's bones)");
    out.targets.push_back({name, b, tip, p, w});
  }
};


/// The facing (yaw of the body frame): the left-right axis is the widest horizontal spread of
/// the body's volume (the arms and legs of an A-pose, the shoulders); the toes point forwards.
void guess_facing(GuessContext& c) {
  const double H = c.H, cell = c.cell;
  const Slicer& sl = c.sl;
  BodyGuess& out = c.out;
  auto K = [&](double f) { return c.K(f); };
  {
    double A = 0;
    Eigen::Vector2d m1 = Eigen::Vector2d::Zero();
    Eigen::Matrix2d m2 = Eigen::Matrix2d::Zero();
    for (int k = K(0.03); k <= K(0.9); k += 3)
      for (const auto& r : sl.section(k, 0, 2 * cell).regions) A += r.area, m1 += r.area * r.c, m2 += r.m2;
    if (!(A > 0)) input_error("skeleton fit: the mesh has no cross-sections (is it closed?)");
    m1 /= A;
    const Eigen::Matrix2d cov = m2 / A - m1 * m1.transpose();
    // Principal axes of the 2x2 covariance in closed form.
    const double tr = cov.trace(), det = cov.determinant();
    const double disc = std::sqrt(std::max(0.0, 0.25 * tr * tr - det));
    const double l1 = 0.5 * tr + disc, l2 = 0.5 * tr - disc;
    double yaw = 0.5 * std::atan2(2 * cov(0, 1), cov(0, 0) - cov(1, 1));  // the major axis
    if (fit_debug()) std::fprintf(stderr, "axes %.4f %.4f yaw0 %.2f\n", l1, l2, yaw * 180 / M_PI);
    if (l1 < 1.2 * l2) {
      out.warnings.push_back("skeleton fit: the body is about as deep as it is wide; assuming it faces -y");
      yaw = 0;
    } else {
      // The feet: soles reach further forwards (-y in the body frame) than the shanks above them.
      const Section sole = sl.section(K(0.015), yaw, cell), shank = sl.section(K(0.10), yaw, cell);
      double d = 0;
      int sides = 0;
      const int ls = largest(shank);
      const double mx = ls >= 0 ? 0.5 * (shank.regions[ls].xmin + shank.regions[ls].xmax) : 0;
      for (const double sigma : {1.0, -1.0}) {
        auto biggest_on_side = [&](const Section& s) {
          int b = -1;
          for (int i = 0; i < static_cast<int>(s.regions.size()); ++i)
            if (sigma * (s.regions[i].c.x() - mx) > 0 && (b < 0 || s.regions[i].area > s.regions[b].area)) b = i;
          return b;
        };
        const int a = biggest_on_side(sole), b = biggest_on_side(shank);
        if (a >= 0 && b >= 0) d += sole.regions[a].c.y() - shank.regions[b].c.y(), ++sides;
      }
      if (sides > 0 && std::abs(d / sides) > 0.004 * H) {
        if (d > 0) yaw += M_PI;
      } else {
        out.warnings.push_back("skeleton fit: could not tell front from back by the feet; taking the side nearer -y");
        if (std::cos(yaw) < 0) yaw += M_PI;
      }
    }
    out.yaw = std::remainder(yaw, 2 * M_PI);
    if (fit_debug()) std::fprintf(stderr, "facing %.2f deg\n", out.yaw * 180 / M_PI);
  }

}

/// The legs, traced from the shanks up to where they join (the crotch): ankle, toe, knee and hip
/// targets; returns the hips' mean height.
double guess_legs(GuessContext& c) {
  const double z0 = c.z0, H = c.H, mid = c.mid, reach = c.reach;
  const Slicer& sl = c.sl;
  const std::vector<Section>& S = c.S;
  BodyGuess& out = c.out;
  std::vector<int> (&leg_region)[2] = c.leg_region;
  std::vector<Eigen::Vector3d> leg[2];
  for (auto& lr : leg_region) lr.assign(sl.count(), -1);
  double crotch = -1;
  {
    const int ks = c.K(0.10);
    Eigen::Vector2d at[2];
    for (int side = 0; side < 2; ++side) {
      const double sigma = side == 0 ? 1.0 : -1.0;
      int b = -1;
      for (int i = 0; i < static_cast<int>(S[ks].regions.size()); ++i) {
        const Region& r = S[ks].regions[i];
        if (sigma * (r.c.x() - mid) > 0 && !r.spans(mid) && (b < 0 || r.area > S[ks].regions[b].area)) b = i;
      }
      if (b < 0) input_error("skeleton fit: no separate " + std::string(side == 0 ? "left" : "right") +
                             " leg at shank height; is this a person standing with the legs apart?");
      at[side] = S[ks].regions[b].c;
    }
    for (int dir : {-1, 1}) {
      Eigen::Vector2d p[2] = {at[0], at[1]};
      for (int k = dir < 0 ? ks : ks + 1; dir < 0 ? k >= 1 : k < sl.count(); k += dir) {
        const int a = nearest(S[k], p[0], reach), b = nearest(S[k], p[1], reach);
        if (dir > 0 && (a < 0 || b < 0 || a == b)) {
          crotch = S[k].z;
          break;
        }
        if (a < 0 || b < 0 || a == b) break;
        for (int side = 0; side < 2; ++side) {
          const int r = side == 0 ? a : b;
          p[side] = S[k].regions[r].c;
          leg_region[side][k] = r;
          leg[side].push_back({p[side].x(), p[side].y(), S[k].z});
        }
      }
    }
    for (auto& l : leg) std::sort(l.begin(), l.end(), [](const auto& u, const auto& v) { return u.z() < v.z(); });
    if (crotch < c.Z(0.30) || crotch > c.Z(0.65)) {
      out.warnings.push_back("skeleton fit: the legs join at " + std::to_string(crotch - z0) +
                             " m; using body proportions for the hips");
      crotch = std::clamp(crotch, c.Z(0.30), c.Z(0.50));
    }
  }

  if (fit_debug()) std::fprintf(stderr, "crotch %.3f (%.3f H)\n", crotch - z0, (crotch - z0) / H);
  double hip_z = 0;
  for (int side = 0; side < 2; ++side) {
    const double sigma = side == 0 ? 1.0 : -1.0;
    const std::string s = side == 0 ? "_l" : "_r";  // the subject's left is +x
    const auto& L = leg[side];
    auto leg_near = [&](double z, double half) {  // centroids within z ± half
      std::vector<Eigen::Vector3d> v;
      for (const auto& q : L)
        if (std::abs(q.z() - z) <= half) v.push_back(q);
      return v;
    };
    auto leg_at = [&](double z) {
      auto v = leg_near(z, 0.02 * H);
      if (v.empty()) v = L;
      return Eigen::Vector3d(line_at(v, 0, z), line_at(v, 1, z), z);
    };
    // Winter's hip height stands unless the crotch says the legs are of other proportions (a
    // stylised figure's, a child's); the knee then lies his fraction of the way up to the hip.
    const double measured = crotch + kHipAboveCrotch * H;
    const bool own_legs = std::abs(measured - c.Z(kHip)) > kHipDeparture * H;
    const double zh = own_legs ? measured : std::max(c.Z(kHip), crotch + 0.02 * H);
    const double zk = own_legs ? c.Z(kAnkle) + (kKnee - kAnkle) / (kHip - kAnkle) * (zh - c.Z(kAnkle)) : c.Z(kKnee);
    hip_z += 0.5 * zh;
    // The thigh's axis from above the knee to below the crotch, extended up to the hip joint.
    std::vector<Eigen::Vector3d> thigh;
    for (const auto& q : L)
      if (q.z() > zk + 0.05 * H && q.z() < crotch - 0.03 * H) thigh.push_back(q);
    double hip_x = thigh.size() >= 3 ? line_at(thigh, 0, zh) : mid + sigma * 0.05 * H;
    if (sigma * (hip_x - mid) < 0.02 * H || sigma * (hip_x - mid) > 0.10 * H) hip_x = mid + sigma * 0.05 * H;
    const Eigen::Vector3d ankle = leg_at(c.Z(2 * kAnkle));
    c.add("ankle" + s, "foot" + s, false, {ankle.x(), ankle.y(), c.Z(kAnkle)});
    {
      const Section& so = S[c.K(0.005)];
      const int f = nearest(so, ankle.head<2>(), 0.15 * H);
      if (f >= 0) c.add("toe" + s, "foot" + s, true, {so.regions[f].c.x(), so.regions[f].ymin + 0.01 * H, z0 + 0.005 * H}, 0.3);
    }
    c.add("knee" + s, "tibia" + s, false, leg_at(zk));
    c.add("hip" + s, "femur" + s, false, {hip_x, c.torso_point(zh).y(), zh});
  }

  return hip_z;
}

/// A traced arm: the polyline from the shoulder down to the arm's lowest traced point, and its
/// arc length. Empty when no arm was found apart from the body.
struct ArmLine {
  std::vector<Eigen::Vector3d> poly;
  std::vector<double> arc;
  double free = 0;  // length of the part traced apart from the body
  double seen() const { return arc.empty() ? 0.0 : arc.back(); }
};

/// One arm (side 0: the subject's left, +x), traced up from the hand (where it is clearly apart
/// from the body) to the shoulder; empty without a free arm.
ArmLine trace_arm(GuessContext& c, int side) {
  const double H = c.H, cell = c.cell, mid = c.mid, reach = c.reach;
  const Slicer& sl = c.sl;
  const std::vector<Section>& S = c.S;
  const std::vector<int> (&leg_region)[2] = c.leg_region;
  const double sigma = side == 0 ? 1.0 : -1.0;
  const double min_area = 4 * cell * cell;
  auto free_limb = [&](int k, int i) {
    const Region& r = S[k].regions[i];
    return r.area >= min_area && !r.spans(mid) && sigma * (r.c.x() - mid) > kArmMinOut * H && i != leg_region[0][k] &&
           i != leg_region[1][k] && i != c.torso(k);
  };
  // Chains of separate regions, slice by slice upwards; the arm is the longest.
  std::vector<Eigen::Vector3d> best, cur;
  std::vector<int> best_k, cur_k, best_r, cur_r;  // slice and region of each centre
  auto close = [&] {
    if (!cur.empty() && (best.empty() || cur.back().z() - cur.front().z() > best.back().z() - best.front().z()))
      best = cur, best_k = cur_k, best_r = cur_r;
    cur.clear();
    cur_k.clear();
    cur_r.clear();
  };
  for (int k = c.K(0.2); k <= c.K(0.88); ++k) {
    int pick = -1;
    if (!cur.empty()) {
      pick = nearest(S[k], cur.back().head<2>(), reach);
      if (pick >= 0 && !free_limb(k, pick)) pick = -1;
      if (pick < 0) close();
    }
    if (cur.empty())
      for (int i = 0; i < static_cast<int>(S[k].regions.size()); ++i)
        if (free_limb(k, i) && (pick < 0 || sigma * (S[k].regions[i].c.x() - S[k].regions[pick].c.x()) > 0)) pick = i;
    if (pick >= 0) {
      cur.push_back({S[k].regions[pick].c.x(), S[k].regions[pick].c.y(), S[k].z});
      cur_k.push_back(k);
      cur_r.push_back(pick);
    }
  }
  close();
  const double zs = c.shoulder_z();
  if (fit_debug() && !best.empty())
    std::fprintf(stderr, "arm %d chain %zu slices z %.3f..%.3f (%.3f H), shoulder z %.3f\n", side, best.size(),
                 best.front().z() - c.z0, best.back().z() - c.z0, (best.back().z() - best.front().z()) / H, zs - c.z0);
  if (best.size() < 2) return {};
  // Above the chain the arm has merged with the torso: follow its outer side (the region's
  // outermost cells less the arm's half width measured on the free part).
  std::vector<Eigen::Vector3d> line = best;
  const double bottom = best.front().z() - 0.5 * (sl.z(2) - sl.z(1));
  {
    std::vector<double> hw;
    for (size_t i = best.size() > 8 ? best.size() - 8 : 0; i < best.size(); ++i) {
      const Region& r = S[best_k[i]].regions[best_r[i]];
      hw.push_back(sigma > 0 ? r.xmax - r.c.x() : r.c.x() - r.xmin);
    }
    std::nth_element(hw.begin(), hw.begin() + hw.size() / 2, hw.end());
    const double half = hw[hw.size() / 2];
    for (int k = best_k.back() + 1; k < sl.count() && S[k].z <= zs + 0.02 * H; ++k) {
      const int r = nearest(S[k], line.back().head<2>(), 0.5 * H);
      if (r < 0) break;
      const Section& sec = S[k];
      const Region& R = sec.regions[r];
      const double outer = sigma > 0 ? R.xmax : R.xmin;
      const double x = outer - sigma * half;
      double y = 0;
      int n = 0;
      for (int i = R.first; i < R.first + R.cells; ++i)
        if (sigma * (sec.cells[i].x() - x) > -half) y += sec.cells[i].y(), ++n;
      if (n == 0) break;
      const Eigen::Vector3d q(x, y / n, sec.z);
      if ((q.head<2>() - line.back().head<2>()).norm() > reach || sigma * (x - mid) < 0.05 * H) break;
      line.push_back(q);
    }
  }
  // Shoulder: on the traced arm at shoulder height, or the top 10 cm of it extended up to there.
  Eigen::Vector3d shoulder;
  if (line.back().z() >= zs) {
    size_t i = 1;
    while (line[i].z() < zs) ++i;
    const double u = (zs - line[i - 1].z()) / std::max(1e-9, line[i].z() - line[i - 1].z());
    shoulder = line[i - 1] + u * (line[i] - line[i - 1]);
    line.resize(i);
  } else if (zs - line.back().z() > kShoulderGap * H) {
    // Traced only far below (a hand apart from a trunk that the hanging arm merged with): no
    // line to extend; the shoulder lies an upper arm's half width inside the torso's outer side.
    const int k = sl.index(zs);
    const Region& R = S[k].regions[c.torso(k)];
    shoulder = {(sigma > 0 ? R.xmax : R.xmin) - sigma * kUpperArmHalf * H, c.torso_point(zs).y(), zs};
  } else {
    std::vector<Eigen::Vector3d> top;
    for (const auto& q : line)
      if (q.z() > line.back().z() - 0.06 * H) top.push_back(q);
    shoulder = {line_at(top, 0, zs), line_at(top, 1, zs), zs};
  }
  if (sigma * (shoulder.x() - mid) > kShoulderMaxOut * H || sigma * (shoulder.x() - mid) < kShoulderMinOut * H)
    shoulder.x() = mid + sigma * kShoulderOut * H;
  std::reverse(line.begin(), line.end());
  std::vector<Eigen::Vector3d> poly = {shoulder};
  poly.insert(poly.end(), line.begin(), line.end());
  poly.push_back(Eigen::Vector3d(line.back().x(), line.back().y(), bottom));
  std::vector<double> arc = {0};
  for (size_t i = 1; i < poly.size(); ++i) arc.push_back(arc.back() + (poly[i] - poly[i - 1]).norm());
  double free = 0;
  for (size_t i = 1; i < best.size(); ++i) free += (best[i] - best[i - 1]).norm();
  return {poly, arc, free};
}

/// Shoulder, elbow and wrist targets on a traced arm. A hull may lack the hands or forearms
/// (carved away where they moved between frames): a short arm is continued straight, along the
/// shoulder-to-end chord, to the usual arm length, and an arm clearly shorter than the other
/// one to the other's length (arms are of one length; a hull only ever shortens them) where both
/// were traced along a stretch apart from the body.
void place_arm(GuessContext& c, int side, ArmLine a, const ArmLine& other) {
  const double H = c.H;
  const std::string s = side == 0 ? "_l" : "_r";
  const std::string which = side == 0 ? "left" : "right";
  if (a.poly.empty()) {
    // No free arm: the A-pose by proportions, weakly.
    c.out.warnings.push_back("skeleton fit: no separate " + which + " arm found in the slices; placing it by body proportions");
    const double sigma = side == 0 ? 1.0 : -1.0, zs = c.shoulder_z();
    const Eigen::Vector3d sh(c.mid + sigma * 0.13 * H, c.torso_point(zs).y(), zs);
    const double c45 = std::sqrt(0.5);
    const Eigen::Vector3d el = sh + kUpperArm * H * Eigen::Vector3d(sigma * c45, 0, -c45);
    c.add("shoulder" + s, "humerus" + s, false, sh, 0.5);
    c.add("elbow" + s, "radius" + s, false, el, 0.1);
    c.add("wrist" + s, "radius" + s, true, el + kForearm * H * Eigen::Vector3d(sigma * c45, 0, -c45), 0.1);
    return;
  }
  std::vector<Eigen::Vector3d>& poly = a.poly;
  std::vector<double>& arc = a.arc;
  const Eigen::Vector3d shoulder = poly.front();
  const double arm_length = kArmReach * H, seen = a.seen();
  double want = seen < kArmShort * arm_length ? arm_length : seen;
  if (a.free > kArmFreeMin * H && other.free > kArmFreeMin * H && other.seen() - want > kArmMismatch * H)
    want = std::min(other.seen(), kArmLongest * arm_length);
  if (want > seen) {
    c.out.warnings.push_back("skeleton fit: the " + which + " arm ends " + std::to_string(seen) +
                             " m from the shoulder; extending it to " + std::to_string(want) + " m");
    poly.push_back(poly.back() + (poly.back() - shoulder).normalized() * (want - seen));
    arc.push_back(want);
  }
  auto at_arc = [&](double a) {
    for (size_t i = 1; i < poly.size(); ++i)
      if (arc[i] >= a) {
        const double u = (a - arc[i - 1]) / std::max(1e-9, arc[i] - arc[i - 1]);
        return Eigen::Vector3d(poly[i - 1] + u * (poly[i] - poly[i - 1]));
      }
    return poly.back();
  };
  const double wrist_arc = std::max(0.3 * arc.back(), arc.back() - kHand * H);
  const double elbow_arc = wrist_arc * kUpperArm / (kUpperArm + kForearm);
  c.add("shoulder" + s, "humerus" + s, false, shoulder);
  c.add("elbow" + s, "radius" + s, false, at_arc(elbow_arc), elbow_arc > seen ? 0.3 : 1.0);
  c.add("wrist" + s, "radius" + s, true, at_arc(wrist_arc), wrist_arc > seen ? 0.3 : 1.0);
}

/// The spine on the torso's centres: root, thorax, neck, head and head top targets.
void guess_spine(GuessContext& c, double hip_z) {
  const Skeleton& base = c.base;
  const double z0 = c.z0, H = c.H;
  const auto M0 = forward_kinematics(base, base.zero_pose());
  const auto j0 = joint_positions(base, M0);
  const int th = require_bone(base, "thorax", "skeleton fit"), nk = require_bone(base, "neck", "skeleton fit");
  const double root_z = hip_z + kRootAboveHip * H;
  const double neck_z = 0.5 * (c.shoulder_z() + c.chin);
  const double top_z = z0 + H;
  const double head_z = 0.5 * (neck_z + top_z);
  c.add("root", base.bones[0].name, false, c.torso_point(root_z));
  // The neck joint at the base of the neck (halfway from the shoulders to the chin), the thorax
  // joint at the skeleton's own fraction of the way from the root up to it.
  const double thorax_frac = std::clamp((j0[th].z() - j0[0].z()) / std::max(1e-6, j0[nk].z() - j0[0].z()), 0.0, 1.0);
  c.add("thorax", "thorax", false, c.torso_point(root_z + thorax_frac * (neck_z - root_z)));
  c.add("neck", "neck", false, c.torso_point(neck_z));
  c.add("head", "head", false, c.torso_point(head_z));
  Eigen::Vector3d top = c.torso_point(c.Z(0.97));
  top.z() = top_z;
  c.add("head_top", "head", true, top, 0.5);
}

/// The measured chin's height: where the torso's cross-section, going up from the chest, first
/// falls below half of the largest below it (the shoulders, or the arms merged with them), then
/// the narrowest slice (least area over three) in the 0.04 H above. Heads and necks vary more than Winter's
/// table allows (a stylised figure's head is a fifth of its height, a child's too): CesiumMan's
/// shoulders lie at 0.71 H, MakeHuman's at 0.79 H, Winter's at 0.818 H, each body's chin about
/// 0.05 H above them. A head that moved is carved as thin as the neck in the initial hull, so
/// the search stays next to the drop. Winter's chin where no drop is found.
double measure_chin(const GuessContext& c) {
  const int n = c.sl.count();
  std::vector<double> area(static_cast<size_t>(n), 0.0);
  for (int k = 1; k < n; ++k)
    if (!c.S[k].regions.empty()) area[k] = c.S[k].regions[c.torso(k)].area;
  const int lo = std::max(1, c.K(0.70)), hi = std::min(n - 2, c.K(0.93));
  double amax = 0;  // the largest cross-section from the waist up to slice k
  for (int k = std::max(1, c.K(0.55)); k < lo; ++k) amax = std::max(amax, area[k]);
  int drop = -1;
  for (int k = lo; k <= hi && drop < 0; ++k) {
    if (area[k] > 0 && area[k] < 0.5 * amax) drop = k;
    amax = std::max(amax, area[k]);
  }
  if (drop < 0) return c.Z(kChin);
  int best = drop;
  double best_area = 1e30;
  for (int k = drop; k <= std::min(hi, c.sl.index(c.S[drop].z + 0.04 * c.H)); ++k) {
    const double a = area[k - 1] + area[k] + area[k + 1];
    if (area[k] > 0 && a < best_area) best = k, best_area = a;
  }
  return c.S[best].z;
}

/// The midline: the abdomen's centre, unless an arm hanging against it pulls that off the
/// middle between the shanks (the two largest regions at shank height, of like size).
double guess_midline(const GuessContext& c) {
  const Section& s = c.S[c.K(0.58)];
  const int t = largest(s);
  if (t < 0) input_error("skeleton fit: no body cross-section at hip height");
  const double abdomen = 0.5 * (0.5 * (s.regions[t].xmin + s.regions[t].xmax) + s.regions[t].c.x());
  const Section& sh = c.S[c.K(0.10)];
  std::vector<const Region*> r;
  for (const Region& q : sh.regions) r.push_back(&q);
  std::sort(r.begin(), r.end(), [](const Region* a, const Region* b) { return a->area > b->area; });
  if (r.size() < 2 || r[1]->area < 0.5 * r[0]->area) return abdomen;
  const double legs = 0.5 * (r[0]->c.x() + r[1]->c.x());
  return std::abs(abdomen - legs) > kMidlineDeparture * c.H ? legs : abdomen;
}

BodyGuess guess_in_body_frame(const Skeleton& base, const geometry::Mesh& body) {
  if (body.vertices.size() < 100) input_error("skeleton fit: the body mesh has too few vertices");
  const auto box = geometry::bounding_box(body.vertices);
  // The floor: the lowest point, or the table (z = 0) where a hull leaks a little below it.
  const double z0 = box.lo.z() < 0 && box.lo.z() > -0.1 && box.hi.z() > 0.3 ? 0.0 : box.lo.z();
  const double H = box.hi.z() - z0;
  if (!(H > 0.3) || !(H < 4.0))
    input_error("skeleton fit: the body is " + std::to_string(H) + " m tall; expected a standing person in metres");
  if (box.size().head<2>().maxCoeff() > 2.5 * H)
    input_error("skeleton fit: the mesh is " + std::to_string(box.size().head<2>().maxCoeff()) + " m wide and " +
                std::to_string(H) + " m tall; expected a standing person");
  BodyGuess out;
  GuessContext c(base, body, z0, H, out);
  guess_facing(c);
  c.S.resize(c.sl.count());
  tt::parallel_for(1, c.sl.count(), [&](std::size_t k) { c.S[k] = c.sl.section(static_cast<int>(k), out.yaw, c.cell); });
  if (fit_debug())
    for (int k = 1; k < c.sl.count(); k += 2) {
      std::fprintf(stderr, "z %.3f:", c.S[k].z - z0);
      for (const auto& r : c.S[k].regions) std::fprintf(stderr, "  [%.3f %.3f | %.3f..%.3f a%.1f]", r.c.x(), r.c.y(), r.xmin, r.xmax, 1e4 * r.area);
      std::fprintf(stderr, "\n");
    }
  c.mid = guess_midline(c);
  // Winter's heights stand unless the measured chin departs from his by more than adults differ
  // (a few hundredths of H): on a hull, fat or carved by the motion, the measurement is the
  // noisier of the two, and a raised arm's shoulder is read where the arm crosses that height.
  const double chin = measure_chin(c);
  c.chin = std::abs(chin - c.Z(kChin)) > kChinDeparture * H ? chin : c.Z(kChin);
  c.reach = 0.05 + 2 * (c.sl.z(2) - c.sl.z(1));
  const double hip_z = guess_legs(c);
  const ArmLine arms[2] = {trace_arm(c, 0), trace_arm(c, 1)};
  for (int side = 0; side < 2; ++side) place_arm(c, side, arms[side], arms[1 - side]);
  guess_spine(c, hip_z);
  if (fit_debug())
    for (const auto& t : out.targets)
      std::fprintf(stderr, "target %-12s %.3f %.3f %.3f w%.2f\n", t.name.c_str(), t.position.x(), t.position.y(), t.position.z() - z0, t.weight);
  return out;
}

}  // namespace

JointGuess guess_joints(const Skeleton& base, const geometry::Mesh& body) {
  BodyGuess g = guess_in_body_frame(base, body);
  JointGuess out;
  out.facing_deg = g.yaw * 180.0 / M_PI;
  out.warnings = std::move(g.warnings);
  out.targets = std::move(g.targets);
  for (auto& t : out.targets) t.position = rotate_z(t.position, g.yaw);
  return out;
}

std::vector<JointTarget> guess_joint_targets(const Skeleton& base, const geometry::Mesh& body) {
  return guess_joints(base, body).targets;
}

FitResult fit_skeleton(const Skeleton& base, const geometry::Mesh& body, const FitOptions& options, const JobContext* job) {
  if (job) job->report(0.0, "fit", "guessing joints");
  BodyGuess g = guess_in_body_frame(base, body);
  if (job) job->report(0.2, "fit", "inverse kinematics");
  // The IK starts from the A-pose facing -y, so it runs in the body frame; the result is turned
  // back by the facing: M_root = T_root Tr(t) Rz Ry Rx with T_root a translation, so turning the
  // world about z adds the facing to rz and turns (T_root's offset + t).
  const Bone& root = base.bones[0];
  const bool turnable = root.dofs.size() >= 4 && root.rest_offset.topLeftCorner<3, 3>().isIdentity(1e-9) &&
                        root.dofs[0].type == DofType::kTranslation && root.dofs[0].axis == 0 &&
                        root.dofs[1].type == DofType::kTranslation && root.dofs[1].axis == 1 &&
                        root.dofs[2].type == DofType::kTranslation && root.dofs[2].axis == 2 &&
                        root.dofs[3].type == DofType::kRotation && root.dofs[3].axis == 2;
  if (!turnable)
    for (auto& t : g.targets) t.position = rotate_z(t.position, g.yaw);
  FitResult r = fit_skeleton_to_targets(base, g.targets, {}, options, job);
  if (turnable) {
    const Eigen::Vector3d p = root.rest_offset.topRightCorner<3, 1>();
    const Eigen::Vector3d tr = rotate_z(p + r.theta.head<3>(), g.yaw) - p;
    r.theta.head<3>() = tr;
    r.theta[3] = std::remainder(r.theta[3] + g.yaw * 180.0 / M_PI, 360.0);
    r.theta = r.skeleton.clamp(r.theta);
    for (auto& t : r.targets) t.position = rotate_z(t.position, g.yaw);
  }
  r.facing_deg = g.yaw * 180.0 / M_PI;
  r.warnings.insert(r.warnings.begin(), g.warnings.begin(), g.warnings.end());
  if (job) job->report(1.0, "fit", "done");
  return r;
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
  lo.head(base.dof_count()) = base.lower_limits();
  hi.head(base.dof_count()) = base.upper_limits();
  {
    int k = 0;
    for (const auto& b : base.bones)
      for (const auto& d : b.dofs) step[k++] = d.type == DofType::kRotation ? 0.05 : 1e-4;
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

Eigen::VectorXd ik_move_joint(const Skeleton& s, const Eigen::VectorXd& theta, int bone, const Eigen::Vector3d& target,
                              const IkOptions& o) {
  if (bone < 0 || bone >= s.bone_count()) input_error("ik: no bone with index " + std::to_string(bone));
  if (theta.size() != s.dof_count()) input_error("ik: pose has " + std::to_string(theta.size()) + " values, skeleton " +
                                                 std::to_string(s.dof_count()));
  // Free: the rotations of the bone's ancestors (and its own when moving its tip); the root's
  // translation only when the root itself is moved.
  std::vector<int> free;
  std::vector<double> stay;  // per free freedom
  std::vector<double> chain(s.bone_count(), 0.0);  // stiffness of each bone that may turn, 0: fixed
  if (o.chain.empty()) {
    for (int b = o.move_tip ? bone : s.bones[bone].parent; b >= 0; b = s.bones[b].parent) chain[b] = 1;
  } else {
    for (size_t i = 0; i < o.chain.size(); ++i)
      if (o.chain[i] >= 0 && o.chain[i] < s.bone_count()) chain[o.chain[i]] = i < o.chain_stiffness.size() ? o.chain_stiffness[i] : 1.0;
  }
  for (int b = 0; b < s.bone_count(); ++b) {
    for (size_t k = 0; k < s.bones[b].dofs.size(); ++k) {
      const Dof& d = s.bones[b].dofs[k];
      const bool ok = (chain[b] > 0 && d.type == DofType::kRotation) || (b == 0 && bone == 0 && d.type == DofType::kTranslation);
      if (ok) {
        free.push_back(s.dof_offset(b) + static_cast<int>(k));
        stay.push_back(o.stay_weight * (chain[b] > 0 ? chain[b] : 1.0));
      }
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
    for (size_t i = 0; i < free.size(); ++i) r[static_cast<Eigen::Index>(3 + 3 * pins.size() + i)] = stay[i] * (xv[i] - x0[i]);
    return r;
  };
  levenberg_marquardt(residual, x, lo, hi, step, o.max_iterations, nullptr);
  Eigen::VectorXd out = theta;
  for (size_t i = 0; i < free.size(); ++i) out[free[i]] = std::clamp(x[i], lo[i], hi[i]);
  return out;
}

}  // namespace tt::body
