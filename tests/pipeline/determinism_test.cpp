// The same capture and settings give the same model, vertex for vertex, whatever the number of
// threads (issue "Reliability", item 8): every parallel step writes per-index outputs and
// reduces in index order.
#include <gtest/gtest.h>

#include "core/geometry/ply_io.hpp"
#include "core/pipeline/reconstruct.hpp"
#include "core/synth/synth.hpp"
#include "core/util/parallel.hpp"
#include "tests/test_support.hpp"

namespace pl = tt::pipeline;

TEST(Determinism, TheModelIsTheSameWithOneTwoAndEightThreads) {
  tt::test::TempDir dir;
  tt::synth::SynthOptions o;
  o.frames = 6;
  o.step_deg = 60;
  o.width = 320;
  o.height = 240;
  tt::synth::generate(o, dir.path() / "capture", {});
  pl::ProjectSettings s;
  s.iterations = 1;
  s.voxel_mm = 12;
  s.fit_cycles = 1;
  s.model_triangles = 6000;
  auto run = [&](int threads) {
    const auto out = dir.path() / (std::to_string(threads) + "_threads");
    tt::with_threads(threads, [&] {
      EXPECT_EQ(tt::worker_count(), threads);
      const pl::Project p = pl::create_project(out, dir.path() / "capture", s);
      pl::ReconstructOptions ro;
      ro.settings = s;
      ro.texture = false;
      pl::reconstruct(p, ro, {});
    });
    return tt::geometry::read_ply(out / "model.ply");
  };
  const tt::geometry::Mesh one = run(1);
  ASSERT_FALSE(one.vertices.empty());
  for (int threads : {2, 8}) {
    const tt::geometry::Mesh m = run(threads);
    ASSERT_EQ(m.vertices.size(), one.vertices.size()) << threads << " threads";
    ASSERT_EQ(m.triangles.size(), one.triangles.size()) << threads << " threads";
    size_t differ = 0;
    for (size_t i = 0; i < m.vertices.size(); ++i) differ += m.vertices[i] != one.vertices[i];
    EXPECT_EQ(differ, 0u) << threads << " threads: " << differ << " of " << m.vertices.size() << " vertices differ";
    EXPECT_TRUE(m.triangles == one.triangles) << threads << " threads";
  }
}
