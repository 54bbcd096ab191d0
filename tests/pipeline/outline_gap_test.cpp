// The masks' noise measured from their own consistency (ProjectSettings::noise_tolerance): clean
// masks of a still subject put the legs' outlines on the plain SFS hull's, the generator's
// realistic mask noise moves them off by about its amplitude.
#include <cstdio>

#include <gtest/gtest.h>

#include "core/capture/capture.hpp"
#include "core/hull/visual_hull.hpp"
#include "core/pipeline/outline_gap.hpp"
#include "core/pipeline/reconstruct.hpp"
#include "core/util/file_io.hpp"
#include "core/silhouette/capture_silhouettes.hpp"
#include "core/synth/synth.hpp"
#include "tests/test_support.hpp"

namespace pl = tt::pipeline;
using namespace tt;
namespace fs = std::filesystem;

namespace {

pl::OutlineGap gap_of(const fs::path& root) {
  const capture::Capture cap = capture::read_capture(root);
  std::vector<int> frames;
  for (size_t t = 0; t < cap.frames.size(); ++t) frames.push_back(static_cast<int>(t));
  const auto sils = silhouette::load_silhouettes(cap, cap.reconstruct_cameras(), frames, 0.f, {}, {});
  hull::Options opt;
  opt.voxel_m = 0.005;
  const geometry::Mesh sfs = hull::extract({hull::capture_piece(cap, sils)}, opt, {});
  return pl::outline_gap(cap, sils, sfs);
}

/// A small still capture of the mannequin; with `noisy`, the masks' noise alone (no calibration
/// or table-angle error).
synth::SynthOptions small_capture(bool noisy) {
  synth::SynthOptions o;
  o.frames = 12;
  o.step_deg = 30;
  o.width = 480;
  o.height = 360;
  if (noisy) o.noise = synth::NoiseKind::kRealistic;
  o.calib_noise = 0.0;
  o.table_noise_deg = 0.0;
  return o;
}

}  // namespace

TEST(OutlineGap, CleanMasksMeasureNoNoiseAndNoisyMasksTheirNoise) {
  test::TempDir dir;
  synth::generate(small_capture(false), dir / "clean", {});
  synth::generate(small_capture(true), dir / "noisy", {});
  const pl::OutlineGap clean = gap_of(dir / "clean"), noisy = gap_of(dir / "noisy");
  std::printf("legs' mean outline gap: clean %.3f px (%lld outline pixels), noisy %.3f px\n", clean.legs_mean,
              clean.legs_samples, noisy.legs_mean);
  ASSERT_GT(clean.legs_samples, 1000);
  EXPECT_LT(clean.legs_mean, pl::kCleanGapPx);
  EXPECT_EQ(pl::mask_noise_px(clean.to_json()), 0.0);
  EXPECT_GT(noisy.legs_mean, pl::kCleanGapPx + 0.5);
  EXPECT_NEAR(pl::mask_noise_px(noisy.to_json()), noisy.legs_mean - pl::kCleanGapPx, 1e-12);
  EXPECT_EQ(pl::mask_noise_px(nlohmann::json::object()), 0.0);  // a project from before the measure
}

// The pipeline carves with the measured noise: the refinement's silhouettes are grown by it (a
// still subject has no growth schedule), and --no-noise-tolerance carves them exactly.
TEST(OutlineGap, TheRefinementCarvesWithTheMeasuredNoise) {
  test::TempDir dir;
  synth::generate(small_capture(true), dir / "capture", {});
  pl::ProjectSettings s;
  s.iterations = 1;
  s.fit_cycles = 0;
  s.model_triangles = 6000;
  const auto grown_by = [&](bool tolerate) {
    s.noise_tolerance = tolerate;
    const fs::path out = dir / (tolerate ? "tolerant" : "exact");
    const pl::Project p = pl::create_project(out, dir / "capture", s);
    pl::ReconstructOptions ro;
    ro.settings = s;
    ro.texture = false;
    ro.until = "refine_1";
    pl::reconstruct(p, ro, {});
    const double noise = pl::mask_noise_px(read_json(out / "initial_hull.json").at("outline_gap"));
    return std::make_pair(noise, read_json(p.iteration_dir(1) / "refine.json").at("refine_grow_px").get<double>());
  };
  const auto [noise, grown] = grown_by(true);
  std::printf("measured noise %.3f px, refinement grown by %.3f px\n", noise, grown);
  EXPECT_GT(noise, 0.3);
  EXPECT_DOUBLE_EQ(grown, std::min(noise, pl::kMaxNoiseTolerancePx));
  EXPECT_EQ(grown_by(false).second, 0.0);
}
