// Analytic tests of the visual hull engine: sphere, box, torus, pieces (Eq. 7 / Fig. 4),
// automatic working volume, distortion, manifoldness and surface-proportional cost.
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "core/geometry/mesh.hpp"
#include "core/hull/visual_hull.hpp"
#include "tests/hull/hull_scene.hpp"

using namespace tt;
using namespace tt::test;

namespace {

std::string cam_name(const char* prefix, long i) {
  std::string s(prefix);
  s.append(std::to_string(i));
  return s;
}

void expect_closed_manifold(const geometry::Mesh& m) {
  const auto t = geometry::analyse_topology(m);
  EXPECT_TRUE(t.closed);
  EXPECT_TRUE(t.manifold);
  EXPECT_TRUE(t.oriented);
  EXPECT_EQ(t.components, 1);
  EXPECT_EQ(t.degenerate_triangles, 0);
  EXPECT_GT(geometry::signed_volume(m), 0.0);  // outward
}

// A sphere seen by n cameras spread around it.
hull::Piece sphere_piece(const Vector3d& c, double r, int n, double dist = 2.0, double f = 1200, std::vector<double> k = {}) {
  hull::Piece p;
  p.name = "sphere";
  int i = 0;
  for (const Vector3d& d : sphere_directions(n)) {
    const auto cam = look_at_camera(cam_name("c", i++), c + dist * d, c, f, 640, 480, k);
    p.views.push_back(make_view(cam, cam.world_to_camera, sphere_hit(c, r)));
  }
  return p;
}

double mean_radial_error(const geometry::Mesh& m, const Vector3d& c, double r) {
  double e = 0;
  for (const auto& v : m.vertices) e += std::abs((v.cast<double>() - c).norm() - r);
  return e / static_cast<double>(m.vertices.size());
}

}  // namespace

TEST(VisualHull, SphereFromSixteenCamerasWithinQuarterVoxel) {
  const Vector3d c(0.1, -0.05, 1.0);
  const double r = 0.3, voxel = 0.01;
  hull::Piece p = sphere_piece(c, r, 16);
  hull::Options opt;
  opt.voxel_m = voxel;
  hull::Stats st;
  const geometry::Mesh m = hull::extract({p}, opt, {}, &st);
  expect_closed_manifold(m);
  EXPECT_EQ(geometry::analyse_topology(m).euler, 2);
  const double err = mean_radial_error(m, c, r);
  std::printf("[sphere] %zu vertices, mean |r - R| = %.2f mm (voxel %.0f mm), box from cameras %.2fx%.2fx%.2f m, "
              "%lld surface cells, %lld closure cells, %.3f s\n",
              m.vertices.size(), err * 1e3, voxel * 1e3, st.box.size().x(), st.box.size().y(), st.box.size().z(),
              st.surface_cells, st.closure_cells, st.seconds);
  std::printf("[sphere] seconds: box %.3f classify %.3f points %.3f mesh %.3f; %lld classified, %lld points\n", st.seconds_box,
              st.seconds_classify, st.seconds_points, st.seconds_mesh, st.cells_classified, st.points_evaluated);
  EXPECT_LT(err, voxel / 4);
  EXPECT_EQ(st.closure_cells, 0);  // the bounds held: no surface cell was missed
  // Every vertex projects inside every silhouette or within 1 px of its boundary.
  double worst = -1e9;
  for (const auto& v : p.views)
    for (const auto& x : m.vertices) {
      Eigen::Vector2d uv;
      capture::Projector(v.camera, v.camera_from_piece).project(x.cast<double>(), uv);
      worst = std::max(worst, static_cast<double>(v.silhouette->sample(uv.x(), uv.y())));
    }
  EXPECT_LT(worst, 1.0);
  // The automatic working volume holds the sphere and is not much larger.
  EXPECT_LT(st.box.lo.x(), c.x() - r);
  EXPECT_GT(st.box.hi.z(), c.z() + r);
  EXPECT_LT(st.box.size().maxCoeff(), 2 * r + 0.25);
}

