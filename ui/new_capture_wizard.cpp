#include "ui/new_capture_wizard.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <imgui.h>

#include "core/util/error.hpp"

namespace tt::ui {

namespace {

/// A text field over a std::string (by default 60% of the row, its label after it).
bool input_text(const char* label, std::string& s, float width = 0) {
  char buf[1024];
  std::snprintf(buf, sizeof buf, "%s", s.c_str());
  ImGui::SetNextItemWidth(width != 0 ? width : ImGui::GetContentRegionAvail().x * 0.6f);
  if (!ImGui::InputText(label, buf, sizeof buf)) return false;
  s = buf;
  return true;
}

/// The texture fitted into a box of max_w x max_h, keeping its aspect.
void show_texture(const GlTexture& t, float max_w, float max_h) {
  if (!t) return;
  const float s = std::min(max_w / static_cast<float>(t.width()), max_h / static_cast<float>(t.height()));
  ImGui::Image(reinterpret_cast<ImTextureID>(static_cast<intptr_t>(t.id())),
               ImVec2(s * static_cast<float>(t.width()), s * static_cast<float>(t.height())));
}

double angle_deg_of(const Eigen::Matrix4d& table_to_world) {
  return std::atan2(table_to_world(1, 0), table_to_world(0, 0)) * 180.0 / M_PI;
}

}  // namespace

const char* NewCaptureWizard::page_name(int p) {
  static const char* names[] = {"Streams", "Calibration", "Frames and preview", "Write"};
  return names[std::clamp(p, 0, 3)];
}

void NewCaptureWizard::open() {
  if (busy()) return;
  draft_ = NewCaptureDraft();
  runner_.reset();
  visible_ = true;
  page_ = kStreams;
  pending_.clear();
  error_.clear();
  written_.reset();
  stream_tex_.clear();
  board_tex_.clear();
  preview_tex_.clear();
}

void NewCaptureWizard::set_page(int p) { page_ = std::clamp(p, 0, 3); }

bool NewCaptureWizard::run(const std::string& step, int arg, std::string* error) {
  const auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  if (busy()) return fail("new capture: a step is running (" + runner_.status().name + ")");
  NewCaptureDraft* d = &draft_;
  JobFn fn;
  if (step == "inspect") fn = [d](const JobContext& ctx) { d->inspect_streams(ctx); };
  else if (step == "calibrate_intrinsics") {
    if (arg < 0 || arg >= static_cast<int>(draft_.cameras.size())) return fail("new capture: no camera " + std::to_string(arg));
    fn = [d, arg](const JobContext& ctx) { d->calibrate_intrinsics(static_cast<size_t>(arg), ctx); };
  } else if (step == "calibrate_stereo") {
    if (arg < 1 || arg >= static_cast<int>(draft_.cameras.size())) return fail("new capture: no camera " + std::to_string(arg) + " to pair with the first");
    fn = [d, arg](const JobContext& ctx) { d->calibrate_stereo(static_cast<size_t>(arg), ctx); };
  } else if (step == "calibrate_turntable") fn = [d](const JobContext& ctx) { d->calibrate_turntable(ctx); };
  else if (step == "assemble") fn = [d](const JobContext&) { d->assemble(); };
  else if (step == "preview") fn = [d, arg](const JobContext& ctx) { d->preview(arg, ctx); };
  else if (step == "write") fn = [d](const JobContext& ctx) { d->write(ctx); };
  else if (step == "table_angles") fn = [d](const JobContext& ctx) { d->find_by_table(ctx); };
  else return fail("new capture: unknown step '" + step + "'");
  if (step != "preview" && step != "write" && !rig_from_file_) rig_from_file_ = !draft_.rig_file.empty();
  error_.clear();
  pending_ = step;
  runner_.start("new capture: " + step, std::move(fn));
  return true;
}

// Once a step has ended: its images become textures, its error is shown, a write opens the capture.
void NewCaptureWizard::take_results() {
  if (pending_.empty() || busy()) return;
  const JobStatus st = runner_.status();
  const std::string step = std::exchange(pending_, std::string());
  if (st.state == JobState::kFailed || st.state == JobState::kCancelled) {
    error_ = step + ": " + (st.error.empty() ? job_state_name(st.state) : st.error);
    return;
  }
  const auto& cams = draft_.cameras;
  if (step == "inspect") {
    stream_tex_.clear();
    for (const auto& c : cams) stream_tex_.emplace_back(c.first_image);
  } else if (step == "calibrate_intrinsics") {
    board_tex_.resize(cams.size());
    board_view_.resize(cams.size(), 0);
  } else if (step == "preview") {
    preview_tex_.clear();
    for (const auto& p : draft_.previews()) preview_tex_.emplace_back(p.overlay);
    preview_frame_ = draft_.preview_frame();
  } else if (step == "write") {
    written_ = fs::path(draft_.out);
    visible_ = false;
  }
}

std::optional<fs::path> NewCaptureWizard::draw() {
  take_results();
  if (written_) return std::exchange(written_, std::nullopt);
  if (!visible_) return std::nullopt;
  const ImVec2 ds = ImGui::GetIO().DisplaySize;
  ImGui::SetNextWindowPos(ImVec2(ds.x * 0.06f, ds.y * 0.06f), ImGuiCond_Appearing);
  ImGui::SetNextWindowSize(ImVec2(ds.x * 0.88f, ds.y * 0.88f), ImGuiCond_Appearing);
  bool open = true;
  ImGui::Begin("New capture", &open, ImGuiWindowFlags_NoCollapse | ImGuiWindowFlags_NoSavedSettings);
  for (int p = 0; p < 4; ++p) {
    if (p) ImGui::SameLine();
    if (ImGui::RadioButton(page_name(p), page_ == p)) page_ = p;
  }
  ImGui::Separator();
  draw_status();
  ImGui::BeginDisabled(busy());
  ImGui::BeginChild("page", ImVec2(0, -ImGui::GetFrameHeightWithSpacing() * 1.5f));
  if (!busy()) {  // the worker owns the draft while a step runs
    if (page_ == kStreams) draw_streams();
    else if (page_ == kCalibration) draw_calibration();
    else if (page_ == kFrames) draw_frames();
    else draw_write();
  }
  ImGui::EndChild();
  if (page_ > 0 && ImGui::Button("< Back")) --page_;
  if (page_ < 3) {
    ImGui::SameLine();
    if (ImGui::Button("Next >")) ++page_;
  }
  ImGui::EndDisabled();
  ImGui::End();
  if (!open && !busy()) visible_ = false;
  return std::nullopt;
}

void NewCaptureWizard::draw_status() {
  if (busy()) {
    const JobStatus st = runner_.status();
    ImGui::ProgressBar(static_cast<float>(st.fraction), ImVec2(-120, 0), (st.name + "  " + st.message).c_str());
    ImGui::SameLine();
    if (ImGui::Button("Cancel")) runner_.cancel();
  } else if (!error_.empty()) {
    ImGui::TextColored(ImVec4(1, 0.45f, 0.4f, 1), "%s", error_.c_str());
  }
}

void NewCaptureWizard::button_step(const char* label, const std::string& step, int arg) {
  if (ImGui::Button(label)) run(step, arg, &error_);
}

void NewCaptureWizard::draw_streams() {
  ImGui::TextWrapped("One video file or folder of numbered photos per camera. The first camera is the one the turntable "
                     "calibration sees; a holdout camera only judges the result.");
  auto& cams = draft_.cameras;
  if (ImGui::BeginTable("streams", 5, ImGuiTableFlags_Borders | ImGuiTableFlags_SizingStretchProp)) {
    for (const char* h : {"camera", "role", "video file or photo folder", "offset", "stream"}) ImGui::TableSetupColumn(h);
    ImGui::TableHeadersRow();
    for (size_t i = 0; i < cams.size(); ++i) {
      auto& c = cams[i];
      ImGui::PushID(static_cast<int>(i));
      ImGui::TableNextColumn();
      input_text("##name", c.name, -1);
      ImGui::TableNextColumn();
      ImGui::Checkbox("holdout", &c.holdout);
      ImGui::TableNextColumn();
      input_text("##stream", c.stream, -1);
      ImGui::TableNextColumn();
      ImGui::SetNextItemWidth(-1);
      ImGui::InputInt("##offset", &c.offset);
      ImGui::TableNextColumn();
      if (c.stream_frames > 0)
        ImGui::Text("%d frames%s, %dx%d", c.stream_frames, c.fps > 0 ? (", " + std::to_string(static_cast<int>(c.fps)) + " fps").c_str() : "",
                    c.stream_size.width, c.stream_size.height);
      ImGui::PopID();
    }
    ImGui::EndTable();
  }
  if (ImGui::Button("+ camera")) {
    char name[16];
    std::snprintf(name, sizeof name, "C%zu", cams.size() + 1);
    cams.emplace_back();
    cams.back().name.assign(name);
  }
  ImGui::SameLine();
  if (cams.size() > 1 && ImGui::Button("- last camera")) cams.pop_back();
  ImGui::SameLine();
  button_step("Inspect streams", "inspect");
  const float w = ImGui::GetContentRegionAvail().x / static_cast<float>(std::max<size_t>(1, stream_tex_.size())) - 8;
  for (size_t i = 0; i < stream_tex_.size(); ++i) {
    if (i) ImGui::SameLine();
    show_texture(stream_tex_[i], w, ImGui::GetContentRegionAvail().y - 8);
  }
}

void NewCaptureWizard::draw_calibration() {
  if (ImGui::RadioButton("A rig file (capture.json of the cameras and table poses)", rig_from_file_)) rig_from_file_ = true;
  ImGui::SameLine();
  if (ImGui::RadioButton("Calibrations: run here on board pictures, or load files", !rig_from_file_)) rig_from_file_ = false;
  if (rig_from_file_) {
    input_text("rig file", draft_.rig_file);
  } else {
    draft_.rig_file.clear();
    ImGui::Checkbox("ChArUco", &draft_.charuco);
    ImGui::SameLine();
    input_text("board (inner corners, or ChArUco squares)", draft_.board, 80);
    ImGui::SameLine();
    ImGui::SetNextItemWidth(100);
    ImGui::InputDouble("square (m)", &draft_.square_m, 0, 0, "%.4f");
    for (size_t i = 0; i < draft_.cameras.size(); ++i) draw_camera_calibration(i);
    draw_turntable();
  }
  button_step("Assemble the rig", "assemble");
  if (const auto& rig = draft_.rig()) {
    ImGui::SameLine();
    ImGui::Text("%zu cameras, %zu table poses", rig->cameras.size(), rig->frames.size());
  }
}

// A camera's pose from the first one's: a stereo file, or a stereo calibration run here on board
// pictures both cameras took at the same moments, with its RMS, baseline and pairs.
void NewCaptureWizard::draw_stereo(size_t i) {
  auto& c = draft_.cameras[i];
  const std::string& first = draft_.cameras[0].name;
  input_text(("pose from " + first + " (stereo file)").c_str(), c.stereo);
  input_text(("or board pictures of " + c.name + " (folder)").c_str(), c.stereo_images);
  input_text(("and " + first + "'s of the same moments (folder)").c_str(), c.stereo_first_images);
  ImGui::SameLine();
  button_step("Calibrate stereo", "calibrate_stereo", static_cast<int>(i));
  if (!c.stereo_calibrated) return;
  const auto& r = *c.stereo_calibrated;
  int used = 0;
  std::string skipped;
  for (const auto& v : r.pairs) {
    used += v.used;
    if (!v.used) skipped += "  " + fs::path(v.name).filename().string() + ": " + v.why;
  }
  ImGui::Text("stereo from %s: RMS %.3f px, baseline %.4f m, %d of %zu pairs used", first.c_str(), r.rms, r.baseline_m, used,
              r.pairs.size());
  if (!skipped.empty()) ImGui::TextWrapped("skipped:%s", skipped.c_str());
}

void NewCaptureWizard::draw_camera_calibration(size_t i) {
  auto& c = draft_.cameras[i];
  ImGui::PushID(static_cast<int>(i));
  if (ImGui::CollapsingHeader(("camera " + c.name).c_str(), ImGuiTreeNodeFlags_DefaultOpen)) {
    input_text("intrinsics file", c.intrinsics);
    input_text("or board pictures (folder)", c.board_images);
    ImGui::SameLine();
    button_step("Calibrate", "calibrate_intrinsics", static_cast<int>(i));
    if (i > 0) draw_stereo(i);
    if (c.calibrated) {
      const auto& r = *c.calibrated;
      int used = 0;
      for (const auto& v : r.views) used += v.used;
      ImGui::Text("RMS reprojection error %.3f px, %d of %zu views used; fx %.1f fy %.1f cx %.1f cy %.1f", r.camera.rms, used,
                  r.views.size(), r.camera.K.at<double>(0, 0), r.camera.K.at<double>(1, 1), r.camera.K.at<double>(0, 2),
                  r.camera.K.at<double>(1, 2));
      if (board_view_.size() <= i) board_view_.resize(i + 1, 0), board_tex_.resize(i + 1);
      int& k = board_view_[i];
      ImGui::BeginChild("views", ImVec2(ImGui::GetContentRegionAvail().x * 0.45f, 200), true);
      for (size_t v = 0; v < r.views.size(); ++v) {
        const auto& vr = r.views[v];
        const std::string line = fs::path(vr.name).filename().string() + (vr.used ? "  " + std::to_string(vr.rms_px).substr(0, 5) + " px" : "  skipped: " + vr.why);
        if (ImGui::Selectable(line.c_str(), k == static_cast<int>(v))) k = static_cast<int>(v), board_tex_[i] = GlTexture();
      }
      ImGui::EndChild();
      ImGui::SameLine();
      if (!board_tex_[i] && k < static_cast<int>(c.board_views.size())) board_tex_[i].upload(c.board_views[static_cast<size_t>(k)]);
      show_texture(board_tex_[i], ImGui::GetContentRegionAvail().x, 200);
    }
  }
  ImGui::PopID();
}

void NewCaptureWizard::draw_turntable() {
  if (!ImGui::CollapsingHeader("turntable (seen by the first camera)", ImGuiTreeNodeFlags_DefaultOpen)) return;
  input_text("turntable file", draft_.turntable_file);
  input_text("or pictures of a board on the table, one per frame (folder)", draft_.turntable_images);
  ImGui::SetNextItemWidth(100);
  ImGui::InputDouble("board thickness (m)", &draft_.board_thickness_m, 0, 0, "%.4f");
  ImGui::SameLine();
  ImGui::Checkbox("constant step", &draft_.constant_step);
  ImGui::SameLine();
  button_step("Calibrate the turntable", "calibrate_turntable");
  if (const auto& t = draft_.turntable()) {
    ImGui::Text("%zu frames, mean step %.3f deg, axis %.2f deg from the board's normal", t->frames.size(), t->step_deg, t->tilt_deg);
    if (ImGui::BeginTable("table", 4, ImGuiTableFlags_Borders | ImGuiTableFlags_ScrollY, ImVec2(0, 160))) {
      for (const char* h : {"frame", "angle (deg)", "board pose (px)", "through the table motion (px)"}) ImGui::TableSetupColumn(h);
      ImGui::TableHeadersRow();
      for (size_t f = 0; f < t->frames.size(); ++f) {
        ImGui::TableNextColumn();
        ImGui::Text("%zu", f);
        ImGui::TableNextColumn();
        ImGui::Text("%.3f", t->frames[f].angle_deg);
        ImGui::TableNextColumn();
        ImGui::Text("%.3f", t->frames[f].pnp_rms_px);
        ImGui::TableNextColumn();
        ImGui::Text("%.3f", t->frames[f].model_rms_px);
      }
      ImGui::EndTable();
    }
  }
}

void NewCaptureWizard::draw_frames() {
  auto& s = draft_.selection;
  bool changed = false;
  ImGui::SetNextItemWidth(100);
  changed |= ImGui::InputInt("first frame", &s.first);
  ImGui::SameLine();
  ImGui::SetNextItemWidth(100);
  changed |= ImGui::InputInt("every K-th frame (0: spread)", &s.every);
  ImGui::SameLine();
  ImGui::SetNextItemWidth(100);
  changed |= ImGui::InputDouble("or every S seconds", &s.every_s, 0, 0, "%.3f");
  ImGui::SetNextItemWidth(100);
  changed |= ImGui::InputInt("frames (0: the rig's)", &s.count);
  ImGui::SameLine();
  ImGui::SetNextItemWidth(100);
  changed |= ImGui::InputDouble("constant step (deg; 0: the rig's poses)", &draft_.step_deg, 0, 0, "%.3f");
  // The board on the table (its pattern as on the calibration page): offsets and frames by angle.
  ImGui::SetNextItemWidth(100);
  changed |= ImGui::InputDouble("or every D deg of table turn (a board on the table)", &draft_.every_deg, 0, 0, "%.2f");
  ImGui::SameLine();
  ImGui::Checkbox("sync the streams by the table", &draft_.sync_by_table);
  ImGui::SameLine();
  button_step("Read the board", "table_angles");
  for (const auto& line : draft_.table_notes()) ImGui::TextUnformatted(line.c_str());
  s.first = std::max(0, s.first), s.every = std::max(0, s.every), s.count = std::max(0, s.count);
  draft_.every_deg = std::max(0.0, draft_.every_deg);
  if (changed) draft_.clear_table_frames();
  try {
    const auto keep = draft_.kept_frames();
    if (keep.empty()) ImGui::TextDisabled("Inspect the streams and assemble the rig to see the frames kept.");
    else ImGui::Text("%zu frames kept: stream frames %d, %d, ... %d", keep.size(), keep[0], keep.size() > 1 ? keep[1] : keep[0], keep.back());
  } catch (const InputError& e) {
    ImGui::TextColored(ImVec4(1, 0.45f, 0.4f, 1), "%s", e.what());
  }
  draw_top_view();
  ImGui::SameLine();
  ImGui::BeginGroup();
  ImGui::SetNextItemWidth(200);
  ImGui::SliderInt("frame", &preview_frame_, 0, std::max(0, static_cast<int>(draft_.kept_frames().size()) - 1));
  ImGui::SameLine();
  button_step("Preview the segmentation", "preview", preview_frame_);
  const auto& pv = draft_.previews();
  const float w = ImGui::GetContentRegionAvail().x / static_cast<float>(std::max<size_t>(1, pv.size())) - 8;
  for (size_t i = 0; i < pv.size() && i < preview_tex_.size(); ++i) {
    if (i) ImGui::SameLine();
    ImGui::BeginGroup();
    show_texture(preview_tex_[i], w, ImGui::GetContentRegionAvail().y - 40);
    if (pv[i].error.empty()) ImGui::Text("%s: %.1f%% subject (%s)", draft_.cameras[i].name.c_str(), 100 * pv[i].coverage, pv[i].source.c_str());
    else ImGui::TextColored(ImVec4(1, 0.45f, 0.4f, 1), "%s", pv[i].error.c_str());
    ImGui::EndGroup();
  }
  ImGui::EndGroup();
}

// The table seen from above: its outline, each camera's position and direction at frame 0, and
// the table's angle at every frame as ticks on the rim.
void NewCaptureWizard::draw_top_view() {
  const float side = std::min(320.f, ImGui::GetContentRegionAvail().y - 8);
  const ImVec2 p0 = ImGui::GetCursorScreenPos();
  ImGui::Dummy(ImVec2(side, side));
  const auto& rig = draft_.rig();
  if (!rig) return;
  double reach = 0.5;
  for (const auto& c : rig->cameras) reach = std::max(reach, c.center_world().head<2>().norm());
  const float scale = static_cast<float>(0.45 * side / reach);
  const ImVec2 mid(p0.x + side / 2, p0.y + side / 2);
  const auto at = [&](double x, double y) { return ImVec2(mid.x + scale * static_cast<float>(x), mid.y - scale * static_cast<float>(y)); };
  ImDrawList* dl = ImGui::GetWindowDrawList();
  dl->AddRectFilled(p0, ImVec2(p0.x + side, p0.y + side), IM_COL32(25, 25, 30, 255));
  const float table_r = 0.3f * scale;
  dl->AddCircle(mid, table_r, IM_COL32(180, 180, 180, 255), 48, 1.5f);
  // A tick per table pose: the angles read from the board when there are, else the rig's.
  std::vector<double> angles = draft_.table_angles();
  if (angles.empty())
    for (const auto& f : rig->frames) angles.push_back(angle_deg_of(f.table_to_world));
  for (const double deg : angles) {
    const double a = deg * M_PI / 180.0;
    dl->AddLine(at(0.12 * std::cos(a), 0.12 * std::sin(a)), at(0.3 * std::cos(a), 0.3 * std::sin(a)), IM_COL32(120, 200, 255, 255));
  }
  for (const auto& c : rig->cameras) {
    const Eigen::Vector3d C = c.center_world();
    const Eigen::Vector3d dir = c.world_to_camera.block<1, 3>(2, 0).transpose();  // the optical axis in the world
    const ImU32 col = c.is_holdout() ? IM_COL32(255, 170, 60, 255) : IM_COL32(120, 255, 120, 255);
    dl->AddCircleFilled(at(C.x(), C.y()), 5, col);
    const Eigen::Vector3d tip = C + 0.25 * reach * dir;
    dl->AddLine(at(C.x(), C.y()), at(tip.x(), tip.y()), col, 2);
    dl->AddText(ImVec2(at(C.x(), C.y()).x + 6, at(C.x(), C.y()).y - 6), col, c.name.c_str());
  }
}

void NewCaptureWizard::draw_write() {
  input_text("capture folder to write", draft_.out);
  ImGui::Checkbox("segment the masks now (key colour or clean plates below)", &draft_.segment);
  for (auto& c : draft_.cameras) {
    ImGui::PushID(c.name.c_str());
    input_text(("clean plate of " + c.name + " (optional)").c_str(), c.background);
    ImGui::PopID();
  }
  button_step("Write the capture and open it", "write");
}

}  // namespace tt::ui
