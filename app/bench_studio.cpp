#include "app/bench_studio.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <sstream>
#include <stdexcept>

#include "app/bench_util.hpp"
#include "app/child_process.hpp"
#include "core/util/file_io.hpp"

namespace tt::app {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// What the acceptance of issue 24 asks of the studio.
constexpr double kIdleCpuShareMax = 0.05, kLoopRatioMax = 1.10, kFrameP95MaxMs = 50;
const char* const kStudioSize = "1280x800";

void log(const std::string& s) { std::cerr << "[bench studio] " << s << std::endl; }


// The line of `text` that starts with `prefix` ("" when none).
std::string line_starting(const std::string& text, const std::string& prefix) {
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);)
    if (l.rfind(prefix, 0) == 0) return l;
  return "";
}

Child run_checked(const std::vector<std::string>& args, const std::string& what) {
  const Child c = run_self(args);
  if (c.status != 0) throw std::runtime_error(what + " failed (exit " + std::to_string(c.status) + "): " + c.out);
  return c;
}

// `turntable reconstruct` into a fresh project: its wall time as a child process.
json cli_run(const fs::path& cap, const fs::path& proj) {
  fs::remove_all(proj);
  const Child c = run_checked({"reconstruct", cap.string(), "--out", proj.string(), "--no-reuse", "--quiet"}, "turntable reconstruct");
  return {{"wall_s", c.wall_s}, {"cpu_s", c.cpu_s}, {"peak_rss_mb", c.peak_mb}};
}

// The loop in the headless studio on a fresh project (the capture's own, next to it): the job's
// time (print_job) and the frame times while it ran (print_frame_times).
json studio_loop_run(const fs::path& cap, const fs::path& script) {
  fs::remove_all(cap.string() + ".project");
  const Child c = run_checked({"studio", cap.string(), "--headless", "--script", script.string(), "--size", kStudioSize}, "the studio's loop");
  double job = std::nan(""), med = std::nan(""), p95 = std::nan(""), mx = std::nan("");
  int frames = 0;
  std::sscanf(line_starting(c.out, "job loop done after ").c_str(), "job loop done after %lf", &job);
  const std::string ft = line_starting(c.out, "frame times at ");
  const auto colon = ft.find(": ");
  if (colon != std::string::npos)
    std::sscanf(ft.c_str() + colon, ": %d frames, median %lf ms, p95 %lf ms, max %lf", &frames, &med, &p95, &mx);
  // The studio starts the automatic skeleton guess on a fresh capture; what the loop reused of it.
  const fs::path report = cap.string() + ".project/report.json";
  const json reused = fs::exists(report) ? read_json(report).value("reused_steps", json::array()) : json::array();
  return {{"job_s", job},         {"process_wall_s", c.wall_s}, {"process_cpu_s", c.cpu_s}, {"frames", frames},
          {"frame_median_ms", med}, {"frame_p95_ms", p95},        {"frame_max_ms", mx},         {"peak_rss_mb", c.peak_mb},
          {"reused_steps", reused}};
}

// The studio with the finished project open and nothing to do (the `idle` script command).
json studio_idle_run(const fs::path& project, const fs::path& script) {
  const Child c = run_checked({"studio", project.string(), "--headless", "--script", script.string(), "--size", kStudioSize}, "the idle studio");
  double seconds = std::nan(""), cpu = std::nan(""), percent = std::nan("");
  int frames = 0;
  std::sscanf(line_starting(c.out, "idle ").c_str(), "idle %lf s: CPU %lf s, %lf%% of a core, %d frames", &seconds, &cpu, &percent, &frames);
  return {{"seconds", seconds}, {"cpu_s", cpu}, {"cpu_share", percent / 100}, {"frames", frames}};
}

double median_of(const json& runs, const char* key) {
  std::vector<double> v;
  for (const auto& r : runs)
    if (r.contains(key) && r[key].is_number()) v.push_back(r[key].get<double>());
  return median(v);
}

json summary(const json& cli, const json& loop, const json& idle) {
  const double c = median_of(cli, "wall_s"), s = median_of(loop, "job_s"), p95 = median_of(loop, "frame_p95_ms");
  const double share = median_of(idle, "cpu_share");
  return {{"cli_wall_s", c},
          {"studio_job_s", s},
          {"studio_over_cli", s / c},
          {"frame_p95_ms_while_job", p95},
          {"frame_median_ms_while_job", median_of(loop, "frame_median_ms")},
          {"frames_while_job", median_of(loop, "frames")},
          {"idle_cpu_share", share},
          {"met", {{"idle_cpu_under_5_percent", share < kIdleCpuShareMax},
                   {"loop_within_10_percent", s / c <= kLoopRatioMax},
                   {"frame_p95_under_50_ms", p95 < kFrameP95MaxMs}}}};
}

std::string yes(bool b) { return b ? "yes" : "**no**"; }

double first_of(const json& a) { return a.is_array() && !a.empty() ? a[0].get<double>() : std::nan(""); }

