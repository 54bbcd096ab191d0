#include "app/bench_accuracy.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "app/child_process.hpp"
#include "app/command.hpp"
#include "core/synth/subject.hpp"
#include "core/util/error.hpp"
#include "core/util/file_io.hpp"

namespace tt::app {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

void log(const std::string& s) { std::cerr << "[accuracy] " << s << std::endl; }

std::string fmt(const char* f, double v) {
  if (std::isnan(v)) return "—";
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

/// One capture of the matrix.
struct Case {
  std::string body, arms, motion, layout;
  int seed = 1;
  std::string noise = "none";
  std::string suffix() const { return noise == "none" ? "" : "-n" + noise; }
  std::string name() const { return body + "-" + arms + "-" + motion + "-" + layout + "-s" + std::to_string(seed) + suffix(); }
  std::string still_name() const { return body + "-" + arms + "-still-" + layout + "-s1" + suffix(); }
  bool still() const { return motion == "still"; }
};

// The moving cases' motions: wobble (back 4°, neck 8°, clavicles, shoulders and elbows 10°) and
// large (the paper's plaid, twice that).
std::string synth_motion(const std::string& m) { return m == "large" ? "plaid" : m; }

std::vector<Case> matrix(const AccuracyArgs& a) {
  const std::vector<std::string> bodies = {"mannequin", "makehuman", "cesiumman"};
  const std::vector<std::string> arms = a.quick ? std::vector<std::string>{"a"} : std::vector<std::string>{"down", "a", "out"};
  const std::vector<std::string> motions =
      a.quick ? std::vector<std::string>{"still", "wobble"} : std::vector<std::string>{"still", "wobble", "large"};
  const std::vector<std::string> layouts = a.quick ? std::vector<std::string>{"standard"} : std::vector<std::string>{"standard", "ring36"};
  std::vector<std::string> filters;
  for (std::stringstream ss(a.cases); ss.good();) {
    std::string f;
    std::getline(ss, f, ',');
    if (!f.empty()) filters.push_back(f);
  }
  auto wanted = [&](const Case& c) {
    if (filters.empty()) return true;
    for (const auto& f : filters)
      if (c.name().find(f) != std::string::npos) return true;
    return false;
  };
  std::vector<Case> out;
  for (const auto& b : bodies)
    for (const auto& l : layouts)
      for (const auto& ar : arms) {
        const Case still{b, ar, "still", l, 1, a.noise};
        std::vector<Case> moving;
        for (const auto& m : motions)
          for (int s = 1; m != "still" && s <= a.seeds; ++s)
            if (wanted(Case{b, ar, m, l, s, a.noise})) moving.push_back(Case{b, ar, m, l, s, a.noise});
        // A moving case needs its still case: the ceiling is that case's plain SFS.
        if (wanted(still) || !moving.empty()) out.push_back(still);
        out.insert(out.end(), moving.begin(), moving.end());
      }
  return out;
}

bool body_available(const std::string& body) {
  if (body == "mannequin") return true;
  const fs::path shared = synth::shared_data_dir(TT_SHARED_DATA_DEFAULT);
  return body == "makehuman" ? fs::exists(shared / "makehuman" / "base.obj")
                             : fs::exists(shared / "gltf_samples" / "CesiumMan.glb");
}

/// Generates the case's capture unless a capture of the same synth arguments is there.
fs::path make_capture(const Case& c, const fs::path& dir, json& row) {
  const fs::path folder = dir / "captures" / c.name();
  std::vector<std::string> args = {"synth", "--out", folder.string(), "--subject", c.body, "--arms", c.arms,
                                   "--motion", synth_motion(c.motion), "--layout", c.layout, "--render", "realistic",
                                   "--seed", std::to_string(c.seed), "--quiet", "--json"};
  if (c.noise != "none") args.insert(args.end(), {"--noise", "realistic"});
  if (c.noise == "masks") args.insert(args.end(), {"--calib-noise", "0", "--table-noise", "0"});
  const json stamp = args;
  const fs::path stamp_file = dir / "captures" / (c.name() + ".stamp.json");
  if (fs::exists(folder / "capture.json") && fs::exists(stamp_file) && read_json(stamp_file) == stamp) return folder;
  if (fs::exists(folder)) fs::remove_all(folder);
  fs::create_directories(folder.parent_path());
  const Child ch = run_self(args);
  row["synth_s"] = ch.wall_s;
  if (ch.status != 0) throw std::runtime_error("synth of " + c.name() + " failed (exit " + std::to_string(ch.status) + ")");
  write_json_atomic(stamp_file, stamp);
  return folder;
}

double at(const json& j, std::initializer_list<const char*> path) {
  const json* p = &j;
  for (const char* k : path) {
    if (!p->is_object() || !p->contains(k)) return std::nan("");
    p = &(*p)[k];
  }
  return p->is_number() ? p->get<double>() : std::nan("");
}

/// Reconstructs the case's capture and collects the figures of its row.
json run_case(const Case& c, const fs::path& dir, const std::vector<std::string>& extra) {
  json row = {{"case", c.name()}, {"body", c.body}, {"arms", c.arms}, {"motion", c.motion},
              {"layout", c.layout}, {"seed", c.seed}, {"noise", c.noise}};
  const fs::path cap = make_capture(c, dir, row);
  const fs::path proj = dir / "projects" / c.name();
  if (fs::exists(proj)) fs::remove_all(proj);
  std::vector<std::string> args = {"reconstruct", cap.string(), "--out", proj.string(), "--no-texture", "--quiet", "--json"};
  args.insert(args.end(), extra.begin(), extra.end());
  const Child ch = run_self(args);
  row["seconds"] = ch.wall_s;
  row["peak_mb"] = ch.peak_mb;
  if (ch.status != 0) {
    row["error"] = "reconstruct exit " + std::to_string(ch.status);
    return row;
  }
  const json r = json::parse(ch.out);
  row["sfs"] = at(r, {"heldout_jaccard", "sfs"});
  row["refined"] = at(r, {"heldout_jaccard", "refined"});
  row["gt_sfs_mm"] = at(r, {"ground_truth", "distance_mm", "sfs", "gt_to_model", "mean"});
  row["gt_mean_mm"] = at(r, {"ground_truth", "distance_mm", "refined", "gt_to_model", "mean"});
  row["gt_p90_mm"] = at(r, {"ground_truth", "distance_mm", "refined", "gt_to_model", "p90"});
  row["gt_per_vertex_mm"] = at(r, {"ground_truth", "distance_mm", "refined", "gt_to_model_per_vertex", "mean"});
  row["mask_noise_px"] = at(r, {"initial_hull", "mask_noise_px"});
  if (r.contains("ground_truth") && r["ground_truth"].contains("parts_mm")) {
    row["parts"] = r["ground_truth"]["parts_mm"]["refined"];
    row["parts_sfs"] = r["ground_truth"]["parts_mm"]["sfs"];
  }
  return row;
}

const char* kParts[] = {"hands", "forearms", "upper_arms", "head", "trunk", "legs"};

/// Ceiling from the still case and the acceptance checks of issue "No limb lost".
void judge(json& row, const json* still_row) {
  const double sfs = row.value("sfs", std::nan("")), ref = row.value("refined", std::nan(""));
  const double ceiling = still_row ? still_row->value("sfs", std::nan("")) : std::nan("");
  row["ceiling"] = ceiling;
  row["gt_ceiling_mm"] = still_row ? still_row->value("gt_sfs_mm", std::nan("")) : std::nan("");
  json fails = json::array();
  if (std::isnan(ref)) fails.push_back("no result");
  if (row["motion"] == "still") {
    if (ref < sfs) fails.push_back("below plain SFS");
  } else {
    if (ref < ceiling - 0.015) fails.push_back("more than 0.015 below the ceiling");
    if (ref < sfs + 0.05) fails.push_back("less than SFS + 0.05");
  }
  if (row.value("gt_mean_mm", 1e9) > 3.0) fails.push_back("GT mean > 3 mm");
  double worst = 0;
  std::string worst_part;
  if (row.contains("parts") && row["parts"].is_object())
    for (const char* p : kParts) {
      const double v = at(row["parts"], {p, "p90"});
      if (v > worst) worst = v, worst_part = p;
    }
  row["worst_part"] = worst_part;
  row["worst_part_p90_mm"] = worst;
  // The same part in the still case's plain SFS: what silhouettes alone reach there (concave
  // parts such as a face stay above any silhouette method's p90).
  row["worst_part_ceiling_p90_mm"] = still_row && still_row->contains("parts_sfs") && !worst_part.empty()
                                         ? at((*still_row)["parts_sfs"], {worst_part.c_str(), "p90"})
                                         : std::nan("");
  if (worst > 10.0) fails.push_back(worst_part + " p90 > 10 mm");
  row["fails"] = fails;
  row["pass"] = fails.empty();
}

std::string markdown(const json& suite) {
  std::ostringstream o;
  o << "| case | SFS | refined | ceiling | GT mean / p90 mm (ceiling) | hands p90 / complete | forearms p90 / complete | worst part p90 (ceiling) | mask noise px | time s | peak MB | pass |\n"
    << "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|\n";
  for (const json& r : suite["rows"]) {
    auto part = [&](const char* p) {
      if (!r.contains("parts") || !r["parts"].is_object()) return std::string("—");
      return fmt("%.1f", at(r["parts"], {p, "p90"})) + " / " + fmt("%.2f", at(r["parts"], {p, "completeness"}));
    };
    o << "| " << r["case"].get<std::string>() << " | " << fmt("%.3f", r.value("sfs", std::nan(""))) << " | "
      << fmt("%.3f", r.value("refined", std::nan(""))) << " | " << fmt("%.3f", r.value("ceiling", std::nan(""))) << " | "
      << fmt("%.1f", r.value("gt_mean_mm", std::nan(""))) << " / " << fmt("%.1f", r.value("gt_p90_mm", std::nan("")))
      << " (" << fmt("%.1f", r.value("gt_ceiling_mm", std::nan(""))) << ") | " << part("hands") << " | " << part("forearms")
      << " | " << r.value("worst_part", std::string()) << " " << fmt("%.1f", r.value("worst_part_p90_mm", std::nan("")))
      << " (" << fmt("%.1f", r.value("worst_part_ceiling_p90_mm", std::nan(""))) << ") | "
      << fmt("%.2f", r.value("mask_noise_px", std::nan(""))) << " | " << fmt("%.0f", r.value("seconds", std::nan(""))) << " | "
      << fmt("%.0f", r.value("peak_mb", std::nan("")))
      << " | " << (r.value("pass", false) ? "yes" : "**no**: " + r["fails"].dump()) << " |\n";
  }
  o << "\n" << suite["passed"].get<int>() << " of " << suite["rows"].size() << " cases pass; "
    << suite["skipped"].dump() << " skipped; " << fmt("%.0f", suite["wall_s"].get<double>()) << " s in all.\n";
  return o.str();
}

}  // namespace

int run_accuracy(const AccuracyArgs& a) {
  const auto t0 = std::chrono::steady_clock::now();
  if (a.seeds < 1 || a.seeds > 10) input_error("--seeds: must be between 1 and 10");
  const fs::path dir = a.out.empty() ? fs::read_symlink("/proc/self/exe").parent_path().parent_path() / "bench" / "accuracy" : a.out;
  fs::create_directories(dir);
  const std::vector<Case> cases = matrix(a);
  if (cases.empty()) input_error("--cases: no case of the matrix matches '" + a.cases + "'");
  json suite = {{"rows", json::array()}, {"skipped", json::array()}, {"reconstruct_args", a.reconstruct_args}, {"noise", a.noise}};
  std::map<std::string, json> still_rows;
  int passed = 0, k = 0;
  for (const Case& c : cases) {
    ++k;
    if (interrupt_token().stop_requested()) throw Cancelled();
    if (!body_available(c.body)) {
      suite["skipped"].push_back(c.name() + " (no shared data for " + c.body + ")");
      continue;
    }
    log("[" + std::to_string(k) + "/" + std::to_string(cases.size()) + "] " + c.name());
    json row = run_case(c, dir, a.reconstruct_args);
    if (c.still()) still_rows[c.name()] = row;
    const auto s = still_rows.find(c.still_name());
    judge(row, s == still_rows.end() ? nullptr : &s->second);
    passed += row["pass"].get<bool>() ? 1 : 0;
    log(c.name() + ": SFS " + fmt("%.3f", row.value("sfs", std::nan(""))) + ", refined " +
        fmt("%.3f", row.value("refined", std::nan(""))) + ", ceiling " + fmt("%.3f", row.value("ceiling", std::nan(""))) +
        ", GT " + fmt("%.1f mm", row.value("gt_mean_mm", std::nan(""))) + (row["pass"].get<bool>() ? "" : ", FAILS " + row["fails"].dump()));
    suite["rows"].push_back(row);
  }
  suite["passed"] = passed;
  suite["wall_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  write_json_atomic(dir / "accuracy.json", suite);
  const std::string md = markdown(suite);
  write_file_atomic(dir / "accuracy.md", md);
  log("wrote " + (dir / "accuracy.json").string() + " and accuracy.md");
  if (a.json) std::cout << suite.dump(2) << "\n";
  else std::cout << md;
  return 0;
}

}  // namespace tt::app
