// Quadric-error-metric edge collapse (Garland & Heckbert 1997); see simplify.hpp.
#include "core/geometry/simplify.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <new>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "core/util/error.hpp"
#include "core/util/parallel.hpp"

namespace tt::geometry {

namespace {

using Vec3d = Eigen::Vector3d;

/// Symmetric 4x4 quadric stored as its upper triangle:
/// [a00 a01 a02 b0; a11 a12 b1; a22 b2; c].
struct Quadric {
  std::array<double, 10> q{};
  void add_plane(const Vec3d& n, double d, double w) {
    q[0] += w * n.x() * n.x(); q[1] += w * n.x() * n.y(); q[2] += w * n.x() * n.z(); q[3] += w * n.x() * d;
    q[4] += w * n.y() * n.y(); q[5] += w * n.y() * n.z(); q[6] += w * n.y() * d;
    q[7] += w * n.z() * n.z(); q[8] += w * n.z() * d;
    q[9] += w * d * d;
  }
  Quadric& operator+=(const Quadric& o) {
    for (int i = 0; i < 10; ++i) q[i] += o.q[i];
    return *this;
  }
  Eigen::Matrix3d A() const {
    Eigen::Matrix3d m;
    m << q[0], q[1], q[2], q[1], q[4], q[5], q[2], q[5], q[7];
    return m;
  }
  Vec3d b() const { return {q[3], q[6], q[8]}; }
  /// v^T A v + 2 b^T v + c: the sum of weighted squared plane distances.
  double eval(const Vec3d& v) const {
    const double x = v.x(), y = v.y(), z = v.z();
    return q[0] * x * x + 2 * q[1] * x * y + 2 * q[2] * x * z + 2 * q[3] * x + q[4] * y * y +
           2 * q[5] * y * z + 2 * q[6] * y + q[7] * z * z + 2 * q[8] * z + q[9];
  }
};

/// A candidate collapse: the half-edge 3 f + k runs from corner k of triangle f to corner
/// k + 1. Entries are never updated in place: a collapse renames the removed vertex in its
/// triangles, so an entry keeps pointing at the same (now moved) edge, whose cost can only
/// have grown (quadrics only add up); a popped entry is re-evaluated and pushed again when
/// its cost went up (lazy deletion), and dropped when its triangle is gone.
struct HeapEntry {
  float cost;
  int halfedge;
};

/// Min-heap with four children per node, stored so that siblings share half a 64-byte cache line
/// (the heap is the hot spot: millions of lazily deleted entries).
class QuadHeap {
 public:
  ~QuadHeap() { std::free(raw_); }
  bool empty() const { return n_ == 0; }
  void clear() { n_ = 0; }
  void reserve(size_t cap) {
    if (cap <= cap_) return;
    void* p = std::aligned_alloc(64, ((cap + 3) * sizeof(HeapEntry) + 63) / 64 * 64);
    if (!p) throw std::bad_alloc();
    HeapEntry* d = static_cast<HeapEntry*>(p) + 3;  // children 4i+1..4i+4 stay in one line
    if (n_) std::memcpy(d, data_, n_ * sizeof(HeapEntry));
    std::free(raw_);
    raw_ = p;
    data_ = d;
    cap_ = cap;
  }
  /// Appends without ordering; call heapify() afterwards.
  void append(const HeapEntry& e) {
    if (n_ == cap_) reserve(std::max<size_t>(1024, 2 * cap_));
    data_[n_++] = e;
  }
  void heapify() {
    if (n_ < 2) return;
    for (size_t i = (n_ - 2) / 4 + 1; i-- > 0;) sift_down(i);
  }
  void push(const HeapEntry& e) {
    append(e);
    size_t i = n_ - 1;
    while (i > 0) {
      const size_t parent = (i - 1) / 4;
      if (data_[parent].cost <= e.cost) break;
      data_[i] = data_[parent];
      i = parent;
    }
    data_[i] = e;
  }
  const HeapEntry& top() const { return data_[0]; }
  /// Replaces the top entry (one sift instead of a pop and a push).
  void replace_top(const HeapEntry& e) {
    data_[0] = e;
    sift_down(0);
  }
  HeapEntry pop() {
    const HeapEntry top = data_[0];
    data_[0] = data_[--n_];
    if (n_ > 1) sift_down(0);
    return top;
  }

