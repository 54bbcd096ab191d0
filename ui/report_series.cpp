#include "ui/report_series.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>

namespace tt::ui {

namespace {

std::string join(const std::string& a, const std::string& b) { return a.empty() ? b : a + "." + b; }

void walk(const nlohmann::json& j, const std::string& path, std::vector<Series>& out) {
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it) walk(it.value(), join(path, it.key()), out);
  } else if (j.is_array() && !j.empty()) {
    if (std::all_of(j.begin(), j.end(), [](const auto& e) { return e.is_number(); })) {
      Series s{path, {}};
      for (const auto& e : j) s.values.push_back(e.get<float>());
      out.push_back(std::move(s));
    } else if (j.front().is_object()) {
      for (auto it = j.front().begin(); it != j.front().end(); ++it) {
        if (!it.value().is_number()) continue;
        Series s{join(path, it.key()), {}};
        for (const auto& e : j)
          if (e.is_object() && e.contains(it.key()) && e[it.key()].is_number()) s.values.push_back(e[it.key()].get<float>());
        if (s.values.size() == j.size()) out.push_back(std::move(s));
      }
      for (size_t i = 0; i < j.size(); ++i)
        for (auto it = j[i].begin(); j[i].is_object() && it != j[i].end(); ++it)
          if (it.value().is_structured()) walk(it.value(), join(path + "[" + std::to_string(i) + "]", it.key()), out);
    }
  }
}

void scalars(const nlohmann::json& j, const std::string& path, int depth, std::vector<std::pair<std::string, std::string>>& out) {
  if (depth < 0) return;
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it) scalars(it.value(), join(path, it.key()), depth - 1, out);
  } else if (j.is_number_float()) {
    char b[32];
    std::snprintf(b, sizeof b, "%.5g", j.get<double>());
    out.emplace_back(path, b);
  } else if (j.is_number() || j.is_boolean()) {
    out.emplace_back(path, j.dump());
  } else if (j.is_string()) {
    out.emplace_back(path, j.get<std::string>());
  }
}

std::string lower(std::string s) {
  for (auto& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

}  // namespace

std::vector<Series> find_series(const nlohmann::json& j) {
  std::vector<Series> out;
  walk(j, "", out);
  return out;
}

namespace {
std::string fixed(double v, int digits) {
  char b[32];
  std::snprintf(b, sizeof b, "%.*f", digits, v);
  return b;
}
double number_at(const nlohmann::json& j, const nlohmann::json::json_pointer& p) {
  return j.contains(p) && j[p].is_number() ? j[p].get<double>() : std::nan("");
}
}  // namespace

std::vector<SummaryLine> summary_headline(const nlohmann::json& r) {
  using P = nlohmann::json::json_pointer;
  std::vector<SummaryLine> out;
  if (r.contains("quality") && r["quality"].is_string())
    out.push_back({"quality", r["quality"].get<std::string>(), r["quality"] == "poor"});
  const double js = number_at(r, P("/heldout_jaccard/sfs")), jr = number_at(r, P("/heldout_jaccard/refined"));
  if (!std::isnan(jr))
    out.push_back({"held-out Jaccard", (std::isnan(js) ? "" : "SFS " + fixed(js, 3) + " -> ") + "refined " + fixed(jr, 3)});
  const double ds = number_at(r, P("/ground_truth/distance_mm/sfs/gt_to_model/mean"));
  const double dr = number_at(r, P("/ground_truth/distance_mm/refined/gt_to_model/mean"));
  const double dp = number_at(r, P("/ground_truth/distance_mm/refined/gt_to_model/p90"));
  if (!std::isnan(dr))
    out.push_back({"to ground truth", (std::isnan(ds) ? "" : "SFS " + fixed(ds, 1) + " mm -> ") + "refined " + fixed(dr, 1) +
                                          " mm (mean" + (std::isnan(dp) ? "" : ", p90 " + fixed(dp, 1) + " mm") + ")"});
  if (const double t = number_at(r, P("/timing_s/total")); !std::isnan(t)) out.push_back({"time", fixed(t, 1) + " s"});
  if (r.contains("model") && r["model"].is_object()) {
    const auto& m = r["model"];
    out.push_back({"model", std::to_string(m.value("vertices", 0)) + " vertices, " + std::to_string(m.value("triangles", 0)) +
                                " triangles" + (m.value("closed", false) && m.value("manifold", false) ? ", closed 2-manifold" : "")});
  }
  if (r.contains("skeleton_source") && r["skeleton_source"].is_string())
    out.push_back({"skeleton", r["skeleton_source"].get<std::string>()});
  // How much the masks disagree (the initial hull's outline gap) and how much carving tolerated.
  if (const double n = number_at(r, P("/initial_hull/mask_noise_px")); !std::isnan(n)) {
    const double tol = number_at(r, P("/initial_hull/noise_tolerance_px"));
    out.push_back({"masks' noise", fixed(n, 2) + " px" + (std::isnan(tol) ? "" : " (tolerated " + fixed(tol, 2) + " px)")});
  }
  // Whether the cameras' rotations were refined against the silhouettes (calibration_fit.hpp).
  if (r.contains("calibration") && r["calibration"].is_object() && r["calibration"].value("applied", false)) {
    const auto& c = r["calibration"];
    double most = 0;
    for (const auto& cam : c.value("cameras", nlohmann::json::array()))
      for (const auto& a : cam.value("rotation_deg", nlohmann::json::array()))
        if (a.is_number()) most = std::max(most, std::abs(a.get<double>()));
    out.push_back({"calibration", "cameras turned by up to " + fixed(most, 2) + " deg: the legs' gap " +
                                      fixed(c.value("gap_before_px", 0.0), 2) + " -> " + fixed(c.value("gap_after_px", 0.0), 2) + " px"});
  }
  for (const auto& w : r.value("warnings", nlohmann::json::array()))
    if (w.is_string()) out.push_back({"warning", w.get<std::string>(), true});
  return out;
}

std::vector<std::pair<std::string, std::string>> find_scalars(const nlohmann::json& j, int max_depth) {
  std::vector<std::pair<std::string, std::string>> out;
  scalars(j, "", max_depth, out);
  return out;
}

const Series* pick_series(const std::vector<Series>& s, const std::vector<std::string>& all) {
  for (const auto& x : s) {
    const std::string p = lower(x.path);
    if (std::all_of(all.begin(), all.end(), [&](const std::string& w) { return p.find(w) != std::string::npos; })) return &x;
  }
  return nullptr;
}

}  // namespace tt::ui
