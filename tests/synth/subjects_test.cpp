// Every subject and motion: the masks are the ground-truth meshes seen through the capture's own
// cameras (IoU > 0.995). Real bodies and the CMU clip come from the shared data folder.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/capture/capture.hpp"
#include "core/synth/pose_tools.hpp"
#include "core/synth/synth.hpp"
#include "core/util/error.hpp"
#include "tests/synth/synth_support.hpp"
#include "tests/test_support.hpp"

using namespace tt;
namespace fs = std::filesystem;

namespace {

double generate_and_score(const synth::SynthOptions& o, const synth::Subject& s, const fs::path& out) {
  const auto r = synth::generate(o, s, out, JobContext{});
  const auto cap = capture::read_capture(out);
  capture::validate_images(cap);
  const double iou = test::worst_reprojection_iou(cap);
  std::printf("%s / %s: %d vertices, %d triangles, %d frames %dx%d in %.2f s, worst IoU %.5f\n", r.subject.c_str(),
              r.motion.c_str(), r.vertices, r.triangles, r.frames, o.width, o.height, r.seconds, iou);
  return iou;
}

/// Frame 0 of all cameras side by side.
cv::Mat first_frame_row(const fs::path& folder) {
  const auto cap = capture::read_capture(folder);
  std::vector<cv::Mat> tiles;
  for (int c = 0; c < static_cast<int>(cap.cameras.size()); ++c) {
    tiles.push_back(cap.load_image(c, 0));
    cv::Mat m;
    cv::cvtColor(cap.load_mask(c, 0), m, cv::COLOR_GRAY2BGR);
    tiles.push_back(m);
  }
  cv::Mat row;
  cv::hconcat(tiles, row);
  return row;
}

}  // namespace

TEST(SynthSubjects, PlaidOnTheDefaultMannequin) {
  test::TempDir dir;
  EXPECT_GT(generate_and_score(test::small_options(4, 200, 150, synth::MotionKind::kPlaid), synth::mannequin(),
                               dir / "p"),
            0.995);
}

TEST(SynthSubjects, AmcClipRetargetedToTheMannequin) {
  TT_REQUIRE_SHARED("cmu_mocap/01_01.amc");
  test::TempDir dir;
  auto o = test::small_options(4, 200, 150, synth::MotionKind::kAmc);
  o.motion = synth::parse_motion("amc:" + (test::shared_data() / "cmu_mocap" / "01_01.amc").string());
  EXPECT_GT(generate_and_score(o, synth::mannequin(), dir / "a"), 0.995);
  // The clip moves the upper body a little, within the wobble amplitudes and the limits.
  const auto& subj = synth::mannequin();
  const auto poses = synth::make_motion(subj, o.motion, 30, 1);
  const auto& sk = subj.model.skeleton;
  const auto roles = synth::bone_roles(sk);
  double moved = 0;
  for (const auto& th : poses) {
    EXPECT_TRUE(sk.clamp(th).isApprox(th, 1e-12));
    for (int b = 0; b < sk.bone_count(); ++b)
      for (size_t k = 0; k < sk.bones[b].dofs.size(); ++k) {
        const int i = sk.dof_offset(b) + static_cast<int>(k);
        const double d = std::abs(th[i] - subj.base_pose[i]);
        EXPECT_LE(d, synth::wobble_amplitude_deg(roles[b].role) + 1e-9) << sk.bones[b].name;
        moved = std::max(moved, d);
      }
  }
  std::printf("amc 01_01: largest joint change over 30 frames %.2f deg\n", moved);
  EXPECT_GT(moved, 1.0);
}

TEST(SynthSubjects, MissingClipOrDataIsAClearInputError) {
  test::TempDir dir;
  auto o = test::small_options(2, 96, 72, synth::MotionKind::kAmc);
  o.motion = synth::parse_motion("amc:" + (dir.path() / "nope.amc").string());
  try {
    synth::generate(o, synth::mannequin(), dir / "x", JobContext{});
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("nope.amc"), std::string::npos) << e.what();
  }
  // $TT_SHARED_DATA, when the caller set it, takes precedence over the folder passed in.
  const char* env = std::getenv("TT_SHARED_DATA");
  const std::string saved = env ? env : "";
  unsetenv("TT_SHARED_DATA");
  struct Restore {
    const std::string& v;
    bool had;
    ~Restore() {
      if (had) setenv("TT_SHARED_DATA", v.c_str(), 1);
    }
  } restore{saved, env != nullptr};
  try {
    synth::load_subject(synth::SubjectKind::kMakeHuman, dir.path() / "no_data");
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("base.obj"), std::string::npos) << e.what();
  }
}

TEST(SynthSubjects, RealBodiesFromTheSharedData) {
  TT_REQUIRE_SHARED("makehuman/base.obj");
  TT_REQUIRE_SHARED("gltf_samples/CesiumMan.glb");
  test::TempDir dir;
  std::vector<cv::Mat> rows;
  for (auto kind : {synth::SubjectKind::kMakeHuman, synth::SubjectKind::kCesiumMan}) {
    const synth::Subject s = synth::load_subject(kind, test::shared_data());
    auto o = test::small_options(3, 240, 180, synth::MotionKind::kWobble);
    const fs::path out = dir / synth::subject_name(kind);
    EXPECT_GT(generate_and_score(o, s, out), 0.995) << s.name;
    rows.push_back(first_frame_row(out));
  }
  cv::Mat sheet;
  cv::vconcat(rows, sheet);
  const fs::path png = test::output_dir() / "synth_real_subjects_sheet.png";
  cv::imwrite(png.string(), sheet);
  std::printf("real subjects sheet: %s\n", png.c_str());
}
