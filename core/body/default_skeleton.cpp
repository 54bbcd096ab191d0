#include "core/body/default_skeleton.hpp"

#include <algorithm>
#include <cmath>
#include <mutex>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <tt_assets/assets.hpp>

#include "core/util/error.hpp"

namespace tt::body {

namespace {

// One bone of the default skeleton: its CMU source, the CMU bone whose end is its tip, and the
// CMU freedoms it keeps (file order).
struct Spec {
  const char* name;
  const char* parent;
  const char* cmu;
  const char* tip_of;
  std::vector<std::string> keep;
};

const std::vector<Spec>& specs() {
  static const std::vector<Spec> s = {
      {"root", "", "root", "", {}},
      {"back", "root", "lowerback", "upperback", {"rx", "ry", "rz"}},
      {"thorax", "back", "thorax", "thorax", {"rx", "ry", "rz"}},
      {"neck", "thorax", "lowerneck", "upperneck", {"rx", "ry", "rz"}},
      {"head", "neck", "head", "head", {"rx", "ry", "rz"}},
      {"clavicle_l", "thorax", "lclavicle", "lclavicle", {"ry", "rz"}},
      {"humerus_l", "clavicle_l", "lhumerus", "lhumerus", {"rx", "rz"}},
      {"radius_l", "humerus_l", "lradius", "lradius", {"rx"}},
      {"clavicle_r", "thorax", "rclavicle", "rclavicle", {"ry", "rz"}},
      {"humerus_r", "clavicle_r", "rhumerus", "rhumerus", {"rx", "rz"}},
      {"radius_r", "humerus_r", "rradius", "rradius", {"rx"}},
      {"femur_l", "root", "lfemur", "lfemur", {"rx", "rz"}},
      {"tibia_l", "femur_l", "ltibia", "ltibia", {"rx"}},
      {"foot_l", "tibia_l", "lfoot", "ltoes", {}},
      {"femur_r", "root", "rfemur", "rfemur", {"rx", "rz"}},
      {"tibia_r", "femur_r", "rtibia", "rtibia", {"rx"}},
      {"foot_r", "tibia_r", "rfoot", "rtoes", {}},
  };
  return s;
}

// Table 1's lower limit for the elbow and knee (the paper keeps them just off straight).
constexpr double kHingeLo = 0.01;

}  // namespace

Skeleton make_default_skeleton(const AsfSkeleton& cmu) {
  const Skeleton& cs = cmu.skeleton;
  const Eigen::Matrix4d W = cmu_to_table();
  const auto Mc = forward_kinematics(cs, cs.zero_pose());
  const auto tips = tip_positions(cs, Mc);

  Skeleton out;
  std::vector<Eigen::Matrix4d> F;  // rest frames in the table frame (before the final shift)
  std::vector<Eigen::Vector3d> tip_world;
  for (const Spec& sp : specs()) {
    const int c = cs.bone_index(sp.cmu);
    if (c < 0) input_error(cmu.source + ": CMU bone " + std::string(sp.cmu) + " missing (needed for " + sp.name + ")");
    const int ct = cs.bone_index(sp.tip_of[0] ? sp.tip_of : sp.cmu);
    if (ct < 0) input_error(cmu.source + ": CMU bone " + std::string(sp.tip_of) + " missing");
    Bone b;
    b.name = sp.name;
    b.parent = sp.parent[0] ? out.bone_index(sp.parent) : -1;
    Eigen::Matrix4d f = W * Mc[c];
    if (b.parent < 0) {
      // The root's frame is the table frame's axes at the pelvis: tx ty tz, then yaw rz, ry, rx.
      f.topLeftCorner<3, 3>().setIdentity();
      for (int a = 0; a < 3; ++a) b.dofs.push_back({DofType::kTranslation, a});
      for (int a = 2; a >= 0; --a) b.dofs.push_back({DofType::kRotation, a});
    } else {
      // Kept CMU freedoms, R_b = R_last ... R_first (file order reversed, asf_amc.hpp).
      const auto& fd = cmu.asf_bones[c].dofs;
      for (auto it = fd.rbegin(); it != fd.rend(); ++it) {
        if (std::find(sp.keep.begin(), sp.keep.end(), *it) == sp.keep.end()) continue;
        const int k = cmu.amc_to_theta[c][static_cast<size_t>(fd.rend() - it - 1)] - cs.dof_offset(c);
        Dof d = cs.bones[c].dofs[k];
        const std::string bn = sp.name;
        if ((bn.rfind("radius", 0) == 0 || bn.rfind("tibia", 0) == 0) && d.axis == 0) d.lo = kHingeLo;
        b.dofs.push_back(d);
      }
      if (b.dofs.size() != sp.keep.size())
        input_error(cmu.source + ": CMU bone " + std::string(sp.cmu) + " lacks a freedom needed for " + sp.name);
    }
    F.push_back(f);
    const Eigen::Vector3d tip_cmu = sp.tip_of[0] ? tips[ct] : Eigen::Vector3d(Mc[c].topRightCorner<3, 1>());
    tip_world.push_back(W.topLeftCorner<3, 3>() * tip_cmu + W.topRightCorner<3, 1>());
    out.bones.push_back(b);
  }
  // Shift: pelvis over the origin, lowest point of the feet on z = 0.
  double zmin = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < out.bones.size(); ++i)
    if (out.bones[i].name.rfind("foot", 0) == 0)
      zmin = std::min({zmin, F[i](2, 3), tip_world[i].z()});
  const Eigen::Vector3d shift(-F[0](0, 3), -F[0](1, 3), -zmin);
  for (size_t i = 0; i < out.bones.size(); ++i) {
    F[i].topRightCorner<3, 1>() += shift;
    tip_world[i] += shift;
  }
  for (size_t i = 0; i < out.bones.size(); ++i) {
    Bone& b = out.bones[i];
    b.rest_offset = b.parent < 0 ? F[i] : Eigen::Matrix4d(F[b.parent].inverse() * F[i]);  // T_b
    b.tip = (F[i].inverse() * tip_world[i].homogeneous()).head<3>();
  }
  if (out.dof_count() != 34) input_error(cmu.source + ": default skeleton has " + std::to_string(out.dof_count()) +
                                         " freedoms, expected 34");
  out.validate(cmu.source);
  return out;
}

