// The silhouette fit's skinning weights (SilhouetteFitOptions::fit_weights) on a moving
// mannequin: its true rest shape and poses, but rigid weights (every vertex on its strongest
// bone only). The weights fitted to the silhouettes move towards the true blend and the model
// matches the silhouettes better than the rest shape alone can make it.
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "core/capture/capture.hpp"
#include "core/refine/silhouette_fit.hpp"
#include "core/silhouette/capture_silhouettes.hpp"
#include "core/synth/subject.hpp"
#include "core/synth/synth.hpp"
#include "core/track/tracker.hpp"
#include "core/util/file_io.hpp"
#include "tests/test_support.hpp"

using namespace tt;

namespace {

body::SkinWeights rigid(const body::SkinWeights& w) {
  body::SkinWeights r = w;
  for (size_t k = 0; k < w.size(); ++k) {
    int best = 0;
    for (int i = 1; i < body::kMaxInfluences; ++i)
      if (w.weight[k][i] > w.weight[k][best]) best = i;
    r.bone[k].fill(-1);
    r.weight[k].fill(0.f);
    r.bone[k][0] = w.bone[k][best];
    r.weight[k][0] = 1.f;
    // The other influences stay as candidates, at weight 0.
    for (int i = 0, slot = 1; i < body::kMaxInfluences; ++i)
      if (i != best && w.bone[k][i] >= 0) r.bone[k][slot++] = w.bone[k][i];
  }
  return r;
}

/// Mean over vertices of sum_b |w(b) - truth(b)|.
double weight_error(const body::SkinWeights& w, const body::SkinWeights& truth) {
  double s = 0;
  for (size_t k = 0; k < w.size(); ++k)
    for (int i = 0; i < body::kMaxInfluences; ++i)
      if (truth.bone[k][i] >= 0) s += std::abs(w.of(k, truth.bone[k][i]) - truth.weight[k][i]);
  return s / static_cast<double>(w.size());
}

}  // namespace

TEST(WeightFit, RigidWeightsMoveTowardsTheTrueBlend) {
  test::TempDir dir;
  synth::SynthOptions o;
  o.frames = 8;
  o.width = 400;
  o.height = 300;
  o.motion.kind = synth::MotionKind::kPlaid;
  o.seed = 1;
  synth::generate(o, synth::mannequin(), dir.path() / "cap", JobContext{});
  const capture::Capture cap = capture::read_capture(dir.path() / "cap");
  std::vector<int> frames(cap.frames.size());
  for (size_t t = 0; t < frames.size(); ++t) frames[t] = static_cast<int>(t);
  const silhouette::SilhouetteSet sils =
      silhouette::load_silhouettes(cap, cap.reconstruct_cameras(), frames, 0.f, {}, JobContext{});

  const body::SkinnedModel& truth = synth::mannequin().model;
  const auto poses = track::poses_from_json(truth.skeleton, read_json(dir.path() / "cap/ground_truth/joint_angles.json"), "truth");
  body::SkinnedModel model = truth;
  model.weights = rigid(truth.weights);

  refine::SilhouetteFitOptions shape;
  shape.rounds = 6;
  shape.smooth = 16;
  refine::SilhouetteFitOptions both = shape;
  both.fit_weights = true;
  const refine::SilhouetteFitResult a = refine::fit_to_silhouettes(model, poses, cap, sils, shape, {});
  const refine::SilhouetteFitResult b = refine::fit_to_silhouettes(model, poses, cap, sils, both, {});
  const double e0 = weight_error(model.weights, truth.weights), eb = weight_error(b.model.weights, truth.weights);
  std::printf("[weights] XOR %lld -> shape only %lld / with weights %lld px; weight error %.4f -> %.4f\n",
              a.xor_per_round.front(), a.xor_per_round.back(), b.xor_per_round.back(), e0, eb);
  EXPECT_EQ(a.model.weights.weight, model.weights.weight);  // off: the weights are the model's own
  EXPECT_LT(static_cast<double>(b.xor_per_round.back()), 0.9 * static_cast<double>(a.xor_per_round.back()));
  EXPECT_LT(eb, e0);
  // Still a partition of unity over the same candidate bones.
  EXPECT_EQ(b.model.weights.bone, model.weights.bone);
  for (size_t k = 0; k < b.model.weights.size(); ++k) {
    float sum = 0;
    for (float w : b.model.weights.weight[k]) {
      EXPECT_GE(w, 0.f);
      sum += w;
    }
    ASSERT_NEAR(sum, 1.f, 1e-5) << k;
  }
}
