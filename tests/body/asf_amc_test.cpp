// ASF/AMC reader on real CMU files, the default skeleton derived from subject 01, bad input.
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include <Eigen/Geometry>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/body/asf_amc.hpp"
#include "core/body/default_skeleton.hpp"
#include "core/util/error.hpp"
#include "tests/test_support.hpp"

using namespace tt::body;
using ::testing::HasSubstr;

namespace {

std::string cmu(const std::string& f) { return (tt::test::shared_data() / "cmu_mocap" / f).string(); }

// A small but complete ASF in CMU's style (inches / 0.45, degrees).
const char* kTinyAsf = R"(:version 1.10
:name tiny
:units
  mass 1.0
  length 0.45
  angle deg
:documentation
  free text, ignored
:root
   order TX TY TZ RX RY RZ
   axis XYZ
   position 0 0 0
   orientation 0 0 0
:bonedata
  begin
     id 1
     name upper
     direction 1 0 0
     length 10
     axis 0 0 -90 XYZ
    dof rx ry rz
    limits (-90 90)
           (-80 80)
           (-70 70)
  end
  begin
     id 2
     name lower
     direction 1 0 0
     length 5
     axis 0 0 -90 XYZ
    dof rx
    limits (0 170)
  end
:hierarchy
  begin
    root upper
    upper lower
  end
)";

std::string replace(std::string s, const std::string& a, const std::string& b) {
  const auto p = s.find(a);
  EXPECT_NE(p, std::string::npos) << a;
  return s.replace(p, a.size(), b);
}

template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const tt::InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

// CMU's convention, written out independently of our Skeleton (the amc viewer's recursion):
// G_b = G_parent C_b Rm_b C_b^{-1}, end_b = start_b + G_b d_b l_b, Rm = Rz Ry Rx.
struct CmuPose {
  std::vector<Eigen::Vector3d> start, end;
};
CmuPose cmu_reference(const AsfSkeleton& asf, const std::map<std::string, std::vector<double>>& frame) {
  const Skeleton& s = asf.skeleton;
  CmuPose p;
  std::vector<Eigen::Matrix3d> G(s.bones.size());
  p.start.resize(s.bones.size());
  p.end.resize(s.bones.size());
  for (int i = 0; i < s.bone_count(); ++i) {
    const AsfBone& ab = asf.asf_bones[i];
    static const std::vector<double> none;
    const std::vector<double>& v = frame.count(ab.name) ? frame.at(ab.name) : none;
    Eigen::Vector3d rot = Eigen::Vector3d::Zero();
    size_t k = 0;
    if (i == 0) {
      p.start[0] = asf.root_position + Eigen::Vector3d(v[0], v[1], v[2]) * asf.metres_per_unit;
      rot = Eigen::Vector3d(v[3], v[4], v[5]);
    } else {
      for (const auto& d : ab.dofs) rot[d[1] - 'x'] = v[k++];
    }
    const Eigen::Matrix3d Rm = asf_euler(rot, "XYZ");
    const Eigen::Matrix3d C = i == 0 ? asf.root_axis : asf_euler(ab.axis_deg, ab.axis_order);
    const int parent = s.bones[i].parent;
    G[i] = (parent < 0 ? Eigen::Matrix3d::Identity() : G[parent]) * C * Rm * C.transpose();
    if (parent >= 0) p.start[i] = p.end[parent];
    p.end[i] = p.start[i] + G[i] * ab.direction * ab.length_m;
  }
  return p;
}

std::map<std::string, std::vector<double>> first_amc_frame(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::map<std::string, std::vector<double>> f;
  bool started = false;
  while (std::getline(in, line)) {
    std::istringstream is(line);
    std::string name;
    is >> name;
    if (name.empty() || name[0] == '#' || name[0] == ':') continue;
    if (std::isdigit(static_cast<unsigned char>(name[0]))) {
      if (started) break;
      started = true;
      continue;
    }
    double x;
    while (is >> x) f[name].push_back(x);
  }
  return f;
}

}  // namespace

