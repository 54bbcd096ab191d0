// The whole export stage (atlas, bake from a capture folder, file by extension).
#include <cstdio>

#include <gtest/gtest.h>

#include "core/export/model_export.hpp"
#include "core/render/gl_context.hpp"
#include "core/util/error.hpp"
#include "tests/export/validator.hpp"
#include "tests/test_support.hpp"
#include "tests/texture/textured_fixture.hpp"

using namespace tt;
namespace fs = std::filesystem;

TEST(ModelExport, BakesFromTheCaptureAndWritesEachFormat) {
  const int F = 4;
  const auto model = test::fixture_model(0.04);
  const auto poses = test::fixture_poses(model.skeleton, F);
  test::TempDir dir;
  capture::Capture cap = test::fixture_capture(F);
  cap.root = dir / "capture";
  capture::write_capture_json(cap);
  {
    auto ctx = render::create_headless_context();
    for (int c = 0; c < static_cast<int>(cap.cameras.size()); ++c)
      for (int t = 0; t < F; ++t) {
        cv::Mat img, mask;
        test::render_fixture_view(model, poses[t], cap, c, t, img, mask);
        capture::write_image(cap, c, t, img);
        capture::write_mask(cap, c, t, mask);
      }
  }
  const auto read = capture::read_capture(cap.root);
  export_::ModelExportOptions opt;
  opt.texture_size = 256;
  int progress = 0;
  JobContext job;
  job.on_progress = [&](const ProgressInfo&) { ++progress; };
  const auto rep = export_::export_model(model, poses, &read, dir / "model.glb", opt, &job);
  std::printf("export_model: %d charts, %d views, %.1f%% seen, atlas %.2f s, bake %.2f s, write %.2f s\n", rep.charts, rep.views,
              100 * rep.seen_fraction, rep.atlas_seconds, rep.bake_seconds, rep.write_seconds);
  EXPECT_EQ(rep.views, 2 * F);
  EXPECT_GT(rep.seen_fraction, 0.85);
  EXPECT_EQ(rep.gltf.frames, F);
  EXPECT_GT(progress, F);
  export_::export_model(model, poses, nullptr, dir / "model.obj", opt);
  export_::export_model(model, poses, nullptr, dir / "model.ply", opt);
  EXPECT_TRUE(fs::exists(dir / "model.obj"));
  EXPECT_TRUE(fs::exists(dir / "model.ply"));
  EXPECT_THROW(export_::export_model(model, poses, nullptr, dir / "model.fbx", opt), InputError);
  nlohmann::json r;
  std::string why;
  if (!test::run_gltf_validator(dir / "model.glb", r, why)) GTEST_SKIP() << "glTF validator skipped: " << why;
  EXPECT_EQ(r["errors"].get<int>(), 0) << r.dump();
  EXPECT_EQ(r["warnings"].get<int>(), 0) << r.dump();
}