std::string markdown(const json& b) {
  const json& s = b["summary"];
  const json& m = b["machine"];
  std::ostringstream md;
  md << "Studio (`turntable bench --studio`), " << b["capture"].get<std::string>() << ", medians of " << b["runs"]
     << " interleaved runs; headless studio " << kStudioSize << " on " << m.value("gl", std::string("?")) << "; "
     << m.value("cores", 0) << " cores; 1-minute load average " << fmt("%.1f", first_of(b["load_before"])) << " before, "
     << fmt("%.1f", first_of(b["load_after"])) << " after.\n\n"
     << "| figure | measured | target | met |\n|---|---:|---:|---|\n"
     << "| idle studio CPU (finished project open, " << fmt("%.0f", b["idle_s"].get<double>()) << " s, whole process) | "
     << fmt("%.1f%%", 100 * s["idle_cpu_share"].get<double>()) << " of a core | < 5% | "
     << yes(s["met"]["idle_cpu_under_5_percent"]) << " |\n"
     << "| the loop in the studio / `turntable reconstruct` | " << fmt("%.2f", s["studio_over_cli"].get<double>()) << " ("
     << fmt("%.1f s", s["studio_job_s"].get<double>()) << " / " << fmt("%.1f s", s["cli_wall_s"].get<double>()) << ") | <= 1.10 | "
     << yes(s["met"]["loop_within_10_percent"]) << " |\n"
     << "| frame time p95 while the loop runs (" << fmt("%.0f", s["frames_while_job"].get<double>()) << " frames, median "
     << fmt("%.1f ms", s["frame_median_ms_while_job"].get<double>()) << ") | " << fmt("%.1f ms", s["frame_p95_ms_while_job"].get<double>())
     << " | < 50 ms | " << yes(s["met"]["frame_p95_under_50_ms"]) << " |\n\n"
     << "Per run: CLI wall s / studio job s / frame p95 ms / idle CPU %:";
  for (size_t i = 0; i < b["cli"].size(); ++i)
    md << (i ? ";" : "") << " " << fmt("%.1f", b["cli"][i]["wall_s"].get<double>()) << " / "
       << fmt("%.1f", b["studio_loop"][i]["job_s"].get<double>()) << " / " << fmt("%.1f", b["studio_loop"][i]["frame_p95_ms"].get<double>())
       << " / " << fmt("%.1f", 100 * b["studio_idle"][i]["cpu_share"].get<double>());
  md << ".\n";
  return md.str();
}

json load_average() {
  double l[3] = {0, 0, 0};
  return getloadavg(l, 3) == 3 ? json{l[0], l[1], l[2]} : json::array();
}

}  // namespace

int run_studio_bench(const StudioBenchArgs& a) {
  const fs::path dir = a.out / "studio";
  fs::create_directories(dir);
  setenv("XDG_CONFIG_HOME", (dir / "config").c_str(), 1);  // the studios' recent list stays here
  const fs::path loop_script = dir / "loop.script", idle_script = dir / "idle.script";
  std::string loop = "open ", idle = "open ";
  loop.append(a.capture.string()).append("\nreset_frame_times\nstart_job loop\nwait_job 3600000\nassert_job_state done\n");
  loop.append("print_job\nprint_frame_times\n");
  idle.append(a.capture.string()).append(".project\nwait_frames 10\nidle ").append(fmt("%.1f", a.idle_s)).append("\n");
  write_file_atomic(loop_script, loop);
  write_file_atomic(idle_script, idle);
  json b = {{"capture", a.capture.filename().string()}, {"runs", a.runs}, {"idle_s", a.idle_s}, {"machine", a.machine},
            {"load_before", load_average()}, {"cli", json::array()}, {"studio_loop", json::array()}, {"studio_idle", json::array()}};
  try {
    for (int r = 0; r < a.runs; ++r) {  // interleaved, so that a change of the machine's load hits both
      b["cli"].push_back(cli_run(a.capture, dir / "cli.project"));
      log("run " + std::to_string(r + 1) + ": reconstruct " + fmt("%.1f s", b["cli"].back()["wall_s"].get<double>()));
      b["studio_loop"].push_back(studio_loop_run(a.capture, loop_script));
      log("run " + std::to_string(r + 1) + ": studio loop " + fmt("%.1f s", b["studio_loop"].back()["job_s"].get<double>()) +
          fmt(", frame p95 %.1f ms", b["studio_loop"].back()["frame_p95_ms"].get<double>()));
      b["studio_idle"].push_back(studio_idle_run(a.capture.string() + ".project", idle_script));
      log("run " + std::to_string(r + 1) + ": idle studio " + fmt("%.2f%% of a core", 100 * b["studio_idle"].back()["cpu_share"].get<double>()));
    }
  } catch (const std::exception& e) {
    log(e.what());
    return 1;
  }
  b["load_after"] = load_average();
  b["summary"] = summary(b["cli"], b["studio_loop"], b["studio_idle"]);
  write_json_atomic(a.out / "studio_bench.json", b);
  const std::string md = markdown(b);
  write_file_atomic(a.out / "studio_bench.md", md);
  log("wrote " + (a.out / "studio_bench.json").string() + " and studio_bench.md");
  if (a.json) std::cout << b.dump(2) << "\n";
  else std::cout << md;
  return 0;
}

}  // namespace tt::app
