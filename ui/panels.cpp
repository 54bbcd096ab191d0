// The studio's side panels: frame scrubber, skeleton editor, jobs, plots, summary, export.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>

#include <imgui.h>

#include "core/body/joint_handles.hpp"
#include "core/geometry/ply_io.hpp"
#include "core/pipeline/reconstruct.hpp"
#include "core/pipeline/settings.hpp"
#include "core/pipeline/stage_plan.hpp"
#include "core/util/error.hpp"
#include "ui/plot_widget.hpp"
#include "ui/report_series.hpp"
#include "ui/studio.hpp"
#include "ui/time_left.hpp"

namespace tt::ui {

namespace {
void help_tip(const char* text) {
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", text);
}
}  // namespace

// ---------------------------------------------------------------- scrubber (item 3)
void Studio::draw_scrubber() {
  const int n = frame_count();
  ImGui::BeginDisabled(n == 0);
  if (ImGui::Button("|<")) set_frame(0);
  help_tip("first frame (Home)");
  ImGui::SameLine();
  if (ImGui::Button("<")) set_frame(frame_ - 1 < 0 && loop_ ? n - 1 : frame_ - 1);
  help_tip("previous frame (Left)");
  ImGui::SameLine();
  if (ImGui::Button(playing_ ? "pause" : "play", ImVec2(52, 0))) playing_ = !playing_;
  help_tip("play / pause (Space)");
  ImGui::SameLine();
  if (ImGui::Button(">")) set_frame(frame_ + 1 >= n && loop_ ? 0 : frame_ + 1);
  help_tip("next frame (Right)");
  ImGui::SameLine();
  if (ImGui::Button(">|")) set_frame(n - 1);
  help_tip("last frame (End)");
  ImGui::SameLine();
  ImGui::Checkbox("loop", &loop_);
  ImGui::SameLine();
  ImGui::SetNextItemWidth(70);
  ImGui::DragFloat("fps", &play_fps_, 0.2f, 1.f, 60.f, "%.0f fps");
  ImGui::SameLine();
  int f = frame_;
  ImGui::SetNextItemWidth(-1);
  char fmt[48];
  std::snprintf(fmt, sizeof fmt, "frame %%d / %d", std::max(0, n - 1));
  if (ImGui::SliderInt("##frame", &f, 0, std::max(0, n - 1), fmt)) set_frame(f);
  ImGui::EndDisabled();
  // Which frames of the current view are decoded (the cache), as ticks under the slider.
  if (n > 0 && cap_) {
    ImDrawList* dl = ImGui::GetWindowDrawList();
    const ImVec2 p = ImGui::GetCursorScreenPos();
    const float w = ImGui::GetContentRegionAvail().x;
    const float x0 = p.x, dx = w / static_cast<float>(n);
    dl->AddRectFilled(ImVec2(x0, p.y), ImVec2(x0 + w, p.y + 4), IM_COL32(50, 50, 55, 255));
    const float cx = x0 + dx * (static_cast<float>(frame_) + 0.5f);
    dl->AddRectFilled(ImVec2(cx - 2, p.y - 1), ImVec2(cx + 2, p.y + 5), IM_COL32(255, 80, 200, 255));
    ImGui::Dummy(ImVec2(w, 5));
  }
}

// ---------------------------------------------------------------- skeleton editor (item 5)
void Studio::draw_skeleton_panel() {
  if (editor_.empty()) {
    ImGui::TextDisabled("open a capture or project to place the skeleton");
    return;
  }
  const auto& ps = editor_.current();
  ImGui::Text("%d bones, %d freedoms, source: %s", ps.skeleton.bone_count(), ps.skeleton.dof_count(), ps.source.c_str());
  if (!editor_.save_error().empty()) ImGui::TextColored(ImVec4(1, 0.4f, 0.4f, 1), "save failed: %s", editor_.save_error().c_str());
  ImGui::BeginDisabled(!editor_.can_undo());
  if (ImGui::Button("Undo")) editor_.undo();
  ImGui::EndDisabled();
  ImGui::SameLine();
  ImGui::BeginDisabled(!editor_.can_redo());
  if (ImGui::Button("Redo")) editor_.redo();
  ImGui::EndDisabled();
  ImGui::SameLine();
  if (ImGui::Button("Reset")) request_reset_skeleton();
  help_tip("back to the skeleton the project held when opened (undoable)");
  ImGui::SameLine();
  const StepDef* fit = find_step("fit");
  ImGui::BeginDisabled(!fit || !fit->missing.empty() || jobs_.running());
  if (ImGui::Button("Auto guess")) start_job("fit");
  ImGui::EndDisabled();
  help_tip(fit && !fit->missing.empty() ? fit->missing.c_str() : "start from the automatic fit to the initial hull");
  ImGui::SameLine();
  if (ImGui::Button("Mirror L>R")) mirror_skeleton(true);
  help_tip("the right side becomes the exact mirror image of the left, about the body's own sagittal plane");
  ImGui::SameLine();
  if (ImGui::Button("R>L")) mirror_skeleton(false);
  help_tip("the left side becomes the exact mirror image of the right");
  int mode = static_cast<int>(move_mode_);
  ImGui::RadioButton("drag changes lengths", &mode, 0);
  ImGui::SameLine();
  ImGui::RadioButton("IK (keep lengths)", &mode, 1);
  help_tip("a drag turns only the dragged limb (a wrist: shoulder and elbow of that arm); the pelvis moves the whole body");
  move_mode_ = static_cast<MoveMode>(mode);
  ImGui::Checkbox("snap to silhouette", &snap_to_silhouette_);
  help_tip("a drag released in a camera view ends on the nearest medial axis of that view's silhouette");
  ImGui::SameLine();
  ImGui::Checkbox("joint names", &show_joint_names_);
  // Joint list (the handles, named as joints) and the selected joint's controls.
  const float list_h = std::max(60.f, ImGui::GetContentRegionAvail().y - 2 * ImGui::GetFrameHeightWithSpacing() - 4);
  ImGui::BeginChild("joints", ImVec2(0, list_h), true);
  const auto& H = editor_.handles();
  const auto P = editor_.handle_positions();
  const int sel = selected_handle();
  for (size_t h = 0; h < H.size(); ++h) {
    const auto& bone = ps.skeleton.bones[static_cast<size_t>(H[h].bone)];
    char label[200];
    if (H[h].tip)
      std::snprintf(label, sizeof label, "%-11s (%6.3f, %6.3f, %6.3f)  end of %s", H[h].name.c_str(), P[h].x(), P[h].y(), P[h].z(),
                    body::segment_name(bone.name).c_str());
    else
      std::snprintf(label, sizeof label, "%-11s (%6.3f, %6.3f, %6.3f)  %s %.3f m", H[h].name.c_str(), P[h].x(), P[h].y(), P[h].z(),
                    body::segment_name(bone.name).c_str(), bone.tip.norm());
    if (ImGui::Selectable(label, static_cast<int>(h) == sel)) {
      selected_joint_ = H[h].name;
      selected_bone_ = H[h].bone;
    }
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("bone %s", bone.name.c_str());
  }
  ImGui::EndChild();
  ImGui::BeginDisabled(sel < 0 || selected_bone_ < 0);
  ImGui::SetNextItemWidth(90);
  ImGui::DragFloat("##scale", &scale_factor_, 0.005f, 0.5f, 2.f, "x %.3f");
  ImGui::SameLine();
  const std::string segment = selected_bone_ >= 0 && selected_bone_ < ps.skeleton.bone_count()
                                  ? body::segment_name(ps.skeleton.bones[static_cast<size_t>(selected_bone_)].name)
                                  : std::string("bone");
  if (ImGui::Button(("Scale " + segment + "###scale_bone").c_str())) {
    editor_.scale_bone(selected_bone_, scale_factor_);
    ++committed_edits_;
  }
  ImGui::SameLine();
  if (ImGui::Button("-5%")) {
    editor_.scale_bone(selected_bone_, 1 / 1.05);
    ++committed_edits_;
  }
  ImGui::SameLine();
  if (ImGui::Button("+5%")) {
    editor_.scale_bone(selected_bone_, 1.05);
    ++committed_edits_;
  }
  if (sel >= 0 && sel < static_cast<int>(P.size())) {
    float p[3] = {static_cast<float>(P[static_cast<size_t>(sel)].x()), static_cast<float>(P[static_cast<size_t>(sel)].y()),
                  static_cast<float>(P[static_cast<size_t>(sel)].z())};
    ImGui::SetNextItemWidth(-80);
    if (ImGui::InputFloat3((H[static_cast<size_t>(sel)].name + " (m)###joint_xyz").c_str(), p, "%.3f", ImGuiInputTextFlags_EnterReturnsTrue)) {
      editor_.move_joint(sel, Eigen::Vector3d(p[0], p[1], p[2]), move_mode_);
      ++committed_edits_;
    }
  }
  ImGui::EndDisabled();
}

// ---------------------------------------------------------------- settings
namespace {
/// The studio step that runs a pipeline stage ("track_2" -> "track").
/// The stage kinds whose settings a studio step reads (every kind for the full loop).
std::vector<std::string> kinds_of_step(const std::string& step) {
  if (step == "loop") return {"sfs", "initial_hull", "fit", "skin", "track", "refine", "final", "texture"};
  if (step == "hull") return {"initial_hull"};
  if (step == "export") return {"texture"};
  if (step == "check" || step == "segment" || step == "evaluate") return {};
  return {step};
}

std::string step_of_stage(const std::string& stage) {
  if (stage == "silhouettes") return "segment";
  if (stage == "initial_hull") return "hull";
  if (stage.rfind("track_", 0) == 0) return "track";
  if (stage.rfind("refine_", 0) == 0) return "refine";
  return stage;
}
}  // namespace

bool Studio::set_setting(const std::string& name, const std::string& value) {
  if (!project_ || !cap_) {
    message("cannot change " + name + ": nothing is open");
    return false;
  }
  const pipeline::SettingDef* d = pipeline::find_setting(name);
  if (!d) {
    message("no setting named '" + name + "'");
    return false;
  }
  pipeline::ProjectSettings s = project_->settings;
  try {
    pipeline::set_setting_text(s, *d, value, name);
  } catch (const InputError& e) {
    message(e.what());
    return false;
  }
  if (pipeline::settings_to_json(s) == pipeline::settings_to_json(project_->settings)) return true;
  *project_ = pipeline::create_project(project_->root, project_->capture, s);  // rewrites project.json
  message("setting " + name + " = " + pipeline::settings_to_json(s)[name].dump() + " saved in project.json");
  // The stages that read the setting, and all downstream of them, are stale now (unless the
  // value is back to the one they ran with).
  refresh_plan_stale();
  return true;
}

void Studio::refresh_plan_stale() {
  plan_stale_.clear();
  plan_run_.clear();
  if (!project_ || !cap_) return;
  try {
    if (silhouettes_key_.empty()) silhouettes_key_ = pipeline::checked_silhouettes(*project_, *cap_, {}).key;
    const auto plan = pipeline::plan_reconstruct(*project_, loop_options(*project_), {}, &silhouettes_key_);
    bool any = false;
    for (const auto& st : plan) {
      if (st.action == pipeline::StagePlan::Action::kRun) {
        plan_stale_.insert(step_of_stage(st.stage));
        any = true;
      }
      if (st.action == pipeline::StagePlan::Action::kRun || st.action == pipeline::StagePlan::Action::kAlways)
        plan_run_.push_back(st.stage);
    }
    // The report is made by the evaluation of a whole run: stale when anything before it is.
    if (any || !std::filesystem::exists(project_->path("report.json"))) plan_stale_.insert("evaluate");
    if (any) plan_stale_.insert("loop");
  } catch (const std::exception& e) {
    message(std::string("cannot tell which steps are stale: ") + e.what());
  }
}

std::set<std::string> Studio::stale_steps() const {
  std::set<std::string> out = plan_stale_;
  for (const auto& step : studio_steps()) {
    const auto it = step_skeleton_version_.find(step.name);
    if (step.uses_skeleton && it != step_skeleton_version_.end() && it->second != committed_edits_) out.insert(step.name);
  }
  return out;
}

void Studio::draw_settings_panel(const std::vector<std::string>& kinds) {
  if (!project_) {
    ImGui::TextDisabled("no project is open");
    return;
  }
  const nlohmann::json cur = pipeline::settings_to_json(project_->settings);
  ImGui::BeginDisabled(jobs_.running());
  int shown = 0;
  for (const auto& d : pipeline::setting_defs()) {
    const bool read = kinds.empty() || std::any_of(d.stages.begin(), d.stages.end(), [&](const std::string& k) {
                        return std::find(kinds.begin(), kinds.end(), k) != kinds.end();
                      });
    if (!read) continue;
    ++shown;
    const nlohmann::json& v = cur[d.name];
    ImGui::SetNextItemWidth(120);
    bool changed = false;
    std::string text;
    using K = pipeline::SettingDef::Kind;
    if (d.kind == K::kBool) {
      bool b = v.get<bool>();
      if (ImGui::Checkbox(d.name.c_str(), &b)) changed = true, text = b ? "true" : "false";
    } else if (d.kind == K::kChoice) {
      const std::string c = v.get<std::string>();
      if (ImGui::BeginCombo(d.name.c_str(), c.c_str())) {
        for (const auto& o : d.choices)
          if (ImGui::Selectable(o.c_str(), o == c) && o != c) changed = true, text = o;
        ImGui::EndCombo();
      }
    } else if (d.kind == K::kInt) {
      int x = v.get<int>();
      if (ImGui::InputInt(d.name.c_str(), &x, 1, 10, ImGuiInputTextFlags_EnterReturnsTrue)) changed = true, text = std::to_string(x);
    } else {
      double x = v.get<double>();
      if (ImGui::InputDouble(d.name.c_str(), &x, 0, 0, "%.4g", ImGuiInputTextFlags_EnterReturnsTrue)) {
        changed = true;
        text = nlohmann::json(x).dump();
      }
    }
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", d.help.c_str());
    if (changed) set_setting(d.name, text);
  }
  if (shown == 0) ImGui::TextDisabled("this step reads no setting");
  ImGui::EndDisabled();
}

// ---------------------------------------------------------------- jobs (item 6)
void Studio::draw_jobs_panel() {
  const JobStatus st = jobs_.status();
  const bool running = st.state == JobState::kRunning;
  int col = 0;
  const std::set<std::string> stale_now = stale_steps();
  for (const auto& step : studio_steps()) {
    const bool available = step.missing.empty() && step.run;
    const bool stale = stale_now.count(step.name) > 0;
    std::string label = step.name + (stale ? "*" : "");
    ImGui::BeginDisabled(!available || running || !cap_);
    if (col % 5 != 0) ImGui::SameLine();
    if (ImGui::Button(label.c_str(), ImVec2(ImGui::GetContentRegionAvail().x > 300 ? 72.f : 60.f, 0))) {
      if (step.name == "export") show_export_ = true;  // the dialog says where and how
      else start_job(step.name);
    }
    ImGui::EndDisabled();
    // Right click: the settings this step reads.
    if (ImGui::BeginPopupContextItem(("settings_" + step.name).c_str())) {
      ImGui::TextDisabled("settings of %s", step.name.c_str());
      const auto kinds = kinds_of_step(step.name);
      if (kinds.empty()) ImGui::TextDisabled("this step reads no setting");
      else draw_settings_panel(kinds);
      ImGui::EndPopup();
    }
    if (ImGui::IsItemHovered(ImGuiHoveredFlags_AllowWhenDisabled))
      ImGui::SetTooltip("%s%s%s\n(right click: its settings)", step.label.c_str(), available ? "" : "\n",
                        available ? (stale ? "\nstale: a run would redo it (never ran, or a setting it reads, an input or the skeleton changed since)" : "")
                                  : step.missing.c_str());
    ++col;
  }
  if (!editor_.empty()) {
    const bool edited = editor_.current().source == "edited";
    ImGui::TextDisabled("the loop's skeleton: %s", edited ? "your placement (edited)" : "the automatic fit");
  }
  if (ImGui::CollapsingHeader("Settings (project.json)")) draw_settings_panel();
  ImGui::Separator();
  if (st.state == JobState::kIdle) {
    ImGui::TextDisabled("no job has run yet");
    return;
  }
  ImGui::Text("%s: %s", st.name.c_str(), job_state_name(st.state));
  if (!st.phase.empty() && running) {
    ImGui::SameLine();
    ImGui::TextDisabled("now: %s", st.phase.c_str());
  }
  // The bar is the whole job's share done; the line under it says what runs now.
  char overlay[64];
  std::snprintf(overlay, sizeof overlay, "%.0f%% of the job", 100 * st.fraction);
  ImGui::ProgressBar(static_cast<float>(st.fraction), ImVec2(-1, 0), overlay);
  if (running && !st.message.empty()) ImGui::TextDisabled("%s", st.message.c_str());
  if (!running) ImGui::Text("took %.1f s", st.elapsed_s);
  else if (st.remaining_s) ImGui::Text("elapsed %.0f s, %s", st.elapsed_s, time_left_text(*st.remaining_s).c_str());
  else ImGui::Text("elapsed %.0f s, estimating the time left", st.elapsed_s);
  if (running) {
    ImGui::SameLine();
    if (ImGui::Button("Cancel")) request_cancel_job();
  }
  if (st.stop_latency_s) ImGui::TextDisabled("stopped %.0f ms after cancel", 1000 * *st.stop_latency_s);
  if (st.state == JobState::kFailed) ImGui::TextColored(ImVec4(1, 0.45f, 0.4f, 1), "%s", st.error.c_str());
}

// ---------------------------------------------------------------- plots and summary (item 7)
namespace {
const char* const kPlotNames[] = {"energy", "E_sil", "Jaccard"};
}  // namespace

bool Studio::set_plot(const std::string& name) {
  for (int i = 0; i < 3; ++i)
    if (name == kPlotNames[i]) {
      plot_choice_ = i;
      return true;
    }
  return false;
}

// One plot at a time, filling the panel (three stacked ones would be too small to read): its
// title says the quantity and unit, the axes carry labelled ticks, hovering shows the value.
void Studio::draw_plots_panel() {
  if (report_.is_null()) {
    ImGui::TextDisabled("no report.json in the project yet (run the full loop)");
    return;
  }
  const auto series = find_series(report_);
  const auto first = [&](std::initializer_list<std::vector<std::string>> tries) -> const Series* {
    for (const auto& t : tries)
      if (const Series* s = pick_series(series, t)) return s;
    return nullptr;
  };
  struct Choice {
    const char* name;
    const Series* s;
    LinePlot plot;
  };
  Choice choices[] = {
      {kPlotNames[0], first({{"energy", "iteration", "total"}, {"energy", "iteration"}, {"energy"}}),
       {"##plot_energy", "energy E after each tracking (Eq. 3, Fig. 8; dimensionless)", "iteration", nullptr, 0, 1, 1}},
      {kPlotNames[1], first({{"sil", "frame"}}),
       {"##plot_sil", "E_sil per frame (XOR pixels / image pixels, summed over views)", "frame", nullptr, 0, 0, 1}},
      {kPlotNames[2], first({{"jaccard", "frame", "refined"}, {"jaccard", "frame"}}),
       {"##plot_jaccard", "held-out Jaccard per frame (1 = the model's silhouette is exact)", "frame", nullptr, 0, 0, 1}}};
  plot_choice_ = std::clamp(plot_choice_, 0, 2);
  for (int i = 0; i < 3; ++i) {
    if (i) ImGui::SameLine();
    ImGui::RadioButton(choices[i].name, &plot_choice_, i);
    char tip[200];
    std::snprintf(tip, sizeof tip, "report.json: %s (%zu values)", choices[i].s ? choices[i].s->path.c_str() : "none",
                  choices[i].s ? choices[i].s->values.size() : 0);
    help_tip(tip);
  }
  Choice& c = choices[plot_choice_];
  if (!c.s || c.s->values.empty()) {
    ImGui::TextDisabled("%s: not in report.json", c.name);
    return;
  }
  c.plot.y = c.s->values.data();
  c.plot.count = static_cast<int>(c.s->values.size());
  c.plot.height = std::max(120.f, ImGui::GetContentRegionAvail().y - 2);
  shown_plot_ = ShownPlot{c.name, std::vector<float>(c.s->values), draw_line_plot(c.plot), c.plot.x0, c.plot.dx};
}

void Studio::draw_summary_panel() {
  if (report_.is_null()) {
    ImGui::TextDisabled("no report.json in the project yet");
    return;
  }
  // The headline first (figures, then the warnings in colour), every other figure folded below.
  if (ImGui::BeginTable("headline", 2, ImGuiTableFlags_BordersInnerV | ImGuiTableFlags_SizingStretchProp)) {
    for (const SummaryLine& l : summary_headline(report_)) {
      ImGui::TableNextRow();
      ImGui::TableSetColumnIndex(0);
      ImGui::TextUnformatted(l.label.c_str());
      ImGui::TableSetColumnIndex(1);
      if (l.warn) ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1.0f, 0.75f, 0.2f, 1.0f));
      ImGui::TextWrapped("%s", l.value.c_str());
      if (l.warn) ImGui::PopStyleColor();
    }
    ImGui::EndTable();
  }
  if (!ImGui::CollapsingHeader("All figures of report.json")) return;
  if (ImGui::BeginTable("summary", 2, ImGuiTableFlags_RowBg | ImGuiTableFlags_BordersInnerV)) {
    for (const auto& [k, v] : find_scalars(report_)) {
      ImGui::TableNextRow();
      ImGui::TableSetColumnIndex(0);
      ImGui::TextUnformatted(k.c_str());
      ImGui::TableSetColumnIndex(1);
      ImGui::TextUnformatted(v.c_str());
    }
    ImGui::EndTable();
  }
}

