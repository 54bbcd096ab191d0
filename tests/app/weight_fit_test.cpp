// The silhouette fit's skinning weights and joints (SilhouetteFitOptions::fit_weights,
// fit_joints) on a moving mannequin with its true rest shape and poses: from rigid weights
// (every vertex on its strongest bone only) the fitted weights move towards the true blend, and
// joints moved off their places move back; either way the model matches the silhouettes better
// than the rest shape alone can make it.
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

class RigFit : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test::TempDir();
    synth::SynthOptions o;
    o.frames = 8;
    o.width = 400;
    o.height = 300;
    o.motion.kind = synth::MotionKind::kPlaid;
    o.seed = 1;
    synth::generate(o, synth::mannequin(), dir_->path() / "cap", JobContext{});
    cap_ = new capture::Capture(capture::read_capture(dir_->path() / "cap"));
    std::vector<int> frames(cap_->frames.size());
    for (size_t t = 0; t < frames.size(); ++t) frames[t] = static_cast<int>(t);
    sils_ = new silhouette::SilhouetteSet(
        silhouette::load_silhouettes(*cap_, cap_->reconstruct_cameras(), frames, 0.f, {}, JobContext{}));
  }
  static void TearDownTestSuite() {
    delete sils_;
    delete cap_;
    delete dir_;
  }
  static std::vector<Eigen::VectorXd> truth_poses() {
    return track::poses_from_json(synth::mannequin().model.skeleton,
                                  read_json(dir_->path() / "cap/ground_truth/joint_angles.json"), "truth");
  }
  static test::TempDir* dir_;
  static capture::Capture* cap_;
  static silhouette::SilhouetteSet* sils_;
};
test::TempDir* RigFit::dir_ = nullptr;
capture::Capture* RigFit::cap_ = nullptr;
silhouette::SilhouetteSet* RigFit::sils_ = nullptr;

TEST_F(RigFit, RigidWeightsMoveTowardsTheTrueBlend) {
  const capture::Capture& cap = *cap_;
  const silhouette::SilhouetteSet& sils = *sils_;
  const body::SkinnedModel& truth = synth::mannequin().model;
  const auto poses = truth_poses();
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
  EXPECT_EQ(a.mean_weight_change, 0.0);
  EXPECT_GT(b.mean_weight_change, 0.0);
  EXPECT_EQ(b.max_joint_move_m, 0.0);  // joints off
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

TEST_F(RigFit, JointsMovedOffTheirPlacesMoveBack) {
  const body::SkinnedModel& truth = synth::mannequin().model;
  const auto poses = truth_poses();
  body::SkinnedModel model = truth;
  // The shoulders 2 cm and an elbow 1.5 cm off (as a skeleton fitted to a hull may put them).
  const std::vector<std::pair<std::string, Eigen::Vector3d>> moved = {
      {"humerus_l", {0.02, 0.0, 0.0}}, {"humerus_r", {0.0, 0.02, 0.0}}, {"radius_l", {0.0, 0.015, 0.0}}};
  auto offset_error = [&](const body::Skeleton& s) {
    double e = 0;
    for (const auto& [name, d] : moved) {
      const int b = s.bone_index(name);
      e += (s.bones[static_cast<size_t>(b)].rest_offset.topRightCorner<3, 1>() -
            truth.skeleton.bones[static_cast<size_t>(b)].rest_offset.topRightCorner<3, 1>()).norm();
    }
    return e / static_cast<double>(moved.size());
  };
  for (const auto& [name, d] : moved)
    model.skeleton.bones[static_cast<size_t>(model.skeleton.bone_index(name))].rest_offset.topRightCorner<3, 1>() += d;

  refine::SilhouetteFitOptions shape;
  shape.rounds = 8;
  shape.smooth = 16;
  refine::SilhouetteFitOptions joints = shape;
  joints.fit_joints = true;
  // The prior against moving weighs as many readings as the pipeline's default does against 30
  // frames at 800x600 (8 frames at 400x300 read about an eighth as many outline points).
  joints.joint_reg = refine::SilhouetteFitOptions{}.joint_reg / 8;
  const refine::SilhouetteFitResult a = refine::fit_to_silhouettes(model, poses, *cap_, *sils_, shape, {});
  const refine::SilhouetteFitResult b = refine::fit_to_silhouettes(model, poses, *cap_, *sils_, joints, {});
  const double e0 = offset_error(model.skeleton), eb = offset_error(b.model.skeleton);
  std::printf("[joints] XOR %lld -> shape only %lld / with joints %lld px; joint offset error %.1f -> %.1f mm\n",
              a.xor_per_round.front(), a.xor_per_round.back(), b.xor_per_round.back(), 1000 * e0, 1000 * eb);
  EXPECT_EQ(a.model.skeleton.bones[1].rest_offset, model.skeleton.bones[1].rest_offset);  // off: as given
  EXPECT_EQ(a.max_joint_move_m, 0.0);
  EXPECT_GT(b.max_joint_move_m, 0.005);
  EXPECT_LE(b.max_joint_move_m, joints.rounds * joints.max_joint_step_m + 1e-9);
  // The root's offset places the whole skeleton: never fitted.
  EXPECT_EQ(b.model.skeleton.bones[0].rest_offset, model.skeleton.bones[0].rest_offset);
  EXPECT_LT(static_cast<double>(b.xor_per_round.back()), 0.8 * static_cast<double>(a.xor_per_round.back()));
  EXPECT_LT(eb, 0.5 * e0);
}
