// turntable hull CAPTURE --out mesh.ply: the visual hull of a capture's silhouettes (paper Sec. 3:
// the initial geometry, from silhouettes grown by a few pixels).
#include <chrono>
#include <cstdio>
#include <iostream>
#include <sstream>

#include "app/command.hpp"
#include "core/capture/capture.hpp"
#include "core/geometry/ply_io.hpp"
#include "core/hull/visual_hull.hpp"
#include "core/silhouette/capture_silhouettes.hpp"
#include "core/util/error.hpp"

namespace {

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, sep))
    if (!item.empty()) out.push_back(item);
  return out;
}

int parse_int(const std::string& s, const std::string& what) {
  try {
    size_t used = 0;
    const int v = std::stoi(s, &used);
    if (used == s.size()) return v;
  } catch (const std::exception&) {
  }
  tt::input_error(what + ": '" + s + "' is not an integer");
}

/// "0-9,12,15" -> frame indices; each must exist.
std::vector<int> parse_frames(const std::string& s, int count) {
  std::vector<int> out;
  for (const auto& item : split(s, ',')) {
    const auto dash = item.find('-', 1);
    const int a = parse_int(item.substr(0, dash), "--frames");
    const int b = dash == std::string::npos ? a : parse_int(item.substr(dash + 1), "--frames");
    if (a < 0 || b < a || b >= count)
      tt::input_error("--frames: '" + item + "' is not a frame range within 0-" + std::to_string(count - 1));
    for (int t = a; t <= b; ++t)
      if (std::find(out.begin(), out.end(), t) == out.end()) out.push_back(t);
  }
  if (out.empty()) tt::input_error("--frames: no frames given");
  return out;
}

tt::geometry::Box3 parse_box(const std::string& s) {
  const auto parts = split(s, ',');
  if (parts.size() != 6) tt::input_error("--box: expected x0,y0,z0,x1,y1,z1 in metres, got '" + s + "'");
  float v[6];
  for (int i = 0; i < 6; ++i) {
    try {
      v[i] = std::stof(parts[static_cast<size_t>(i)]);
    } catch (const std::exception&) {
      tt::input_error("--box: '" + parts[static_cast<size_t>(i)] + "' is not a number");
    }
  }
  tt::geometry::Box3 b;
  b.lo = Eigen::Vector3f(v[0], v[1], v[2]);
  b.hi = Eigen::Vector3f(v[3], v[4], v[5]);
  if (!(b.hi.array() > b.lo.array()).all()) tt::input_error("--box: each upper corner must exceed the lower corner");
  return b;
}

struct HullArgs {
  std::string capture, out, frames, cameras, box;
  double voxel_mm = 5.0;
  float grow_px = 0.f;
  bool json = false, quiet = false, keep_all = false;
};