Skeleton default_skeleton() {
  static std::once_flag once;
  static Skeleton cached;
  std::call_once(once, [] {
    const std::string_view text = tt::assets::find("skeleton/default.json");
    if (text.empty()) input_error("assets/skeleton/default.json was not embedded (run turntable make-skeleton)");
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(text);
    } catch (const nlohmann::json::exception& e) {
      input_error(std::string("assets/skeleton/default.json: ") + e.what());
    }
    cached = skeleton_from_json(j, "assets/skeleton/default.json");
  });
  return cached;
}

std::pair<Skeleton, Eigen::VectorXd> with_arm_freedoms(const Skeleton& s, const Eigen::VectorXd& theta) {
  struct Extra {
    const char* bone;
    int axis;
  };
  constexpr Extra kExtra[] = {{"radius_l", 2}, {"radius_r", 2}, {"clavicle_l", 0}, {"clavicle_r", 0}};
  constexpr double kLimitDeg = 20;
  Skeleton out = s;
  std::vector<double> values;
  for (int b = 0; b < s.bone_count(); ++b) {
    const Bone& bone = s.bones[static_cast<size_t>(b)];
    for (size_t k = 0; k < bone.dofs.size(); ++k) values.push_back(theta[s.dof_offset(b) + static_cast<int>(k)]);
    for (const Extra& e : kExtra) {
      const auto has = [&](const Dof& d) { return d.type == DofType::kRotation && d.axis == e.axis; };
      if (bone.name != e.bone || std::any_of(bone.dofs.begin(), bone.dofs.end(), has)) continue;
      Dof d;
      d.axis = e.axis;
      d.lo = -kLimitDeg;
      d.hi = kLimitDeg;
      out.bones[static_cast<size_t>(b)].dofs.push_back(d);
      values.push_back(0.0);
    }
  }
  return {out, Eigen::Map<const Eigen::VectorXd>(values.data(), static_cast<Eigen::Index>(values.size()))};
}

int require_bone(const Skeleton& s, const std::string& name, const std::string& where) {
  const int i = s.bone_index(name);
  if (i < 0) input_error(where + ": no bone " + name);
  return i;
}

std::vector<int> foot_bones(const Skeleton& s) {
  std::vector<int> out;
  for (const char* n : {"foot_l", "foot_r"})
    if (const int i = s.bone_index(n); i >= 0) out.push_back(i);
  if (!out.empty()) return out;
  for (int i = 0; i < s.bone_count(); ++i) {
    const std::string& n = s.bones[i].name;
    if (s.children(i).empty() && (n.find("foot") != std::string::npos || n.find("Foot") != std::string::npos))
      out.push_back(i);
  }
  return out;
}

int dof_index(const Skeleton& s, const std::string& bone, const std::string& dof) {
  const int b = s.bone_index(bone);
  if (b < 0) return -1;
  for (size_t k = 0; k < s.bones[b].dofs.size(); ++k)
    if (s.bones[b].dofs[k].name() == dof) return s.dof_offset(b) + static_cast<int>(k);
  return -1;
}

Eigen::VectorXd a_pose(const Skeleton& s, double arm_down_deg) {
  Eigen::VectorXd theta = s.clamp(s.zero_pose());
  const double a = arm_down_deg * M_PI / 180.0;
  for (const char* arm : {"humerus_l", "humerus_r"}) {
    const int b = s.bone_index(arm);
    if (b < 0 || s.bones[b].dofs.empty() || s.bones[b].tip.norm() == 0) continue;
    // Target: the upper arm's direction lowered in the frontal plane (x-z), on its own side.
    auto dir = [&](const Eigen::VectorXd& t) {
      const auto M = forward_kinematics(s, t);
      return Eigen::Vector3d((M[b].topLeftCorner<3, 3>() * s.bones[b].tip).normalized());
    };
    const double side = dir(theta).x() >= 0 ? 1.0 : -1.0;
    const Eigen::Vector3d target(side * std::cos(a), 0.0, -std::sin(a));
    // Damped Gauss-Newton on the humerus's rotational freedoms, kept within limits.
    const int off = s.dof_offset(b);
    const int n = static_cast<int>(s.bones[b].dofs.size());
    for (int it = 0; it < 50; ++it) {
      const Eigen::Vector3d r = dir(theta) - target;
      if (r.norm() < 1e-10) break;
      Eigen::MatrixXd J(3, n);
      for (int k = 0; k < n; ++k) {
        Eigen::VectorXd t = theta;
        t[off + k] += 1e-4;
        J.col(k) = (dir(t) - dir(theta)) / 1e-4;
      }
      const Eigen::MatrixXd A = J.transpose() * J + 1e-6 * Eigen::MatrixXd::Identity(n, n);
      const Eigen::VectorXd step = A.ldlt().solve(-J.transpose() * r);
      theta.segment(off, n) += step.cwiseMax(-20.0).cwiseMin(20.0);
      theta = s.clamp(theta);
    }
  }
  return theta;
}

}  // namespace tt::body
