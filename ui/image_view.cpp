// The image views (issue 9, item 2): input image of one camera at the current frame with the
// silhouette comparison overlay, its XOR percentage, zoom and pan, and the skeleton's joints
// that the operator picks and drags in the camera's image plane.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include <glad/gl.h>
#include <imgui.h>
#include <opencv2/core.hpp>

#include "core/pipeline/evaluate.hpp"
#include "core/silhouette/medial_axis.hpp"
#include "core/track/raster.hpp"
#include "ui/damage.hpp"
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

// The model's silhouette in a view at the current frame and pose, by the CPU rasteriser (2 ms
// where the software GL of a headless machine took 20-55 ms per view with its read-back while a
// job used both cores). Every triangle is drawn, so the mesh need not be closed.
void Studio::render_model_silhouette(ImageViewState& v) {
  if (!display_mesh_ || !model_ || posed_vertices_.empty()) {
    v.model_mask.release();
    v.silhouette_key.clear();
    return;
  }
  const std::string key = std::to_string(posed_version_) + "/" + display_mesh_key_ + "/" + std::to_string(frame_);
  if (key == v.silhouette_key) return;
  const auto& cam = cap_->cameras[static_cast<size_t>(v.camera)];
  const geometry::Mesh& base = model_->skinned ? model_->skinned->rest : model_->rigid;
  track::ProjectedMesh projected;
  track::project_vertices(capture::Projector(cam, cap_->camera_from_table(v.camera, frame_)), posed_vertices_, projected);
  track::MaskBuffer out;
  track::rasterise_silhouette(projected, base.triangles, cam.width, cam.height, false, out);
  v.model_mask = out.mask;
  // A new texture rather than new pixels in the old one, which the last frame may still be
  // drawing from (a software GL waits for that frame to finish).
  v.model_texture = GlTexture(v.model_mask);
  v.silhouette_key = key;
}

// The overlay is drawn at the size the image is shown at (at most the camera's): a software GL
// spends most of a frame's fill on it otherwise, and the view shows it no finer.
void Studio::composite(ImageViewState& v, unsigned image_tex, unsigned mask_tex, const std::string& mask_key, int width,
                       int height) {
  const bool has_model = !v.model_mask.empty() && v.model_texture;
  const std::string key = std::to_string(frame_) + "/" + std::to_string(image_tex) + "/" + mask_key + "/" + v.silhouette_key + "/" +
                          std::to_string(width) + "x" + std::to_string(height) + "/" +
                          std::to_string(has_model) + std::to_string(v.overlay.both) + std::to_string(v.overlay.missing) +
                          std::to_string(v.overlay.excess) + std::to_string(v.overlay.alpha);
  if (key == v.composite_key && v.composite_fb) return;
  if (!v.composite_fb || v.composite_fb->width() != width || v.composite_fb->height() != height)
    v.composite_fb = std::make_unique<render::Framebuffer>(width, height, 0);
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
  bind(2, has_model ? v.model_texture.id() : 0, "u_model");
  const auto u = [&](const char* n) { return glGetUniformLocation(overlay_program_, n); };
  glUniform2f(u("u_size"), static_cast<float>(width), static_cast<float>(height));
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
  mark_texture_changed(v.composite_fb->color_texture());
}

