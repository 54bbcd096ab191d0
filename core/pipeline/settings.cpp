#include "core/pipeline/settings.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/util/error.hpp"

namespace tt::pipeline {

using nlohmann::json;
using Kind = SettingDef::Kind;

namespace {

template <class T>
SettingDef member(std::string name, T ProjectSettings::*m, Kind kind, std::string help, std::vector<std::string> stages) {
  SettingDef d;
  d.name = std::move(name);
  d.kind = kind;
  d.help = std::move(help);
  d.stages = std::move(stages);
  d.get = [m](const ProjectSettings& s) { return json(s.*m); };
  d.set = [m](ProjectSettings& s, const json& v) { s.*m = v.get<T>(); };
  return d;
}

template <class T>
SettingDef number(std::string name, T ProjectSettings::*m, double lo, double hi, std::string help,
                  std::vector<std::string> stages) {
  SettingDef d = member(std::move(name), m, std::is_integral_v<T> ? Kind::kInt : Kind::kReal, std::move(help), std::move(stages));
  d.min = lo;
  d.max = hi;
  return d;
}

SettingDef boolean(std::string name, bool ProjectSettings::*m, std::string flag, std::string help,
                   std::vector<std::string> stages) {
  SettingDef d = member(std::move(name), m, Kind::kBool, std::move(help), std::move(stages));
  d.flag = std::move(flag);
  return d;
}

/// A choice stored as an enum, by its names.
template <class E>
SettingDef choice(std::string name, E ProjectSettings::*m, std::vector<std::string> choices, std::string help,
                  std::vector<std::string> stages, std::string (*to_name)(E), E (*from_name)(const std::string&)) {
  SettingDef d;
  d.name = std::move(name);
  d.kind = Kind::kChoice;
  d.choices = std::move(choices);
  d.help = std::move(help);
  d.stages = std::move(stages);
  d.get = [m, to_name](const ProjectSettings& s) { return json(to_name(s.*m)); };
  d.set = [m, from_name](ProjectSettings& s, const json& x) { s.*m = from_name(x.get<std::string>()); };
  return d;
}

std::vector<SettingDef> make_defs() {
  std::vector<SettingDef> v;
  v.push_back(number("iterations", &ProjectSettings::iterations, 0, 50,
                     "Tracking/refinement iterations", {"refine"}));
  v.push_back(choice("optimizer", &ProjectSettings::optimizer, {"fast", "powell"},
                     "Tracking optimiser: fast (Levenberg-Marquardt on a smooth silhouette term) | powell (the paper's)",
                     {"track", "final"}, track::optimizer_name, track::parse_optimizer));
  v.push_back(choice("backend", &ProjectSettings::backend, {"cpu", "gl"}, "Silhouette renderer for tracking: cpu | gl",
                     {"track", "final"}, track::backend_name, track::parse_backend));
  v.push_back(number("voxel_mm", &ProjectSettings::voxel_mm, 0.5, 50.0, "Hull voxel size in millimetres",
                     {"sfs", "initial_hull", "skin", "refine"}));
  v.push_back(number("grow_px", &ProjectSettings::grow_px, 0, 50,
                     "Growth of the silhouettes for the initial hull and the first tracking (paper: 5-6)",
                     {"initial_hull", "track"}));
  v.push_back(number("init_span_deg", &ProjectSettings::init_span_deg, 1.0, 100000.0,
                     "Initial hull: every frame when its rigid hull covers the silhouettes (a still subject), else 180 "
                     "degrees of turn, else this many",
                     {"initial_hull"}));
  v.push_back(number("init_coverage", &ProjectSettings::init_coverage, 0.0, 1.0,
                     "Initial hull: the share of a window's silhouette pixels its rigid hull must cover for the "
                     "window to be taken (a subject still enough there)",
                     {"initial_hull"}));
  v.push_back(number("refine_grow_px", &ProjectSettings::refine_grow_px, 0.0, 50.0,
                     "Where the subject moved: silhouette growth of the first refinement, shrinking to none at the last",
                     {"refine"}));
  v.push_back(boolean("first_track_grown", &ProjectSettings::first_track_grown, "first-track-exact",
                      "Track the first iteration's initial hull against silhouettes grown like the hull's (the flag: "
                      "against the exact silhouettes, the paper's)",
                      {"track"}));
  v.push_back(boolean("limb_proxies", &ProjectSettings::limb_proxies, "no-limb-proxies",
                      "Where the subject moved and a limb bone runs outside the model (a forearm or hand carved away), track and refine with "
                      "a capsule on it, so that the silhouettes can pull the limb and carve it back (the flag: the "
                      "paper's model only)",
                      {"track", "refine"}));
  v.push_back(boolean("still_pose", &ProjectSettings::still_pose, "per-frame-still",
                      "Where the subject did not move, every tracking ends with one pose for all frames (each "
                      "freedom's median over the frames), so the refinements register every view alike (the flag: "
                      "each frame keeps its own pose, the paper's)",
                      {"track", "final"}));
  v.push_back(boolean("arm_freedoms", &ProjectSettings::arm_freedoms, "table1-arms",
                      "Where the subject moved, fit the skeleton with two arm freedoms more than the paper's Table 1, "
                      "the elbow's sideways bend and the clavicle's roll (each within 20 degrees), which a skinned body's "
                      "arms also move on (the flag: Table 1's hinge elbow and two-axis clavicle)",
                      {"fit"}));
  v.push_back(number("outlier_views", &ProjectSettings::outlier_views, 0, 15,
                     "Refinement: views of a bone a point may fall outside of and still be kept (0: the exact hull)",
                     {"refine"}));
  v.push_back(number("fit_cycles", &ProjectSettings::fit_cycles, 0, 20,
                     "Silhouette fit of the rest shape after each refinement, then this many cycles of (fit, tracking "
                     "pass) at the end (0: neither, the paper's method)",
                     {"refine", "final"}));
  v.push_back(boolean("fit_weights", &ProjectSettings::fit_weights, "no-fit-weights",
                      "Final silhouette fits: fit the skinning weights with the rest shape (the flag: keep the "
                      "bone-heat weights)",
                      {"final"}));
  v.push_back(boolean("fit_joints", &ProjectSettings::fit_joints, "no-fit-joints",
                      "Final silhouette fits: move the skeleton's joints too (the flag: keep them where the skeleton "
                      "fit put them)",
                      {"final"}));
  v.push_back(number("skinned_carve_px", &ProjectSettings::skinned_carve_px, 0.0, 50.0,
                     "Last refinement: carve the points that, posed by the skinned model at the tracked poses, fall "
                     "more than this many pixels outside a silhouette (0: off, the paper's union of bone hulls)",
                     {"refine"}));
  v.push_back(boolean("noise_tolerance", &ProjectSettings::noise_tolerance, "no-noise-tolerance",
                      "Refinements: grow the carving silhouettes and the skinned carving tolerance by the masks' "
                      "measured noise (how far the legs' outlines reach beyond the plain SFS hull, less what clean "
                      "masks show), so noisy mask boundaries do not carve thin limbs away (the flag: exact carving)",
                      {"refine"}));
  v.push_back(boolean("calibration_fit", &ProjectSettings::calibration_fit, "no-calibration-fit",
                      "Before plain SFS, where the silhouettes disagree more than clean masks of an exactly "
                      "calibrated rig do, refine each reconstruct camera's rotation (within 1 degree) so that the "
                      "legs' outlines meet the hull of every view; the holdout cameras are never changed (the flag: "
                      "the calibration as given)",
                      {"sfs"}));
  v.push_back(number("photo_weight", &ProjectSettings::photo_weight, 0.0, 1000.0,
                     "Final step: weight of the appearance term (the same surface point shows the same texture in "
                     "consecutive frames of a camera; 0: silhouettes only, the paper's cue)",
                     {"final"}));
  v.push_back(number("model_triangles", &ProjectSettings::model_triangles, 0, 10000000,
                     "Hull meshes are simplified to this many triangles before skinning (0: keep all)",
                     {"skin", "refine"}));
  v.push_back(number("texture_size", &ProjectSettings::texture_size, 64, 8192, "Texture atlas size in pixels",
                     {"texture"}));
  for (auto& d : v) {
    if (d.flag.empty()) {
      d.flag = d.name;
      std::replace(d.flag.begin(), d.flag.end(), '_', '-');
    }
  }
  return v;
}

std::string range_text(const SettingDef& d) {
  std::ostringstream o;
  switch (d.kind) {
    case Kind::kInt: o << "an integer from " << d.min << " to " << d.max; break;
    case Kind::kReal: o << "a number from " << d.min << " to " << d.max; break;
    case Kind::kBool: o << "true or false"; break;
    case Kind::kChoice:
      o << "one of";
      for (const auto& c : d.choices) o << " " << c;
      break;
  }
  return o.str();
}

/// Whether v is a valid value of d (type and range or choice).
bool valid(const SettingDef& d, const json& v) {
  switch (d.kind) {
    case Kind::kInt:
      return v.is_number_integer() && v.get<double>() >= d.min && v.get<double>() <= d.max;
    case Kind::kReal:
      return v.is_number() && std::isfinite(v.get<double>()) && v.get<double>() >= d.min && v.get<double>() <= d.max;
    case Kind::kBool: return v.is_boolean();
    case Kind::kChoice:
      return v.is_string() && std::find(d.choices.begin(), d.choices.end(), v.get<std::string>()) != d.choices.end();
  }
  return false;
}

}  // namespace

const std::vector<SettingDef>& setting_defs() {
  static const std::vector<SettingDef> defs = make_defs();
  return defs;
}

const SettingDef* find_setting(const std::string& name) {
  const auto& defs = setting_defs();
  const auto it = std::find_if(defs.begin(), defs.end(), [&](const SettingDef& d) { return d.name == name; });
  return it == defs.end() ? nullptr : &*it;
}

json settings_to_json(const ProjectSettings& s) {
  json j = json::object();
  for (const auto& d : setting_defs()) j[d.name] = d.get(s);
  return j;
}

void set_setting(ProjectSettings& s, const SettingDef& d, const json& value, const std::string& where) {
  if (!valid(d, value))
    input_error(where + ": setting " + d.name + " = " + value.dump() + " is not " + range_text(d));
  d.set(s, value);
}

void set_setting_text(ProjectSettings& s, const SettingDef& d, const std::string& text, const std::string& where) {
  json v = text;
  if (d.kind == Kind::kBool) {
    if (text == "true" || text == "1") v = true;
    else if (text == "false" || text == "0") v = false;
  } else if (d.kind == Kind::kInt || d.kind == Kind::kReal) {
    size_t used = 0;
    try {
      if (d.kind == Kind::kInt) {
        const long long x = std::stoll(text, &used);
        if (used == text.size()) v = x;
      } else {
        const double x = std::stod(text, &used);
        if (used == text.size()) v = x;
      }
    } catch (const std::exception&) {
    }
  }
  set_setting(s, d, v, where);
}

ProjectSettings settings_from_json(const json& j, const std::string& where) {
  ProjectSettings s;
  if (!j.is_object()) input_error(where + ": settings must be an object");
  for (const auto& [k, v] : j.items()) {
    const SettingDef* d = find_setting(k);
    if (!d) input_error(where + ": unknown setting \"" + k + "\"");
    set_setting(s, *d, v, where);
  }
  return s;
}

void validate_settings(const ProjectSettings& s, const std::string& where) {
  for (const auto& d : setting_defs())
    if (!valid(d, d.get(s))) input_error(where + ": setting " + d.name + " = " + d.get(s).dump() + " is not " + range_text(d));
}

json stage_settings(const ProjectSettings& s, const std::string& stage_kind) {
  json j = json::object();
  for (const auto& d : setting_defs())
    if (std::find(d.stages.begin(), d.stages.end(), stage_kind) != d.stages.end()) j[d.name] = d.get(s);
  return j;
}

}  // namespace tt::pipeline
