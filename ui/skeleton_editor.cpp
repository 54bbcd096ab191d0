#include "ui/skeleton_editor.hpp"

#include <stdexcept>

#include <Eigen/Dense>

namespace tt::ui {

using pipeline::PlacedSkeleton;

void set_joint_position(PlacedSkeleton& s, int b, const Eigen::Vector3d& target) {
  body::Skeleton& sk = s.skeleton;
  if (b < 0 || b >= sk.bone_count()) throw std::out_of_range("set_joint_position: bone index");
  const auto M = body::forward_kinematics(sk, s.pose);
  body::Bone& bone = sk.bones[static_cast<size_t>(b)];
  const int off = sk.dof_offset(b);
  // The root's translation freedoms, when they come before its rotations, place it directly:
  // origin = T_0 [t; 1].
  if (bone.parent < 0) {
    std::array<int, 3> tdof{-1, -1, -1};
    bool leading = true, all = true;
    for (size_t i = 0; i < bone.dofs.size(); ++i) {
      if (bone.dofs[i].type == body::DofType::kTranslation) {
        if (!leading) all = false;
        tdof[static_cast<size_t>(bone.dofs[i].axis)] = off + static_cast<int>(i);
      } else {
        leading = false;
      }
    }
    all = all && tdof[0] >= 0 && tdof[1] >= 0 && tdof[2] >= 0;
    if (all) {
      const Eigen::Matrix3d R = bone.rest_offset.topLeftCorner<3, 3>();
      const Eigen::Vector3d t = R.transpose() * (target - bone.rest_offset.topRightCorner<3, 1>());
      for (int a = 0; a < 3; ++a) s.pose[tdof[static_cast<size_t>(a)]] = t[a];
      return;
    }
  }
  // Otherwise change T_b's translation: origin = M_P T_b R_b(θ_b) 0 = M_P (Rot(T_b) o + t_b).
  const Eigen::Matrix4d Mp = bone.parent < 0 ? Eigen::Matrix4d::Identity() : M[static_cast<size_t>(bone.parent)];
  const Eigen::Vector4d o = body::local_motion(bone, s.pose.data() + off).col(3);
  const Eigen::Vector3d in_parent = (Mp.inverse() * target.homogeneous()).head<3>();
  const Eigen::Vector3d old_t = bone.rest_offset.topRightCorner<3, 1>();
  bone.rest_offset.topRightCorner<3, 1>() = in_parent - bone.rest_offset.topLeftCorner<3, 3>() * o.head<3>();
  // The parent's tip follows when it sat on this joint (the usual chain).
  if (bone.parent >= 0) {
    body::Bone& p = sk.bones[static_cast<size_t>(bone.parent)];
    if ((p.tip - old_t).norm() < 1e-6) p.tip = bone.rest_offset.topRightCorner<3, 1>();
  }
}

void SkeletonEditor::open(PlacedSkeleton initial, std::filesystem::path save_to) {
  history_.clear();
  history_.push_back(std::move(initial));
  index_ = 0;
  live_.reset();
  drag_bone_ = -1;
  save_to_ = std::move(save_to);
  save_error_.clear();
  ++version_;
}

std::shared_ptr<const PlacedSkeleton> SkeletonEditor::snapshot() const {
  if (empty()) return nullptr;
  return std::make_shared<const PlacedSkeleton>(current());
}

std::vector<Eigen::Vector3d> SkeletonEditor::joints() const {
  if (empty()) return {};
  const auto& s = current();
  return body::joint_positions(s.skeleton, body::forward_kinematics(s.skeleton, s.pose));
}

std::vector<Eigen::Vector3d> SkeletonEditor::tips() const {
  if (empty()) return {};
  const auto& s = current();
  return body::tip_positions(s.skeleton, body::forward_kinematics(s.skeleton, s.pose));
}

PlacedSkeleton SkeletonEditor::moved(const PlacedSkeleton& base, int bone, const Eigen::Vector3d& target,
                                     MoveMode mode) const {
  PlacedSkeleton s = base;
  if (mode == MoveMode::kIk && ik_ && base.skeleton.bones[static_cast<size_t>(bone)].parent >= 0) {
    s.pose = s.skeleton.clamp(ik_(s.skeleton, s.pose, bone, target));
  } else {
    set_joint_position(s, bone, target);
  }
  return s;
}

void SkeletonEditor::begin_drag(int bone) {
  if (empty() || bone < 0 || bone >= current().skeleton.bone_count()) return;
  drag_bone_ = bone;
  live_ = history_[index_];
  ++version_;
}

void SkeletonEditor::drag_to(const Eigen::Vector3d& target, MoveMode mode) {
  if (drag_bone_ < 0) return;
  live_ = moved(history_[index_], drag_bone_, target, mode);
  ++version_;
}

void SkeletonEditor::end_drag() {
  if (drag_bone_ < 0) return;
  PlacedSkeleton s = std::move(*live_);
  live_.reset();
  drag_bone_ = -1;
  commit(std::move(s));
}

void SkeletonEditor::cancel_drag() {
  live_.reset();
  drag_bone_ = -1;
  ++version_;
}

void SkeletonEditor::commit(PlacedSkeleton s, bool mark_edited) {
  if (mark_edited) s.source = "edited";
  history_.resize(index_ + 1);
  history_.push_back(std::move(s));
  index_ = history_.size() - 1;
  ++version_;
  save();
}

void SkeletonEditor::save() {
  if (save_to_.empty()) return;
  try {
    pipeline::save_placed_skeleton(save_to_, history_[index_]);
    ++saves_;
    save_error_.clear();
  } catch (const std::exception& e) {
    save_error_ = e.what();
  }
}

void SkeletonEditor::move_joint(int bone, const Eigen::Vector3d& target, MoveMode mode) {
  if (empty() || bone < 0 || bone >= current().skeleton.bone_count()) return;
  commit(moved(history_[index_], bone, target, mode));
}

void SkeletonEditor::scale_bone(int b, double factor) {
  if (empty() || b < 0 || b >= current().skeleton.bone_count() || !(factor > 0)) return;
  PlacedSkeleton s = history_[index_];
  body::Bone& bone = s.skeleton.bones[static_cast<size_t>(b)];
  bone.tip *= factor;
  for (int c : s.skeleton.children(b))
    s.skeleton.bones[static_cast<size_t>(c)].rest_offset.topRightCorner<3, 1>() *= factor;
  commit(std::move(s));
}

void SkeletonEditor::mirror(bool left_to_right) {
  if (empty()) return;
  PlacedSkeleton s = history_[index_];
  const body::Skeleton& sk = s.skeleton;
  const std::string from = left_to_right ? "_l" : "_r", to = left_to_right ? "_r" : "_l";
  std::vector<std::pair<int, int>> pairs;  // (source, destination), destinations in bone order
  for (int b = 0; b < sk.bone_count(); ++b) {
    const std::string& n = sk.bones[static_cast<size_t>(b)].name;
    if (n.size() > 2 && n.compare(n.size() - 2, 2, to) == 0) {
      const int src = sk.bone_index(n.substr(0, n.size() - 2) + from);
      if (src >= 0) pairs.emplace_back(src, b);
    }
  }
  if (pairs.empty()) return;
  auto M = body::forward_kinematics(sk, s.pose);
  const auto J = body::joint_positions(sk, M);
  const auto T = body::tip_positions(sk, M);
  Eigen::Vector3d lateral = Eigen::Vector3d::Zero(), mid = Eigen::Vector3d::Zero();
  for (auto [a, b] : pairs) {
    lateral += J[static_cast<size_t>(a)] - J[static_cast<size_t>(b)];
    mid += 0.5 * (J[static_cast<size_t>(a)] + J[static_cast<size_t>(b)]);
  }
  if (lateral.norm() < 1e-9) return;
  const Eigen::Vector3d n = lateral.normalized();
  mid /= static_cast<double>(pairs.size());
  auto reflect = [&](const Eigen::Vector3d& p) { return Eigen::Vector3d(p - 2.0 * (p - mid).dot(n) * n); };
  for (auto [a, b] : pairs) set_joint_position(s, b, reflect(J[static_cast<size_t>(a)]));
  M = body::forward_kinematics(s.skeleton, s.pose);
  for (auto [a, b] : pairs) {
    const Eigen::Vector3d tip = reflect(T[static_cast<size_t>(a)]);
    s.skeleton.bones[static_cast<size_t>(b)].tip = (M[static_cast<size_t>(b)].inverse() * tip.homogeneous()).head<3>();
  }
  commit(std::move(s));
}

void SkeletonEditor::replace(PlacedSkeleton s, const std::string& source) {
  if (empty()) {
    open(std::move(s), save_to_);
    history_[0].source = source;
    save();
    return;
  }
  history_.resize(index_ + 1);
  s.source = source;
  history_.push_back(std::move(s));
  index_ = history_.size() - 1;
  ++version_;
  save();
}

void SkeletonEditor::reset() {
  if (empty() || index_ == 0) return;
  PlacedSkeleton s = history_.front();
  commit(std::move(s), false);
}

bool SkeletonEditor::undo() {
  if (!can_undo() || dragging()) return false;
  --index_;
  ++version_;
  save();
  return true;
}

bool SkeletonEditor::redo() {
  if (!can_redo() || dragging()) return false;
  ++index_;
  ++version_;
  save();
  return true;
}

}  // namespace tt::ui