// ---------------------------------------------------------------- export (item 8)
namespace {
const char* const kExportExt[] = {".glb", ".obj", ".ply"};

// The format a file name asks for (0 glb, 1 obj, 2 ply), -1 for another extension.
int format_of(const std::filesystem::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  for (int f = 0; f < 3; ++f)
    if (ext == kExportExt[f]) return f;
  return -1;
}
}  // namespace

void Studio::set_export_format(int f) {
  export_format_ = std::clamp(f, 0, 2);
  std::filesystem::path p = export_path_;
  if (p.empty()) return;
  if (format_of(p) >= 0) p.replace_extension(kExportExt[export_format_]);
  else p += kExportExt[export_format_];
  std::snprintf(export_path_, sizeof export_path_, "%s", p.c_str());
}

bool Studio::set_export_option(const std::string& name, const std::string& value) {
  const auto flag = [&](bool& b) {
    if (value != "true" && value != "false") return false;
    b = value == "true";
    return true;
  };
  bool ok = true;
  if (name == "path") {
    std::snprintf(export_path_, sizeof export_path_, "%s", value.c_str());
    if (format_of(value) >= 0) export_format_ = format_of(value);
  } else if (name == "format") {
    const int f = format_of("x." + value);
    if ((ok = f >= 0)) set_export_format(f);
  } else if (name == "animation") {
    ok = flag(export_animation_);
  } else if (name == "texture") {
    ok = flag(export_texture_);
  } else if (name == "texture_size") {
    const int n = std::atoi(value.c_str());
    if ((ok = n >= 64 && n <= 8192)) export_texture_size_ = n;
  } else {
    message("export: no option named '" + name + "' (path, format, animation, texture, texture_size)");
    return false;
  }
  if (!ok) message("export: bad value '" + value + "' for " + name);
  return ok;
}

