// turntable bench [--quick] [--out DIR] [--repeat N] [--json]: the benchmark suite (issue
// "Benchmarks"). Generates synthetic mannequin captures into DIR (default build/bench, reused when
// their options match), then measures in the same run:
//  - stages in process (medians of N runs): hull at 10/5/2.5 mm, the CPU against the GL
//    silhouette rasteriser, the fast optimiser against Powell (time to reach the same E_sil from
//    the true pose + 10° noise on arms and back, with the true model);
//  - the full pipeline (`turntable reconstruct` as child processes of this executable, so each
//    configuration has its own peak resident memory from wait4's rusage): every stage's time,
//    tracking/refinement per iteration, total; scaling in frames and image size with the fitted
//    exponents time ~ frames^a, pixels^b (least squares on logs).
// Writes DIR/bench.json and DIR/bench.md (Markdown table with the machine and the paper's figures).
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <iostream>
#include <random>
#include <sstream>
#include <thread>

#include "app/bench_accuracy.hpp"
#include "app/bench_studio.hpp"
#include "app/bench_util.hpp"
#include "app/child_process.hpp"
#include "app/command.hpp"
#include "core/body/skinning.hpp"
#include "core/capture/capture.hpp"
#include "core/hull/visual_hull.hpp"
#include "core/render/gl_context.hpp"
#include "core/silhouette/capture_silhouettes.hpp"
#include "core/synth/synth.hpp"
#include "core/track/raster.hpp"
#include "core/track/silhouette_renderer.hpp"
#include "core/track/tracker.hpp"
#include "core/util/error.hpp"
#include "core/util/file_io.hpp"