TEST(VisualHull, OutlierViewsKeepWhatAFewMisregisteredViewsWouldCarve) {
  // Two of sixteen views see the sphere shrunk by 20 % (a part whose tracked pose is off in a
  // couple of frames): the plain hull is carved by them, one that lets each point disagree with
  // two views is the sphere again, and its bounds still hold (no surface cell missed).
  const Vector3d c(0.1, -0.05, 1.0);
  const double r = 0.3, voxel = 0.01;
  hull::Piece p = sphere_piece(c, r, 16);
  for (int bad : {3, 9}) {
    const hull::Piece small = sphere_piece(c, 0.8 * r, 16);
    p.views[static_cast<size_t>(bad)] = small.views[static_cast<size_t>(bad)];
  }
  hull::Options opt;
  opt.voxel_m = voxel;
  hull::Stats st0, st2, st1;
  const geometry::Mesh carved = hull::extract({p}, opt, {}, &st0);
  p.outlier_views = 2;
  const geometry::Mesh kept = hull::extract({p}, opt, {}, &st2);
  p.outlier_views = 1;  // one of the two bad views still carves
  const geometry::Mesh half = hull::extract({p}, opt, {}, &st1);
  expect_closed_manifold(kept);
  expect_closed_manifold(carved);
  const double e0 = mean_radial_error(carved, c, r), e2 = mean_radial_error(kept, c, r), e1 = mean_radial_error(half, c, r);
  std::printf("[outliers] mean |r - R|: plain %.2f mm, one outlier %.2f mm, two outliers %.2f mm\n", e0 * 1e3, e1 * 1e3, e2 * 1e3);
  EXPECT_GT(e0, 0.1 * r);     // carved well inside (the bad views' sphere is 0.2 r smaller)
  EXPECT_GT(e1, 2 * e2);
  EXPECT_LT(e2, voxel / 2);   // fourteen good views: a little looser than the sixteen-view hull
  EXPECT_EQ(st2.closure_cells, 0);
  EXPECT_EQ(st1.closure_cells, 0);
  p.outlier_views = 16;  // as many as there are views: an error
  EXPECT_THROW(hull::extract({p}, opt, {}), InputError);
}

TEST(VisualHull, BoxFromThreeAxisViewsIsTheBox) {
  const Vector3d lo(-0.1, 0.2, 0.0), hi(0.3, 0.5, 0.2), c = 0.5 * (lo + hi);
  const double voxel = 0.01, dist = 100.0, f = dist * 500 / 0.6;  // far away: orthographic-like
  hull::Piece p;
  for (int a = 0; a < 3; ++a) {
    Vector3d d = Vector3d::Zero();
    d[a] = 1;
    const auto cam = look_at_camera(cam_name("axis", a), c + dist * d, c, f);
    p.views.push_back(make_view(cam, cam.world_to_camera, box_hit(lo, hi)));
  }
  hull::Options opt;
  opt.voxel_m = voxel;
  geometry::Box3 search;
  search.lo = Eigen::Vector3f(-0.5f, -0.2f, -0.4f);
  search.hi = Eigen::Vector3f(0.6f, 0.9f, 0.6f);
  p.box = search;  // three parallel-ish cones bound the box, but give a search region anyway
  hull::Stats st;
  const geometry::Mesh m = hull::extract({p}, opt, {}, &st);
  expect_closed_manifold(m);
  const geometry::Box3 bb = geometry::bounding_box(m.vertices);
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(bb.lo[a], lo[a], voxel * 0.5) << "axis " << a;
    EXPECT_NEAR(bb.hi[a], hi[a], voxel * 0.5) << "axis " << a;
  }
  double worst = 0;
  for (const auto& v : m.vertices) worst = std::max(worst, std::abs(hull::box_sdf(lo, hi, v.cast<double>())));
  const double vol = geometry::signed_volume(m), true_vol = (hi - lo).prod();
  std::printf("[box] volume %.5f vs %.5f m^3, worst |distance to box| %.2f mm\n", vol, true_vol, worst * 1e3);
  EXPECT_LT(worst, voxel);
  EXPECT_NEAR(vol / true_vol, 1.0, 0.05);
}

TEST(VisualHull, TorusSeenFromAboveAndBelowHasItsHoleClosed) {
  // Torus around the y axis (standing like a wheel); cameras above and below in the torus's
  // plane never look through the hole, so the visual hull fills it: genus 0, not 1.
  const Vector3d c(0, 0, 0.5);
  const double R = 0.3, r = 0.08;
  hull::Piece p;
  int i = 0;
  for (double s : {1.0, -1.0})
    for (double a_deg : {-35.0, 0.0, 35.0}) {
      const double a = a_deg * M_PI / 180;
      const Vector3d d(std::sin(a), 0, s * std::cos(a));
      const auto cam = look_at_camera(cam_name("t", i++), c + 2.5 * d, c, 900);
      p.views.push_back(make_view(cam, cam.world_to_camera, torus_hit(c, R, r)));
    }
  hull::Options opt;
  opt.voxel_m = 0.01;
  const geometry::Mesh m = hull::extract({p}, opt, {});
  expect_closed_manifold(m);
  const auto t = geometry::analyse_topology(m);
  EXPECT_EQ(t.euler, 2);  // sphere-like: the hole is closed
  const hull::HullField field({p}, 0.1);
  EXPECT_LT(field.value(c), 0.f);  // the torus's centre (in its hole) is inside the hull
  EXPECT_GT(field.value(c + Vector3d(0, 0.2, 0)), 0.f);
}

