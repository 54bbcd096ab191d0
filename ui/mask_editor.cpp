#include "ui/mask_editor.hpp"

#include <algorithm>
#include <cmath>

namespace tt::ui {

void stamp_capsule(cv::Mat& mask, const Eigen::Vector2d& a, const Eigen::Vector2d& b, double r, bool erase) {
  const int x0 = std::max(0, static_cast<int>(std::floor(std::min(a.x(), b.x()) - r)));
  const int x1 = std::min(mask.cols - 1, static_cast<int>(std::ceil(std::max(a.x(), b.x()) + r)));
  const int y0 = std::max(0, static_cast<int>(std::floor(std::min(a.y(), b.y()) - r)));
  const int y1 = std::min(mask.rows - 1, static_cast<int>(std::ceil(std::max(a.y(), b.y()) + r)));
  const Eigen::Vector2d d = b - a;
  const double len2 = d.squaredNorm();
  const std::uint8_t value = erase ? 0 : 255;
  for (int y = y0; y <= y1; ++y) {
    std::uint8_t* row = mask.ptr<std::uint8_t>(y);
    for (int x = x0; x <= x1; ++x) {
      const Eigen::Vector2d p(x, y);
      const double s = len2 > 0 ? std::clamp((p - a).dot(d) / len2, 0.0, 1.0) : 0.0;
      if ((p - (a + s * d)).squaredNorm() <= r * r) row[x] = value;
    }
  }
}

MaskEditor::MaskEditor(const cv::Mat& mask, size_t max_undo) : max_undo_(std::max<size_t>(1, max_undo)) {
  mask_ = mask >= 128;
}

void MaskEditor::begin_stroke(bool erase, double radius_px) {
  if (in_stroke_) end_stroke();
  undo_.push_back({version_, mask_.clone()});
  if (undo_.size() > max_undo_) undo_.erase(undo_.begin());
  redo_.clear();
  in_stroke_ = true;
  erase_ = erase;
  radius_ = std::max(0.5, radius_px);
  stroke_.clear();
  version_ = next_version_++;
}

void MaskEditor::stroke_to(const Eigen::Vector2d& uv) {
  if (!in_stroke_) return;
  stamp_capsule(mask_, stroke_.empty() ? uv : stroke_.back(), uv, radius_, erase_);
  stroke_.push_back(uv);
  version_ = next_version_++;
}

void MaskEditor::end_stroke() { in_stroke_ = false; }

void MaskEditor::replace(const cv::Mat& mask) {
  begin_stroke(false, 1);
  end_stroke();
  mask_ = mask >= 128;
}

bool MaskEditor::step_back(std::vector<Step>& from, std::vector<Step>& to) {
  if (in_stroke_) end_stroke();
  if (from.empty()) return false;
  to.push_back({version_, mask_});
  mask_ = from.back().mask;
  version_ = from.back().version;
  from.pop_back();
  return true;
}

bool MaskEditor::undo() { return step_back(undo_, redo_); }

bool MaskEditor::redo() { return step_back(redo_, undo_); }

}  // namespace tt::ui