TEST(Asf, TinyFileUnitsAndConvention) {
  std::istringstream in(kTinyAsf);
  const auto asf = parse_asf(in, "tiny.asf");
  ASSERT_EQ(asf.skeleton.bone_count(), 3);
  EXPECT_NEAR(asf.metres_per_unit, 0.0254 / 0.45, 1e-15);
  const Skeleton& s = asf.skeleton;
  EXPECT_EQ(s.dof_count(), 6 + 3 + 1);
  // Dofs listed in reverse file order (R = Rz Ry Rx), limits follow their dof.
  ASSERT_EQ(s.bones[1].dofs.size(), 3u);
  EXPECT_EQ(s.bones[1].dofs[0].name(), "rz");
  EXPECT_DOUBLE_EQ(s.bones[1].dofs[0].lo, -70);
  EXPECT_EQ(s.bones[1].dofs[2].name(), "rx");
  EXPECT_DOUBLE_EQ(s.bones[1].dofs[2].hi, 90);
  // Rest: upper runs 10 units along +x, lower 5 more.
  const auto M = forward_kinematics(s, s.zero_pose());
  const auto tip = tip_positions(s, M);
  const double u = asf.metres_per_unit;
  EXPECT_TRUE(tip[2].isApprox(Eigen::Vector3d(15 * u, 0, 0), 1e-12));
  // Lower rx = 90 about its axis frame's x (global x rotated by -90 about z = global -y):
  // the lower bone turns from +x to +z.
  Eigen::VectorXd th = s.zero_pose();
  th[asf.amc_to_theta[2][0]] = 90;
  const auto tip2 = tip_positions(s, forward_kinematics(s, th));
  EXPECT_TRUE(tip2[2].isApprox(Eigen::Vector3d(10 * u, 0, 5 * u), 1e-9)) << tip2[2].transpose();
}

TEST(Asf, CmuSubject01FirstFrameMatchesCmuConvention) {
  TT_REQUIRE_SHARED("cmu_mocap/01.asf");
  const auto asf = read_asf(cmu("01.asf"));
  const Skeleton& s = asf.skeleton;
  EXPECT_EQ(s.bone_count(), 31);  // root + 30 bones
  EXPECT_EQ(s.dof_count(), 62);
  const auto motion = read_amc(cmu("01_01.amc"), asf, 1);
  ASSERT_EQ(motion.size(), 1u);
  EXPECT_EQ(motion.frame_numbers[0], 1);
  const auto M = forward_kinematics(s, motion.frames[0]);
  const auto joints = joint_positions(s, M);
  const auto tips = tip_positions(s, M);

  // Bone lengths equal the ASF lengths times 0.0254 / 0.45 (1 inch = 0.0254 m, :units length 0.45).
  const auto lfemur = s.bone_index("lfemur");
  EXPECT_NEAR((tips[lfemur] - joints[lfemur]).norm(), 7.1578 * 0.0254 / 0.45, 1e-9);
  for (int b = 1; b < s.bone_count(); ++b)
    EXPECT_NEAR((tips[b] - joints[b]).norm(), asf.asf_bones[b].length_m, 1e-9) << s.bones[b].name;
  EXPECT_NEAR(asf.asf_bones[s.bone_index("ltibia")].length_m, 7.49137 * 0.0254 / 0.45, 1e-12);

  // Plausible: CMU is y up; feet well below the hips, head above the thorax, child joints at
  // their parent's tip.
  const double hip_y = joints[0].y();
  for (const char* foot : {"lfoot", "rfoot", "ltoes", "rtoes"}) EXPECT_LT(joints[s.bone_index(foot)].y(), hip_y - 0.6) << foot;
  EXPECT_GT(joints[s.bone_index("head")].y(), joints[s.bone_index("thorax")].y() + 0.2);
  for (int b = 1; b < s.bone_count(); ++b) {
    if (s.bones[b].parent > 0) {
      EXPECT_LT((joints[b] - tips[s.bones[b].parent]).norm(), 1e-9);
    }
  }

  // Exactly CMU's convention, computed independently from the raw AMC numbers.
  const auto ref = cmu_reference(asf, first_amc_frame(cmu("01_01.amc")));
  for (int b = 0; b < s.bone_count(); ++b) {
    EXPECT_LT((joints[b] - ref.start[b]).norm(), 1e-9) << s.bones[b].name;
    EXPECT_LT((tips[b] - ref.end[b]).norm(), 1e-9) << s.bones[b].name;
  }
  std::printf("CMU 01_01 frame 1: root %.3f %.3f %.3f m, lfoot %.3f %.3f %.3f m, head %.3f %.3f %.3f m\n", joints[0].x(),
              joints[0].y(), joints[0].z(), joints[lfemur + 2].x(), joints[lfemur + 2].y(), joints[lfemur + 2].z(),
              joints[s.bone_index("head")].x(), joints[s.bone_index("head")].y(), joints[s.bone_index("head")].z());
}