void Studio::draw_image_view(ImageViewState& v, float w, float h) {
  const auto& cam = cap_->cameras[static_cast<size_t>(v.camera)];
  const ImageCache::Entry* img = cache_.get(v.camera, frame_, ImageKind::kImage);
  const bool has_masks = cap_->has_masks(v.camera);
  const ImageCache::Entry* cached = has_masks ? cache_.get(v.camera, frame_, ImageKind::kMask) : nullptr;
  const ViewMask mask = view_mask(v, cached);  // a pending edit wins over the file
  render_model_silhouette(v);
  v.shown = img && (!has_masks || mask.texture);
  // XOR of the input and model silhouettes over the image (Eq. 4's per-image term), and Jaccard.
  const std::string xor_key = v.silhouette_key + "/" + std::to_string(frame_) + "/" + mask.key;
  if (xor_key != v.xor_key) {
    v.xor_key = xor_key;
    v.xor_pct = v.jaccard = -1;
  }
  if (v.xor_pct < 0 && mask.pixels && !v.model_mask.empty() && mask.pixels->size() == v.model_mask.size()) {
    cv::Mat in_bin = *mask.pixels >= 128, x;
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
  else if (!has_masks && !mask.texture) ImGui::TextDisabled("no masks");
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
    const auto shown_px = [&](int n) { return std::clamp(static_cast<int>(std::ceil(n * scale)), 16, std::max(16, n)); };
    composite(v, img->texture.id(), mask.texture, mask.key, shown_px(cam.width), shown_px(cam.height));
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

  v.screen_mid = mid;
  v.screen_scale = scale;
  // While painting, the left button paints: joints are drawn but not picked in this view.
  const bool painting = mask_.camera == v.camera;
  if (painting) mask_interaction(v, to_pixel, scale, hovered);
  joint_interaction(cam.name, cam, cap_->camera_from_table(v.camera, frame_), to_screen, to_pixel, hovered && !painting,
                    mask.pixels);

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
                               const std::function<Eigen::Vector2d(const Eigen::Vector2d&)>& to_pixel, bool hovered,
                               const cv::Mat* mask) {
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
  // One handle per joint (wrists, toes and the head top included), named as joints.
  const auto& H = editor_.handles();
  const auto P = editor_.handle_positions();
  sj.pos.resize(H.size());
  sj.visible.resize(H.size());
  const ImGuiIO& io = ImGui::GetIO();
  const Eigen::Vector2d mouse(io.MousePos.x, io.MousePos.y);
  int hover = -1;
  double best = 9.0;
  for (size_t h = 0; h < H.size(); ++h) {
    Eigen::Vector2d s = Eigen::Vector2d::Zero();
    sj.visible[h] = project(P[h], s);
    sj.pos[h] = s;
    if (hovered && sj.visible[h] && (s - mouse).norm() < best) {
      best = (s - mouse).norm();
      hover = static_cast<int>(h);
    }
  }
  const int selected = drag_.handle >= 0 ? drag_.handle : selected_handle();
  for (size_t h = 0; h < H.size(); ++h) {
    if (!sj.visible[h]) continue;
    const bool sel = static_cast<int>(h) == selected;
    const ImVec2 c = iv(sj.pos[h]);
    const ImU32 fill = sel ? IM_COL32(255, 80, 200, 255) : IM_COL32(255, 235, 120, 255);
    const float r = sel ? 5.5f : 4.f;
    if (H[h].tip) {  // a limb's end: a square
      dl->AddRectFilled(ImVec2(c.x - r, c.y - r), ImVec2(c.x + r, c.y + r), fill);
      dl->AddRect(ImVec2(c.x - r, c.y - r), ImVec2(c.x + r, c.y + r), IM_COL32(40, 30, 10, 255));
    } else {
      dl->AddCircleFilled(c, r, fill);
      dl->AddCircle(c, r, IM_COL32(40, 30, 10, 255), 12, 1.f);
    }
    if (static_cast<int>(h) == hover) dl->AddCircle(c, 9.f, IM_COL32(255, 255, 255, 220), 16, 1.5f);
  }
  // Names: the selected and the hovered joint always, the others (when shown) where they do not
  // cover a name already drawn, limb ends first; right of the handle, else left of it.
  std::vector<ImVec4> taken;
  const auto label = [&](size_t h, ImU32 col, bool always) {
    const char* text = H[h].name.c_str();
    const ImVec2 size = ImGui::CalcTextSize(text);
    const float x = static_cast<float>(sj.pos[h].x()), y = static_cast<float>(sj.pos[h].y()) - 0.5f * size.y;
    for (const float left : {x + 8.f, x - 8.f - size.x}) {
      const ImVec4 r(left - 2, y, left + size.x + 2, y + size.y);
      bool free = true;
      for (const auto& t : taken) free = free && (r.z < t.x || r.x > t.z || r.w < t.y || r.y > t.w);
      if (!free && !always) continue;
      taken.push_back(r);
      dl->AddRectFilled(ImVec2(r.x, r.y), ImVec2(r.z, r.w), IM_COL32(0, 0, 0, 160), 3.f);
      dl->AddText(ImVec2(left, y), col, text);
      return;
    }
  };
  if (selected >= 0 && selected < static_cast<int>(H.size()) && sj.visible[static_cast<size_t>(selected)])
    label(static_cast<size_t>(selected), IM_COL32(255, 120, 220, 255), true);
  if (hover >= 0 && hover != selected) label(static_cast<size_t>(hover), IM_COL32(255, 255, 255, 255), true);
  if (show_joint_names_)
    for (const bool tips : {true, false})
      for (size_t h = 0; h < H.size(); ++h)
        if (sj.visible[h] && H[h].tip == tips && static_cast<int>(h) != selected && static_cast<int>(h) != hover)
          label(h, IM_COL32(235, 225, 190, 230), false);
  // Pick and drag: the joint moves in this view's image plane at its depth (other views follow).
  if (drag_.handle < 0 && hovered && ImGui::IsMouseClicked(0) && hover >= 0) {
    selected_joint_ = H[static_cast<size_t>(hover)].name;
    selected_bone_ = H[static_cast<size_t>(hover)].bone;
    drag_.view = view;
    drag_.handle = hover;
    drag_.grab_offset = sj.pos[static_cast<size_t>(hover)] - mouse;
    drag_.start_point = P[static_cast<size_t>(hover)];
    editor_.begin_drag(hover);
  }
  if (drag_.handle >= 0 && drag_.view == view) {
    const Eigen::Vector2d target_uv = to_pixel(mouse + drag_.grab_offset);
    if (ImGui::IsMouseDown(0)) {
      if (auto X = move_in_image_plane(cam, camera_from_table, drag_.start_point, target_uv)) editor_.drag_to(*X, move_mode_);
    } else {
      // Released: on the silhouette's medial axis when snapping (camera views only).
      if (snap_to_silhouette_ && mask) {
        // Within 40 screen pixels of where it was dropped, whatever the zoom.
        const double reach_px = 40.0 * (to_pixel(mouse + Eigen::Vector2d(1, 0)) - to_pixel(mouse)).norm();
        if (auto snapped = snap_point(view, *mask, target_uv, reach_px)) {
          if (auto X = move_in_image_plane(cam, camera_from_table, drag_.start_point, *snapped)) {
            editor_.drag_to(*X, move_mode_);
            char m[160];
            std::snprintf(m, sizeof m, "%s snapped to the medial axis of %s's silhouette (%.1f px)", editor_.drag_handle().name.c_str(),
                          view.c_str(), (*snapped - target_uv).norm());
            message(m);
          }
        } else {
          message(editor_.drag_handle().name + ": no silhouette's medial axis near, not snapped");
        }
      }
      editor_.end_drag();
      ++committed_edits_;
      drag_ = Drag{};
    }
  }
}

std::optional<Eigen::Vector2d> Studio::snap_point(const std::string& view, const cv::Mat& mask, const Eigen::Vector2d& uv,
                                                  double reach_px) {
  const std::string key = view + "/" + std::to_string(frame_) + "/" + std::to_string(reinterpret_cast<uintptr_t>(mask.data));
  if (key != medial_axis_key_) {
    medial_axis_ = silhouette::medial_axis(mask);
    medial_axis_key_ = key;
  }
  return silhouette::nearest_axis_point(medial_axis_, uv, reach_px);
}

}  // namespace tt::ui