TEST(VisualHull, PiecesInTheirOwnFramesUniteIntoOneManifold) {
  // Piece A: a sphere fixed to a "bone" that moves between views (camera_from_piece =
  // world_to_camera * M(t), Eq. 7); piece B: a sphere at rest, clipped to a box that cuts it.
  const Vector3d ca(0, 0, 0), cb(0.25, 0, 0);
  const double r = 0.15;
  hull::Piece a, b;
  a.name = "bone A";
  b.name = "bone B";
  const auto dirs = sphere_directions(12);
  for (size_t t = 0; t < dirs.size(); ++t) {
    Matrix4d M = Matrix4d::Identity();  // the bone's pose at time t (piece -> world)
    M.topLeftCorner<3, 3>() = Eigen::AngleAxisd(0.3 * static_cast<double>(t), Vector3d(0.2, 0.3, 1).normalized()).toRotationMatrix();
    M.topRightCorner<3, 1>() = Vector3d(0.02 * static_cast<double>(t), -0.01 * static_cast<double>(t), 0.5);
    const Vector3d world_centre = (M * ca.homogeneous()).head<3>();
    const auto cam = look_at_camera(cam_name("c", t), world_centre + 1.5 * dirs[t], world_centre, 1000);
    a.views.push_back(make_view(cam, cam.world_to_camera * M, sphere_hit(ca, r)));
    const auto cam_b = look_at_camera(cam_name("b", t), cb + 1.5 * dirs[t], cb, 1000);
    b.views.push_back(make_view(cam_b, cam_b.world_to_camera, sphere_hit(cb, r)));
  }
  // A goes to the output frame displaced by 0.1 in y; its box is its sphere's.
  a.table0_from_piece.topRightCorner<3, 1>() = Vector3d(0, 0.1, 0);
  a.box.lo = Eigen::Vector3f::Constant(-0.2f);
  a.box.hi = Eigen::Vector3f::Constant(0.2f);
  // B is clipped to z <= 0.05 (a flat cut through its sphere).
  b.box.lo = Eigen::Vector3f(0.05f, -0.2f, -0.2f);
  b.box.hi = Eigen::Vector3f(0.45f, 0.2f, 0.05f);
  hull::Options opt;
  opt.voxel_m = 0.008;
  hull::Stats st;
  const geometry::Mesh m = hull::extract({a, b}, opt, {}, &st);
  expect_closed_manifold(m);
  EXPECT_EQ(st.components, 1);
  EXPECT_EQ(st.closure_cells, 0);
  const geometry::Box3 bb = geometry::bounding_box(m.vertices);
  EXPECT_NEAR(bb.lo.x(), -r, 0.01);
  EXPECT_NEAR(bb.hi.x(), cb.x() + r, 0.01);
  EXPECT_NEAR(bb.hi.y(), 0.1 + r, 0.01);  // A's pose in the output frame (B reaches only y = r)
  EXPECT_NEAR(bb.hi.z(), r, 0.01);        // A reaches z = r; B is cut at 0.05
  // B's top is flat at z = 0.05 away from A.
  for (const auto& v : m.vertices)
    if (v.x() > 0.3f) {
      EXPECT_LT(v.z(), 0.05f + 0.004f);
    }
  std::printf("[pieces] %zu vertices, %zu triangles, %lld surface cells\n", m.vertices.size(), m.triangles.size(), st.surface_cells);
}

TEST(VisualHull, DomeWithOneFrameFindsAnOffCentreSubject) {
  const Vector3d c(1.5, -0.7, 0.4);
  hull::Piece p;
  int i = 0;
  for (const Vector3d& d : sphere_directions(20)) {
    if (d.z() < -0.2) continue;  // a dome: cameras above the floor
    const Vector3d eye = Vector3d(0, 0, 0) + 3.0 * d;  // centred on the origin, subject off-centre
    const auto cam = look_at_camera(cam_name("d", i++), eye, c, 700);
    p.views.push_back(make_view(cam, cam.world_to_camera, sphere_hit(c, 0.25)));
  }
  const geometry::Box3 box = hull::working_volume(p, {}, 0.0);
  std::printf("[dome] %zu cameras, working volume %.2f..%.2f x %.2f..%.2f x %.2f..%.2f\n", p.views.size(), box.lo.x(),
              box.hi.x(), box.lo.y(), box.hi.y(), box.lo.z(), box.hi.z());
  for (int a = 0; a < 3; ++a) {
    EXPECT_LT(box.lo[a], c[a] - 0.25);
    EXPECT_GT(box.hi[a], c[a] + 0.25);
    EXPECT_LT(box.size()[a], 0.5 + 0.35);
  }
  hull::Options opt;
  opt.voxel_m = 0.01;
  const geometry::Mesh m = hull::extract({p}, opt, {});
  expect_closed_manifold(m);
  EXPECT_LT(mean_radial_error(m, c, 0.25), 0.01);
}

