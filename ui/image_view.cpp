// The image views (issue 9, item 2): input image of one camera at the current frame with the
// silhouette comparison overlay, its XOR percentage, zoom and pan, and the skeleton's joints
// that the operator picks and drags in the camera's image plane.
#include <algorithm>
#include <cmath>

#include <glad/gl.h>
#include <imgui.h>
#include <opencv2/core.hpp>

#include "core/pipeline/evaluate.hpp"
#include "ui/studio.hpp"

namespace tt::ui {

namespace {
ImVec2 iv(const Eigen::Vector2d& p) { return ImVec2(static_cast<float>(p.x()), static_cast<float>(p.y())); }

void legend_toggle(const char* label, bool* v, const std::array<float, 3>& c) {
  ImGui::PushStyleColor(ImGuiCol_CheckMark, ImVec4(c[0], c[1], c[2], 1));
  ImGui::PushStyleColor(ImGuiCol_FrameBg, ImVec4(c[0] * 0.35f, c[1] * 0.35f, c[2] * 0.35f, 1));
  ImGui::Checkbox(label, v);
  ImGui::PopStyleColor(2);
}
}  // namespace

void Studio::render_model_silhouette(ImageViewState& v) {
  if (!display_mesh_ || !model_) {
    v.model_mask.release();
    v.silhouette_key.clear();
    return;
  }
  const std::string key = std::to_string(posed_version_) + "/" + display_mesh_key_ + "/" + std::to_string(frame_);
  if (key == v.silhouette_key) return;
  const auto& cam = cap_->cameras[static_cast<size_t>(v.camera)];
  if (!v.model_fb || v.model_fb->width() != cam.width || v.model_fb->height() != cam.height)
    v.model_fb = std::make_unique<render::Framebuffer>(cam.width, cam.height, 0);
  v.model_fb->clear();
  renderer_->draw(*display_mesh_, cam, cap_->camera_from_table(v.camera, frame_), render::ShadeMode::kSilhouette);
  v.model_mask = v.model_fb->read_mask();
  v.silhouette_key = key;
}

void Studio::composite(ImageViewState& v, unsigned image_tex, unsigned mask_tex) {
  const auto& cam = cap_->cameras[static_cast<size_t>(v.camera)];
  const bool has_model = !v.model_mask.empty();
  const std::string key = std::to_string(frame_) + "/" + std::to_string(image_tex) + "/" + std::to_string(mask_tex) + "/" + v.silhouette_key + "/" +
                          std::to_string(has_model) + std::to_string(v.overlay.both) + std::to_string(v.overlay.missing) +
                          std::to_string(v.overlay.excess) + std::to_string(v.overlay.alpha);
  if (key == v.composite_key && v.composite_fb) return;
  if (!v.composite_fb || v.composite_fb->width() != cam.width || v.composite_fb->height() != cam.height)
    v.composite_fb = std::make_unique<render::Framebuffer>(cam.width, cam.height, 0);
  v.composite_fb->bind();
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_BLEND);
  glUseProgram(overlay_program_);
  const auto bind = [&](int unit, unsigned tex, const char* name) {
    glActiveTexture(GL_TEXTURE0 + unit);
    glBindTexture(GL_TEXTURE_2D, tex);
    glUniform1i(glGetUniformLocation(overlay_program_, name), unit);
  };
  bind(0, image_tex, "u_image");
  bind(1, mask_tex, "u_mask");
  bind(2, has_model ? v.model_fb->color_texture() : 0, "u_model");
  const auto u = [&](const char* n) { return glGetUniformLocation(overlay_program_, n); };
  glUniform2f(u("u_size"), static_cast<float>(cam.width), static_cast<float>(cam.height));
  glUniform1i(u("u_has_image"), image_tex != 0);
  glUniform1i(u("u_has_mask"), mask_tex != 0);
  glUniform1i(u("u_has_model"), has_model);
  glUniform3i(u("u_show"), v.overlay.both, v.overlay.missing, v.overlay.excess);
  glUniform3fv(u("u_col_both"), 1, kColorBoth.data());
  glUniform3fv(u("u_col_missing"), 1, kColorMissing.data());
  glUniform3fv(u("u_col_excess"), 1, kColorExcess.data());
  glUniform3fv(u("u_col_mask"), 1, kColorMaskOnly.data());
  glUniform1f(u("u_alpha"), v.overlay.alpha);
  glBindVertexArray(empty_vao_);
  glDrawArrays(GL_TRIANGLES, 0, 3);
  glBindVertexArray(0);
  glUseProgram(0);
  glActiveTexture(GL_TEXTURE0);
  v.composite_key = key;
}