 private:
  void sift_down(size_t i) {
    const HeapEntry e = data_[i];
    for (;;) {
      const size_t c = 4 * i + 1;
      if (c >= n_) break;
      size_t best = c;
      const size_t end = std::min(c + 4, n_);
      for (size_t k = c + 1; k < end; ++k)
        if (data_[k].cost < data_[best].cost) best = k;
      if (data_[best].cost >= e.cost) break;
      data_[i] = data_[best];
      i = best;
    }
    data_[i] = e;
  }
  void* raw_ = nullptr;
  HeapEntry* data_ = nullptr;
  size_t n_ = 0, cap_ = 0;
};

/// Vertex -> incident triangles, as slices of one pool (no allocation per vertex; a list
/// that outgrows its slice moves to the end of the pool with twice the room).
class FaceLists {
 public:
  void init(const std::vector<int>& degree) {
    head_.resize(degree.size());
    size_t off = 0;
    for (size_t v = 0; v < degree.size(); ++v) {
      head_[v] = {static_cast<std::uint32_t>(off), 0, static_cast<std::uint32_t>(degree[v] + 2)};
      off += degree[v] + 2;
    }
    pool_.assign(off, -1);
  }
  std::span<const int> operator[](int v) const { return {pool_.data() + head_[v].off, head_[v].n}; }
  size_t size(int v) const { return head_[v].n; }
  /// Room for n entries; may move the pool (spans taken before are invalid afterwards).
  void reserve(int v, size_t n) {
    Head& h = head_[v];
    if (n <= h.cap) return;
    const auto off = static_cast<std::uint32_t>(pool_.size());
    pool_.resize(pool_.size() + 2 * n);
    std::copy_n(pool_.begin() + h.off, h.n, pool_.begin() + off);
    h.off = off;
    h.cap = static_cast<std::uint32_t>(2 * n);
  }
  void push_back(int v, int f) {
    reserve(v, head_[v].n + 1);
    pool_[head_[v].off + head_[v].n++] = f;
  }
  void clear(int v) { head_[v].n = 0; }
  template <class Pred>
  void erase_if(int v, Pred pred) {
    Head& h = head_[v];
    int* b = pool_.data() + h.off;
    h.n = static_cast<std::uint32_t>(std::remove_if(b, b + h.n, pred) - b);
  }

 private:
  struct Head {
    std::uint32_t off, n, cap;
  };
  std::vector<Head> head_;
  std::vector<int> pool_;
};

/// 4 sqrt(3) area / sum of squared edge lengths (1 for equilateral, 0 for degenerate),
/// given the unnormalised normal n = (q - p) x (r - p).
double quality(const Vec3d& p, const Vec3d& q, const Vec3d& r, const Vec3d& n) {
  const double s = (q - p).squaredNorm() + (r - q).squaredNorm() + (p - r).squaredNorm();
  return s > 0 ? 2.0 * std::sqrt(3.0) * n.norm() / s : 0.0;
}

struct Quadrics;  // per-vertex quadrics carried from one simplification to the next

class Simplifier {
 public:
  /// lock: vertices that must stay where they are (may be null). carried: quadrics (and areas)
  /// of the input vertices from an earlier simplification, replacing those of the input
  /// triangles (may be null).
  Simplifier(const Mesh& in, const SimplifyOptions& opts, const std::vector<std::uint8_t>* lock = nullptr,
             const Quadrics* carried = nullptr);

  void run(SimplifyStats* stats);
  /// The compact output mesh; origin (optional): the input vertex each output vertex is;
  /// carried (optional): the output vertices' quadrics.
  Mesh output(const Mesh& in, std::vector<int>* origin = nullptr, Quadrics* carried = nullptr) const;

 private:
  void load(const Mesh& in);
  void lock_irregular_vertices();
  void optimal_position(int a, int b, Vec3d& pos, double& cost) const;
  void push_halfedge(int h);
  void push_edge(int a, int b);  // the half-edge a -> b, when a and b are neighbours
  bool topology_ok(int a, int b);
  bool geometry_ok(int a, int b, const Vec3d& p);
  void collapse(int a, int b, const Vec3d& p);