namespace {

using namespace tt;
namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;
using tt::app::run_self;

double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

void log(const std::string& s) { std::cerr << "[bench] " << s << std::endl; }

using tt::app::fmt;
using tt::app::median;

double self_peak_mb() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return static_cast<double>(ru.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}

/// Slope of log(y) against log(x) by least squares (the growth exponent).
double log_slope(const std::vector<double>& x, const std::vector<double>& y) {
  const size_t n = x.size();
  if (n < 2) return std::nan("");
  double mx = 0, my = 0;
  for (size_t i = 0; i < n; ++i) mx += std::log(x[i]), my += std::log(y[i]);
  mx /= n, my /= n;
  double sxy = 0, sxx = 0;
  for (size_t i = 0; i < n; ++i) {
    const double dx = std::log(x[i]) - mx;
    sxy += dx * (std::log(y[i]) - my);
    sxx += dx * dx;
  }
  return sxx > 0 ? sxy / sxx : std::nan("");
}

// ---- machine --------------------------------------------------------------------------------

json machine_info() {
  json m;
  m["cores"] = std::thread::hardware_concurrency();
  std::ifstream cpu("/proc/cpuinfo");
  std::string line;
  while (std::getline(cpu, line))
    if (line.rfind("model name", 0) == 0) {
      m["cpu"] = line.substr(line.find(':') + 2);
      break;
    }
  if (!m.contains("cpu")) m["cpu"] = "unknown";
  std::ifstream mem("/proc/meminfo");
  while (std::getline(mem, line))
    if (line.rfind("MemTotal:", 0) == 0) {
      m["memory_gb"] = std::stod(line.substr(9)) / (1024.0 * 1024.0);
      break;
    }
  double load[3] = {0, 0, 0};
  if (getloadavg(load, 3) == 3) m["load_average_1_5_15min"] = {load[0], load[1], load[2]};
  try {
    m["gl"] = render::create_headless_context()->description();
  } catch (const std::exception& e) {
    m["gl"] = std::string("none (") + e.what() + ")";
  }
  return m;
}

// ---- captures -------------------------------------------------------------------------------

/// A synthetic mannequin capture (wobble) in dir/captures, reused when its stamp matches.
fs::path make_capture(const fs::path& dir, int frames, int w, int h, json& synth_log) {
  const std::string name = "wobble_" + std::to_string(frames) + "f_" + std::to_string(w) + "x" + std::to_string(h);
  const fs::path folder = dir / "captures" / name;
  const json stamp = {{"subject", "mannequin"}, {"motion", "wobble"}, {"frames", frames},
                      {"width", w},             {"height", h},        {"seed", 1}};
  const fs::path stamp_file = folder / "bench_stamp.json";
  if (fs::exists(folder / "capture.json") && fs::exists(stamp_file) && read_json(stamp_file) == stamp) {
    log("capture " + name + ": reused");
    return folder;
  }
  if (fs::exists(folder)) fs::remove_all(folder);
  synth::SynthOptions o;
  o.frames = frames;
  o.width = w;
  o.height = h;
  log("capture " + name + ": generating");
  const auto r = synth::generate(o, folder, JobContext{});
  write_json_atomic(stamp_file, stamp);
  synth_log[name] = r.seconds;
  log("capture " + name + ": " + fmt("%.1f s", r.seconds));
  return folder;
}

std::vector<Eigen::VectorXd> true_poses(const fs::path& cap) {
  const auto& s = synth::mannequin().model.skeleton;
  std::vector<Eigen::VectorXd> out;
  const json gt = read_json(cap / "ground_truth" / "joint_angles.json");
  for (const auto& f : gt.at("frames")) out.push_back(body::pose_from_json(s, f.at("pose"), "joint_angles.json"));
  return out;
}

// ---- stage benchmarks (in process) ----------------------------------------------------------

json bench_hull(const fs::path& cap_dir, int repeats, int fine_repeats) {
  const auto cap = capture::read_capture(cap_dir);
  std::vector<int> frames;
  for (int t = 0; t < static_cast<int>(cap.frames.size()); ++t) frames.push_back(t);
  const auto sils = silhouette::load_silhouettes(cap, cap.reconstruct_cameras(), frames, 0.f, {}, {});
  const std::vector<hull::Piece> pieces{hull::capture_piece(cap, sils)};
  json out = json::array();
  for (double mm : {10.0, 5.0, 2.5}) {
    hull::Options opt;
    opt.voxel_m = mm / 1000.0;
    std::vector<double> t;
    hull::Stats st;
    size_t tris = 0;
    const int runs = mm < 3 ? fine_repeats : repeats;
    for (int r = 0; r < runs; ++r) {
      const auto t0 = Clock::now();
      const auto m = hull::extract(pieces, opt, {}, &st);
      t.push_back(since(t0));
      tris = m.triangles.size();
    }
    out.push_back({{"voxel_mm", mm},
                   {"seconds", median(t)},
                   {"runs", runs},
                   {"triangles", tris},
                   {"points_evaluated", st.points_evaluated},
                   {"surface_cells", st.surface_cells},
                   {"peak_rss_mb_process", self_peak_mb()}});
    log("hull " + fmt("%.1f mm: ", mm) + fmt("%.3f s", median(t)) + ", " + std::to_string(tris) + " triangles");
  }
  return out;
}

json bench_raster(const fs::path& cap_dir, int repeats) {
  const auto cap = capture::read_capture(cap_dir);
  const auto in = track::make_track_input(cap);
  const auto truth = true_poses(cap_dir);
  const auto& model = synth::mannequin().model;
  std::vector<std::vector<geometry::Vec3f>> posed;
  for (const auto& th : truth) posed.push_back(body::pose_mesh(model, th).vertices);
  json out;
  std::vector<cv::Mat> cpu_masks;
  double cpu_ms = 0;
  for (auto backend : {track::RenderBackend::kCpu, track::RenderBackend::kGl}) {
    const std::string name = track::backend_name(backend);
    try {
      const auto r = track::make_silhouette_renderer(backend, model.rest);
      track::MaskBuffer buf;
      r->render(posed[0], in.camera(0), in.camera_from_table(0, 0), buf);  // warm-up (GL: context)
      std::vector<double> per;
      long long differ = 0, subject = 0;
      for (int rep = 0; rep < repeats; ++rep) {
        int n = 0;
        const auto t0 = Clock::now();
        for (int t = 0; t < in.frame_count(); ++t)
          for (int k = 0; k < in.view_count(); ++k, ++n) {
            r->render(posed[static_cast<size_t>(t)], in.camera(k), in.camera_from_table(k, t), buf);
            if (rep == 0) {
              if (backend == track::RenderBackend::kCpu) {
                cpu_masks.push_back(buf.mask.clone());
              } else {
                cv::Mat x;
                cv::bitwise_xor(buf.mask > 0, cpu_masks[static_cast<size_t>(n)] > 0, x);
                differ += cv::countNonZero(x);
                subject += cv::countNonZero(cpu_masks[static_cast<size_t>(n)]);
              }
            }
          }
        per.push_back(1e3 * since(t0) / n);
      }
      const double ms = median(per);
      json j = {{"ms_per_silhouette", ms},
                {"silhouettes", in.frame_count() * in.view_count()},
                {"width", in.camera(0).width},
                {"height", in.camera(0).height},
                {"vertices", model.rest.vertices.size()},
                {"triangles", model.rest.triangles.size()}};
      if (backend == track::RenderBackend::kCpu) cpu_ms = ms;
      else {
        j["pixels_differing_from_cpu"] = differ;
        j["fraction_of_subject_pixels"] = subject ? static_cast<double>(differ) / subject : 0.0;
        out["gl_over_cpu_time"] = ms / cpu_ms;
      }
      out[name] = j;
      log("rasterise " + name + ": " + fmt("%.2f ms", ms) + " per 800x600 silhouette");
    } catch (const std::exception& e) {
      out[name] = {{"error", e.what()}};
      log("rasterise " + name + ": unavailable (" + e.what() + ")");
    }
  }
  return out;
}

/// Seconds at which a curve first reaches E_sil <= target at full resolution (NaN if never).
double time_to_reach(const track::TrackResult& r, double target) {
  for (const auto& c : r.curve)
    if (c.level_factor == 1 && c.energy.sil <= target * (1 + 1e-9)) return c.seconds;
  return r.final.sil <= target * (1 + 1e-9) ? r.seconds : std::nan("");
}

json bench_optimisers(const fs::path& cap_dir, int frames, int powell_iterations, int fast_repeats) {
  const auto cap = capture::read_capture(cap_dir);
  auto in = track::make_track_input(cap);
  auto truth = true_poses(cap_dir);
  in.frames.resize(static_cast<size_t>(frames));
  in.masks.resize(static_cast<size_t>(frames));
  truth.resize(static_cast<size_t>(frames));
  const auto& model = synth::mannequin().model;
  const auto& s = model.skeleton;
  std::mt19937 rng(42);
  std::normal_distribution<double> noise(0.0, 10.0);
  std::vector<Eigen::VectorXd> init = truth;
  for (auto& th : init)
    for (int b = 0; b < s.bone_count(); ++b) {
      const std::string& n = s.bones[static_cast<size_t>(b)].name;
      bool arm_or_back = false;
      for (const char* part : {"humerus", "radius", "clavicle", "back", "thorax"})
        arm_or_back = arm_or_back || n.find(part) != std::string::npos;
      if (!arm_or_back) continue;
      for (size_t j = 0; j < s.bones[static_cast<size_t>(b)].dofs.size(); ++j) th[s.dof_offset(b) + static_cast<int>(j)] += noise(rng);
    }
  track::TrackOptions fo, po;
  po.optimizer = track::Optimizer::kPowell;
  po.powell.max_iterations = powell_iterations;
  std::vector<track::TrackResult> fast;
  for (int r = 0; r < fast_repeats; ++r) fast.push_back(track::track(model, in, init, fo, JobContext{}));
  log("fast optimiser: " + fmt("E_sil %.5f", fast[0].final.sil) + fmt(" in %.2f s", fast[0].seconds));
  log("Powell (" + std::to_string(powell_iterations) + " iterations over " + std::to_string(frames) + " frames)...");
  const auto w = track::track(model, in, init, po, JobContext{});
  log("Powell: " + fmt("E_sil %.5f", w.final.sil) + fmt(" in %.1f s", w.seconds));
  // The energy both reached: the higher of the two finals; each one's time to first get there.
  const double target = std::max(fast[0].final.sil, w.final.sil);
  std::vector<double> tf, tall;
  for (const auto& f : fast) tf.push_back(time_to_reach(f, target)), tall.push_back(f.seconds);
  const double t_fast = median(tf), t_powell = time_to_reach(w, target);
  const track::TrackProblem p(model, in, {});
  return {{"frames", frames},
          {"views", in.view_count()},
          {"width", in.camera(0).width},
          {"height", in.camera(0).height},
          {"start", "true pose + N(0, 10 deg) on arms and back"},
          {"E_sil_initial", fast[0].initial.sil},
          {"E_sil_truth", p.energy(truth).sil},
          {"fast", {{"E_sil", fast[0].final.sil}, {"seconds", median(tall)}, {"runs", fast_repeats}}},
          {"powell", {{"E_sil", w.final.sil}, {"seconds", w.seconds}, {"iterations", powell_iterations},
                      {"evaluations", w.evaluations}}},
          {"target_E_sil", target},
          {"fast_seconds_to_target", t_fast},
          {"powell_seconds_to_target", t_powell},
          {"powell_over_fast", t_powell / t_fast}};
}

// ---- full pipeline (child processes) --------------------------------------------------------

const char* kStages[] = {"segment", "sfs_hull", "initial_hull", "fit", "skin", "final_track", "texture", "export", "total"};

/// `turntable reconstruct` on a capture, `runs` times (fresh project, no reuse): medians.
json bench_reconstruct(const fs::path& cap, const fs::path& proj_root, int iterations, int runs,
                       const std::string& backend) {
  std::map<std::string, std::vector<double>> t;
  std::vector<double> peak, wall, track_it, refine_it;
  json last_report, failures = json::array();
  for (int r = 0; r < runs; ++r) {
    const fs::path proj = proj_root / ("run" + std::to_string(r));
    if (fs::exists(proj)) fs::remove_all(proj);
    const auto c = run_self({"reconstruct", cap.string(), "--out", proj.string(), "--iterations", std::to_string(iterations),
                             "--backend", backend, "--no-reuse", "--json"});
    if (c.status != 0) {
      failures.push_back({{"run", r}, {"exit_status", c.status}});
      log("reconstruct " + cap.filename().string() + " run " + std::to_string(r) + " FAILED (exit " +
          std::to_string(c.status) + ")");
      continue;
    }
    json rep;
    try {
      rep = json::parse(c.out);
    } catch (const std::exception& e) {
      failures.push_back({{"run", r}, {"error", std::string("report not JSON: ") + e.what()}});
      continue;
    }
    const auto& ts = rep.at("timing_s");
    for (const char* s : kStages)
      if (ts.contains(s) && ts[s].is_number()) t[s].push_back(ts[s].get<double>());
    for (const auto& it : ts.value("iterations", json::array())) {
      if (it.contains("track")) track_it.push_back(it["track"].get<double>());
      if (it.contains("refine")) refine_it.push_back(it["refine"].get<double>());
    }
    peak.push_back(c.peak_mb);
    wall.push_back(c.wall_s);
    last_report = rep;
    log("reconstruct " + cap.filename().string() + fmt(": %.1f s", ts.value("total", 0.0)) +
        fmt(", peak %.0f MB", c.peak_mb));
  }
  json out = {{"capture", cap.filename().string()}, {"iterations", iterations}, {"backend", backend},
              {"runs", static_cast<int>(wall.size())}, {"failures", failures}};
  if (wall.empty()) return out;
  json st;
  for (const auto& [k, v] : t) st[k] = median(v);
  st["track_per_iteration"] = median(track_it);
  st["refine_per_iteration"] = median(refine_it);
  out["seconds"] = st;
  out["process_wall_s"] = median(wall);
  out["peak_rss_mb"] = *std::max_element(peak.begin(), peak.end());
  if (last_report.contains("heldout_jaccard")) out["heldout_jaccard"] = last_report["heldout_jaccard"];
  return out;
}

double seconds_of(const json& r, const char* key) {
  return r.contains("seconds") && r["seconds"].contains(key) ? r["seconds"][key].get<double>() : std::nan("");
}

// ---- report ---------------------------------------------------------------------------------

std::string cell(double v, const char* f = "%.2f") { return std::isnan(v) ? "—" : fmt(f, v); }
double num(const json& j, const char* k) { return j.contains(k) && j[k].is_number() ? j[k].get<double>() : std::nan(""); }

std::string markdown(const json& b) {
  std::ostringstream md;
  const auto& m = b["machine"];
  md << "Machine: " << m["cores"].get<unsigned>() << " cores (" << m["cpu"].get<std::string>() << "), "
     << fmt("%.0f GB", num(m, "memory_gb")) << " RAM; GL: " << m["gl"].get<std::string>() << ". Mode: "
     << (b["quick"].get<bool>() ? "--quick" : "full") << ", medians of " << b["repeat"] << " runs"
     << " (full pipeline: " << b["pipeline"]["runs"] << "), " << b["wall_s"].get<double>() << " s in all.\n\n";
  const auto& p = b["pipeline"];
  md << "Full pipeline, mannequin 30 frames x 2 cameras 800x600, " << p["iterations"] << " iterations, "
     << p["backend"].get<std::string>() << " rasteriser (`turntable reconstruct`):\n\n";
  md << "| stage | ours (s) | paper (2009, 1 core) |\n|---|---:|---:|\n";
  const std::pair<const char*, const char*> rows[] = {
      {"segment", ""},      {"initial_hull", ""}, {"sfs_hull", ""},  {"fit", ""},
      {"skin", ""},         {"track_per_iteration", "16 min (960 s)"}, {"refine_per_iteration", "2 min (120 s)"},
      {"final_track", ""},  {"texture", ""},      {"export", ""},       {"total", ""}};
  for (const auto& [k, paper] : rows)
    md << "| " << k << " | " << cell(seconds_of(p, k)) << " | " << (*paper ? paper : "—") << " |\n";
  md << "| peak resident memory | " << cell(num(p, "peak_rss_mb"), "%.0f MB") << " | — |\n\n";
  const auto& o = b["optimisers"];
  const auto& r = b["raster"];
  md << "Side by side (same run):\n\n| comparison | figure |\n|---|---|\n";
  if (o.contains("powell_over_fast"))
    md << "| fast vs Powell, time to the same E_sil (" << o["frames"] << " frames x " << o["views"]
       << " views, true pose + 10° on arms/back; Powell " << o["powell"]["iterations"] << " iterations) | "
       << cell(num(o, "powell_over_fast"), "%.0fx") << " faster (" << cell(num(o, "fast_seconds_to_target"))
       << " s vs " << cell(num(o, "powell_seconds_to_target"), "%.1f") << " s to E_sil " << cell(num(o, "target_E_sil"), "%.5f")
       << "; finals fast " << cell(num(o["fast"], "E_sil"), "%.5f") << ", Powell " << cell(num(o["powell"], "E_sil"), "%.5f")
       << ") |\n";
  if (r["cpu"].contains("ms_per_silhouette"))
    md << "| CPU rasteriser, one 800x600 silhouette (" << r["cpu"]["triangles"] << " triangles) | "
       << cell(num(r["cpu"], "ms_per_silhouette"), "%.2f") << " ms |\n";
  if (r["gl"].contains("ms_per_silhouette"))
    md << "| GL rasteriser (EGL), the same | " << cell(num(r["gl"], "ms_per_silhouette"), "%.2f") << " ms (GL/CPU "
       << cell(num(r, "gl_over_cpu_time"), "%.2f") << "x; " << r["gl"]["pixels_differing_from_cpu"]
       << " pixels differ over all views) |\n";
  else
    md << "| GL rasteriser (EGL) | unavailable |\n";
  const auto& h = b["hull"];
  for (size_t i = 0; i < h.size(); ++i)
    md << "| hull " << fmt("%.1f mm", num(h[i], "voxel_mm")) << " (30 x 2 views) | " << cell(num(h[i], "seconds"), "%.3f")
       << " s, " << h[i]["triangles"] << " triangles"
       << (i ? ", " + cell(num(h[i], "seconds") / num(h[i - 1], "seconds")) + "x the previous" : std::string()) << " |\n";
  const auto& s = b["scaling"];
  md << "\nScaling of the full pipeline (" << s["iterations"] << " iterations; one run per point except the "
     << "30-frame 800x600 point):\n\n| frames | size | total (s) | track/iteration (s) | peak memory (MB) |\n"
     << "|---:|---|---:|---:|---:|\n";
  for (const auto& pt : s["points"])
    md << "| " << pt["frames"] << " | " << pt["width"] << "x" << pt["height"] << " | " << cell(num(pt, "total")) << " | "
       << cell(num(pt, "track_per_iteration")) << " | " << cell(num(pt, "peak_rss_mb"), "%.0f") << " |\n";
  md << "\nFitted exponents: total time ~ frames^" << cell(num(s, "a_frames")) << " (target ≤ 1.15), pixels^"
     << cell(num(s, "b_pixels")) << " (target ≤ 1.1); tracking per iteration ~ frames^" << cell(num(s, "a_frames_track"))
     << ", pixels^" << cell(num(s, "b_pixels_track")) << ".\n\n"
     << "Paper (Birkbeck, Cobzas, Jagersand 2009): 16 min per tracking iteration and 2 min per refinement on a single "
        "core of 2009; ours: "
     << cell(seconds_of(p, "track_per_iteration")) << " s and " << cell(seconds_of(p, "refine_per_iteration"))
     << " s on the machine above.\n";
  return md.str();
}

struct Args {
  bool quick = false, json = false, accuracy = false, studio = false;
  double idle_s = 0;
  std::string out, backend = "cpu", cases, reconstruct_args, noise = "none";
  int repeat = 0, seeds = 1;
};

int run_bench(const Args& a) {
  if (a.accuracy) {
    std::vector<std::string> extra;
    std::istringstream words(a.reconstruct_args);
    for (std::string w; words >> w;) extra.push_back(w);
    return tt::app::run_accuracy({a.out, a.cases, a.seeds, a.quick, a.noise, a.json, extra});
  }
  const auto t_all = Clock::now();
  const fs::path exe = fs::read_symlink("/proc/self/exe");
  const fs::path dir = a.out.empty() ? exe.parent_path().parent_path() / "bench" : fs::path(a.out);
  fs::create_directories(dir);
  const int rep = a.repeat > 0 ? a.repeat : (a.quick ? 3 : 5);
  const int pipe_runs = a.repeat > 0 ? a.repeat : (a.quick ? 1 : 3);
  constexpr int kIterations = 4;
  if (a.studio) {  // the demo capture: the built-in mannequin wobbling, 30 frames at 800x600
    json synth_log;
    const fs::path cap = make_capture(dir, 30, 800, 600, synth_log);
    const double idle_s = a.idle_s > 0 ? a.idle_s : (a.quick ? 5 : 10);
    return tt::app::run_studio_bench({dir, cap, pipe_runs, idle_s, a.json, machine_info()});
  }
  json b;
  b["quick"] = a.quick;
  b["repeat"] = rep;
  b["machine"] = machine_info();
  log("machine: " + std::to_string(b["machine"]["cores"].get<unsigned>()) + " cores, " +
      b["machine"]["cpu"].get<std::string>() + "; GL " + b["machine"]["gl"].get<std::string>());

  json synth_log;
  const fs::path main_cap = make_capture(dir, 30, 800, 600, synth_log);
  b["hull"] = bench_hull(main_cap, rep, a.quick ? 1 : rep);
  b["raster"] = bench_raster(main_cap, a.quick ? 2 : rep);
  b["optimisers"] = bench_optimisers(main_cap, 4, a.quick ? 4 : 10, a.quick ? 1 : rep);
  log(fmt("fast vs Powell to the same E_sil: %.0fx", b["optimisers"]["powell_over_fast"].get<double>()));
  b["peak_rss_mb_stages_process"] = self_peak_mb();

  b["pipeline"] = bench_reconstruct(main_cap, dir / "projects" / "main", kIterations, pipe_runs, a.backend);

  // Scaling: frames at 800x600, sizes at 30 frames (the 30-frame 800x600 point is the run above).
  const std::vector<int> frame_set = a.quick ? std::vector<int>{15, 30} : std::vector<int>{15, 30, 60, 120};
  const std::vector<std::pair<int, int>> size_set =
      a.quick ? std::vector<std::pair<int, int>>{{400, 300}, {800, 600}}
              : std::vector<std::pair<int, int>>{{400, 300}, {800, 600}, {1600, 1200}};
  const int scale_iterations = kIterations;
  json points = json::array();
  auto point = [&](int f, int w, int h) -> json {
    json r;
    if (f == 30 && w == 800 && h == 600 && scale_iterations == kIterations) r = b["pipeline"];
    else {
      const fs::path cap = make_capture(dir, f, w, h, synth_log);
      r = bench_reconstruct(cap, dir / "projects" / cap.filename(), scale_iterations, 1, a.backend);
    }
    return {{"frames", f}, {"width", w}, {"height", h}, {"total", seconds_of(r, "total")},
            {"track_per_iteration", seconds_of(r, "track_per_iteration")},
            {"refine_per_iteration", seconds_of(r, "refine_per_iteration")},
            {"peak_rss_mb", r.value("peak_rss_mb", std::nan(""))}};
  };
  std::vector<double> fx, ft, ftr, px, pt, ptr;
  for (int f : frame_set) {
    const json p = point(f, 800, 600);
    points.push_back(p);
    if (!std::isnan(num(p, "total"))) fx.push_back(f), ft.push_back(num(p, "total")), ftr.push_back(num(p, "track_per_iteration"));
  }
  for (const auto& [w, h] : size_set) {
    const json p = (w == 800) ? points[1] : point(30, w, h);
    if (w != 800) points.push_back(p);
    if (!std::isnan(num(p, "total")))
      px.push_back(static_cast<double>(w) * h), pt.push_back(num(p, "total")), ptr.push_back(num(p, "track_per_iteration"));
  }
  b["scaling"] = {{"iterations", scale_iterations}, {"points", points},
                  {"a_frames", log_slope(fx, ft)},  {"b_pixels", log_slope(px, pt)},
                  {"a_frames_track", log_slope(fx, ftr)}, {"b_pixels_track", log_slope(px, ptr)}};
  log(fmt("scaling: time ~ frames^%.2f", num(b["scaling"], "a_frames")) + fmt(", pixels^%.2f", num(b["scaling"], "b_pixels")));
  b["synth_seconds"] = synth_log;
  b["wall_s"] = since(t_all);

  write_json_atomic(dir / "bench.json", b);
  const std::string md = markdown(b);
  write_file_atomic(dir / "bench.md", md);
  log("wrote " + (dir / "bench.json").string() + " and bench.md" + fmt(" (%.0f s)", b["wall_s"].get<double>()));
  if (a.json) std::cout << b.dump(2) << "\n";
  else std::cout << md;
  return 0;
}

tt::app::Registrar reg("bench",
                       "Benchmark suite: stages, fast vs Powell, CPU vs GL rasteriser, hull voxel sizes, full "
                       "pipeline with peak memory, scaling exponents; writes bench.json and bench.md",
                       [](CLI::App& sub) -> tt::app::RunFn {
                         auto a = std::make_shared<Args>();
                         sub.add_flag("--quick", a->quick, "Fewer repeats and a smaller scaling set (< 3 min on 2 cores)");
                         sub.add_option("--out", a->out, "Folder for the captures, projects and results (default build/bench)");
                         sub.add_option("--repeat", a->repeat, "Runs per measurement (default 5, quick 3; pipeline 3, quick 1)")
                             ->check(CLI::Range(1, 50));
                         sub.add_option("--backend", a->backend, "Silhouette renderer of the pipeline runs: cpu | gl")
                             ->check(CLI::IsMember({"cpu", "gl"}))->capture_default_str();
                         sub.add_flag("--json", a->json, "Print bench.json (accuracy.json) on standard output instead of the table");
                         sub.add_flag("--accuracy", a->accuracy,
                                      "The accuracy suite instead: bodies x arm poses x still/wobble/large motion x camera "
                                      "layouts, realistic rendering; writes accuracy.json and accuracy.md (--quick: A-pose, "
                                      "standard layout, still and wobble)");
                         sub.add_flag("--studio", a->studio,
                                      "The studio's figures instead: the loop in the headless studio against `turntable "
                                      "reconstruct` on the demo capture, frame times while it runs, the idle studio's CPU; "
                                      "writes studio_bench.json and studio_bench.md (runs: --repeat, default 3, quick 1)");
                         sub.add_option("--idle-seconds", a->idle_s, "Studio figures: how long the idle studio is measured "
                                                                     "(default 10 s, quick 5 s)")
                             ->check(CLI::Range(1.0, 600.0));
                         sub.add_option("--cases", a->cases, "Accuracy suite: only the cases whose name contains one of "
                                                             "these comma-separated words (e.g. makehuman,ring36)");
                         sub.add_option("--noise", a->noise, "Accuracy suite: every capture's noise: none, masks (the "
                                                             "masks' noise alone) or realistic (masks, colour, calibration "
                                                             "and table angles: synth --noise realistic)")
                             ->check(CLI::IsMember({"none", "masks", "realistic"}))->capture_default_str();
                         sub.add_option("--seeds", a->seeds, "Accuracy suite: motion seeds per moving case")
                             ->check(CLI::Range(1, 10))->capture_default_str();
                         sub.add_option("--reconstruct-args", a->reconstruct_args,
                                        "Accuracy suite: extra flags for every reconstruct run (one string, e.g. "
                                        "\"--iterations 5\")");
                         return [a] { return run_bench(*a); };
                       });

}  // namespace