void Studio::draw_image_view(ImageViewState& v, float w, float h) {
  const auto& cam = cap_->cameras[static_cast<size_t>(v.camera)];
  const ImageCache::Entry* img = cache_.get(v.camera, frame_, ImageKind::kImage);
  const bool has_masks = cap_->has_masks(v.camera);
  const ImageCache::Entry* mask = has_masks ? cache_.get(v.camera, frame_, ImageKind::kMask) : nullptr;
  v.shown = img && (!has_masks || mask);
  render_model_silhouette(v);
  // XOR of the input and model silhouettes over the image (Eq. 4's per-image term), and Jaccard.
  const std::string xor_key = v.silhouette_key + "/" + std::to_string(frame_) + "/" + std::to_string(mask ? mask->texture.id() : 0);
  if (xor_key != v.xor_key) {
    v.xor_key = xor_key;
    v.xor_pct = v.jaccard = -1;
  }
  if (v.xor_pct < 0 && mask && !mask->pixels.empty() && !v.model_mask.empty() && mask->pixels.size() == v.model_mask.size()) {
    cv::Mat in_bin = mask->pixels >= 128, x;
    cv::bitwise_xor(in_bin, v.model_mask, x);
    v.xor_pct = 100.0 * cv::countNonZero(x) / static_cast<double>(x.total());
    v.jaccard = pipeline::jaccard(in_bin, v.model_mask);
  }
  // Header: overlay toggles and the numbers.
  if (model_) {
    legend_toggle("both", &v.overlay.both, kColorBoth);
    ImGui::SameLine();
    legend_toggle("missing", &v.overlay.missing, kColorMissing);
    ImGui::SameLine();
    legend_toggle("excess", &v.overlay.excess, kColorExcess);
  } else {
    legend_toggle("input mask", &v.overlay.missing, kColorMaskOnly);
  }
  ImGui::SameLine();
  if (v.xor_pct >= 0) ImGui::Text("XOR %.2f%%  J %.3f", v.xor_pct, v.jaccard);
  else if (!has_masks) ImGui::TextDisabled("no masks");
  else if (!model_) ImGui::TextDisabled("no model yet");
  else ImGui::TextDisabled("...");
  if (img && !img->error.empty()) ImGui::TextColored(ImVec4(1, 0.4f, 0.4f, 1), "%s", img->error.c_str());

  const ImVec2 p0 = ImGui::GetCursorScreenPos();
  const ImVec2 avail = ImGui::GetContentRegionAvail();
  const float cw = std::max(16.f, avail.x), ch = std::max(16.f, std::min(avail.y, h));
  (void)w;
  ImGui::InvisibleButton("canvas", ImVec2(cw, ch),
                         ImGuiButtonFlags_MouseButtonLeft | ImGuiButtonFlags_MouseButtonRight |
                             ImGuiButtonFlags_MouseButtonMiddle);
  const bool hovered = ImGui::IsItemHovered();
  if (v.center.x() < 0) v.center = Eigen::Vector2d(0.5 * (cam.width - 1), 0.5 * (cam.height - 1));
  const double fit = std::min(cw / static_cast<double>(cam.width), ch / static_cast<double>(cam.height));
  const double scale = fit * v.zoom;
  const Eigen::Vector2d mid(p0.x + 0.5 * cw, p0.y + 0.5 * ch);
  const Eigen::Vector2d center = v.center;
  const auto to_screen = [=](const Eigen::Vector2d& uv) -> Eigen::Vector2d { return mid + (uv - center) * scale; };
  const auto to_pixel = [=](const Eigen::Vector2d& s) -> Eigen::Vector2d { return center + (s - mid) / scale; };

  ImDrawList* dl = ImGui::GetWindowDrawList();
  dl->PushClipRect(p0, ImVec2(p0.x + cw, p0.y + ch), true);
  dl->AddRectFilled(p0, ImVec2(p0.x + cw, p0.y + ch), IM_COL32(20, 20, 22, 255));
  if (img && img->texture) {
    composite(v, img->texture.id(), mask && mask->texture ? mask->texture.id() : 0);
    const Eigen::Vector2d a = to_screen(Eigen::Vector2d(-0.5, -0.5));
    const Eigen::Vector2d b = to_screen(Eigen::Vector2d(cam.width - 0.5, cam.height - 0.5));
    dl->AddImage(reinterpret_cast<ImTextureID>(static_cast<intptr_t>(v.composite_fb->color_texture())), iv(a), iv(b));
  } else {
    dl->AddText(ImVec2(p0.x + 8, p0.y + 8), IM_COL32(160, 160, 160, 255), "loading...");
  }
  if (cam.is_holdout()) {
    dl->AddRect(p0, ImVec2(p0.x + cw, p0.y + ch), IM_COL32(240, 150, 30, 255), 0, 0, 3.f);
    dl->AddText(ImVec2(p0.x + 6, p0.y + ch - 20), IM_COL32(240, 150, 30, 255), "HOLDOUT: scoring only");
  }
  char label[64];
  std::snprintf(label, sizeof label, "%s  frame %d", cam.name.c_str(), frame_);
  dl->AddText(ImVec2(p0.x + 6, p0.y + 4), IM_COL32(230, 230, 230, 255), label);

  joint_interaction(cam.name, cam, cap_->camera_from_table(v.camera, frame_), to_screen, to_pixel, hovered);

  // Zoom about the mouse, pan with the right or middle button, double-click to fit.
  const ImGuiIO& io = ImGui::GetIO();
  if (hovered && io.MouseWheel != 0) {
    const Eigen::Vector2d m(io.MousePos.x, io.MousePos.y);
    const Eigen::Vector2d under = to_pixel(m);
    v.zoom = std::clamp(v.zoom * std::pow(1.15, io.MouseWheel), 0.25, 32.0);
    const double s2 = fit * v.zoom;
    v.center = under - (m - mid) / s2;
  }
  if (ImGui::IsItemActive() && (ImGui::IsMouseDragging(1) || ImGui::IsMouseDragging(2))) {
    v.center -= Eigen::Vector2d(io.MouseDelta.x, io.MouseDelta.y) / scale;
  }
  if (hovered && ImGui::IsMouseDoubleClicked(1)) {
    v.zoom = 1;
    v.center = Eigen::Vector2d(0.5 * (cam.width - 1), 0.5 * (cam.height - 1));
  }
  dl->PopClipRect();
}