tt::app::Registrar reg(
    "hull", "Visual hull of a capture's silhouettes, written as a closed manifold PLY mesh",
    [](CLI::App& sub) -> tt::app::RunFn {
      auto a = std::make_shared<HullArgs>();
      sub.add_option("capture", a->capture, "Capture folder")->required();
      sub.add_option("--out", a->out, "Output mesh (.ply)")->required();
      sub.add_option("--voxel-mm", a->voxel_mm, "Voxel size in millimetres")->capture_default_str();
      sub.add_option("--grow-px", a->grow_px, "Grow the silhouettes by this many pixels (the paper uses 5-6)")
          ->capture_default_str();
      sub.add_option("--frames", a->frames, "Frames to use, e.g. 0-9,12 (default: all)");
      sub.add_option("--cameras", a->cameras, "Comma-separated reconstruct cameras (default: every reconstruct camera)");
      sub.add_option("--box", a->box, "Working volume x0,y0,z0,x1,y1,z1 in the table frame, metres (default: automatic)");
      sub.add_flag("--keep-all", a->keep_all, "Keep every component (default: the largest only)");
      sub.add_flag("--json", a->json, "Print the figures as JSON");
      sub.add_flag("--quiet", a->quiet, "No progress output");
      return [a] {
        const auto t0 = std::chrono::steady_clock::now();
        const auto cap = tt::capture::read_capture(a->capture);
        std::vector<int> cams;
        if (a->cameras.empty()) {
          cams = cap.reconstruct_cameras();
          if (cams.empty()) tt::input_error(a->capture + ": no camera has role 'reconstruct'");
        } else {
          for (const auto& name : split(a->cameras, ',')) {
            const int c = cap.camera_index(name);
            if (c < 0) tt::input_error(a->capture + ": --cameras: no camera named '" + name + "'");
            if (cap.cameras[static_cast<size_t>(c)].is_holdout())
              tt::input_error(a->capture + ": --cameras: camera " + name + " is a holdout camera; it is never used for reconstruction");
            cams.push_back(c);
          }
        }
        std::vector<int> frames;
        if (a->frames.empty())
          for (size_t t = 0; t < cap.frames.size(); ++t) frames.push_back(static_cast<int>(t));
        else
          frames = parse_frames(a->frames, static_cast<int>(cap.frames.size()));
        if (!(a->voxel_mm > 0)) tt::input_error("--voxel-mm must be positive");
        const auto job = tt::app::cli_job(a->quiet);
        const auto sils = tt::silhouette::load_silhouettes(cap, cams, frames, a->grow_px, {}, job);
        tt::hull::Piece piece = tt::hull::capture_piece(cap, sils);
        if (!a->box.empty()) piece.box = parse_box(a->box);
        tt::hull::Options opt;
        opt.voxel_m = a->voxel_mm / 1000.0;
        opt.keep_largest = !a->keep_all;
        tt::hull::Stats st;
        const auto mesh = tt::hull::extract({piece}, opt, job, &st);
        tt::geometry::write_ply(a->out, mesh);
        tt::app::end_progress();
        const auto topo = tt::geometry::analyse_topology(mesh);
        const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        nlohmann::json j = st.to_json();
        j["out"] = a->out;
        j["vertices"] = mesh.vertices.size();
        j["triangles"] = mesh.triangles.size();
        j["closed"] = topo.closed;
        j["manifold"] = topo.manifold;
        j["oriented"] = topo.oriented;
        j["euler"] = topo.euler;
        j["volume_m3"] = tt::geometry::signed_volume(mesh);
        j["voxel_mm"] = a->voxel_mm;
        j["grow_px"] = a->grow_px;
        j["views"] = piece.views.size();
        j["seconds"]["command"] = total;
        for (size_t i = 0; i < cams.size(); ++i)
          j["cameras"].push_back({{"name", cap.cameras[static_cast<size_t>(cams[i])].name},
                                  {"silhouettes", tt::silhouette::to_string(sils.sources[i])}});
        if (a->json) {
          std::cout << j.dump(2) << "\n";
        } else {
          std::printf("hull of %zu views (%zu cameras x %zu frames), voxel %.1f mm, grow %.1f px\n", piece.views.size(),
                      cams.size(), frames.size(), a->voxel_mm, a->grow_px);
          std::printf("box      %.3f %.3f %.3f .. %.3f %.3f %.3f m (grid %dx%dx%d)\n", st.box.lo.x(), st.box.lo.y(),
                      st.box.lo.z(), st.box.hi.x(), st.box.hi.y(), st.box.hi.z(), st.nx, st.ny, st.nz);
          std::printf("mesh     %zu vertices, %zu triangles, %s, %s, volume %.4f m^3\n", mesh.vertices.size(),
                      mesh.triangles.size(), topo.closed ? "closed" : "OPEN", topo.manifold ? "manifold" : "NOT manifold",
                      tt::geometry::signed_volume(mesh));
          if (st.dropped_components > 0)
            std::printf("dropped  %d smaller components (%lld triangles)\n", st.dropped_components, st.dropped_triangles);
          std::printf("cells    %lld classified, %lld near the surface, %lld points evaluated\n", st.cells_classified,
                      st.surface_cells, st.points_evaluated);
          std::printf("time     %.2f s (hull %.2f s: box %.2f, classify %.2f, points %.2f, mesh %.2f)\n", total, st.seconds,
                      st.seconds_box, st.seconds_classify, st.seconds_points, st.seconds_mesh);
          std::printf("written  %s\n", a->out.c_str());
        }
        return 0;
      };
    });

}  // namespace
