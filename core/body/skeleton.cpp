#include "core/body/skeleton.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include "core/util/error.hpp"

namespace tt::body {

std::string Dof::name() const {
  return std::string(type == DofType::kRotation ? "r" : "t") + static_cast<char>('x' + axis);
}

int Skeleton::bone_index(const std::string& name) const {
  for (int i = 0; i < bone_count(); ++i)
    if (bones[i].name == name) return i;
  return -1;
}

int Skeleton::dof_count() const {
  int n = 0;
  for (const auto& b : bones) n += static_cast<int>(b.dofs.size());
  return n;
}

int Skeleton::dof_offset(int bone) const {
  int n = 0;
  for (int i = 0; i < bone; ++i) n += static_cast<int>(bones[i].dofs.size());
  return n;
}

std::vector<int> Skeleton::children(int bone) const {
  std::vector<int> c;
  for (int i = 0; i < bone_count(); ++i)
    if (bones[i].parent == bone) c.push_back(i);
  return c;
}

Eigen::VectorXd Skeleton::clamp(const Eigen::VectorXd& theta) const {
  Eigen::VectorXd out = theta;
  int k = 0;
  for (const auto& b : bones)
    for (const auto& d : b.dofs) {
      out[k] = std::min(std::max(out[k], d.lo), d.hi);
      ++k;
    }
  return out;
}

namespace {
Eigen::VectorXd limit_vector(const Skeleton& s, double Dof::*limit) {
  Eigen::VectorXd v(s.dof_count());
  int k = 0;
  for (const auto& b : s.bones)
    for (const auto& d : b.dofs) v[k++] = d.*limit;
  return v;
}
}  // namespace

Eigen::VectorXd Skeleton::lower_limits() const { return limit_vector(*this, &Dof::lo); }
Eigen::VectorXd Skeleton::upper_limits() const { return limit_vector(*this, &Dof::hi); }

std::vector<std::string> Skeleton::dof_names() const {
  std::vector<std::string> n;
  for (const auto& b : bones)
    for (const auto& d : b.dofs) n.push_back(b.name + "." + d.name());
  return n;
}

void Skeleton::validate(const std::string& where) const {
  if (bones.empty()) input_error(where + ": skeleton has no bones");
  if (bones[0].parent != -1) input_error(where + ": bone 0 (" + bones[0].name + ") must be the root");
  for (int i = 0; i < bone_count(); ++i) {
    const Bone& b = bones[static_cast<size_t>(i)];
    if (i > 0 && (b.parent < 0 || b.parent >= i)) input_error(where + ": bone " + b.name + ": parent must come before it");
    if (bone_index(b.name) != i) input_error(where + ": two bones are named " + b.name);
    for (size_t k = 0; k < b.dofs.size(); ++k) {
      const Dof& d = b.dofs[k];
      if (d.lo > d.hi) input_error(where + ": bone " + b.name + ": limit lo > hi for " + d.name());
      if (std::isnan(d.lo) || std::isnan(d.hi)) input_error(where + ": bone " + b.name + ": limit of " + d.name() + " is not a number");
      for (size_t e = 0; e < k; ++e)
        if (b.dofs[e].type == d.type && b.dofs[e].axis == d.axis) input_error(where + ": bone " + b.name + ": freedom " + d.name() + " given twice");
    }
    if (!b.rest_offset.allFinite() || !b.tip.allFinite()) input_error(where + ": bone " + b.name + ": a rest offset or tip value is not finite");
    // A rest offset is a rigid transform: forward kinematics (Eq. 1) and its inverse assume it.
    const Eigen::Matrix3d R = b.rest_offset.topLeftCorner<3, 3>();
    if ((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-4 || R.determinant() < 0 ||
        (b.rest_offset.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-9)
      input_error(where + ": bone " + b.name + ": rest_offset is not a rotation and translation");
  }
}

Eigen::Matrix4d dof_transform(const Dof& d, double value) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  if (d.type == DofType::kTranslation) {
    m(d.axis, 3) = value;
  } else {
    m.topLeftCorner<3, 3>() =
        Eigen::AngleAxisd(value * M_PI / 180.0, Eigen::Vector3d::Unit(d.axis)).toRotationMatrix();
  }
  return m;
}

Eigen::Matrix4d local_motion(const Bone& b, const double* values) {
  Eigen::Matrix4d r = Eigen::Matrix4d::Identity();
  for (size_t i = 0; i < b.dofs.size(); ++i) r = r * dof_transform(b.dofs[i], values[i]);
  return r;
}

std::vector<Eigen::Matrix4d> forward_kinematics(const Skeleton& s, const Eigen::VectorXd& theta) {
  std::vector<Eigen::Matrix4d> M(s.bones.size());
  int k = 0;
  for (int i = 0; i < s.bone_count(); ++i) {
    const Bone& b = s.bones[i];
    const Eigen::Matrix4d local = b.rest_offset * local_motion(b, theta.data() + k);  // T_b R_b
    M[i] = b.parent < 0 ? local : Eigen::Matrix4d(M[b.parent] * local);           // Eq. 1
    k += static_cast<int>(b.dofs.size());
  }
  return M;
}

std::vector<Eigen::Vector3d> joint_positions(const Skeleton& s, const std::vector<Eigen::Matrix4d>& M) {
  std::vector<Eigen::Vector3d> p(s.bones.size());
  for (size_t i = 0; i < p.size(); ++i) p[i] = M[i].topRightCorner<3, 1>();
  return p;
}

std::vector<Eigen::Vector3d> tip_positions(const Skeleton& s, const std::vector<Eigen::Matrix4d>& M) {
  std::vector<Eigen::Vector3d> p(s.bones.size());
  for (size_t i = 0; i < p.size(); ++i)
    p[i] = M[i].topLeftCorner<3, 3>() * s.bones[i].tip + M[i].topRightCorner<3, 1>();
  return p;
}

namespace {
nlohmann::json mat_json(const Eigen::Matrix4d& m) {
  nlohmann::json a = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) a.push_back({m(r, 0), m(r, 1), m(r, 2), m(r, 3)});
  return a;
}
/// A freedom's limit: a number, or null for none (inf).
double limit_json(const nlohmann::json& j, double inf, const std::string& what) {
  if (!j.is_null() && !j.is_number()) input_error(what + " is not a number or null (" + j.dump() + ")");
  return j.is_null() ? inf : j.get<double>();
}
}  // namespace

nlohmann::json skeleton_to_json(const Skeleton& s) {
  nlohmann::json bones = nlohmann::json::array();
  for (const auto& b : s.bones) {
    nlohmann::json dofs = nlohmann::json::array();
    for (const auto& d : b.dofs)
      dofs.push_back({{"dof", d.name()},
                      {"lo", std::isfinite(d.lo) ? nlohmann::json(d.lo) : nlohmann::json(nullptr)},
                      {"hi", std::isfinite(d.hi) ? nlohmann::json(d.hi) : nlohmann::json(nullptr)}});
    bones.push_back({{"name", b.name},
                     {"parent", b.parent < 0 ? nlohmann::json(nullptr) : nlohmann::json(s.bones[b.parent].name)},
                     {"rest_offset", mat_json(b.rest_offset)},
                     {"tip", {b.tip.x(), b.tip.y(), b.tip.z()}},
                     {"dofs", dofs}});
  }
  return {{"format", "turntable-skeleton"}, {"version", 1}, {"units", "metres, degrees"}, {"bones", bones}};
}

Skeleton skeleton_from_json(const nlohmann::json& j, const std::string& where) {
  Skeleton s;
  try {
    for (const auto& bj : j.at("bones")) {
      Bone b;
      b.name = bj.at("name").get<std::string>();
      const auto& pj = bj.at("parent");
      if (!pj.is_null()) {
        b.parent = s.bone_index(pj.get<std::string>());
        if (b.parent < 0) {
          const std::string pn = pj.get<std::string>();
          const auto& all = j.at("bones");
          const bool later = std::any_of(all.begin(), all.end(), [&](const nlohmann::json& o) { return o.value("name", "") == pn; });
          input_error(where + ": bone " + b.name + ": " +
                      (later ? "parent " + pn + " is listed after it (parents come first; a cycle of parents?)" : "unknown parent " + pn));
        }
      }
      const auto& m = bj.at("rest_offset");
      for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) b.rest_offset(r, c) = m.at(r).at(c).get<double>();
      const auto& t = bj.at("tip");
      b.tip = Eigen::Vector3d(t.at(0).get<double>(), t.at(1).get<double>(), t.at(2).get<double>());
      for (const auto& dj : bj.at("dofs")) {
        const std::string n = dj.at("dof").get<std::string>();
        if (n.size() != 2 || (n[0] != 'r' && n[0] != 't') || n[1] < 'x' || n[1] > 'z')
          input_error(where + ": bone " + b.name + ": unknown freedom \"" + n + "\"");
        Dof d;
        d.type = n[0] == 'r' ? DofType::kRotation : DofType::kTranslation;
        d.axis = n[1] - 'x';
        const std::string what = where + ": bone " + b.name + ": limit of " + n;
        d.lo = limit_json(dj.value("lo", nlohmann::json(nullptr)), -std::numeric_limits<double>::infinity(), what + " lo");
        d.hi = limit_json(dj.value("hi", nlohmann::json(nullptr)), std::numeric_limits<double>::infinity(), what + " hi");
        b.dofs.push_back(d);
      }
      s.bones.push_back(b);
    }
  } catch (const nlohmann::json::exception& e) {
    input_error(where + ": malformed skeleton (" + e.what() + ")");
  }
  s.validate(where);
  return s;
}

nlohmann::json pose_to_json(const Skeleton& s, const Eigen::VectorXd& theta) {
  nlohmann::json j = nlohmann::json::object();
  const auto names = s.dof_names();
  for (size_t i = 0; i < names.size(); ++i) j[names[i]] = theta[static_cast<Eigen::Index>(i)];
  return j;
}

Eigen::VectorXd pose_from_json(const Skeleton& s, const nlohmann::json& j, const std::string& where) {
  Eigen::VectorXd t = s.zero_pose();
  const auto names = s.dof_names();
  for (size_t i = 0; i < names.size(); ++i) {
    auto it = j.find(names[i]);
    if (it == j.end()) input_error(where + ": pose lacks freedom " + names[i]);
    if (!it->is_number()) input_error(where + ": pose value of " + names[i] + " is not a number (" + it->dump() + ")");
    t[static_cast<Eigen::Index>(i)] = it->get<double>();
  }
  return t;
}

}  // namespace tt::body