void Studio::joint_interaction(const std::string& view, const capture::Camera& cam,
                               const Eigen::Matrix4d& camera_from_table,
                               const std::function<Eigen::Vector2d(const Eigen::Vector2d&)>& to_screen,
                               const std::function<Eigen::Vector2d(const Eigen::Vector2d&)>& to_pixel, bool hovered) {
  ImDrawList* dl = ImGui::GetWindowDrawList();
  const capture::Projector proj(cam, camera_from_table);
  const auto project = [&](const Eigen::Vector3d& X, Eigen::Vector2d& s) {
    Eigen::Vector2d uv;
    if (!proj.project(X, uv)) return false;
    s = to_screen(uv);
    return true;
  };
  // A straight bone is curved in a distorted image: draw it in pieces.
  const auto segment = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b, ImU32 col, float thick) {
    const int n = cam.has_distortion() ? 8 : 1;
    Eigen::Vector2d prev = Eigen::Vector2d::Zero();
    bool have = project(a, prev);
    for (int i = 1; i <= n; ++i) {
      Eigen::Vector2d cur = Eigen::Vector2d::Zero();
      const bool ok = project(a + (b - a) * (static_cast<double>(i) / n), cur);
      if (ok && have) dl->AddLine(iv(prev), iv(cur), col, thick);
      prev = cur;
      have = ok;
    }
  };
  // The tracked skeleton (the model's own, posed at this frame) in thin cyan.
  if (show_tracked_skeleton_ && model_ && model_->skinned) {
    const auto& sk = model_->skinned->skeleton;
    const auto M = body::forward_kinematics(sk, model_pose(frame_));
    const auto J = body::joint_positions(sk, M), T = body::tip_positions(sk, M);
    for (size_t b = 0; b < J.size(); ++b) segment(J[b], T[b], IM_COL32(60, 210, 230, 200), 1.5f);
  }
  ScreenJoints& sj = screen_joints_[view];
  sj.pos.clear();
  sj.visible.clear();
  if (editor_.empty() || !show_placed_skeleton_) return;
  const auto J = editor_.joints(), T = editor_.tips();
  const auto& sk = editor_.current().skeleton;
  for (size_t b = 0; b < J.size(); ++b) segment(J[b], T[b], IM_COL32(250, 200, 60, 230), 2.f);
  for (size_t b = 0; b < J.size(); ++b) {
    const int parent = sk.bones[b].parent;
    if (parent >= 0 && (J[b] - T[static_cast<size_t>(parent)]).norm() > 1e-4)
      segment(T[static_cast<size_t>(parent)], J[b], IM_COL32(250, 200, 60, 120), 1.f);
  }
  sj.pos.resize(J.size());
  sj.visible.resize(J.size());
  const ImGuiIO& io = ImGui::GetIO();
  const Eigen::Vector2d mouse(io.MousePos.x, io.MousePos.y);
  int hover_joint = -1;
  double best = 9.0;
  for (size_t b = 0; b < J.size(); ++b) {
    Eigen::Vector2d s = Eigen::Vector2d::Zero();
    sj.visible[b] = project(J[b], s);
    sj.pos[b] = s;
    if (sj.visible[b] && (s - mouse).norm() < best) {
      best = (s - mouse).norm();
      hover_joint = static_cast<int>(b);
    }
  }
  for (size_t b = 0; b < J.size(); ++b) {
    if (!sj.visible[b]) continue;
    const bool sel = static_cast<int>(b) == selected_bone_;
    dl->AddCircleFilled(iv(sj.pos[b]), sel ? 5.5f : 3.5f, sel ? IM_COL32(255, 80, 200, 255) : IM_COL32(255, 235, 120, 255));
    if (hovered && static_cast<int>(b) == hover_joint) dl->AddCircle(iv(sj.pos[b]), 8.f, IM_COL32(255, 255, 255, 220), 16, 1.5f);
  }
  if (selected_bone_ >= 0 && selected_bone_ < static_cast<int>(J.size()) && sj.visible[static_cast<size_t>(selected_bone_)]) {
    const auto& p = sj.pos[static_cast<size_t>(selected_bone_)];
    dl->AddText(ImVec2(static_cast<float>(p.x()) + 8, static_cast<float>(p.y()) - 16), IM_COL32(255, 120, 220, 255),
                sk.bones[static_cast<size_t>(selected_bone_)].name.c_str());
  }
  // Pick and drag: the joint moves in this view's image plane at its depth (other views follow).
  if (drag_.bone < 0 && hovered && ImGui::IsMouseClicked(0) && hover_joint >= 0) {
    selected_bone_ = hover_joint;
    drag_.view = view;
    drag_.bone = hover_joint;
    drag_.grab_offset = sj.pos[static_cast<size_t>(hover_joint)] - mouse;
    drag_.start_point = J[static_cast<size_t>(hover_joint)];
    editor_.begin_drag(hover_joint);
  }
  if (drag_.bone >= 0 && drag_.view == view) {
    if (ImGui::IsMouseDown(0)) {
      const Eigen::Vector2d target_uv = to_pixel(mouse + drag_.grab_offset);
      if (auto X = move_in_image_plane(cam, camera_from_table, drag_.start_point, target_uv))
        editor_.drag_to(*X, move_mode_);
    } else {
      editor_.end_drag();
      ++committed_edits_;
      drag_ = Drag{};
    }
  }
}

}  // namespace tt::ui
