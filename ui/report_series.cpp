#include "ui/report_series.hpp"

#include <algorithm>
#include <cctype>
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