bool Studio::request_export() {
  if (!model_ || !project_) {
    message("cannot export: no model is shown");
    return false;
  }
  std::filesystem::path path = export_path_;
  if (path.empty()) {
    message("cannot export: no file name");
    return false;
  }
  if (path.is_relative()) path = project_->root / path;  // relative to the project folder
  if (format_of(path) < 0) path += kExportExt[export_format_];
  export_format_ = format_of(path);
  if (export_format_ == 0 && !model_->skinned) {
    message("cannot export glTF: the model is not skinned yet (run skin, or choose OBJ or PLY)");
    return false;
  }
  std::snprintf(export_path_, sizeof export_path_, "%s", path.c_str());
  show_export_ = false;
  if (std::filesystem::exists(path)) {
    ask(path.string() + " exists. Overwrite it?", "Overwrite", [this, path] { start_export(path); },
        [this] { show_export_ = true; });
    return true;
  }
  return start_export(path);
}

bool Studio::start_export(const std::filesystem::path& path) {
  export_request_ = ExportRequest{path, export_animation_ && export_format_ == 0, export_texture_, frame_};
  message("exporting " + path.string());
  return start_job("export");
}

void Studio::draw_export_dialog() {
  if (!show_export_) return;
  ImGui::OpenPopup("Export");
  const ImVec2 ds = ImGui::GetIO().DisplaySize;
  ImGui::SetNextWindowPos(ImVec2(ds.x * 0.5f, ds.y * 0.5f), ImGuiCond_Always, ImVec2(0.5f, 0.5f));
  ImGui::SetNextWindowSize(ImVec2(560, 0), ImGuiCond_Always);
  if (!ImGui::BeginPopupModal("Export", &show_export_, ImGuiWindowFlags_NoResize)) return;
  const char* formats[] = {"glTF binary (.glb): skinned, textured, animated", "OBJ (.obj + .mtl + .png): the mesh at this frame",
                           "PLY (.ply): the mesh at this frame"};
  int f = export_format_;
  if (ImGui::Combo("format", &f, formats, 3)) set_export_format(f);
  if (ImGui::InputText("file", export_path_, sizeof export_path_) && format_of(export_path_) >= 0)
    export_format_ = format_of(export_path_);
  help_tip("the file to write; its extension chooses the format (relative paths are in the project folder)");
  ImGui::Checkbox("texture (baked from the capture's views)", &export_texture_);
  const int sizes[] = {512, 1024, 2048, 4096};
  int si = static_cast<int>(std::find(std::begin(sizes), std::end(sizes), export_texture_size_) - std::begin(sizes));
  if (si > 3) si = 1;
  const char* size_names[] = {"512", "1024", "2048", "4096"};
  ImGui::BeginDisabled(!export_texture_);
  if (ImGui::Combo("texture size", &si, size_names, 4)) export_texture_size_ = sizes[si];
  ImGui::EndDisabled();
  ImGui::BeginDisabled(export_format_ != 0);
  ImGui::Checkbox("animation (tracked poses)", &export_animation_);
  ImGui::EndDisabled();
  ImGui::BeginDisabled(!model_ || jobs_.running());
  if (ImGui::Button("Export", ImVec2(120, 0))) request_export();
  ImGui::EndDisabled();
  ImGui::SameLine();
  if (ImGui::Button("Close")) show_export_ = false;
  if (!show_export_) ImGui::CloseCurrentPopup();
  ImGui::EndPopup();
}

}  // namespace tt::ui
