// The 3D viewport (issue 9, item 4): the model posed at the current frame (shaded, textured,
// coloured by the selected bone's weights or by distance to ground truth) rendered by the core
// CameraRenderer through an orbit camera into a framebuffer shown as an ImGui image; the
// turntable disc, the cameras as frusta and the skeleton drawn over it.
#include <algorithm>
#include <cmath>
#include <future>

#include <Eigen/Dense>
#include <glad/gl.h>
#include <imgui.h>

#include "core/geometry/ply_io.hpp"
#include "core/pipeline/evaluate.hpp"
#include "core/body/joint_handles.hpp"
#include "ui/damage.hpp"
#include "ui/plot_widget.hpp"
#include "ui/studio.hpp"

namespace tt::ui {

namespace {

ImVec2 iv(const Eigen::Vector2d& p) { return ImVec2(static_cast<float>(p.x()), static_cast<float>(p.y())); }

// Distances to the ground truth at or above this are drawn red (the colour bar says ">= 50 mm").
constexpr float kDistanceRedM = 0.05f;

}  // namespace

void Studio::rebuild_display_mesh() {
  const geometry::Mesh& base = model_->skinned ? model_->skinned->rest : model_->rigid;
  const bool weights = shading_ == Shading::kBoneWeights && model_->skinned && selected_bone_ >= 0;
  const bool distance = shading_ == Shading::kDistanceToGt && !gt_distance_.empty() &&
                        gt_distance_.size() == base.vertices.size();
  std::string key = std::to_string(reinterpret_cast<uintptr_t>(model_.get()));
  if (weights) key.append("/w").append(std::to_string(selected_bone_));
  else if (distance) key.append("/d").append(gt_distance_key_);
  else key.append("/s");
  if (key == display_mesh_key_ && display_mesh_) return;
  posed_vertices_ = base.vertices;
  geometry::Mesh m = base;
  if (weights) {
    m.colors.resize(m.vertices.size());
    for (size_t k = 0; k < m.vertices.size(); ++k) m.colors[k] = colour_ramp(model_->skinned->weights.of(k, selected_bone_));
  } else if (distance) {
    m.colors.resize(m.vertices.size());
    for (size_t k = 0; k < m.vertices.size(); ++k) m.colors[k] = colour_ramp(gt_distance_[k] / kDistanceRedM);
  } else if (m.colors.size() != m.vertices.size()) {
    m.colors.assign(m.vertices.size(), {200, 196, 188});
  }
  display_mesh_ = std::make_unique<render::GpuMesh>(m);
  display_mesh_key_ = key;
  display_colours_ = weights ? Shading::kBoneWeights : distance ? Shading::kDistanceToGt : Shading::kShaded;
  posed_key_.clear();  // positions must be set again
  ++posed_version_;
  if (!model_->texture.empty() && !model_texture_) model_texture_ = std::make_unique<render::Texture>(model_->texture);
}

// The colour bar of a false-colour shading (bone weights, distance to ground truth) in the 3D
// view's top right corner (`top_right`), when the model is drawn with it.
void Studio::draw_shading_legend(ImDrawList* dl, ImVec2 top_right) {
  shown_legend_.clear();
  if (!model_ || !display_mesh_) return;
  ColourBar bar;
  if (display_colours_ == Shading::kBoneWeights && model_->skinned && selected_bone_ >= 0 &&
      selected_bone_ < model_->skinned->skeleton.bone_count()) {
    const std::string& bone = model_->skinned->skeleton.bones[static_cast<size_t>(selected_bone_)].name;
    char title[200];
    std::snprintf(title, sizeof title, "skinning weight of bone\n%s (%s)", bone.c_str(), body::segment_name(bone).c_str());
    bar.title = title;
  } else if (display_colours_ == Shading::kDistanceToGt) {
    bar = ColourBar{"distance to ground truth\n(model vertex to true surface)", "mm", 0, 1000 * kDistanceRedM, true};
  } else {
    return;
  }
  const ImVec2 size = colour_bar_size(bar);
  draw_colour_bar(dl, ImVec2(top_right.x - size.x, top_right.y), size, bar);
  const AxisTicks t = nice_ticks(bar.lo, bar.hi, 6, false);
  char what[320];
  std::snprintf(what, sizeof what, "%s [%s..%s%s%s]", bar.title.c_str(), tick_label(bar.lo, t).c_str(), tick_label(bar.hi, t).c_str(),
                bar.unit.empty() ? "" : " ", bar.unit.c_str());
  shown_legend_ = what;
}

void Studio::render_viewport(int w, int h) {
  if (!viewport_fb_ || viewport_fb_->width() != w || viewport_fb_->height() != h)
    viewport_fb_ = std::make_unique<render::Framebuffer>(w, h, 0);
  const capture::Camera vc = orbit_.camera(w, h);
  char key[256];
  std::snprintf(key, sizeof key, "%d %d %.5f %.5f %.5f %.5f %.5f %.5f %lu %d %d %p", w, h, orbit_.yaw_deg,
                orbit_.pitch_deg, orbit_.distance_m, orbit_.target.x(), orbit_.target.y(), orbit_.target.z(),
                posed_version_, frame_, static_cast<int>(shading_), static_cast<const void*>(display_mesh_.get()));
  if (viewport_key_ == key) return;
  viewport_key_ = key;
  mark_texture_changed(viewport_fb_->color_texture());
  viewport_fb_->clear(0.16f, 0.17f, 0.19f, 1.f);
  if (display_mesh_) {
    const bool tex = shading_ == Shading::kTextured && model_texture_ && model_ &&
                     (model_->skinned ? model_->skinned->rest.uvs.size() : model_->rigid.uvs.size()) > 0;
    renderer_->draw(*display_mesh_, vc, vc.world_to_camera * world_from_table(frame_),
                    tex ? render::ShadeMode::kShadedTexture : render::ShadeMode::kShadedColor,
                    tex ? model_texture_.get() : nullptr, 0.05f, 100.f);
  }
}

void Studio::draw_viewport(float w, float h) {
  (void)w;
  (void)h;
  // Toolbar.
  const char* modes[] = {"shaded", "textured", "bone weights", "distance to ground truth"};
  int mode = static_cast<int>(shading_);
  ImGui::SetNextItemWidth(170);
  if (ImGui::Combo("##shading", &mode, modes, 4)) shading_ = static_cast<Shading>(mode);
  ImGui::SameLine();
  ImGui::Checkbox("skeleton", &show_placed_skeleton_);
  ImGui::SameLine();
  ImGui::Checkbox("tracked", &show_tracked_skeleton_);
  ImGui::SameLine();
  if (model_) ImGui::TextDisabled("model: %s", model_->source.c_str());
  else ImGui::TextDisabled("no model yet (run the initial hull)");
  if (shading_ == Shading::kBoneWeights && selected_bone_ < 0) {
    ImGui::SameLine();
    ImGui::TextDisabled("- select a joint");
  }
  // Distance to ground truth: the core's point-to-surface distances from each posed model vertex
  // to the ground-truth mesh of this frame, computed off the UI thread.
  auto& pending = gt_pending_;
  if (shading_ == Shading::kDistanceToGt && model_ && cap_ && cap_->has_ground_truth()) {
    const std::string want = std::to_string(reinterpret_cast<uintptr_t>(model_.get())) + "/" + std::to_string(frame_);
    if (pending.valid() && pending.wait_for(std::chrono::seconds(0)) == std::future_status::ready) {
      auto [k, d] = pending.get();
      gt_distance_ = std::move(d);
      gt_distance_key_ = k;
    }
    if (gt_distance_key_ != want && !pending.valid()) {
      char name[32];
      std::snprintf(name, sizeof name, "mesh_%04d.ply", frame_);
      const fs::path gt_file = cap_->root / "ground_truth" / name;
      const auto model = model_;
      const Eigen::VectorXd theta = model_pose(frame_);
      pending = std::async(std::launch::async, [gt_file, model, theta, want]() {
        std::vector<float> d;
        try {
          if (!fs::exists(gt_file)) return std::pair{want, d};
          const geometry::Mesh gt = geometry::read_ply(gt_file);
          const geometry::Mesh posed = model->skinned ? body::pose_mesh(*model->skinned, theta) : model->rigid;
          geometry::surface_distance(posed, gt, &d);
        } catch (const std::exception&) {
          d.clear();
        }
        return std::pair{want, d};
      });
    }
    if (gt_distance_key_ != want) {
      ImGui::SameLine();
      ImGui::TextDisabled("computing distances...");
    }
  }

  const ImVec2 p0 = ImGui::GetCursorScreenPos();
  const ImVec2 avail = ImGui::GetContentRegionAvail();
  const int cw = std::max(16, static_cast<int>(avail.x)), ch = std::max(16, static_cast<int>(avail.y));
  ImGui::InvisibleButton("viewport", ImVec2(static_cast<float>(cw), static_cast<float>(ch)),
                         ImGuiButtonFlags_MouseButtonLeft | ImGuiButtonFlags_MouseButtonRight |
                             ImGuiButtonFlags_MouseButtonMiddle);
  const bool hovered = ImGui::IsItemHovered(), active = ImGui::IsItemActive();
  render_viewport(cw, ch);
  ImDrawList* dl = ImGui::GetWindowDrawList();
  dl->PushClipRect(p0, ImVec2(p0.x + static_cast<float>(cw), p0.y + static_cast<float>(ch)), true);
  dl->AddImage(reinterpret_cast<ImTextureID>(static_cast<intptr_t>(viewport_fb_->color_texture())), p0,
               ImVec2(p0.x + static_cast<float>(cw), p0.y + static_cast<float>(ch)));
  const capture::Camera vc = orbit_.camera(cw, ch);
  const Eigen::Vector2d origin(p0.x, p0.y);
  const auto to_screen = [=](const Eigen::Vector2d& uv) -> Eigen::Vector2d { return origin + uv + Eigen::Vector2d(0.5, 0.5); };
  const auto to_pixel = [=](const Eigen::Vector2d& s) -> Eigen::Vector2d { return s - origin - Eigen::Vector2d(0.5, 0.5); };
  const Eigen::Matrix4d view_from_world = vc.world_to_camera;
  // World-frame line with near clipping.
  const auto line = [&](const Eigen::Vector3d& a_w, const Eigen::Vector3d& b_w, ImU32 col, float thick) {
    Eigen::Vector3d a = (view_from_world * a_w.homogeneous()).head<3>(), b = (view_from_world * b_w.homogeneous()).head<3>();
    if (!clip_near(a, b, 0.05)) return;
    Eigen::Vector2d ua, ub;
    capture::project_camera_point(vc, a, ua);
    capture::project_camera_point(vc, b, ub);
    dl->AddLine(iv(to_screen(ua)), iv(to_screen(ub)), col, thick);
  };
  if (cap_) {
    // The turntable disc (table frame z = 0) with spokes that show its rotation at this frame.
    const Eigen::Matrix4d W = world_from_table(frame_);
    const double r = 0.5;
    const int n = 64;
    for (int i = 0; i < n; ++i) {
      const double a0 = 2 * M_PI * i / n, a1 = 2 * M_PI * (i + 1) / n;
      line((W * Eigen::Vector4d(r * std::cos(a0), r * std::sin(a0), 0, 1)).head<3>(),
           (W * Eigen::Vector4d(r * std::cos(a1), r * std::sin(a1), 0, 1)).head<3>(), IM_COL32(150, 150, 160, 255), 1.5f);
    }
    for (int i = 0; i < 8; ++i) {
      const double a = 2 * M_PI * i / 8;
      line((W * Eigen::Vector4d(0, 0, 0, 1)).head<3>(), (W * Eigen::Vector4d(r * std::cos(a), r * std::sin(a), 0, 1)).head<3>(),
           i == 0 ? IM_COL32(230, 90, 80, 255) : IM_COL32(110, 110, 120, 200), i == 0 ? 2.f : 1.f);
    }
    // Cameras as frusta (world frame), the holdout in orange.
    for (const auto& c : cap_->cameras) {
      const Eigen::Matrix4d cam_to_world = c.world_to_camera.inverse();
      const double d = 0.35;
      const Eigen::Vector3d o = c.center_world();
      Eigen::Vector3d corner[4];
      const double us[4] = {0, static_cast<double>(c.width - 1), static_cast<double>(c.width - 1), 0};
      const double vs[4] = {0, 0, static_cast<double>(c.height - 1), static_cast<double>(c.height - 1)};
      for (int k = 0; k < 4; ++k)
        corner[k] = (cam_to_world * unproject_at_depth(c, Eigen::Vector2d(us[k], vs[k]), d).homogeneous()).head<3>();
      const ImU32 col = c.is_holdout() ? IM_COL32(240, 150, 30, 255) : IM_COL32(120, 200, 255, 255);
      for (int k = 0; k < 4; ++k) {
        line(o, corner[k], col, 1.2f);
        line(corner[k], corner[(k + 1) % 4], col, 1.2f);
      }
      line(corner[0], corner[1], col, 2.5f);  // the image's top edge
      Eigen::Vector3d oc = (view_from_world * o.homogeneous()).head<3>();
      Eigen::Vector2d uv;
      if (oc.z() > 0.05 && capture::project_camera_point(vc, oc, uv))
        dl->AddText(iv(to_screen(uv) + Eigen::Vector2d(4, -14)), col, c.name.c_str());
    }
    joint_interaction("3d", vc, view_from_world * W, to_screen, to_pixel, hovered);
  }
  // Orbit (left drag off a joint), pan (right/middle drag), zoom (wheel).
  const ImGuiIO& io = ImGui::GetIO();
  if (active && drag_.handle < 0) {
    if (ImGui::IsMouseDragging(0, 1.f)) orbit_.orbit(io.MouseDelta.x, io.MouseDelta.y);
    if (ImGui::IsMouseDragging(1, 1.f) || ImGui::IsMouseDragging(2, 1.f)) orbit_.pan(io.MouseDelta.x, io.MouseDelta.y, ch);
  }
  if (hovered && io.MouseWheel != 0) orbit_.zoom(io.MouseWheel);
  draw_shading_legend(dl, ImVec2(p0.x + static_cast<float>(cw) - 8, p0.y + 8));
  dl->AddText(ImVec2(p0.x + 6, p0.y + static_cast<float>(ch) - 18), IM_COL32(170, 170, 170, 255),
              "left: orbit / drag joint   right: pan   wheel: zoom");
  dl->PopClipRect();
}

}  // namespace tt::ui
