// The silhouette fit of the rest shape: a model too thin by 8 mm everywhere (the body's visual
// hull moved inward along its normals) is fitted back to exact silhouettes of the body.
#include <cstdio>

#include <gtest/gtest.h>

#include "core/geometry/closest_point.hpp"
#include "core/geometry/simplify.hpp"
#include "core/hull/visual_hull.hpp"
#include "core/refine/silhouette_fit.hpp"
#include "tests/refine/refine_scene.hpp"

using namespace tt;
using namespace tt::test;

namespace {

using FitScene = RefineScene;

FitScene make_setup(double shrink_m) {
  FitScene s = make_refine_scene();
  geometry::SimplifyOptions so;
  so.target_triangles = 20000;
  so.max_error_m = 0.002;
  geometry::Mesh m = geometry::simplify(scene_hull(s), so);
  const auto n = geometry::vertex_normals(m);
  for (size_t k = 0; k < m.vertices.size(); ++k) m.vertices[k] -= static_cast<float>(shrink_m) * n[k];
  set_rigid_model(s, m);
  return s;
}

double mean_distance_to_body(const FitScene& s, const geometry::Mesh& m) {
  const geometry::TriangleTree tree(m);
  const auto pts = body_surface_points(s.scene.body, 100);
  double sum = 0;
  for (const auto& p : pts) sum += tree.distance(p.cast<float>());
  return sum / static_cast<double>(pts.size());
}

}  // namespace

TEST(SilhouetteFit, BringsATooThinModelBackToTheSilhouettes) {
  const FitScene s = make_setup(0.008);
  const double before = mean_distance_to_body(s, s.model.rest);
  const refine::SilhouetteFitResult r = refine::fit_to_silhouettes(s.model, s.poses, s.cap, s.sils, {}, {});
  const double after = mean_distance_to_body(s, r.model.rest);
  std::printf("[fit] body->model mean %.2f -> %.2f mm, XOR %lld -> %lld px (%d rounds kept), mean move %.2f mm\n",
              1000 * before, 1000 * after, r.xor_per_round.front(), r.xor_per_round.back(), r.rounds_kept,
              1000 * r.mean_move_m);
  EXPECT_LT(after, 0.5 * before);
  EXPECT_LT(after, 0.004);
  ASSERT_GE(r.rounds_kept, 2);
  EXPECT_LT(r.xor_per_round.back(), r.xor_per_round.front() / 3);
  for (size_t i = 1; i < r.xor_per_round.size(); ++i) EXPECT_LT(r.xor_per_round[i], r.xor_per_round[i - 1]);  // kept rounds only
  // Only the positions move: topology, weights and skeleton are the model's own.
  EXPECT_EQ(r.model.rest.triangles, s.model.rest.triangles);
  EXPECT_EQ(r.model.rest.vertices.size(), s.model.rest.vertices.size());
  EXPECT_EQ(r.model.weights.bone, s.model.weights.bone);
  const auto topo = geometry::analyse_topology(r.model.rest);
  EXPECT_TRUE(topo.closed && topo.manifold);
  // No vertex moved more than the total bound.
  double worst = 0;
  for (size_t k = 0; k < s.model.rest.vertices.size(); ++k)
    worst = std::max(worst, static_cast<double>((r.model.rest.vertices[k] - s.model.rest.vertices[k]).norm()));
  EXPECT_LE(worst, refine::SilhouetteFitOptions{}.max_total_m + 1e-5);
}

TEST(SilhouetteFit, ChecksItsInputAndStops) {
  const FitScene s = make_setup(0.0);
  EXPECT_THROW(refine::fit_to_silhouettes(s.model, {}, s.cap, s.sils, {}, {}), std::invalid_argument);
  std::stop_source stop;
  stop.request_stop();
  JobContext ctx;
  ctx.stop = stop.get_token();
  EXPECT_THROW(refine::fit_to_silhouettes(s.model, s.poses, s.cap, s.sils, {}, ctx), Cancelled);
}

// The outline vertices lie up to a pixel inside the model's own outline; read alone, the observed
// signed distance there settles the model larger than the silhouettes. Corrected by the model's own
// signed distance, the fit ends closer to the silhouettes and to the body, from too thin and from
// too fat a start alike.
TEST(SilhouetteFit, OutlineCorrectionRemovesTheOutwardBias) {
  for (const double shrink : {0.004, -0.004}) {
    const FitScene s = make_setup(shrink);
    refine::SilhouetteFitOptions raw;
    raw.outline_correction = false;
    raw.rounds = 8;
    refine::SilhouetteFitOptions corrected = raw;
    corrected.outline_correction = true;
    const refine::SilhouetteFitResult a = refine::fit_to_silhouettes(s.model, s.poses, s.cap, s.sils, raw, {});
    const refine::SilhouetteFitResult b = refine::fit_to_silhouettes(s.model, s.poses, s.cap, s.sils, corrected, {});
    const double da = mean_distance_to_body(s, a.model.rest), db = mean_distance_to_body(s, b.model.rest);
    std::printf("[fit] start %+.0f mm: XOR %lld -> raw %lld / corrected %lld px, body->model mean raw %.2f / corrected %.2f mm\n",
                -1000 * shrink, a.xor_per_round.front(), a.xor_per_round.back(), b.xor_per_round.back(), 1000 * da,
                1000 * db);
    EXPECT_LT(static_cast<double>(b.xor_per_round.back()), 0.6 * static_cast<double>(a.xor_per_round.back()));
    EXPECT_LE(db, da);
  }
}
