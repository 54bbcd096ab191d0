#include "ui/file_browser.hpp"

#include <algorithm>
#include <cstdlib>
#include <cstring>

#include <imgui.h>
#include <nlohmann/json.hpp>

#include "core/pipeline/project.hpp"
#include "core/util/file_io.hpp"

namespace tt::ui {

FolderKind folder_kind(const fs::path& dir) {
  std::error_code ec;
  if (pipeline::is_project_dir(dir)) return FolderKind::kProject;
  if (fs::exists(dir / "capture.json", ec)) return FolderKind::kCapture;
  return FolderKind::kOther;
}

fs::path RecentList::default_file() {
  if (const char* x = std::getenv("XDG_CONFIG_HOME"); x && *x) return fs::path(x) / "turntable" / "recent.json";
  if (const char* h = std::getenv("HOME"); h && *h) return fs::path(h) / ".config" / "turntable" / "recent.json";
  return fs::temp_directory_path() / "turntable_recent.json";
}

RecentList::RecentList(fs::path file, size_t max_entries) : file_(std::move(file)), max_(max_entries) {
  try {
    if (fs::exists(file_)) {
      const auto j = read_json(file_);
      for (const auto& e : j.value("recent", nlohmann::json::array()))
        if (e.is_string()) entries_.push_back(e.get<std::string>());
    }
  } catch (const std::exception&) {
    entries_.clear();  // a damaged list is dropped, never fatal
  }
}

void RecentList::add(const fs::path& path) {
  std::error_code ec;
  const std::string p = fs::weakly_canonical(fs::absolute(path), ec).string();
  entries_.erase(std::remove(entries_.begin(), entries_.end(), p), entries_.end());
  entries_.insert(entries_.begin(), p);
  if (entries_.size() > max_) entries_.resize(max_);
  try {
    write_json_atomic(file_, {{"recent", entries_}});
  } catch (const std::exception&) {
  }
}

void FileBrowser::open(const fs::path& start) {
  visible_ = true;
  list(start.empty() ? fs::current_path() : start);
}

void FileBrowser::list(const fs::path& dir) {
  std::error_code ec;
  dir_ = fs::weakly_canonical(fs::absolute(dir), ec);
  std::snprintf(edit_, sizeof edit_, "%s", dir_.c_str());
  children_.clear();
  error_.clear();
  for (fs::directory_iterator it(dir_, fs::directory_options::skip_permission_denied, ec), end; !ec && it != end;
       it.increment(ec)) {
    if (!it->is_directory(ec)) continue;
    const std::string name = it->path().filename().string();
    if (name.empty() || name[0] == '.') continue;
    children_.emplace_back(name, folder_kind(it->path()));
  }
  if (ec) error_ = dir_.string() + ": " + ec.message();
  std::sort(children_.begin(), children_.end());
}

std::optional<fs::path> FileBrowser::draw(const RecentList& recent) {
  if (!visible_) return std::nullopt;
  std::optional<fs::path> chosen;
  ImGui::OpenPopup("Open capture or project");
  const ImVec2 ds = ImGui::GetIO().DisplaySize;
  ImGui::SetNextWindowSize(ImVec2(std::min(720.f, ds.x - 40), std::min(520.f, ds.y - 40)), ImGuiCond_Always);
  ImGui::SetNextWindowPos(ImVec2(ds.x * 0.5f, ds.y * 0.5f), ImGuiCond_Always, ImVec2(0.5f, 0.5f));
  if (ImGui::BeginPopupModal("Open capture or project", &visible_, ImGuiWindowFlags_NoResize)) {
    if (ImGui::Button("Up")) list(dir_.parent_path());
    ImGui::SameLine();
    ImGui::SetNextItemWidth(-1);
    if (ImGui::InputText("##path", edit_, sizeof edit_, ImGuiInputTextFlags_EnterReturnsTrue)) list(edit_);
    ImGui::Columns(2, "browser", true);
    ImGui::SetColumnWidth(0, 230);
    ImGui::TextDisabled("Recent");
    ImGui::BeginChild("recent", ImVec2(0, -32));
    for (const auto& r : recent.entries())
      if (ImGui::Selectable(r.c_str(), false, ImGuiSelectableFlags_AllowDoubleClick)) {
        if (ImGui::IsMouseDoubleClicked(0)) chosen = fs::path(r);
        else list(r);
      }
    ImGui::EndChild();
    ImGui::NextColumn();
    ImGui::TextDisabled("%s", dir_.c_str());
    ImGui::BeginChild("dirs", ImVec2(0, -32));
    if (!error_.empty()) ImGui::TextColored(ImVec4(1, 0.4f, 0.4f, 1), "%s", error_.c_str());
    for (const auto& [name, kind] : children_) {
      std::string label = name;
      if (kind == FolderKind::kCapture) label += "   [capture]";
      if (kind == FolderKind::kProject) label += "   [project]";
      if (ImGui::Selectable(label.c_str(), false, ImGuiSelectableFlags_AllowDoubleClick) &&
          ImGui::IsMouseDoubleClicked(0)) {
        if (kind == FolderKind::kOther) {
          list(dir_ / name);
          break;
        }
        chosen = dir_ / name;
      }
    }
    ImGui::EndChild();
    ImGui::Columns(1);
    const FolderKind here = folder_kind(dir_);
    ImGui::TextDisabled(here == FolderKind::kCapture   ? "this folder is a capture"
                        : here == FolderKind::kProject ? "this folder is a project"
                                                       : "double-click a capture or project to open it");
    ImGui::SameLine(ImGui::GetWindowWidth() - 150);
    if (ImGui::Button("Open this folder", ImVec2(140, 0))) chosen = dir_;
    if (chosen) {
      visible_ = false;
      ImGui::CloseCurrentPopup();
    }
    ImGui::EndPopup();
  }
  return chosen;
}

}  // namespace tt::ui