TEST(Asf, AmcReadsAllFramesOfShortClip) {
  TT_REQUIRE_SHARED("cmu_mocap/01_09_short_variant.amc");
  const auto asf = read_asf(cmu("01.asf"));
  const auto motion = read_amc(cmu("01_09_short_variant.amc"), asf);
  EXPECT_EQ(motion.size(), 200u);
  EXPECT_EQ(motion.frame_numbers.back(), motion.frame_numbers.front() + 199);
}

TEST(Asf, OtherSubjectsParse) {
  TT_REQUIRE_SHARED("cmu_mocap/pirouette.asf");
  for (const char* f : {"backflip.asf", "charleston.asf", "lambada.asf", "pirouette.asf", "zombie.asf"}) {
    const auto asf = read_asf(cmu(f));
    EXPECT_EQ(asf.skeleton.bone_count(), 31) << f;
    EXPECT_EQ(make_default_skeleton(asf).dof_count(), 34) << f;
  }
}

TEST(Asf, BadInputNamesFileAndLine) {
  {
    std::istringstream in(replace(kTinyAsf, "     length 10\n", "     length 10\n     bogus 3\n"));
    const auto e = error_of([&] { parse_asf(in, "bad.asf"); });
    EXPECT_THAT(e, HasSubstr("bad.asf:20"));
    EXPECT_THAT(e, HasSubstr("unknown keyword \"bogus\""));
    EXPECT_THAT(e, HasSubstr("upper"));
  }
  {
    std::istringstream in(replace(kTinyAsf, ":units", ":colour red\n:units"));
    EXPECT_THAT(error_of([&] { parse_asf(in, "bad.asf"); }), HasSubstr("bad.asf:3: unknown keyword \":colour\""));
  }
  {
    std::istringstream in(replace(kTinyAsf, "dof rx ry rz", "dof rx rq rz"));
    const auto e = error_of([&] { parse_asf(in, "dof.asf"); });
    EXPECT_THAT(e, HasSubstr("dof.asf:21"));
    EXPECT_THAT(e, HasSubstr("bone upper: unknown dof name \"rq\""));
  }
  {
    std::istringstream in(replace(kTinyAsf, "    upper lower\n", "    upper lower elbow\n"));
    EXPECT_THAT(error_of([&] { parse_asf(in, "h.asf"); }), HasSubstr("unknown bone \"elbow\""));
  }
  {
    std::istringstream in(replace(kTinyAsf, "(-80 80)", "(-80 x80)"));
    EXPECT_THAT(error_of([&] { parse_asf(in, "n.asf"); }), HasSubstr("malformed number"));
  }
  std::istringstream asf_in(kTinyAsf);
  const auto asf = parse_asf(asf_in, "tiny.asf");
  {
    std::istringstream in(":FULLY-SPECIFIED\n:DEGREES\n1\nroot 0 0 0 0 0 0\nupper 1 2 3\nlower 4\n2\nroot 0 0 0 0 0 0\nupper 1 2\nlower 4\n");
    const auto e = error_of([&] { parse_amc(in, "m.amc", asf); });
    EXPECT_THAT(e, HasSubstr("m.amc:9"));
    EXPECT_THAT(e, HasSubstr("frame 2, bone upper: expected 3 values, got 2"));
  }
  {
    std::istringstream in("1\nroot 0 0 0 0 0 0\nupper 1 2 3\nwrist 4\n");
    EXPECT_THAT(error_of([&] { parse_amc(in, "m.amc", asf); }), HasSubstr("m.amc:4: frame 1: unknown bone \"wrist\""));
  }
  {
    std::istringstream in("1\nroot 0 0 0 0 0 0\nupper 1 2 3\n");
    EXPECT_THAT(error_of([&] { parse_amc(in, "m.amc", asf); }), HasSubstr("frame 1 lacks bone lower"));
  }
  EXPECT_THAT(error_of([] { read_asf("/nonexistent/x.asf"); }), HasSubstr("/nonexistent/x.asf"));
}