  SimplifyOptions opts_;
  SimplifyStats st_;
  Vec3d offset_ = Vec3d::Zero();  // positions are centred for conditioning
  struct VertexData {
    Quadric q;   // sum of the area-weighted plane quadrics of the input triangles behind it
    Vec3d p;     // position (centred)
    double w;    // area behind the quadric
  };
  std::vector<VertexData> vd_;  // together: a collapse test reads all three
  std::vector<Eigen::Vector3f> color_;  // empty when the input has none
  std::vector<std::uint8_t> alive_, locked_;
  std::vector<Tri> tri_;
  std::vector<std::uint8_t> tri_alive_;
  FaceLists vf_;  // vertex -> incident live triangles
  std::vector<std::uint32_t> mark_;   // stamps for neighbourhood sets
  std::uint32_t stamp_ = 0;
  QuadHeap heap_;
  std::vector<std::uint8_t> retry_;  // a collapse next to this vertex was rejected
  struct Moved {
    Vec3d n_old, n_new;
    double q_old;
  };
  std::vector<Moved> moved_;  // scratch: triangles moved by a candidate collapse
  int live_tris_ = 0;
};

struct Quadrics {
  std::vector<Quadric> q;  // in absolute coordinates
  std::vector<double> w;
};

/// The quadric of planes through points p, re-expressed for points p' = p - t.
Quadric shifted(const Quadric& in, const Vec3d& t) {
  // Q(p) = p^T A p + 2 b^T p + c, p = p' + t: A' = A, b' = b + A t, c' = Q(t).
  Quadric o = in;
  const Vec3d b = in.A() * t + in.b();
  o.q[3] = b.x();
  o.q[6] = b.y();
  o.q[8] = b.z();
  o.q[9] = in.eval(t);
  return o;
}

Simplifier::Simplifier(const Mesh& in, const SimplifyOptions& opts, const std::vector<std::uint8_t>* lock,
                       const Quadrics* carried)
    : opts_(opts) {
  load(in);
  if (lock)
    for (size_t i = 0; i < lock->size() && i < locked_.size(); ++i) locked_[i] |= (*lock)[i];
  if (carried)
    for (size_t i = 0; i < vd_.size() && i < carried->q.size(); ++i) {
      vd_[i].q = shifted(carried->q[i], offset_);  // absolute -> centred coordinates
      vd_[i].w = carried->w[i];
    }
}

/// Throws tt::InputError for a negative target, a colour count that differs from the vertex
/// count or a triangle index out of range (checked once per simplify() call; the internal
/// passes work on meshes built from a checked one).
void validate(const Mesh& in, const SimplifyOptions& opts) {
  const size_t nv = in.vertices.size();
  if (opts.target_triangles < 0)
    input_error("simplify: target_triangles must be >= 0 (got " + std::to_string(opts.target_triangles) + ")");
  if (!in.colors.empty() && in.colors.size() != nv)
    input_error("simplify: mesh has " + std::to_string(in.colors.size()) + " colours for " + std::to_string(nv) + " vertices");
  for (size_t f = 0; f < in.triangles.size(); ++f)
    for (int k = 0; k < 3; ++k)
      if (in.triangles[f][k] < 0 || static_cast<size_t>(in.triangles[f][k]) >= nv)
        input_error("simplify: triangle " + std::to_string(f) + " has vertex index " + std::to_string(in.triangles[f][k]) +
                    " out of range (" + std::to_string(nv) + " vertices)");
}

/// Adds the collapse counts and the largest error of one pass to a running total.
void add_counts(SimplifyStats& total, const SimplifyStats& pass) {
  total.collapses += pass.collapses;
  total.rejected_topology += pass.rejected_topology;
  total.rejected_geometry += pass.rejected_geometry;
  total.rejected_error += pass.rejected_error;
  total.max_error_m = std::max(total.max_error_m, pass.max_error_m);
}

void Simplifier::load(const Mesh& in) {
  const int nv = static_cast<int>(in.vertices.size());
  Box3 box = bounding_box(in.vertices);
  if (box.valid()) offset_ = box.center().cast<double>();
  vd_.resize(nv);
  for (int i = 0; i < nv; ++i) vd_[i] = {Quadric{}, in.vertices[i].cast<double>() - offset_, 0.0};
  alive_.assign(nv, 1);
  locked_.assign(nv, 0);
  mark_.assign(nv, 0);
  retry_.assign(nv, 0);
  if (!in.colors.empty()) {
    color_.resize(nv);
    for (int i = 0; i < nv; ++i)
      color_[i] = Eigen::Vector3f(in.colors[i][0], in.colors[i][1], in.colors[i][2]);
  }
  tri_.reserve(in.triangles.size());
  for (size_t f = 0; f < in.triangles.size(); ++f) {
    const Tri& t = in.triangles[f];
    if (t[0] == t[1] || t[1] == t[2] || t[2] == t[0]) {  // no area, no edge structure: dropped
      for (int k = 0; k < 3; ++k) locked_[t[k]] = 1;
      continue;
    }
    tri_.push_back(t);
  }
  tri_alive_.assign(tri_.size(), 1);
  live_tris_ = static_cast<int>(tri_.size());
  std::vector<int> degree(nv, 0);
  for (const Tri& t : tri_)
    for (int k = 0; k < 3; ++k) ++degree[t[k]];
  vf_.init(degree);
  for (int f = 0; f < static_cast<int>(tri_.size()); ++f) {
    const Tri& t = tri_[f];
    for (int k = 0; k < 3; ++k) vf_.push_back(t[k], f);
    // Area-weighted plane quadric of the triangle.
    const Vec3d n = (vd_[t[1]].p - vd_[t[0]].p).cross(vd_[t[2]].p - vd_[t[0]].p);
    const double len = n.norm();
    if (len <= 0) continue;
    const Vec3d u = n / len;
    const double d = -u.dot(vd_[t[0]].p);
    const double w = 0.5 * len;
    for (int k = 0; k < 3; ++k) {
      vd_[t[k]].q.add_plane(u, d, w);
      vd_[t[k]].w += w;
    }
  }
  for (int i = 0; i < nv; ++i)
    if (vf_.size(i) == 0) alive_[i] = 0;  // unreferenced: dropped from the output
  lock_irregular_vertices();
}

/// Locks every vertex on an edge that is not used exactly once in each direction (boundary,
/// non-manifold or inconsistently oriented) and every vertex whose triangles do not form a
/// single fan (pinched vertex).
void Simplifier::lock_irregular_vertices() {
  const int nv = static_cast<int>(vd_.size());
  std::vector<int> nb, fwd, bwd;
  for (int a = 0; a < nv; ++a) {
    if (!alive_[a]) continue;
    nb.clear(); fwd.clear(); bwd.clear();
    auto slot = [&](int v) {
      for (size_t i = 0; i < nb.size(); ++i)
        if (nb[i] == v) return static_cast<int>(i);
      nb.push_back(v); fwd.push_back(0); bwd.push_back(0);
      return static_cast<int>(nb.size() - 1);
    };
    for (int f : vf_[a]) {
      const Tri& t = tri_[f];
      const int k = t[0] == a ? 0 : t[1] == a ? 1 : 2;
      ++fwd[slot(t[(k + 1) % 3])];
      ++bwd[slot(t[(k + 2) % 3])];
    }
    bool ok = nb.size() == vf_.size(a);  // a closed fan has as many neighbours as triangles
    for (size_t i = 0; i < nb.size(); ++i) {
      if (fwd[i] != 1 || bwd[i] != 1) {
        ok = false;
        locked_[nb[i]] = 1;
      }
    }
    if (ok) {  // walk the fan once around: it must visit every triangle
      int f = vf_[a][0];
      size_t steps = 0;
      do {
        const Tri& t = tri_[f];
        const int k = t[0] == a ? 0 : t[1] == a ? 1 : 2;
        const int next_v = t[(k + 2) % 3];  // the triangle after this one shares edge (a, next_v)
        int g = -1;
        for (int h : vf_[a]) {
          const Tri& s = tri_[h];
          const int j = s[0] == a ? 0 : s[1] == a ? 1 : 2;
          if (s[(j + 1) % 3] == next_v) { g = h; break; }
        }
        f = g;
        ++steps;
      } while (f >= 0 && f != vf_[a][0] && steps <= vf_.size(a));
      ok = f == vf_[a][0] && steps == vf_.size(a);
    }
    if (!ok) locked_[a] = 1;
  }
}

void Simplifier::optimal_position(int a, int b, Vec3d& pos, double& cost) const {
  Quadric q = vd_[a].q;
  q += vd_[b].q;
  const Eigen::Matrix3d A = q.A();
  const Vec3d bv = q.b();
  const Vec3d& pa = vd_[a].p;
  const Vec3d& pb = vd_[b].p;
  const Vec3d d = pb - pa;
  const double tr = A.trace() / 3.0;
  bool solved = false;
  if (tr > 0) {
    const double det = A.determinant();
    if (std::abs(det) > 1e-7 * tr * tr * tr) {
      const Vec3d x = A.inverse() * (-bv);
      if ((x - 0.5 * (pa + pb)).squaredNorm() <= d.squaredNorm()) {  // stay near the edge
        pos = x;
        solved = true;
      }
    }
  }
  if (!solved) {  // best point of the segment a + t (b - a)
    const double dad = d.dot(A * d);
    double t = 0.5;
    if (dad > 1e-30) t = std::clamp(-(d.dot(A * pa) + bv.dot(d)) / dad, 0.0, 1.0);
    pos = pa + t * d;
  }
  cost = std::max(0.0, q.eval(pos));
}

void Simplifier::push_halfedge(int h) {
  const Tri& t = tri_[h / 3];
  const int a = t[h % 3], b = t[(h % 3 + 1) % 3];
  if (locked_[a] || locked_[b]) return;
  Vec3d p;
  double cost;
  optimal_position(a, b, p, cost);
  heap_.push({static_cast<float>(cost), h});
}

void Simplifier::push_edge(int a, int b) {
  for (int f : vf_[a]) {
    const Tri& t = tri_[f];
    const int k = t[0] == a ? 0 : t[1] == a ? 1 : 2;
    if (t[(k + 1) % 3] == b) {
      push_halfedge(3 * f + k);
      return;
    }
  }
}

/// Link condition for a closed 2-manifold (Dey, Edelsbrunner et al. 1999): the one-rings of
/// a and b share exactly the two vertices c, d opposite the edge, and (a, b, c, d) do not
/// bound a tetrahedron (triangles acd and bcd both present).
bool Simplifier::topology_ok(int a, int b) {
  stamp_ += 2;
  const std::uint32_t s = stamp_;
  int opp[2] = {-1, -1};
  int n_edge_faces = 0;
  for (int f : vf_[a]) {
    const Tri& t = tri_[f];
    bool has_b = false;
    for (int k = 0; k < 3; ++k) {
      if (t[k] == b) has_b = true;
      if (t[k] != a) mark_[t[k]] = s;
    }
    if (has_b) {
      if (n_edge_faces < 2)
        for (int k = 0; k < 3; ++k)
          if (t[k] != a && t[k] != b) opp[n_edge_faces] = t[k];
      ++n_edge_faces;
    }
  }
  if (n_edge_faces != 2 || opp[0] == opp[1]) return false;
  int common = 0;
  for (int f : vf_[b]) {
    const Tri& t = tri_[f];
    for (int k = 0; k < 3; ++k) {
      const int x = t[k];
      if (x != b && mark_[x] == s) {
        mark_[x] = s + 1;
        ++common;
      }
    }
  }
  if (common != 2) return false;
  auto has_triangle = [&](int v, int c, int d) {
    for (int f : vf_[v]) {
      const Tri& t = tri_[f];
      const bool hc = t[0] == c || t[1] == c || t[2] == c;
      const bool hd = t[0] == d || t[1] == d || t[2] == d;
      if (hc && hd) return true;
    }
    return false;
  };
  return !(has_triangle(a, opp[0], opp[1]) && has_triangle(b, opp[0], opp[1]));
}

/// No triangle may turn by more than acos(min_normal_dot), and the worst triangle around the
/// edge may not become a sliver (below min_quality and under half the worst quality before;
/// the two triangles removed count as before, so collapsing a sliver's short edge is fine).
bool Simplifier::geometry_ok(int a, int b, const Vec3d& p) {
  Vec3d nsum = Vec3d::Zero();
  double worst_old = 1, worst_new = 1;
  moved_.clear();
  for (int v : {a, b}) {
    for (int f : vf_[v]) {
      const Tri& t = tri_[f];
      const bool ha = t[0] == a || t[1] == a || t[2] == a;
      const bool hb = t[0] == b || t[1] == b || t[2] == b;
      if (v == b && ha) continue;  // already seen around a
      Vec3d q[3], r[3];
      for (int k = 0; k < 3; ++k) {
        q[k] = vd_[t[k]].p;
        r[k] = (t[k] == a || t[k] == b) ? p : q[k];
      }
      const Vec3d n_old = (q[1] - q[0]).cross(q[2] - q[0]);
      const double q_old = quality(q[0], q[1], q[2], n_old);
      nsum += n_old;
      worst_old = std::min(worst_old, q_old);
      if (ha && hb) continue;  // removed by the collapse
      const Vec3d n_new = (r[1] - r[0]).cross(r[2] - r[0]);
      worst_new = std::min(worst_new, quality(r[0], r[1], r[2], n_new));
      moved_.push_back({n_old, n_new, q_old});
    }
  }
  if (worst_new < opts_.min_quality && worst_new < 0.5 * worst_old) return false;
  for (const Moved& m : moved_) {
    const Vec3d& ref = m.q_old > 1e-3 ? m.n_old : nsum;  // a sliver's own normal is unreliable
    if (ref.dot(m.n_new) < opts_.min_normal_dot * ref.norm() * m.n_new.norm()) return false;
  }
  return true;
}

void Simplifier::collapse(int a, int b, const Vec3d& p) {
  const double wa = std::max(vd_[a].w, 1e-30), wb = std::max(vd_[b].w, 1e-30);
  if (!color_.empty()) color_[a] = static_cast<float>(wa / (wa + wb)) * color_[a] +
                                   static_cast<float>(wb / (wa + wb)) * color_[b];
  vd_[a].p = p;
  vd_[a].q += vd_[b].q;
  vd_[a].w += vd_[b].w;
  alive_[b] = 0;
  int opp[2], n_opp = 0;
  vf_.reserve(a, vf_.size(a) + vf_.size(b));  // no move while b's list is read below
  for (int f : vf_[b]) {
    Tri& t = tri_[f];
    if (t[0] == a || t[1] == a || t[2] == a) {
      tri_alive_[f] = 0;
      --live_tris_;
      for (int k = 0; k < 3; ++k)
        if (t[k] != a && t[k] != b && n_opp < 2) opp[n_opp++] = t[k];
    } else {
      for (int k = 0; k < 3; ++k)
        if (t[k] == b) t[k] = a;
      vf_.push_back(a, f);
    }
  }
  vf_.clear(b);
  auto drop_dead = [&](int v) {
    vf_.erase_if(v, [&](int f) { return !tri_alive_[f]; });
  };
  drop_dead(a);
  for (int i = 0; i < n_opp; ++i) drop_dead(opp[i]);
  // The edges a-c and b-c (a-d, b-d) have merged; the half-edge an entry stood for may have
  // died with a removed triangle, so queue the merged edges afresh. The other edges around a
  // keep their entries (now lower bounds of their cost, see HeapEntry).
  for (int i = 0; i < n_opp; ++i)
    if (!locked_[opp[i]]) push_edge(a, opp[i]);
  // Neighbours that had a collapse rejected get a new chance: their neighbourhood has changed.
  auto retry = [&](int x) {
    retry_[x] = 0;
    for (int f : vf_[x]) {
      const Tri& t = tri_[f];
      push_halfedge(3 * f + (t[0] == x ? 0 : t[1] == x ? 1 : 2));
    }
  };
  if (retry_[a]) retry(a);
  stamp_ += 2;
  for (int f : vf_[a]) {
    const Tri& t = tri_[f];
    for (int k = 0; k < 3; ++k) {
      const int x = t[k];
      if (x == a || mark_[x] == stamp_) continue;
      mark_[x] = stamp_;
      if (retry_[x] && !locked_[x]) retry(x);
    }
  }
}

void Simplifier::run(SimplifyStats* stats) {
  st_.input_triangles = static_cast<int>(tri_.size());
  st_.input_vertices = static_cast<int>(vd_.size());
  const double max_err2 = opts_.max_error_m * opts_.max_error_m;
  for (int pass = 0; pass < 8 && live_tris_ > opts_.target_triangles; ++pass) {
    ++st_.passes;
    heap_.clear();
    heap_.reserve(3 * tri_.size() / 2 + 1024);
    for (int f = 0; f < static_cast<int>(tri_.size()); ++f) {
      if (!tri_alive_[f]) continue;
      const Tri& t = tri_[f];
      for (int k = 0; k < 3; ++k) {
        const int u = t[k], v = t[(k + 1) % 3];  // each interior edge once (oriented mesh)
        if (u < v && !locked_[u] && !locked_[v]) {
          Vec3d p;
          double cost;
          optimal_position(u, v, p, cost);
          heap_.append({static_cast<float>(cost), 3 * f + k});
        }
      }
    }
    heap_.heapify();
    long long made = 0;
    while (!heap_.empty() && live_tris_ > opts_.target_triangles) {
      const HeapEntry e = heap_.top();
      const int f = e.halfedge / 3;
      if (!tri_alive_[f]) {
        heap_.pop();
        continue;
      }
      const int a = tri_[f][e.halfedge % 3], b = tri_[f][(e.halfedge % 3 + 1) % 3];
      if (locked_[a] || locked_[b]) {  // cannot happen (renaming keeps endpoints free); cheap guard
        heap_.pop();
        continue;
      }
      Vec3d p;
      double cost;
      optimal_position(a, b, p, cost);
      if (static_cast<float>(cost) > e.cost * 1.001f) {  // grew since queued: re-queue
        heap_.replace_top({static_cast<float>(cost), e.halfedge});
        continue;
      }
      heap_.pop();
      const double err2 = cost / std::max(vd_[a].w + vd_[b].w, 1e-30);
      if (err2 > max_err2) { ++st_.rejected_error; continue; }
      if (!topology_ok(a, b)) {
        ++st_.rejected_topology;
        retry_[a] = retry_[b] = 1;
        continue;
      }
      if (!geometry_ok(a, b, p)) {
        ++st_.rejected_geometry;
        retry_[a] = retry_[b] = 1;
        continue;
      }
      collapse(a, b, p);
      ++made;
      st_.max_error_m = std::max(st_.max_error_m, std::sqrt(err2));
    }
    st_.collapses += made;
    if (made == 0) break;
  }
  heap_.clear();
  st_.output_triangles = live_tris_;
  if (stats) *stats = st_;
}

Mesh Simplifier::output(const Mesh& in, std::vector<int>* origin, Quadrics* carried) const {
  Mesh out;
  if (origin) origin->clear();
  if (carried) *carried = {};
  std::vector<int> remap(vd_.size(), -1);
  out.triangles.reserve(live_tris_);
  for (size_t f = 0; f < tri_.size(); ++f) {
    if (!tri_alive_[f]) continue;
    Tri t = tri_[f];
    for (int k = 0; k < 3; ++k) {
      int& r = remap[t[k]];
      if (r < 0) {
        r = static_cast<int>(out.vertices.size());
        out.vertices.push_back((vd_[t[k]].p + offset_).cast<float>());
        if (origin) origin->push_back(t[k]);
        if (carried) {
          carried->q.push_back(shifted(vd_[t[k]].q, -offset_));  // centred -> absolute coordinates
          carried->w.push_back(vd_[t[k]].w);
        }
        if (!color_.empty()) {
          const Eigen::Vector3f c = color_[t[k]].array().round().min(255.f).max(0.f);
          out.colors.push_back({static_cast<std::uint8_t>(c.x()), static_cast<std::uint8_t>(c.y()),
                                static_cast<std::uint8_t>(c.z())});
        }
      }
      t[k] = r;
    }
    out.triangles.push_back(t);
  }
  if (!in.normals.empty()) out.normals = vertex_normals(out);
  return out;
}

}  // namespace

Mesh simplify(const Mesh& in, const SimplifyOptions& opts, SimplifyStats* stats) {
  // Large inputs are first simplified in slabs, in parallel: the triangles are split into
  // kSlabs groups along the longest axis of the mesh; vertices used by more than one group are
  // locked, so every group's collapses stay inside it and the groups fit together again. Each
  // group goes down to kSlabShare x its share of the target; the quadrics of the surviving
  // vertices are carried into one last pass over the whole mesh, which reaches the target with
  // the seams free to move. The split does not depend on the number of threads.
  constexpr int kSlabs = 8;
  constexpr double kSlabShare = 2.0;
  validate(in, opts);
  const size_t nt = in.triangles.size(), nv = in.vertices.size();
  if (nt < 200000 || nt < 4 * static_cast<size_t>(opts.target_triangles)) {
    Simplifier s(in, opts);
    SimplifyStats st;
    s.run(&st);
    Mesh out = s.output(in);
    st.output_vertices = static_cast<int>(out.vertices.size());
    if (stats) *stats = st;
    return out;
  }
  const Box3 box = bounding_box(in.vertices);
  int axis = 0;
  box.size().maxCoeff(&axis);
  std::vector<std::pair<float, int>> order(nt);
  for (size_t f = 0; f < nt; ++f) {
    const Tri& t = in.triangles[f];
    order[f] = {in.vertices[t[0]][axis] + in.vertices[t[1]][axis] + in.vertices[t[2]][axis], static_cast<int>(f)};
  }
  std::sort(order.begin(), order.end());
  std::vector<std::uint8_t> slab_of(nt);
  for (size_t i = 0; i < nt; ++i) slab_of[order[i].second] = static_cast<std::uint8_t>(i * kSlabs / nt);
  std::vector<int> first_slab(nv, -1);
  std::vector<std::uint8_t> shared(nv, 0);
  for (size_t f = 0; f < nt; ++f)
    for (int k = 0; k < 3; ++k) {
      int& s = first_slab[in.triangles[f][k]];
      if (s < 0) s = slab_of[f];
      else if (s != slab_of[f]) shared[in.triangles[f][k]] = 1;
    }
  struct Part {
    Mesh mesh;
    std::vector<int> global;  // output vertex -> input vertex
    Quadrics quadrics;
    SimplifyStats stats;
  };
  std::vector<Part> parts(kSlabs);
  tt::parallel_for(0, kSlabs, [&](size_t p) {
    Mesh sub;
    std::vector<int> local(nv, -1), global;
    std::vector<std::uint8_t> lock;
    for (size_t f = 0; f < nt; ++f) {
      if (slab_of[f] != p) continue;
      Tri t = in.triangles[f];
      for (int k = 0; k < 3; ++k) {
        int& l = local[t[k]];
        if (l < 0) {
          l = static_cast<int>(sub.vertices.size());
          sub.vertices.push_back(in.vertices[t[k]]);
          if (!in.colors.empty()) sub.colors.push_back(in.colors[t[k]]);
          global.push_back(t[k]);
          lock.push_back(shared[t[k]]);
        }
        t[k] = l;
      }
      sub.triangles.push_back(t);
    }
    SimplifyOptions o = opts;
    o.target_triangles = static_cast<int>(std::ceil(kSlabShare * opts.target_triangles * static_cast<double>(sub.triangles.size()) / nt));
    Simplifier s(sub, o, &lock);
    s.run(&parts[p].stats);
    std::vector<int> origin;
    parts[p].mesh = s.output(sub, &origin, &parts[p].quadrics);
    parts[p].global.resize(origin.size());
    for (size_t i = 0; i < origin.size(); ++i) parts[p].global[i] = global[static_cast<size_t>(origin[i])];
  });
  // Merge: a shared vertex never moved, so every group that has it agrees on it.
  Mesh merged;
  Quadrics carried;
  std::vector<int> index(nv, -1);
  SimplifyStats st;
  st.input_triangles = static_cast<int>(nt);
  st.input_vertices = static_cast<int>(nv);
  for (Part& part : parts) {
    add_counts(st, part.stats);
    std::vector<int> to_merged(part.mesh.vertices.size());
    for (size_t i = 0; i < part.mesh.vertices.size(); ++i) {
      int& m = index[static_cast<size_t>(part.global[i])];
      if (m < 0) {
        m = static_cast<int>(merged.vertices.size());
        merged.vertices.push_back(part.mesh.vertices[i]);
        if (!part.mesh.colors.empty()) merged.colors.push_back(part.mesh.colors[i]);
        carried.q.push_back(part.quadrics.q[i]);
        carried.w.push_back(part.quadrics.w[i]);
      } else {  // a seam vertex seen again: its quadric gathers the planes of both sides
        carried.q[static_cast<size_t>(m)] += part.quadrics.q[i];
        carried.w[static_cast<size_t>(m)] += part.quadrics.w[i];
      }
      to_merged[i] = m;
    }
    for (Tri t : part.mesh.triangles) {
      for (int k = 0; k < 3; ++k) t[k] = to_merged[static_cast<size_t>(t[k])];
      merged.triangles.push_back(t);
    }
    part = Part{};
  }
  Simplifier s(merged, opts, nullptr, &carried);
  SimplifyStats last;
  s.run(&last);
  Mesh out = s.output(in);
  add_counts(st, last);
  st.passes = 1 + last.passes;
  st.output_triangles = last.output_triangles;
  st.output_vertices = static_cast<int>(out.vertices.size());
  if (stats) *stats = st;
  return out;
}

}  // namespace tt::geometry
