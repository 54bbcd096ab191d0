#pragma once
// The reconstruction's settings, declared once. Each entry of setting_defs() gives a setting's
// name (its key in project.json and report.json; the command-line flag is --name with '-' for
// '_'), kind, range or choices, help and the stages that read it; the defaults are
// ProjectSettings' initialisers. The CLI flags, project.json, report.json's settings, the
// studio's settings panel and every stage's reuse key are made from this table.
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/pipeline/project.hpp"

namespace tt::pipeline {

struct SettingDef {
  enum class Kind { kInt, kReal, kBool, kChoice };
  std::string name;
  Kind kind = Kind::kInt;
  double min = 0, max = 0;           // kInt and kReal: the valid range (inclusive)
  std::vector<std::string> choices;  // kChoice
  std::string help;
  std::vector<std::string> stages;   // the stages whose result depends on it (stage kinds: "track", not "track_2")
  /// Command-line flag without the dashes; a kBool flag sets the opposite of the default
  /// (e.g. "no-fit-weights", "first-track-exact").
  std::string flag;
  std::function<nlohmann::json(const ProjectSettings&)> get;
  std::function<void(ProjectSettings&, const nlohmann::json&)> set;  // the value already validated
};

/// Every setting, in the order the CLI's help and the studio's panel list them.
const std::vector<SettingDef>& setting_defs();
const SettingDef* find_setting(const std::string& name);

/// {name: value} of every setting.
nlohmann::json settings_to_json(const ProjectSettings& s);
/// The defaults overridden by the keys present in j; tt::InputError naming `where`, the setting
/// and its valid values for an unknown key, a wrong type or a value out of range.
ProjectSettings settings_from_json(const nlohmann::json& j, const std::string& where);
/// Sets one setting from JSON (or from a command-line string, parsed by its kind); InputError as above.
void set_setting(ProjectSettings& s, const SettingDef& d, const nlohmann::json& value, const std::string& where);
void set_setting_text(ProjectSettings& s, const SettingDef& d, const std::string& text, const std::string& where);
/// InputError when any setting is out of its range or not one of its choices.
void validate_settings(const ProjectSettings& s, const std::string& where);

/// {name: value} of the settings that a stage kind reads (the part of its reuse key that
/// settings make).
nlohmann::json stage_settings(const ProjectSettings& s, const std::string& stage_kind);

}  // namespace tt::pipeline
