#pragma once
// Numeric series and scalars found in report.json, for the plots and summary panels. The panel
// does not assume one layout: any array of numbers, and any array of objects with numeric
// fields, becomes a series named by its JSON path ("iterations.energy").
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace tt::ui {

struct Series {
  std::string path;
  std::vector<float> values;
};

std::vector<Series> find_series(const nlohmann::json& j);
/// Scalars (numbers, strings, booleans) with their paths, at most `max_depth` levels deep.
std::vector<std::pair<std::string, std::string>> find_scalars(const nlohmann::json& j, int max_depth = 4);

/// The Summary page's headline, figures first: quality, held-out Jaccard (SFS -> refined),
/// distance to the ground truth where known, time, model, skeleton, then every warning
/// (warn = true for the warnings and a poor quality).
struct SummaryLine {
  std::string label, value;
  bool warn = false;
};
std::vector<SummaryLine> summary_headline(const nlohmann::json& report);

/// The first series whose lower-case path contains every word of `all` (empty when none).
const Series* pick_series(const std::vector<Series>& s, const std::vector<std::string>& all);

}  // namespace tt::ui
