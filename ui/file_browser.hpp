#pragma once
// Opening captures and projects: recent locations (~/.config/turntable/recent.json, or
// $XDG_CONFIG_HOME/turntable/recent.json) and an ImGui folder browser that marks capture and
// project folders.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace tt::ui {

namespace fs = std::filesystem;

/// What a folder holds, for the browser and for opening.
enum class FolderKind { kOther, kCapture, kProject };
FolderKind folder_kind(const fs::path& dir);

class RecentList {
 public:
  explicit RecentList(fs::path file = default_file(), size_t max_entries = 12);
  static fs::path default_file();
  const std::vector<std::string>& entries() const { return entries_; }
  /// Moves `path` to the front and saves (atomically). Errors are ignored (the list is a convenience).
  void add(const fs::path& path);

 private:
  fs::path file_;
  size_t max_;
  std::vector<std::string> entries_;
};

class FileBrowser {
 public:
  void open(const fs::path& start);
  bool visible() const { return visible_; }
  /// Draws the modal window; returns the folder the operator chose to open.
  std::optional<fs::path> draw(const RecentList& recent);

 private:
  void list(const fs::path& dir);
  bool visible_ = false;
  fs::path dir_;
  char edit_[1024] = {};
  std::vector<std::pair<std::string, FolderKind>> children_;
  std::string error_;
};

}  // namespace tt::ui
