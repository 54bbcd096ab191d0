// Mask painting in the camera views (issue 23, item 6): the operator fixes a silhouette the
// segmentation got wrong with a round brush (paint adds, erase removes), undoes and redoes whole
// strokes, and saves the edited masks to the capture's masks/ folder.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include <GLFW/glfw3.h>
#include <imgui.h>

#include <opencv2/imgcodecs.hpp>

#include "core/capture/capture.hpp"
#include "core/pipeline/plot.hpp"
#include "core/silhouette/capture_silhouettes.hpp"
#include "ui/studio.hpp"

namespace tt::ui {

bool Studio::set_mask_mode(const std::string& camera) {
  if (camera.empty()) {
    if (mask_.camera >= 0 && unsaved_masks() > 0)
      message(std::to_string(unsaved_masks()) + " edited mask(s) not saved yet: they stay shown until saved or discarded");
    mask_.camera = -1;
    return true;
  }
  const int c = cap_ ? cap_->camera_index(camera) : -1;
  if (c < 0) {
    message("cannot paint masks: no camera named '" + camera + "'");
    return false;
  }
  mask_.camera = c;
  return mask_edit(c) != nullptr;  // starts from the mask (or segmentation) shown
}

void Studio::set_brush(double radius_px, bool erase) {
  mask_.radius_px = std::clamp(radius_px, 1.0, 200.0);
  mask_.erase = erase;
}

MaskEditor* Studio::mask_edit(int c) {
  if (!cap_ || c < 0 || c >= static_cast<int>(cap_->cameras.size())) return nullptr;
  const auto key = std::make_pair(c, frame_);
  auto it = mask_.edits.find(key);
  if (it != mask_.edits.end()) return &it->second;
  try {
    const cv::Mat m = silhouette::camera_mask(*cap_, c, frame_);
    return &mask_.edits.emplace(key, MaskEditor(m)).first->second;
  } catch (const std::exception& e) {
    message(std::string("cannot paint this mask: ") + e.what());
    return nullptr;
  }
}

const MaskEditor* Studio::find_mask_edit(int c, int t) const {
  const auto it = mask_.edits.find(std::make_pair(c, t));
  return it == mask_.edits.end() ? nullptr : &it->second;
}

bool Studio::undo_mask() {
  MaskEditor* e = mask_.camera >= 0 ? mask_edit(mask_.camera) : nullptr;
  medial_axis_key_.clear();
  return e && e->undo();
}

bool Studio::redo_mask() {
  MaskEditor* e = mask_.camera >= 0 ? mask_edit(mask_.camera) : nullptr;
  medial_axis_key_.clear();
  return e && e->redo();
}

int Studio::unsaved_masks() const {
  int n = 0;
  for (const auto& [key, e] : mask_.edits) n += e.dirty();
  return n;
}

bool Studio::save_masks() {
  if (!cap_) return false;
  int saved = 0;
  try {
    for (auto& [key, e] : mask_.edits) {
      if (!e.dirty()) continue;
      const auto [c, t] = key;
      const std::string& name = cap_->cameras[static_cast<size_t>(c)].name;
      // masks/ must stay complete: a camera with one mask file reads no segmentation any more.
      if (const int n = silhouette::fill_missing_masks(*cap_, c, {}, {}); n > 0)
        message("wrote the segmentation of " + std::to_string(n) + " frame(s) of camera " + name + " to masks/ first");
      capture::write_mask(*cap_, c, t, e.mask());  // atomic: temporary file, then rename
      e.mark_saved();
      cache_.forget(c, t, ImageKind::kMask);
      ++saved;
    }
  } catch (const std::exception& e) {
    message(std::string("saving the masks failed: ") + e.what());
    return false;
  }
  if (saved == 0) return true;
  message("saved " + std::to_string(saved) + " edited mask(s) to " + (cap_->root / "masks").string());
  silhouettes_key_.clear();  // the silhouettes stage's key hashes every mask
  refresh_plan_stale();
  return true;
}

std::optional<Eigen::Vector2d> Studio::image_to_screen(const std::string& camera, const Eigen::Vector2d& uv) const {
  for (const auto& v : views_)
    if (cap_->cameras[static_cast<size_t>(v.camera)].name == camera && v.screen_scale > 0)
      return v.screen_mid + (uv - v.center) * v.screen_scale;
  return std::nullopt;
}

void Studio::confirm_discard_masks(const std::string& what, std::function<void()> then) {
  const int n = unsaved_masks();
  if (n == 0) {
    then();
    return;
  }
  ask(std::to_string(n) + " edited mask(s) are not saved. " + what + " and lose them? (No keeps them; Save in the mask toolbar writes them.)",
      "Discard the edits", [this, then] {
        mask_.edits.clear();
        mask_.camera = -1;
        then();
      });
}

fs::path Studio::kept_masks_dir() const { return project_->root / "recovery"; }

// A kept edit of camera c's frame t: recovery/ + the mask's own path in the capture.
fs::path Studio::kept_mask_path(int c, int t) const {
  return kept_masks_dir() / cap_->mask_path(c, t).lexically_relative(cap_->root);
}

int Studio::keep_unsaved_masks() {
  if (!project_ || !cap_) return 0;
  int kept = 0;
  for (const auto& [key, e] : mask_.edits) {
    if (!e.dirty()) continue;
    try {
      pipeline::write_png_atomic(kept_mask_path(key.first, key.second), e.mask());
      ++kept;
    } catch (const std::exception& ex) {
      std::fprintf(stderr, "studio: cannot keep an unsaved mask edit: %s\n", ex.what());
    }
  }
  if (kept > 0)
    std::fprintf(stderr, "studio: %d unsaved mask edit(s) kept in %s; opening the project again offers them back\n", kept,
                 kept_masks_dir().c_str());
  return kept;
}

void Studio::offer_kept_masks() {
  std::vector<std::pair<int, int>> kept;  // (camera, frame)
  for (int c = 0; c < static_cast<int>(cap_->cameras.size()); ++c)
    for (int t = 0; t < static_cast<int>(cap_->frames.size()); ++t)
      if (std::error_code ec; fs::is_regular_file(kept_mask_path(c, t), ec)) kept.emplace_back(c, t);
  if (kept.empty()) return;
  const int n = static_cast<int>(kept.size());
  ask(std::to_string(n) + " edited mask(s) were not saved when the studio was stopped last time. Restore them? They come "
      "back unsaved, to review and save; No discards them.",
      "Restore the edits", [this, kept] { restore_kept_masks(kept); },
      [this, n] {
        std::error_code ec;
        fs::remove_all(kept_masks_dir(), ec);
        message("discarded " + std::to_string(n) + " kept mask edit(s)");
      });
}

void Studio::restore_kept_masks(const std::vector<std::pair<int, int>>& kept) {
  int restored = 0;
  for (const auto& [c, t] : kept) {
    try {
      const fs::path f = kept_mask_path(c, t);
      const cv::Mat mask = cv::imread(f.string(), cv::IMREAD_GRAYSCALE);
      MaskEditor e(silhouette::camera_mask(*cap_, c, t));
      if (mask.empty() || mask.size() != e.mask().size()) throw std::runtime_error(f.string() + ": unreadable or of another size");
      e.replace(mask);
      mask_.edits[std::make_pair(c, t)] = std::move(e);
      ++restored;
    } catch (const std::exception& ex) {
      message(std::string("a kept mask edit was not restored: ") + ex.what());
    }
  }
  std::error_code ec;
  fs::remove_all(kept_masks_dir(), ec);
  medial_axis_key_.clear();
  message("restored " + std::to_string(restored) + " unsaved mask edit(s): Save in the mask toolbar writes them");
}

Studio::ViewMask Studio::view_mask(ImageViewState& v, const ImageCache::Entry* cached) {
  ViewMask out;
  if (const MaskEditor* e = find_mask_edit(v.camera, frame_)) {
    const std::string key = "edit/" + std::to_string(frame_) + "/" + std::to_string(e->version());
    if (key != v.edit_key || !v.edit_texture) {
      v.edit_texture.upload(e->mask());
      v.edit_key = key;
    }
    out.texture = v.edit_texture.id();
    out.pixels = &e->mask();
    out.key = key;
    return out;
  }
  if (cached && cached->texture) {
    out.texture = cached->texture.id();
    out.pixels = cached->pixels.empty() ? nullptr : &cached->pixels;
    out.key = "file/" + std::to_string(out.texture);
  }
  return out;
}

// Two rows above the painted view: paint or erase and the brush radius; undo, redo, save, done.
void Studio::draw_mask_toolbar() {
  const std::string& name = cap_->cameras[static_cast<size_t>(mask_.camera)].name;
  ImGui::TextColored(ImVec4(1, 0.8f, 0.3f, 1), "Mask %s:", name.c_str());
  ImGui::SameLine();
  if (ImGui::RadioButton("paint", !mask_.erase)) mask_.erase = false;
  ImGui::SameLine();
  if (ImGui::RadioButton("erase", mask_.erase)) mask_.erase = true;
  ImGui::SameLine();
  float r = static_cast<float>(mask_.radius_px);
  ImGui::SetNextItemWidth(90);
  if (ImGui::SliderFloat("radius [ ]", &r, 1.f, 60.f, "%.0f px")) set_brush(r, mask_.erase);
  const MaskEditor* e = find_mask_edit(mask_.camera, frame_);
  ImGui::BeginDisabled(!e || !e->can_undo());
  if (ImGui::SmallButton("Undo")) undo_mask();
  ImGui::EndDisabled();
  ImGui::SameLine();
  ImGui::BeginDisabled(!e || !e->can_redo());
  if (ImGui::SmallButton("Redo")) redo_mask();
  ImGui::EndDisabled();
  ImGui::SameLine();
  const int n = unsaved_masks();
  const std::string save = n ? "Save (" + std::to_string(n) + ")###savemasks" : "Save###savemasks";
  ImGui::BeginDisabled(n == 0);
  if (ImGui::SmallButton(save.c_str())) save_masks();
  ImGui::EndDisabled();
  ImGui::SameLine();
  if (ImGui::SmallButton("Done")) set_mask_mode("");
}

void Studio::mask_interaction(ImageViewState& v, const std::function<Eigen::Vector2d(const Eigen::Vector2d&)>& to_pixel,
                              double scale, bool hovered) {
  const ImGuiIO& io = ImGui::GetIO();
  const Eigen::Vector2d mouse(io.MousePos.x, io.MousePos.y);
  MaskEditor* e = mask_edit(v.camera);
  if (!e) return;
  if (hovered && ImGui::IsMouseClicked(0) && !e->in_stroke()) e->begin_stroke(mask_.erase, mask_.radius_px);
  if (e->in_stroke()) {
    if (ImGui::IsMouseDown(0)) e->stroke_to(to_pixel(mouse));
    else e->end_stroke();
    medial_axis_key_.clear();
  }
  if (hovered) {
    const ImU32 col = mask_.erase ? IM_COL32(255, 90, 90, 230) : IM_COL32(120, 255, 140, 230);
    ImGui::GetWindowDrawList()->AddCircle(ImVec2(io.MousePos.x, io.MousePos.y), static_cast<float>(mask_.radius_px * scale),
                                          col, 32, 1.5f);
  }
}

// While painting: Ctrl+Z / Ctrl+Y undo and redo strokes, [ and ] shrink and grow the brush.
void Studio::mask_shortcuts() {
  const ImGuiIO& io = ImGui::GetIO();
  if (io.KeyCtrl && ImGui::IsKeyPressed(GLFW_KEY_Z, false)) io.KeyShift ? redo_mask() : undo_mask();
  if (io.KeyCtrl && ImGui::IsKeyPressed(GLFW_KEY_Y, false)) redo_mask();
  if (ImGui::IsKeyPressed(GLFW_KEY_LEFT_BRACKET, true)) set_brush(std::max(1.0, std::round(mask_.radius_px / 1.25)), mask_.erase);
  if (ImGui::IsKeyPressed(GLFW_KEY_RIGHT_BRACKET, true)) set_brush(std::round(mask_.radius_px * 1.25 + 0.5), mask_.erase);
}

}  // namespace tt::ui
