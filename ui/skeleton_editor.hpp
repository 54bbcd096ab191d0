#pragma once
// The operator's skeleton placement (issue 9, item 5): moving joints, scaling bones, mirroring,
// undo/redo and reset on a pipeline::PlacedSkeleton, saving every committed edit into the project
// at once (atomically, "source": "edited"). Pure logic with no GL or ImGui, so it is tested alone.
//
// A joint is a bone's origin (its frame's position in the table frame at the placed pose θ0).
// Moving joint b to a target X (table frame):
//   kOffset: bone lengths follow the joint: the root moves by its translation freedoms (or T_0),
//            any other bone's fixed offset T_b is changed so that M_P(b) T_b R_b(θ_b) has its
//            origin at X (Eq. 1), and the parent's tip follows when it sat on that joint.
//   kIk:     bone lengths are kept; the parent chain's rotations are solved by the body room's IK.
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/pipeline/project.hpp"

namespace tt::ui {

enum class MoveMode { kOffset, kIk };

class SkeletonEditor {
 public:
  /// Starts a new history from `initial` (what the project holds); nothing is saved.
  /// `save_to` empty: edits are not saved (e.g. no project yet).
  void open(pipeline::PlacedSkeleton initial, std::filesystem::path save_to);
  bool empty() const { return history_.empty(); }

  const pipeline::PlacedSkeleton& current() const { return live_ ? *live_ : history_[index_]; }
  std::shared_ptr<const pipeline::PlacedSkeleton> snapshot() const;
  /// Changes whenever current() changes (drags included).
  unsigned long version() const { return version_; }

  /// Joint positions (bone origins) and tips, table frame, at the placed pose.
  std::vector<Eigen::Vector3d> joints() const;
  std::vector<Eigen::Vector3d> tips() const;

  // A drag: begin, any number of moves (each from the joint's position at begin), end commits
  // one undoable edit and saves it. cancel_drag restores the state at begin.
  void begin_drag(int bone);
  void drag_to(const Eigen::Vector3d& target_table, MoveMode mode);
  void end_drag();
  void cancel_drag();
  bool dragging() const { return drag_bone_ >= 0; }
  int drag_bone() const { return drag_bone_; }

  /// One-shot edits (each one undoable step, saved at once).
  void move_joint(int bone, const Eigen::Vector3d& target_table, MoveMode mode);
  /// Scales bone b's length: its tip and its children's offsets by `factor` (> 0).
  void scale_bone(int bone, double factor);
  /// Makes one side the mirror image of the other: bones "<name>_l" <-> "<name>_r", mirrored
  /// across the body's sagittal plane (through the pairs' mid-points, normal along the mean
  /// left-right direction), at the placed pose.
  void mirror(bool left_to_right);
  /// Replaces the skeleton (e.g. the automatic guess) as one undoable step.
  void replace(pipeline::PlacedSkeleton s, const std::string& source);
  /// Back to the skeleton the project held when opened (undoable).
  void reset();
  bool undo();
  bool redo();
  bool can_undo() const { return index_ > 0; }
  bool can_redo() const { return index_ + 1 < history_.size(); }

  /// Set the IK solver used by MoveMode::kIk (the body room's ik_move_joint); without one,
  /// kIk falls back to kOffset.
  using IkFn = std::function<Eigen::VectorXd(const body::Skeleton&, const Eigen::VectorXd& pose, int bone,
                                             const Eigen::Vector3d& target_table)>;
  void set_ik(IkFn ik) { ik_ = std::move(ik); }
  bool has_ik() const { return static_cast<bool>(ik_); }

  /// Number of saves performed (tests) and the last save error (empty when fine).
  int saves() const { return saves_; }
  const std::string& save_error() const { return save_error_; }

 private:
  void commit(pipeline::PlacedSkeleton s, bool mark_edited = true);
  void save();
  pipeline::PlacedSkeleton moved(const pipeline::PlacedSkeleton& base, int bone, const Eigen::Vector3d& target,
                                 MoveMode mode) const;

  std::vector<pipeline::PlacedSkeleton> history_;
  size_t index_ = 0;
  std::optional<pipeline::PlacedSkeleton> live_;  // during a drag
  int drag_bone_ = -1;
  std::filesystem::path save_to_;
  unsigned long version_ = 0;
  int saves_ = 0;
  std::string save_error_;
  IkFn ik_;
};

/// Moves bone b's origin to `target` (table frame) by changing offsets only (MoveMode::kOffset).
void set_joint_position(pipeline::PlacedSkeleton& s, int bone, const Eigen::Vector3d& target);

}  // namespace tt::ui
