#pragma once
// Hand corrections of one silhouette mask (issue 23, item 6): a round brush paints (adds to) or
// erases the mask along a stroke, with undo and redo of whole strokes. Pure image editing, no
// GL or ImGui, so that it is tested alone; the studio shows and saves the result.
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace tt::ui {

class MaskEditor {
 public:
  MaskEditor() = default;
  /// Starts from `mask` (>= 128 is the subject), kept as 0/255.
  explicit MaskEditor(const cv::Mat& mask, size_t max_undo = 32);

  const cv::Mat& mask() const { return mask_; }
  /// Changes with every edit, undo and redo (for caches of what is drawn from the mask).
  unsigned long version() const { return version_; }
  /// True when the mask differs from the one last saved (or loaded).
  bool dirty() const { return version_ != saved_version_; }
  void mark_saved() { saved_version_ = version_; }

  /// A stroke: begin, then one or more points (image pixels), then end. Every pixel within
  /// radius_px of the polyline through the points is set (paint) or cleared (erase).
  void begin_stroke(bool erase, double radius_px);
  void stroke_to(const Eigen::Vector2d& uv);
  void end_stroke();
  bool in_stroke() const { return in_stroke_; }
  /// The points of the current or last stroke, as painted (image pixels).
  const std::vector<Eigen::Vector2d>& last_stroke() const { return stroke_; }

  /// Replaces the whole mask in one undoable step (edits kept from an earlier session).
  void replace(const cv::Mat& mask);

  bool can_undo() const { return !undo_.empty(); }
  bool can_redo() const { return !redo_.empty(); }
  bool undo();
  bool redo();

 private:
  struct Step {
    unsigned long version;  // the mask's version this state had
    cv::Mat mask;
  };
  cv::Mat mask_;
  std::vector<Step> undo_, redo_;
  size_t max_undo_ = 32;
  unsigned long version_ = 0, saved_version_ = 0, next_version_ = 1;
  bool in_stroke_ = false, erase_ = false;
  double radius_ = 1;
  std::vector<Eigen::Vector2d> stroke_;

  /// Undo (from undo_ to redo_) or redo (the other way): the latest state of `from` becomes the
  /// mask, the present one goes onto `to`.
  bool step_back(std::vector<Step>& from, std::vector<Step>& to);
};

/// Sets (value 255) or clears (0) every pixel whose centre lies within r of the segment a-b.
void stamp_capsule(cv::Mat& mask, const Eigen::Vector2d& a, const Eigen::Vector2d& b, double r, bool erase);

}  // namespace tt::ui
