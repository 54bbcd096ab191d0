#pragma once
// The operator's skeleton placement (issue 9, item 5; issue 24, item 2): dragging joint handles,
// scaling bones, mirroring, undo/redo and reset on a pipeline::PlacedSkeleton, saving every
// committed edit into the project at once (atomically, "source": "edited"). Pure logic with no
// GL or ImGui, so it is tested alone.
//
// The handles are body::joint_handles(): every distinct joint (bone origins, and the tips of
// bones without children: wrists, toes, head top), named as joints. Moving a handle to a target
// X (table frame):
//   kOffset: bone lengths follow the joint: the root moves by its translation freedoms (or T_0),
//            any other origin by changing its fixed offset T_b so that M_P(b) T_b R_b(θ_b) has its
//            origin at X (Eq. 1; the parent's tip follows when it sat on that joint), a tip by
//            changing the bone's tip.
//   kIk:     bone lengths are kept; only the handle's limb (body::ik_chain) turns, within its
//            limits; the pelvis moves the root by translation.
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/body/joint_handles.hpp"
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
  /// The joint handles of the current skeleton and their positions (table frame).
  const std::vector<body::JointHandle>& handles() const;
  std::vector<Eigen::Vector3d> handle_positions() const;
  /// Index of a handle by joint name ("wrist_l") or bone name (the handle at its origin); -1 if none.
  int find_handle(const std::string& name) const;

  // A drag of handle h: begin, any number of moves (each from the state at begin), end commits
  // one undoable edit and saves it. cancel_drag restores the state at begin.
  void begin_drag(int handle);
  void drag_to(const Eigen::Vector3d& target_table, MoveMode mode);
  void end_drag();
  void cancel_drag();
  bool dragging() const { return drag_handle_.bone >= 0; }
  /// The handle being dragged (bone -1 when none).
  const body::JointHandle& drag_handle() const { return drag_handle_; }

  /// One-shot edits (each one undoable step, saved at once).
  void move_joint(int handle, const Eigen::Vector3d& target_table, MoveMode mode);
  /// Scales bone b's length: its tip and its children's offsets by `factor` (> 0).
  void scale_bone(int bone, double factor);
  /// Makes one side the exact mirror image of the other about the body's sagittal plane
  /// (body::mirror_side). problems: what could not be mirrored exactly (angles clamped to the
  /// destination's limits, pairs skipped); notes: what changed besides (a clavicle now apart).
  struct MirrorOutcome {
    std::vector<std::string> problems, notes;
  };
  MirrorOutcome mirror(bool left_to_right);
  /// Replaces the skeleton (e.g. the automatic guess) as one undoable step.
  void replace(pipeline::PlacedSkeleton s, const std::string& source);
  /// Back to the skeleton the project held when opened (undoable).
  void reset();
  bool undo();
  bool redo();
  bool can_undo() const { return index_ > 0; }
  bool can_redo() const { return index_ + 1 < history_.size(); }

  /// Number of saves performed (tests) and the last save error (empty when fine).
  int saves() const { return saves_; }
  const std::string& save_error() const { return save_error_; }

 private:
  void commit(pipeline::PlacedSkeleton s, bool mark_edited = true);
  void save();
  pipeline::PlacedSkeleton moved(const pipeline::PlacedSkeleton& base, const body::JointHandle& h, const Eigen::Vector3d& target,
                                 MoveMode mode) const;

  std::vector<pipeline::PlacedSkeleton> history_;
  size_t index_ = 0;
  std::optional<pipeline::PlacedSkeleton> live_;  // during a drag
  body::JointHandle drag_handle_;
  std::filesystem::path save_to_;
  unsigned long version_ = 0;
  int saves_ = 0;
  std::string save_error_;
  mutable std::vector<body::JointHandle> handles_;  // of current(), made again when the version changes
  mutable unsigned long handles_version_ = ~0ul;
};

/// Moves bone b's origin to `target` (table frame) by changing offsets only (MoveMode::kOffset).
void set_joint_position(pipeline::PlacedSkeleton& s, int bone, const Eigen::Vector3d& target);
/// Moves bone b's tip to `target` (table frame) by changing the tip only.
void set_tip_position(pipeline::PlacedSkeleton& s, int bone, const Eigen::Vector3d& target);

}  // namespace tt::ui