TEST(VisualHull, DistortedCamerasAreHonoured) {
  // The sphere sits off the optical axes, where the distortion moves it by many pixels.
  const double r = 0.25, voxel = 0.01;
  const Vector3d c(0, 0, 0.8);
  hull::Piece p;
  int i = 0;
  for (const Vector3d& d : sphere_directions(12)) {
    const Vector3d eye = c + 1.6 * d;
    const Vector3d side = d.cross(std::abs(d.z()) > 0.9 ? Vector3d::UnitX() : Vector3d::UnitZ()).normalized();
    const auto cam = look_at_camera(cam_name("k", i++), eye, c + 0.35 * side, 600, 640, 480, {-0.3, 0.1, 0.002, -0.002, 0.0});
    p.views.push_back(make_view(cam, cam.world_to_camera, sphere_hit(c, r)));
  }
  hull::Options opt;
  opt.voxel_m = voxel;
  hull::Stats st;
  const geometry::Mesh m = hull::extract({p}, opt, {}, &st);
  expect_closed_manifold(m);
  auto worst_px = [&](const geometry::Mesh& mesh) {
    double worst = -1e9;
    for (const auto& v : p.views) {
      const capture::Projector pr(v.camera, v.camera_from_piece);
      for (const auto& x : mesh.vertices) {
        Eigen::Vector2d uv;
        pr.project(x.cast<double>(), uv);
        worst = std::max(worst, static_cast<double>(v.silhouette->sample(uv.x(), uv.y())));
      }
    }
    return worst;
  };
  const double err = mean_radial_error(m, c, r), worst = worst_px(m);
  // Ignoring the distortion gives a wrong hull: the test is not vacuous.
  hull::Piece wrong = p;
  for (auto& v : wrong.views) v.camera.distortion.clear();
  const geometry::Mesh mw = hull::extract({wrong}, opt, {});
  const double err_wrong = mean_radial_error(mw, c, r);
  std::printf("[distorted] mean |r - R| = %.2f mm (%.2f mm without the model), worst reprojection %.2f px, closure %lld\n",
              err * 1e3, err_wrong * 1e3, worst, st.closure_cells);
  EXPECT_LT(err, voxel / 2);
  EXPECT_LT(worst, 1.0);
  EXPECT_GT(err_wrong, 3 * err);
  EXPECT_EQ(st.closure_cells, 0);
}

TEST(VisualHull, CostGrowsWithSurfaceNotVolume) {
  const Vector3d c(0, 0, 0);
  hull::Piece p = sphere_piece(c, 0.3, 10, 2.0, 900);
  p.box.lo = Eigen::Vector3f::Constant(-0.4f);
  p.box.hi = Eigen::Vector3f::Constant(0.4f);
  hull::Options opt;
  long long prev = 0;
  for (double voxel : {0.02, 0.01, 0.005}) {
    opt.voxel_m = voxel;
    hull::Stats st;
    const geometry::Mesh m = hull::extract({p}, opt, {}, &st);
    expect_closed_manifold(m);
    const long long work = st.cells_classified + st.points_evaluated;
    std::printf("[cost] voxel %.0f mm: %lld cells classified, %lld points, %.3f s\n", voxel * 1e3, st.cells_classified,
                st.points_evaluated, st.seconds);
    if (prev) {
      EXPECT_LT(static_cast<double>(work) / static_cast<double>(prev), 5.0);  // ~4x (area), far from 8x
    }
    prev = work;
  }
}

TEST(VisualHull, EmptyHullIsAClearError) {
  hull::Piece p = sphere_piece(Vector3d(0, 0, 0), 0.2, 8);
  // One view sees the sphere somewhere else entirely: the cones no longer meet.
  const auto cam = look_at_camera("off", Vector3d(5, 5, 0), Vector3d(0, 0, 0), 900);
  p.views.push_back(make_view(cam, cam.world_to_camera, sphere_hit(Vector3d(0, 0, 0), 0.0)));
  hull::Options opt;
  opt.voxel_m = 0.02;
  EXPECT_THROW(hull::extract({p}, opt, {}), InputError);
  EXPECT_THROW(hull::extract({}, opt, {}), InputError);
}
