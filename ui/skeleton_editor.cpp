#include "ui/skeleton_editor.hpp"

#include <algorithm>
#include <stdexcept>

#include <Eigen/Dense>

#include "core/body/mirror.hpp"
#include "core/body/skeleton_fit.hpp"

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

void set_tip_position(PlacedSkeleton& s, int b, const Eigen::Vector3d& target) {
  body::Skeleton& sk = s.skeleton;
  if (b < 0 || b >= sk.bone_count()) throw std::out_of_range("set_tip_position: bone index");
  const Eigen::Matrix4d Mb = body::forward_kinematics(sk, s.pose)[static_cast<size_t>(b)];
  sk.bones[static_cast<size_t>(b)].tip = (Mb.inverse() * target.homogeneous()).head<3>();
}

void SkeletonEditor::open(PlacedSkeleton initial, std::filesystem::path save_to) {
  history_.clear();
  history_.push_back(std::move(initial));
  index_ = 0;
  live_.reset();
  drag_handle_ = {};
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

const std::vector<body::JointHandle>& SkeletonEditor::handles() const {
  if (empty()) {
    handles_.clear();
  } else if (handles_version_ != version_) {
    handles_ = body::joint_handles(current().skeleton);
    handles_version_ = version_;
  }
  return handles_;
}

std::vector<Eigen::Vector3d> SkeletonEditor::handle_positions() const {
  if (empty()) return {};
  const auto& s = current();
  const auto M = body::forward_kinematics(s.skeleton, s.pose);
  std::vector<Eigen::Vector3d> p;
  for (const auto& h : handles()) p.push_back(body::handle_position(s.skeleton, M, h));
  return p;
}

int SkeletonEditor::find_handle(const std::string& name) const {
  return empty() ? -1 : body::find_handle(current().skeleton, handles(), name);
}

PlacedSkeleton SkeletonEditor::moved(const PlacedSkeleton& base, const body::JointHandle& h, const Eigen::Vector3d& target,
                                     MoveMode mode) const {
  PlacedSkeleton s = base;
  const auto& sk = base.skeleton;
  const bool root = !h.tip && sk.bones[static_cast<size_t>(h.bone)].parent < 0;
  if (mode == MoveMode::kIk && !root) {
    body::IkOptions o;
    o.move_tip = h.tip;
    o.chain = body::ik_chain(sk, h);
    // The two bones next to the handle turn freely (a faint pull to stay only settles the
    // redundancy, so the joint ends under the mouse); those further up (a clavicle) turn only
    // where they must.
    o.chain_stiffness.assign(o.chain.size(), 0.02);
    for (size_t i = 2; i < o.chain.size(); ++i) o.chain_stiffness[i] = 1.0;
    s.pose = body::ik_move_joint(sk, s.pose, h.bone, target, o);
  } else if (h.tip) {
    set_tip_position(s, h.bone, target);
  } else {
    // Every bone starting at this point moves with it (those hanging from one of them follow).
    for (int b : h.origins) {
      const int p = sk.bones[static_cast<size_t>(b)].parent;
      if (std::find(h.origins.begin(), h.origins.end(), p) == h.origins.end()) set_joint_position(s, b, target);
    }
  }
  return s;
}

void SkeletonEditor::begin_drag(int handle) {
  if (empty() || handle < 0 || handle >= static_cast<int>(handles().size())) return;
  drag_handle_ = handles()[static_cast<size_t>(handle)];
  live_ = history_[index_];
  ++version_;
}

void SkeletonEditor::drag_to(const Eigen::Vector3d& target, MoveMode mode) {
  if (!dragging()) return;
  live_ = moved(history_[index_], drag_handle_, target, mode);
  ++version_;
}

void SkeletonEditor::end_drag() {
  if (!dragging()) return;
  PlacedSkeleton s = std::move(*live_);
  live_.reset();
  drag_handle_ = {};
  commit(std::move(s));
}

void SkeletonEditor::cancel_drag() {
  live_.reset();
  drag_handle_ = {};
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

void SkeletonEditor::move_joint(int handle, const Eigen::Vector3d& target, MoveMode mode) {
  if (empty() || handle < 0 || handle >= static_cast<int>(handles().size())) return;
  const body::JointHandle h = handles()[static_cast<size_t>(handle)];
  commit(moved(history_[index_], h, target, mode));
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

SkeletonEditor::MirrorOutcome SkeletonEditor::mirror(bool left_to_right) {
  if (empty()) return {};
  PlacedSkeleton s = history_[index_];
  if (body::side_pairs(s.skeleton, left_to_right).empty()) return {{"no left and right bones to mirror"}, {}};
  const body::MirrorResult r = body::mirror_side(s.skeleton, s.pose, left_to_right);
  MirrorOutcome out{r.skipped, r.notes};
  for (const auto& c : r.clamped) out.problems.push_back(c + " (its limit)");
  s.skeleton = r.skeleton;
  s.pose = r.theta;
  commit(std::move(s));
  return out;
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
